"""Benchmark: our master on the native pair (EntryPlantC + DragGuidanceC, C) with its compiled
exchange loop and with its Python loop, against the plain C master (examples/c_importer/
fly_loop.c), the Ecos engine (ecospy) on the same exported SSP, the Python pair and the
monolithic solve_ivp closed loop; every ratio measured in one run of this script:

1. per flight (h = 0.1 s, loading not timed, medians of `--repeats` alternating runs): our
   master's compiled loop and Python loop, native pair; the Python pair; one solve_ivp (RK45,
   rtol 1e-6); the C master (mean over `--flights`, instances reset between flights); Ecos,
   one `step(n)` per flight on the SSP that `export-ssp --fmus native` writes, against our
   master flying that SSP with Ecos's scheme (Jacobi). Targets: compiled loop <= 2x the C
   master and <= 0.5x Ecos; native / ODE <= 0.2.
2. the Monte Carlo campaign (Table 2, `--runs` runs, seed 0, with its floor flights: 3 flights
   a run) on a fresh Dask LocalCluster started as `entry-cosim mc` starts it, three phases
   timed: the cluster's start, the campaign on it (from the call to its return: the workers'
   first task, with their imports and FMUs opened, included) and the cluster's close. Native
   pair on 2 workers and on 1 (compiled loop, each phase the fastest of `--campaign-repeats`,
   alternating 1 and 2 workers; Python loop), Python pair; against 3 x `--runs` flights of
   the C master (the faster of a run before and one after the campaigns) and of Ecos, spread
   over 2 processes. Targets: native campaign, start and close included, <= 4x the C
   master's flights; 1 -> 2 workers >= 1.8x on the cluster (and stated with start and close);
   native / Python pair <= 0.25.
3. a profile (cProfile) of native-pair flights through our master: where the time goes.

    python benchmarks/bench_native.py [--repeats 7] [--flights 200] [--runs 1000]
                                      [--no-python-campaign] [--update-docs]
    python benchmarks/readme_block.py --from-results   # docs/speed.md from the JSON

Ecos needs `pip install entry-cosim[benchmark]` (ecospy, tbb); without it its rows are blank.
"""

from __future__ import annotations

import argparse
import cProfile
import json
import math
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

from readme_block import render_native as render, update_doc  # noqa: E402
from results_files import UPDATE_DOCS_HELP, results_path  # noqa: E402

from entry_cosim.studies.campaign import runner as mc  # noqa: E402
from entry_cosim.studies.campaign.config import CampaignConfig  # noqa: E402
from entry_cosim.studies.campaign.dispersions import TABLE_2  # noqa: E402
from entry_cosim.studies.engine import local_cluster  # noqa: E402
from entry_cosim.entry import experiment as ex  # noqa: E402
from entry_cosim.entry import fly as flight  # noqa: E402
from entry_cosim.entry.system import ensure_fmus  # noqa: E402
from entry_cosim.controller import ReferenceProfile  # noqa: E402
from entry_cosim.master import compiled  # noqa: E402
from entry_cosim.fmu_src.native.binaries import compiler, fmi_headers  # noqa: E402
from tests.oracles.monolithic import continuous_loop  # noqa: E402

MARK = "bench:native"
PROGRAM = ROOT / "examples" / "c_importer" / "fly_loop.c"


