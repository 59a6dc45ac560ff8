"""System descriptions: what a co-simulation is, before it runs (what an SSP holds).

A SystemDescription names the components (FMU files, in Gauss-Seidel order), the connections
with their linear transformations, parameter values by each FMU's own names, the stop
(a signal, or a condition the master evaluates), and aliases: contract names for the FMUs'
own variables (contract value = factor * FMU value + offset), through which the studies set
parameters and the summary reads outputs by contract name. The entry loop (cosim/entry/system.py)
makes one from two FMUs and their mappings, cosim/system/ssp.py reads and writes one as an .ssp;
open_system() turns any into a Master.

Layering: studies (experiment, campaign, sweep) -> loop / ssp -> this -> master -> components.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from ..master.comparisons import OPERATORS
from ..errors import ConfigurationError
from ..components import model_description
from ..components.factory import open_component
from ..components.variables import connection_problem
from ..master.algorithm import Connection, Master, Settings
from ..master.result import STOP_CONDITION, Result

__all__ = ["Alias", "StopCondition", "SystemDescription", "Unfed", "apply_aliases", "open_system",
           "resolve_experiment", "run_system", "settings_for", "translate_parameters",
           "wire_connections"]


@dataclass(frozen=True)
class Alias:
    """component.name (a contract name) is component.variable as factor * variable + offset."""

    component: str
    name: str
    variable: str
    factor: float = 1.0
    offset: float = 0.0

    def to_fmu(self, value: float) -> float:
        return (value - self.offset) / self.factor


@dataclass(frozen=True)
class Unfed:
    """An input left unconnected that its component reads only in one mode: while its
    parameter `parameter` (the FMU's name) is `value` (e.g. range_update = true). reason:
    the one-line refusal of a run with the mode on."""

    parameter: str
    value: object
    reason: str

    def needed(self, params) -> bool:
        """Do the component's parameters params ({FMU name: value}) turn the mode on?"""
        return self.parameter in params and params[self.parameter] == self.value


@dataclass(frozen=True)
class StopCondition:
    """End at the first communication point where component.variable op threshold (the FMU's
    own variable and units). label: the same in contract terms, for the summary.

    parameter: an FMU parameter of the same component the threshold follows in each run,
    threshold = scale[0] * value + scale[1] (threshold then holds its value when the system
    was made, what an SSP records)."""

    component: str
    variable: str
    op: str
    threshold: float
    label: str = ""
    parameter: str | None = None
    scale: tuple[float, float] = (1.0, 0.0)

    def master_threshold(self):
        """What Settings.stop_when takes: the number, or (parameter, a, b)."""
        if self.parameter is None:
            return self.threshold
        return (self.parameter, float(self.scale[0]), float(self.scale[1]))

    def holds(self, value: float) -> bool:
        return OPERATORS[self.op](value, self.threshold)

    def __str__(self) -> str:
        return self.label or f"{self.component}.{self.variable} {self.op} {self.threshold:g}"


@dataclass
class SystemDescription:
    """A co-simulation system: what an SSD says, with the FMU files on disk.

    components: (name, FMU path) in Gauss-Seidel order; parameters: {component: {var: value}}
    by the FMUs' own names; aliases: contract names of mapped variables; stop_signal or
    stop_condition: what ends the run (else the stop time); warnings: what reading it found
    (e.g. schema errors of a foreign SSP).
    """

    name: str
    components: list[tuple[str, Path]]
    connections: list[Connection]
    parameters: dict[str, dict[str, object]] = field(default_factory=dict)
    aliases: list[Alias] = field(default_factory=list)
    stop_signal: tuple[str, str] | None = None
    start_time: float = 0.0
    stop_time: float | None = None
    step_size: float | None = None
    source: Path | None = None
    _tmp: object = field(default=None, repr=False)
    stop_condition: StopCondition | None = None
    warnings: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    # inputs left unconnected, {(component, input): Unfed}; a run in their mode refuses
    unfed: dict = field(default_factory=dict)
    # {component: "co-simulation" | "model-exchange"}: the interface the master runs of an
    # FMU that has both (absent: co-simulation where it has it); an SSP's implementation=
    interfaces: dict = field(default_factory=dict)
    # what the SSD's ssd:DefaultExperiment gave: {"startTime": s, "stopTime": s} (either)
    experiment: dict = field(default_factory=dict)

    def fmu(self, component: str) -> Path:
        return dict(self.components)[component]

    def alias(self, component: str, name: str) -> Alias | None:
        return next((a for a in self.aliases if a.component == component and a.name == name),
                    None)

    def cleanup(self) -> None:
        if self._tmp is not None:
            self._tmp.cleanup()
            self._tmp = None


def translate_parameters(system: SystemDescription, params, variables=None,
                         optional=None) -> dict[str, dict[str, object]]:
    """{component: {name: value}} with contract names turned into the FMUs' names (and Real
    values into their units) through the system's aliases; names the FMU has pass as they
    are. variables: {component: set of the FMU's variable names} (to tell the two apart);
    optional: {component: names} dropped when the FMU has no such variable."""
    out: dict[str, dict[str, object]] = {}
    for comp, values in (params or {}).items():
        have = (variables or {}).get(comp)
        dst = out.setdefault(comp, {})
        for key, value in dict(values).items():
            a = system.alias(comp, key)
            if a is not None and (have is None or a.variable in have):
                if (isinstance(value, (int, float)) and not isinstance(value, bool)
                        and (a.factor, a.offset) != (1.0, 0.0)):
                    value = a.to_fmu(float(value))
                dst[a.variable] = value
            elif have is not None and key not in have and key in (optional or {}).get(comp, ()):
                continue
            else:
                dst[key] = value
    return out


def open_system(system: SystemDescription, overrides=None, solver=None,
                interfaces=None) -> Master:
    """Load every component of the system and wire it; parameters are checked against each
    FMU's modelDescription (overrides: {component: {variable: value}} on top of the system's,
    by contract or FMU names). solver: model_exchange.SolverOptions for a Model Exchange FMU
    (None: the defaults); each FMU's interface: interfaces ({component: interface}, over
    system.interfaces). Arrays are sized by the structural parameters' values of the run,
    connections are checked type against type and array connections made element-wise
    (wire_connections)."""
    comps = []
    chosen = {**system.interfaces, **(interfaces or {})}
    try:
        for name, path in system.components:
            comps.append(open_component(name, path, solver=solver,
                                        interface=chosen.get(name, "auto")))
        have = {c.name: set(c.variables) for c in comps}
        params = {k: dict(v) for k, v in system.parameters.items()}
        for comp, values in translate_parameters(system, overrides, have).items():
            params.setdefault(comp, {}).update(values)
        problems = []
        for name, values in params.items():
            if name not in have:
                problems.append(f"parameters for {name!r}: the system has no such component")
                continue
            try:
                next(c for c in comps if c.name == name).check_parameters(values)
            except ConfigurationError as exc:
                problems.append(str(exc))
        if problems:
            raise ConfigurationError("; ".join(problems))
        for c in comps:
            if hasattr(c, "configure"):
                c.configure(params.get(c.name, {}))
        return Master(comps, wire_connections(system.connections, comps), params,
                      system=system)
    except Exception:
        for c in comps:
            c.close()
        raise


def _find(comp, name: str, causality: str):
    """(port, its columns named) of comp's output/input `name` (a variable, or one element
    name[i] of an array), or (None, [])."""
    ports = comp.ports if causality == "output" else list(
        {id(p): p for p, _ in comp.input_elements.values()}.values())
    for p in ports:
        if p.name == name:
            return p, list(p.columns)
        if name in p.columns:
            return p, [name]
    return None, []


def _shape(port, cols) -> str:
    if len(cols) == 1:
        return "a scalar" if not port.shape else "one element"
    return f"an array of {'x'.join(map(str, port.shape))}"


def wire_connections(connections, comps) -> list[Connection]:
    """The connections as the master takes them: each checked type against type (like to
    like, or a conversion SSP allows: cosim/components/variables.py), an array connection
    made element-wise between arrays of one shape; ConfigurationError naming every one that
    cannot be made (both types, or both shapes). A connection to or from a name that is not
    an output/input, or a component that is not an FMU, is left for the master to judge."""
    by = {c.name: c for c in comps}
    out, problems = [], []
    for conn in connections:
        src, dst = by.get(conn.source), by.get(conn.destination)
        if not (hasattr(src, "ports") and hasattr(dst, "input_elements")):
            out.append(conn)
            continue
        sp, scols = _find(src, conn.output, "output")
        dp, dcols = _find(dst, conn.input, "input")
        if sp is None or dp is None:
            out.append(conn)
            continue
        why = connection_problem(sp, dp, src.fmi3, dst.fmi3, not conn.is_identity)
        if why is None and len(scols) != len(dcols):
            why = (f"{conn.source}.{conn.output} is {_shape(sp, scols)} and "
                   f"{conn.destination}.{conn.input} {_shape(dp, dcols)}: arrays connect "
                   "element by element between equal shapes")
        if why is not None:
            problems.append(f"connection {conn}: {why}")
            continue
        out += [Connection(conn.source, a, conn.destination, b, conn.gain, conn.offset)
                for a, b in zip(scols, dcols)]
    if problems:
        raise ConfigurationError("; ".join(problems))
    return out


def resolve_experiment(system: SystemDescription, comm_step=None, stop_time=None,
                       start_time=None) -> dict:
    """{"start_time", "stop_time", "comm_step"}: (value, where from) each, in this order of
    precedence: the command line (the arguments given, None: not), the SSD's
    DefaultExperiment, the FMUs' own DefaultExperiment (the latest stop time, the smallest
    step size of those that give one; a start time only if they all agree), then the
    built-in defaults (start 0 s, stop 1000 s, step 0.1 s)."""
    fmu = {"startTime": [], "stopTime": [], "stepSize": []}
    for name, path in system.components:
        de = model_description.read(path, name).defaultExperiment
        for key in fmu:
            raw = getattr(de, key, None) if de is not None else None
            if raw not in (None, ""):
                fmu[key].append(float(raw))
    ssd = system.experiment
    built_in = {"start_time": 0.0, "stop_time": 1000.0, "comm_step": 0.1}
    given = {"start_time": start_time, "stop_time": stop_time, "comm_step": comm_step}
    from_ssd = {"start_time": ssd.get("startTime"), "stop_time": ssd.get("stopTime"),
                "comm_step": None}
    from_fmu = {"start_time": fmu["startTime"][0] if fmu["startTime"] and len(
                    set(fmu["startTime"])) == 1 else None,
                "stop_time": max(fmu["stopTime"]) if fmu["stopTime"] else None,
                "comm_step": min(fmu["stepSize"]) if fmu["stepSize"] else None}
    out = {}
    for key in built_in:
        for value, where in ((given[key], "command line"), (from_ssd[key], "SSD"),
                             (from_fmu[key], "FMU"), (built_in[key], "built-in")):
            if value is not None:
                out[key] = (float(value), where)
                break
    return out


def apply_aliases(result: Result, system: SystemDescription) -> Result:
    """Add the contract-named columns the aliases define (the FMU's own columns stay, except
    one of the same name in other units, which the contract's replaces). Once per result."""
    if result.metadata.get("aliases_applied"):
        return result
    result.metadata["aliases_applied"] = True
    for a in system.aliases:
        src = f"{a.component}.{a.variable}"
        if src in result.columns:
            col = result.columns[src] * a.factor + a.offset
            if a.name == a.variable:  # the same name in other units: the contract's wins
                result.metadata.setdefault("fmu_units_columns", {})[src] = a.variable
                result.columns[src] = col
            else:
                result.columns.setdefault(f"{a.component}.{a.name}", col)
    return result


def locate_end(result: Result, system: SystemDescription, real_columns=None) -> float | None:
    """For a run ended by the system's stop condition: replace the last row of the stopping
    component's Real outputs by their linear interpolation to the crossing between the last
    two communication points, and return the crossing time (None otherwise, and None for a
    component that located the crossing itself: a Model Exchange FMU, whose states the
    master integrates, result.metadata['end_event'])."""
    sc = system.stop_condition
    if sc is None or result.ended_by != STOP_CONDITION or len(result.time) < 2:
        return None
    event = result.metadata.get("end_event")
    if event is not None and event["component"] == sc.component:
        return None  # located by the master's integrator as a state event: the state is there
    y = result.columns[f"{sc.component}.{sc.variable}"]
    y0, y1 = float(y[-2]), float(y[-1])
    x = float(result.metadata.get("stop_threshold", sc.threshold))
    f = 1.0 if y1 == y0 else min(1.0, max(0.0, (x - y0) / (y1 - y0)))
    t0, t1 = float(result.time[-2]), float(result.time[-1])
    prefix = f"{sc.component}."
    for name, col in result.columns.items():
        if col.dtype.kind != "f":  # integers of 64 bits and text are not interpolated
            continue
        if name.startswith(prefix) and (real_columns is None or name in real_columns):
            col[-1] = col[-2] + f * (col[-1] - col[-2])
    result.metadata["end_fraction"] = f
    return t0 + f * (t1 - t0)


def settings_for(system: SystemDescription, comm_step: float | None = None,
                 scheme: str = "gauss-seidel", stop_time: float | None = None) -> Settings:
    h = comm_step if comm_step is not None else (system.step_size or 0.1)
    stop = stop_time if stop_time is not None else (system.stop_time or 1000.0)
    sc = system.stop_condition
    return Settings(comm_step=h, scheme=scheme, start_time=system.start_time, stop_time=stop,
                    stop_signal=system.stop_signal,
                    stop_when=None if sc is None else (sc.component, sc.variable, sc.op,
                                                       sc.master_threshold()))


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
        result = master.run(settings)
        locate_end(result, system)
        return apply_aliases(result, system)
    finally:
        if own:
            master.close()
