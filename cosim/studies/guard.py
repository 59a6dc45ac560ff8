"""What stands between an FMU that crashes, hangs or leaks and the rest of a campaign.

On each worker (WorkerGuard, started by the campaign's worker plugin):
- a note per run, <notes>/<pid>.json, written before the run starts: which task and run the
  worker is flying, so that the client can tell, when the worker dies, which run killed it;
- the run's rows in a shared file (cosim/master/live_rows.py): the simulated time reached
  and the FMU being called when it died;
- a watchdog thread: a run past its wall-clock bound (run_timeout) or a worker past its
  memory bound is written into the note as the reason and the worker ends itself
  (SIGKILL: an FMU stuck in C cannot be stopped any other way); Dask's nanny starts a new
  one. It also ends a worker of a LocalCluster whose client has gone (killed by SIGKILL).
- faulthandler's report of a fatal signal, <notes>/<pid>.fault.

On the client (DeathWatch): the exit status of every worker process that died (the nanny's
log, for a cluster of this machine) and the notes, turned into one line naming the run's
failure: `plant FMU F.fmu died with SIGSEGV at t ≈ 100.0 s`, `timeout after 600 s at
t = 12.3 s`, `worker memory above 1.9 GB (the FMU may leak)`.

On a cluster of other machines the notes are not on this machine's disk: the engine then
splits a dead batch until the run that kills is alone, and names its worker's death only.
"""

from __future__ import annotations

import faulthandler
import json
import logging
import os
import re
import shutil
import signal
import threading
import time
from pathlib import Path

from ..components import scratch
from ..master import live_rows

POLL_S = 0.1
# A healthy flight here takes well under a minute of wall clock: the native pair ~20 ms,
# the pythonfmu pair ~1 s, a Model Exchange plant a few seconds, each with its two floor
# flights, on a loaded 2-core machine; ten minutes is far past any of them, and short of
# losing an hour to an FMU that hangs.
DEFAULT_RUN_TIMEOUT_S = 600.0
# A campaign's worker holds ~0.2 GB (numpy, fmpy, Dask, both FMUs); 2 GB is ten times that.
DEFAULT_WORKER_MEMORY_GB = 2.0
# entry-cosim run warns when its flight's resident memory passes this (same reasoning).
RUN_MEMORY_WARN_GB = 2.0
_GUARD: list = []  # this worker process's WorkerGuard, once started


def signal_name(code: int) -> str:
    """'SIGSEGV' for a process killed by signal 11 (exit code -11), 'exit code 3' else."""
    if code < 0:
        try:
            return signal.Signals(-code).name
        except ValueError:
            return f"signal {-code}"
    return f"exit code {code}"


def rss_bytes(pid: int | None = None) -> int:
    """Resident memory of a process (this one by default), from /proc; 0 if unknown."""
    try:
        pages = int(Path(f"/proc/{pid or 'self'}/statm").read_text().split()[1])
        return pages * os.sysconf("SC_PAGE_SIZE")
    except (OSError, ValueError, IndexError):
        return 0


def gb(n_bytes: float) -> str:
    return f"{n_bytes / 1e9:.3g}"


def _write_json(path: Path, data: dict) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(data))
    os.replace(tmp, path)


NOTE_BYTES = 512  # a run's note, padded: written over the last in place, one pwrite


def _padded(data: dict) -> bytes | None:
    """The note as NOTE_BYTES of JSON and spaces, or None when it does not fit."""
    text = json.dumps(data).encode()
    return text.ljust(NOTE_BYTES) if len(text) <= NOTE_BYTES else None