def flights(args, ssp):
    py_exp = ex.EntryExperiment(fmu_dir=args.fmu_dir)
    nat_exp = ex.EntryExperiment(fmu_dir=args.fmu_dir, fmus="native")
    ssp_exp = ex.EntryExperiment(ssp=ssp, scheme="jacobi")
    py, nat, slow, on_ssp = (flight.open_master(e) for e in (py_exp, nat_exp, nat_exp, ssp_exp))
    slow.loop = "python"
    # each master with its system's stop signal and its FMUs' parameter names
    py_settings, py_params = flight.run_settings(py_exp, py.system), flight.run_parameters(py_exp, py)
    settings, params = flight.run_settings(nat_exp, nat.system), flight.run_parameters(nat_exp, nat)
    ssp_settings = flight.run_settings(ssp_exp, on_ssp.system)
    ssp_params = flight.run_parameters(ssp_exp, on_ssp)
    ref = ReferenceProfile.load()
    jobs = {"native": lambda: nat.run(settings, params),
            "native_python_loop": lambda: slow.run(settings, params),
            "ssp_jacobi": lambda: on_ssp.run(ssp_settings, ssp_params),
            "python": lambda: py.run(py_settings, py_params),
            "ode": lambda: continuous_loop(reference=ref, rtol=1e-6)}
    for f in jobs.values():  # warm-up
        f()
    assert all(compiled.prepared(m) for m in (nat, on_ssp))  # the compiled loop flew them
    times = {k: [] for k in jobs}
    for _ in range(args.repeats):
        for k, f in jobs.items():
            t = time.perf_counter()
            f()
            times[k].append(time.perf_counter() - t)
    ssp_steps = on_ssp.run(ssp_settings, ssp_params).steps
    prof = cProfile.Profile()
    prof.enable()
    for _ in range(20):
        res = nat.run(settings, params)
    prof.disable()
    for m in (py, nat, slow, on_ssp):
        flight.close_master(m)
    return {k: statistics.median(v) for k, v in times.items()}, res, prof, ssp_steps


def profile_summary(prof) -> list[tuple[str, float]]:
    """(function, share of the total time) for the largest own-time entries."""
    st = pstats.Stats(prof)
    total = sum(v[2] for v in st.stats.values())
    rows = sorted(((v[2], f"{Path(k[0]).name}:{k[2]}") for k, v in st.stats.items()),
                  reverse=True)
    return [(name, t / total) for t, name in rows[:8]]


def _parallel(commands) -> float:
    """Wall time of the commands run side by side (one process each)."""
    t = time.perf_counter()
    procs = [subprocess.Popen(c, stdout=subprocess.PIPE, text=True) for c in commands]
    outs = [p.communicate()[0] for p in procs]
    wall = time.perf_counter() - t
    if any(p.returncode for p in procs):
        raise RuntimeError(f"a benchmark process failed: {outs}")
    return wall


def c_master(fmu_dir: Path, tmp: Path) -> list[str]:
    """The command line of the C master (fly_loop.c, built into tmp) flying the native pair
    of fmu_dir, dispersed as in native.md (density x1.1, C_D x0.9), h = 0.1 s; the number of
    flights goes last."""
    exe = tmp / "fly_loop"
    subprocess.run([compiler(), "-O2", "-std=c99", "-D_POSIX_C_SOURCE=200809L",
                    f"-I{fmi_headers()}", str(PROGRAM), "-o", str(exe), "-ldl", "-lm"],
                   check=True)
    dirs = []
    for name in ("EntryPlantC", "DragGuidanceC"):
        with zipfile.ZipFile(fmu_dir / f"{name}.fmu") as z:
            z.extractall(tmp / name)
        dirs.append(str(tmp / name))
    return ["env", "-i", str(exe), *dirs, "0.1", "1.1", "0.9"]


def c_program(args, flights_total):
    """(seconds per flight, wall time of flights_total flights over 2 processes)."""
    with tempfile.TemporaryDirectory() as tmp:
        cmd = c_master(args.fmu_dir, Path(tmp))
        out = subprocess.run([*cmd, str(args.flights)], capture_output=True, text=True,
                             check=True)
        wall = _parallel([[*cmd, str(n)] for n in _halves(flights_total)]) if flights_total \
            else float("nan")
    values = dict(line.split() for line in out.stdout.splitlines())
    return float(values["seconds_per_flight"]), wall


