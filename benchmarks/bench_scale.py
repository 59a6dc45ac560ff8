"""Benchmark: a large campaign of the native pair on a 2-worker Dask LocalCluster (compiled
loop, Table 2 dispersions, with the floor flights): wall time, runs per second, peak memory
of the client process (which also hosts the LocalCluster's scheduler) and of each worker,
the size of runs.csv, and the number of Dask tasks; the same peaks for smaller campaigns
(`--memory-runs`, each flown in a fresh process of this script, so that a peak is its own:
a process's peak RSS only grows), to show whether memory grows with the runs; the client's
peak once the figures are drawn from the large campaign's runs.csv; then the scaling from 1
to 2 workers on a campaign of `--scaling-runs` runs, cluster start and close included (each
the faster of two, alternating 1 and 2 workers). Written to results_scale.json and the
blocks `bench:scale` and `bench:scale-memory` of docs/speed.md. `--baseline FILE` carries an
earlier measurement of the peaks (a JSON {"code": ..., "memory": [...]}) into the results,
to be shown beside them.

    python benchmarks/bench_scale.py [--runs 100000] [--memory-runs 1000 10000]
        [--scaling-runs 10000] [--baseline FILE] [--update-docs]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from readme_block import render_scale as render, render_scale_memory, update_doc  # noqa: E402
from results_files import UPDATE_DOCS_HELP, write_results  # noqa: E402

from entry_cosim.studies.campaign import runner as mc  # noqa: E402
from entry_cosim.studies.campaign.figures import FigureSample, campaign_plots  # noqa: E402
from entry_cosim.studies.campaign.stats import mode_label, summarize_file  # noqa: E402
from entry_cosim.studies.campaign.config import CampaignConfig  # noqa: E402
from entry_cosim.studies.campaign.dispersions import TABLE_2  # noqa: E402
from entry_cosim.entry import experiment as ex  # noqa: E402
from entry_cosim.studies.engine import local_cluster  # noqa: E402
from entry_cosim.entry.system import ensure_fmus  # noqa: E402

MARK, MEMORY_MARK = "bench:scale", "bench:scale-memory"


def _peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # Linux: KiB


def _scaling(runs: int, fmu_dir: Path) -> dict:
    """Wall times of a `runs`-run campaign on 1 and on 2 workers as `entry-cosim mc` flies it
    (its own LocalCluster, start and close included), each the faster of two, alternating."""
    config = CampaignConfig(runs=runs, seed=0, dispersions=TABLE_2,
                            base=ex.EntryExperiment(fmu_dir=fmu_dir, fmus="native"))
    walls = {1: float("inf"), 2: float("inf")}
    for workers in (1, 2, 1, 2):
        with tempfile.TemporaryDirectory() as tmp:
            t = time.perf_counter()
            mc.run_campaign(config, tmp, workers=workers, progress=False, plots=False)
            wall = time.perf_counter() - t
        print(f"{runs} runs on {workers} worker(s): {wall:.1f} s", flush=True)
        walls[workers] = min(walls[workers], wall)
    return {"scaling_runs": runs, "scaling_wall_1w_s": walls[1], "scaling_wall_2w_s": walls[2],
            "scaling_1_to_2": walls[1] / walls[2]}


def _config(runs: int, fmu_dir: Path) -> CampaignConfig:
    return CampaignConfig(runs=runs, seed=0, dispersions=TABLE_2,
                          base=ex.EntryExperiment(fmu_dir=fmu_dir, fmus="native"))


def _campaign(runs: int, fmu_dir: Path, tmp: str) -> dict:
    """The campaign on a 2-worker LocalCluster (start included, figures off, as
    `entry-cosim mc --no-plot` flies it), its wall time, the workers' peaks."""
    t = time.perf_counter()
    cluster, client = local_cluster(2)
    try:
        res = mc.run_campaign(_config(runs, fmu_dir), tmp, client=client, progress=False,
                              plots=False)
        wall = time.perf_counter() - t
        peaks = client.run(_peak_rss_mb)
    finally:
        client.close()
        cluster.close()
    return {"runs": runs, "ok": res.summary["ok"], "wall_s": wall,
            "worker_peak_rss_mb": sorted(peaks.values())}


def _child(runs: int, fmu_dir: Path) -> int:
    """--child: one campaign in this fresh process; its peaks as one JSON line."""
    with tempfile.TemporaryDirectory() as tmp:
        out = _campaign(runs, fmu_dir, tmp)
    out["client_peak_rss_mb"] = _peak_rss_mb()
    print(json.dumps(out), flush=True)
    os._exit(0)


