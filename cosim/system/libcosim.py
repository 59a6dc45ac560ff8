"""Run an SSP in libcosim (the Open Simulation Platform's C++ master, via libcosimpy).

libcosim runs in a child process (`python -m entry_cosim.system.libcosim`; cosim/system/external.py
says why and does the part Ecos shares). The child loads the SSP with
`CosimExecution.from_ssp_file` (which applies its ParameterBindings and
LinearTransformations; by default each component's first parameter set, which is every value
our SSPs bind), records the requested outputs with a time-series observer, runs a fixed
number of steps of its fixed-step algorithm (Jacobi), or with `stop` one step at a time until
that Integer output is nonzero (the plant's termination: libcosim does not read our SSP's stop
annotation), and writes the samples as JSON.

Time in libcosim is int64 nanoseconds; the step must be a whole number of nanoseconds.
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

from ..errors import ConfigurationError, EntryCosimError
from .external import ExternalResult, child_main, existing_ssp, run_child, write_samples

NS = 1_000_000_000


class LibcosimError(EntryCosimError, RuntimeError):
    """libcosim could not load or run the system; the message carries its own."""


def step_ns(comm_step: float) -> int:
    ns = round(comm_step * NS)
    if ns <= 0 or abs(ns - comm_step * NS) > 1e-3:
        raise ConfigurationError(f"comm_step = {comm_step}: libcosim needs a whole number of "
                                 "nanoseconds > 0")
    return ns


def run_libcosim(ssp: str | Path, comm_step: float, steps: int, variables: list[str],
                 timeout: float = 600.0, stop: str | None = None) -> ExternalResult:
    """Run ssp for `steps` communication steps of comm_step [s] in libcosim and return the
    values of variables ("component.variable", Real or Integer outputs) at t_0 .. t_steps;
    with stop ("component.variable", an Integer output), end at the first communication
    point where it is nonzero (at most `steps` steps)."""
    ssp = existing_ssp(ssp)
    step_ns(comm_step)

    def args(out):
        return [str(ssp), repr(comm_step), str(int(steps)), str(out), *variables] + (
            [f"--stop={stop}"] if stop else [])
    return run_child("system.libcosim", args, ssp, "libcosim", LibcosimError, timeout)


def _child(ssp: str, comm_step: float, steps: int, out: str, variables: list[str],
           stop: str | None = None) -> int:
    from libcosimpy.CosimEnums import CosimVariableType  # start-up: loads libcosim's C++ library, in the child only
    from libcosimpy.CosimExecution import CosimExecution  # start-up: loads libcosim's C++ library, in the child only
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level  # start-up: loads libcosim's C++ library, in the child only
    from libcosimpy.CosimObserver import CosimObserver  # start-up: loads libcosim's C++ library, in the child only

    log_output_level(getattr(CosimLogLevel, os.environ.get("ENTRY_COSIM_LIBCOSIM_LOG", "ERROR")))
    t_load = time.perf_counter()
    try:
        execution = CosimExecution.from_ssp_file(ssp, step_size=step_ns(comm_step))
    except AssertionError as exc:
        print(f"libcosim could not load {ssp}: {exc}", file=sys.stderr)
        return 1
    index = {info.name.decode(): info.index for info in execution.slave_infos()}
    observer = CosimObserver.create_time_series(buffer_size=steps + 10)
    execution.add_observer(observer)
    wanted = []
    problems = []
    for full in variables:
        comp, _, var = full.partition(".")
        if comp not in index:
            problems.append(f"{full}: no component {comp!r} (have {', '.join(index)})")
            continue
        desc = {v.name.decode(): v for v in execution.slave_variables(index[comp])}
        if var not in desc:
            problems.append(f"{full}: {comp} has no variable {var!r}")
            continue
        kind = CosimVariableType(desc[var].type)
        if kind not in (CosimVariableType.REAL, CosimVariableType.INTEGER):
            problems.append(f"{full}: only Real and Integer variables are recorded")
            continue
        observer.start_time_series(index[comp], desc[var].reference, kind)
        wanted.append((full, index[comp], desc[var].reference, kind))
    stop_at = None
    if stop is not None:
        comp, _, var = stop.partition(".")
        desc = ({v.name.decode(): v for v in execution.slave_variables(index[comp])}
                if comp in index else {})
        if var not in desc:
            problems.append(f"stop {stop}: no such variable")
        else:
            stop_at = (index[comp], desc[var].reference)
            last = CosimObserver.create_last_value()
            execution.add_observer(last)
    if problems:
        print("; ".join(problems), file=sys.stderr)
        return 1
    load_time = time.perf_counter() - t_load
    t_run = time.perf_counter()
    if stop_at is None:
        ok = execution.step(steps)
    else:  # one step at a time, until the stop output is set
        ok, done = True, 0
        while ok and done < steps and last.last_integer_values(stop_at[0], [stop_at[1]])[0] == 0:
            ok = execution.step(1)
            done += 1
        steps = done
    wall = time.perf_counter() - t_run
    if not ok:
        from libcosimpy._internal import get_last_error_message  # start-up: loads libcosim's C++ library, in the child only

        print(f"libcosim failed while stepping: {get_last_error_message()}", file=sys.stderr)
        return 1
    columns, times = {}, None
    for full, si, vr, kind in wanted:
        get = (observer.time_series_real_samples if kind == CosimVariableType.REAL
               else observer.time_series_integer_samples)
        # libcosimpy drops as many samples as it finds step numbers equal to 0, the initial
        # sample's included: read t_0 (steps 0 and 1, one kept) and steps 1.. apart.
        t0_ns, _s, v0 = get(si, vr, from_step=0, sample_count=2)
        t_ns, _s, values = get(si, vr, from_step=1, sample_count=steps)
        columns[full] = [float(v) for v in list(v0[:1]) + list(values)]
        times = [t / NS for t in list(t0_ns[:1]) + list(t_ns)] if times is None else times
    write_samples(out, times or [], columns, wall, load_time)
    return 0


def _main() -> None:
    argv = sys.argv[1:]
    stop = next((a.partition("=")[2] for a in argv if a.startswith("--stop=")), None)
    argv = [a for a in argv if not a.startswith("--stop=")]
    child_main(lambda: _child(argv[0], float(argv[1]), int(argv[2]), argv[3], argv[4:], stop),
               "libcosim")


if __name__ == "__main__":
    _main()
