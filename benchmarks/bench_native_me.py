"""Benchmark: Model Exchange plants on the compiled loop (cosim/master/me_integrator.c:
scipy's RK45 written again in C, events and event iteration as the Python ME path) against
the same pair in co-simulation and against the Python ME path, in one run. The dispersed
case (density x1.1, C_D x0.9, observer, the C guidance DragGuidanceC of the same FMI
version), h = 0.1 s and 1 s, FMI 2.0 and 3.0:

1. accuracy: each flight's downrange and time at the trigger against
   tests/oracles/paper_reference.py's closed loop (the paper's equations written again,
   DOP853 at rtol 1e-12); the compiled ME rows against the Python ME path's rows (the same
   steps: the largest deviation over the columns, relative to each column's magnitude);
2. cost per flight, warm masters (opened once, reset between flights), every flight kind
   timed alternately (`--repeats`, the Python ME path's `--slow-repeats` of them): the
   fastest CPU time of each (process_time: the flight runs in this one thread, and 2 cores
   shared by other work make wall times swing 3x within a minute), the wall times kept in
   the results too: EntryPlantC in co-simulation and as ME on the
   compiled loop, ME on the Python loop (the reference and the fallback), ME with DOP853
   (which only the Python loop integrates), co-simulation on the Python loop; the supplier
   ME plants (SupplierMEPlant, SupplierMEPlant3: time events every 2.5 s, terminate at the
   trigger) with DragGuidanceC on the compiled loop; FMI 3.0: the CasADi-exported plant
   (tests/fixtures/casadi_plant.py: CasADi's own export, ME only, its end a stop flag set
   at an event) through the draft mapping `check --suggest-mapping` writes, compiled loop
   and Python loop (when casadi is installed: the test extra has it);
3. a `--runs`-run campaign (Table 2, seed 0, the floor flights on: 3 flights a run), in
   this process (workers=0), the plant as ME against the plant in co-simulation, after a
   5-run warm-up of each, alternated twice, the lesser CPU time of two each (wall kept).

Targets (issue 27): EntryPlantC as ME <= 2x the pair in CS, both compiled, h = 0.1 and 1 s;
the supplier ME plants and the CasADi plant <= 3x the native pair; the ME campaign <= 3x
the CS campaign.

    python benchmarks/bench_native_me.py [--repeats 5] [--runs 1000] [--update-docs]

writes results/benchmarks/results_native_me.json (a scratch copy); --update-docs writes
benchmarks/results_native_me.json and its tables into
docs/speed.md, docs/native.md and docs/own-fmu.md (benchmarks/readme_block.py).
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))
sys.path.insert(0, str(ROOT / "examples" / "suppliers"))

from readme_block import NATIVE_ME_BLOCKS, render, update_doc  # noqa: E402

from build_suppliers import build_me_plant, build_me_plant3  # noqa: E402
from entry_cosim.entry import experiment as ex  # noqa: E402
from entry_cosim.entry import fly as flight  # noqa: E402
from entry_cosim.fmu_src.native.build import build_native  # noqa: E402
from entry_cosim.fmu_src.native.models import GUIDANCE, PLANT  # noqa: E402
from entry_cosim.master import compiled  # noqa: E402
from entry_cosim.studies.campaign import runner as mc  # noqa: E402
from entry_cosim.studies.campaign.config import CampaignConfig  # noqa: E402
from entry_cosim.studies.campaign.dispersions import TABLE_2  # noqa: E402
from entry_cosim.system.suggest import write_suggestion  # noqa: E402

from tests.oracles import paper_reference as pr  # noqa: E402
from results_files import UPDATE_DOCS_HELP, write_results  # noqa: E402

DISPERSED = {"density_factor": 1.1, "cd_factor": 0.9}
ME_MAP = ROOT / "examples" / "SupplierMEPlant.mapping.toml"


def _deviation(a, b) -> float:
    """The largest |a - b| over the columns of two results, relative to each column's
    largest magnitude (nan when their times differ)."""
    if a.time.tobytes() != b.time.tobytes():
        return float("nan")
    worst = 0.0
    for k, col in b.columns.items():
        scale = float(np.max(np.abs(col))) if len(col) else 0.0
        if scale > 0:
            worst = max(worst, float(np.max(np.abs(a.columns[k] - col))) / scale)
    return worst


SLOW = ("me_python_loop", "me_dop853", "supplier_me_python_loop",
        "casadi_me_python_loop")  # the Python ME path


def casadi_plant(d: Path):
    """(the CasADi-exported plant, its draft mapping as it comes), or None without casadi."""
    try:
        from tests.fixtures.casadi_plant import build_casadi_plant  # optional: casadi
    except ImportError:
        return None
    fmu = build_casadi_plant(d)
    return fmu, write_suggestion(fmu, "plant", d / "casadi.toml")[0]


def flights(version, d, h, repeats, slow_repeats):
    """One (FMI version, h): every flight kind's accuracy and median cost."""
    plant, guidance = build_native(PLANT, d, version), build_native(GUIDANCE, d, version)
    supplier = (build_me_plant if version == "2.0" else build_me_plant3)(d / "supplier")
    ref = pr.closed_loop(pr.Vehicle(**DISPERSED), h=h)
    kinds = (  # label, plant, interface, loop, method, mapping
        ("cs", plant, "co-simulation", "auto", "RK45", None),
        ("me", plant, "model-exchange", "auto", "RK45", None),
        ("me_python_loop", plant, "model-exchange", "python", "RK45", None),
        ("me_dop853", plant, "model-exchange", "auto", "DOP853", None),
        ("cs_python_loop", plant, "co-simulation", "python", "RK45", None),
        ("supplier_me", supplier, "auto", "auto", "RK45", ME_MAP),
        ("supplier_me_python_loop", supplier, "auto", "python", "RK45", ME_MAP))
    casadi = casadi_plant(d / "casadi") if version == "3.0" else None
    if casadi is not None:
        kinds += (("casadi_me", casadi[0], "auto", "auto", "RK45", casadi[1]),
                  ("casadi_me_python_loop", casadi[0], "auto", "python", "RK45", casadi[1]))
    row, masters, results = {}, {}, {}
    for label, fmu, interface, loop, method, mapping in kinds:
        exp = ex.EntryExperiment(plant_fmu=fmu, controller_fmu=guidance, fmus="native",
                                 comm_step=h, plant_parameters=DISPERSED,
                                 plant_interface=interface, me_method=method,
                                 plant_mapping=mapping)
        m = flight.open_master(exp)
        m.loop = loop
        masters[label] = (exp, m)
        f = flight.run(exp, master=m)
        results[label] = f.result
        s = f.summary
        row[f"{label}_downrange_error_m"] = s["final_downrange_km"] * 1e3 - ref.downrange
        row[f"{label}_time_error_s"] = s["final_time_s"] - ref.time
        row[f"{label}_final_velocity_mps"] = s["final_velocity_mps"]
        prep = compiled.prepared(m)
        row[f"{label}_compiled"] = bool(prep) and (bool(prep.me) or "me" not in label)
        part = m.components[0].interface
        if part.model_exchange:
            row[f"{label}_integration"] = dict(part.statistics)
    pairs = [("me", "me_python_loop"), ("supplier_me", "supplier_me_python_loop")]
    if casadi is not None:
        pairs.append(("casadi_me", "casadi_me_python_loop"))
    for a, b in pairs:
        row[f"{a}_vs_python_max_relative"] = _deviation(results[a], results[b])
        row[f"{a}_vs_python_downrange_m"] = (row[f"{a}_downrange_error_m"]
                                             - row[f"{b}_downrange_error_m"])
        row[f"{a}_same_steps_as_python"] = (row[f"{a}_integration"]
                                            == row[f"{b}_integration"])
    cpu, wall = {label: [] for label in masters}, {label: [] for label in masters}
    for k in range(repeats):
        for label, (exp, m) in masters.items():
            if label in SLOW and k >= slow_repeats:
                continue
            t0, c0 = time.perf_counter(), time.process_time()
            flight.run(exp, master=m)
            cpu[label].append(time.process_time() - c0)
            wall[label].append(time.perf_counter() - t0)
    for label in masters:  # the fastest: the machine's load only ever adds
        row[f"{label}_s_per_flight"] = min(cpu[label])
        row[f"{label}_wall_s"] = min(wall[label])
        row[f"{label}_wall_median_s"] = statistics.median(wall[label])
    cs = row["cs_s_per_flight"]
    row["me_over_cs"] = row["me_s_per_flight"] / cs
    row["supplier_me_over_cs"] = row["supplier_me_s_per_flight"] / cs
    if casadi is not None:
        row["casadi_me_over_cs"] = row["casadi_me_s_per_flight"] / cs
    row["me_python_loop_over_me"] = row["me_python_loop_s_per_flight"] / row["me_s_per_flight"]
    for _exp, m in masters.values():
        flight.close_master(m)
    return row


