"""The benchmarks' tables: each results_*.json rendered as Markdown, written into docs/speed.md
between <!-- MARK --> and <!-- /MARK --> (the Monte Carlo tables of mc_modes.py into
docs/results.md; the Model Exchange tables also into docs/native.md and docs/own-fmu.md; the
lateral logic's and the actuator's into docs/lateral.md, LATERAL_BLOCKS).

Each benchmark measures, writes its results_*.json and, with --update-docs, its block. To
rewrite every block of docs/speed.md from the committed results without measuring anything:

    python benchmarks/readme_block.py --from-results
    python benchmarks/readme_block.py --check          # exit 1 if a block differs from its JSON
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
DOCS = HERE.parent / "docs"
SPEED = DOCS / "speed.md"
RESULTS = DOCS / "results.md"


def _pattern(mark: str) -> re.Pattern:
    return re.compile(rf"(<!-- {re.escape(mark)} -->\n).*?(<!-- /{re.escape(mark)} -->)", re.S)


def update_doc(mark: str, table: str, doc: Path = SPEED) -> bool:
    """Replace the block; False (with a message) when the page has no such block."""
    text = doc.read_text()
    pattern = _pattern(mark)
    if not pattern.search(text):
        print(f"{doc.name} has no <!-- {mark} --> block", file=sys.stderr)
        return False
    doc.write_text(pattern.sub(lambda m: m.group(1) + table + m.group(2), text))
    return True


def render_cosim_vs_ode(out: dict) -> str:
    return (
        "| run | wall time (median of {r}) | steps | downrange error |\n"
        "|---|---|---|---|\n"
        "| co-simulation, 2 FMUs, h = 0.1 s | {c:.3f} s | {cs} communication steps | {ce:.3f} m |\n"
        "| solve_ivp RK45 rtol 1e-6, one ODE | {o:.3f} s | {os_} RK45 steps | {oe:.3f} m |\n"
        "| **ratio co-simulation / ODE** | **{ratio:.2f}** | | |\n"
    ).format(r=out["repeats"], c=out["cosim_median_s"], cs=out["cosim_steps"],
             ce=out["cosim_downrange_error_m"], o=out["ode_median_s"], os_=out["ode_steps"],
             oe=out["ode_downrange_error_m"], ratio=out["ratio_cosim_over_ode"])


def render_campaign(out: dict) -> str:
    runs, t1, t2 = out["runs"], out["wall_time_1_worker_s"], out["wall_time_2_workers_s"]
    return (
        f"| workers | wall time, {runs} runs | runs/s |\n|---|---|---|\n"
        f"| 1 | {t1:.1f} s | {runs / t1:.2f} |\n"
        f"| 2 | {t2:.1f} s | {runs / t2:.2f} |\n"
        f"| **scaling 1 → 2** | **{out['scaling_ratio']:.2f}×** | "
        f"rows identical: {out['identical_rows']} |\n")


def render_scale(out: dict) -> str:
    workers = ", ".join(f"{m:.0f} MB" for m in out["worker_peak_rss_mb"])
    return (
        f"| {out['runs']} runs, 2 workers, floor on | |\n|---|---|\n"
        f"| wall time (cluster start included) | {out['wall_s']:.1f} s |\n"
        f"| runs per second | {out['runs_per_s']:.1f} |\n"
        f"| Dask tasks ({out['batch']} runs each) | {out['tasks']} |\n"
        f"| peak memory, client (and scheduler) | {out['client_peak_rss_mb']:.0f} MB |\n"
        f"| peak memory, each worker | {workers} |\n"
        f"| runs.csv | {out['runs_csv_mb']:.2f} MB ({out['bytes_per_row']:.0f} bytes a row) |\n"
        f"| load average (1 min) at the start, at the end | {out['load_average']} |\n"
        + (f"| {out['scaling_runs']} runs (start and close included), 1 → 2 workers | "
           f"{out['scaling_wall_1w_s']:.1f} s → {out['scaling_wall_2w_s']:.1f} s: "
           f"**scaling {out['scaling_1_to_2']:.2f}×** |\n" if "scaling_runs" in out else ""))


def render_campaign_cost(out: dict) -> str:
    """bench_campaign_cost.py: the C flight and a campaign's marginal cost per run."""
    c, n = out["c_flight_s"], out["runs"]
    table = (
        f"| native pair, h = 0.1 s | per run | ratio to the C flight | target |\n"
        "|---|---|---|---|\n"
        f"| C master (fly_loop.c), one flight (mean of {out['c_flights']}, the faster of a "
        f"measurement before and after; CPU {out['c_flight_cpu_s'] * 1e3:.2f} ms) | "
        f"{c * 1e3:.2f} ms | 1 | |\n")
    for key in ("1w_no_floor", "2w_no_floor", "1w_floor", "2w_floor"):
        r = out["cases"][key]
        mark = "**" if r["ratio_to_c"] <= out["target_ratio"] else ""
        table += (
            f"| campaign's marginal cost, {r['workers']} worker{'s' if r['workers'] > 1 else ''}"
            f", floor {'on' if r['floor'] else 'off'} (T({n + out['small_runs']}) "
            f"{r['t_large_s']:.2f} s − T({out['small_runs']}) {r['t_small_s']:.2f} s; CPU "
            f"{r['marginal_cpu_s_per_run'] * 1e3:.2f} ms a run) | "
            f"{r['marginal_s_per_run'] * 1e3:.2f} ms | {mark}{r['ratio_to_c']:.2f} × C{mark} "
            f"(CPU {r['cpu_ratio_to_c']:.2f} × C) | ≤ {out['target_ratio']:g} |\n")
    table += (f"\nWhole `entry-cosim mc` processes, each time the fastest of {out['repeats']}; "
              "rows of the 1- and 2-worker campaigns identical: "
              f"{out['rows_identical_1_2_workers']}. Load average: {out['load_average']}.\n")
    return table


