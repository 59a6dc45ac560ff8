"""The guided-entry experiment: one flight of a plant and a guidance, and its summary.

This layer knows the entry problem (what the mission targets are, what to report); the
system description below it knows how the loop is wired, the master nothing of either.

Data flow, the same for every run, campaign and sweep: EntryExperiment (a frozen config)
-> check() before anything runs -> loop.describe(): one SystemDescription (the project's
own loop, a loop of swapped FMUs through their mappings, or an SSP) -> open_system(): the
Master -> Result -> finish(): contract names (aliases), the end located, what can be derived
-> summary (a dict, saying what it derived and what was not given) -> trajectory.csv,
summary.json, figures.
"""

from __future__ import annotations

import csv
import difflib
import json
import math
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Mapping

import numpy as np

from .controller import ReferenceProfile
from .controller import parameters as guidance_parameters
from .component import INTERFACES, kind
from .component_me import DEFAULT_SOLVER, SolverOptions
from .fmu_src import interface
from .plant import PlantParameters, Termination

from .description import SystemDescription, apply_aliases, locate_end, open_system
from .description import translate_parameters
from .errors import ConfigurationError, CosimulationError
from .loop import (CONTROLLER_FMU_NAME, DEFAULT_FMU_DIR, PLANT_FMU_NAME, describe, ensure_fmus,
                   fmu_is_current, mapping_of, mapping_to_dict)
from .mapping import unit_of
from .master import Master, Result, Settings

TARGET_ALTITUDE = 10.0e3  # [m] Table 1
TARGET_DOWNRANGE = 3397.0e3 * math.radians(12.2)  # [m] r0 * 12.2 deg = 723.32 km
PAPER_DOWNRANGE_ERROR_KM = {"measured": 0.00475, "observer": 0.0722}
COMPONENTS = ("plant", "controller")
TABLES = {"plant": interface.PLANT_VARIABLES, "controller": interface.GUIDANCE_VARIABLES}