def campaign(fmu_dir, runs, interface):
    """(CPU seconds, rows ok, rows, wall seconds) of a `runs`-run campaign with the floor, in
    this process."""
    with tempfile.TemporaryDirectory() as tmp:
        cfg = CampaignConfig(runs=runs, seed=0, dispersions=TABLE_2,
                             base=ex.EntryExperiment(fmu_dir=fmu_dir, fmus="native",
                                                     plant_interface=interface))
        t0, c0 = time.perf_counter(), time.process_time()
        res = mc.run_campaign(cfg, tmp, workers=0, progress=False, plots=False)
        cpu, wall = time.process_time() - c0, time.perf_counter() - t0
        ok = sum(1 for r in res.rows if r["status"] == "ok")
        return cpu, ok, len(res.rows), wall


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=15)
    ap.add_argument("--slow-repeats", type=int, default=3,
                    help="flights of the Python ME path (the slow ones) among the repeats")
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--update-docs", action="store_true", help=UPDATE_DOCS_HELP)
    args = ap.parse_args()
    out = {"machine": f"{platform.machine()}, {os.cpu_count()} cores, Python "
                      f"{platform.python_version()}", "repeats": args.repeats,
           "slow_repeats": args.slow_repeats,
           "load_average": [round(os.getloadavg()[0], 1)]}
    with tempfile.TemporaryDirectory() as tmp:
        for version in ("2.0", "3.0"):
            for h in (0.1, 1.0):
                row = flights(version, Path(tmp) / version, h, args.repeats,
                              args.slow_repeats)
                out[f"FMI {version}, h={h:g}"] = row
                print(version, h, {k: v for k, v in row.items() if "s_per" in k
                                   or "over" in k}, flush=True)
        if args.runs > 0:
            d = Path(tmp) / "2.0"  # EntryPlantC.fmu and DragGuidanceC.fmu, FMI 2.0
            kinds = (("cs", "co-simulation"), ("me", "model-exchange"))
            for _label, interface in kinds:  # warm: imports, the FMUs' first opening
                campaign(d, 5, interface)
            cpus = {label: math.inf for label, _ in kinds}
            walls = dict(cpus)
            for _ in range(2):  # alternated, the faster of two each
                for label, interface in kinds:
                    cpu, ok, n, wall = campaign(d, args.runs, interface)
                    cpus[label], walls[label] = min(cpus[label], cpu), min(walls[label], wall)
                    out[f"campaign_{label}_runs_ok"] = ok
                    print(f"campaign {label}: CPU {cpu:.1f} s, wall {wall:.1f} s, {ok}/{n} ok",
                          flush=True)
            out["campaign_runs"] = args.runs
            out["campaign_s"] = cpus
            out["campaign_wall_s"] = walls
            out["campaign_me_over_cs"] = cpus["me"] / cpus["cs"]
    out["load_average"].append(round(os.getloadavg()[0], 1))
    write_results("native_me", out, args.update_docs)  # committed only with --update-docs
    if args.update_docs:
        for mark, (_name, _fn, page) in NATIVE_ME_BLOCKS.items():
            update_doc(mark, render(mark), page)


if __name__ == "__main__":
    main()
    sys.stdout.flush()
    os._exit(0)