def render_scale_memory(out: dict) -> str:
    """Peak memory against the campaign's runs (bench_scale.py's memory points), beside an
    earlier measurement of the same points when the results carry one (memory_before)."""
    def mb(x):
        return f"{x:.0f} MB"

    def workers(m):
        return ", ".join(f"{w:.0f}" for w in m["worker_peak_rss_mb"]) + " MB"

    before = {m["runs"]: m for m in out.get("memory_before", {}).get("memory", [])}
    if before:
        code = out["memory_before"]["code"]
        table = (f"| runs (2 workers, floor on, no figures) | client, before ({code}) | "
                 "**client, now** | each worker, before | each worker, now |\n"
                 "|---|---|---|---|---|\n")
    else:
        table = ("| runs (2 workers, floor on, no figures) | client | each worker |\n"
                 "|---|---|---|\n")
    for m in out["memory"]:
        b = before.get(m["runs"])
        if before:
            table += (f"| {m['runs']} | {mb(b['client_peak_rss_mb']) if b else '–'} | "
                      f"**{mb(m['client_peak_rss_mb'])}** | {workers(b) if b else '–'} | "
                      f"{workers(m)} |\n")
        else:
            table += f"| {m['runs']} | {mb(m['client_peak_rss_mb'])} | {workers(m)} |\n"
    if "client_peak_with_figures_rss_mb" in out:
        table += (f"\nWith the figures then drawn from the {out['runs']}-run campaign's runs.csv "
                  f"({out['figures_s']:.1f} s), the client's peak: "
                  f"{mb(out['client_peak_with_figures_rss_mb'])}.\n")
    return table


def render_interop(out: dict) -> str:
    def row(key):
        return f"{out[key]['wall_s']:.3f} s"
    return (
        "| run | wall time | ratio |\n|---|---|---|\n"
        f"| our master, Gauss–Seidel, Python plant | {row('ours_gauss-seidel_python_plant')} | |\n"
        f"| our master, Gauss–Seidel, C plant | {row('ours_gauss-seidel_c_plant')} | "
        f"**C / Python plant: {out['ratio_c_over_python_plant_ours_gs']:.2f}** |\n"
        f"| our master, Jacobi, Python plant SSP | {row('ours_jacobi_python_plant')} | "
        f"**ours / libcosim: {out['ratio_ours_over_libcosim_python_plant']:.2f}** |\n"
        f"| libcosim, same SSP and step | {row('libcosim_jacobi_python_plant')} | |\n"
        f"| our master, Jacobi, C plant SSP | {row('ours_jacobi_c_plant')} | "
        f"**ours / libcosim: {out['ratio_ours_over_libcosim_c_plant']:.2f}** |\n"
        f"| libcosim, same SSP and step | {row('libcosim_jacobi_c_plant')} | |\n")