@dataclass(frozen=True)
class EntryExperiment:
    """One guided flight. FMU paths of None mean the project's own FMUs in fmu_dir, built
    when missing or out of date. Parameters are {variable: value} per component."""

    plant_fmu: Path | None = None
    controller_fmu: Path | None = None
    fmu_dir: Path = DEFAULT_FMU_DIR
    comm_step: float = 0.1
    scheme: str = "gauss-seidel"
    drag_rate: str = "observer"
    plant_parameters: Mapping[str, object] = field(default_factory=dict)
    controller_parameters: Mapping[str, object] = field(default_factory=dict)
    stop_time: float = 1000.0
    controller_period: float | None = None  # [s] sample period T_c; None: the comm step
    # Flight-computer timing (realized by the master, for any guidance FMU): the command
    # computed from the sample at t_k is applied from t_k + latency [s], a whole multiple
    # of the comm step in [0, T_c]; each sample instant moves by whole plant steps drawn
    # uniformly within +-jitter [s] (seeded by jitter_seed).
    latency: float = 0.0
    jitter: float = 0.0
    jitter_seed: int = 0
    # A whole system as an SSP instead (components, connections, parameter bindings); its
    # components must be named plant and controller with the contract's outputs (directly
    # or through the SSP's aliases). Parameters given here override its bindings, by the
    # FMUs' own variable names; drag_rate is then the SSP's unless set as a parameter.
    ssp: Path | None = None
    # How a swapped FMU meets the contract (cosim/mapping.py): a mapping file (Path), or a
    # Mapping, or its dict form; parameters above are then still by contract names.
    plant_mapping: object = None
    controller_mapping: object = None
    # "component.name" of parameters set only where the FMU has them (defaults a study
    # adds, like the Monte Carlo gains, which a swapped guidance may not have)
    optional_parameters: tuple[str, ...] = ()
    # Which of the project's pairs: "python" (EntryPlant, DragGuidance: pythonfmu) or
    # "native" (EntryPlantC, DragGuidanceC: C, see native_pair.py). Only for FMUs not given.
    fmus: str = "python"
    # A Model Exchange plant: the master's integrator between communication points
    # (cosim/component_me.py): relative tolerance, and scipy method RK45 or DOP853
    me_rtol: float = DEFAULT_SOLVER.rtol
    me_method: str = DEFAULT_SOLVER.method
    # Which interface of a plant FMU with both the master runs: auto (co-simulation where
    # the FMU has it), co-simulation, or model-exchange (integrated as above)
    plant_interface: str = "auto"

    _PATHS = ("plant_fmu", "controller_fmu", "fmu_dir", "ssp")
    _MAPPINGS = ("plant_mapping", "controller_mapping")

    def to_dict(self) -> dict:
        """Plain JSON-able fields (paths as strings, mappings with their content): how an
        experiment travels to workers (no shared file system needed)."""
        d = {f.name: getattr(self, f.name) for f in fields(self)}
        for k in self._PATHS:
            if d[k] is not None:
                d[k] = str(d[k])
        for k in self._MAPPINGS:
            if d[k] is not None:
                d[k] = mapping_to_dict(mapping_of(d[k], k.partition("_")[0]))
        d["plant_parameters"] = dict(self.plant_parameters)
        d["controller_parameters"] = dict(self.controller_parameters)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "EntryExperiment":
        d = dict(d)
        for k in cls._PATHS:
            if d.get(k) is not None:
                d[k] = Path(d[k])
        d["optional_parameters"] = tuple(d.get("optional_parameters", ()))
        return cls(**d)

    def mapping_label(self, component: str) -> str | None:
        """The mapping of a component as a string (its file, or its source), or None."""
        m = getattr(self, f"{component}_mapping")
        if m is None:
            return None
        if isinstance(m, dict):
            return str(m.get("source", "mapping"))
        return str(getattr(m, "source", m))

    def controller_rate(self) -> int:
        """T_c / h as a whole number of plant steps (1 when T_c is not given)."""
        if self.controller_period is None:
            return 1
        tc, h = self.controller_period, self.comm_step
        bad = ConfigurationError(
            f"controller period T_c = {tc} s: must be a whole multiple of the plant's "
            f"communication step h = {h} s (e.g. {h:g}, {2 * h:g}, {10 * h:g} s)")
        if not (isinstance(tc, (int, float)) and math.isfinite(tc) and tc > 0):
            raise bad
        if not (isinstance(h, (int, float)) and math.isfinite(h) and h > 0):
            return 1  # the comm step's own problem is reported by Settings.problems()
        n = round(tc / h)
        if n < 1 or abs(n * h - tc) > 1e-9 * tc:
            raise bad
        return n

    def latency_steps(self) -> int:
        """L / h as a whole number of plant steps, 0 <= L <= T_c."""
        lat, h = self.latency, self.comm_step
        if not (isinstance(h, (int, float)) and math.isfinite(h) and h > 0):
            return 0  # the comm step's own problem is reported by Settings.problems()
        tc = h * self.controller_rate()
        bad = ConfigurationError(
            f"latency L = {lat} s: must be a whole multiple of the plant's communication step "
            f"h = {h:g} s with 0 <= L <= T_c = {tc:g} s (e.g. 0, {h:g}, {tc:g} s)")
        if isinstance(lat, bool) or not isinstance(lat, (int, float)) or not math.isfinite(lat):
            raise bad
        d = round(lat / h)
        if abs(d * h - lat) > 1e-9 * max(h, abs(lat)) or not 0 <= d <= round(tc / h):
            raise bad
        return d

    def jitter_seconds(self) -> float:
        j = self.jitter
        if isinstance(j, bool) or not isinstance(j, (int, float)) or not math.isfinite(j) \
                or j < 0:
            raise ConfigurationError(f"jitter J = {j} s: must be a number of seconds >= 0")
        return float(j)

    def fmu_path(self, component: str) -> Path:
        if self.ssp is not None:
            return Path(self.ssp)
        given = self.plant_fmu if component == "plant" else self.controller_fmu
        if given is not None:
            return Path(given)
        if self.fmus == "native":
            from .native_pair import NATIVE_CONTROLLER, NATIVE_PLANT  # noqa: PLC0415

            return Path(self.fmu_dir) / (NATIVE_PLANT if component == "plant"
                                         else NATIVE_CONTROLLER)
        return Path(self.fmu_dir) / (PLANT_FMU_NAME if component == "plant" else CONTROLLER_FMU_NAME)

    def own_fmu(self, component: str) -> bool:
        if self.ssp is not None:
            return False
        return (self.plant_fmu if component == "plant" else self.controller_fmu) is None

    def parameters(self) -> dict[str, dict[str, object]]:
        """Per-component parameter values the master sets (drag_rate included, except for
        an SSP, whose own binding stands unless drag_rate_source is set explicitly)."""
        extra = {} if self.ssp is not None else {"drag_rate_source": self.drag_rate}
        ctrl = {**extra, **dict(self.controller_parameters)}
        return {"plant": dict(self.plant_parameters), "controller": ctrl}

    def solver(self) -> SolverOptions:
        """How a Model Exchange FMU of the loop is integrated (unused for co-simulation)."""
        return SolverOptions(rtol=self.me_rtol, method=self.me_method)

    def settings(self) -> Settings:
        n, d, jitter = self.controller_rate(), self.latency_steps(), self.jitter_seconds()
        return Settings(comm_step=self.comm_step, scheme=self.scheme, stop_time=self.stop_time,
                        stop_signal=("plant", "termination"),
                        rates={"controller": n} if n != 1 else {},
                        latency={"controller": d} if d else {},
                        jitter={"controller": float(jitter)} if jitter else {},
                        jitter_seed=self.jitter_seed)