def _memory_point(runs: int, fmu_dir: Path) -> dict:
    proc = subprocess.run([sys.executable, __file__, "--child", str(runs), "--fmu-dir",
                           str(fmu_dir)], capture_output=True, text=True, check=True)
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    print(f"{runs} runs in a fresh process: client {out['client_peak_rss_mb']:.0f} MB, "
          f"workers {', '.join(f'{m:.0f}' for m in out['worker_peak_rss_mb'])} MB", flush=True)
    return out


def _figures(runs_csv: Path, config: CampaignConfig, out: Path) -> float:
    """Draw the campaign's figures from its runs.csv as run_campaign does with plots on
    (summary and sample in one pass, the histograms in a second); the seconds it took."""
    t = time.perf_counter()
    first = FigureSample(config.seed)
    summarize_file(runs_csv, config, also=[first])
    campaign_plots(runs_csv, out, first,
                   mode_label(config.experiment().parameters()["controller"]))
    return time.perf_counter() - t


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=100_000)
    ap.add_argument("--memory-runs", type=int, nargs="*", default=[1000, 10_000],
                    help="smaller campaigns whose peaks are measured, each in a fresh process")
    ap.add_argument("--scaling-runs", type=int, default=10_000,
                    help="runs of the 1- and 2-worker campaigns (0: no scaling measured)")
    ap.add_argument("--fmu-dir", type=Path, default=ROOT / "build" / "fmu")
    ap.add_argument("--baseline", type=Path,
                    help="an earlier measurement of the peaks, shown beside these")
    ap.add_argument("--keep", type=Path,
                    help="copy the large campaign's runs.csv to this file")
    ap.add_argument("--child", type=int, help=argparse.SUPPRESS)
    ap.add_argument("--update-docs", action="store_true",
                    help=UPDATE_DOCS_HELP)
    args = ap.parse_args()
    fmu_dir = args.fmu_dir.resolve()
    ensure_fmus(fmu_dir, fmus="native")
    if args.child:
        return _child(args.child, fmu_dir)
    memory = [_memory_point(n, fmu_dir) for n in args.memory_runs]
    config = _config(args.runs, fmu_dir)
    load0 = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        big = _campaign(args.runs, fmu_dir, tmp)
        size = (Path(tmp) / "runs.csv").stat().st_size
        client_peak = _peak_rss_mb()  # before the figures and the scaling campaigns
        figures_s = _figures(Path(tmp) / "runs.csv", config, Path(tmp))
        figures_peak = _peak_rss_mb()
        if args.keep:
            shutil.copyfile(Path(tmp) / "runs.csv", args.keep)
    wall = big["wall_s"]
    memory.append({**big, "client_peak_rss_mb": client_peak})
    batch = mc.batch_size(args.runs)
    scaling = _scaling(args.scaling_runs, fmu_dir) if args.scaling_runs > 0 else {}
    out = {"runs": args.runs, "ok": big["ok"], "wall_s": wall,
           "runs_per_s": args.runs / wall, "batch": batch, "tasks": -(-args.runs // batch),
           "client_peak_rss_mb": client_peak,
           "worker_peak_rss_mb": big["worker_peak_rss_mb"], "runs_csv_mb": size / 1e6,
           "bytes_per_row": size / args.runs,
           "figures_s": figures_s, "client_peak_with_figures_rss_mb": figures_peak,
           "memory": [{k: m[k] for k in ("runs", "client_peak_rss_mb", "worker_peak_rss_mb",
                                         "wall_s")} for m in memory],
           **({"memory_before": json.loads(args.baseline.read_text())} if args.baseline
              else {}),
           **scaling,
           "load_average": f"{load0:.1f}, {os.getloadavg()[0]:.1f}",
           "machine": f"{platform.machine()}, {os.cpu_count()} cores, "
                      f"Python {platform.python_version()}"}
    write_results("scale", out, args.update_docs)
    table, memory_table = render(out), render_scale_memory(out)
    print(table)
    print(memory_table)
    if args.update_docs and not (update_doc(MARK, table) and update_doc(MEMORY_MARK,
                                                                         memory_table)):
        return 1
    sys.stdout.flush()
    os._exit(0)


if __name__ == "__main__":
    sys.exit(main())
