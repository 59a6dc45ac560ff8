"""entry-cosim: build the FMUs, fly the guided entry (one, a campaign, a sweep), export the loop
as an SSP or one FMU, check an FMU against the contract, regenerate the reference.

Exit codes: 0 success, 1 the co-simulation failed (partial results are still written; a
campaign: no run succeeded, or runs.csv could not be written), 2 bad input (one line naming
it; nothing was run or written), 130 interrupted (Ctrl-C), 143 terminated (SIGTERM,
SIGHUP: ended as Ctrl-C ends it; cli/outcome.py). One input with several faults (a swapped
FMU against the contract: each difference its mapping must cover) is that line, then one
indented line per fault: the list is what the user acts on, and joined into one line it ran
to 900 characters. The process ends with os._exit after
flushing its output, because a process that loaded a pythonfmu FMU can abort during
interpreter shutdown after correct results; the exit code is therefore always the true one.

The commands live in cli/build.py (build, reference), cli/fly.py (run, mc, sweep) and
cli/interop.py (export-ssp, check, export-fmu); the options they share, with every option's
type and range, in cli/options.py; how a command's outcome becomes its exit code in
cli/outcome.py.
"""

from __future__ import annotations

import argparse
import os
import sys

from . import build as cli_build, fly as cli_fly, interop as interop_cli
from ..components import scratch
from ..fmu_src import progress
from .options import (EXIT_FAILED, EXIT_INTERRUPTED, EXIT_OK, EXIT_TERMINATED, EXIT_USAGE,
                      OneLineParser, apply_types)
from .outcome import guarded, termination_caught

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
               "after it), nothing run or written; 130 interrupted (Ctrl-C); 143 terminated\n"
               "(SIGTERM, SIGHUP)",
        description="Mars-entry drag-tracking guidance (ISS law + high-gain observer) as FMI "
                    "co-simulation FMUs (pythonfmu FMI 2.0; native C FMI 2.0 and 3.0): an "
                    "entry-plant FMU, a guidance FMU and an fmpy master.")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for add_parser, _handler in COMMANDS.values():
        add_parser(sub)
    apply_types(p)  # every option's type and range (cosim/cli/options.py)
    return p


def run_cli(argv=None) -> int:
    """Parse and run; returns the exit code (no os._exit: usable from tests)."""
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse already printed its message
        return EXIT_USAGE if exc.code else EXIT_OK
    # what a long build does, as it goes: `build` on stdout (what it makes is its output),
    # the others on stderr when they build the FMUs they fly (fmu_src/progress.py)
    stream = sys.stdout if args.command == "build" else sys.stderr
    with termination_caught(), progress.reporting(stream, f"entry-cosim {args.command}"):
        # SIGTERM, SIGHUP: ended as Ctrl-C ends it, exit 143
        return guarded(args.command, COMMANDS[args.command][1], args)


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
    scratch.remove_own()  # os._exit runs no exit handler
    os._exit(code)


__all__ = ["COMMANDS", "EXIT_FAILED", "EXIT_INTERRUPTED", "EXIT_OK", "EXIT_TERMINATED",
           "EXIT_USAGE", "main", "run_cli"]


if __name__ == "__main__":
    main()
