"""The guided-entry experiment: the closed loop of EntryPlant and DragGuidance on the master.

This layer knows the entry problem (which FMUs, how they are wired, what the mission
targets are, what to report); the master below it does not.

Data flow: EntryExperiment (a frozen config) -> check() before anything runs -> FMUs built
if missing or stale -> Master(components, LOOP_CONNECTIONS, parameters) -> Result ->
summary (a dict) -> trajectory.csv, summary.json, figures.
"""

from __future__ import annotations

import csv
import difflib
import json
import math
import zipfile
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Mapping

import numpy as np

from .controller import GuidanceGains, ReferenceProfile
from .controller.observer import DISCRETIZATIONS
from .fmu_src import interface
from .plant import PlantParameters, Termination

from .component import FmuComponent
from .errors import ConfigurationError, CosimulationError, FmuLoadError
from .master import Connection, Master, Result, Settings

DEFAULT_FMU_DIR = Path("build") / "fmu"
PLANT_FMU_NAME = "EntryPlant.fmu"
CONTROLLER_FMU_NAME = "DragGuidance.fmu"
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
    # A whole system as an SSP instead (components, connections, parameter bindings); its
    # components must be named plant and controller with the contract's outputs (directly
    # or through the SSP's aliases). Parameters given here override its bindings, by the
    # FMUs' own variable names; drag_rate is then the SSP's unless set as a parameter.
    ssp: Path | None = None
    # Which of the project's pairs: "python" (EntryPlant, DragGuidance: pythonfmu) or
    # "native" (EntryPlantC, DragGuidanceC: C, see native_pair.py). Only for FMUs not given.
    fmus: str = "python"

    _PATHS = ("plant_fmu", "controller_fmu", "fmu_dir", "ssp")

    def to_dict(self) -> dict:
        """Plain JSON-able fields (paths as strings): how an experiment travels to workers."""
        d = {f.name: getattr(self, f.name) for f in fields(self)}
        for k in self._PATHS:
            if d[k] is not None:
                d[k] = str(d[k])
        d["plant_parameters"] = dict(self.plant_parameters)
        d["controller_parameters"] = dict(self.controller_parameters)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "EntryExperiment":
        d = dict(d)
        for k in cls._PATHS:
            if d.get(k) is not None:
                d[k] = Path(d[k])
        return cls(**d)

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

    def settings(self) -> Settings:
        n = self.controller_rate()
        return Settings(comm_step=self.comm_step, scheme=self.scheme, stop_time=self.stop_time,
                        stop_signal=("plant", "termination"),
                        rates={"controller": n} if n != 1 else {})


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
    raw = raw.strip()
    try:
        value: object = float(raw)
    except ValueError:
        value = raw
    return comp, var, value


def _did_you_mean(comp: str, name: str) -> str:
    """' (did you mean a or b?)' from the component's parameter names, or ''."""
    close = difflib.get_close_matches(
        name, [v.name for v in TABLES[comp] if v.causality == "parameter"], n=3)
    return f" (did you mean {' or '.join(close)}?)" if close else ""


def check(exp: EntryExperiment) -> None:
    """Every problem with the experiment that can be seen without loading an FMU, at once."""
    try:
        problems = list(exp.settings().problems())
    except ConfigurationError as err:  # the controller period
        problems = [str(err)] + list(replace(exp, controller_period=None).settings().problems())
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
            else:
                typed[comp][name] = value
    if exp.own_fmu("plant"):
        problems += [f"plant.{p}" for p in replace(PlantParameters(), **typed["plant"]).problems()]
    if exp.own_fmu("controller"):
        ctrl = typed["controller"]
        gains = GuidanceGains(**{k: v for k, v in ctrl.items() if hasattr(GuidanceGains, k)})
        problems += [f"controller.{p}" for p in gains.problems()]
        for name in ("scale_height", "mu"):
            if name in ctrl and not (math.isfinite(ctrl[name]) and ctrl[name] > 0):
                problems.append(f"controller.{name} = {ctrl[name]}: must be a finite number > 0")
        disc = ctrl.get("observer_discretization", "exact")
        if disc not in DISCRETIZATIONS:
            problems.append(f"controller.observer_discretization = {disc!r}: must be one of "
                            + ", ".join(DISCRETIZATIONS))
    if problems:
        raise ConfigurationError("; ".join(problems))


def check_dispersed_names(exp: EntryExperiment, variables) -> None:
    """Each 'component.variable' must be a Real parameter of that component (for the
    project's own FMUs; a third-party FMU's names are checked against its XML at load)."""
    problems = []
    for key in variables:
        comp, _, name = key.partition(".")
        if comp not in COMPONENTS:
            problems.append(f"{key}: unknown component {comp!r}")
            continue
        if not exp.own_fmu(comp):
            continue
        var = {v.name: v for v in TABLES[comp]}.get(name)
        if var is None or var.causality != "parameter" or var.kind != "Real":
            problems.append(f"{key}: not a Real parameter of the {comp}"
                            f"{_did_you_mean(comp, name)}")
    if problems:
        raise ConfigurationError("; ".join(problems))


