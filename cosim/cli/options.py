"""Every option that more than one command takes, defined once, and the parent parsers the
commands are made of (argparse's parents=[...]).

OPTIONS says what each option is: its action, default, choices and metavar (model_exchange()
and plant_interface() define the three whose choices and defaults come from the solver's and
the component's modules). Its type and range
come from cosim/cli/args.py's table (the type= here only says "a number" or "a path"). A
command gives an option its own help text where it says something of its own; sweep takes the
flight's options as comma-separated lists (axis=METAVAR: no default, cosim/studies/sweep/runner.py parses
them). A command's --help lists its options in the order of its parents.
"""

from __future__ import annotations

import argparse
from pathlib import Path

FMU_DIR_HELP = "where the project's FMUs are (built there if missing)"
ASSIGNMENT = "COMPONENT.VARIABLE=VALUE"

OPTIONS = {
    "--controller-period": dict(type=float, default=None, metavar="T"),
    "--comm-step": dict(type=float, default=0.1, metavar="H",
                        help="communication step [s] (default 0.1)"),
    "--latency": dict(type=float, default=0.0, metavar="L",
                      help="command latency [s]: the command computed from the sample at t_k is "
                           "applied from t_k + L (a whole multiple of --comm-step, 0 <= L <= "
                           "T_c; default 0)"),
    "--jitter": dict(type=float, default=0.0, metavar="J",
                     help="sample-time jitter [s]: each guidance sample moves by whole plant "
                          "steps drawn uniformly within +-J (default 0)"),
    "--jitter-seed": dict(type=int, default=0, metavar="S", help="seed of the jitter (default 0)"),
    "--scheme": dict(default="gauss-seidel", choices=("gauss-seidel", "jacobi")),
    "--drag-rate": dict(default="observer", choices=("observer", "measured")),
    "--stop-time": dict(type=float, default=1000.0),
    "--set": dict(action="append", default=[], metavar=ASSIGNMENT),
    "--plant": dict(type=Path, metavar="PATH.fmu"),
    "--controller": dict(type=Path, metavar="PATH.fmu"),
    "--ssp": dict(type=Path, metavar="FILE.ssp",
                  help="fly this SSP system (components, connections with "
                       "LinearTransformations, parameter bindings) instead of the built-in "
                       "loop; --set overrides its parameters"),
    "--plant-mapping": dict(type=Path, metavar="FILE.toml",
                            help="connect the --plant FMU through this mapping (its names and "
                                 "units for the contract's, e.g. "
                                 "examples/EntryPlantC.mapping.toml)"),
    "--controller-mapping": dict(type=Path, metavar="FILE.toml",
                                 help="connect the --controller FMU through this mapping (which "
                                      "plant signal feeds each of its inputs, its names and "
                                      "units)"),
    "--fmu-dir": dict(type=Path, default=Path("build/fmu")),
    "--fmus": dict(default="python", choices=("python", "native"),
                   help="the project's pair to fly: python (pythonfmu EntryPlant, DragGuidance; "
                        "default) or native (C: EntryPlantC, DragGuidanceC)"),
    "--out": dict(type=Path),
    "--workers": dict(type=int, default=None),
    "--scheduler": dict(metavar="ADDRESS"),
    "--no-progress": dict(action="store_true"),
    "--no-plot": dict(action="store_true"),
}
_TABLE = object()  # help: the table's


def _parent() -> argparse.ArgumentParser:
    return argparse.ArgumentParser(add_help=False)


def opt(flag: str, help=_TABLE, *, axis: str | None = None, **override):
    """A parent parser with OPTIONS[flag]: its help the table's unless given (None: none);
    axis: sweep's form, a comma-separated list shown as this metavar; override: a command's
    own default or metavar."""
    spec = {"metavar": axis} if axis else dict(OPTIONS[flag])
    if help is not _TABLE:
        spec["help"] = help
    spec.update(override)
    p = _parent()
    p.add_argument(flag, **spec)
    return p


def own(*flags, **spec):
    """A parent parser with an option defined by its caller: one command's own, in its place
    among that command's parents (so in --help), or one whose choices come from its module."""
    p = _parent()
    p.add_argument(*flags, **spec)
    return p


def timing():
    """A flight computer's timing (run, mc; sweep takes lists of the same)."""
    return [opt("--latency"), opt("--jitter"), opt("--jitter-seed")]


def model_exchange():
    """How the master integrates a Model Exchange plant (run, mc, sweep)."""
    from ..components.model_exchange import DEFAULT_SOLVER, METHODS  # noqa: PLC0415

    me = _parent()
    me.add_argument("--me-rtol", type=float, default=DEFAULT_SOLVER.rtol, metavar="TOL",
                    help="a Model Exchange plant: relative tolerance of the master's integrator "
                         f"between communication points (default {DEFAULT_SOLVER.rtol:g})")
    me.add_argument("--me-method", default=DEFAULT_SOLVER.method, choices=METHODS,
                    help="a Model Exchange plant: scipy's Runge-Kutta method (default "
                         f"{DEFAULT_SOLVER.method})")
    return [me, plant_interface()]


def plant_interface():
    """--plant-interface (run, mc, sweep, export-ssp): which interface of a plant FMU that
    has both the master runs (an SSP records the choice as the plant's implementation)."""
    from ..components.fmi2 import INTERFACES  # noqa: PLC0415

    return own("--plant-interface", default="auto", choices=INTERFACES,
               help="a plant FMU with both interfaces (e.g. EntryPlantC): which one the "
                    "master runs; auto (default): co-simulation where the FMU has it; "
                    "model-exchange: the master integrates it (--me-rtol, --me-method)")


def swap(ssp: bool = True):
    """Swapping a component: --ssp (run, mc, sweep), --plant-mapping and --controller-mapping
    (those and export-ssp)."""
    mappings = [opt("--plant-mapping"), opt("--controller-mapping")]
    return [opt("--ssp"), *mappings] if ssp else mappings


__all__ = ["ASSIGNMENT", "FMU_DIR_HELP", "OPTIONS", "model_exchange", "opt", "own",
           "plant_interface", "swap", "timing"]