def parse_assignment(text: str) -> tuple[str, str, object]:
    """'COMPONENT.VARIABLE=VALUE' -> (component, variable, value); numbers become floats."""
    name, sep, raw = text.partition("=")
    comp, dot, var = name.strip().partition(".")
    if not sep or not dot or not var or not raw.strip():
        raise ConfigurationError(f"--set {text!r}: expected COMPONENT.VARIABLE=VALUE, "
                                 "e.g. plant.density_factor=1.1")
    if comp not in COMPONENTS:
        raise ConfigurationError(f"--set {text!r}: unknown component {comp!r}; "
                                 f"use one of {', '.join(COMPONENTS)}")
    return comp, var, coerce_value(comp, var, parse_value(raw))


def parse_assignments(texts) -> dict[str, dict[str, object]]:
    """Every --set: {component: {variable: value}}; a variable set twice is refused (which
    of two values was meant cannot be guessed)."""
    params: dict[str, dict[str, object]] = {c: {} for c in COMPONENTS}
    given: dict[tuple[str, str], str] = {}
    for text in texts:
        comp, var, value = parse_assignment(text)
        if (comp, var) in given:
            raise ConfigurationError(f"--set {comp}.{var}: given twice ({given[comp, var]!r} "
                                     f"and {text!r}); give it once")
        given[comp, var] = text
        params[comp][var] = value
    return params


def parse_value(raw: str) -> object:
    """A value typed by a user: true/false (any case) -> bool, a number -> float, else the
    word itself."""
    raw = raw.strip()
    if raw.lower() in ("true", "false"):
        return raw.lower() == "true"
    try:
        return float(raw)
    except ValueError:
        return raw


def coerce_value(comp: str, var: str, value: object) -> object:
    """1/0 given for a Boolean parameter of the contract (e.g. controller.range_update=1)
    -> True/False; anything else unchanged (check() reports what is still wrong)."""
    spec = next((v for v in TABLES.get(comp, ()) if v.name == var), None)
    if (spec is not None and spec.kind == "Boolean" and not isinstance(value, bool)
            and isinstance(value, (int, float)) and value in (0, 1)):
        return bool(value)
    return value


def _did_you_mean(comp: str, name: str) -> str:
    """' (did you mean a or b?)' from the component's parameter names, or ''."""
    close = difflib.get_close_matches(
        name, [v.name for v in TABLES[comp] if v.causality == "parameter"], n=3)
    return f" (did you mean {' or '.join(close)}?)" if close else ""


def check(exp: EntryExperiment) -> None:
    """Every problem with the experiment that can be seen without loading an FMU, at once."""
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
    problems += replace(exp, **safe).settings().problems()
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
    if problems:
        raise ConfigurationError("; ".join(problems))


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
    from .check import read_md  # noqa: PLC0415

    variables = {v.name: v for v in read_md(system.fmu(comp)).modelVariables}
    a = system.alias(comp, name)
    var = variables.get(a.variable if a is not None else name)
    return (var is not None and var.causality == "parameter"
            and (not real or kind(var.type) == "Real"))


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


