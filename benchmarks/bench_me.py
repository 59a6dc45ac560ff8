"""Benchmark: a Model Exchange plant (SupplierMEPlant) integrated by the master, against the
co-simulation supplier plant (SupplierPlant) and the paper's equations. All on the dispersed
case (density x1.1, C_D x0.9, observer, our guidance DragGuidance), h = 0.1 s and 1 s:

1. the communication step's own error: tests/oracles/paper_reference.py's closed loop at h against
   h = 0.01 s (downrange at the trigger);
2. the ME loop's error against that reference (DOP853 at rtol 1e-12), for RK45 and DOP853
   at several --me-rtol, and against SupplierPlant;
3. cost per flight, warm masters (opened once, reset between flights), ME and CS timed
   alternately (`--repeats`, medians);
4. why not CVODE: fmpy.sundials' CVodeSolver (BDF) on the same FMU, open loop (bank held at
   0.9 rad), restarted at every communication point as the held input requires, against
   the same component's RK45, both against paper_reference's open loop.

    python benchmarks/bench_me.py [--repeats 3] [--update-docs]  # --update-docs: benchmarks/results_me.json
"""

from __future__ import annotations

import argparse
import ctypes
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
sys.path.insert(0, str(ROOT / "examples" / "suppliers"))

from entry_cosim.entry import experiment as ex  # noqa: E402
from entry_cosim.entry import fly as flight  # noqa: E402
from entry_cosim.components.factory import open_component  # noqa: E402
from entry_cosim.components.model_exchange import SolverOptions  # noqa: E402
from entry_cosim.components.constant import ConstantSource  # noqa: E402
from entry_cosim.fmu_src.python_fmus.build import build_all  # noqa: E402
from build_suppliers import build_foreign, build_me_plant  # noqa: E402
from entry_cosim.master.algorithm import Connection, Master, Settings  # noqa: E402
from tests.oracles import paper_reference as pr  # noqa: E402
from results_files import UPDATE_DOCS_HELP, write_results  # noqa: E402

DISPERSED = {"density_factor": 1.1, "cd_factor": 0.9}
ME_MAP = ROOT / "examples" / "SupplierMEPlant.mapping.toml"
CS_MAP = ROOT / "examples" / "SupplierPlant.mapping.toml"


