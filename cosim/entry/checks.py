"""An experiment's checks before anything runs: every problem that can be seen without
loading an FMU at once (check), the names a study disperses or sweeps, and a swapped FMU's
contract."""

from __future__ import annotations

import difflib
import math
from dataclasses import replace
from pathlib import Path

from ..controller import parameters as guidance_parameters
from ..components.component import INTERFACES, kind
from ..fmu_src.contract import interface
from ..plant import PlantParameters

from ..system.description import SystemDescription
from ..errors import ConfigurationError
from .experiment import EntryExperiment
from .system import COMPONENTS, describe
from ..system.mapping import TABLES
from ..system.contract import read_md


def _did_you_mean(comp: str, name: str) -> str:
    """' (did you mean a or b?)' from the component's parameter names, or ''."""
    close = difflib.get_close_matches(
        name, [v.name for v in TABLES[comp] if v.causality == "parameter"], n=3)
    return f" (did you mean {' or '.join(close)}?)" if close else ""


def check(exp: EntryExperiment) -> None:
    """ConfigurationError naming every problem of problems(exp) in one message ("; "
    between them), if there is any: what every command and run() call before anything is
    built or run."""
    found = problems(exp)
    if found:
        raise ConfigurationError("; ".join(found))


def problems(exp: EntryExperiment) -> list[str]:
    """Every problem with the experiment that can be seen without loading an FMU, as a list
    of one-line messages, each naming its thing ([] when there is none); nothing is built,
    loaded or raised."""
    problems, safe = [], {}  # the controller period, latency and jitter, each said once
    for name, method in (("controller_period", exp.controller_rate),
                         ("latency", exp.latency_steps), ("jitter", exp.jitter_seconds)):
        if name == "latency" and "controller_period" in safe:
            safe["latency"] = 0.0  # its bound, T_c, is unknown
            continue
        try:
            method()
        except ConfigurationError as err:
            problems.append(str(err))
            safe[name] = None if name == "controller_period" else 0.0
    # (a copy only when something is replaced: a replace of an experiment costs ~30 us)
    problems += (replace(exp, **safe) if safe else exp).settings().problems()
    problems += exp.solver().problems()
    if exp.plant_interface not in INTERFACES:
        problems.append(f"plant_interface = {exp.plant_interface!r}: must be one of "
                        + ", ".join(INTERFACES))
    problems += _size_problems(exp, safe)
    if exp.fmus not in ("python", "native"):
        problems.append(f"fmus = {exp.fmus!r}: must be python or native")
    if exp.drag_rate not in interface.DRAG_RATE_SOURCES:
        problems.append(f"drag rate source {exp.drag_rate!r}: must be one of "
                        + ", ".join(interface.DRAG_RATE_SOURCES))
    params = exp.parameters()
    typed = {comp: {} for comp in COMPONENTS}  # values of the right kind, for the physics
    for comp in COMPONENTS:
        if not exp.own_fmu(comp):
            continue  # a third-party FMU: names and ranges are checked against its XML
        table = {v.name: v for v in TABLES[comp]}
        for name, value in params[comp].items():
            var = table.get(name)
            if var is None:
                problems.append(f"{comp}.{name}: no such parameter{_did_you_mean(comp, name)}")
            elif var.causality != "parameter":
                problems.append(f"{comp}.{name}: is an {var.causality}, not a parameter")
            elif var.kind == "Real" and (isinstance(value, bool)
                                         or not isinstance(value, (int, float))):
                problems.append(f"{comp}.{name} = {value!r}: must be a number")
            elif var.kind == "String" and not isinstance(value, str):
                problems.append(f"{comp}.{name} = {value!r}: must be a word")
            elif var.kind == "Integer" and (isinstance(value, bool)
                                            or not isinstance(value, (int, float))
                                            or not float(value).is_integer()):
                problems.append(f"{comp}.{name} = {value!r}: must be a whole number")
            elif var.kind == "Boolean" and not isinstance(value, bool):
                problems.append(f"{comp}.{name} = {value!r}: must be true or false (or 1 or 0)")
            else:
                typed[comp][name] = value
    if exp.own_fmu("plant"):
        problems += [f"plant.{p}" for p in replace(PlantParameters(), **typed["plant"]).problems()]
    if exp.own_fmu("controller"):  # (its drag_rate_source, when exp.drag_rate, is said above)
        ctrl = {k: v for k, v in typed["controller"].items()
                if not (k == "drag_rate_source" and v == exp.drag_rate)}
        problems += [f"controller.{p}" for p in guidance_parameters.problems(ctrl, True)]
    return problems