def _connectable(conn, components) -> bool:
    """A loop connection to an input the contract marks optional (the guidance's downrange)
    is left out when the destination FMU does not have that input."""
    _src, _out, dst, inp = conn
    comp = next(c for c in components if c.name == dst)
    spec = next((v for v in TABLES[dst] if v.name == inp), None)
    return inp in comp.input_names or spec is None or not spec.optional


@dataclass
class EntryRun:
    experiment: EntryExperiment
    result: Result
    summary: dict
    units: dict[str, str]
    warnings: list[str] = field(default_factory=list)  # e.g. a foreign SSP's schema errors


def run(exp: EntryExperiment, master: Master | None = None) -> EntryRun:
    """Check, describe (build, check the contract, wire), load, fly and summarize one
    experiment. master: an open Master of the same system (open_master), reused with its
    components reset. A failure in flight raises CosimulationError with the partial EntryRun
    in .partial_run."""
    check(exp)
    own = master is None
    master = master or open_master(exp)
    try:
        system = master.system or SystemDescription("loop", [(c.name, None)
                                                           for c in master.components], [])
        settings, params = run_settings(exp, system), run_parameters(exp, master)
        units = _units(master)
        try:
            result = master.run(settings, params)
        except CosimulationError as err:
            if err.partial is not None and len(err.partial.time):  # (a failure at the first
                finish(err.partial, master)  # get has recorded nothing: no partial run)
                summary = summarize(err.partial, exp, master)
                summary.update(status="failed", error=str(err))
                err.partial_run = EntryRun(exp, err.partial, summary, units,
                                           list(system.warnings))
            raise
        finish(result, master)
        summary = summarize(result, exp, master)
        for name in result.metadata.get("derived", {}):  # contract units for derived columns
            var = _PLANT_TABLE.get(name.partition(".")[2])
            if var is not None and var.unit:
                units[name] = var.unit
        if exp.ssp is not None:  # its bindings under ours, by the FMUs' names
            summary.update(ssp=str(exp.ssp), parameters=params, drag_rate_source=str(
                params.get("controller", {}).get("drag_rate_source", "observer")))
        return EntryRun(exp, result, summary, units,
                        list(system.warnings) + mapping_warnings(system))
    finally:
        if own:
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


def run_settings(exp: EntryExperiment, system: SystemDescription) -> Settings:
    """The experiment's master settings with the system's stop (signal or condition)."""
    sc = system.stop_condition
    return replace(exp.settings(), stop_signal=system.stop_signal,
                   stop_when=None if sc is None else (sc.component, sc.variable, sc.op,
                                                      sc.master_threshold()))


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
    unfed = getattr(system, "unfed", {})
    if unfed and params.get("controller", {}).get("drag_rate_source") == "measured":
        raise ConfigurationError("; ".join(unfed.values()))
    return params


def finish(result: Result, master: Master) -> Result:
    """Contract names for the mapped columns, the end located by a stop condition
    (interpolated to the crossing), and result.metadata['stop'] saying what ended the run."""
    system = master.system
    if system is None:
        return result
    real = {f"{c.name}.{n}" for c in master.components for n, v in
            getattr(c, "variables", {}).items() if v.causality == "output"
            and kind(v.type) == "Real"}
    t_end = locate_end(result, system, real)
    apply_aliases(result, system)
    reached = result.metadata.get("terminated", {}).get("plant")
    if t_end is None and reached is not None:
        result.metadata["end_time"] = reached  # its state: where the plant FMU stopped
    if t_end is not None:
        result.metadata["end_time"] = t_end
        result.metadata["stop"] = {"condition": str(system.stop_condition)}
    elif result.ended_by == "terminate-simulation":
        # the FMU's own stop (FMI terminateSimulation): its state is where it stopped
        comp = next(iter(result.metadata["terminated"]))
        result.metadata["stop"] = {"terminate": f"{comp}.terminateSimulation"}
    elif system.stop_signal is not None:
        comp, name = system.stop_signal
        var = getattr(master.by_name.get(comp), "variables", {}).get(name)
        result.metadata["stop"] = {"signal": f"{comp}.{name}",
                                   "type": getattr(var, "type", "Integer")}
    return result


