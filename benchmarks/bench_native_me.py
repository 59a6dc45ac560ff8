"""Benchmark: our C plant EntryPlantC (FMI 2.0 and 3.0) flown through its Model Exchange
interface (the master integrates it: cosim/components/model_exchange.py, RK45 at --me-rtol 1e-8) against
its own Co-Simulation interface (its internal integrator), in the same process, on the
dispersed case (density x1.1, C_D x0.9, observer, the C guidance DragGuidanceC of the same
FMI version), h = 0.1 s and 1 s:

1. each interface's error against tests/oracles/paper_reference.py's closed loop (the paper's
   equations written again, DOP853 at rtol 1e-12): final downrange and time;
2. cost per flight, warm masters (opened once, reset between flights), the interfaces timed
   alternately (`--repeats`, medians). Co-simulation goes through the compiled exchange
   loop (cosim/master/compiled.py), Model Exchange through the Python loop (the compiled loop
   covers co-simulation FMUs only); co-simulation through the Python loop
   (Master.loop = "python") is timed too, to separate the loop's share from the solver's;
   and ME with DOP853 (--me-method) beside the default RK45.

    python benchmarks/bench_native_me.py [--repeats 5]   # writes results_native_me.json
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from entry_cosim.entry import experiment as ex  # noqa: E402
from entry_cosim.entry import fly as flight  # noqa: E402
from entry_cosim.fmu_src.native.models import GUIDANCE, PLANT  # noqa: E402
from entry_cosim.fmu_src.native.build import build_native  # noqa: E402

from tests.oracles import paper_reference as pr  # noqa: E402

DISPERSED = {"density_factor": 1.1, "cd_factor": 0.9}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    out = {"machine": f"{platform.machine()}, {os.cpu_count()} cores, Python "
                      f"{platform.python_version()}", "load_average": os.getloadavg()[0]}
    with tempfile.TemporaryDirectory() as tmp:
        for version in ("2.0", "3.0"):
            d = Path(tmp) / version
            plant, guidance = build_native(PLANT, d, version), build_native(GUIDANCE, d, version)
            for h in (0.1, 1.0):
                ref = pr.closed_loop(pr.Vehicle(**DISPERSED), h=h)
                row, masters = {}, {}
                for label, interface, loop, method in (
                        ("cs", "co-simulation", "auto", "RK45"),
                        ("me", "model-exchange", "auto", "RK45"),
                        ("me_dop853", "model-exchange", "auto", "DOP853"),
                        ("cs_python_loop", "co-simulation", "python", "RK45")):
                    exp = ex.EntryExperiment(plant_fmu=plant, controller_fmu=guidance,
                                             fmus="native", comm_step=h,
                                             plant_parameters=DISPERSED,
                                             plant_interface=interface, me_method=method)
                    m = flight.open_master(exp)
                    m.loop = loop
                    masters[label] = (exp, m)
                    s = flight.run(exp, master=m).summary
                    row[f"{label}_downrange_error_m"] = (s["final_downrange_km"] * 1e3
                                                         - ref.downrange)
                    row[f"{label}_time_error_s"] = s["final_time_s"] - ref.time
                    row[f"{label}_final_velocity_mps"] = s["final_velocity_mps"]
                times = {label: [] for label in masters}
                for _ in range(args.repeats):
                    for label, (exp, m) in masters.items():
                        t0 = time.perf_counter()
                        flight.run(exp, master=m)
                        times[label].append(time.perf_counter() - t0)
                for label, ts in times.items():
                    row[f"{label}_s_per_flight"] = statistics.median(ts)
                row["me_over_cs"] = row["me_s_per_flight"] / row["cs_s_per_flight"]
                row["me_over_cs_python_loop"] = (row["me_s_per_flight"]
                                                 / row["cs_python_loop_s_per_flight"])
                for _exp, m in masters.values():
                    flight.close_master(m)
                out[f"FMI {version}, h={h:g}"] = row
                print(version, h, json.dumps(row, indent=1), flush=True)
    (ROOT / "benchmarks" / "results_native_me.json").write_text(json.dumps(out, indent=2) + "\n")


if __name__ == "__main__":
    main()
    sys.stdout.flush()
    os._exit(0)
