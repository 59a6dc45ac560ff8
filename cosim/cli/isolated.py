"""entry-cosim run's flight in a child process, so that an FMU that crashes, hangs or leaks
takes only the flight with it, not the command line.

The child (os.fork: it has everything the parent loaded, and costs a few milliseconds) flies
and writes the results as the command has always done, its rows recorded as they are made
into a shared file (cosim/master/live_rows.py), then tells the parent it is done through a
pipe. The parent waits, watching the child's wall-clock time and resident memory:

- the child ended by a signal, or exited without saying it was done (an FMU that called
  exit()): one line naming the FMU being called and how it died, the trajectory up to the
  last communication point and a summary.json saying so, exit 1;
- past the run timeout: the child killed, `timeout after N s at t = ... s`, the same files;
- resident memory past the bound: one warning line, once (the flight goes on);
- SIGINT / SIGTERM / SIGHUP to the parent: the child killed, what it recorded written,
  the interruption passed on (130, 143).

A child whose parent dies is killed by the kernel (Linux's PR_SET_PDEATHSIG).
"""

from __future__ import annotations

import codecs
import csv
import ctypes
import json
import os
import select
import shutil
import signal
import sys
import time
from pathlib import Path

from ..components import scratch
from ..master import live_rows
from ..studies.guard import gb, rss_bytes, signal_name

MEMORY_POLL_S = 0.2  # how often the parent looks at the time and memory of the flight
DONE = b"done"


def _pdeathsig() -> None:
    try:
        ctypes.CDLL(None, use_errno=True).prctl(1, int(signal.SIGKILL))  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def fly_in_child(body, out_dir: Path, *, run_timeout: float | None,
                 memory_warn: float | None, label: str = "entry-cosim run") -> int:
    """body() -> exit code, run in a forked child; returns the exit code the command ends
    with (see the module's docstring). What the child prints reaches this process's
    sys.stdout and sys.stderr (whatever they are: a terminal, a pipe, a test's capture)."""
    live = scratch.fast_folder() / f"run-{os.getpid()}-{time.monotonic_ns()}"
    live.mkdir(parents=True, exist_ok=True)
    for stream in (sys.stdout, sys.stderr):
        stream.flush()
    pipes = [os.pipe() for _ in range(3)]  # done, stdout, stderr
    pid = os.fork()
    if pid == 0:  # the child
        _child(body, live, pipes)
    for r, w in pipes:
        os.close(w)
    try:
        return _wait(pid, [r for r, _ in pipes], live, Path(out_dir), run_timeout,
                     memory_warn, label)
    finally:
        for r, _ in pipes:
            os.close(r)
        shutil.rmtree(live, ignore_errors=True)


def _child(body, live: Path, pipes) -> None:
    code = 1
    try:
        for r, _ in pipes:
            os.close(r)
        _pdeathsig()
        for sig in (signal.SIGTERM, signal.SIGHUP):
            signal.signal(sig, signal.SIG_DFL)
        sys.stdout = open(pipes[1][1], "w", buffering=1, encoding="utf-8",  # noqa: SIM115
                          errors="replace")
        sys.stderr = open(pipes[2][1], "w", buffering=1, encoding="utf-8",  # noqa: SIM115
                          errors="replace")
        live_rows.enable(live)
        code = body()
    except BaseException as exc:  # noqa: BLE001 (body maps its own errors)
        code = 130 if isinstance(exc, KeyboardInterrupt) else 1
    finally:
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except Exception:  # noqa: BLE001
                pass
        try:
            os.write(pipes[0][1], DONE + bytes([code & 0xFF]))
        finally:
            os._exit(code)


