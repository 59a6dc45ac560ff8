"""Another co-simulation master run on an SSP in a child process: what libcosim.py and
ecos.py share.

The other master runs in `python -m entry_cosim.<module>`: it and fmpy would otherwise both
load the same pythonfmu FMUs into one interpreter, and a process that loaded a pythonfmu FMU
must end with os._exit (child_main does). The child writes its samples as JSON
(write_samples), which run_child reads back into an ExternalResult.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ..errors import ConfigurationError
import traceback


@dataclass
class ExternalResult:
    time: np.ndarray  # [s] communication points t_0 .. t_n
    columns: dict[str, np.ndarray]  # "component.variable" -> values at those points
    wall_time: float  # [s] of the run itself (loading excluded)
    load_time: float  # [s] of loading the SSP and setting up the recording

    def __getitem__(self, key):
        return self.columns[key]


def existing_ssp(ssp: str | Path) -> Path:
    """The SSP's absolute path; ConfigurationError if there is no such file."""
    ssp = Path(ssp).resolve()
    if not ssp.exists():
        raise ConfigurationError(f"{ssp}: no such SSP")
    return ssp


def child_environment(env: dict[str, str] | None = None) -> dict[str, str]:
    """env (default os.environ) with this package's folder first on PYTHONPATH."""
    env = dict(os.environ if env is None else env)
    root = Path(__file__).resolve().parents[2]
    env["PYTHONPATH"] = os.pathsep.join(
        [str(root)] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    return env


def run_child(module: str, args: Callable[[Path], list[str]], ssp: Path, master: str,
              error: type, timeout: float, env: dict[str, str] | None = None,
              in_folder: bool = False) -> ExternalResult:
    """Run `python -m entry_cosim.<module> *args(result file)` (in the temporary folder when
    in_folder) and read the samples it wrote; error(message) carrying the child's own
    message when it fails or writes nothing."""
    with tempfile.TemporaryDirectory(prefix=f"{module.rsplit('.', 1)[-1]}_") as tmp:
        out = Path(tmp) / "result.json"
        proc = subprocess.run([sys.executable, "-m", f"entry_cosim.{module}", *args(out)],
                              check=False, capture_output=True, text=True, timeout=timeout,
                              env=child_environment() if env is None else env,
                              cwd=tmp if in_folder else None)
        if proc.returncode != 0 or not out.is_file():
            raise error(f"{master} run of {ssp.name} failed (exit {proc.returncode}):\n"
                        + (proc.stderr.strip() or proc.stdout.strip()))
        data = json.loads(out.read_text())
    return ExternalResult(np.array(data["time"]), {k: np.array(v) for k, v in
                                                   data["columns"].items()},
                          data["wall_time"], data["load_time"])


def write_samples(out: str | Path, times, columns, wall_time: float, load_time: float) -> None:
    """The child's result file, as run_child reads it."""
    with open(out, "w") as fh:
        json.dump({"time": times, "columns": columns, "wall_time": wall_time,
                   "load_time": load_time}, fh)


def child_main(child: Callable[[], int], master: str) -> None:
    """Run the child's work, report a failure on stderr, then end without the interpreter's
    finalization (os._exit) with its exit code."""
    try:
        code = child()
    except Exception as exc:  # report, then end without the interpreter's finalization

        traceback.print_exc()
        print(f"{master} run failed: {exc}", file=sys.stderr)
        code = 1
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


__all__ = ["ExternalResult", "child_environment", "child_main", "existing_ssp", "run_child",
           "write_samples"]
