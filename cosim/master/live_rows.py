"""A run's rows where another process can read them after this one has died.

Off unless a process turns it on (enable(folder)): entry-cosim run's flight child, and the
campaign workers. Then each run the master starts (either loop) records its rows into a
file-backed array instead of private memory, at no cost per row beyond the write it makes
anyway, and the master writes which component it is calling (the compiled loop) into the
file's header. A process that survives the writer (the command line's parent, a campaign's
client) reads with last(folder): the rows up to the last communication point, their column
names, and the FMU that was being called.

    <folder>/current.json       names, components and their FMU files, the rows file
    <folder>/rows-<n>.f64       float64: HEADER words, then n_rows x width rows

Header words: magic, n_rows, width, t0, h, where (component index + 1 being called; 0:
none), the time of the last row recorded (NaN before the first), one spare. A row k is
complete when its time is t0 + k h (a fresh file is zero).

enable(folder, rows=False) keeps only the header, in one file for the process's life (a
campaign's workers: the time reached and the FMU being called are all their client asks,
and a shared file of every row costs ~5 ms a flight on tmpfs, ~20 ms on disk).
"""

from __future__ import annotations

import itertools
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

MAGIC = 26.0626
HEADER = 8
WHERE = 5  # header word: the component being called; WHERE + 1: the last row's time
_STATE: dict = {}  # "folder": Path, "previous": Path
_COUNT = itertools.count()


def enable(folder: str | Path, rows: bool = True) -> Path:
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    _STATE.clear()
    _STATE.update(folder=folder, rows=rows)
    return folder


def disable() -> None:
    _STATE.clear()


def reset() -> None:
    """Forget the last run's rows (a new run begins: a death before its first row must not
    be read as the last run's)."""
    header = _STATE.get("header")
    if header is not None:
        header[WHERE:WHERE + 2] = (0.0, np.nan)
    elif "folder" in _STATE:
        (_STATE["folder"] / "current.json").unlink(missing_ok=True)


def enabled() -> bool:
    return "folder" in _STATE


def _fmu_of(c) -> str:
    path = getattr(c, "path", None)
    return Path(path).name if path is not None else ""


def array(components, n_rows: int, width: int, t0: float, h: float):
    """(rows, header) for a run that records n_rows rows of width columns: numpy views of a
    new shared file; (None, header) when only the header is shared; (None, None) when off."""
    folder = _STATE.get("folder")
    if folder is None:
        return None, None
    components = list(components)
    last = _STATE.get("last")  # (components, meta) of the last run: a master's next run
    if last is not None and len(last[0]) == len(components) and all(
            a is b for a, b in zip(last[0], components)):
        meta = dict(last[1])
    else:
        names = [f"{c.name}.{o}" for c in components for o in c.output_names]
        meta = {"names": names, "components": [c.name for c in components],
                "fmus": [_fmu_of(c) for c in components]}
        _STATE["last"] = (components, dict(meta))
    if not _STATE["rows"]:
        header = _STATE.get("header")
        if header is None:
            path = folder / f"header-{os.getpid()}.f64"
            mapped = np.memmap(path, dtype=np.float64, mode="w+", shape=(HEADER,))
            # a plain view of the mapping: its slices at each run are not memmaps (~10 us)
            header = mapped.view(np.ndarray)
            _STATE.update(header=header, header_file=path.name,
                          meta_file=str(folder / "current.json"))
        header[:] = (MAGIC, 0, width, t0, h, 0.0, np.nan, 0.0)
        meta["rows"] = _STATE["header_file"]
        if _STATE.get("meta") != meta or not os.path.exists(_STATE["meta_file"]):
            _write_meta(folder, meta)
            _STATE["meta"] = meta
        return None, header
    path = folder / f"rows-{os.getpid()}-{next(_COUNT)}.f64"
    with open(path, "wb") as fh:
        fh.truncate((HEADER + n_rows * width) * 8)
    mem = np.memmap(path, dtype=np.float64, mode="r+", shape=(HEADER + n_rows * width,))
    mem[:HEADER] = (MAGIC, n_rows, width, t0, h, 0.0, np.nan, 0.0)
    meta["rows"] = path.name
    _write_meta(folder, meta)
    previous = _STATE.get("previous")
    if previous is not None:  # its mapping lives on while the last result holds it
        previous.unlink(missing_ok=True)
    _STATE["previous"] = path
    return mem[HEADER:].reshape(n_rows, width), mem[:HEADER]


def _write_meta(folder: Path, meta: dict) -> None:
    tmp = folder / f".current.{os.getpid()}.tmp"
    tmp.write_text(json.dumps(meta))
    os.replace(tmp, folder / "current.json")


@dataclass
class Snapshot:
    names: list[str]  # the outputs, "component.output"
    time: np.ndarray
    data: np.ndarray  # rows x outputs
    component: str | None  # the component being called when the writer stopped, if known
    fmu: str | None

    @property
    def t_last(self) -> float | None:
        return float(self.time[-1]) if len(self.time) else None


def last(folder: str | Path) -> Snapshot | None:
    """What the newest run recorded into folder, or None if there is nothing to read (no
    run, or one that has recorded no row and called no FMU yet)."""
    folder = Path(folder)
    try:
        meta = json.loads((folder / "current.json").read_text())
        raw = np.fromfile(folder / meta["rows"], dtype=np.float64)
    except (OSError, ValueError, KeyError):
        return None
    if raw.size < HEADER or raw[0] != MAGIC:
        return None
    n_rows, width, t0, h, where = int(raw[1]), int(raw[2]), raw[3], raw[4], int(raw[WHERE])
    if n_rows == 0:  # only the header: the time of the last row
        t_now = raw[WHERE + 1]
        time_ = np.array([t_now]) if np.isfinite(t_now) else np.empty(0)
        data = np.empty((len(time_), 0))
    else:
        rows = raw[HEADER:HEADER + n_rows * width].reshape(-1, width)
        k = np.arange(len(rows))
        ok = rows[:, 0] == t0 + k * h
        m = int(np.argmin(ok)) if not ok.all() else len(rows)
        if m == 1 and not np.any(rows[0, 1:] != 0.0):
            m = 0  # row 0 untouched (its time t0 = 0 is a zero file's too)
        time_, data = rows[:m, 0].copy(), rows[:m, 1:].copy()
    comp = fmu = None
    if 0 < where <= len(meta["components"]):
        comp, fmu = meta["components"][where - 1], meta["fmus"][where - 1] or None
    if not len(time_) and comp is None:
        return None  # this run recorded nothing yet (a new run, or one before its first row)
    return Snapshot(meta["names"], time_, data, comp, fmu)


__all__ = ["Snapshot", "array", "disable", "enable", "enabled", "last", "reset"]