MAX_STEPS = 10_000_000  # communication steps of one flight: ~3 h of the Python pair


def _finite_positive(x) -> bool:
    return (not isinstance(x, bool) and isinstance(x, (int, float)) and math.isfinite(x)
            and x > 0)


def _size_problems(exp: EntryExperiment, safe: dict) -> list[str]:
    """A flight must end in a bounded number of steps, and its guidance must sample in it."""
    h, stop = exp.comm_step, exp.stop_time
    if not (_finite_positive(h) and _finite_positive(stop)):
        return []  # said by Settings.problems()
    out = []
    steps = stop / h
    if steps > MAX_STEPS:
        out.append(f"comm_step = {h:g} s: a flight to the stop time {stop:g} s would take "
                   f"{steps:.3g} communication steps; at most {MAX_STEPS:,} (a step of at "
                   f"least {stop / MAX_STEPS:.3g} s, or a shorter stop time)")
    tc = exp.controller_period
    if "controller_period" not in safe and _finite_positive(tc) and tc > stop:
        out.append(f"controller period T_c = {tc:g} s: longer than the stop time {stop:g} s "
                   "(the guidance would sample once); give 0 < T_c <= the stop time")
    return out


def table_var(comp: str, name: str) -> interface.Variable:
    """The contract's variable `name` of component `comp`."""
    return next(v for v in TABLES[comp] if v.name == name)


def check_dispersed_names(exp: EntryExperiment, variables, real: bool = True) -> None:
    """Each 'component.variable' must be a (Real, unless real=False) parameter of that
    component: by the contract's table for the project's own FMUs; for a swapped FMU or an
    SSP, a name of its own or a contract name its mapping gives it (read from the FMU)."""
    problems = []
    system = None
    try:
        for key in variables:
            comp, _, name = key.partition(".")
            if comp not in COMPONENTS:
                problems.append(f"{key}: unknown component {comp!r}")
                continue
            if not exp.own_fmu(comp):
                system = system or describe(exp)
                if not _swapped_parameter(system, comp, name, real):
                    fmu = Path(system.fmu(comp)).name
                    problems.append(f"{key}: not a{' Real' if real else ''} parameter of the "
                                    f"{comp} FMU {fmu} (by its own name, or a contract name its "
                                    "mapping gives it)")
                continue
            var = {v.name: v for v in TABLES[comp]}.get(name)
            if var is None or var.causality != "parameter" or (real and var.kind != "Real"):
                problems.append(f"{key}: not a{' Real' if real else ''} parameter of the {comp}"
                                f"{_did_you_mean(comp, name)}")
    finally:
        if system is not None:
            system.cleanup()
    if problems:
        raise ConfigurationError("; ".join(problems))


def _swapped_parameter(system: SystemDescription, comp: str, name: str, real: bool) -> bool:

    variables = {v.name: v for v in read_md(system.fmu(comp)).modelVariables}
    a = system.alias(comp, name)
    var = variables.get(a.variable if a is not None else name)
    return (var is not None and var.causality == "parameter"
            and (not real or kind(var.type) == "Real"))



def require_swapped_contracts(exp: EntryExperiment) -> None:
    """A swapped FMU (--plant/--controller, with its mapping) must meet the contract of
    docs/interface.md, and the pair must make a loop: ConfigurationError with the whole list
    of problems otherwise. (An SSP carries its own wiring and is not checked here.)"""
    if exp.ssp is not None or (exp.own_fmu("plant") and exp.own_fmu("controller")
                               and exp.plant_mapping is None and exp.controller_mapping is None):
        return
    describe(exp).cleanup()




__all__ = ["MAX_STEPS", "check", "check_dispersed_names", "problems", "require_swapped_contracts",
           "table_var"]
