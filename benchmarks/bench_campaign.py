"""Benchmark: the paper's 1000-run Monte Carlo campaign (Table 2 dispersions, Monte Carlo
gains, h = 0.1 s) on a Dask LocalCluster with 1 and then 2 worker processes, on this machine.

Reports each wall time (cluster start-up included, FMU build excluded), the runs per
second, and the scaling ratio t(1 worker) / t(2 workers). Targets: 1000 runs in at most
120 s with 2 workers, and a ratio of at least 1.8. Also checks that both campaigns wrote
identical rows (the results must not depend on the number of workers).

    python benchmarks/bench_campaign.py [--runs 1000] [--update-docs]
"""

from __future__ import annotations

import argparse
import csv
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from readme_block import render_campaign, update_doc  # noqa: E402
from entry_cosim.studies.campaign import runner as mc  # noqa: E402
from entry_cosim.studies.campaign.config import CampaignConfig  # noqa: E402
from entry_cosim.entry import experiment as ex  # noqa: E402
from entry_cosim.entry.system import ensure_fmus  # noqa: E402
from results_files import UPDATE_DOCS_HELP, write_results  # noqa: E402

MARK = "bench:campaign"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--fmu-dir", type=Path, default=ROOT / "build" / "fmu")
    ap.add_argument("--update-docs", action="store_true",
                    help=UPDATE_DOCS_HELP)
    args = ap.parse_args()
    ensure_fmus(args.fmu_dir)
    # the guided runs only (floor=False): the numbers stay comparable with earlier ones
    config = CampaignConfig(runs=args.runs, seed=0, floor=False,
                               base=ex.EntryExperiment(fmu_dir=args.fmu_dir))
    times, rows = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for workers in (1, 2):
            out = Path(tmp) / f"w{workers}"
            t = time.perf_counter()
            res = mc.run_campaign(config, out, workers=workers, progress=False, plots=False)
            times[workers] = time.perf_counter() - t
            with open(out / "runs.csv") as fh:
                rows[workers] = sorted(csv.DictReader(fh), key=lambda r: int(r["run"]))
            print(f"{workers} worker(s): {times[workers]:.1f} s, {res.summary['ok']} ok, "
                  f"{res.summary['failed']} failed", flush=True)
    identical = rows[1] == rows[2]
    ratio = times[1] / times[2]
    out = {"runs": args.runs, "wall_time_1_worker_s": times[1], "wall_time_2_workers_s": times[2],
           "scaling_ratio": ratio, "identical_rows": identical,
           "machine": f"{platform.machine()}, {os.cpu_count()} cores, "
                      f"Python {platform.python_version()}"}
    write_results("campaign", out, args.update_docs)
    table = render_campaign(out)
    print(table)
    if args.update_docs and not update_doc(MARK, table):
        return 1
    sys.stdout.flush()
    os._exit(0 if identical else 1)


if __name__ == "__main__":
    sys.exit(main())
