"""Flying an experiment: its system opened as a Master (reused by a study's runs, reset
between them), the run with the experiment's settings and parameters, the result in
contract names with the end located, and its summary (summary.py)."""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field, replace

import numpy as np

from ..components.component import kind
from ..system.description import SystemDescription, apply_aliases, locate_end, open_system, translate_parameters
from ..errors import ComponentError, ConfigurationError, CosimulationError
from .experiment import EntryExperiment
from .checks import check
from .summary import summarize
from . import plausibility
from .plausibility import of_run
from .system import describe, ground_limit
from ..system.mapping import TABLES, unit_of
from ..master.algorithm import Master, Settings
from ..master.result import ERROR, GROUND, STOP_CONDITION, TERMINATE_SIMULATION, Result


def open_master(exp: EntryExperiment) -> Master:
    """The Master of the experiment's system (loop.describe: built, checked, wired); the
    description travels with it as master.system."""
    system = describe(exp)
    if exp.ssp is None:
        # The bindings of an SSP stay; a loop's are this experiment's, which each run sets
        # (run_parameters), so a reused master carries none from an earlier run.
        system.parameters = {}
    try:
        return open_system(system, solver=exp.solver())  # parameters: at each run
    except Exception:
        system.cleanup()
        raise



@dataclass
class EntryRun:
    experiment: EntryExperiment
    result: Result
    summary: dict
    units: dict[str, str]
    warnings: list[str] = field(default_factory=list)  # e.g. a foreign SSP's schema errors


def run(exp: EntryExperiment, master: Master | None = None, *,
        row_only: bool = False) -> EntryRun:
    """Check, describe (build, check the contract, wire), load, fly and summarize one
    experiment. master: an open Master of the same system (open_master), reused with its
    components reset. A failure in flight raises CosimulationError with the partial EntryRun
    in .partial_run. row_only: what a campaign's row takes and no more (the summary's
    ROW_FIELDS, summarize(row=True), and no plausibility check of the plant's outputs, whose
    warnings a row does not carry): of a native run's ~4 ms, ~1.3 ms less."""
    check(exp)
    own = master is None
    master = master or open_master(exp)
    try:
        system = master.system or SystemDescription("loop", [(c.name, None)
                                                           for c in master.components], [])
        settings, params = run_settings(exp, system, master), run_parameters(exp, master)
        units = _units(master)
        try:
            try:
                result = master.run(settings, params)
            except ComponentError as exc:  # in initialization, before any row
                raise CosimulationError(settings.start_time, [exc], _no_rows(master, settings)
                                        ) from None
        except CosimulationError as err:
            partial = err.partial if err.partial is not None else _no_rows(master, settings)
            if len(partial.time):
                finish(partial, master)
                summary = summarize(partial, exp, master, row=row_only)
            else:  # a failure at t0: nothing recorded, nothing to summarize but that
                summary = {"termination": ERROR, "final_time_s": None,
                           "communication_steps": 0}
            summary.update(status="failed", error=str(err))
            err.partial_run = EntryRun(exp, partial, summary, units, list(system.warnings))
            raise
        finish(result, master)
        summary = summarize(result, exp, master, row=row_only)
        plant_table = {v.name: v for v in TABLES["plant"]}
        for name in result.metadata.get("derived", {}):  # contract units for derived columns
            var = plant_table.get(name.partition(".")[2])
            if var is not None and var.unit:
                units[name] = var.unit
        if exp.ssp is not None:  # its bindings under ours, by the FMUs' names
            summary.update(ssp=str(exp.ssp), parameters=params, drag_rate_source=str(
                params.get("controller", {}).get("drag_rate_source", "observer")))
        # the plant's outputs against the kinematics the contract ties them by (first 20 s)
        plausible = [] if row_only else of_run(result, exp, master).warnings()
        return EntryRun(exp, result, summary, units,
                        list(system.warnings) + mapping_warnings(system) + plausible)
    finally:
        if own:
            close_master(master)


def plausibility_flight(plant_fmu, plant_mapping=None, comm_step: float = 0.1, **kw):
    """`check --fly`'s plausibility check: the plant (through its mapping) flown by our
    guidance over the check's window; (the EntryRun, its Plausibility: .note(), .warnings())."""
    exp = EntryExperiment(plant_fmu=plant_fmu, plant_mapping=plant_mapping,
                          comm_step=comm_step, stop_time=plausibility.WINDOW + 5.0, **kw)
    master = open_master(exp)
    try:
        entry_run = run(exp, master)
        return entry_run, of_run(entry_run.result, exp, master)
    finally:
        close_master(master)



def mapping_warnings(system: SystemDescription) -> list[str]:
    """The interface check's warnings on a swapped FMU's mapping (e.g. an explicit gain that
    overrides the units' conversion), as `check` prints them."""
    out = []
    for note in system.notes:
        role, _, finding = note.partition(": ")
        if finding.startswith("warning: "):
            out.append(f"{role}: {finding[len('warning: '):]}")
    return out


def run_settings(exp: EntryExperiment, system: SystemDescription,
                 master: Master | None = None) -> Settings:
    """The experiment's master settings with the system's stop (signal or condition), and
    the ground (system.ground_limit: altitude <= 0) unless the plant reports it itself."""
    sc = system.stop_condition
    plant = getattr(master, "by_name", {}).get("plant")
    limit = ground_limit(system, plant.variables) if hasattr(plant, "variables") else None
    return replace(exp.settings(), stop_signal=system.stop_signal,
                   stop_when=None if sc is None else (sc.component, sc.variable, sc.op,
                                                      sc.master_threshold()),
                   limit=limit)


