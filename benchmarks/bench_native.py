"""Benchmark: the native pair (EntryPlantC + DragGuidanceC, C) against the Python pair and the
monolithic solve_ivp closed loop, all ratios measured in one run of this script:

1. one nominal flight (observer, h = 0.1 s, Gauss-Seidel) through our master, native pair
   and Python pair, and one solve_ivp (RK45, rtol 1e-6) of the loop as a single ODE, timed
   alternately (`--repeats`, medians; loading not timed). Target: native / ODE <= 0.2.
2. the C master of examples/c_importer/fly_loop.c: mean wall time per flight over
   `--flights` flights (dispersed case, the instances reset between flights). Target: <= 10 ms.
3. the Monte Carlo campaign (Table 2, `--runs` runs, seed 0) on a 2-worker Dask
   LocalCluster with each pair; wall time from the call to the last row, cluster start
   included. Target: native / Python <= 0.25.
4. a profile (cProfile) of native-pair flights through our master: where the time goes.

    python benchmarks/bench_native.py [--repeats 7] [--flights 200] [--runs 1000]
                                      [--update-readme]
    python benchmarks/bench_native.py --from-results   # README block from the JSON
"""

from __future__ import annotations

import argparse
import cProfile
import json
import os
import platform
import pstats
import statistics
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from readme_block import update_readme  # noqa: E402

from entry_cosim import campaign as mc  # noqa: E402
from entry_cosim import experiment as ex  # noqa: E402
from entry_cosim.controller import ReferenceProfile  # noqa: E402
from entry_cosim.fmu_src.native import compiler, fmi_headers  # noqa: E402
from entry_cosim.monolithic import continuous_loop  # noqa: E402

MARK = "bench:native"
PROGRAM = ROOT / "examples" / "c_importer" / "fly_loop.c"


def flights(args):
    py_exp = ex.EntryExperiment(fmu_dir=args.fmu_dir)
    nat_exp = ex.EntryExperiment(fmu_dir=args.fmu_dir, fmus="native")
    py, nat = ex.open_master(py_exp), ex.open_master(nat_exp)
    # each master with its system's stop signal and its FMUs' parameter names
    py_settings, py_params = ex.run_settings(py_exp, py.system), ex.run_parameters(py_exp, py)
    settings, params = ex.run_settings(nat_exp, nat.system), ex.run_parameters(nat_exp, nat)
    ref = ReferenceProfile.load()
    jobs = {"native": lambda: nat.run(settings, params),
            "python": lambda: py.run(py_settings, py_params),
            "ode": lambda: continuous_loop(reference=ref, rtol=1e-6)}
    for f in jobs.values():  # warm-up
        f()
    times = {k: [] for k in jobs}
    for _ in range(args.repeats):
        for k, f in jobs.items():
            t = time.perf_counter()
            f()
            times[k].append(time.perf_counter() - t)
    prof = cProfile.Profile()
    prof.enable()
    for _ in range(5):
        res = nat.run(settings, params)
    prof.disable()
    py.close()
    nat.close()
    return {k: statistics.median(v) for k, v in times.items()}, res, prof


def profile_summary(prof) -> list[tuple[str, float]]:
    """(function, share of the total time) for the largest own-time entries."""
    st = pstats.Stats(prof)
    total = sum(v[2] for v in st.stats.values())
    rows = sorted(((v[2], f"{Path(k[0]).name}:{k[2]}") for k, v in st.stats.items()),
                  reverse=True)
    return [(name, t / total) for t, name in rows[:8]]


def c_program(args):
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        exe = tmp / "fly_loop"
        subprocess.run([compiler(), "-O2", "-std=c99", "-D_POSIX_C_SOURCE=200809L",
                        f"-I{fmi_headers()}", str(PROGRAM), "-o", str(exe), "-ldl", "-lm"],
                       check=True)
        dirs = []
        for name in ("EntryPlantC", "DragGuidanceC"):
            with zipfile.ZipFile(args.fmu_dir / f"{name}.fmu") as z:
                z.extractall(tmp / name)
            dirs.append(str(tmp / name))
        out = subprocess.run(["env", "-i", str(exe), *dirs, "0.1", "1.1", "0.9",
                              str(args.flights)], capture_output=True, text=True, check=True)
    values = dict(line.split() for line in out.stdout.splitlines())
    return float(values["seconds_per_flight"])


