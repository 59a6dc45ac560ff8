"""The type and range of the command-line options, in one table (NUMBERS, PATHS), the CLI's
exit codes, and a parser whose errors are one line.

Each option is checked when it is parsed (argparse type= functions raising
ArgumentTypeError): a number's type and range, a file a command reads (it exists, is a
file, is UTF-8 and valid TOML where it must be), a path it writes (not a folder where a
file goes, not a file where a folder goes, no file among its parents). A bad value is then
one line, `entry-cosim COMMAND: error: argument --OPTION: ...`, exit 2, before anything
runs or is written. What needs more than one option (a step count, a whole multiple) is
checked by cosim/entry/experiment.py's check() after parsing, still before anything runs; so is
--me-rtol's range (a float here, its bounds are the solver options').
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

EXIT_OK, EXIT_FAILED, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130  # cosim/cli/main.py's docstring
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
