"""Benchmark: one nominal co-simulation (observer, h = 0.1 s, Gauss-Seidel, two pythonfmu
FMUs through fmpy) against one solve_ivp (RK45, rtol 1e-6) of the same closed loop written
as a single continuous-time ODE (plant + observer + guidance law), in one process.

Both are timed alternately, `--repeats` times each after one warm-up, and compared by their
medians: the ratio co-simulation / ODE is what docs/speed.md reports (target: <= 1). Loading
and building FMUs is not timed (a campaign pays it once); the co-simulation's time includes
everything from fmi2SetupExperiment to the last doStep.

    python benchmarks/bench_cosim_vs_ode.py [--repeats 7] [--update-docs]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from entry_cosim.controller import ReferenceProfile  # noqa: E402
from readme_block import render_cosim_vs_ode, update_doc  # noqa: E402
from entry_cosim.entry import experiment as ex  # noqa: E402
from entry_cosim.entry import fly as flight  # noqa: E402
from entry_cosim.entry.summary import TARGET_DOWNRANGE  # noqa: E402
from entry_cosim.entry.system import ensure_fmus  # noqa: E402
from tests.oracles.monolithic import continuous_loop  # noqa: E402
from results_files import UPDATE_DOCS_HELP, write_results  # noqa: E402

MARK = "bench:cosim-vs-ode"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--fmu-dir", type=Path, default=ROOT / "build" / "fmu")
    ap.add_argument("--update-docs", action="store_true",
                    help=UPDATE_DOCS_HELP)
    args = ap.parse_args()

    ensure_fmus(args.fmu_dir)
    exp = ex.EntryExperiment(fmu_dir=args.fmu_dir, comm_step=0.1)
    master = flight.open_master(exp)
    ref = ReferenceProfile.load()
    settings, params = exp.settings(), exp.parameters()

    def cosim():
        return master.run(settings, params)

    def ode():
        return continuous_loop(reference=ref, rtol=1e-6)

    cosim(), ode()  # warm-up
    t_cosim, t_ode = [], []
    for _ in range(args.repeats):
        t = time.perf_counter()
        res = cosim()
        t_cosim.append(time.perf_counter() - t)
        t = time.perf_counter()
        sol = ode()
        t_ode.append(time.perf_counter() - t)
    master.close()
    med_c, med_o = statistics.median(t_cosim), statistics.median(t_ode)
    out = {
        "cosim_median_s": med_c,
        "ode_median_s": med_o,
        "ratio_cosim_over_ode": med_c / med_o,
        "cosim_steps": res.steps,
        "ode_steps": len(sol.time) - 1,
        "cosim_downrange_error_m": res.final("plant.downrange") - TARGET_DOWNRANGE,
        "ode_downrange_error_m": sol.downrange - TARGET_DOWNRANGE,
        "repeats": args.repeats,
        "machine": f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
                   f"Python {platform.python_version()}",
    }
    write_results("cosim_vs_ode", out, args.update_docs)
    table = render_cosim_vs_ode(out)
    print(table)
    if args.update_docs and not update_doc(MARK, table):
        return 1
    sys.stdout.flush()
    os._exit(0)  # pythonfmu's interpreter finalizer can abort at exit


if __name__ == "__main__":
    sys.exit(main())
