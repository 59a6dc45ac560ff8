"""How a command ends: the project's errors, Ctrl-C and the termination signals as exit codes,
each said in one line (run_cli for every command; entry-cosim run's flight child too).

SIGTERM and SIGHUP are raised in the main thread as Terminated, a KeyboardInterrupt, where
Ctrl-C's is: a command ends the same way (its cluster closed, its workers and children
gone, the rows on disk kept, a campaign resumable), with exit 143 instead of 130.
"""

from __future__ import annotations

import os
import signal
import sys
import threading

from ..errors import ConfigurationError, EntryCosimError, FmuLoadError
from .options import EXIT_FAILED, EXIT_INTERRUPTED, EXIT_OK, EXIT_TERMINATED, EXIT_USAGE

TERMINATING = (signal.SIGTERM, signal.SIGHUP)


class Terminated(KeyboardInterrupt):
    """SIGTERM or SIGHUP, raised in the main thread where Ctrl-C's KeyboardInterrupt is, so
    that a command ends the same way: its cluster closed, its workers and children gone, the
    rows on disk kept (a campaign resumes), exit 143."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def _terminate(signum, frame):
    for sig in TERMINATING:  # once: the command is already ending
        signal.signal(sig, signal.SIG_IGN)
    raise Terminated(signum)


def _catch_termination() -> None:
    for sig in TERMINATING:
        try:
            signal.signal(sig, _terminate)
        except (OSError, ValueError):
            pass


class _Interrupts:
    """Ctrl-C seen while a command ran. A pythonfmu FMU runs its Python in this interpreter:
    the KeyboardInterrupt raised inside its doStep or setReal is caught by pythonfmu and
    comes back as fmi2Fatal, a failed flight; the command's failure after a Ctrl-C is the
    interrupt (exit 130), whatever the FMU made of it."""

    def __init__(self):
        self.seen = False
        self._before = None

    def _on_sigint(self, signum, frame):
        self.seen = True
        raise KeyboardInterrupt

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self._before = signal.getsignal(signal.SIGINT)
            if self._before is signal.default_int_handler:  # not when a caller set its own
                signal.signal(signal.SIGINT, self._on_sigint)
            else:
                self._before = None
        return self

    def __exit__(self, *exc):
        if self._before is not None:
            signal.signal(signal.SIGINT, self._before)
        return False


def lines(exc: Exception) -> str:
    """The message's first line as it is; each further line (a fault of the thing the first
    names) indented by two spaces, blank ones dropped."""
    first, *rest = str(exc).splitlines() or [""]
    return "\n".join([first, *("  " + line.strip() for line in rest if line.strip())])


def guarded(command: str, handler, *args) -> int:
    """handler(*args) with the project's errors as exit codes, each said once (what run_cli
    does for every command; entry-cosim run's flight child does it too): the message's first
    line, then one indented line per fault of it."""
    interrupts = _Interrupts()
    try:
        with interrupts:
            code = handler(*args)
        if interrupts.seen and code != EXIT_OK:  # the failure was the user's Ctrl-C
            print("interrupted", file=sys.stderr)
            return EXIT_INTERRUPTED
        return code
    except (ConfigurationError, FmuLoadError) as exc:
        print(f"entry-cosim {command}: error: {lines(exc)}", file=sys.stderr)
        return EXIT_USAGE
    except EntryCosimError as exc:
        if interrupts.seen:  # the failure was the user's Ctrl-C
            print("interrupted", file=sys.stderr)
            return EXIT_INTERRUPTED
        print(f"entry-cosim {command}: error: {lines(exc)}", file=sys.stderr)
        return EXIT_FAILED
    except Terminated as exc:
        print(f"terminated ({signal.Signals(exc.signum).name})", file=sys.stderr)
        return EXIT_TERMINATED
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except OSError as exc:  # a file the command reads or writes, named by the OS
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"entry-cosim {command}: error: {where}{exc.strerror or exc}",
              file=sys.stderr)
        return EXIT_USAGE if exc.filename else EXIT_FAILED
    except Exception as exc:  # a bug: one line, the traceback on request
        if os.environ.get("ENTRY_COSIM_DEBUG") == "1":
            raise
        text = str(exc).replace("\n", " | ")[:300]
        print(f"entry-cosim {command}: internal error: {type(exc).__name__}: {text} "
              "(please report it; ENTRY_COSIM_DEBUG=1 shows the traceback)", file=sys.stderr)
        return EXIT_FAILED


class termination_caught:  # noqa: N801 (a context manager named for what it brackets)
    """with termination_caught(): SIGTERM and SIGHUP raise Terminated inside (main thread
    only); the handlers before are put back after."""

    def __enter__(self):
        self.main = threading.current_thread() is threading.main_thread()
        if self.main:
            self.previous = {sig: signal.getsignal(sig) for sig in TERMINATING}
            _catch_termination()
        return self

    def __exit__(self, *exc):
        if self.main:
            for sig, handler in self.previous.items():
                signal.signal(sig, handler)


__all__ = ["TERMINATING", "Terminated", "guarded", "lines", "termination_caught"]