def _phases(out: dict, key: str) -> str:
    """'start a s, campaign b s, close c s' of one campaign of bench_native.py."""
    return (f"start {out['cluster_start_s'][key]:.2f} s, campaign "
            f"{out['campaign_on_cluster_s'][key]:.2f} s, close {out['cluster_close_s'][key]:.2f} s")


def render_native(out: dict) -> str:
    f = out["flight_s"]
    c, e = out["c_program_s_per_flight"], out["ecos_s_per_flight"]
    w, oc = out["campaign_s"], out["campaign_on_cluster_s"]
    runs, n3 = out["mc_runs"], 3 * out["mc_runs"]
    cw, ew = out["c_program_campaign_s"], out["ecos_campaign_s"]
    nat = f["native"]

    def ms(x):
        return f"{x * 1e3:.2f} ms"

    def ratio(a, b, digits=2):
        return "" if math.isnan(a) or math.isnan(b) else f"{a / b:.{digits}f}"

    table = (
        "| per flight (native pair unless said, h = 0.1 s) | wall time | ratio | target |\n"
        "|---|---|---|---|\n"
        f"| C master (fly_loop.c), Gauss-Seidel | {ms(c)} | 1 | |\n"
        f"| **our master, compiled loop**, Gauss-Seidel | {ms(nat)} | "
        f"**{ratio(nat, c)} × C** | ≤ 2 |\n"
        f"| our master, Python loop, Gauss-Seidel | {ms(f['native_python_loop'])} | "
        f"{ratio(f['native_python_loop'], c, 1)} × C | |\n"
        f"| Ecos (ecospy), the exported SSP, one step({out['ssp_steps']}), Jacobi | {ms(e)} | "
        f"{ratio(e, c)} × C | |\n"
        f"| **our master, compiled loop, the same SSP, Jacobi** | {ms(f['ssp_jacobi'])} | "
        f"**{ratio(f['ssp_jacobi'], e)} × Ecos** | ≤ 0.5 |\n"
        f"| our master, Python pair | {ms(f['python'])} | {ratio(f['python'], c, 0)} × C | |\n"
        f"| solve_ivp RK45 rtol 1e-6, one ODE (nominal) | {ms(f['ode'])} | "
        f"native {ratio(nat, f['ode'], 3)} × ODE | ≤ 0.2 |\n"
        f"\n| {runs}-run campaign with the floor ({n3} flights); compiled loop: each phase "
        f"the fastest of {out.get('campaign_repeats', 1)} "
        "| wall time | ratio | target |\n|---|---|---|---|\n"
        f"| C master, {n3} flights over 2 processes | {cw:.2f} s | 1 | |\n"
        f"| Ecos, {n3} flights over 2 processes | {ew:.2f} s | {ratio(ew, cw, 1)} × C | |\n"
        f"| **our master, compiled loop, 2 workers**, cluster start and close included "
        f"({_phases(out, 'native_2w')}) | {w['native_2w']:.2f} s | "
        f"**{ratio(w['native_2w'], cw, 1)} × C** | ≤ 4 |\n"
        f"| our master, compiled loop, 1 worker ({_phases(out, 'native_1w')}) | "
        f"{w['native_1w']:.2f} s | scaling 1 → 2: {ratio(w['native_1w'], w['native_2w'])}× "
        "| |\n"
        f"| **the same on a running cluster, 1 → 2 workers** | {oc['native_1w']:.2f} s → "
        f"{oc['native_2w']:.2f} s | **scaling {ratio(oc['native_1w'], oc['native_2w'])}×** "
        "| ≥ 1.8 |\n"
        f"| our master, Python loop, 2 workers | {w['native_2w_python_loop']:.1f} s | "
        f"{ratio(w['native_2w_python_loop'], cw, 1)} × C | |\n")
    if "python_2w" in w:
        table += (f"| our master, Python pair, 2 workers | {w['python_2w']:.1f} s | native "
                  f"{ratio(w['native_2w'], w['python_2w'], 3)} × Python | ≤ 0.25 |\n")
    table += (f"\nRows of the native campaigns identical (1 or 2 workers, compiled or Python "
              f"loop): {out['campaign_rows_identical']}. Load average during the run: "
              f"{out['load_average']}. Where a compiled-loop flight's time goes (cProfile, own "
              "time): " + ", ".join(f"{name} {share:.0%}" for name, share
                                    in out["profile_native_master"][:4]) + ".\n")
    return table


