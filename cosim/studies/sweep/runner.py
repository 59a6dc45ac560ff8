"""Parameter sweeps: a grid over FMU parameters and master settings, one flight per point.

An axis is a master setting (controller_period, comm_step, scheme, drag_rate, latency,
latency_fraction (latency as a fraction of the point's T_c), jitter, jitter_seed,
accelerometer: instantaneous | average (an integrating accelerometer whose window is the
point's T_c, plant.accel_average_period) | average-told (the guidance told so too,
controller.drag_average_period)) or an FMU
parameter (plant.NAME, controller.NAME) with a list of values; the grid is the product of
the axes. Every point is checked before anything runs. Points fly on the Monte Carlo
campaign's Dask engine (or one after the other in this process with workers=0), and each
gives one row of sweep.csv:

  the point's values, downrange and altitude error, RMS drag-tracking error, RMS and peak
  drag-rate estimation error, peak bank-angle rate, saturated fraction, observer_stable,
  termination, status, error.

observer_stable: the run did not end in observer divergence and the drag-rate estimate's
error never exceeded the drag rate's own peak (a diverging observer passes that within a
few samples; a working one stays orders of magnitude below).
"""

from __future__ import annotations

import csv
import hashlib
import io
import itertools
import json
from dataclasses import asdict, dataclass, replace
from pathlib import Path

from ...controller import GuidanceGains

from ...entry import experiment as ex
from ...entry.checks import check, check_dispersed_names, require_swapped_contracts
from ...entry.fly import run
from ...entry.system import ensure_fmus
from ...entry.outputs import jsonable
from ...system.assignments import coerce_value, parse_value
from ..campaign.store import CampaignWriteError, atomic_write_text, one_line, prepare_out_folder
from ..engine import ProgressBar, check_scheduler, on_worker, run_tasks
from ...errors import ConfigurationError, CosimulationError, EntryCosimError
from ..guard import DEFAULT_RUN_TIMEOUT_S, DEFAULT_WORKER_MEMORY_GB, flying
from ..worker_cache import master_for
from ...controller.timing import spectral_radius
from .plots import LATENCY_FIGURES, SWEEP_FIGURES, remove_stale, sweep_figures
from .plots import latency_map_figure
import time

SETTINGS = {"controller_period": float, "comm_step": float, "scheme": str, "drag_rate": str,
            "latency": float, "latency_fraction": float, "jitter": float, "jitter_seed": int,
            "accelerometer": str}
# accelerometer axis: how the drag reaches the guidance, with the point's T_c as the window
ACCELEROMETERS = ("instantaneous", "average", "average-told")
METRICS = ("downrange_error_km", "altitude_error_km", "drag_error_rms",
           "drag_rate_estimate_error_rms", "drag_rate_estimate_error_max",
           "peak_bank_rate_degps", "saturated_fraction", "final_time_s", "spectral_radius")
TAIL = ("observer_stable", "termination", "status", "error")


@dataclass(frozen=True)
class Axis:
    name: str  # a key of SETTINGS, or component.variable
    values: tuple

    @property
    def is_setting(self) -> bool:
        return self.name in SETTINGS


def parse_axis(name: str, text: str) -> Axis:
    """'0.1,0.5,1' -> Axis(name, (0.1, 0.5, 1.0)); words stay words."""
    items = [x.strip() for x in str(text).split(",")]
    if not items or any(not x for x in items):
        raise ConfigurationError(f"sweep axis {name}: {text!r} must be a comma-separated list")
    kind = SETTINGS.get(name)
    values = []
    comp, _, var = name.partition(".")
    for x in items:
        v = coerce_value(comp, var, parse_value(x))
        if kind is float and not isinstance(v, float):
            raise ConfigurationError(f"sweep axis {name}: {x!r} is not a number")
        if kind is int:
            if not isinstance(v, float) or not v.is_integer():
                raise ConfigurationError(f"sweep axis {name}: {x!r} is not a whole number")
            v = int(v)
        values.append(v)
    if len(set(values)) != len(values):
        raise ConfigurationError(f"sweep axis {name}: a value is repeated in {text!r}")
    return Axis(name, tuple(values))


def grid(axes: list[Axis]) -> list[dict]:
    names = [a.name for a in axes]
    if len(set(names)) != len(names):
        raise ConfigurationError("sweep: an axis is given twice")
    return [dict(zip(names, combo)) for combo in itertools.product(*(a.values for a in axes))]