def campaigns(args):
    walls = {}
    for fmus in ("python", "native"):
        with tempfile.TemporaryDirectory() as tmp:
            cfg = mc.CampaignConfig(runs=args.runs, seed=0, dispersions=mc.TABLE_2,
                                    base=ex.EntryExperiment(fmu_dir=args.fmu_dir, fmus=fmus))
            t = time.perf_counter()
            res = mc.run_campaign(cfg, tmp, workers=2, progress=False, plots=False)
            walls[fmus] = time.perf_counter() - t
            assert res.summary["runs"] == args.runs
    return walls


def render(out: dict) -> str:
    med = {"ode": out["ode_median_s"], "python": out["python_median_s"],
           "native": out["native_median_s"]}
    walls = {"python": out["mc_python_wall_s"], "native": out["mc_native_wall_s"]}
    runs, per_flight = out["mc_runs"], out["c_program_s_per_flight"]
    table = (
        "| run | wall time | ratio | target |\n"
        "|---|---|---|---|\n"
        f"| solve_ivp RK45 rtol 1e-6, one ODE (nominal) | {med['ode']:.3f} s | 1 | |\n"
        f"| our master, Python pair, h = 0.1 s | {med['python']:.3f} s | "
        f"{med['python'] / med['ode']:.2f} × ODE | |\n"
        f"| our master, native pair, h = 0.1 s | {med['native']:.4f} s | "
        f"**{med['native'] / med['ode']:.3f} × ODE** | ≤ 0.2 |\n"
        f"| C master (fly_loop.c), native pair, per flight | {per_flight * 1e3:.2f} ms | | "
        "≤ 10 ms |\n"
        f"| Monte Carlo, {runs} runs, 2 workers, Python pair | {walls['python']:.1f} s | | |\n"
        f"| Monte Carlo, {runs} runs, 2 workers, native pair | {walls['native']:.1f} s | "
        f"**{walls['native'] / walls['python']:.3f} × Python** | ≤ 0.25 |\n")
    table += ("\nWhere the native pair's time goes through our master (cProfile, own time): "
              + ", ".join(f"{name} {share:.0%}" for name, share in out["profile_native_master"][:5])
              + ".\n")
    return table


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--flights", type=int, default=200)
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--fmu-dir", type=Path, default=ROOT / "build" / "fmu")
    ap.add_argument("--update-readme", action="store_true")
    ap.add_argument("--from-results", action="store_true",
                    help="measure nothing: write the README block from results_native.json")
    args = ap.parse_args()
    results = ROOT / "benchmarks" / "results_native.json"
    if args.from_results:
        table = render(json.loads(results.read_text()))
        print(table)
        return 0 if update_readme(MARK, table) else 1

    ex.ensure_fmus(args.fmu_dir)
    ex.ensure_fmus(args.fmu_dir, fmus="native")
    med, res, prof = flights(args)
    per_flight = c_program(args)
    walls = campaigns(args) if args.runs > 0 else {"python": float("nan"), "native": float("nan")}
    out = {
        "native_median_s": med["native"], "python_median_s": med["python"],
        "ode_median_s": med["ode"], "ratio_native_over_ode": med["native"] / med["ode"],
        "ratio_python_over_ode": med["python"] / med["ode"],
        "native_steps": res.steps, "c_program_s_per_flight": per_flight,
        "c_program_flights": args.flights, "mc_runs": args.runs,
        "mc_python_wall_s": walls["python"], "mc_native_wall_s": walls["native"],
        "ratio_mc_native_over_python": walls["native"] / walls["python"],
        "profile_native_master": profile_summary(prof), "repeats": args.repeats,
        "machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
                   f"Python {platform.python_version()}",
    }
    results.write_text(json.dumps(out, indent=2) + "\n")
    table = render(out)
    print(table)
    if args.update_readme and not update_readme(MARK, table):
        return 1
    sys.stdout.flush()
    os._exit(0)  # pythonfmu's interpreter finalizer can abort at exit


if __name__ == "__main__":
    sys.exit(main())
