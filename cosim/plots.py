"""The paper's figures (Figs. 1-5 for state feedback, 6-10 for the observer) from one run.

Each figure is a PNG in the output folder:
  drag.png           drag acceleration D and D*; tracking error D - D*
  altitude.png       altitude and the reference's; altitude error
  velocity.png       velocity and the reference's; velocity error
  bank_fpa.png       bank angle sigma and flight-path angle gamma
  downrange.png      downrange error against the reference (and its end value vs the target)
  drag_rate.png      true drag rate and the observer's estimate; estimation error
Time is the plant's state time (the last point is the velocity trigger).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .experiment import reference


def _pyplot():
    import matplotlib  # noqa: PLC0415

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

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


def make_figures(run_, out_dir: str | Path, title: str | None = None) -> list[Path]:
    """Write the figures of one EntryRun into out_dir; returns their paths."""
    plt = _pyplot()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    col = run_.result.columns
    t = col["plant.state_time"]
    ref = reference()
    s = run_.summary
    case = title or (f"{'observer' if s['drag_rate_source'] == 'observer' else 'state feedback'}"
                     f", h = {s['comm_step_s']:g} s, {s['scheme']}")
    d_ref = np.array([ref.drag(x)[0] for x in t])
    drag = col["plant.drag_accel"]
    figs = {
        "drag.png": _pair(plt, f"Drag tracking ({case})", t, drag, d_ref, "D [m/s²]",
                          drag - d_ref, "D − D* [m/s²]", ("D", "D*")),
        "altitude.png": _pair(plt, f"Altitude ({case})", t, col["plant.altitude"] / 1e3,
                              ref.state("altitude", t) / 1e3, "altitude [km]",
                              col["plant.altitude"] - ref.state("altitude", t),
                              "altitude − reference [m]", ("flown", "reference")),
        "velocity.png": _pair(plt, f"Velocity ({case})", t, col["plant.velocity"] / 1e3,
                              ref.state("velocity", t) / 1e3, "velocity [km/s]",
                              col["plant.velocity"] - ref.state("velocity", t),
                              "velocity − reference [m/s]", ("flown", "reference")),
    }
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    bank_col = "controller.bank_angle" if "controller.bank_angle" in col else None
    if bank_col:
        k = t == run_.result.time
        a1.plot(t[k], np.degrees(col[bank_col][k]), label="σ")
    a1.plot(t, np.degrees(ref.state("bank_angle", t)), "--", label="reference σ(V)")
    a1.set_ylabel("bank angle σ [deg]")
    a1.legend()
    a2.plot(t, np.degrees(col["plant.flight_path_angle"]), label="γ")
    a2.plot(t, np.degrees(ref.state("flight_path_angle", t)), "--", label="reference")
    a2.set_ylabel("flight-path angle γ [deg]")
    a2.legend()
    for a in (a1, a2):
        a.set_xlabel("time [s]")
        a.grid(True, alpha=0.3)
    fig.suptitle(f"Bank angle and flight-path angle ({case})")
    fig.tight_layout()
    figs["bank_fpa.png"] = fig

    fig, ax = plt.subplots(figsize=(6.5, 4))
    ax.plot(t, col["plant.downrange"] - ref.state("downrange", t), color="C3")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("downrange − reference [m]")
    ax.set_title(f"Downrange error ({case})\nat the trigger: "
                 f"{s['downrange_error_km'] * 1e3:.3f} m vs the 723.32 km target")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    figs["downrange.png"] = fig

    if "controller.drag_rate_estimate" in col:
        # The controller's values in the last row of a flight that ended inside a step
        # belong to the next sample, not to the event: leave that row out.
        k = t == run_.result.time
        est = col["controller.drag_rate_estimate"][k]
        true = col["plant.drag_rate"][k]
        figs["drag_rate.png"] = _pair(plt, f"Drag rate ({case})", t[k], true, est,
                                      "dD/dt [m/s³]", est - true, "estimate − true [m/s³]",
                                      ("true", "observer estimate"))
    paths = []
    for name, fig in figs.items():
        path = out / name
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


def campaign_figures(rows, out_dir: str | Path) -> list[Path]:
    """Fig. 11 (downrange and altitude error of every run) and their histograms."""
    plt = _pyplot()
    out = Path(out_dir)
    ok = [r for r in rows if r["status"] == "ok" and r["termination"] == "velocity-trigger"]
    if not ok:
        return []
    idx = np.array([int(r["run"]) for r in ok])
    dr = np.array([float(r["downrange_error_km"]) for r in ok])
    dh = np.array([float(r["altitude_error_km"]) for r in ok])
    n_bad = len(rows) - len(ok)
    note = f"{len(ok)} runs at the velocity trigger" + (f", {n_bad} others" if n_bad else "")
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    a1.plot(idx, dr, ".", ms=3)
    a1.set_ylabel("downrange error [km]")
    a2.plot(idx, dh, ".", ms=3, color="C1")
    a2.set_ylabel("altitude error [km]")
    for a in (a1, a2):
        a.set_xlabel("run")
        a.grid(True, alpha=0.3)
    fig.suptitle(f"Monte Carlo study (Fig. 11): {note}")
    fig.tight_layout()
    fig11 = out / "fig11_errors.png"
    fig.savefig(fig11, dpi=110)
    plt.close(fig)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    a1.hist(dr, bins=40)
    a1.set_xlabel("downrange error [km]")
    a2.hist(dh, bins=40, color="C1")
    a2.set_xlabel("altitude error [km]")
    for a in (a1, a2):
        a.set_ylabel("runs")
        a.grid(True, alpha=0.3)
    fig.suptitle(f"Monte Carlo error distributions: {note}")
    fig.tight_layout()
    hist = out / "histograms.png"
    fig.savefig(hist, dpi=110)
    plt.close(fig)
    return [fig11, hist]


def _f(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return float("nan")


def sweep_figures(rows, axes, out_dir: str | Path, gains: dict | None = None) -> list[Path]:
    """sweep_errors.png: downrange error and drag-rate estimation error against the swept
    period, one line per combination of the other axes; stability_map.png over
    (controller period, controller.eps), one panel per observer discretization, with the
    predicted stability limit of each discretization drawn in."""
    plt = _pyplot()
    out = Path(out_dir)
    names = [a.name for a in axes]
    numeric = [a.name for a in axes if len(a.values) > 1
               and all(isinstance(v, float) for v in a.values)]
    # x: the swept sample period if there is one, else the first numeric axis given
    xname = next((n for n in ("controller_period", "comm_step") if n in numeric),
                 numeric[0] if numeric else None)
    if xname is None:
        return []
    others = [n for n in names if n != xname]
    groups: dict[tuple, list] = {}
    for r in rows:
        groups.setdefault(tuple(r[n] for n in others), []).append(r)
    paths = []
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.5))
    for key, rs in groups.items():
        rs = sorted(rs, key=lambda r: _f(r[xname]))
        good = [r for r in rs if r["status"] == "ok" and r.get("observer_stable") is not False]
        bad = [r for r in rs if r not in good]
        label = ", ".join(f"{n.split('.')[-1]}={v}" for n, v in zip(others, key)
                          if len(next(a for a in axes if a.name == n).values) > 1) or "all"
        x = [_f(r[xname]) for r in good]
        line, = a1.plot(x, [abs(_f(r["downrange_error_km"])) * 1e3 for r in good], "o-",
                        label=label, ms=4)
        a2.plot(x, [_f(r["drag_rate_estimate_error_rms"]) for r in good], "o-", ms=4,
                color=line.get_color())
        for a in (a1, a2):
            for r in bad:
                a.axvline(_f(r[xname]), color=line.get_color(), ls=":", alpha=0.6)
    a1.set_ylabel("|downrange error| [m]")
    a2.set_ylabel("RMS drag-rate estimation error [m/s³]")
    for a in (a1, a2):
        a.set_xlabel(xname)
        a.set_yscale("log")
        if xname in ("controller_period", "comm_step", "controller.eps"):
            a.set_xscale("log")
        a.grid(True, which="both", alpha=0.3)
    a1.legend(fontsize=8)
    fig.suptitle(f"Sweep: errors against {xname} (dotted: unstable or failed)")
    fig.tight_layout()
    p = out / "sweep_errors.png"
    fig.savefig(p, dpi=110)
    plt.close(fig)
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
                ax.scatter([_f(r["controller_period"]) for r in sel],
                           [_f(r["controller.eps"]) for r in sel], **style)
            if gains is not None and disc != "exact":
                from .controller import observer_matrices, stability_limit  # noqa: PLC0415

                import numpy as np  # noqa: PLC0415

                eps = np.linspace(min(_f(r["controller.eps"]) for r in rs) * 0.8,
                                  max(_f(r["controller.eps"]) for r in rs) * 1.2, 200)
                lim = [stability_limit(disc, observer_matrices(
                    gains["a"], gains["b"], gains["eps0"], gains["l1"], gains["l2"], e)[0])
                    for e in eps]
                ax.plot(lim, eps, "k--", label="predicted limit")
            ax.set_xlabel("controller period T_c [s]")
            ax.set_ylabel("observer ε [s]")
            ax.set_title(f"observer discretization: {disc}")
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=8)
        fig.tight_layout()
        p = out / "stability_map.png"
        fig.savefig(p, dpi=110)
        plt.close(fig)
        paths.append(p)
    return paths


def floor_figure(modes: dict, out_path: str | Path, title: str | None = None) -> Path | None:
    """Each mode's downrange and altitude error per run against the run's floor, on the same
    draws. modes: {label: runs.csv rows with the floor columns}. Left: downrange error
    against C_L/C_D relative to nominal, with the downrange floor (0 where the target is
    reachable); right: altitude error against the altitude floor of a drag tracker."""
    plt = _pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.6))
    drawn = False
    floor_drawn = False
    for k, (label, rows) in enumerate(modes.items()):
        ok = [r for r in rows if r.get("status") == "ok" and r.get("floor_km", "") != ""
              and r.get("termination") == "velocity-trigger"]
        if not ok:
            continue
        ld = np.array([_f(r["plant.cl_factor"]) / _f(r["plant.cd_factor"]) for r in ok])
        dr = np.array([_f(r["downrange_error_km"]) for r in ok])
        fl = np.array([_f(r["floor_km"]) for r in ok])
        dh = np.array([_f(r["altitude_error_km"]) for r in ok])
        hf = np.array([_f(r["altitude_floor_km"]) for r in ok])
        if not floor_drawn:
            a1.plot(ld, fl, "o", ms=4, mfc="none", mec="k", mew=0.6,
                    label="floor (full lift up/down)", zorder=5)
            a2.plot(hf, hf, "k-", lw=1, label="altitude floor", zorder=5)
            floor_drawn = True
        a1.plot(ld, dr, ".", ms=2.5, color=f"C{k}", label=f"{label} (std {dr.std(ddof=1):.2f} km)")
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
    fig.suptitle(title or "Error of each run against its physical floor (same draws)")
    fig.tight_layout()
    path = Path(out_path)
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
