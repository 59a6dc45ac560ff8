"""Benchmark: what a campaign adds to a flight, its marginal cost per run (issue 27).

In one run of this script, on the native pair (EntryPlantC + DragGuidanceC, h = 0.1 s):

1. the C master's flight (examples/c_importer/fly_loop.c, built and timed as
   bench_native.py does: the mean over `--flights` flights, instances reset between them),
   the fastest of a measurement before and one after the campaigns;
2. the campaign's marginal cost per run, (T(N + 10) - T(10)) / N, T the wall time of a whole
   `entry-cosim mc` process (Table 2 dispersions, seed 0, its own LocalCluster, no figures),
   for 1 and 2 workers, with the floor flights and without (`--no-floor`); each T the fastest
   of `--repeats`, the small and the large campaign alternating, so that what a process pays
   once (imports, the cluster's start and close, the workers' FMUs) cancels out. Also the
   processes' CPU time per run at the margin (getrusage of the children: the client, the
   scheduler and the workers together);
3. the ratios to the C flight. Target: every marginal cost <= 1.5x the C flight. On a
   machine shared with other work the wall times stretch with its load; the CPU times less
   so: their ratio (all the campaign's processes against fly_loop's process) is given too.

The rows of the 1- and 2-worker campaigns are compared (sorted): they must be identical.

    python benchmarks/bench_campaign_cost.py [--runs 1000] [--repeats 3] [--update-docs]
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_native import c_master  # noqa: E402
from readme_block import render_campaign_cost as render, update_doc  # noqa: E402
from results_files import UPDATE_DOCS_HELP, write_results  # noqa: E402

from entry_cosim.entry.system import ensure_fmus  # noqa: E402

MARK = "bench:campaign-cost"
SMALL = 10  # runs of the campaign whose time is subtracted
TARGET = 1.5  # x the C flight


def c_flight(cmd: list[str], flights: int) -> tuple[float, float]:
    """(wall seconds per flight as fly_loop times it, CPU seconds per flight of its process,
    loading included: a few ms in all)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    out = subprocess.run([*cmd, str(flights)], capture_output=True, text=True, check=True)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    values = dict(line.split() for line in out.stdout.splitlines())
    return float(values["seconds_per_flight"]), cpu / flights


def mc_process(fmu_dir: Path, runs: int, workers: int, floor: bool, out: Path):
    """(wall seconds, CPU seconds of the process and its children) of one whole
    `entry-cosim mc` process."""
    cmd = [sys.executable, "-m", "entry_cosim.cli.main", "mc", "--runs", str(runs),
           "--fmus", "native", "--fmu-dir", str(fmu_dir), "--workers", str(workers),
           "--no-progress", "--no-plot", "--out", str(out)] + ([] if floor else ["--no-floor"])
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed ({proc.returncode}): {proc.stderr[-2000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def margins(args) -> tuple[dict, bool]:
    """{'1w_floor': {...}, ...}: the fastest T of each campaign and the marginal costs."""
    cases = [(w, floor) for floor in (False, True) for w in (1, 2)]
    best: dict = {}
    rows: dict = {}
    with tempfile.TemporaryDirectory() as tmp:
        for rep in range(args.repeats):
            for w, floor in cases:
                for runs in (SMALL, SMALL + args.runs):
                    out = Path(tmp) / f"w{w}-f{int(floor)}-n{runs}-{rep}"
                    wall, cpu = mc_process(args.fmu_dir, runs, w, floor, out)
                    key = (w, floor, runs)
                    old = best.get(key, (float("inf"), float("inf")))
                    best[key] = (min(old[0], wall), min(old[1], cpu))
                    print(f"{runs} runs, {w} worker(s), floor {'on' if floor else 'off'}: "
                          f"{wall:.2f} s wall, {cpu:.2f} s CPU", flush=True)
                    if runs > SMALL and rep == 0:
                        text = (out / "runs.csv").read_text().splitlines()
                        rows[(w, floor)] = (text[0], sorted(text[1:]))
    same = all(rows[(1, f)] == rows[(2, f)] for f in (False, True))
    out = {}
    for w, floor in cases:
        small, large = best[(w, floor, SMALL)], best[(w, floor, SMALL + args.runs)]
        out[f"{w}w_{'floor' if floor else 'no_floor'}"] = {
            "workers": w, "floor": floor, "t_small_s": small[0], "t_large_s": large[0],
            "marginal_s_per_run": (large[0] - small[0]) / args.runs,
            "marginal_cpu_s_per_run": (large[1] - small[1]) / args.runs}
    return out, same


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1000,
                    help="N: the large campaign has N + 10 runs (default 1000)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--flights", type=int, default=300, help="flights of the C master")
    ap.add_argument("--fmu-dir", type=Path, default=ROOT / "build" / "fmu")
    ap.add_argument("--update-docs", action="store_true", help=UPDATE_DOCS_HELP)
    args = ap.parse_args()
    args.fmu_dir = args.fmu_dir.resolve()
    ensure_fmus(args.fmu_dir, fmus="native")
    load0 = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        cmd = c_master(args.fmu_dir, Path(tmp))
        c_before = c_flight(cmd, args.flights)
        cases, same = margins(args)
        c_after = c_flight(cmd, args.flights)
    c, c_cpu = min(c_before[0], c_after[0]), min(c_before[1], c_after[1])
    for case in cases.values():
        case["ratio_to_c"] = case["marginal_s_per_run"] / c
        case["cpu_ratio_to_c"] = case["marginal_cpu_s_per_run"] / c_cpu
    out = {"runs": args.runs, "small_runs": SMALL, "repeats": args.repeats,
           "c_flight_s": c, "c_flight_before_s": c_before[0], "c_flight_after_s": c_after[0],
           "c_flight_cpu_s": c_cpu,
           "c_flights": args.flights, "target_ratio": TARGET, "cases": cases,
           "rows_identical_1_2_workers": same,
           "load_average": f"{load0:.1f} at the start, {os.getloadavg()[0]:.1f} at the end",
           "machine": f"{platform.machine()}, {os.cpu_count()} cores, "
                      f"Python {platform.python_version()}"}
    write_results("campaign_cost", out, args.update_docs)
    table = render(out)
    print(table)
    if args.update_docs and not update_doc(MARK, table):
        return 1
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
