"""Benchmark: a large campaign of the native pair on a 2-worker Dask LocalCluster (compiled
loop, Table 2 dispersions, with the floor flights): wall time, runs per second, peak memory
of the client process (which also hosts the LocalCluster's scheduler) and of each worker,
the size of runs.csv, and the number of Dask tasks; then the scaling from 1 to 2 workers on
a campaign of `--scaling-runs` runs, cluster start and close included (each the faster of
two, alternating 1 and 2 workers). Written to results_scale.json and the block `bench:scale`
of docs/speed.md.

    python benchmarks/bench_scale.py [--runs 100000] [--scaling-runs 10000] [--update-docs]
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from readme_block import render_scale as render, update_doc  # noqa: E402
from results_files import UPDATE_DOCS_HELP, write_results  # noqa: E402

from entry_cosim.studies.campaign import runner as mc  # noqa: E402
from entry_cosim.studies.campaign.config import CampaignConfig  # noqa: E402
from entry_cosim.studies.campaign.dispersions import TABLE_2  # noqa: E402
from entry_cosim.entry import experiment as ex  # noqa: E402
from entry_cosim.studies.engine import local_cluster  # noqa: E402
from entry_cosim.entry.system import ensure_fmus  # noqa: E402

MARK = "bench:scale"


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


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=100_000)
    ap.add_argument("--scaling-runs", type=int, default=10_000,
                    help="runs of the 1- and 2-worker campaigns (0: no scaling measured)")
    ap.add_argument("--fmu-dir", type=Path, default=ROOT / "build" / "fmu")
    ap.add_argument("--update-docs", action="store_true",
                    help=UPDATE_DOCS_HELP)
    args = ap.parse_args()
    fmu_dir = args.fmu_dir.resolve()
    ensure_fmus(fmu_dir, fmus="native")
    config = CampaignConfig(runs=args.runs, seed=0, dispersions=TABLE_2,
                               base=ex.EntryExperiment(fmu_dir=fmu_dir, fmus="native"))
    load0 = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        t = time.perf_counter()
        cluster, client = local_cluster(2)
        try:
            res = mc.run_campaign(config, tmp, client=client, progress=False, plots=False)
            wall = time.perf_counter() - t
            peaks = client.run(_peak_rss_mb)
        finally:
            client.close()
            cluster.close()
        size = (Path(tmp) / "runs.csv").stat().st_size
    client_peak = _peak_rss_mb()  # before the scaling campaigns, which are smaller
    batch = mc.batch_size(args.runs)
    scaling = _scaling(args.scaling_runs, fmu_dir) if args.scaling_runs > 0 else {}
    out = {"runs": args.runs, "ok": res.summary["ok"], "wall_s": wall,
           "runs_per_s": args.runs / wall, "batch": batch, "tasks": -(-args.runs // batch),
           "client_peak_rss_mb": client_peak,
           "worker_peak_rss_mb": sorted(peaks.values()), "runs_csv_mb": size / 1e6,
           "bytes_per_row": size / args.runs, **scaling,
           "load_average": f"{load0:.1f}, {os.getloadavg()[0]:.1f}",
           "machine": f"{platform.machine()}, {os.cpu_count()} cores, "
                      f"Python {platform.python_version()}"}
    write_results("scale", out, args.update_docs)
    table = render(out)
    print(table)
    if args.update_docs and not update_doc(MARK, table):
        return 1
    sys.stdout.flush()
    os._exit(0)


if __name__ == "__main__":
    sys.exit(main())
