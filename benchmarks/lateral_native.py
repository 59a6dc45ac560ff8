"""The lateral logic and the bank actuator flown by the master on the native pair: the
paper's 1000 draws, today's guidance against the one told its actuator (and told it 50 %
off, both ways), each case one `entry-cosim mc` campaign.

    python benchmarks/lateral_native.py [--runs 1000] [--json benchmarks/results_lateral_native.json]
                                        [--update-docs]

Every case: `entry-cosim mc --runs N --seed 0 --fmus native --set controller.indexing=energy
--set controller.range_update=true` plus the case's settings (CASES); the statistics are
computed here from its runs.csv (the floor's columns included), as lateral_study.stats does
for the prototype. --update-docs writes the tables of docs/lateral.md that come from this
file (benchmarks/readme_block.py --from-results does it from the committed file).
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import readme_block
from results_files import results_path

HERE = Path(__file__).resolve().parent
DEG = math.pi / 180.0
R20, A5 = repr(20.0 * DEG), repr(5.0 * DEG)
PLANT = ["plant.bank_rate_limit=" + R20, "plant.bank_acceleration_limit=" + A5]


def _told(factor: float) -> list[str]:
    return [f"controller.bank_rate_limit={20.0 * DEG * factor!r}",
            f"controller.bank_acceleration_limit={5.0 * DEG * factor!r}"]


CASES = {
    "magnitude only": [],
    "lateral logic, instantaneous bank": ["controller.lateral=true"],
    "today's guidance, 20°/s, 5°/s² actuator": ["controller.lateral=true", *PLANT],
    "told the actuator's limits": ["controller.lateral=true", *PLANT, *_told(1.0)],
    "told 1.5 × the limits": ["controller.lateral=true", *PLANT, *_told(1.5)],
    "told 0.5 × the limits": ["controller.lateral=true", *PLANT, *_told(0.5)],
    "told the limits, observer fed the model's bank": [
        "controller.lateral=true", *PLANT, *_told(1.0), "controller.bank_model_feed=1"],
}
BASE = ["controller.indexing=energy", "controller.range_update=true"]


def case_stats(rows: list[dict]) -> dict:
    ok = [r for r in rows if r["termination"] == "velocity-trigger"]
    f = lambda name, rs=ok: np.array([float(r[name]) for r in rs])  # noqa: E731
    reach = [r for r in ok if r["floor_reachable"] == "1"]
    dr, cr = f("downrange_error_km"), f("crossrange_km")
    floor_std = float(np.std(f("floor_km", rows), ddof=1))
    rev = f("bank_reversals")
    return {
        "runs_ok": len(ok),
        "downrange_std_over_floor": float(np.std(dr, ddof=1)) / floor_std,
        "reachable_downrange_std_km": float(np.std(f("downrange_error_km", reach), ddof=1)),
        "crossrange_mean_km": float(np.mean(cr)),
        "crossrange_std_km": float(np.std(cr, ddof=1)),
        "crossrange_abs_p99_reachable_km": float(np.percentile(
            np.abs(f("crossrange_km", reach)), 99)),
        "miss_p99_reachable_km": float(np.percentile(f("miss_km", reach), 99)),
        "reversals_max": int(rev.max()),
        "reversals_mean": float(rev.mean()),
        "altitude_mean_km": float(np.mean(f("altitude_error_km"))),
        "altitude_std_km": float(np.std(f("altitude_error_km"), ddof=1)),
        "saturated_fraction_mean": float(np.mean(f("saturated_fraction"))),
        "floor_std_km": floor_std,
    }


def fly(settings: list[str], runs: int, out: Path) -> list[dict]:
    cmd = [str(Path(sys.executable).parent / "entry-cosim"), "mc", "--runs", str(runs),
           "--seed", "0", "--fmus", "native", "--out", str(out), "--no-progress", "--no-plot"]
    for s in BASE + settings:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    with open(out / "runs.csv", newline="") as fh:
        return list(csv.DictReader(fh))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--json", type=Path, help="where to write (default: results_files' path)")
    ap.add_argument("--cases", help="comma-separated indices of CASES (default: all)")
    ap.add_argument("--update-docs", action="store_true")
    args = ap.parse_args(argv)
    args.json = args.json or results_path("lateral_native", args.update_docs)
    keep = (set(int(i) for i in args.cases.split(",")) if args.cases else None)
    old = json.loads(args.json.read_text()) if args.json.exists() and keep else {"cases": {}}
    table = old["cases"]
    with tempfile.TemporaryDirectory() as tmp:
        for i, (label, settings) in enumerate(CASES.items()):
            if keep is not None and i not in keep:
                continue
            t0 = time.perf_counter()
            st = case_stats(fly(settings, args.runs, Path(tmp) / str(i)))
            st["settings"] = BASE + settings
            st["seconds"] = time.perf_counter() - t0
            table[label] = st
            print(f"{label}: ÷ floor {st['downrange_std_over_floor']:.3f}, reachable "
                  f"downrange std {st['reachable_downrange_std_km']:.2f} km, crossrange std "
                  f"{st['crossrange_std_km']:.2f} km, p99 "
                  f"{st['crossrange_abs_p99_reachable_km']:.2f} km, reversals "
                  f"{st['reversals_max']} ({st['seconds']:.0f} s)", flush=True)
    args.json.write_text(json.dumps({
        "runs": args.runs, "seed": 0, "fmus": "native",
        "command": "python benchmarks/lateral_native.py --runs "
                   f"{args.runs} --json benchmarks/results_lateral_native.json",
        "cases": {k: table[k] for k in CASES if k in table}}, indent=1) + "\n")
    if args.update_docs:
        readme_block.update_lateral_docs()
    return 0


if __name__ == "__main__":
    sys.exit(main())
