"""The command-line options: their type and range in one table (NUMBERS, PATHS), the CLI's
exit codes and a parser whose errors are one line, and every option that more than one
command takes, defined once, with the parent parsers the commands are made of.


Each option is checked when it is parsed (argparse type= functions raising
ArgumentTypeError): a number's type and range, a file a command reads (it exists, is a
file, is UTF-8 and valid TOML where it must be), a path it writes (not a folder where a
file goes, not a file where a folder goes, no file among its parents). A bad value is then
one line, `entry-cosim COMMAND: error: argument --OPTION: ...`, exit 2, before anything
runs or is written. What needs more than one option (a step count, a whole multiple) is
checked by cosim/entry/experiment.py's check() after parsing, still before anything runs; so is
--me-rtol's range (a float here, its bounds are the solver options').


OPTIONS says what each option is: its action, default, choices and metavar (model_exchange()
and plant_interface() define the three whose choices and defaults come from the solver's and
the component's modules). Its type and range
come from NUMBERS and PATHS above (the type= here only says "a number" or "a path"). A
command gives an option its own help text where it says something of its own; sweep takes the
flight's options as comma-separated lists (axis=METAVAR: no default, cosim/studies/sweep/runner.py parses
them). A command's --help lists its options in the order of its parents.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import tempfile
import tomllib
from pathlib import Path
from ..components.platforms import binary_problem
from ..components.model_exchange import DEFAULT_SOLVER, METHODS
from ..components.component import INTERFACES

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130  # cosim/cli/main.py's docstring
EXIT_TERMINATED = 143  # SIGTERM / SIGHUP: 128 + SIGTERM, what a shell reports (cli/outcome.py)
MAX_WORKERS = 256


class OneLineParser(argparse.ArgumentParser):
    """argparse with its error as a single line (no usage block): the option and why."""

    def error(self, message: str):
        sys.stderr.write(f"{self.prog}: error: {message} (see {self.prog} --help)\n")
        sys.exit(EXIT_USAGE)


def number(low: float | None = None, high: float | None = None, *, low_open: bool = False,
           what: str = "a number", unit: str = ""):
    """A finite float in [low, high] ((low, high] with low_open)."""
    suffix = f" {unit}" if unit else ""

    def parse(text: str) -> float:
        try:
            x = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        bound = []
        if low is not None:
            bound.append(f"{'>' if low_open else '>='} {low:g}{suffix}")
        if high is not None:
            bound.append(f"<= {high:g}{suffix}")
        ok = math.isfinite(x) and (low is None or (x > low if low_open else x >= low)) and (
            high is None or x <= high)
        if not ok:
            raise argparse.ArgumentTypeError(
                f"{text}: must be {what}, finite" + (", " + " and ".join(bound) if bound else ""))
        return x

    return parse


def whole(low: int = 0, high: int | None = None, what: str = "a whole number"):
    def parse(text: str) -> int:
        try:
            n = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
        if n < low or (high is not None and n > high):
            rng = f">= {low}" + (f" and <= {high}" if high is not None else "")
            raise argparse.ArgumentTypeError(f"{text}: must be {what} {rng}")
        return n

    return parse


def input_file(kind: str = "", folder_ok: bool = False, loads: bool = False):
    """A file the command reads: it exists and is a file (or a folder, if folder_ok); kind
    'toml': UTF-8 text that parses as TOML; 'fmu' or 'ssp': a zip archive; loads (an FMU the
    command runs): with a binary this machine can load."""

    def parse(text: str) -> Path:
        path = Path(text)
        if not path.exists():
            raise argparse.ArgumentTypeError(f"{text}: no such file")
        if path.is_dir():
            if folder_ok:
                return path
            raise argparse.ArgumentTypeError(f"{text}: is a folder; give a file")
        try:
            with open(path, "rb") as fh:
                data = fh.read() if kind == "toml" else fh.read(4)
        except OSError as exc:
            raise argparse.ArgumentTypeError(f"{text}: cannot be read ({exc.strerror})") from None
        if kind == "toml":
            try:
                tomllib.loads(data.decode("utf-8"))
            except UnicodeDecodeError as exc:
                raise argparse.ArgumentTypeError(
                    f"{text}: is not UTF-8 text (byte {exc.start})") from None
            except tomllib.TOMLDecodeError as exc:
                raise argparse.ArgumentTypeError(f"{text}: not valid TOML: {exc}") from None
        elif kind in ("fmu", "ssp") and not data.startswith(b"PK"):
            raise argparse.ArgumentTypeError(
                f"{text}: is not an {kind.upper()} (an {kind.upper()} is a zip archive)")
        if loads and (problem := binary_problem(path)) is not None:
            raise argparse.ArgumentTypeError(f"{text}: {problem}")
        return path

    return parse


def _first_existing(path: Path) -> Path:
    p = path  # as the user wrote it (relative stays relative, for the message)
    while not p.exists() and p != p.parent:
        p = p.parent
    return p


def output_folder(text: str) -> Path:
    """A folder the command writes into (created if missing)."""
    path = Path(text)
    if path.exists() and not path.is_dir():
        raise argparse.ArgumentTypeError(f"{text}: is a file; give a folder")
    _writable_ancestor(text, path)
    return path


def output_file(text: str) -> Path:
    """A file the command writes (its folder created if missing)."""
    path = Path(text)
    if path.is_dir():
        raise argparse.ArgumentTypeError(f"{text}: is a folder; give the file to write")
    if text.endswith(os.sep):
        raise argparse.ArgumentTypeError(f"{text}: names a folder; give the file to write")
    _writable_ancestor(text, path.parent)
    return path


def _writable_ancestor(text: str, folder: Path) -> None:
    base = _first_existing(folder)
    if not base.is_dir():
        raise argparse.ArgumentTypeError(f"{text}: {base} is a file, not a folder")
    try:  # a real probe (permission bits say nothing for root, or on a read-only mount)
        tempfile.TemporaryFile(dir=base).close()
    except OSError as exc:
        raise argparse.ArgumentTypeError(
            f"{text}: cannot be written ({base}: {exc.strerror or exc})") from None


SECONDS = dict(unit="s")
# dest -> type, for options parsed as float or int (sweep's take lists: cosim/studies/sweep/runner.py)
NUMBERS = {
    "comm_step": number(0.0, low_open=True, what="a communication step", **SECONDS),
    "controller_period": number(0.0, low_open=True, what="a sample period", **SECONDS),
    "latency": number(0.0, what="a latency", **SECONDS),
    "jitter": number(0.0, what="a jitter", **SECONDS),
    "stop_time": number(0.0, low_open=True, what="a stop time", **SECONDS),
    "jitter_seed": whole(0, what="a seed"),
    "runs": whole(1, what="a number of runs"),
    "seed": whole(0, what="a seed"),
    "workers": whole(0, MAX_WORKERS, what="a number of worker processes"),
}
# dest -> type, for options parsed as paths
PATHS = {
    "plant": input_file("fmu"),
    "controller": input_file("fmu"),
    "fmu": input_file("fmu"),
    "ssp": input_file("ssp", folder_ok=True),
    "dispersions": input_file("toml"),
    "plant_mapping": input_file("toml"),
    "controller_mapping": input_file("toml"),
    "mapping": input_file("toml"),
    "suggest_mapping": output_file,
    "fmu_dir": output_folder,
}
OUT_IS_A_FILE = {"export-ssp", "export-fmu", "reference"}  # --out/OUT of the others: a folder
LOADS_FMUS = {"run", "mc", "sweep"}  # commands that run their --plant/--controller here


def apply_types(parser: argparse.ArgumentParser) -> None:
    """Give every subcommand's options their type and range from the tables above."""
    for action in parser._actions:
        if not isinstance(action, argparse._SubParsersAction):
            continue
        for name, sub in action.choices.items():
            for a in sub._actions:
                if a.type in (float, int) and a.dest in NUMBERS:
                    a.type = NUMBERS[a.dest]
                elif a.type is Path and a.dest == "out":
                    a.type = output_file if name in OUT_IS_A_FILE else output_folder
                elif a.type is Path and a.dest in ("plant", "controller") and name in LOADS_FMUS:
                    a.type = input_file("fmu", loads=True)
                elif a.type is Path and a.dest in PATHS:
                    a.type = PATHS[a.dest]


