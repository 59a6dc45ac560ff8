"""A flight's summary: the plant columns derived from those a plant gives (docs/interface.md),
why the flight ended, and its end state and errors against the mission targets."""

from __future__ import annotations

import math

import numpy as np

from ..controller import ReferenceProfile
from ..controller.lateral import great_circle_distance
from .experiment import EntryExperiment
from ..fmu_src.contract import interface
from ..system.mapping import TABLES
from ..master.algorithm import Master
from ..master.result import (ERROR, GROUND, STOP_CONDITION, STOP_SIGNAL, STOP_TIME,
                             TERMINATE_SIMULATION, Result)
from ..plant import Termination
from ..plant.geometry import EntryFrame

TARGET_ALTITUDE = 10.0e3  # [m] Table 1
TARGET_DOWNRANGE = 3397.0e3 * math.radians(12.2)  # [m] r0 * 12.2 deg = 723.32 km
PAPER_DOWNRANGE_ERROR_KM = {"measured": 0.00475, "observer": 0.0722}


def _rms(x: np.ndarray) -> float | None:
    """The RMS of the finite values; huge ones (a flight that diverged) are scaled by the
    largest first, so that they give their RMS instead of overflowing to inf."""
    x = x[np.isfinite(x)]
    if not len(x):
        return None
    with np.errstate(over="ignore"):
        rms = float(np.sqrt(np.mean(x * x)))
    if math.isinf(rms):
        scale = float(np.max(np.abs(x)))
        rms = scale * float(np.sqrt(np.mean((x / scale) ** 2)))
    return rms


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


_PLANT_TABLE = {v.name: v for v in TABLES["plant"]}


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


def miss_distance(downrange: float, crossrange: float, radius: float,
                  target_downrange: float = TARGET_DOWNRANGE) -> float:
    """The great-circle distance [m] from the point at (downrange, crossrange) [m] of the
    entry frame (plant/geometry.py) to the target, at target_downrange on the entry great
    circle. In the frame whose equator is that great circle, the point sits at longitude
    downrange / R0 and latitude crossrange / R0, and the target at (target_downrange / R0, 0)."""
    return great_circle_distance(downrange / radius, crossrange / radius,
                                 target_downrange / radius, 0.0, radius)


def derive(result: Result, exp: EntryExperiment, master: Master | None = None) -> dict:
    """Add the summary's plant columns the plant does not give, from those it does (the
    derivations of docs/interface.md); returns {column: how} of what it derived."""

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
    if result.ended_by in (STOP_TIME, ERROR):
        return result.ended_by
    if result.ended_by == GROUND:  # the master's ground stop (entry/system.ground_limit)
        return "ground-impact"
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
        return TERMINATE_SIMULATION
    return STOP_CONDITION if "condition" in stop else STOP_SIGNAL


# what a campaign's row takes of a summary (summarize(row=True) computes only these)
ROW_FIELDS = ("status", "termination", "downrange_error_km", "altitude_error_km",
              "crossrange_km", "miss_km", "bank_reversals", "final_time_s",
              "final_velocity_mps", "drag_error_rms", "saturated_fraction")


def summarize(result: Result, exp: EntryExperiment, master: Master | None = None, *,
              row: bool = False) -> dict:
    """The summary.json content: end state and errors against the mission targets, from the
    outputs the plant and the guidance give (and what can be derived from them); says what it
    derived (`derived`) and what was not given (`not_given`), and how the end was located.
    row: only ROW_FIELDS (those a campaign's runs.csv takes; the same values), without the
    rest's cost (the estimator's errors, the bank rate, the paths and parameters)."""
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

    est = None if row else col.get("controller.drag_rate_estimate")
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
    fpa = None if row else final("flight_path_angle")
    cross = final("crossrange", 1e3)
    miss = None
    if down is not None and cross is not None:
        r0 = contract_parameter(exp, master, "planet_radius")
        miss = miss_distance(down, cross * 1e3, r0) / 1e3
    reversals = None
    if "controller.bank_reversals" in col:
        # the count at the last sample the flight flew (a flight that ended inside a step
        # has, in its last row, the guidance's values of the next sample: left out)
        counts = col["controller.bank_reversals"][synced]
        reversals = int(round(counts[-1] if len(counts) else result.final(
            "controller.bank_reversals")))
    status = ("ok" if result.ended_by in (STOP_SIGNAL, STOP_CONDITION, TERMINATE_SIMULATION,
                                          GROUND) else "no-termination")
    drag_error_rms = _rms(drag - d_ref) if drag is not None else None
    if row:
        out = {"status": status, "termination": termination,
               "downrange_error_km": None if down is None else (down - TARGET_DOWNRANGE) / 1e3,
               "altitude_error_km": None if alt is None else (alt - TARGET_ALTITUDE) / 1e3,
               "crossrange_km": cross, "miss_km": miss, "bank_reversals": reversals,
               "final_time_s": float(t_state[-1]), "final_velocity_mps": final("velocity"),
               "drag_error_rms": drag_error_rms}
        if "controller.bank_cos_unsaturated" in col:
            u_raw = col["controller.bank_cos_unsaturated"][synced]
            out["saturated_fraction"] = float(np.mean(np.abs(u_raw) > 1.0))
        return out
    if "end_event" in result.metadata and result.ended_by in (STOP_SIGNAL, STOP_CONDITION):
        located = "state-event"  # a Model Exchange plant: the master's integrator found it
    elif result.ended_by in (STOP_CONDITION, GROUND):
        located = "communication-point"  # interpolated to the crossing
    elif result.ended_by == STOP_SIGNAL:
        located = "plant"
    elif result.ended_by == TERMINATE_SIMULATION:
        located = TERMINATE_SIMULATION  # the FMU's request, at that communication point
    else:
        located = None
    summary = {
        "status": status,
        "termination": termination,
        "end_located_by": located,
        "stop": (stop.get("condition") or stop.get("signal") or stop.get("terminate")
                 or (f"{stop['ground']} (the master's ground stop)" if "ground" in stop
                     else None)),
        "downrange_error_km": None if down is None else (down - TARGET_DOWNRANGE) / 1e3,
        "altitude_error_km": None if alt is None else (alt - TARGET_ALTITUDE) / 1e3,
        "crossrange_km": cross,
        "miss_km": miss,
        "bank_reversals": reversals,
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
        "drag_error_rms": drag_error_rms,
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



__all__ = ["PAPER_DOWNRANGE_ERROR_KM", "ROW_FIELDS", "TARGET_ALTITUDE", "TARGET_DOWNRANGE",
           "at_communication_time", "contract_parameter", "derive", "miss_distance",
           "reference", "summarize",
           "termination_label"]
