"""One scratch folder per process for the files the FMUs need while they run: their
extracted copies (fmpy's extract), and a running flight's rows (cosim/master/live_rows.py).

    <root>/<pid>-<start>/        this process's folder, made at first use
    <root> = $ENTRY_COSIM_SCRATCH, default <the temporary folder>/entry-cosim-<uid>

The folder goes at exit: remove_own() (the command line calls it before os._exit, an atexit
handler otherwise), whatever ended the run. A process that cannot clean up (SIGKILL, a
segfault inside an FMU, a Dask worker its nanny killed) leaves its folder: the next process
that makes one removes the folders of processes that no longer exist (its pid gone, or
reused by a process that started at another time). A forked child (entry-cosim run's flight)
keeps its parent's folder, which the parent removes.
"""

from __future__ import annotations

import atexit
import os
import shutil
import tempfile
from pathlib import Path

_OWN: dict = {}  # {"pid": owner pid, "path": Path}


def root() -> Path:
    env = os.environ.get("ENTRY_COSIM_SCRATCH")
    if env:
        return Path(env)
    uid = os.getuid() if hasattr(os, "getuid") else "user"
    return Path(tempfile.gettempdir()) / f"entry-cosim-{uid}"


def _start_time(pid: int) -> str:
    """The process's start time in clock ticks since boot (Linux), or '0' elsewhere: with
    the pid, it names one process even when the pid is reused."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
        return stat.rpartition(")")[2].split()[19]
    except (OSError, IndexError):
        return "0"


def _alive(pid: int, start: str) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    except OSError:
        return False
    return start == "0" or _start_time(pid) in (start, "0")


def sweep_dead() -> list[Path]:
    """Remove the folders under root() of processes that no longer exist; returns them."""
    gone = []
    try:
        entries = list(root().iterdir())
    except OSError:
        return gone
    for p in entries:
        pid, sep, start = p.name.partition("-")
        if not sep or not pid.isdigit() or not start.isdigit():
            continue
        if int(pid) == _OWN.get("pid") or _alive(int(pid), start):
            continue
        shutil.rmtree(p, ignore_errors=True)
        gone.append(p)
    return gone


def process_folder() -> Path:
    """This process's scratch folder (made at first use; a forked child keeps its parent's)."""
    path = _OWN.get("path")
    if path is not None and path.is_dir():
        return path
    pid = os.getpid()
    base = root()
    base.mkdir(parents=True, exist_ok=True)
    if _OWN.get("pid") is None:
        sweep_dead()
        atexit.register(remove_own)
    path = base / f"{pid}-{_start_time(pid)}"
    path.mkdir(exist_ok=True)
    _OWN.update(pid=pid, path=path)
    return path


def extraction_folder(stem: str) -> str:
    """A new empty folder for one FMU's extracted files, inside this process's folder."""
    safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in stem)[:40] or "fmu"
    return tempfile.mkdtemp(prefix=f"{safe}-", dir=process_folder())


def remove_own() -> None:
    """Remove this process's folder (only in the process that made it)."""
    path = _OWN.get("path")
    if path is not None and _OWN.get("pid") == os.getpid():
        shutil.rmtree(path, ignore_errors=True)
        _OWN.pop("path", None)


__all__ = ["extraction_folder", "process_folder", "remove_own", "root", "sweep_dead"]