FMU_DIR_HELP = "where the project's FMUs are (built there if missing)"
ASSIGNMENT = "COMPONENT.VARIABLE=VALUE"

OPTIONS = {
    "--controller-period": dict(type=float, default=None, metavar="T",
                                help="guidance sample period T_c [s], a whole multiple of "
                                     "--comm-step (default: the communication step)"),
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
    "--scheme": dict(default="gauss-seidel", choices=("gauss-seidel", "jacobi"),
                     help="coupling: gauss-seidel (zero-delay loop, default) or jacobi (the "
                          "command one step late)"),
    "--drag-rate": dict(default="observer", choices=("observer", "measured"),
                        help="drag rate fed to the law: the observer's estimate (default) or "
                             "the plant's measured one"),
    "--stop-time": dict(type=float, default=1000.0, metavar="S",
                        help="give up a flight that has not ended by then [s] (default 1000)"),
    "--set": dict(action="append", default=[], metavar=ASSIGNMENT,
                  help="set an FMU parameter, e.g. plant.density_factor=1.1 (repeatable)"),
    "--interface": dict(action="append", default=[], metavar="COMPONENT=INTERFACE",
                        help="an SSP component's interface, co-simulation or model-exchange, "
                             "over its SSD implementation (a generic --ssp run; repeatable)"),
    "--plant": dict(type=Path, metavar="PATH.fmu",
                    help="fly this plant FMU instead of the project's (with --plant-mapping "
                         "where its names or units differ from the contract's)"),
    "--controller": dict(type=Path, metavar="PATH.fmu",
                         help="fly this guidance FMU instead of the project's (with "
                              "--controller-mapping where it differs from the contract)"),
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
    "--fmu-dir": dict(type=Path, default=Path("build/fmu"), metavar="DIR",
                      help="where the project's FMUs are, built there if missing or stale "
                           "(default build/fmu)"),
    "--fmus": dict(default="python", choices=("python", "native"),
                   help="the project's pair to fly: python (pythonfmu EntryPlant, DragGuidance; "
                        "default) or native (C: EntryPlantC, DragGuidanceC)"),
    "--out": dict(type=Path, help="output folder"),
    "--workers": dict(type=int, default=None, metavar="N",
                      help="Dask worker processes on this machine (default: the number of "
                           "cores; 0: in this process)"),
    "--scheduler": dict(metavar="ADDRESS",
                        help="run on an existing Dask cluster, e.g. tcp://10.0.0.5:8786"),
    "--no-progress": dict(action="store_true", help="no progress bar"),
    "--no-plot": dict(action="store_true", help="no figures"),
}
_TABLE = object()  # help: the table's


