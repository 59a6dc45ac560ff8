"""entry-cosim: build the FMUs, fly the guided entry (one, a campaign, a sweep), export the loop
as an SSP or one FMU, check an FMU against the contract, regenerate the reference.

Exit codes: 0 success, 1 the co-simulation failed (partial results are still written; a
campaign: no run succeeded, or runs.csv could not be written), 2 bad input (one line naming
it; nothing was run or written), 130 interrupted. One input with several faults (a swapped
FMU against the contract: each difference its mapping must cover) is that line, then one
indented line per fault: the list is what the user acts on, and joined into one line it ran
to 900 characters. The process ends with os._exit after
flushing its output, because a process that loaded a pythonfmu FMU can abort during
interpreter shutdown after correct results; the exit code is therefore always the true one.

The commands live in cli/build.py (build, reference), cli/fly.py (run, mc, sweep) and
cli/interop.py (export-ssp, check, export-fmu); the options they share in cli/options.py,
every option's type and range in cli/options.py.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading

from . import build as cli_build, fly as cli_fly, interop as interop_cli
from .options import EXIT_FAILED, EXIT_INTERRUPTED, EXIT_OK, EXIT_USAGE, OneLineParser, apply_types
from ..errors import ConfigurationError, EntryCosimError, FmuLoadError
from ..fmu_src import progress

# command -> (its parser, its handler), in the order --help lists them
COMMANDS = {
    "build": (cli_build.add_build, cli_build.cmd_build),
    "run": (cli_fly.add_run, cli_fly.cmd_run),
    "export-ssp": (interop_cli.add_export_ssp, interop_cli.cmd_export_ssp),
    "check": (interop_cli.add_check, interop_cli.cmd_check),
    "export-fmu": (interop_cli.add_export_fmu, interop_cli.cmd_export_fmu),
    "mc": (cli_fly.add_mc, cli_fly.cmd_mc),
    "sweep": (cli_fly.add_sweep, cli_fly.cmd_sweep),
    "reference": (cli_build.add_reference, cli_build.cmd_reference),
}


def _parser() -> argparse.ArgumentParser:
    p = OneLineParser(
        prog="entry-cosim", formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="exit codes: 0 done (mc: every run on disk, at least one succeeded; its last "
               "line counts the\nfailed ones); 1 it ran and failed (a flight, every run of a "
               "campaign, runs.csv unwritable\nmid-campaign: --resume completes it); 2 bad "
               "input, one line naming it (several faults of one input: one indented line\neach "
               "after it), nothing run or written; 130 interrupted",
        description="Mars-entry drag-tracking guidance (ISS law + high-gain observer) as FMI "
                    "co-simulation FMUs (pythonfmu FMI 2.0; native C FMI 2.0 and 3.0): an "
                    "entry-plant FMU, a guidance FMU and an fmpy master.")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for add_parser, _handler in COMMANDS.values():
        add_parser(sub)
    apply_types(p)  # every option's type and range (cosim/cli/options.py)
    return p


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


def run_cli(argv=None) -> int:
    """Parse and run; returns the exit code (no os._exit: usable from tests)."""
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse already printed its message
        return EXIT_USAGE if exc.code else EXIT_OK
    handler = COMMANDS[args.command][1]
    # what a long build does, as it goes: `build` on stdout (what it makes is its output),
    # the others on stderr when they build the FMUs they fly (fmu_src/progress.py)
    stream = sys.stdout if args.command == "build" else sys.stderr
    interrupts = _Interrupts()
    try:
        with interrupts, progress.reporting(stream, f"entry-cosim {args.command}"):
            code = handler(args)
        if interrupts.seen and code != EXIT_OK:  # the failure was the user's Ctrl-C
            print("interrupted", file=sys.stderr)
            return EXIT_INTERRUPTED
        return code
    except (ConfigurationError, FmuLoadError) as exc:
        print(f"entry-cosim {args.command}: error: {_lines(exc)}", file=sys.stderr)
        return EXIT_USAGE
    except EntryCosimError as exc:
        if interrupts.seen:  # the failure was the user's Ctrl-C
            print("interrupted", file=sys.stderr)
            return EXIT_INTERRUPTED
        print(f"entry-cosim {args.command}: error: {_lines(exc)}", file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except OSError as exc:  # a file the command reads or writes, named by the OS
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"entry-cosim {args.command}: error: {where}{exc.strerror or exc}",
              file=sys.stderr)
        return EXIT_USAGE if exc.filename else EXIT_FAILED
    except Exception as exc:  # a bug: one line, the traceback on request
        if os.environ.get("ENTRY_COSIM_DEBUG") == "1":
            raise
        text = str(exc).replace("\n", " | ")[:300]
        print(f"entry-cosim {args.command}: internal error: {type(exc).__name__}: {text} "
              "(please report it; ENTRY_COSIM_DEBUG=1 shows the traceback)", file=sys.stderr)
        return EXIT_FAILED


def _lines(exc: Exception) -> str:
    """The message's first line as it is; each further line (a fault of the thing the first
    names) indented by two spaces, blank ones dropped."""
    first, *rest = str(exc).splitlines() or [""]
    return "\n".join([first, *("  " + line.strip() for line in rest if line.strip())])


def main(argv=None) -> None:
    try:
        code = run_cli(argv)
    except BrokenPipeError:  # e.g. piped into head: the reader has gone, not an error
        code = EXIT_OK
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except BrokenPipeError:
            pass
    os._exit(code)


if __name__ == "__main__":
    main()
