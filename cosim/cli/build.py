"""The commands that make the project's files: build (the six FMUs and the master's compiled
loop) and reference (the guidance's reference trajectory table)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from .options import EXIT_FAILED, EXIT_OK
from .options import opt
from ..errors import ConfigurationError
from ..studies.campaign.store import prepare_out_folder
from ..entry import system as entry_system
from ..fmu_src.native import binaries
from ..fmu_src.native.binaries import NO_CROSS_COMPILER, binary_platforms
from ..fmu_src.native.build import ensure_all_native
from ..master.compiled import build_library
from ..controller.reference_design import ReferenceDesignError, make_reference
from ..controller.reference import DATA_FILE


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


def add_reference(sub) -> None:
    sub.add_parser("reference", help="redesign the reference trajectory and write its table",
                   parents=[opt("--out", "file to write (default: the table shipped in the "
                                "guidance FMU)", default=None)])


def cmd_build(args) -> int:

    prepare_out_folder(args.out)

    for path in entry_system.ensure_fmus(args.out, force=True):
        print(path)
    if binaries.cross_compiler() is None:
        print(f"entry-cosim build: note: {NO_CROSS_COMPILER}", file=sys.stderr)
    try:  # EntryPlantC, DragGuidanceC (FMI 2.0) and fmi3/ (FMI 3.0), every platform
        for path in ensure_all_native(args.out, force=True, platforms="all"):
            print(f"{path} ({', '.join(binary_platforms(path))})")

        print(build_library(force=True))  # the master's compiled exchange loop
    except RuntimeError as exc:  # no C compiler, or it failed: say so, keep the Python FMUs
        print(f"entry-cosim build: error: {exc}", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


def cmd_reference(args) -> int:

    out = args.out or DATA_FILE
    if out.is_dir():
        raise ConfigurationError(f"--out {out}: is a folder; give the file to write")
    try:
        ref = make_reference(out)
    except ReferenceDesignError as exc:
        print(f"entry-cosim reference: error: {exc}", file=sys.stderr)
        return EXIT_FAILED
    except OSError as exc:
        raise ConfigurationError(f"--out {out}: cannot be written: {exc.strerror}") from None
    print(json.dumps(ref.meta, indent=2))
    print(f"wrote {out}")
    return EXIT_OK