def _ms(x: float) -> str:
    return f"{x * 1e3:.1f} ms" if x < 1 else f"{x:.2f} s"


_CASES = (("2.0", "0.1"), ("2.0", "1"), ("3.0", "0.1"), ("3.0", "1"))


def render_native_me_targets(out: dict) -> str:
    """docs/speed.md: the targets of Model Exchange on the compiled loop, one run."""
    rows = [out[f"FMI {v}, h={h}"] for v, h in _CASES]
    head = "| per flight (CPU time), one run | " + " | ".join(f"FMI {v}, h = {h} s" for v, h in _CASES)
    table = head + " | target |\n|---|" + "---|" * (len(_CASES) + 1) + "\n"

    def line(label, cells, target=""):
        return f"| {label} | " + " | ".join(cells) + f" | {target} |\n"
    table += line("native pair, plant in CS, compiled loop",
                  [_ms(r["cs_s_per_flight"]) for r in rows])
    table += line("EntryPlantC as ME, compiled loop", [_ms(r["me_s_per_flight"]) for r in rows])
    table += line("**EntryPlantC ME / CS, both compiled**",
                  [f"**{r['me_over_cs']:.2f}**" for r in rows], "≤ 2")
    table += line("supplier ME plant (FMI 2.0: SupplierMEPlant, 3.0: SupplierMEPlant3), compiled",
                  [_ms(r["supplier_me_s_per_flight"]) for r in rows])
    table += line("**supplier ME / native pair in CS**",
                  [f"**{r['supplier_me_over_cs']:.2f}**" for r in rows], "≤ 3")
    if any("casadi_me_over_cs" in r for r in rows):
        table += line("CasADi-exported plant (FMI 3.0 ME, draft mapping), compiled",
                      [_ms(r["casadi_me_s_per_flight"]) if "casadi_me_over_cs" in r else "—"
                       for r in rows])
        table += line("**CasADi plant / native pair in CS**",
                      [f"**{r['casadi_me_over_cs']:.2f}**" if "casadi_me_over_cs" in r else "—"
                       for r in rows], "≤ 3")
    table += line("EntryPlantC as ME, Python loop (the reference, the fallback)",
                  [_ms(r["me_python_loop_s_per_flight"]) for r in rows])
    table += line("Python ME path / compiled ME",
                  [f"{r['me_python_loop_over_me']:.0f}×" for r in rows])
    if "campaign_s" in out:
        c = out["campaign_s"]
        table += (f"\n| {out['campaign_runs']}-run campaign, floor on (3 flights a run), in "
                  "one process, h = 0.1 s | CPU time | ratio | target |\n|---|---|---|---|\n"
                  f"| plant in CS (EntryPlantC, DragGuidanceC), compiled loop | {c['cs']:.1f} s "
                  f"| 1 | |\n| **plant as ME, compiled loop** | {c['me']:.1f} s | "
                  f"**{out['campaign_me_over_cs']:.2f}** | ≤ 3 |\n"
                  f"\nRuns ok: CS {out['campaign_cs_runs_ok']}, ME {out['campaign_me_runs_ok']} "
                  f"of {out['campaign_runs']}. ")
    else:
        table += "\n"
    table += (f"CPU time of a flight (process_time), the least of {out['repeats']} alternated "
              f"flights ({out['slow_repeats']} for the Python ME path), warm masters; load "
              f"average {out['load_average'][0]} at the start, {out['load_average'][-1]} at the "
              "end.\n")
    return table


def _e(x: float) -> str:
    return f"{x:.1e}"


def render_native_me_accuracy(out: dict) -> str:
    """docs/native.md: EntryPlantC through each interface against the paper's equations, the
    compiled ME path against the Python one, and the cost per flight."""
    table = ("| FMI, h | CS (its RK4 substeps) | ME compiled loop (RK45 in C) | ME Python loop "
             "(scipy RK45) | ME DOP853 (Python loop) | compiled vs Python ME: same steps, "
             "rows (largest deviation / column's magnitude), downrange | per flight (CPU): CS "
             "compiled / ME compiled / ME Python / CS Python loop |\n"
             "|---|---|---|---|---|---|---|\n")
    for v, h in _CASES:
        r = out[f"FMI {v}, h={h}"]
        table += (f"| {v}, {h} s | {_e(r['cs_downrange_error_m'])} m | "
                  f"{_e(r['me_downrange_error_m'])} m | "
                  f"{_e(r['me_python_loop_downrange_error_m'])} m | "
                  f"{_e(r['me_dop853_downrange_error_m'])} m | "
                  f"{r['me_same_steps_as_python']}, {_e(r['me_vs_python_max_relative'])}, "
                  f"{_e(r['me_vs_python_downrange_m'])} m | "
                  f"{_ms(r['cs_s_per_flight'])} / {_ms(r['me_s_per_flight'])} / "
                  f"{_ms(r['me_python_loop_s_per_flight'])} / "
                  f"{_ms(r['cs_python_loop_s_per_flight'])} |\n")
    return table


