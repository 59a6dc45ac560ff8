"""Run an SSP in Ecos (the `ecospy` package: a C++ co-simulation master, FMI 1.0/2.0/3.0).

Like cosim/system/libcosim.py, Ecos runs in a child process (`python -m
entry_cosim.system.ecos`, through cosim/system/external.py): besides the reasons given there, its
library needs `libtbb.so.12` (the `tbb` package puts it in the environment's lib/ folder,
which is not on the loader's path), so the child gets that folder on LD_LIBRARY_PATH.

The child does what the ecospy documentation does: `EcosSimulation(ssp_path=..., step_size=h)`,
`init(parameter_set=NAME)` (Ecos applies an SSP's parameter values only as the named set
chosen here; our SSPs name every component's set PARAMETER_SET), then `step(1)` per
communication point, reading the requested variables (`get_real("component::variable")`)
after each, until the stop variable is nonzero (the plant's `termination`: the SSP's stop is
our own annotation, which Ecos does not read) or `steps` steps are done.
"""

from __future__ import annotations

import json
import os
import sys
import sysconfig
from pathlib import Path

from ..master.algorithm import comm_step_problem
from ..errors import ConfigurationError, EntryCosimError
from .external import ExternalResult, child_environment, child_main, existing_ssp, run_child, write_samples
from .ssp import PARAMETER_SET
import time


class EcosError(EntryCosimError, RuntimeError):
    """Ecos could not load or run the system; the message carries its own."""


def tbb_library_dir() -> Path | None:
    """The folder that holds libtbb.so.12 (the tbb package's), None if not found."""
    candidates = [Path(sys.prefix) / "lib", Path(sys.base_prefix) / "lib"]
    libdir = sysconfig.get_config_var("LIBDIR")
    if libdir:
        candidates.append(Path(libdir))
    for purelib in {sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]}:
        candidates.append(Path(purelib).parent.parent)  # site-packages/../../ = lib/
    return next((d for d in candidates if (d / "libtbb.so.12").is_file()), None)


def ecos_environment() -> dict[str, str]:
    """os.environ with the tbb folder first on LD_LIBRARY_PATH (and this package first on
    PYTHONPATH)."""
    env = child_environment()
    tbb = tbb_library_dir()
    if tbb is not None:
        env["LD_LIBRARY_PATH"] = os.pathsep.join(
            [str(tbb)] + [p for p in env.get("LD_LIBRARY_PATH", "").split(os.pathsep) if p])
    return env


def run_ecos(ssp: str | Path, comm_step: float, steps: int, variables: list[str],
             stop: str | None = None, parameter_set: str | None = PARAMETER_SET,
             timeout: float = 600.0) -> ExternalResult:
    """Run ssp in Ecos for up to `steps` communication steps of comm_step [s], ending at the
    first communication point where the Integer `stop` ("component.variable") is nonzero;
    returns the values of variables ("component.variable", Real or Integer) at t_0 .. t_n."""
    ssp = existing_ssp(ssp)
    if comm_step_problem(comm_step) is not None:
        raise ConfigurationError(comm_step_problem(comm_step))

    def args(out):
        return [json.dumps({"ssp": str(ssp), "comm_step": comm_step, "steps": int(steps),
                            "variables": list(variables), "stop": stop,
                            "parameter_set": parameter_set, "out": str(out)})]
    return run_child("system.ecos", args, ssp, "Ecos", EcosError, timeout, env=ecos_environment(),
                     in_folder=True)


def _child(spec: dict) -> int:

    from ecospy import EcosLib, EcosSimulation  # optional: ecospy (the benchmark extra)

    EcosLib.set_log_level(os.environ.get("ENTRY_COSIM_ECOS_LOG", "err"))
    t_load = time.perf_counter()
    sim = EcosSimulation(ssp_path=spec["ssp"], step_size=spec["comm_step"])
    if sim.init(parameter_set=spec["parameter_set"]) is False:
        print(f"Ecos could not initialize {spec['ssp']}: {EcosLib.get_last_error()}",
              file=sys.stderr)
        return 1
    readers = {}
    for full in spec["variables"]:
        comp, _, var = full.partition(".")
        ident = f"{comp}::{var}"
        try:
            sim.get_real(ident)
            readers[full] = (sim.get_real, ident)
        except Exception:  # not a Real: an Integer (the termination flag)
            try:
                sim.get_integer(ident)
                readers[full] = (sim.get_integer, ident)
            except Exception:
                print(f"{full}: Ecos has no Real or Integer variable {ident!r}", file=sys.stderr)
                return 1
    stop = None if spec["stop"] is None else "::".join(spec["stop"].split(".", 1))
    load_time = time.perf_counter() - t_load
    columns = {k: [] for k in readers}
    times = []

    def record():
        times.append(sim.get_time())
        for k, (get, ident) in readers.items():
            columns[k].append(float(get(ident)))

    t_run = time.perf_counter()
    record()
    for _ in range(spec["steps"]):
        if stop is not None and sim.get_integer(stop) != 0:
            break
        sim.step(1)
        record()
    wall = time.perf_counter() - t_run
    sim.terminate()
    write_samples(spec["out"], times, columns, wall, load_time)
    return 0


def _main() -> None:
    child_main(lambda: _child(json.loads(sys.argv[1])), "Ecos")


if __name__ == "__main__":
    _main()
