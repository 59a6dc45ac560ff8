"""One scratch folder per process for the files the FMUs need while they run: their
extracted copies (fmpy's extract), and a running flight's rows (cosim/master/live_rows.py).

    <root>/<pid>-<start>/        this process's folder, made at first use
    <root> = $ENTRY_COSIM_SCRATCH, default <the temporary folder>/entry-cosim-<uid>
    /dev/shm/entry-cosim-<uid>/<pid>-<start>/   the same for files written at every step
                                 (fast_folder: the rows of a flight; root() without /dev/shm)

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


def _uid() -> str:
    return str(os.getuid()) if hasattr(os, "getuid") else "user"


def root() -> Path:
    env = os.environ.get("ENTRY_COSIM_SCRATCH")
    if env:
        return Path(env)
    return Path(tempfile.gettempdir()) / f"entry-cosim-{_uid()}"


def fast_root() -> Path:
    """Where files written at every step go: memory (/dev/shm) where the machine has it
    (a file-backed array there costs a fifth of one on disk); root() otherwise, and under
    ENTRY_COSIM_SCRATCH. Never FMU binaries: /dev/shm is often mounted noexec."""
    if os.environ.get("ENTRY_COSIM_SCRATCH") or not os.access("/dev/shm", os.W_OK | os.X_OK):
        return root()
    return Path("/dev/shm") / f"entry-cosim-{_uid()}"


def _roots() -> list[Path]:
    return list(dict.fromkeys([root(), fast_root()]))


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
    entries = []
    for base in _roots():
        try:
            entries += list(base.iterdir())
        except OSError:
            pass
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


def fast_folder() -> Path:
    """This process's folder under fast_root() (made at first use)."""
    own = process_folder()
    base = fast_root()
    if base == root():
        return own
    path = _OWN.get("fast")
    if path is None:
        path = base / own.name
        path.mkdir(parents=True, exist_ok=True)
        _OWN["fast"] = path
    return path


def extraction_folder(stem: str) -> str:
    """A new empty folder for one FMU's extracted files, inside this process's folder."""
    safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in stem)[:40] or "fmu"
    return tempfile.mkdtemp(prefix=f"{safe}-", dir=process_folder())


def remove_own() -> None:
    """Remove this process's folder (only in the process that made it)."""
    if _OWN.get("pid") != os.getpid():
        return
    for key in ("path", "fast"):
        path = _OWN.pop(key, None)
        if path is not None:
            shutil.rmtree(path, ignore_errors=True)


__all__ = ["extraction_folder", "fast_folder", "fast_root", "process_folder", "remove_own", "root",
           "sweep_dead"]