def fmu_is_current(path: Path, spec) -> bool:
    """Was the FMU at path built from the current sources? (its bundle name is a hash)"""
    from .fmu_src.build import bundle_name  # noqa: PLC0415

    try:
        with zipfile.ZipFile(path) as z:
            module = z.read("resources/slavemodule.txt").decode().strip()
    except (OSError, KeyError, zipfile.BadZipFile):
        return False
    return module == f"{bundle_name(spec)}_slave"


def ensure_fmus(fmu_dir: Path = DEFAULT_FMU_DIR, force: bool = False,
                fmus: str = "python") -> list[Path]:
    """Build the project's FMUs (the pair `fmus`: python or native) into fmu_dir unless they
    are there and current; returns [plant, controller]."""
    from .fmu_src.build import SPECS, build_all  # noqa: PLC0415

    if fmus == "native":
        from .native_pair import ensure_native_fmus  # noqa: PLC0415

        return ensure_native_fmus(fmu_dir, force)

    paths = [Path(fmu_dir) / f"{s.name}.fmu" for s in SPECS]
    if force or not all(fmu_is_current(p, s) for p, s in zip(paths, SPECS)):
        build_all(fmu_dir)
    return paths


def open_master(exp: EntryExperiment) -> Master:
    """Load both FMUs and wire the closed loop (built first where they are the project's),
    or load the SSP's system (the master then carries it as .system)."""
    if exp.ssp is not None:
        from .ssp import read_ssp  # noqa: PLC0415
        from .system import open_system  # noqa: PLC0415

        if not Path(exp.ssp).exists():
            raise FmuLoadError(f"--ssp {exp.ssp}: no such file")
        system = read_ssp(exp.ssp)
        try:
            names = {n for n, _ in system.components}
            if not {"plant", "controller"} <= names:
                raise ConfigurationError(f"{exp.ssp}: its components are {sorted(names)}; an "
                                         "entry experiment needs 'plant' and 'controller'")
            master = open_system(system, exp.parameters())
        except Exception:
            system.cleanup()
            raise
        master.system = system
        return master
    if exp.own_fmu("plant") or exp.own_fmu("controller"):
        ensure_fmus(exp.fmu_dir, fmus=exp.fmus)
    components = []
    try:
        for comp in COMPONENTS:
            c = FmuComponent(comp, exp.fmu_path(comp))
            if exp.fmus == "native":
                from .native_pair import contract_view  # noqa: PLC0415

                c = contract_view(c, scale_inputs=False)
            components.append(c)
            c.check_parameters(exp.parameters()[comp])
        conns = [Connection(*x) for x in interface.LOOP_CONNECTIONS]
        if exp.fmus == "native":  # EntryPlantC's degrees: a gain on the bank connection
            from .native_pair import scaled_connections  # noqa: PLC0415

            conns = scaled_connections(conns, components)
        return Master(components, conns, exp.parameters())
    except Exception:
        for c in components:
            c.close()
        raise


@dataclass
class EntryRun:
    experiment: EntryExperiment
    result: Result
    summary: dict
    units: dict[str, str]


def run(exp: EntryExperiment, master: Master | None = None) -> EntryRun:
    """Check, (build,) load, fly and summarize one experiment. A failure in flight raises
    CosimulationError with the partial EntryRun in .partial_run."""
    check(exp)
    own = master is None
    if own:  # a swapped FMU must meet the contract, before anything runs
        require_swapped_contracts(exp)
    master = master or open_master(exp)
    try:
        units = _units(master)
        settings, params = exp.settings(), exp.parameters()
        system = getattr(master, "system", None)
        if system is not None:  # an SSP: its stop signal, its bindings under ours
            settings = replace(settings, stop_signal=system.stop_signal)
            params = {c: {**system.parameters.get(c, {}), **params.get(c, {})}
                      for c in set(system.parameters) | set(params)}

        def summary_of(result):
            if system is not None:
                from .system import apply_aliases  # noqa: PLC0415

                apply_aliases(result, system)
            s = summarize(result, exp)
            if system is not None:
                s.update(ssp=str(exp.ssp), parameters=params, drag_rate_source=str(
                    params.get("controller", {}).get("drag_rate_source", "observer")))
            return s

        try:
            result = master.run(settings, params)
        except CosimulationError as err:
            if err.partial is not None:
                summary = summary_of(err.partial)
                summary.update(status="failed", error=str(err))
                err.partial_run = EntryRun(exp, err.partial, summary, units)
            raise
        return EntryRun(exp, result, summary_of(result), units)
    finally:
        if own:
            close_master(master)