def require_swapped_contracts(exp: EntryExperiment) -> None:
    """A swapped FMU (--plant/--controller, with its mapping) must meet the contract of
    docs/interface.md, and the pair must make a loop: ConfigurationError with the whole list
    of problems otherwise. (An SSP carries its own wiring and is not checked here.)"""
    if exp.ssp is not None or (exp.own_fmu("plant") and exp.own_fmu("controller")
                               and exp.plant_mapping is None and exp.controller_mapping is None):
        return
    describe(exp).cleanup()


def close_master(master: Master) -> None:
    """Free the master's components, and the SSP's unpacked files if it came from one."""
    try:
        master.close()
    finally:
        system = getattr(master, "system", None)
        if system is not None:
            system.cleanup()


def _units(master: Master) -> dict[str, str]:
    """Column -> unit: the FMUs' declared units, the contract's for contract-named columns."""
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


def _rms(x: np.ndarray) -> float | None:
    x = x[np.isfinite(x)]
    return float(np.sqrt(np.mean(x * x))) if len(x) else None


_REFERENCE: list[ReferenceProfile] = []


def reference() -> ReferenceProfile:
    """The project's reference profile (read once per process)."""
    if not _REFERENCE:
        _REFERENCE.append(ReferenceProfile.load())
    return _REFERENCE[0]


def at_communication_time(state_time, time) -> np.ndarray:
    """Rows where the plant's state time is the communication time (every row but the last
    of a flight that ended inside a step). Not a test of equality: the plant reaches
    t_k + h, which may differ from the master's t_(k+1) = t0 + (k+1) h in the last bit."""
    state_time, time = np.asarray(state_time), np.asarray(time)
    return np.abs(state_time - time) <= 1e-9 * np.maximum(1.0, np.abs(time))


_PLANT_TABLE = {v.name: v for v in interface.PLANT_VARIABLES}


def contract_parameter(exp: EntryExperiment, master: Master | None, name: str) -> float:
    """A plant parameter's value in contract units: as the experiment sets it, else the
    FMU's start value (through the system's alias), else the contract's default."""
    value = dict(exp.plant_parameters).get(name)
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return float(value)
    system = getattr(master, "system", None)
    comp = getattr(master, "by_name", {}).get("plant")
    variables = getattr(comp, "variables", {})
    a = system.alias("plant", name) if system is not None else None
    fmu_name = a.variable if a is not None else name
    bound = (system.parameters.get("plant", {}) if system is not None else {}).get(fmu_name)
    var = variables.get(fmu_name)
    raw = bound if bound is not None else (getattr(var, "start", None) if var else None)
    if raw is not None:
        try:
            x = float(raw)
            return x * a.factor + a.offset if a is not None else x
        except (TypeError, ValueError):
            pass
    return float(_PLANT_TABLE[name].start)


def derive(result: Result, exp: EntryExperiment, master: Master | None = None) -> dict:
    """Add the summary's plant columns the plant does not give, from those it does (the
    derivations of docs/interface.md); returns {column: how} of what it derived."""
    from .plant.geometry import EntryFrame  # noqa: PLC0415

    col = result.columns
    done = {}
    r0 = None
    if "plant.altitude" not in col and "plant.radius" in col:
        r0 = contract_parameter(exp, master, "planet_radius")
        col["plant.altitude"] = col["plant.radius"] - r0
        done["plant.altitude"] = interface.DERIVATIONS["altitude"] + f" (r0 = {r0:g} m)"
    if ("plant.downrange" not in col or "plant.crossrange" not in col) and \
            {"plant.longitude", "plant.latitude"} <= set(col):
        r0 = r0 or contract_parameter(exp, master, "planet_radius")
        frame = EntryFrame(contract_parameter(exp, master, "initial_longitude"),
                           contract_parameter(exp, master, "initial_latitude"),
                           contract_parameter(exp, master, "initial_heading"), r0)
        ranges = np.array([frame.ranges(lo, la) for lo, la in
                           zip(col["plant.longitude"], col["plant.latitude"])]).reshape(-1, 2)
        for i, name in enumerate(("downrange", "crossrange")):
            if f"plant.{name}" not in col:
                col[f"plant.{name}"] = ranges[:, i]
                done[f"plant.{name}"] = interface.DERIVATIONS[name]
    if "plant.state_time" not in col:
        t = np.array(result.time, dtype=float)
        if "end_time" in result.metadata:
            t[-1] = result.metadata["end_time"]
        col["plant.state_time"] = t
        done["plant.state_time"] = (interface.DERIVATIONS["state_time"]
                                    + (", the crossing time at the end"
                                       if "end_time" in result.metadata else ""))
    elif "end_time" in result.metadata:
        col["plant.state_time"][-1] = result.metadata["end_time"]
    result.metadata.setdefault("derived", {}).update(done)
    return done