def point_experiment(base: ex.EntryExperiment, point: dict) -> ex.EntryExperiment:
    settings = {k: v for k, v in point.items()
                if k in SETTINGS and k not in ("latency_fraction", "accelerometer")}
    if "latency_fraction" in point:
        if "latency" in point:
            raise ConfigurationError("sweep: give latency or latency_fraction, not both")
        tc = settings.get("controller_period", base.controller_period)
        tc = tc if tc is not None else settings.get("comm_step", base.comm_step)
        settings["latency"] = point["latency_fraction"] * tc
    plant = dict(base.plant_parameters)
    ctrl = dict(base.controller_parameters)
    for key, value in point.items():
        if key in SETTINGS:
            continue
        comp, _, name = key.partition(".")
        if comp == "plant":
            plant[name] = value
        elif comp == "controller":
            if name == "drag_rate_source":
                settings["drag_rate"] = value
            else:
                ctrl[name] = value
        else:
            raise ConfigurationError(f"sweep axis {key}: must be one of "
                                     f"{', '.join(SETTINGS)} or plant.NAME / controller.NAME")
    mode = point.get("accelerometer")
    if mode is not None:
        if mode not in ACCELEROMETERS:
            raise ConfigurationError(f"sweep axis accelerometer: {mode!r} must be one of "
                                     + ", ".join(ACCELEROMETERS))
        tc = settings.get("controller_period", base.controller_period)
        tc = tc if tc is not None else settings.get("comm_step", base.comm_step)
        if mode != "instantaneous":
            plant["accel_average_period"] = tc
        if mode == "average-told":
            ctrl["drag_average_period"] = tc
    return replace(base, plant_parameters=plant, controller_parameters=ctrl, **settings)


def columns(axes: list[Axis]) -> list[str]:
    return ["point"] + [a.name for a in axes] + list(METRICS) + list(TAIL)


def evaluate(exp: ex.EntryExperiment, point: dict, index: int) -> dict:
    """Fly one point; never raises for a failing flight."""
    row = {"point": index, **point}
    try:
        s = run(exp, master=master_for(exp)).summary
        status, error = ("ok", "") if s["status"] == "ok" else ("failed", "no termination")
    except CosimulationError as err:
        part = getattr(err, "partial_run", None)
        s = dict(part.summary) if part is not None else {}
        status, error = "failed", one_line(str(err))
        if "observer diverged" in error:
            s["observer_stable"] = False
    except EntryCosimError as err:
        s, status, error = {}, "failed", one_line(str(err))
    for key in METRICS + ("observer_stable", "termination"):
        row[key] = s.get(key, "")
    row["status"], row["error"] = status, error
    return row


def predicted_radius(exp: ex.EntryExperiment):
    """Spectral radius of the sampled loop's linearized drag-error dynamics at this point
    (controller.timing): below 1 the loop is predicted stable. '' for a guidance FMU that
    is not ours (its gains are unknown) or an averaging window other than T_c."""
    if not exp.own_fmu("controller"):
        return ""

    ctrl = exp.controller_parameters
    gains = GuidanceGains(**{k: float(v) for k, v in ctrl.items()
                             if k in ("a", "b", "eps0", "l1", "l2", "eps")})
    tc = exp.comm_step * exp.controller_rate()
    window = float(exp.plant_parameters.get("accel_average_period", 0.0))
    told = float(ctrl.get("drag_average_period", 0.0))
    if (window and abs(window - tc) > 1e-9 * tc) or (told and abs(told - window) > 1e-9 * tc):
        return ""
    try:
        return spectral_radius(gains, tc, exp.comm_step * exp.latency_steps(),
                               method=str(ctrl.get("observer_discretization", "exact")),
                               drag_rate=exp.drag_rate, averaging=bool(window),
                               compensated=bool(told))
    except ValueError:
        return ""


def _points_task(payloads: list, ids: tuple) -> list[dict]:
    """The Dask task of points ids ((experiment JSON, point JSON) each): their rows."""
    rows = []
    for (exp_json, point_json), index in zip(payloads, ids):
        with flying(index):
            exp = on_worker(ex.EntryExperiment.from_dict(json.loads(exp_json)))
            rows.append(evaluate(exp, json.loads(point_json), index))
    return rows


def _to_json(exp: ex.EntryExperiment) -> str:
    return json.dumps(exp.to_dict(), sort_keys=True)


@dataclass
class SweepResult:
    rows: list[dict]
    files: list[Path]
    wall_time_s: float