def _parent() -> argparse.ArgumentParser:
    return argparse.ArgumentParser(add_help=False)


class _Given(argparse.Action):
    """argparse's store, noting that the option was given (args.given_options: the dests),
    so that a command can tell a value typed from its default (a generic SSP's stop time:
    the command line's, else the SSD's: cosim/cli/interop.py)."""

    def __call__(self, parser, namespace, values, option_string=None):
        setattr(namespace, self.dest, values)
        given = set(getattr(namespace, "given_options", None) or ())
        namespace.given_options = given | {self.dest}


def opt(flag: str, help=_TABLE, *, axis: str | None = None, **override):
    """A parent parser with OPTIONS[flag]: its help the table's unless given (None: none);
    axis: sweep's form, a comma-separated list shown as this metavar; override: a command's
    own default or metavar."""
    spec = {"metavar": axis} if axis else dict(OPTIONS[flag])
    if help is not _TABLE:
        spec["help"] = help
    spec.update(override)
    spec.setdefault("action", _Given)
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

    me = _parent()
    me.add_argument("--me-rtol", type=float, default=DEFAULT_SOLVER.rtol, metavar="TOL",
                    help="a Model Exchange plant: relative tolerance of the master's integrator "
                         f"between communication points (default {DEFAULT_SOLVER.rtol:g})")
    me.add_argument("--me-method", default=DEFAULT_SOLVER.method, choices=METHODS,
                    help="a Model Exchange plant: scipy's Runge-Kutta method (default "
                         f"{DEFAULT_SOLVER.method})")
    return [me, plant_interface(runs=True)]


def plant_interface(runs: bool = False):
    """--plant-interface: which interface of a plant FMU that has both the master runs
    (runs=True: run, mc, sweep, which take --me-rtol and --me-method), or the SSP records as
    the plant's implementation (export-ssp)."""
    if runs:
        text = ("a plant FMU with both interfaces (e.g. EntryPlantC): which one the master "
                "runs; auto (default): co-simulation where the FMU has it; model-exchange: "
                "the master integrates it (--me-rtol, --me-method)")
    else:
        text = ("a plant FMU with both interfaces (e.g. EntryPlantC): which one the SSP "
                "records as the plant's implementation, for the master that flies it; auto "
                "(default): co-simulation where the FMU has it; model-exchange: the master "
                "that flies the SSP integrates it")
    return own("--plant-interface", default="auto", choices=INTERFACES, help=text)


def swap(ssp: bool = True):
    """Swapping a component: --ssp (run, mc, sweep), --plant-mapping and --controller-mapping
    (those and export-ssp)."""
    mappings = [opt("--plant-mapping"), opt("--controller-mapping")]
    return [opt("--ssp"), *mappings] if ssp else mappings


__all__ = ["ASSIGNMENT", "FMU_DIR_HELP", "OPTIONS", "model_exchange", "opt", "own",
           "plant_interface", "swap", "timing"]