def termination_label(result: Result, exp: EntryExperiment, master, stop: dict) -> str:
    """Why the flight ended, from the stop signal's code or, for a Boolean/Real signal or a
    condition, from the end state."""
    if result.ended_by == "stop-time":
        return "stop-time"
    if result.ended_by == "error":
        return "error"
    col = result.columns
    if stop.get("type", "Integer") == "Integer" and "plant.termination" in col:
        code = int(result.final("plant.termination"))
        try:
            return Termination(code).label
        except ValueError:
            return f"code-{code}"
    # A Boolean/Real stop signal or a condition says that the flight ended, not why: tell
    # from the end state (ground, or the trigger velocity reached), else "stop-signal".
    if str(stop.get("condition", "")).startswith("plant.velocity <"):
        return "velocity-trigger"  # the condition is the trigger itself
    if "plant.altitude" in col and result.final("plant.altitude") <= 0.0:
        return "ground-impact"
    if "plant.velocity" in col:
        v_trig = contract_parameter(exp, master, "trigger_velocity")
        if result.final("plant.velocity") <= v_trig * (1 + 1e-6) + 1e-6:
            return "velocity-trigger"
    if "terminate" in stop:
        return "terminate-simulation"
    return "stop-condition" if "condition" in stop else "stop-signal"


