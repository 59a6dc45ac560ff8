"""The paper's figures (Figs. 1-5 for state feedback, 6-10 for the observer) from one run.

Each figure is a PNG in the output folder:
  drag.png           drag acceleration D and D*; tracking error D - D*
  altitude.png       altitude and the reference's; altitude error
  velocity.png       velocity and the reference's; velocity error
  bank_fpa.png       bank angle sigma and flight-path angle gamma
  downrange.png      downrange error against the reference (and its end value vs the target)
  drag_rate.png      true drag rate and the observer's estimate; estimation error
  ground_track.png   crossrange against downrange, the target, and the lateral logic's
                     corridor +-d(V) along the flight (when the guidance gives
                     lateral_corridor)
  lateral.png        crossrange and the target offset delta (when the guidance gives
                     target_offset) against velocity, the corridor, the bank reversals
                     (sign changes of the commanded bank) marked
Time is the plant's state time (the last point is the velocity trigger). Each title names
the case and the modes that are on (lateral logic, bank actuator, energy indexing); the
error curves are against the reference at the same time, the titles also give the summary's
end errors (against the target at the trigger), which differ. The corridor is drawn only
when the lateral logic is on. A figure family owns its names in the output folder: a run
(or campaign, sweep) removes its figures that a previous one wrote and this one does not,
and says so when reporting (fmu_src/progress.py: the command line).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..fmu_src import progress
from ..fmu_src.contract import interface
from .summary import TARGET_DOWNRANGE, at_communication_time, reference


def pyplot():
    """matplotlib.pyplot on the Agg backend (figures are files, never windows)."""
    import matplotlib  # start-up: matplotlib, 1.5 s with pyplot

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # start-up: as above

    return plt


def _pair(plt, title, t, top, top_ref, top_label, bottom, bottom_label, labels):
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    a1.plot(t, top, label=labels[0])
    if top_ref is not None:
        a1.plot(t, top_ref, "--", label=labels[1])
        a1.legend()
    a1.set_xlabel("time [s]")
    a1.set_ylabel(top_label)
    a1.grid(True, alpha=0.3)
    a2.plot(t, bottom, color="C3")
    a2.set_xlabel("time [s]")
    a2.set_ylabel(bottom_label)
    a2.grid(True, alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


# What each figure needs (a swapped FMU may not give it: the figure is then left out).
NEEDS = {
    "drag.png": ("plant.drag_accel",),
    "altitude.png": ("plant.altitude",),
    "velocity.png": ("plant.velocity",),
    "bank_fpa.png": ("plant.flight_path_angle",),
    "downrange.png": ("plant.downrange",),
    "drag_rate.png": ("controller.drag_rate_estimate", "plant.drag_rate"),
    "ground_track.png": ("plant.downrange", "plant.crossrange"),
    "lateral.png": ("plant.velocity", "plant.crossrange", "controller.bank_angle"),
}
# What a figure draws when the guidance gives it (a guidance without lateral logic does not):
# the figure is drawn without it (not_drawn() says what was left out).
OPTIONAL = {
    "ground_track.png": ("controller.lateral_corridor",),
    "lateral.png": ("controller.target_offset", "controller.lateral_corridor"),
}


RUN_FIGURES = tuple(NEEDS)
CAMPAIGN_FIGURES = ("fig11_errors.png", "histograms.png", "lateral_histograms.png",
                    "floor_errors.png")


def remove_stale(out_dir: str | Path, family, written) -> list[Path]:
    """Remove the figures of this family (names) in out_dir that this call did not write:
    a previous run's, which would otherwise pass for this one's. Says which when reporting;
    returns them."""
    out = Path(out_dir)
    keep = {Path(p).name for p in written}
    gone = []
    for name in family:
        path = out / name
        if name not in keep and path.is_file():
            path.unlink()
            gone.append(path)
    if gone:
        progress.say(f"removed {', '.join(p.name for p in gone)} from {out}: a previous "
                     "run's figures, which this one does not draw")
    return gone


def _default(table, name):
    return next(v.start for v in table if v.name == name)


def modes(run_) -> dict[str, object]:
    """{"lateral": bool, "actuator": bool, "indexing": str} of a flight of the project's
    own FMUs (the parameters set, else the FMUs' defaults); {} when another FMU or an SSP
    decides them (not known here)."""
    exp = run_.experiment
    if getattr(exp, "ssp", None) is not None or not (exp.own_fmu("plant")
                                                      and exp.own_fmu("controller")):
        return {}
    params = exp.parameters()
    ctrl, plant = params["controller"], params["plant"]
    g, p = interface.GUIDANCE_VARIABLES, interface.PLANT_VARIABLES
    get = lambda d, t, n: d.get(n, _default(t, n))  # noqa: E731
    return {"lateral": bool(get(ctrl, g, "lateral")),
            "indexing": str(get(ctrl, g, "indexing")),
            "actuator": any(float(get(plant, p, n)) > 0 for n in ("bank_rate_limit",
                                                                  "bank_acceleration_limit"))}


def modes_text(m: dict) -> str:
    """'lateral logic on, bank actuator on, energy indexing' (what is on), or ''."""
    on = (["lateral logic on"] if m.get("lateral") else []) + (
        ["bank actuator on"] if m.get("actuator") else []) + (
        [f"{m['indexing']} indexing"] if m.get("indexing", "time") != "time" else [])
    return ", ".join(on)


def not_drawn(run_) -> dict[str, list[str]]:
    """{figure: the optional columns it draws that the run does not have} (figures that are
    drawn at all)."""
    col = run_.result.columns
    skip = left_out(run_)
    return {name: [c for c in cols if c not in col] for name, cols in OPTIONAL.items()
            if name not in skip and any(c not in col for c in cols)}


def reversal_indices(bank_angle) -> np.ndarray:
    """Indices k where the sign of the bank angle differs from that of the last sample
    before k with a nonzero bank (a bank reversal; a zero bank, full lift up, carries the
    previous sign and is no reversal, so a magnitude-only law in [0, pi] has none)."""
    s = np.sign(np.asarray(bank_angle, dtype=float))
    nz = np.nonzero(s)[0]
    if len(nz) < 2:
        return np.array([], dtype=int)
    flips = np.nonzero(s[nz[1:]] != s[nz[:-1]])[0] + 1
    return nz[flips]


def left_out(run_) -> dict[str, list[str]]:
    """{figure: the columns it needs that the run does not have}."""
    col = run_.result.columns
    return {name: [c for c in need if c not in col] for name, need in NEEDS.items()
            if any(c not in col for c in need)}


def figure_data(run_) -> dict[str, dict[str, np.ndarray]]:
    """The arrays each figure of make_figures plots, by file name: every figure is drawn
    from these and nothing else (tests check them against known answers). A figure whose
    columns the FMUs do not give is not in it (left_out() says which and why)."""
    col = run_.result.columns
    skip = left_out(run_)
    t = col["plant.state_time"]
    ref = reference()
    synced = at_communication_time(t, run_.result.time)
    data = {}
    if "drag.png" not in skip:
        d_ref = ref.drag_values(t)
        drag = col["plant.drag_accel"]
        data["drag.png"] = {"time": t, "drag": drag, "drag_ref": d_ref,
                            "drag_error": drag - d_ref}
    if "altitude.png" not in skip:
        data["altitude.png"] = {
            "time": t, "altitude_km": col["plant.altitude"] / 1e3,
            "altitude_ref_km": ref.state("altitude", t) / 1e3,
            "altitude_error": col["plant.altitude"] - ref.state("altitude", t)}
    if "velocity.png" not in skip:
        data["velocity.png"] = {
            "time": t, "velocity_kmps": col["plant.velocity"] / 1e3,
            "velocity_ref_kmps": ref.state("velocity", t) / 1e3,
            "velocity_error": col["plant.velocity"] - ref.state("velocity", t)}
    if "bank_fpa.png" not in skip:
        data["bank_fpa.png"] = {"time": t,
                                "bank_ref_deg": np.degrees(ref.state("bank_angle", t)),
                                "fpa_deg": np.degrees(col["plant.flight_path_angle"]),
                                "fpa_ref_deg": np.degrees(ref.state("flight_path_angle", t))}
        if "controller.bank_angle" in col:
            data["bank_fpa.png"]["bank_time"] = t[synced]
            data["bank_fpa.png"]["bank_deg"] = np.degrees(col["controller.bank_angle"][synced])
    if "downrange.png" not in skip:
        data["downrange.png"] = {
            "time": t, "downrange_error": col["plant.downrange"] - ref.state("downrange", t)}
    if "drag_rate.png" not in skip:
        # The controller's values in the last row of a flight that ended inside a step
        # belong to the next sample, not to the event: leave that row out.
        est = col["controller.drag_rate_estimate"][synced]
        true = col["plant.drag_rate"][synced]
        data["drag_rate.png"] = {"time": t[synced], "drag_rate": true, "estimate": est,
                                 "estimate_error": est - true}
    corridor = col.get("controller.lateral_corridor")
    if modes(run_).get("lateral") is False:
        corridor = None  # the guidance outputs one, but steers by no corridor
    if "ground_track.png" not in skip:
        g = {"downrange_km": col["plant.downrange"] / 1e3,
             "crossrange_km": col["plant.crossrange"] / 1e3,
             "target_downrange_km": np.array(TARGET_DOWNRANGE / 1e3)}
        if corridor is not None:
            g["corridor_downrange_km"] = col["plant.downrange"][synced] / 1e3
            g["corridor_km"] = corridor[synced] / 1e3
        data["ground_track.png"] = g
    if "lateral.png" not in skip:
        sigma = col["controller.bank_angle"][synced]
        v_s = col["plant.velocity"][synced]
        rev = reversal_indices(sigma)
        lat = {"velocity": col["plant.velocity"], "crossrange_km": col["plant.crossrange"] / 1e3,
               "sample_velocity": v_s, "reversal_velocity": v_s[rev],
               "reversal_time": t[synced][rev]}
        if "controller.target_offset" in col:
            lat["target_offset_km"] = col["controller.target_offset"][synced] / 1e3
        if corridor is not None:
            lat["corridor_km"] = corridor[synced] / 1e3
        data["lateral.png"] = lat
    return data


def make_figures(run_, out_dir: str | Path, title: str | None = None) -> list[Path]:
    """Write the figures of one EntryRun into out_dir (drawn from figure_data); returns
    their paths. A figure whose data the FMUs do not give is left out."""
    plt = pyplot()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    s = run_.summary
    case = title or (f"{'observer' if s['drag_rate_source'] == 'observer' else 'state feedback'}"
                     f", h = {s['comm_step_s']:g} s, {s['scheme']}")
    if title is None and (on := modes_text(modes(run_))):
        case += f"; {on}"
    data = figure_data(run_)
    figs = {}
    if "drag.png" in data:
        d = data["drag.png"]
        figs["drag.png"] = _pair(plt, f"Drag tracking ({case})", d["time"], d["drag"],
                                 d["drag_ref"], "D [m/s²]", d["drag_error"], "D − D* [m/s²]",
                                 ("D", "D*"))
    if "altitude.png" in data:
        a = data["altitude.png"]
        end = (f"\ncurve: against the reference at the same time (end {a['altitude_error'][-1]:.3f}"
               " m); at the trigger against the target altitude: "
               + (f"{s['altitude_error_km'] * 1e3:.3f} m" if s.get("altitude_error_km")
                  is not None else "not given"))
        figs["altitude.png"] = _pair(plt, f"Altitude ({case}){end}", a["time"], a["altitude_km"],
                                     a["altitude_ref_km"], "altitude [km]", a["altitude_error"],
                                     "altitude − reference [m]", ("flown", "reference"))
    if "velocity.png" in data:
        v = data["velocity.png"]
        figs["velocity.png"] = _pair(plt, f"Velocity ({case})", v["time"], v["velocity_kmps"],
                                     v["velocity_ref_kmps"], "velocity [km/s]",
                                     v["velocity_error"], "velocity − reference [m/s]",
                                     ("flown", "reference"))
    if "bank_fpa.png" in data:
        figs["bank_fpa.png"] = _bank_fpa(plt, data["bank_fpa.png"], case)
    if "downrange.png" in data:
        figs["downrange.png"] = _downrange(plt, data["downrange.png"], s, case)
    if "drag_rate.png" in data:
        e = data["drag_rate.png"]
        figs["drag_rate.png"] = _pair(plt, f"Drag rate ({case})", e["time"], e["drag_rate"],
                                      e["estimate"], "dD/dt [m/s³]", e["estimate_error"],
                                      "estimate − true [m/s³]", ("true", "observer estimate"))
    if "ground_track.png" in data:
        figs["ground_track.png"] = _ground_track(plt, data["ground_track.png"], case,
                                                 modes(run_).get("lateral"))
    if "lateral.png" in data:
        figs["lateral.png"] = _lateral(plt, data["lateral.png"], case)
    paths = []
    for name, fig in figs.items():
        path = save(fig, out / name)
        paths.append(path)
    remove_stale(out, RUN_FIGURES, paths)
    return paths


def _bank_fpa(plt, b, case):
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    if "bank_deg" in b:
        a1.plot(b["bank_time"], b["bank_deg"], label="σ")
    a1.plot(b["time"], b["bank_ref_deg"], "--", label="reference σ(V)")
    a1.set_ylabel("bank angle σ [deg]")
    a1.legend()
    a2.plot(b["time"], b["fpa_deg"], label="γ")
    a2.plot(b["time"], b["fpa_ref_deg"], "--", label="reference")
    a2.set_ylabel("flight-path angle γ [deg]")
    a2.legend()
    for ax in (a1, a2):
        ax.set_xlabel("time [s]")
        ax.grid(True, alpha=0.3)
    fig.suptitle(f"Bank angle and flight-path angle ({case})")
    fig.tight_layout()
    return fig


def _ground_track(plt, g, case, lateral=None):
    fig, ax = plt.subplots(figsize=(9, 4))
    if "corridor_km" in g:
        ax.fill_between(g["corridor_downrange_km"], -g["corridor_km"], g["corridor_km"],
                        color="C2", alpha=0.2, label="corridor ±d(V) on the target offset")
    ax.plot(g["downrange_km"], g["crossrange_km"], label="crossrange")
    ax.plot([float(g["target_downrange_km"])], [0.0], "k*", ms=12, label="target")
    ax.set_xlabel("downrange [km]")
    ax.set_ylabel("crossrange [km] (+ left of the entry great circle)")
    note = ("" if "corridor_km" in g else "\n(no corridor: the lateral logic is off)"
            if lateral is False else "\n(no corridor: the guidance gives no lateral_corridor)")
    ax.set_title(f"Ground track ({case}){note}", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def _lateral(plt, d, case):
    fig, ax = plt.subplots(figsize=(9, 4))
    if "corridor_km" in d:
        ax.fill_between(d["sample_velocity"], -d["corridor_km"], d["corridor_km"], color="C2",
                        alpha=0.2, label="corridor ±d(V)")
    ax.plot(d["velocity"], d["crossrange_km"], label="crossrange")
    if "target_offset_km" in d:
        ax.plot(d["sample_velocity"], d["target_offset_km"], color="C1",
                label="target offset δ (guidance)")
    for k, v in enumerate(d["reversal_velocity"]):
        ax.axvline(v, color="C3", ls=":", lw=1, label="bank reversal" if k == 0 else None)
    ax.invert_xaxis()  # the flight goes from entry (left) to the trigger (right)
    ax.set_xlabel("velocity [m/s]")
    ax.set_ylabel("crossrange, target offset δ [km]\n(+ left of the entry great circle)")
    ax.set_title(f"Crossrange and target offset against velocity ({case}): "
                 f"{len(d['reversal_velocity'])} reversals", fontsize=10)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def _downrange(plt, r, s, case):
    fig, ax = plt.subplots(figsize=(6.5, 4))
    ax.plot(r["time"], r["downrange_error"], color="C3")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("downrange − reference [m]")
    at_trigger = ("not given" if s.get("downrange_error_km") is None else
                  f"{s['downrange_error_km'] * 1e3:.3f} m")
    ax.set_title(f"Downrange error ({case})\ncurve: against the reference at the same time "
                 f"(end {r['downrange_error'][-1]:.3f} m)\nat the trigger, against the "
                 f"{TARGET_DOWNRANGE / 1e3:.2f} km target: {at_trigger}", fontsize=9)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


HISTOGRAM_BINS = 40
HISTOGRAMS = ("downrange_error_km", "altitude_error_km", "crossrange_km", "miss_km")


def _histogram(x: np.ndarray, bins: int = HISTOGRAM_BINS):
    """(counts, edges) of np.histogram(x, bins), or None without values."""
    return np.histogram(x, bins=bins) if len(x) else None


def campaign_figure_data(rows) -> dict | None:
    """What Fig. 11 and the histograms plot, from rows in memory: the runs that reached the
    velocity trigger, with their downrange and altitude errors, crossrange and miss distance
    [km] (every one: no sample), their count and that of the others, and each histogram as
    (counts, edges) over HISTOGRAM_BINS bins (crossrange and miss: their finite values;
    None without any). None when no run reached the trigger. A campaign's figures come
    from the same record built from runs.csv in chunks (studies/campaign/figures.py)."""
    ok = [r for r in rows if r["status"] == "ok" and r["termination"] == "velocity-trigger"]
    if not ok:
        return None
    data = {"run": np.array([int(r["run"]) for r in ok]),
            "downrange_error_km": np.array([float(r["downrange_error_km"]) for r in ok]),
            "altitude_error_km": np.array([float(r["altitude_error_km"]) for r in ok]),
            "crossrange_km": np.array([as_float(r.get("crossrange_km")) for r in ok]),
            "miss_km": np.array([as_float(r.get("miss_km")) for r in ok]),
            "others": np.array(len(rows) - len(ok)), "count": len(ok)}
    data["histograms"] = {k: _histogram(x[np.isfinite(x)]) for k, x in data.items()
                          if k in HISTOGRAMS}
    return data


def _hist(ax, hist, **kw) -> None:
    """A histogram from its (counts, edges), drawn as ax.hist draws the values."""
    if hist is not None:
        counts, edges = hist
        ax.hist(edges[:-1], bins=edges, weights=counts, **kw)


def campaign_figures(rows, out_dir: str | Path) -> list[Path]:
    """Fig. 11 and the histograms (draw_campaign_figures) of rows in memory."""
    return draw_campaign_figures(campaign_figure_data(rows), out_dir)


def draw_campaign_figures(data: dict | None, out_dir: str | Path) -> list[Path]:
    """Fig. 11 (downrange and altitude error of every run, or of a sample of them: data
    says, campaign_figure_data) and their histograms; the crossrange and miss-distance
    histograms (lateral_histograms.png) when the runs have them (a plant without crossrange
    leaves them blank)."""
    if data is None:
        return []
    plt = pyplot()
    out = Path(out_dir)
    idx, dr, dh = data["run"], data["downrange_error_km"], data["altitude_error_km"]
    n_bad, count = int(data["others"]), int(data["count"])
    note = f"{count} runs at the velocity trigger" + (f", {n_bad} others" if n_bad else "")
    shown = "" if len(idx) == count else f" (a sample of {len(idx)} shown)"
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    a1.plot(idx, dr, ".", ms=3)
    a1.set_ylabel("downrange error [km]")
    a2.plot(idx, dh, ".", ms=3, color="C1")
    a2.set_ylabel("altitude error [km]")
    for a in (a1, a2):
        a.set_xlabel("run")
        a.grid(True, alpha=0.3)
    fig.suptitle(f"Monte Carlo study (Fig. 11): {note}{shown}")
    fig.tight_layout()
    fig11 = save(fig, out / "fig11_errors.png")
    hist = data["histograms"]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    _hist(a1, hist["downrange_error_km"])
    a1.set_xlabel("downrange error [km]")
    _hist(a2, hist["altitude_error_km"], color="C1")
    a2.set_xlabel("altitude error [km]")
    for a in (a1, a2):
        a.set_ylabel("runs")
        a.grid(True, alpha=0.3)
    fig.suptitle(f"Monte Carlo error distributions: {note}")
    fig.tight_layout()
    paths = [fig11, save(fig, out / "histograms.png")]
    if hist["crossrange_km"] is not None or hist["miss_km"] is not None:
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
        _hist(a1, hist["crossrange_km"], color="C2")
        a1.set_xlabel("crossrange at the trigger [km] (+ left)")
        _hist(a2, hist["miss_km"], color="C4")
        a2.set_xlabel("miss distance to the target [km]")
        for a in (a1, a2):
            a.set_ylabel("runs")
            a.grid(True, alpha=0.3)
        fig.suptitle(f"Monte Carlo lateral distributions: {note}")
        fig.tight_layout()
        paths.append(save(fig, out / "lateral_histograms.png"))
    remove_stale(out, CAMPAIGN_FIGURES, paths)  # (floor_errors.png: drawn after, if at all)
    return paths


def save(fig, path, dpi: int = 110) -> Path:
    """Write a figure as a PNG and close it; the path written."""
    path = Path(path)
    fig.savefig(path, dpi=dpi)
    pyplot().close(fig)
    return path


def as_float(x) -> float:
    """A CSV cell as a float (nan when blank or not a number)."""
    try:
        return float(x)
    except (TypeError, ValueError):
        return float("nan")


def indexing_label(label: str) -> str:
    """'time' -> 'time indexing', 'energy + range update' -> 'energy indexing + range
    update' (a mode label of campaign_stats.mode_label, as a legend says it)."""
    head, _, rest = label.partition(" ")
    if head in ("time", "energy") and "indexing" not in label:
        return f"{head} indexing" + (f" {rest}" if rest else "")
    return label


@dataclass
class FloorPoints:
    """What floor_figure draws of one mode: per run that ended ok at the trigger with a floor
    (all of them, or a sample: count says how many there are), its C_L/C_D relative to
    nominal, downrange error, floor, altitude error and altitude floor [km]; and the std
    (ddof 1) of the downrange error over all of them (nan for fewer than two)."""

    lift_drag: np.ndarray
    downrange_error_km: np.ndarray
    floor_km: np.ndarray
    altitude_error_km: np.ndarray
    altitude_floor_km: np.ndarray
    downrange_std_km: float
    count: int


def floor_points(rows) -> FloorPoints | None:
    """FloorPoints of runs.csv rows in memory (None when none has a floor)."""
    ok = [r for r in rows if r.get("status") == "ok" and r.get("floor_km", "") != ""
          and r.get("termination") == "velocity-trigger"]
    if not ok:
        return None

    def col(name):
        return np.array([as_float(r.get(name)) for r in ok])

    dr = col("downrange_error_km")
    return FloorPoints(col("plant.cl_factor") / col("plant.cd_factor"), dr, col("floor_km"),
                       col("altitude_error_km"), col("altitude_floor_km"),
                       float(dr.std(ddof=1)) if len(dr) > 1 else float("nan"), len(ok))


def floor_figure(modes: dict, out_path: str | Path, title: str | None = None) -> Path | None:
    """Each mode's downrange and altitude error per run against the run's floor, on the same
    draws. modes: {label: runs.csv rows with the floor columns, or their FloorPoints}. Left:
    downrange error against C_L/C_D relative to nominal, with the downrange floor (0 where
    the target is reachable); right: altitude error against the altitude floor of a drag
    tracker."""
    plt = pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.6))
    drawn = False
    floor_drawn = False
    sampled = []
    for k, (label, rows) in enumerate(modes.items()):
        p = rows if isinstance(rows, FloorPoints) else floor_points(rows)
        if p is None:
            continue
        ld, dr, fl = p.lift_drag, p.downrange_error_km, p.floor_km
        dh, hf = p.altitude_error_km, p.altitude_floor_km
        if len(dr) < p.count:
            sampled.append(f"{len(dr)} of {p.count}")
        if not floor_drawn:
            a1.plot(ld, fl, "o", ms=4, mfc="none", mec="k", mew=0.6,
                    label="floor (full lift up/down)", zorder=5)
            a2.plot(hf, hf, "k-", lw=1, label="altitude floor", zorder=5)
            floor_drawn = True
        label = indexing_label(label)
        a1.plot(ld, dr, ".", ms=2.5, color=f"C{k}", label=f"{label} (std {p.downrange_std_km:.2f} km)")
        a2.plot(hf, dh, ".", ms=2.5, color=f"C{k}", label=label)
        drawn = True
    if not drawn:
        plt.close(fig)
        return None
    a1.set_xlabel("C_L / C_D relative to nominal")
    a1.set_ylabel("downrange error [km]")
    a2.set_xlabel("altitude floor of a drag tracker [km]")
    a2.set_ylabel("altitude error [km]")
    for a in (a1, a2):
        a.grid(True, alpha=0.3)
        a.legend(fontsize=8, markerscale=3)
    fig.suptitle((title or "Error of each run against its physical floor (same draws)")
                 + (f" (a sample of {', '.join(sampled)} runs shown)" if sampled else ""))
    fig.tight_layout()
    return save(fig, out_path, dpi=100)