def require_swapped_contracts(exp: EntryExperiment) -> None:
    """A swapped FMU (--plant/--controller) must meet the contract of docs/interface.md:
    ConfigurationError with the whole list of differences otherwise. (An SSP carries its
    own mapping in its connections and is not checked here.)"""
    if exp.ssp is not None:
        return
    from .check import require_contract  # noqa: PLC0415

    for comp in COMPONENTS:
        if not exp.own_fmu(comp):
            mapping = None
            if exp.fmus == "native" and comp == "plant":  # EntryPlantC: through its mapping
                from .native_pair import plant_mapping_for  # noqa: PLC0415

                mapping = plant_mapping_for(exp.fmu_path(comp))
            require_contract(exp.fmu_path(comp), comp, mapping)


def close_master(master: Master) -> None:
    """Free the master's components, and the SSP's unpacked files if it came from one."""
    try:
        master.close()
    finally:
        system = getattr(master, "system", None)
        if system is not None:
            system.cleanup()


def _units(master: Master) -> dict[str, str]:
    units = {}
    for c in master.components:
        variables = getattr(c, "variables", {})
        for name in c.output_names:
            var = variables.get(name)
            units[f"{c.name}.{name}"] = (getattr(var, "unit", None) or "") if var else ""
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


def summarize(result: Result, exp: EntryExperiment) -> dict:
    """The summary.json content: end state and errors against the mission targets."""
    col = result.columns
    t_state = col["plant.state_time"]
    ref = reference()
    d_ref = ref.drag_values(t_state)
    code = int(result.final("plant.termination"))
    try:
        termination = Termination(code).label
    except ValueError:
        termination = f"code-{code}"
    if result.ended_by == "stop-time" and code == 0:
        termination = "stop-time"
    est = col.get("controller.drag_rate_estimate")
    # Controller samples where the plant's state is at the communication time: every N-th
    # row (N = T_c / h), less the last row of a flight that ended inside a step, whose
    # controller values belong to the next sample.
    n = exp.controller_rate()
    synced = (t_state == result.time) & (np.arange(len(t_state)) % n == 0)
    drag_true = col.get("plant.drag_accel_true", col["plant.drag_accel"])
    est_err = (est - col["plant.drag_rate"])[synced] if est is not None else None
    summary = {
        "status": "ok" if result.ended_by == "stop-signal" else "no-termination",
        "termination": termination,
        "downrange_error_km": (result.final("plant.downrange") - TARGET_DOWNRANGE) / 1e3,
        "altitude_error_km": (result.final("plant.altitude") - TARGET_ALTITUDE) / 1e3,
        "crossrange_km": result.final("plant.crossrange") / 1e3,
        "final_time_s": result.final("plant.state_time"),
        "final_velocity_mps": result.final("plant.velocity"),
        "final_altitude_km": result.final("plant.altitude") / 1e3,
        "final_downrange_km": result.final("plant.downrange") / 1e3,
        "final_flight_path_angle_deg": math.degrees(result.final("plant.flight_path_angle")),
        "comm_step_s": exp.comm_step,
        "controller_period_s": exp.comm_step * exp.controller_rate(),
        "scheme": exp.scheme,
        "drag_rate_source": exp.drag_rate,
        "communication_steps": result.steps,
        "drag_error_rms": _rms(drag_true - d_ref),
        "drag_rate_estimate_error_rms": _rms(est_err) if est is not None else None,
        "drag_rate_estimate_error_max": (float(np.max(np.abs(est_err), initial=0.0))
                                         if est is not None else None),
        "target_downrange_km": TARGET_DOWNRANGE / 1e3,
        "target_altitude_km": TARGET_ALTITUDE / 1e3,
        "paper_downrange_error_km": PAPER_DOWNRANGE_ERROR_KM.get(exp.drag_rate),
        "plant_fmu": str(exp.fmu_path("plant")),
        "controller_fmu": str(exp.fmu_path("controller")),
        "parameters": exp.parameters(),
    }
    if "controller.bank_cos_unsaturated" in col:
        u_raw = col["controller.bank_cos_unsaturated"][synced]
        summary["saturated_fraction"] = float(np.mean(np.abs(u_raw) > 1.0))
    if "controller.bank_angle" in col:
        sigma = col["controller.bank_angle"][synced]
        rates = np.abs(np.diff(sigma)) / (n * exp.comm_step)
        summary["peak_bank_rate_degps"] = float(np.degrees(rates.max(initial=0.0)))
    if est is not None:
        # Stable: the estimate error never grows past the drag rate's own peak (a diverging
        # observer exceeds it within a few samples; a converged one stays orders below).
        peak = float(np.max(np.abs(col["plant.drag_rate"][synced]), initial=0.0))
        summary["observer_stable"] = bool(summary["drag_rate_estimate_error_max"] <= peak)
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
    "EntryExperiment", "EntryRun", "check", "ensure_fmus", "open_master", "parse_assignment",
    "run", "summarize", "write_outputs",
]
