"""The entry loop as a system description (what an SSP holds), and running one on our master.

entry_loop_system() wires a plant and a controller FMU by the contract's LOOP_CONNECTIONS,
through a mapping for each side (rename + LinearTransformation), and names the stop signal
and the contract names of renamed outputs (aliases). write_ssp() of cosim/ssp.py turns it into
an .ssp that other masters (libcosim) run too; run_system() runs any SystemDescription (from
read_ssp) through our master.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Mapping as TMapping

from .fmu_src import interface

from .component import FmuComponent
from .errors import ConfigurationError
from .mapping import Mapping, identity
from .master import Connection, Master, Result, Settings
from .ssp import Alias, SystemDescription


def entry_loop_system(plant_fmu: Path, controller_fmu: Path,
                      plant_mapping: Mapping | None = None,
                      controller_mapping: Mapping | None = None,
                      parameters: TMapping[str, TMapping[str, object]] | None = None,
                      name: str = "EntryLoop") -> SystemDescription:
    """The closed loop of docs/interface.md between these two FMUs."""
    maps = {"plant": plant_mapping or identity("plant"),
            "controller": controller_mapping or identity("controller")}
    conns = []
    for src, out, dst, inp in interface.LOOP_CONNECTIONS:
        o, i = maps[src].get(out), maps[dst].get(inp)
        # contract x = (y - o.offset) / o.gain; FMU input = i.gain * x + i.offset
        gain = i.gain / o.gain
        offset = i.offset - i.gain * o.offset / o.gain
        conns.append(Connection(src, o.name, dst, i.name, gain, offset))
    aliases = []
    for role, m in maps.items():
        for contract, mapped in m.variables.items():
            var = next(v for v in (interface.PLANT_VARIABLES if role == "plant"
                                   else interface.GUIDANCE_VARIABLES) if v.name == contract)
            if var.causality == "output" and (mapped.name != contract or not mapped.is_identity):
                aliases.append(Alias(role, contract, mapped.name, 1.0 / mapped.gain,
                                     0.0 - mapped.offset / mapped.gain))
    params = {k: dict(v) for k, v in (parameters or {}).items() if v}
    for role, m in maps.items():  # parameters by contract name -> the FMU's names and units
        if role in params:
            params[role] = {m.fmu_name(k): (m.get(k).gain * v + m.get(k).offset
                                            if isinstance(v, float) and not m.get(k).is_identity
                                            else v)
                            for k, v in params[role].items()}
    return SystemDescription(
        name=name, components=[("plant", Path(plant_fmu)), ("controller", Path(controller_fmu))],
        connections=conns, parameters=params, aliases=aliases,
        stop_signal=("plant", maps["plant"].fmu_name("termination")), stop_time=1000.0)


def open_system(system: SystemDescription, overrides=None) -> Master:
    """Load every component of the system and wire it; parameters are checked against each
    FMU's modelDescription (overrides: {component: {variable: value}} on top of the SSP's)."""
    comps = []
    params = {k: dict(v) for k, v in system.parameters.items()}
    for comp, values in (overrides or {}).items():
        params.setdefault(comp, {}).update(values)
    try:
        for name, path in system.components:
            c = FmuComponent(name, path)
            comps.append(c)
        problems = []
        for name, values in params.items():
            if name not in {n for n, _ in system.components}:
                problems.append(f"parameters for {name!r}: the system has no such component")
                continue
            try:
                next(c for c in comps if c.name == name).check_parameters(values)
            except ConfigurationError as exc:
                problems.append(str(exc))
        if problems:
            raise ConfigurationError("; ".join(problems))
        return Master(comps, system.connections, params)
    except Exception:
        for c in comps:
            c.close()
        raise


def apply_aliases(result: Result, system: SystemDescription) -> Result:
    """Add the contract-named columns the aliases define (the FMU's own columns stay)."""
    for a in system.aliases:
        src = f"{a.component}.{a.variable}"
        if src in result.columns:
            result.columns.setdefault(f"{a.component}.{a.name}",
                                      result.columns[src] * a.factor + a.offset)
    return result


def settings_for(system: SystemDescription, comm_step: float | None = None,
                 scheme: str = "gauss-seidel", stop_time: float | None = None) -> Settings:
    h = comm_step if comm_step is not None else (system.step_size or 0.1)
    stop = stop_time if stop_time is not None else (system.stop_time or 1000.0)
    return Settings(comm_step=h, scheme=scheme, start_time=system.start_time, stop_time=stop,
                    stop_signal=system.stop_signal)


def run_system(system: SystemDescription, comm_step: float | None = None,
               scheme: str = "gauss-seidel", stop_time: float | None = None,
               overrides=None, master: Master | None = None) -> Result:
    """Run the system on our master; returns the Result with the alias columns added."""
    settings = settings_for(system, comm_step, scheme, stop_time)
    problems = settings.problems()
    if problems:
        raise ConfigurationError("; ".join(problems))
    own = master is None
    master = master or open_system(system, overrides)
    try:
        if settings.stop_signal is not None:
            comp, out = settings.stop_signal
            if comp not in master.by_name or out not in master.by_name[comp].output_names:
                raise ConfigurationError(f"stop signal {comp}.{out}: the system has no such "
                                         "output")
        return apply_aliases(master.run(settings), system)
    finally:
        if own:
            master.close()


def entry_experiment_for(system: SystemDescription, comm_step: float, scheme: str):
    """An EntryExperiment describing this SSP run, for the entry summary (plant and
    controller components with contract names, directly or through aliases)."""
    from .experiment import EntryExperiment  # noqa: PLC0415

    names = {n for n, _ in system.components}
    if not {"plant", "controller"} <= names:
        return None
    ctrl = dict(system.parameters.get("controller", {}))
    drag_rate = ctrl.pop("drag_rate_source", "observer")
    return replace(EntryExperiment(), plant_fmu=system.fmu("plant"),
                   controller_fmu=system.fmu("controller"), comm_step=comm_step, scheme=scheme,
                   drag_rate=str(drag_rate),
                   plant_parameters=dict(system.parameters.get("plant", {})),
                   controller_parameters=ctrl)


__all__ = ["apply_aliases", "entry_experiment_for", "entry_loop_system", "open_system",
           "run_system", "settings_for"]
