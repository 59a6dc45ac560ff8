"""The commands that make the project's files: build (the six FMUs and the master's compiled
loop) and reference (the guidance's reference trajectory table)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from .options import EXIT_FAILED, EXIT_OK
from .options import opt, own
from ..errors import ConfigurationError
from ..studies.campaign.store import prepare_out_folder
from ..entry import system as entry_system
from ..fmu_src.native import binaries
from ..fmu_src import progress
from ..fmu_src.native.binaries import NO_CROSS_COMPILER, PLATFORMS, binary_platforms
from ..fmu_src.native.build import ensure_all_native
from ..master.compiled import build_library
from ..controller.reference_design import ReferenceDesignError, make_reference
from ..controller import reference as shipped


def add_build(sub) -> None:
    sub.add_parser("build", help="build the six FMUs: EntryPlant.fmu and DragGuidance.fmu "
                                 "(pythonfmu), EntryPlantC.fmu and DragGuidanceC.fmu (C, FMI "
                                 "2.0) and fmi3/ (C, FMI 3.0), the C ones with binaries for "
                                 "Linux, Windows and macOS",
                   description="Build the six FMUs into --out. The C FMUs carry this machine's "
                               "binary (system C compiler) and, with the ziglang package "
                               "installed (pip install 'entry-cosim[platforms]'), those of "
                               "linux64, win64, darwin64 (FMI 2.0) and x86_64-linux, "
                               "aarch64-linux, x86_64-windows, x86_64-darwin, aarch64-darwin "
                               "(FMI 3.0).",
                   parents=[opt("--out", "folder for the FMUs (default: build/fmu)",
                                default=Path("build/fmu"))])


REFERENCE_OUT = Path("results/reference/reference_trajectory.csv")


def add_reference(sub) -> None:
    sub.add_parser("reference", help="redesign the reference trajectory and write its table",
                   description="Redesign the reference trajectory (controller/"
                               "reference_design.py) and write its table: to --out, or, "
                               "with --update-shipped, over the table the guidance FMUs ship "
                               "(a tracked file; rebuild the FMUs after).",
                   parents=[opt("--out", f"file to write (default {REFERENCE_OUT})",
                                default=None),
                            own("--update-shipped", action="store_true",
                                help="write the table shipped in the guidance FMUs "
                                     "(controller/data/), not a scratch file")])


def cmd_build(args) -> int:
    prepare_out_folder(args.out)

    if binaries.cross_compiler() is None:
        print(f"entry-cosim build: note: {NO_CROSS_COMPILER}", file=sys.stderr)
    else:
        progress.say(f"6 FMUs into {args.out}: the pythonfmu pair, then the C pair for "
                     f"{len(PLATFORMS['2.0'])} platforms (FMI 2.0) and "
                     f"{len(PLATFORMS['3.0'])} (FMI 3.0); a first cross build also compiles "
                     "zig's C runtime of each platform (minutes, once)")
    for path in entry_system.ensure_fmus(args.out, force=True):
        print(path)
    try:  # EntryPlantC, DragGuidanceC (FMI 2.0) and fmi3/ (FMI 3.0), every platform
        for path in ensure_all_native(args.out, force=True, platforms="all"):
            print(f"{path} ({', '.join(binary_platforms(path))})")
        with progress.step("the master's compiled exchange loop (C)"):
            library = build_library(force=True)
        print(library)
    except RuntimeError as exc:  # no C compiler, or it failed: say so, keep the Python FMUs
        print(f"entry-cosim build: error: {exc}", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


def cmd_reference(args) -> int:
    if args.update_shipped and args.out is not None:
        raise ConfigurationError("--out and --update-shipped: give one (--update-shipped "
                                 "writes the shipped table, --out another file)")
    out = shipped.DATA_FILE if args.update_shipped else args.out or REFERENCE_OUT
    if out.is_dir():
        raise ConfigurationError(f"--out {out}: is a folder; give the file to write")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        ref = make_reference(out)
    except ReferenceDesignError as exc:
        print(f"entry-cosim reference: error: {exc}", file=sys.stderr)
        return EXIT_FAILED
    except OSError as exc:
        raise ConfigurationError(f"--out {out}: cannot be written: {exc.strerror}") from None
    print(json.dumps(ref.meta, indent=2))
    print(f"wrote {out}" + (" (the shipped table: `entry-cosim build` ships it in the FMUs)"
                            if args.update_shipped else ""))
    return EXIT_OK