def render_supplier_me(out: dict) -> str:
    """docs/own-fmu.md: the supplier ME plants on the compiled loop with DragGuidanceC."""
    table = ("| FMI, h | ME compiled loop vs the paper's equations | ME Python loop vs the "
             "paper's | compiled vs Python: same steps, rows (largest deviation / column's "
             "magnitude) | per flight (CPU): compiled / Python loop / native pair in CS |\n"
             "|---|---|---|---|---|\n")
    for v, h in _CASES:
        r = out[f"FMI {v}, h={h}"]
        table += (f"| {v}, {h} s | {_e(r['supplier_me_downrange_error_m'])} m | "
                  f"{_e(r['supplier_me_python_loop_downrange_error_m'])} m | "
                  f"{r['supplier_me_same_steps_as_python']}, "
                  f"{_e(r['supplier_me_vs_python_max_relative'])} | "
                  f"{_ms(r['supplier_me_s_per_flight'])} / "
                  f"{_ms(r['supplier_me_python_loop_s_per_flight'])} / "
                  f"{_ms(r['cs_s_per_flight'])} |\n")
    for v, h in _CASES:  # the CasADi-exported plant (FMI 3.0 only), through its draft mapping
        r = out[f"FMI {v}, h={h}"]
        if "casadi_me_over_cs" not in r:
            continue
        table += (f"| {v}, {h} s, the CasADi plant | {_e(r['casadi_me_downrange_error_m'])} m | "
                  f"{_e(r['casadi_me_python_loop_downrange_error_m'])} m | "
                  f"{r['casadi_me_same_steps_as_python']}, "
                  f"{_e(r['casadi_me_vs_python_max_relative'])} | "
                  f"{_ms(r['casadi_me_s_per_flight'])} / "
                  f"{_ms(r['casadi_me_python_loop_s_per_flight'])} / "
                  f"{_ms(r['cs_s_per_flight'])} |\n")
    return table


def render_me(out: dict) -> str:
    """docs/own-fmu.md: bench_me.py, SupplierMEPlant with our pythonfmu guidance."""
    table = ("| h | communication step's own error (vs h = 0.01 s) | ME loop vs the paper's "
             "equations | ME vs SupplierPlant (CS) | cost per flight, ME / CS |\n"
             "|---|---|---|---|---|\n")
    for h in ("0.1", "1"):
        r = out[f"h={h}"]
        rk = r["RK45_rtol_1e-08"]
        table += (f"| {h} s | {abs(r['comm_step_error_m']):.1f} m | {abs(rk['error_m']):.1g} m | "
                  f"{abs(rk['vs_cs_m']):.2g} m | {r['me_s_per_flight']:.2g} s / "
                  f"{r['cs_s_per_flight']:.2g} s ({r['me_over_cs']:.1f}x) |\n")
    return table


SPEED_DOC, NATIVE_DOC, OWN_FMU_DOC = SPEED, DOCS / "native.md", DOCS / "own-fmu.md"
# the Model Exchange blocks: mark -> (results file, renderer, page)
NATIVE_ME_BLOCKS = {
    "bench:native-me": ("results_native_me.json", render_native_me_targets, SPEED_DOC),
    "bench:native-me-accuracy": ("results_native_me.json", render_native_me_accuracy,
                                 NATIVE_DOC),
    "bench:supplier-me": ("results_native_me.json", render_supplier_me, OWN_FMU_DOC),
    "bench:me": ("results_me.json", render_me, OWN_FMU_DOC),
}

# block in docs/speed.md -> (results file, renderer)
BLOCKS = {
    "bench:cosim-vs-ode": ("results_cosim_vs_ode.json", render_cosim_vs_ode),
    "bench:campaign": ("results_campaign.json", render_campaign),
    "bench:native": ("results_native.json", render_native),
    "bench:scale": ("results_scale.json", render_scale),
    "bench:scale-memory": ("results_scale.json", render_scale_memory),
    "bench:interop": ("results_interop.json", render_interop),
    "bench:campaign-cost": ("results_campaign_cost.json", render_campaign_cost),
}