def summarize(result: Result, exp: EntryExperiment, master: Master | None = None) -> dict:
    """The summary.json content: end state and errors against the mission targets, from the
    outputs the plant and the guidance give (and what can be derived from them); says what it
    derived (`derived`) and what was not given (`not_given`), and how the end was located."""
    derive(result, exp, master)
    col = result.columns
    t_state = col["plant.state_time"]
    ref = reference()
    d_ref = ref.drag_values(t_state)
    stop = result.metadata.get("stop", {"signal": "plant.termination", "type": "Integer"})
    termination = termination_label(result, exp, master, stop)
    not_given = []

    def final(name, scale=1.0):
        key = f"plant.{name}"
        if key not in col:
            not_given.append(key)
            return None
        return result.final(key) / scale

    est = col.get("controller.drag_rate_estimate")
    # Controller samples where the plant's state is at the communication time: every N-th
    # row (N = T_c / h), less the last row of a flight that ended inside a step, whose
    # controller values belong to the next sample.
    n = exp.controller_rate()
    sample_rows = result.samples.get("controller")
    if sample_rows is None:
        sample_rows = np.arange(0, len(t_state), n)
    is_sample = np.zeros(len(t_state), dtype=bool)
    is_sample[sample_rows] = True
    synced = at_communication_time(t_state, result.time) & is_sample
    drag = col.get("plant.drag_accel_true", col.get("plant.drag_accel"))
    rate = col.get("plant.drag_rate")
    est_err = (est - rate)[synced] if est is not None and rate is not None else None
    alt, down = final("altitude"), final("downrange")
    fpa = final("flight_path_angle")
    cross = final("crossrange", 1e3)
    if result.ended_by == "stop-condition":
        located = "communication-point"
    elif result.ended_by == "stop-signal":
        located = "plant"
    elif result.ended_by == "terminate-simulation":
        located = "terminate-simulation"  # the FMU's request, at that communication point
    else:
        located = None
    summary = {
        "status": "ok" if result.ended_by in ("stop-signal", "stop-condition",
                                              "terminate-simulation")
        else "no-termination",
        "termination": termination,
        "end_located_by": located,
        "stop": stop.get("condition") or stop.get("signal") or stop.get("terminate"),
        "downrange_error_km": None if down is None else (down - TARGET_DOWNRANGE) / 1e3,
        "altitude_error_km": None if alt is None else (alt - TARGET_ALTITUDE) / 1e3,
        "crossrange_km": cross,
        "final_time_s": float(t_state[-1]),
        "final_velocity_mps": final("velocity"),
        "final_altitude_km": None if alt is None else alt / 1e3,
        "final_downrange_km": None if down is None else down / 1e3,
        "final_flight_path_angle_deg": None if fpa is None else math.degrees(fpa),
        "comm_step_s": exp.comm_step,
        "controller_period_s": exp.comm_step * exp.controller_rate(),
        "latency_s": exp.comm_step * exp.latency_steps(),
        "jitter_s": exp.jitter,
        "jitter_seed": exp.jitter_seed,
        "scheme": exp.scheme,
        "drag_rate_source": exp.drag_rate,
        "communication_steps": result.steps,
        "drag_error_rms": _rms(drag - d_ref) if drag is not None else None,
        "drag_rate_estimate_error_rms": _rms(est_err) if est_err is not None else None,
        "drag_rate_estimate_error_max": (float(np.max(np.abs(est_err), initial=0.0))
                                         if est_err is not None else None),
        "target_downrange_km": TARGET_DOWNRANGE / 1e3,
        "target_altitude_km": TARGET_ALTITUDE / 1e3,
        "paper_downrange_error_km": PAPER_DOWNRANGE_ERROR_KM.get(exp.drag_rate),
        "plant_fmu": str(exp.fmu_path("plant")),
        "controller_fmu": str(exp.fmu_path("controller")),
        "parameters": exp.parameters(),
    }
    for comp in ("plant", "controller"):
        label = exp.mapping_label(comp)
        if label is not None:
            summary[f"{comp}_mapping"] = label
    if drag is None:
        not_given.append("plant.drag_accel")
    if rate is None:
        not_given.append("plant.drag_rate")
    if est is None:
        not_given.append("controller.drag_rate_estimate")
    if "controller.bank_cos_unsaturated" in col:
        u_raw = col["controller.bank_cos_unsaturated"][synced]
        summary["saturated_fraction"] = float(np.mean(np.abs(u_raw) > 1.0))
    else:
        not_given.append("controller.bank_cos_unsaturated")
    if "controller.bank_angle" in col:
        sigma = col["controller.bank_angle"][synced]
        rates = np.abs(np.diff(sigma)) / np.diff(result.time[synced])
        summary["peak_bank_rate_degps"] = float(np.degrees(rates.max(initial=0.0)))
    if est_err is not None:
        # Stable: the estimate error never grows past the drag rate's own peak (a diverging
        # observer exceeds it within a few samples; a converged one stays orders below).
        peak = float(np.max(np.abs(rate[synced]), initial=0.0))
        summary["observer_stable"] = bool(summary["drag_rate_estimate_error_max"] <= peak)
    derived = result.metadata.get("derived", {})
    if derived:
        summary["derived"] = dict(derived)
    if not_given:
        summary["not_given"] = sorted(set(not_given))
    return summary


def write_outputs(run_: EntryRun, out_dir: str | Path) -> list[Path]:
    """trajectory.csv (one row per communication point, units in the header) and
    summary.json in out_dir."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    traj = out / "trajectory.csv"
    names = list(run_.result.columns)
    with open(traj, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time [s]"] + [f"{n} [{run_.units.get(n, '')}]" if run_.units.get(n)
                                   else n for n in names])
        data = np.column_stack([run_.result.time] + [run_.result.columns[n] for n in names])
        for row in data:
            w.writerow([repr(float(x)) for x in row])
    summ = out / "summary.json"
    summ.write_text(json.dumps(_jsonable(run_.summary), indent=2) + "\n")
    return [traj, summ]


def _jsonable(obj):
    if isinstance(obj, dict):
        return {k: _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, Path):
        return str(obj)
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


__all__ = [
    "EntryExperiment", "EntryRun", "check", "derive", "ensure_fmus", "finish", "fmu_is_current",
    "open_master", "parse_assignment", "run", "summarize", "write_outputs",
]
