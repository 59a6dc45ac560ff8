"""Benchmark: the nominal run with the native C plant against the Python plant (our master,
Gauss-Seidel, h = 0.1 s, the same DragGuidance), and our master against libcosim on the same
SSP and step (Jacobi, both plants).

Loading is not timed: our master's time is Master.run (fmi2SetupExperiment to the last
doStep); libcosim's is its execution.step() over the same number of steps, measured inside
its child process. Medians of --repeats runs (libcosim: of --repeats child processes).

    python benchmarks/bench_interop.py [--repeats 5] [--json FILE] [--update-docs]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from readme_block import render_interop, update_doc  # noqa: E402
from entry_cosim.entry.system import ensure_fmus  # noqa: E402
from entry_cosim.system.libcosim import run_libcosim  # noqa: E402
from entry_cosim.system.mapping import load_mapping  # noqa: E402
from entry_cosim.system.ssp import read_ssp, write_ssp  # noqa: E402
from entry_cosim.system.description import open_system, settings_for  # noqa: E402
from entry_cosim.entry.system import entry_loop_system  # noqa: E402
from entry_cosim.fmu_src.native.build import ensure_native_plant  # noqa: E402
from results_files import UPDATE_DOCS_HELP, results_path  # noqa: E402

PARAMS = {"controller": {"drag_rate_source": "observer"}}


def time_ours(ssp: Path, scheme: str, repeats: int) -> tuple[float, int, float]:
    system = read_ssp(ssp)
    master = open_system(system)
    try:
        settings = settings_for(system, 0.1, scheme)
        times, res = [], None
        master.run(settings)  # warm-up
        for _ in range(repeats):
            t = time.perf_counter()
            res = master.run(settings)
            times.append(time.perf_counter() - t)
        return statistics.median(times), res.steps, res.final("plant.downrange")
    finally:
        master.close()
        system.cleanup()


def time_libcosim(ssp: Path, steps: int, repeats: int) -> tuple[float, float]:
    times, last = [], None
    for _ in range(repeats):
        r = run_libcosim(ssp, 0.1, steps, ["plant.downrange"])
        times.append(r.wall_time)
        last = r["plant.downrange"][-1]
    return statistics.median(times), last


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--fmu-dir", type=Path, default=ROOT / "build" / "fmu")
    ap.add_argument("--json", type=Path, default=None,
                    help="write the results here (default: see --update-docs)")
    ap.add_argument("--update-docs", action="store_true",
                    help=UPDATE_DOCS_HELP)
    args = ap.parse_args()
    plant, ctrl = ensure_fmus(args.fmu_dir)
    cplant = ensure_native_plant(args.fmu_dir)
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        py_ssp = write_ssp(entry_loop_system(plant, ctrl, parameters=PARAMS), Path(tmp) / "py.ssp")
        c_ssp = write_ssp(entry_loop_system(cplant, ctrl, load_mapping(
            ROOT / "examples" / "EntryPlantC.mapping.toml"), parameters=PARAMS),
            Path(tmp) / "c.ssp")
        for label, ssp in (("python_plant", py_ssp), ("c_plant", c_ssp)):
            for scheme in ("gauss-seidel", "jacobi"):
                wall, steps, dr = time_ours(ssp, scheme, args.repeats)
                out[f"ours_{scheme}_{label}"] = {"wall_s": wall, "steps": steps, "downrange_m": dr}
                print(f"ours {scheme:12s} {label:12s} {wall:.3f} s  {steps} steps  "
                      f"downrange {dr:.3f} m", flush=True)
            steps = out[f"ours_jacobi_{label}"]["steps"]
            wall, dr = time_libcosim(ssp, steps, args.repeats)
            out[f"libcosim_jacobi_{label}"] = {"wall_s": wall, "steps": steps, "downrange_m": dr}
            print(f"libcosim jacobi    {label:12s} {wall:.3f} s  {steps} steps  "
                  f"downrange {dr:.3f} m", flush=True)
    out["ratio_c_over_python_plant_ours_gs"] = (out["ours_gauss-seidel_c_plant"]["wall_s"]
                                                / out["ours_gauss-seidel_python_plant"]["wall_s"])
    for label in ("python_plant", "c_plant"):
        out[f"ratio_ours_over_libcosim_{label}"] = (out[f"ours_jacobi_{label}"]["wall_s"]
                                                    / out[f"libcosim_jacobi_{label}"]["wall_s"])
    for k, v in out.items():
        if k.startswith("ratio"):
            print(f"{k}: {v:.3f}")
    out["repeats"] = args.repeats
    path = args.json or results_path("interop", args.update_docs)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(out, indent=2) + "\n")
    print(f"wrote {path}")
    table = render_interop(out)
    print(table)
    if args.update_docs and not update_doc("bench:interop", table):
        return 1
    sys.stdout.flush()
    os._exit(0)


if __name__ == "__main__":
    main()