def _halves(n):
    return [n - n // 2, n // 2]


ECOS = r"""
import ctypes, statistics, sys, time
ctypes.CDLL(sys.argv[1])
from ecospy import EcosSimulation
sim = EcosSimulation(ssp_path=sys.argv[2], step_size=0.1)
steps, flights = int(sys.argv[3]), int(sys.argv[4])
times = []
for i in range(flights):
    t = time.perf_counter()
    if i:
        sim.reset()
    sim.init()
    sim.step(steps)
    times.append(time.perf_counter() - t)
print("median", statistics.median(times[1:] or times))
print("downrange", sim.get_real("plant::downrange"))
"""


def tbb_library() -> str | None:
    """libtbb.so.12 of this environment (the tbb package puts it in the prefix's lib/)."""
    import sysconfig

    for d in (Path(sys.prefix) / "lib", Path(sys.base_prefix) / "lib",
              Path(sysconfig.get_config_var("LIBDIR") or "/nonexistent")):
        if (d / "libtbb.so.12").exists():
            return str(d / "libtbb.so.12")
    return None


def ecos(args, ssp, steps, flights_total):
    """(seconds per flight (median), wall time of flights_total flights over 2 processes), or
    NaNs without ecospy/tbb."""
    tbb = tbb_library()
    try:
        import importlib.util

        have = tbb is not None and importlib.util.find_spec("ecospy") is not None
    except ImportError:
        have = False
    if not have:
        print("ecospy or tbb is not installed: no Ecos rows", file=sys.stderr)
        return float("nan"), float("nan")
    cmd = [sys.executable, "-c", ECOS, tbb, str(ssp), str(steps)]
    out = subprocess.run([*cmd, str(max(3, args.repeats))], capture_output=True, text=True,
                         check=True).stdout
    per_flight = float(dict(line.split() for line in out.splitlines()
                            if line.startswith(("median", "downrange")))["median"])
    wall = _parallel([[*cmd, str(n)] for n in _halves(flights_total)]) if flights_total \
        else float("nan")
    return per_flight, wall


def campaign(args, fmus, workers, loop="auto"):
    """(seconds to start the cluster, seconds of the campaign on it, seconds to close it,
    the rows): a fresh LocalCluster as `entry-cosim mc` starts it, so the campaign's time
    includes its workers' first task (imports, FMUs opened) but not their processes' start."""
    if loop == "python":
        os.environ["ENTRY_COSIM_LOOP"] = "python"  # the workers inherit it
    try:
        with tempfile.TemporaryDirectory() as tmp:
            cfg = CampaignConfig(runs=args.runs, seed=0, dispersions=TABLE_2,
                                 base=ex.EntryExperiment(fmu_dir=args.fmu_dir, fmus=fmus))
            t0 = time.perf_counter()
            cluster, client = local_cluster(workers)
            t1 = time.perf_counter()
            try:
                res = mc.run_campaign(cfg, tmp, client=client, progress=False, plots=False)
                t2 = time.perf_counter()
            finally:
                client.close()
                cluster.close()
            t3 = time.perf_counter()
            assert res.summary["runs"] == args.runs
            rows = (Path(tmp) / "runs.csv").read_text()
    finally:
        os.environ.pop("ENTRY_COSIM_LOOP", None)
    return (t1 - t0, t2 - t1, t3 - t2), rows


def campaigns(args):
    """{key: (start, campaign, close) seconds}; the compiled loop's campaigns flown
    `--campaign-repeats` times alternately (1 worker, 2 workers, ...), each phase the
    fastest of its repeats (the machine's load drifts over a run of minutes); the Python
    loop's and the Python pair's once."""
    phases, rows = {}, {}
    keys = [("native", w, "auto") for _ in range(args.campaign_repeats) for w in (1, 2)]
    keys.append(("native", 2, "python"))
    if args.python_campaign:
        keys.append(("python", 2, "auto"))
    for fmus, workers, loop in keys:
        key = f"{fmus}_{workers}w" + ("_python_loop" if loop == "python" else "")
        times, rows[key] = campaign(args, fmus, workers, loop)
        best = phases.get(key, (math.inf,) * 3)
        phases[key] = tuple(min(a, b) for a, b in zip(times, best))
        print(f"campaign {key}: cluster start {times[0]:.2f} s, campaign {times[1]:.2f} s, "
              f"close {times[2]:.2f} s", flush=True)
    same = sorted(rows["native_2w"].splitlines()) == sorted(rows["native_1w"].splitlines()) \
        == sorted(rows["native_2w_python_loop"].splitlines())
    return phases, same


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--flights", type=int, default=200)
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--campaign-repeats", type=int, default=3)
    ap.add_argument("--no-python-campaign", dest="python_campaign", action="store_false",
                    help="leave out the Python pair's campaign (the longest part)")
    ap.add_argument("--fmu-dir", type=Path, default=ROOT / "build" / "fmu")
    ap.add_argument("--update-docs", action="store_true",
                    help=UPDATE_DOCS_HELP)
    args = ap.parse_args()
    args.fmu_dir = args.fmu_dir.resolve()
    results = results_path("native", args.update_docs)
    results.parent.mkdir(parents=True, exist_ok=True)
    ensure_fmus(args.fmu_dir)
    ensure_fmus(args.fmu_dir, fmus="native")
    load0 = f"{os.getloadavg()[0]:.1f}"
    with tempfile.TemporaryDirectory() as tmp:
        ssp = Path(tmp) / "native.ssp"
        subprocess.run([sys.executable, "-m", "entry_cosim.cli.main", "export-ssp", str(ssp),
                        "--fmus", "native", "--fmu-dir", str(args.fmu_dir)], check=True,
                       capture_output=True)
        med, res, prof, ssp_steps = flights(args, ssp)
        per_flight, c_wall = c_program(args, 3 * args.runs)
        ecos_flight, ecos_wall = ecos(args, ssp, ssp_steps, 3 * args.runs)
    phases, same = campaigns(args) if args.runs > 0 else ({}, None)
    if args.runs > 0:  # the C master's flights again next to the campaigns: the faster one
        c_wall = min(c_wall, c_program(args, 3 * args.runs)[1])
    walls = {k: sum(p) for k, p in phases.items()}  # cluster start and close included
    on_cluster = {k: p[1] for k, p in phases.items()}
    nan = float("nan")
    out = {
        "flight_s": med, "native_steps": res.steps, "ssp_steps": ssp_steps,
        "c_program_s_per_flight": per_flight, "c_program_flights": args.flights,
        "ecos_s_per_flight": ecos_flight,
        "ratio_native_over_c": med["native"] / per_flight,
        "ratio_native_ssp_over_ecos": med["ssp_jacobi"] / ecos_flight,
        "ratio_native_over_ode": med["native"] / med["ode"],
        "mc_runs": args.runs, "campaign_s": walls, "campaign_on_cluster_s": on_cluster,
        "cluster_start_s": {k: p[0] for k, p in phases.items()},
        "cluster_close_s": {k: p[2] for k, p in phases.items()},
        "campaign_rows_identical": same,
        "c_program_campaign_s": c_wall, "ecos_campaign_s": ecos_wall,
        "ratio_campaign_over_c": walls.get("native_2w", nan) / c_wall,
        "scaling_1_to_2": on_cluster.get("native_1w", nan) / on_cluster.get("native_2w", nan),
        "scaling_1_to_2_with_start": walls.get("native_1w", nan) / walls.get("native_2w", nan),
        "profile_native_master": profile_summary(prof), "repeats": args.repeats,
        "campaign_repeats": args.campaign_repeats,
        "load_average": f"{load0} at the start, {os.getloadavg()[0]:.1f} at the end",
        "machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
                   f"Python {platform.python_version()}",
    }
    results.write_text(json.dumps(out, indent=2) + "\n")
    table = render(out)
    print(table)
    if args.update_docs and not update_doc(MARK, table):
        return 1
    sys.stdout.flush()
    os._exit(0)  # pythonfmu's interpreter finalizer can abort at exit


if __name__ == "__main__":
    sys.exit(main())
