"""The sweep's figures: the error against the swept period (sweep_errors.png), the observer's
stability map over period and epsilon with the predicted boundary (stability_map.png), and
the latency map (latency_map.png) against the sampled loop's predicted limit."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ...entry.plots import as_float, pyplot, remove_stale, save
from ...controller import observer_matrices, stability_limit
from ...controller import GuidanceGains
from ...controller.timing import latency_limit
from ...fmu_src.contract import interface

SWEEP_FIGURES = ("sweep_errors.png", "stability_map.png")
LATENCY_FIGURES = ("latency_map.png", "latency_errors.png")


def stability_boundary(disc: str, gains: dict, eps_values) -> tuple[np.ndarray, np.ndarray]:
    """The stability map's predicted boundary: (eps, largest stable T_c) over 200 values of
    eps from 0.8 x the smallest to 1.2 x the largest given, for one discretization."""

    eps = np.linspace(min(eps_values) * 0.8, max(eps_values) * 1.2, 200)
    lim = np.array([stability_limit(disc, observer_matrices(
        gains["a"], gains["b"], gains["eps0"], gains["l1"], gains["l2"], e)[0]) for e in eps])
    return eps, lim


# a swept name -> what an axis calls it, with its unit
AXIS_LABELS = {"controller_period": "controller period T_c [s]",
               "comm_step": "communication step h [s]", "latency": "command latency L [s]",
               "jitter": "sample-time jitter J [s]", "controller.eps": "observer ε [s]"}


def axis_label(name: str) -> str:
    """The label of a swept quantity's axis: its meaning and unit where known (a parameter
    of the FMUs: its unit from the contract's table), else its name."""
    if name in AXIS_LABELS:
        return AXIS_LABELS[name]
    comp, _, var = name.partition(".")
    table = {"plant": interface.PLANT_VARIABLES, "controller": interface.GUIDANCE_VARIABLES}
    v = next((v for v in table.get(comp, ()) if v.name == var), None)
    return f"{name} [{v.unit}]" if v is not None and v.unit else name


def plain_ticks(ax, values) -> None:
    """Ticks at the swept values, written as numbers ("0.5", "60"), not as powers of ten
    (a log axis's default "6×10¹"), when there are few enough to read."""
    from matplotlib.ticker import FixedLocator, NullFormatter, NullLocator  # start-up: matplotlib, as pyplot()

    values = [v for v in values if np.isfinite(v)]
    if not values or len(values) > 12:
        return
    ax.xaxis.set_major_locator(FixedLocator(values))
    ax.xaxis.set_minor_locator(NullLocator())
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xticks(values, [f"{v:g}" for v in values])


def sweep_figures(rows, axes, out_dir: str | Path, gains: dict | None = None) -> list[Path]:
    """sweep_errors.png: downrange error and drag-rate estimation error against the swept
    period, one line per combination of the other axes; stability_map.png over
    (controller period, controller.eps), one panel per observer discretization, with the
    predicted stability limit of each discretization drawn in."""
    plt = pyplot()
    out = Path(out_dir)
    names = [a.name for a in axes]
    numeric = [a.name for a in axes if len(a.values) > 1
               and all(isinstance(v, float) for v in a.values)]
    # x: the swept sample period if there is one, else the first numeric axis given
    xname = next((n for n in ("controller_period", "comm_step") if n in numeric),
                 numeric[0] if numeric else None)
    if xname is None:
        remove_stale(out, SWEEP_FIGURES, [])
        return []
    others = [n for n in names if n != xname]
    groups: dict[tuple, list] = {}
    for r in rows:
        groups.setdefault(tuple(r[n] for n in others), []).append(r)
    paths = []
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.5))
    for key, rs in groups.items():
        rs = sorted(rs, key=lambda r: as_float(r[xname]))
        good = [r for r in rs if r["status"] == "ok" and r.get("observer_stable") is not False]
        bad = [r for r in rs if r not in good]
        label = ", ".join(f"{n.split('.')[-1]}={v}" for n, v in zip(others, key)
                          if len(next(a for a in axes if a.name == n).values) > 1) or "all"
        x = [as_float(r[xname]) for r in good]
        line, = a1.plot(x, [abs(as_float(r["downrange_error_km"])) * 1e3 for r in good], "o-",
                        label=label, ms=4)
        a2.plot(x, [as_float(r["drag_rate_estimate_error_rms"]) for r in good], "o-", ms=4,
                color=line.get_color())
        for a in (a1, a2):
            for r in bad:
                a.axvline(as_float(r[xname]), color=line.get_color(), ls=":", alpha=0.6)
    a1.set_ylabel("|downrange error| [m]")
    a2.set_ylabel("RMS drag-rate estimation error [m/s³]")
    xs = sorted({as_float(r[xname]) for r in rows})
    for a in (a1, a2):
        a.set_xlabel(axis_label(xname))
        a.set_yscale("log")
        if xname in ("controller_period", "comm_step", "controller.eps") or (
                xs and xs[0] > 0 and xs[-1] / xs[0] >= 20):  # a wide positive range: log
            a.set_xscale("log")
        plain_ticks(a, xs)
        a.grid(True, which="both", alpha=0.3)
    a1.legend(fontsize=8)
    fig.suptitle(f"Sweep: errors against the {axis_label(xname)} (dotted: unstable or failed)")
    fig.tight_layout()
    p = save(fig, out / "sweep_errors.png")
    paths.append(p)

    if "controller_period" in numeric and "controller.eps" in numeric:
        disc_name = "controller.observer_discretization"
        discs = sorted({r.get(disc_name, "exact") for r in rows}) if disc_name in names \
            else ["exact"]
        fig, axs = plt.subplots(1, len(discs), figsize=(5.5 * len(discs), 4.5), squeeze=False)
        for ax, disc in zip(axs[0], discs):
            rs = [r for r in rows if r.get(disc_name, disc) == disc]
            for stable, style in ((True, dict(marker="o", color="C2", label="stable")),
                                  (False, dict(marker="x", color="C3", label="unstable"))):
                sel = [r for r in rs if (r["status"] == "ok" and r.get("observer_stable")
                                         is not False) == stable]
                ax.scatter([as_float(r["controller_period"]) for r in sel],
                           [as_float(r["controller.eps"]) for r in sel], **style)
            if gains is not None and disc != "exact":
                eps, lim = stability_boundary(disc, gains, [as_float(r["controller.eps"]) for r in rs])
                ax.plot(lim, eps, "k--", label="predicted limit")
            ax.set_xlabel("controller period T_c [s]")
            ax.set_ylabel("observer ε [s]")
            ax.set_title(f"observer discretization: {disc}")
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=8)
        fig.tight_layout()
        p = save(fig, out / "stability_map.png")
        paths.append(p)
    remove_stale(out, SWEEP_FIGURES, paths)
    return paths