def _wait(pid, fds, live, out, run_timeout, memory_warn, label) -> int:
    ctl, *streams = fds
    relay = {streams[0]: (sys.stdout, codecs.getincrementaldecoder("utf-8")("replace")),
             streams[1]: (sys.stderr, codecs.getincrementaldecoder("utf-8")("replace"))}
    said = b""
    open_fds = [ctl, *streams]
    start = time.monotonic()
    warned = False
    try:
        while open_fds:
            # readable: the child's output, its word that it is done, or its death (EOF)
            ready, _, _ = select.select(open_fds, [], [], MEMORY_POLL_S)
            for fd in ready:
                chunk = os.read(fd, 65536)
                if not chunk:
                    open_fds.remove(fd)
                elif fd == ctl:
                    said += chunk
                else:
                    stream, decoder = relay[fd]
                    stream.write(decoder.decode(chunk))
                    stream.flush()
            if run_timeout and time.monotonic() - start > run_timeout:
                _kill(pid)
                snap = live_rows.last(live)
                t = snap.t_last if snap is not None else None
                at = f"{t:.1f} s" if t is not None else "? s (no row recorded yet)"
                return _failed(out, snap, f"timeout after {run_timeout:g} s at t = {at}",
                               label)
            if memory_warn and not warned:
                rss = rss_bytes(pid)
                if rss > memory_warn:
                    warned = True
                    snap = live_rows.last(live)
                    at = (f" at t = {snap.t_last:.1f} s" if snap is not None
                          and snap.t_last is not None else "")
                    print(f"warning: the flight's resident memory is {gb(rss)} GB{at}, past "
                          f"{gb(memory_warn)} GB: an FMU may leak", file=sys.stderr)
        _, status = os.waitpid(pid, 0)
    except BaseException:  # interrupted: the child goes too, what it recorded is kept
        _kill(pid)
        snap = live_rows.last(live)
        if snap is not None and len(snap.time):
            _write_partial(out, snap, "interrupted")
        raise
    if said.startswith(DONE) and os.WIFEXITED(status):
        return os.WEXITSTATUS(status)
    code = -os.WTERMSIG(status) if os.WIFSIGNALED(status) else os.WEXITSTATUS(status)
    snap = live_rows.last(live)
    who = (f"{snap.component} FMU {snap.fmu}" if snap is not None and snap.fmu
           else "an FMU of the flight" if snap is not None else "the flight")
    at = f" at t ≈ {snap.t_last:.1f} s" if snap is not None and snap.t_last is not None else \
        " before its first communication point"
    return _failed(out, snap, f"{who} died with {signal_name(code)}{at}", label)


def _kill(pid: int) -> None:
    try:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
    except (ProcessLookupError, ChildProcessError):
        pass


def _failed(out: Path, snap, reason: str, label: str) -> int:
    files = _write_partial(out, snap, reason)
    print(f"{label}: error: {reason}"
          + (f"; wrote {', '.join(str(f) for f in files)}" if files else ""), file=sys.stderr)
    return 1


def _write_partial(out: Path, snap, reason: str) -> list[Path]:
    """trajectory.csv of the rows the child recorded (the master's column names: the
    contract's aliases are made at the end of a flight that ends) and summary.json."""
    try:
        out.mkdir(parents=True, exist_ok=True)
        files = []
        if snap is not None and len(snap.time):
            traj = out / "trajectory.csv"
            with open(traj, "w", newline="") as fh:
                w = csv.writer(fh)
                w.writerow(["time [s]"] + snap.names)
                for t, row in zip(snap.time, snap.data):
                    w.writerow([repr(float(t))] + [repr(float(x)) for x in row])
            files.append(traj)
        else:  # no row: no trajectory (not an earlier flight's)
            (out / "trajectory.csv").unlink(missing_ok=True)
        summ = out / "summary.json"
        summary = {"status": "failed", "error": reason, "partial": True,
                   "rows": int(len(snap.time)) if snap is not None else 0,
                   "last_time_s": snap.t_last if snap is not None else None}
        summ.write_text(json.dumps(summary, indent=2) + "\n")
        files.append(summ)
        return files
    except OSError as exc:
        print(f"warning: --out {out}: the partial result cannot be written ({exc.strerror})",
              file=sys.stderr)
        return []


__all__ = ["fly_in_child"]