def run_sweep(base: ex.EntryExperiment, axes: list[Axis], out_dir: str | Path, *,
              workers: int | None = None, scheduler: str | None = None, progress: bool = False,
              plots: bool = True, run_timeout: float | None = DEFAULT_RUN_TIMEOUT_S,
              worker_memory_gb: float | None = DEFAULT_WORKER_MEMORY_GB) -> SweepResult:
    """Fly every grid point and write sweep.csv, sweep.json and the figures. progress: a
    progress bar on stderr (off by default: a library call is quiet; `sweep` turns it on).
    run_timeout, worker_memory_gb: each point's wall-clock bound and each worker's memory
    limit on Dask (campaign.run_campaign's): a point past either fails alone, named."""

    if not axes:
        raise ConfigurationError("sweep: give at least one axis with a comma-separated list, "
                                 "e.g. --controller-period 0.1,0.5,1")
    points = grid(axes)
    experiments = [point_experiment(base, p) for p in points]
    problems = []
    for i, (p, e) in enumerate(zip(points, experiments)):
        try:
            check(e)
        except ConfigurationError as err:
            problems.append(f"point {i} {p}: {err}")
    if problems:
        raise ConfigurationError("sweep: " + "; ".join(problems[:10])
                                 + (f"; and {len(problems) - 10} more" if len(problems) > 10
                                    else ""))
    require_swapped_contracts(base)
    check_dispersed_names(base, [a.name for a in axes if not a.is_setting
                                    and not a.name.endswith(".drag_rate_source")], real=False)
    if scheduler:
        check_scheduler(scheduler)
    out = prepare_out_folder(out_dir)
    if base.own_fmu("plant") or base.own_fmu("controller"):
        ensure_fmus(base.fmu_dir, fmus=base.fmus)
    cols = columns(axes)
    path = out / "sweep.csv"
    rows: list[dict] = []
    t0 = time.perf_counter()
    try:
        fh = open(path, "w", newline="")
        writer = csv.DictWriter(fh, fieldnames=cols)
        writer.writeheader()
        fh.flush()
    except OSError as exc:
        raise ConfigurationError(f"{path}: cannot be written ({exc.strerror})") from None
    with fh:
        bar = ProgressBar(len(points), 0, progress)

        def record(row):
            try:  # as each point ends (a sweep interrupted keeps what it flew)
                writer.writerow(row)
                fh.flush()
            except OSError as exc:
                raise CampaignWriteError(f"{path}: cannot be written ({exc.strerror}) after "
                                         f"{len(rows)} of {len(points)} points") from None
            rows.append(row)
            bar.update(row["status"] != "ok")

        try:
            if workers == 0 and scheduler is None:
                for i, (p, e) in enumerate(zip(points, experiments)):
                    record(evaluate(e, p, i))
            else:
                tasks = {i: (_to_json(e), json.dumps(p)) for i, (p, e) in
                         enumerate(zip(points, experiments))}
                tag = hashlib.sha256(json.dumps([list(t) for t in tasks.values()])
                                     .encode()).hexdigest()[:12]

                def failed(i, reason):
                    return {"point": i, **points[i], **{k: "" for k in METRICS + TAIL},
                            "status": "failed", "error": one_line(reason)}

                run_tasks(_points_task, lambda ids: ([tasks[i] for i in ids], ids),
                          list(tasks), record, failed, base.fmu_path("plant"),
                          base.fmu_path("controller"), key=f"entry-sweep-{tag}",
                          workers=workers, scheduler=scheduler, run_timeout=run_timeout,
                          worker_memory_gb=worker_memory_gb)
        finally:
            bar.close()
    rows.sort(key=lambda r: int(r["point"]))
    for r in rows:  # the prediction, made here: on a worker the FMUs are copies of ours
        r["spectral_radius"] = predicted_radius(experiments[int(r["point"])])
    buf = io.StringIO()  # in grid order, now that all are in
    writer = csv.DictWriter(buf, fieldnames=cols)
    writer.writeheader()
    writer.writerows(rows)
    wall = time.perf_counter() - t0
    meta = {"axes": {a.name: list(a.values) for a in axes}, "points": len(points),
            "ok": sum(r["status"] == "ok" for r in rows),
            "failed": sum(r["status"] != "ok" for r in rows), "wall_time_s": wall,
            "base": json.loads(_to_json(base))}
    try:
        atomic_write_text(path, buf.getvalue())
        atomic_write_text(out / "sweep.json", json.dumps(jsonable(meta), indent=2) + "\n")
    except OSError as exc:
        raise CampaignWriteError(f"{out}: cannot be written ({exc.strerror})") from None
    files = [path, out / "sweep.json"]
    if plots:

        gains = {**{k: v for k, v in asdict(GuidanceGains()).items()},
                 **{k: float(v) for k, v in base.controller_parameters.items()
                    if k in ("a", "b", "eps0", "l1", "l2", "eps")}}
        files += sweep_figures(rows, axes, out, gains)
        names = {a.name for a in axes}
        if "controller_period" in names and names & {"latency", "latency_fraction"}:

            window = float(base.plant_parameters.get("accel_average_period", 0.0))
            files += latency_map_figure(
                rows, out, gains, drag_rate=base.drag_rate, averaging=bool(window),
                method=str(base.controller_parameters.get("observer_discretization", "exact")))
    # figures of an earlier sweep in this folder that this one did not draw go
    remove_stale(out, SWEEP_FIGURES + LATENCY_FIGURES, files)
    return SweepResult(rows, files, wall)