def loop_stable_in_flight(row) -> bool:
    """A flown point's loop is stable when the flight ended normally and the bank never
    reached its limits: the reference leaves |cos sigma| well inside 1, so in a flight that
    starts on it only a growing oscillation of the drag error drives the command there."""
    return row["status"] == "ok" and as_float(row.get("saturated_fraction")) == 0.0


def latency_map_data(rows, gains: dict, drag_rate: str = "observer", averaging=False,
                     method: str = "exact") -> dict:
    """What latency_map.png draws: the flown points (T_c, L, stable in flight) and the
    predicted boundary L_max(T_c) of controller.timing.latency_limit on a fine grid."""

    tc = np.array([as_float(r["controller_period"]) for r in rows])
    lat = np.array([as_float(r["latency"]) if "latency" in r
                    else as_float(r["latency_fraction"]) * as_float(r["controller_period"]) for r in rows])
    stable = np.array([loop_stable_in_flight(r) for r in rows])
    g = GuidanceGains(**{k: float(v) for k, v in gains.items()
                         if k in ("a", "b", "eps0", "l1", "l2", "eps")})
    grid_t = np.linspace(min(tc.min(), 0.1), tc.max() * 1.05, 300)
    boundary = np.array([latency_limit(g, t, drag_rate=drag_rate, averaging=averaging,
                                       method=method) for t in grid_t])
    predicted = np.array([as_float(r.get("spectral_radius")) < 1.0 for r in rows])
    return {"controller_period": tc, "latency": lat, "stable_in_flight": stable,
            "predicted_stable": predicted, "boundary_period": grid_t,
            "boundary_latency": boundary}


def latency_map_figure(rows, out_dir: str | Path, gains: dict, **kw) -> list[Path]:
    """latency_map.png: flown points over (T_c, L), stable or not in flight, against the
    predicted largest tolerable latency (the loop is predicted unstable above the curve
    and to the right of where it ends)."""

    plt = pyplot()
    d = latency_map_data(rows, gains, **kw)
    fig, ax = plt.subplots(figsize=(7, 5))
    ok = d["stable_in_flight"]
    agree = ok == d["predicted_stable"]
    ax.scatter(d["controller_period"][ok], d["latency"][ok], marker="o", color="C2",
               label="flown: stable (bank never saturated)")
    ax.scatter(d["controller_period"][~ok], d["latency"][~ok], marker="x", color="C3",
               label="flown: unstable (limit cycle at the bank limit)")
    ax.scatter(d["controller_period"][~agree], d["latency"][~agree], s=160,
               facecolors="none", edgecolors="k", label="prediction disagrees")
    bt, bl = d["boundary_period"], d["boundary_latency"]
    ax.plot(bt, np.minimum(bt, np.nan_to_num(bl, nan=np.nan)), "k-",
            label="predicted largest latency L_max(T_c)")
    ax.plot(bt, bt, color="0.6", lw=0.8, ls=":", label="L = T_c")
    ax.set_xlabel("guidance period T_c [s]")
    ax.set_ylabel("command latency L [s]")
    ax.set_title("Sampled loop with latency: predicted stability limit vs flights")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    p = save(fig, Path(out_dir) / "latency_map.png")
    paths = [p]

    # errors against latency, one line per period
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.5))
    for k, tc in enumerate(sorted(set(d["controller_period"]))):
        sel = [i for i in np.argsort(d["latency"]) if d["controller_period"][i] == tc]
        lat = d["latency"][sel]
        ok = d["stable_in_flight"][sel]
        dr = np.array([abs(as_float(rows[i]["downrange_error_km"])) * 1e3 for i in sel])
        est = np.array([as_float(rows[i]["drag_rate_estimate_error_rms"]) for i in sel])
        line, = a1.plot(lat, dr, "-", color=f"C{k % 10}", label=f"T_c = {tc:g} s")
        a2.plot(lat, est, "-", color=line.get_color())
        for a, y in ((a1, dr), (a2, est)):
            a.plot(lat[ok], y[ok], "o", color=line.get_color(), ms=4)
            a.plot(lat[~ok], y[~ok], "x", color=line.get_color(), ms=6)
    a1.set_ylabel("|downrange error| [m]")
    a2.set_ylabel("RMS drag-rate estimation error [m/s³]")
    for a in (a1, a2):
        a.set_xlabel("command latency L [s]")
        a.set_yscale("log")
        a.grid(True, which="both", alpha=0.3)
    a1.legend(fontsize=8)
    fig.suptitle("Errors against latency (o: stable in flight, x: bank limit cycle)")
    fig.tight_layout()
    p = save(fig, Path(out_dir) / "latency_errors.png")
    paths.append(p)
    return paths
