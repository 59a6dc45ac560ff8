"""The sample-rate question with a real actuator: guidance period and observer epsilon swept
with the lateral logic and the 20 deg/s, 5 deg/s^2 bank actuator (vectorised prototype).

    python benchmarks/lateral_timing.py [--runs 200] [--json benchmarks/results_lateral_timing.json]
                                        [--out docs/figures/lateral]   (writes timing.png)

Each case flies the same draws (the first `runs` of the paper's campaign, seed 0) with
benchmarks/lateral_study.fly: Monte Carlo gains but the observer's eps, energy indexing, the
range update, controller/lateral.py's design (observer fed the flown bank), the plant
stepped at H = 0.1 s and the guidance sampled every T (command held, observer discretized
for T). Against it, the prediction of controller/timing.py: the spectral radius of the
linear sampled loop (no actuator, no saturation), whose period limit T*(eps) is where it
crosses 1. The actuator is taken in twice: (1) as a pure delay, its equivalent latency (the
mean delay of its response to a command step, equivalent_latency) in timing.py's latency
model, for steps of 1, 2 and 5 deg; (2) by simulation: the same sweep flown with an
instantaneous bank, the move of the limit read from the two at the same (T, eps).

In flight the loop does not diverge past T*: the bank saturates and bounds it (a limit
cycle at the bank limits). Its limit in flight is taken as the period where the
drag-tracking RMS reaches 1.5 x its T = 0.1 s value (degradation_period). Also per case:
the share of draws whose observer error stays below the drag rate's own peak (the
per-flight summary's observer_stable) and that reach the trigger. Reversal excitation: the
RMS of the observer's drag-rate estimate error over the samples within 15 s after a
reversal against the RMS over the other samples, with the observer fed the flown bank (the
design) and, at eps = 0.481, fed the command.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
from entry_cosim.studies.campaign.config import PAPER_MC_GAINS
from entry_cosim.controller.guidance import GuidanceGains
from entry_cosim.controller.lateral import LateralSettings
from entry_cosim.controller.timing import spectral_radius

sys.path.insert(0, str(Path(__file__).resolve().parent))
from lateral_study import ACCEL_5, RATE_20, draws, floor, fly  # noqa: E402

PERIODS = (0.1, 0.2, 0.5, 1.0, 2.0, 3.0, 4.0)
EPSILONS = (0.3, 0.481, 1.0, 2.0)


def equivalent_latency(step: float, accel: float = ACCEL_5, rate: float = RATE_20) -> float:
    """The actuator as a pure delay [s]: the mean delay of its response to a command step
    [rad] from rest, int (1 - sigma/step) dt. Below the rate-limit knee (step <= rate^2 /
    accel, 80 deg here) the profile is a symmetric triangle of rate (accelerate, brake) of
    duration 2 sqrt(step / accel), so the mean delay is half of it; above, a trapezoid
    whose mean delay is (step / rate + rate / accel) / 2."""
    if step <= rate * rate / accel:
        return math.sqrt(step / accel)
    return 0.5 * (step / rate + rate / accel)


def period_limit(eps: float, latency: float = 0.0, t_max: float = 10.0) -> float:
    """T* [s]: the smallest period at which controller/timing.py's spectral radius reaches 1
    (scan in 0.01 s, then bisection), with the Monte Carlo gains and this eps; latency: a
    command delay L (the actuator's equivalent latency), periods below L not considered
    (timing.py's model holds L <= T)."""
    g = GuidanceGains(**{**{k: PAPER_MC_GAINS[k] for k in ("eps0", "a", "b", "l1", "l2")},
                         "eps": eps})
    grid = np.arange(max(0.05, latency), t_max, 0.01)
    rho = np.array([spectral_radius(g, t, min(latency, t)) for t in grid])
    above = np.nonzero(rho >= 1.0)[0]
    if not len(above):
        return math.inf
    lo, hi = grid[above[0] - 1], grid[above[0]]
    if above[0] == 0:
        return float(grid[0])
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if spectral_radius(g, mid, min(latency, mid)) < 1.0 else (lo, mid)
    return float(lo)


def case_stats(res: dict, fl: dict) -> dict:
    ok = res["termination"] == 1
    stable = ok & (np.maximum(res["obs_max_in"], res["obs_max_out"]) <= res["obs_peak_rate"])
    reach = ok & fl["reachable"]
    sq_in, n_in = res["obs_sq_in"][ok].sum(), res["obs_n_in"][ok].sum()
    sq_out, n_out = res["obs_sq_out"][ok].sum(), res["obs_n_out"][ok].sum()
    rms_in = math.sqrt(sq_in / n_in) if n_in else None
    rms_out = math.sqrt(sq_out / n_out) if n_out else None

    def std(x):
        return float(np.std(x, ddof=1)) if len(x) > 1 else None

    return {
        "trigger_fraction": float(ok.mean()),
        "stable_fraction": float(stable.mean()),
        "downrange_std_km": std(res["downrange_error_km"][ok]),
        "reachable_downrange_std_km": std(res["downrange_error_km"][reach]),
        "crossrange_std_km": std(res["crossrange_km"][ok]),
        "crossrange_abs_p99_reachable_km": (float(np.percentile(np.abs(res["crossrange_km"][reach]),
                                                                99)) if reach.any() else None),
        "reversals_max": int(res["reversals"].max()),
        "reversals_mean": float(res["reversals"].mean()),
        "observer_error_rms_reversal_windows": rms_in,
        "observer_error_rms_elsewhere": rms_out,
        "observer_error_rms_ratio": (rms_in / rms_out if rms_in is not None and rms_out
                                     else None),
        "observer_error_max_reversal_windows": float(res["obs_max_in"][ok].max(initial=0.0)),
        "observer_error_max_elsewhere": float(res["obs_max_out"][ok].max(initial=0.0)),
        "samples_in_reversal_windows_fraction": float(n_in / max(n_in + n_out, 1)),
        "observer_error_rms": math.sqrt((sq_in + sq_out) / max(n_in + n_out, 1)),
        "drag_error_rms": math.sqrt(res["obs_x1_sq"][ok].sum() / max(res["obs_samples"][ok].sum(), 1)),
        "full_swings_per_flight_mean": float(res["obs_full_swings"][ok].mean()),
        "full_swings_per_flight_max": int(res["obs_full_swings"][ok].max(initial=0)),
        "command_step_mean_deg": math.degrees(res["obs_step_sum"][ok].sum()
                                              / max(res["obs_step_n"][ok].sum(), 1)),
    }


def degradation_period(rows: dict, factor: float = 1.5) -> float | None:
    """The period [s] at which the drag-tracking RMS reaches `factor` x its value at the
    shortest period (interpolated linearly in log T between the swept periods), None if it
    never does: the sampled loop's limit in flight, where saturation keeps an unstable loop
    bounded (a limit cycle at the bank limits, not a divergence)."""
    pts = sorted((float(k[2:]), r["drag_error_rms"]) for k, r in rows.items())
    ref = pts[0][1] * factor
    for (t0, y0), (t1, y1) in zip(pts, pts[1:]):
        if y1 >= ref:
            w = (ref - y0) / (y1 - y0)
            return float(math.exp(math.log(t0) + w * (math.log(t1) - math.log(t0))))
    return None


def derived(table: dict) -> dict:
    """The in-flight limits (degradation_period) of every case by eps."""
    return {act: {eps: degradation_period(rows) for eps, rows in by_eps.items()}
            for act, by_eps in table.items() if act in ("actuator", "instantaneous")}


def figure(out: Path, table: dict, limits: dict) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4.2))
    for k, eps in enumerate(EPSILONS):
        c = f"C{k}"
        for act, ls, mk in (("actuator", "-", "o"), ("instantaneous", ":", "x")):
            rows = [(t, table[act][f"eps={eps:g}"][f"T={t:g}"]) for t in PERIODS]
            a1.plot([t for t, _ in rows], [r["drag_error_rms"] for _, r in rows],
                    ls, marker=mk, color=c,
                    label=f"ε = {eps:g} s, {act}" if act == "actuator" else None)
            if act == "actuator":
                a2.plot([t for t, _ in rows],
                        [r["observer_error_rms_ratio"] or np.nan for _, r in rows], ls,
                        marker=mk, color=c, label=f"ε = {eps:g} s, fed the flown bank")
        if math.isfinite(limits[f"eps={eps:g}"]):
            a1.axvline(limits[f"eps={eps:g}"], color=c, ls="--", lw=0.8)
    a1.set_xscale("log")
    a1.set_yscale("log")
    a1.set_xlabel("guidance period T [s]")
    a1.set_ylabel("RMS drag-tracking error over the draws [m/s²]")
    a1.set_title("sampled loop: simulation (solid: actuator, dotted: instantaneous)\n"
                 "dashed: linear prediction T*(ε), controller/timing.py", fontsize=9)
    a1.legend(fontsize=7)
    feed = table["actuator, observer fed the command"]["eps=0.481"]
    a2.plot([float(k[2:]) for k in feed], [r["observer_error_rms_ratio"] for r in feed.values()],
            "--", marker="s", color="C1", label="ε = 0.481 s, fed the command")
    a2.set_xscale("log")
    a2.axhline(1.0, color="k", lw=0.6)
    a2.set_xlabel("guidance period T [s]")
    a2.set_ylabel("RMS drag-rate estimate error,\nreversal windows / elsewhere")
    a2.set_title("do reversals excite the observer? (actuator on)", fontsize=9)
    a2.legend(fontsize=7)
    from matplotlib.ticker import FormatStrFormatter, NullLocator

    for a in (a1, a2):  # ticks as numbers ("0.5"), not powers of ten ("5x10^-1")
        a.set_xticks(PERIODS, [f"{t:g}" for t in PERIODS])
        a.xaxis.set_minor_locator(NullLocator())
    a1.yaxis.set_major_formatter(FormatStrFormatter("%g"))
    a1.yaxis.set_minor_formatter(FormatStrFormatter("%g"))
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--json", type=Path, help="write the results here")
    ap.add_argument("--out", type=Path, help="folder of the figure timing.png")
    ap.add_argument("--replot", type=Path, metavar="RESULTS.json",
                    help="draw timing.png (into --out) from a results file this script wrote, "
                         "flying nothing")
    args = ap.parse_args(argv)
    if args.replot:
        saved = json.loads(args.replot.read_text())
        figure((args.out or Path(".")) / "timing.png", saved["cases"],
               saved["predicted_period_limit_s"])
        return 0
    f = draws(args.runs)
    fl = floor(f)
    limits = {f"eps={eps:g}": period_limit(eps) for eps in EPSILONS}
    print("linear prediction T*(eps):", {k: round(v, 3) for k, v in limits.items()})
    # the actuator as its equivalent latency for command steps of 1, 2 and 5 deg
    with_actuator = {f"step={d:g}deg": {"equivalent_latency_s": equivalent_latency(math.radians(d)),
                                        **{f"eps={eps:g}": period_limit(
                                            eps, equivalent_latency(math.radians(d)))
                                           for eps in EPSILONS}}
                     for d in (1.0, 2.0, 5.0)}
    print("with the actuator as a latency:", with_actuator)
    design = LateralSettings()
    table: dict = {"actuator": {}, "instantaneous": {}}
    t_all = time.perf_counter()
    for act, kw in (("actuator", {"rate": RATE_20, "accel": ACCEL_5}), ("instantaneous", {})):
        for eps in EPSILONS:
            row = table[act].setdefault(f"eps={eps:g}", {})
            for t in PERIODS:
                t0 = time.perf_counter()
                res = fly(f, lateral=design, flown_observer=True, period=t,
                          gains={"eps": eps}, **kw)
                st = case_stats(res, fl)
                g = GuidanceGains(**{**{k: PAPER_MC_GAINS[k] for k in
                                        ("eps0", "a", "b", "l1", "l2")}, "eps": eps})
                st["predicted_spectral_radius"] = spectral_radius(g, t)
                st["seconds"] = time.perf_counter() - t0
                row[f"T={t:g}"] = st
                print(f"{act:13s} eps {eps:5.3f} T {t:4.1f}: stable {st['stable_fraction']:.3f} "
                      f"rho {st['predicted_spectral_radius']:.3f} dr std "
                      f"{st['downrange_std_km'] or float('nan'):.2f} cr std "
                      f"{st['crossrange_std_km'] or float('nan'):.2f} rev max "
                      f"{st['reversals_max']} obs ratio "
                      f"{st['observer_error_rms_ratio'] or float('nan'):.2f} drag rms "
                      f"{st['drag_error_rms']:.4f} swings {st['full_swings_per_flight_mean']:.1f} "
                      f"({st['seconds']:.1f} s)", flush=True)
    # the same at eps = 0.481 with the observer fed the command it sent, not the flown bank
    feed = table["actuator, observer fed the command"] = {"eps=0.481": {}}
    for t in (0.1, 0.5, 1.0, 2.0):
        res = fly(f, lateral=design, flown_observer=False, period=t, gains={"eps": 0.481},
                  rate=RATE_20, accel=ACCEL_5)
        st = feed["eps=0.481"][f"T={t:g}"] = case_stats(res, fl)
        print(f"command-fed observer, eps 0.481 T {t:4.1f}: obs ratio "
              f"{st['observer_error_rms_ratio']:.2f} dr std {st['downrange_std_km']:.2f}",
              flush=True)
    out = {"runs": args.runs, "seed": 0, "plant_step_s": 0.1,
           "command": "python benchmarks/lateral_timing.py --runs "
                      f"{args.runs} --json benchmarks/results_lateral_timing.json "
                      "--out docs/figures/lateral",
           "gains": {**PAPER_MC_GAINS, "eps": "swept"},
           "actuator": {"bank_rate_limit_degps": 20.0, "bank_acceleration_limit_degps2": 5.0},
           "lateral": "controller/lateral.py defaults, observer fed the flown bank",
           "reversal_window_s": 15.0,
           "predicted_period_limit_s": limits,
           "predicted_period_limit_with_actuator_latency_s": with_actuator,
           "simulated_period_limit_s": derived(table),
           "cases": table,
           "wall_time_s": time.perf_counter() - t_all}
    if args.json:
        args.json.write_text(json.dumps(out, indent=1) + "\n")
    if args.out:
        figure(args.out / "timing.png", table, limits)
    return 0


if __name__ == "__main__":
    sys.exit(main())