def run_parameters(exp: EntryExperiment, master: Master) -> dict:
    """The system's bindings, under the experiment's parameters (contract or FMU names,
    translated through the system's aliases). drag_rate_source is left out for a guidance
    that has no such parameter unless it was asked for."""
    system = master.system
    have = {c.name: set(getattr(c, "variables", ())) for c in master.components}
    optional = {"plant": set(), "controller": set()}
    for key in exp.optional_parameters:
        comp, _, name = key.partition(".")
        optional.setdefault(comp, set()).add(name)
    if "drag_rate_source" not in exp.controller_parameters and exp.drag_rate == "observer":
        optional["controller"].add("drag_rate_source")
    if system is None:
        return exp.parameters()
    mine = translate_parameters(system, exp.parameters(), have, optional)
    params = {c: {**system.parameters.get(c, {}), **mine.get(c, {})}
              for c in set(system.parameters) | set(mine)}
    needed = [u.reason for (comp, _), u in getattr(system, "unfed", {}).items()
              if u.needed(params.get(comp, {}))]
    if needed:
        raise ConfigurationError("; ".join(needed))
    return params


def _no_rows(master: Master, settings: Settings) -> Result:
    """The Result of a run that failed before its first row: every column, empty."""
    columns = {f"{c.name}.{n}": np.zeros(0) for c in master.components for n in c.output_names}
    return Result(np.zeros(0), columns, settings, ERROR, 0)


def finish(result: Result, master: Master) -> Result:
    """Contract names for the mapped columns, the end located by a stop condition
    (interpolated to the crossing), and result.metadata['stop'] saying what ended the run."""
    system = master.system
    if system is None:
        return result
    real = _REAL_OUTPUTS.get(master)
    if real is None:  # the same for every run of a master
        real = _REAL_OUTPUTS[master] = frozenset(
            f"{c.name}.{n}" for c in master.components for n, v in
            getattr(c, "variables", {}).items() if v.causality == "output"
            and kind(v.type) == "Real")
    t_end = locate_end(result, system, real)
    if result.ended_by == GROUND:
        t_end = _locate_ground(result, real)
    apply_aliases(result, system)
    reached = result.metadata.get("terminated", {}).get("plant")
    if t_end is None and reached is not None:
        result.metadata["end_time"] = reached  # its state: where the plant FMU stopped
    ground = t_end is not None and result.ended_by == GROUND
    if t_end is not None:
        result.metadata["end_time"] = t_end
    if ground:
        comp, out, op, _x = result.settings.limit
        result.metadata["stop"] = {"ground": f"{comp}.{out} {op} "
                                             f"{result.metadata['limit_threshold']:g}"}
    elif result.ended_by == STOP_CONDITION and system.stop_condition is not None:
        # (located by the interpolation above, or by a Model Exchange plant's integrator)
        result.metadata["stop"] = {"condition": str(system.stop_condition)}
    elif result.ended_by == TERMINATE_SIMULATION:
        # the FMU's own stop (FMI terminateSimulation): its state is where it stopped
        comp = next(iter(result.metadata["terminated"]))
        result.metadata["stop"] = {"terminate": f"{comp}.terminateSimulation"}
    elif system.stop_signal is not None:
        comp, name = system.stop_signal
        var = getattr(master.by_name.get(comp), "variables", {}).get(name)
        result.metadata["stop"] = {"signal": f"{comp}.{name}",
                                   "type": getattr(var, "type", "Integer")}
    return result


def _locate_ground(result: Result, real_columns) -> float | None:
    """A run the master ended at the ground: the plant's Real outputs of the last row
    replaced by their linear interpolation to the crossing of the limit's variable between
    the last two communication points (as locate_end does for a stop condition); the
    crossing time."""
    if len(result.time) < 2:
        return None
    comp, out = result.settings.limit[:2]
    y = result.columns[f"{comp}.{out}"]
    y0, y1, x = float(y[-2]), float(y[-1]), float(result.metadata["limit_threshold"])
    f = 1.0 if y1 == y0 else min(1.0, max(0.0, (x - y0) / (y1 - y0)))
    for name, col in result.columns.items():
        if name.startswith(f"{comp}.") and name in real_columns:
            col[-1] = col[-2] + f * (col[-1] - col[-2])
    result.metadata["end_fraction"] = f
    t0, t1 = float(result.time[-2]), float(result.time[-1])
    return t0 + f * (t1 - t0)


def close_master(master: Master) -> None:
    """Free the master's components, and the SSP's unpacked files if it came from one."""
    try:
        master.close()
    finally:
        system = getattr(master, "system", None)
        if system is not None:
            system.cleanup()


# per master, what is the same at each of its runs: its Real output columns, its units
_REAL_OUTPUTS: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()
_UNITS: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()


def _units(master: Master) -> dict[str, str]:
    """Column -> unit: the FMUs' declared units, the contract's for contract-named columns
    (a new dict each run, from the master's, worked out at its first)."""
    units = _UNITS.get(master)
    if units is None:
        units = _UNITS[master] = _declared_units(master)
    return dict(units)


def _declared_units(master: Master) -> dict[str, str]:
    units = {}
    for c in master.components:
        variables = getattr(c, "variables", {})
        for name in c.output_names:
            var = variables.get(name)
            units[f"{c.name}.{name}"] = unit_of(var) if var else ""  # (or its declaredType's)
    system = master.system
    for a in (system.aliases if system is not None else ()):
        var = {v.name: v for v in TABLES.get(a.component, ())}.get(a.name)
        if var is not None and var.causality == "output":
            units[f"{a.component}.{a.name}"] = var.unit if var.unit != "1" else ""
    return units



__all__ = ["EntryRun", "close_master", "finish", "mapping_warnings", "open_master", "run",
           "run_parameters", "run_settings"]