def _km(x, digits=2, signed=False):
    return f"{x:+.{digits}f}" if signed else f"{x:.{digits}f}"


def render_lateral_prototype(out: dict) -> str:
    """docs/lateral.md, the vectorised prototype's cases (benchmarks/lateral_study.py)."""
    rows = ["| case | downrange std (km) | ÷ floor std | reachable: downrange std (km) | "
            "crossrange mean, std (km) | reachable: \\|crossrange\\| p99 (km) | "
            "\\|crossrange\\| max (km) | reachable: miss mean, p99 (km) | reversals max (mean) | "
            "altitude mean, std (km) | saturated fraction |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    for label, r in out.items():
        rows.append(
            f"| {label} | {r['downrange_std_km']:.2f} | {r['downrange_std_over_floor']:.3f} | "
            f"{r['reachable_downrange_std_km']:.2f} | {_km(r['crossrange_mean_km'], signed=True)}, "
            f"{r['crossrange_std_km']:.2f} | {r['crossrange_abs_p99_reachable_km']:.2f} | "
            f"{r['crossrange_abs_max_km']:.2f} | {r['miss_mean_reachable_km']:.2f}, "
            f"{r['miss_p99_reachable_km']:.2f} | {r['reversals_max']} ({r['reversals_mean']:.1f}) | "
            f"{r['altitude_mean_km']:.2f}, {r['altitude_std_km']:.2f} | "
            f"{r['saturated_fraction_mean']:.2f} |")
    return "\n".join(rows) + "\n"


def render_lateral_changes(out: dict) -> str:
    """docs/lateral.md, what each prototype case changes per draw against another."""
    rows = ["| case | against | \\|downrange error\\| change: mean, max (km) | "
            "altitude change: mean, std (km) |", "|---|---|---|---|"]
    for label, r in out.items():
        for key, against in (("vs_base", "no lateral logic"),
                             ("vs_instantaneous", "design, instantaneous bank")):
            if f"{key}_abs_downrange_increase_mean_km" in r:
                rows.append(
                    f"| {label} | {against} | "
                    f"{r[key + '_abs_downrange_increase_mean_km']:+.2f}, "
                    f"{r[key + '_abs_downrange_increase_max_km']:+.2f} | "
                    f"{r[key + '_altitude_change_mean_km']:+.2f}, "
                    f"{r[key + '_altitude_change_std_km']:.2f} |")
    return "\n".join(rows) + "\n"


def _lateral_rows(cases: dict) -> list[str]:
    rows = ["| case | downrange std / floor | reachable downrange std (km) | crossrange mean, std "
            "(km) | reachable \\|crossrange\\| p99 (km) | reachable miss p99 (km) | reversals max "
            "(mean) | altitude mean, std (km) |", "|---|---|---|---|---|---|---|---|"]
    for label, r in cases.items():
        rows.append(
            f"| {label} | {r['downrange_std_over_floor']:.3f} | "
            f"{r['reachable_downrange_std_km']:.2f} | {r['crossrange_mean_km']:+.2f}, "
            f"{r['crossrange_std_km']:.2f} | {r['crossrange_abs_p99_reachable_km']:.2f} | "
            f"{r['miss_p99_reachable_km']:.2f} | {r['reversals_max']} "
            f"({r['reversals_mean']:.2f}) | {r['altitude_mean_km']:+.2f}, "
            f"{r['altitude_std_km']:.2f} |")
    return rows


def render_lateral_native(out: dict) -> str:
    """docs/lateral.md, the native pair's campaigns (benchmarks/lateral_native.py)."""
    return "\n".join(_lateral_rows(out["cases"])) + "\n"


def render_lateral_aware(out: dict) -> str:
    """docs/lateral.md, the actuator-aware guidance in the prototype, its ablations
    (benchmarks/actuator_study.py)."""
    return "\n".join(_lateral_rows(out["cases"])) + "\n"


def render_lateral_targets(out: dict) -> str:
    """docs/lateral.md, the issue's targets against the native pair's measurements."""
    c = out["cases"]
    told, today = c["told the actuator's limits"], c["today's guidance, 20°/s, 5°/s² actuator"]
    rows = ["| target | required | today's guidance | told its actuator |", "|---|---|---|---|"]

    def row(text, req, key, fmt, ok):
        rows.append(f"| {text} | {req} | {fmt.format(today[key])} | "
                    f"**{fmt.format(told[key])}** ({'met' if ok(told[key]) else 'missed'}) |")

    row("reachable downrange std (km)", "≤ 1.0", "reachable_downrange_std_km", "{:.2f}",
        lambda x: x <= 1.0)
    row("crossrange std (km)", "≤ 1.0", "crossrange_std_km", "{:.2f}", lambda x: x <= 1.0)
    row("\\|crossrange\\| p99, reachable draws (km)", "≤ 2.0",
        "crossrange_abs_p99_reachable_km", "{:.2f}", lambda x: x <= 2.0)
    row("most reversals in a flight", "≤ 6", "reversals_max", "{}", lambda x: x <= 6)
    row("downrange std / the floor's", "≤ 1.15", "downrange_std_over_floor", "{:.3f}",
        lambda x: x <= 1.15)
    for off in ("told 1.5 × the limits", "told 0.5 × the limits"):
        r = c[off]
        worse = [k for k in ("reachable_downrange_std_km", "crossrange_std_km",
                             "crossrange_abs_p99_reachable_km", "downrange_std_over_floor")
                 if r[k] > today[k]] + (["reversals_max"] if r["reversals_max"] > 6 else [])
        rows.append(f"| {off}: not worse than today's | | | reachable {r['reachable_downrange_std_km']:.2f}"
                    f" km, crossrange {r['crossrange_std_km']:.2f} km, p99 "
                    f"{r['crossrange_abs_p99_reachable_km']:.2f} km, ÷ floor "
                    f"{r['downrange_std_over_floor']:.3f}, {r['reversals_max']} reversals "
                    f"({'met' if not worse else 'worse in ' + ', '.join(worse)}) |")
    return "\n".join(rows) + "\n"


def render_lateral_stability(out: dict) -> str:
    """docs/lateral.md, the stability map: predicted period limits over the flown ones, and
    how closely the predicted RMS growth follows the flown one at the periods both were
    evaluated at (benchmarks/actuator_study.py --predict)."""
    cols = list(out["columns"])
    head = "| ε (s) | " + " | ".join(cols) + " |\n|---|" + "---|" * len(cols)

    def cell(p, f):
        fs = "> 4" if f is None else f"{f:.2f}"
        ps = "> 4" if p is None else f"{p:.2f}"
        if p is None and f is None:
            return f"{ps} / {fs} (both beyond)"
        if p is None or f is None:
            return f"{ps} / {fs}"
        return f"{ps} / {fs} = **{p / f:.2f}**"

    def growth(c):
        pr, fr = c["predicted_ratio"], c["flown_ratio"]
        both = [k for k in pr if k in fr and k != "T=0.1"]
        worst = max(both, key=lambda k: abs(pr[k] / fr[k] - 1.0))
        return f"{100 * abs(pr[worst] / fr[worst] - 1.0):.1f} % ({worst[2:]} s; {len(both)} periods)"

    limits, growths = [head], [head]
    for eps in out["epsilons"]:
        key = f"eps={eps:g}"
        limits.append(f"| {eps:g} | " + " | ".join(
            cell(out["columns"][c][key]["predicted_s"], out["columns"][c][key]["flown_s"])
            for c in cols) + " |")
        growths.append(f"| {eps:g} | " + " | ".join(growth(out["columns"][c][key])
                                                    for c in cols) + " |")
    text = (f"T* predicted / flown (s) = ratio, the first {out['runs']} draws:\n\n"
            + "\n".join(limits)
            + "\n\nThe RMS growth over its T = 0.1 s value, predicted against flown: the "
            "largest difference over the periods both were evaluated at (where, how many):\n\n"
            + "\n".join(growths) + "\n")
    for runs, other in out.get("other_draws", {}).items():
        names = list(other)
        rows = ["| ε (s) | " + " | ".join(names) + " |", "|---|" + "---|" * len(names)]
        for eps in out["epsilons"]:
            key = f"eps={eps:g}"
            rows.append(f"| {eps:g} | " + " | ".join(
                cell(other[c][key]["predicted_s"], other[c][key]["flown_s"]) for c in names)
                + " |")
        text += (f"\nThe same on the first {runs[5:]} draws (a check on other draws), "
                 "T* predicted / flown (s) = ratio:\n\n"
                 + "\n".join(rows) + "\n")
    return text


def render_lateral_timing(out: dict) -> str:
    """docs/lateral.md, today's guidance against the linear and pure-delay predictions at the
    1.5x criterion (benchmarks/lateral_timing.py)."""
    lin, lat = out["predicted_period_limit_s"], out["predicted_period_limit_with_actuator_latency_s"]
    sim = out["simulated_period_limit_s"]
    rows = ["| ε (s) | T* linear (s) | T* with the actuator as a 2° step's latency (s) | "
            "in flight, instantaneous bank (s) | in flight, actuator (s) |",
            "|---|---|---|---|---|"]
    fmt = lambda x: "> 4" if x is None else f"{x:.2f}"  # noqa: E731
    for key in lin:
        rows.append(f"| {key[4:]} | {lin[key]:.2f} | {lat['step=2deg'][key]:.2f} | "
                    f"{fmt(sim['instantaneous'][key])} | {fmt(sim['actuator'][key])} |")
    return "\n".join(rows) + "\n"


def render_aware_cost(out: dict) -> str:
    """docs/lateral.md, what the actuator-aware law costs per sample (bench_aware_cost.py)."""
    return (f"| per guidance sample ({out['samples']} samples of a flight) | today's | told its "
            f"actuator | more |\n|---|---|---|---|\n"
            f"| Python (`GuidanceComputer.sample` + `step`) | {out['python_today_us']:.0f} µs | "
            f"{out['python_aware_us']:.0f} µs | +{out['python_extra_us']:.0f} µs "
            f"({out['python_ratio']:.2f}×) |\n"
            f"| C (DragGuidanceC through fmpy: set, get, doStep) | {out['c_today_us']:.1f} µs | "
            f"{out['c_aware_us']:.1f} µs | +{out['c_extra_us']:.1f} µs ({out['c_ratio']:.2f}×) |\n")


LATERAL = DOCS / "lateral.md"
# block in docs/lateral.md -> (results file, renderer)
LATERAL_BLOCKS = {
    "lateral:prototype": ("results_lateral.json", render_lateral_prototype),
    "lateral:prototype-changes": ("results_lateral.json", render_lateral_changes),
    "lateral:aware": ("results_actuator.json", render_lateral_aware),
    "lateral:native": ("results_lateral_native.json", render_lateral_native),
    "lateral:targets": ("results_lateral_native.json", render_lateral_targets),
    "lateral:stability": ("results_lateral_stability.json", render_lateral_stability),
    "lateral:timing": ("results_lateral_timing.json", render_lateral_timing),
    "lateral:cost": ("results_aware_cost.json", render_aware_cost),
}


def render(mark: str) -> str:
    name, fn = ALL_BLOCKS[mark][:2]
    return fn(json.loads((HERE / name).read_text()))


def page(mark: str) -> Path:
    """The page a block is written into."""
    entry = ALL_BLOCKS[mark]
    return entry[2] if len(entry) > 2 else SPEED


def update_lateral_docs() -> bool:
    """Every block of docs/lateral.md from its results file."""
    return all([update_doc(mark, render(mark), LATERAL) for mark in LATERAL_BLOCKS])


ALL_BLOCKS = {**BLOCKS, **NATIVE_ME_BLOCKS,
              **{mark: (*entry, LATERAL) for mark, entry in LATERAL_BLOCKS.items()}}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument("--from-results", action="store_true",
                      help="write every block of docs/ from benchmarks/results_*.json")
    mode.add_argument("--check", action="store_true",
                      help="exit 1 if a block of docs/ differs from its results file")
    args = ap.parse_args(argv)
    if args.from_results:  # every one, then the code
        written = [update_doc(mark, render(mark), page(mark)) for mark in ALL_BLOCKS]
        return 0 if all(written) else 1
    stale = []
    for mark in ALL_BLOCKS:
        m = _pattern(mark).search(page(mark).read_text())
        if not m or m.group(0) != m.group(1) + render(mark) + m.group(2):
            stale.append(f"{page(mark).name} {mark}")
    if stale:
        print(f"docs: stale or missing block(s) {', '.join(stale)}: run python "
              "benchmarks/readme_block.py --from-results", file=sys.stderr)
    return 1 if stale else 0


if __name__ == "__main__":
    sys.exit(main())