def cvode_open_loop(fmu, bank, h, rtol=1e-8):
    """fmpy's CVodeSolver on the FMU's equations, restarted every h: (s, end time, lon)."""
    from fmpy.sundials import CVodeSolver

    c = open_component("plant", fmu)
    c.initialize(0.0, {})
    c.fmu.setReal([6], [bank])
    raw, cc = c._raw, c._c_comp
    pd = ctypes.POINTER(ctypes.c_double)

    class Held:
        def apply(self, t):
            pass

    t_start = time.perf_counter()
    s = CVodeSolver(6, 2, lambda p, n: raw["get_x"](cc, ctypes.cast(p, pd), n),
                    lambda p, n: raw["set_x"](cc, ctypes.cast(p, pd), n),
                    lambda p, n: raw["dx"](cc, ctypes.cast(p, pd), n),
                    lambda p, n: raw["z"](cc, ctypes.cast(p, pd), n),
                    lambda p, n: raw["nominal"](cc, ctypes.cast(p, pd), n),
                    lambda t: raw["time"](cc, t), Held(), 0.0, relativeTolerance=rtol,
                    maxNumSteps=100000)
    k, tc = 0, 0.0
    while True:
        root, _roots, t_ret = s.step(tc, (k + 1) * h)
        if root:
            break
        k += 1
        tc = (k) * h
        s.reset(tc)
    cost = time.perf_counter() - t_start
    raw["get_x"](cc, c._xbuf, 6)
    lon = c._x_view[1]
    c.close()
    return cost, t_ret, lon


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--update-docs", action="store_true", help=UPDATE_DOCS_HELP)
    args = ap.parse_args()
    out = {"machine": f"{platform.machine()}, {os.cpu_count()} cores, Python "
                      f"{platform.python_version()}", "load_average": os.getloadavg()[0]}
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        build_all(d)
        cs_fmu = build_foreign(d)[0]
        me_fmu = build_me_plant(d)
        for h in (0.1, 1.0):
            row = {}
            ref = pr.closed_loop(pr.Vehicle(**DISPERSED), h=h)
            fine = pr.closed_loop(pr.Vehicle(**DISPERSED), h=0.01)
            row["comm_step_error_m"] = ref.downrange - fine.downrange
            cs_exp = ex.EntryExperiment(fmu_dir=d, comm_step=h, plant_fmu=cs_fmu,
                                        plant_mapping=CS_MAP, plant_parameters=DISPERSED)
            me_exp = ex.EntryExperiment(fmu_dir=d, comm_step=h, plant_fmu=me_fmu,
                                        plant_mapping=ME_MAP, plant_parameters=DISPERSED)
            cs_m, me_m = flight.open_master(cs_exp), flight.open_master(me_exp)
            cs = flight.run(cs_exp, master=cs_m).summary
            row["cs_error_m"] = cs["final_downrange_km"] * 1e3 - ref.downrange
            comp = me_m.by_name["plant"]
            for method in ("RK45", "DOP853"):
                for rtol in (1e-6, 1e-8, 1e-10):
                    comp.interface.solver = SolverOptions(rtol=rtol, method=method)
                    me = flight.run(me_exp, master=me_m).summary
                    row[f"{method}_rtol_{rtol:g}"] = {
                        "error_m": me["final_downrange_km"] * 1e3 - ref.downrange,
                        "vs_cs_m": (me["final_downrange_km"] - cs["final_downrange_km"]) * 1e3,
                        "rhs_evaluations": comp.interface.statistics["rhs"],
                        "solver_steps": comp.interface.statistics["steps"]}
            comp.interface.solver = SolverOptions()
            t_cs, t_me = [], []
            for _ in range(args.repeats):
                t0 = time.perf_counter()
                flight.run(cs_exp, master=cs_m)
                t_cs.append(time.perf_counter() - t0)
                t0 = time.perf_counter()
                flight.run(me_exp, master=me_m)
                t_me.append(time.perf_counter() - t0)
            row["cs_s_per_flight"] = statistics.median(t_cs)
            row["me_s_per_flight"] = statistics.median(t_me)
            row["me_over_cs"] = row["me_s_per_flight"] / row["cs_s_per_flight"]
            flight.close_master(cs_m)
            flight.close_master(me_m)
            # 4. open loop: CVODE against the component's RK45
            ol = pr.open_loop(pr.Vehicle(), 0.9, h=h)
            c = open_component("plant", me_fmu)
            m = Master([ConstantSource("command", {"bank_angle": 0.9}), c],
                       [Connection("command", "bank_angle", "plant", "bankCmd")])
            t0 = time.perf_counter()
            r = m.run(Settings(comm_step=h))
            rk_cost = time.perf_counter() - t0
            m.close()
            cv_cost, cv_end, cv_lon = cvode_open_loop(me_fmu, 0.9, h)
            row["open_loop"] = {
                "rk45_s": rk_cost,
                "rk45_error_m": pr.R0 * r.final("plant.posLongitude") - ol.downrange,
                "cvode_bdf_rtol_1e-8_s": cv_cost,
                "cvode_bdf_rtol_1e-8_error_m": pr.R0 * cv_lon - ol.downrange,
                "cvode_end_time_error_s": cv_end - ol.time}
            out[f"h={h:g}"] = row
            print(h, json.dumps(row, indent=1))
    write_results("me", out, args.update_docs)


if __name__ == "__main__":
    main()
    sys.stdout.flush()
    os._exit(0)