class WorkerGuard:
    """The worker side (see the module's docstring)."""

    def __init__(self, notes: str | Path, run_timeout: float | None,
                 memory_limit: float | None, orphan_exit: bool = False):
        self.notes = Path(notes)
        self.run_timeout = run_timeout
        self.memory_limit = memory_limit  # bytes: the run fails above 95 % of it, as Dask's
        self.pid = os.getpid()
        self.parent = os.getppid() if orphan_exit else None
        self.note = self.notes / f"{self.pid}.json"
        self.live = self.notes / f"{self.pid}.live"
        self.current: tuple | None = None  # (task key, run, monotonic start)
        self._fault = None
        self._note_fd: int | None = None  # the note, open for the worker's life

    def start(self) -> "WorkerGuard":
        self.notes.mkdir(parents=True, exist_ok=True)
        live_rows.enable(self.live, rows=False)
        self._fault = open(self.notes / f"{self.pid}.fault", "w")  # noqa: SIM115 (its life)
        faulthandler.enable(self._fault)
        threading.Thread(target=self._watch, name="entry-cosim-guard", daemon=True).start()
        _GUARD[:] = [self]
        return self

    def begin(self, task: str, run: int) -> None:
        """The note says (task, run) before the run starts: a fixed-size record written over
        the last one with one pwrite (~4 us against ~60 us for a new file renamed into
        place, a run of the native pair taking ~3 ms); whole or not at all, as a reader
        comes only after the worker's death, and the page cache keeps it past a SIGKILL."""
        live_rows.reset()
        note = {"pid": self.pid, "task": task, "run": run}
        record = _padded(note)
        if record is not None and self._note_fd is None:
            self._note_fd = os.open(self.note, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        if record is not None:
            os.pwrite(self._note_fd, record, 0)
        else:  # a task key too long for the record: a file of its own, as _die writes
            self._close_note()
            _write_json(self.note, note)
        self.current = (task, run, time.monotonic())

    def _close_note(self) -> None:
        if self._note_fd is not None:
            os.close(self._note_fd)
            self._note_fd = None

    def end(self) -> None:
        self.current = None

    def _watch(self) -> None:
        limit = 0.95 * self.memory_limit if self.memory_limit else None
        while True:
            time.sleep(POLL_S)
            if self.parent is not None and os.getppid() != self.parent:  # its client died
                os._exit(1)
            cur = self.current
            if cur is None:
                continue
            if self.run_timeout and time.monotonic() - cur[2] > self.run_timeout:
                self._die(cur, timeout_reason(self.run_timeout, live_rows.last(self.live)))
            if limit and rss_bytes() > limit:
                self._die(cur, f"worker memory above {gb(limit)} GB (the FMU may leak)")

    def _die(self, cur, reason: str) -> None:
        try:
            _write_json(self.note, {"pid": self.pid, "task": cur[0], "run": cur[1],
                                    "reason": reason})
        finally:
            os.kill(os.getpid(), signal.SIGKILL)


def _alive(pid: int) -> bool:
    """Whether the process exists and is not a zombie (dead, not yet reaped)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:
        return True
    try:
        return Path(f"/proc/{pid}/stat").read_text().rpartition(")")[2].split()[0] != "Z"
    except (OSError, IndexError):
        return True


def timeout_reason(run_timeout: float, snap) -> str:
    t = snap.t_last if snap is not None else None
    return f"timeout after {run_timeout:g} s at t = " + (
        f"{t:.1f} s" if t is not None else "? s (no row recorded yet)")


class InProcessGuard:
    """A campaign flown in this process (workers=0): a run past run_timeout cannot be
    stopped (an FMU stuck in C holds the thread that flies it), so the campaign says so
    and ends: on_timeout(run, reason) records the run, then the process exits (1). The
    rows on disk stay; --resume flies the others."""

    def __init__(self, run_timeout: float, on_timeout):
        self.run_timeout, self.on_timeout = run_timeout, on_timeout
        self.live = scratch.fast_folder() / f"in-process-{os.getpid()}"
        live_rows.enable(self.live, rows=False)
        self.current: tuple | None = None  # (run, monotonic start)
        self._stop = threading.Event()
        threading.Thread(target=self._watch, name="entry-cosim-guard", daemon=True).start()

    def begin(self, run: int) -> None:
        live_rows.reset()
        self.current = (run, time.monotonic())

    def end(self) -> None:
        self.current = None

    def _watch(self) -> None:
        while not self._stop.wait(POLL_S):
            cur = self.current
            if cur is not None and time.monotonic() - cur[1] > self.run_timeout:
                try:
                    self.on_timeout(cur[0], timeout_reason(self.run_timeout,
                                                           live_rows.last(self.live)))
                finally:
                    scratch.remove_own()
                    os._exit(1)

    def close(self) -> None:
        self._stop.set()
        live_rows.disable()
        shutil.rmtree(self.live, ignore_errors=True)


def current() -> WorkerGuard | None:
    return _GUARD[0] if _GUARD and _GUARD[0].pid == os.getpid() else None


class flying:  # noqa: N801 (a context manager named for what it brackets)
    """with flying(run): the worker's note says it flies run (a no-op off a worker)."""

    def __init__(self, run: int):
        self.run = run
        self.guard = current()

    def __enter__(self):
        if self.guard is not None:
            from distributed import get_worker  # start-up: Dask, 0.3-1 s of every command's

            try:
                task = str(get_worker().get_current_task())
            except Exception:  # noqa: BLE001 (no task context: still note the run)
                task = ""
            self.guard.begin(task, self.run)
        return self

    def __exit__(self, *exc):
        if self.guard is not None:
            self.guard.end()


_DEATH = re.compile(r"Worker process (\d+) (?:exited with status (-?\d+)|was killed by "
                    r"(?:signal (\d+)|unknown signal))")
_MEMORY = re.compile(r"\(pid=(\d+)\) exceeded (\d+)% memory budget")


class _NannyLog(logging.Handler):
    def __init__(self, watch):
        super().__init__(logging.INFO)
        self.watch = watch

    def emit(self, record):
        try:
            text = record.getMessage()
        except Exception:  # noqa: BLE001
            return
        m = _DEATH.search(text)
        if m:
            code = int(m.group(2)) if m.group(2) else -int(m.group(3) or 0)
            self.watch.exits[int(m.group(1))] = code
        m = _MEMORY.search(text)
        if m:
            self.watch.memory[int(m.group(1))] = text


class DeathWatch:
    """The client side: what killed a task's worker (see the module's docstring)."""

    def __init__(self, notes: Path | None, memory_limit: float | None = None):
        self.notes = Path(notes) if notes else None
        self.memory_limit = memory_limit
        self.exits: dict[int, int] = {}
        self.memory: dict[int, str] = {}
        self._handler = _NannyLog(self)
        self._loggers = [logging.getLogger("distributed.nanny"),
                         logging.getLogger("distributed.nanny.memory")]
        # Dask's own lines about the deaths ("marked as failed because 1 workers died",
        # "Restarting worker") say less than the row's reason: kept off the terminal
        self._quiet = logging.getLogger("distributed.scheduler")
        self._saved = [(lg, lg.level, lg.propagate) for lg in self._loggers + [self._quiet]]
        for lg in self._loggers:
            lg.addHandler(self._handler)
            lg.setLevel(logging.INFO)
            lg.propagate = False
        self._quiet.setLevel(logging.CRITICAL)

    def close(self) -> None:
        for lg in self._loggers:
            lg.removeHandler(self._handler)
        for lg, level, propagate in self._saved:
            lg.setLevel(level)
            lg.propagate = propagate

    def _note_of(self, task: str) -> dict | None:
        if self.notes is None:
            return None
        for path in self.notes.glob("*.json"):
            try:
                note = json.loads(path.read_text())
            except (OSError, ValueError):
                continue
            if note.get("task") == task:
                return note
        return None

    def killer(self, task: str, runs, wait_s: float = 5.0) -> tuple[int, str] | None:
        """(run, reason) of the run that was flying when task's worker died, or None when
        no note of this machine says (the task had not started, or a remote worker) or
        nothing shows the worker died of it (no reason noted, no exit status but 0, no
        fatal signal reported: the scheduler lost a live worker)."""
        note = self._note_of(task)
        if note is None or note.get("run") not in runs:
            return None
        pid, run = int(note["pid"]), int(note["run"])
        if note.get("reason"):
            return run, note["reason"]
        deadline = time.monotonic() + wait_s
        while pid not in self.exits and time.monotonic() < deadline:
            time.sleep(0.05)
            try:  # the watchdog may have written its reason just before the end
                note = json.loads((self.notes / f"{pid}.json").read_text())
                if note.get("reason") and note.get("run") == run:
                    return run, note["reason"]
            except (OSError, ValueError):
                pass
        if pid not in self.exits and pid not in self.memory and _alive(pid):
            return None  # not dead: the scheduler lost it (a heavy load), the run is innocent
        if pid in self.memory:
            limit = f" {gb(0.95 * self.memory_limit)} GB" if self.memory_limit else " its limit"
            return run, f"worker memory above{limit} (the FMU may leak; Dask's nanny ended it)"
        how = signal_name(self.exits[pid]) if self.exits.get(pid) else self._fault_text(pid)
        if how is None:  # no evidence that this run killed it (a worker the scheduler lost
            return None  # and closed under load): its runs are flown again
        snap = live_rows.last(self.notes / f"{pid}.live")
        who = (f"{snap.component} FMU {snap.fmu}" if snap is not None and snap.fmu
               else "an FMU of the system (not known which)" if snap is not None
               else "its worker")
        at = f" at t ≈ {snap.t_last:.1f} s" if snap is not None and snap.t_last is not None \
            else ""
        return run, f"{who} died with {how}{at}"

    def _fault_text(self, pid: int) -> str | None:
        """What faulthandler wrote of the worker's fatal signal, or None."""
        try:
            text = (self.notes / f"{pid}.fault").read_text()
        except OSError:
            text = ""
        m = re.search(r"Fatal Python error: ([A-Za-z ]+)", text)
        return m.group(1).strip().lower() if m else None


__all__ = ["DEFAULT_RUN_TIMEOUT_S", "DEFAULT_WORKER_MEMORY_GB", "RUN_MEMORY_WARN_GB", "DeathWatch",
           "InProcessGuard", "timeout_reason", "WorkerGuard", "current", "flying", "gb", "rss_bytes",
           "signal_name"]
