"""Compare guidance modes flown on the same Monte Carlo draws against the draws' floor.

    python benchmarks/mc_modes.py --out docs/figures/mc_modes \
        time=results/mc_time energy=results/mc_energy \
        "time + range update=results/mc_time_ru" \
        "energy + range update=results/mc_energy_ru" [--update-docs]

Each LABEL=FOLDER is a campaign folder written by `entry-cosim mc` (same --runs and --seed,
with the floor columns). Writes OUT/floor_errors.png (each mode's error per run against its
floor), OUT/modes.json, prints the Markdown table of modes vs floor and, with
--update-docs, writes it into docs/results.md between <!-- table:modes --> markers, and the
regression of each campaign's errors (cosim/studies/campaign/analysis.py) between <!-- table:cause -->.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from readme_block import RESULTS, update_doc  # noqa: E402

from entry_cosim.studies.campaign.analysis import explain, read_rows  # noqa: E402
from entry_cosim.studies.campaign.stats import floor_summary  # noqa: E402
from entry_cosim.entry.plots import floor_figure  # noqa: E402

PAPER_STD_KM = 6.7809
PAPER_MAX_KM = 24.3249


def _ok(rows):
    return [r for r in rows if r["status"] == "ok" and r["termination"] == "velocity-trigger"]


def _num(x, fmt=".2f") -> str:
    """x formatted, or n/a where the statistic is undefined (e.g. a ratio to a floor of 0,
    which a small campaign whose draws all reach the target has)."""
    return "n/a" if x is None else format(x, fmt)


def mode_table(modes: dict[str, list[dict]]) -> tuple[str, dict]:
    stats = {}
    lines = ["| mode | downrange std (km) | max \\|·\\| (km) | std / floor std | reachable "
             "draws: std (km) | altitude std (km) | altitude − its floor: mean, std (km) |",
             "|---|---|---|---|---|---|---|"]
    floor_row = None
    for label, rows in modes.items():
        ok = _ok(rows)
        fs = floor_summary(ok)
        dr = np.array([float(r["downrange_error_km"]) for r in ok])
        alt = np.array([float(r["altitude_error_km"]) for r in ok])
        st = {**fs, "downrange_max_abs_km": float(np.abs(dr).max()),
              "downrange_mean_km": float(dr.mean()), "altitude_std_km": float(alt.std(ddof=1)),
              "altitude_mean_km": float(alt.mean()), "runs": len(ok)}
        stats[label] = st
        if floor_row is None:
            floor_row = (f"| **floor** (full lift up/down; {fs['unreachable']} of {fs['count']} "
                         f"draws cannot reach the target) | **{_num(fs['downrange_floor_std_km'])}"
                         f"** | **{_num(fs['downrange_floor_max_abs_km'])}** | 1 | 0 | "
                         f"{_num(fs['altitude_floor_std_km'])} (drag tracker) | 0 |")
        lines.append(f"| {label} | {_num(st['downrange_std_km'])} | "
                     f"{_num(st['downrange_max_abs_km'])} | "
                     f"{_num(st['downrange_std_over_floor_std'])} | "
                     f"{_num(st['reachable_downrange_std_km'])} | {_num(st['altitude_std_km'])} | "
                     f"{_num(st['altitude_minus_floor_mean_km'], '+.2f')}, "
                     f"{_num(st['altitude_minus_floor_std_km'])} |")
    lines.insert(2, floor_row)
    lines.append(f"| paper's Table 3 | {PAPER_STD_KM} | {PAPER_MAX_KM} | | | 0.8584 | |")
    return "\n".join(lines) + "\n", stats


def cause_table(modes: dict[str, list[dict]]) -> tuple[str, dict]:
    out = {}
    lines = ["| mode | error | std (km) | R² of the fit | ln(ρC_D/m): R² alone, partial, coef "
             "| ln(C_L/C_D): R² alone, partial, coef | saturated fraction: R² alone, partial, "
             "coef |", "|---|---|---|---|---|---|---|"]
    for label, rows in modes.items():
        reg = explain(rows)
        out[label] = reg
        for err, fit in reg.items():
            cells = [f"{t['r2_alone']:.2f}, {t['r2_partial']:.2f}, {t['coef']:+.1f}"
                     for t in fit["terms"].values()]
            name = "downrange" if err.startswith("downrange") else "altitude"
            lines.append(f"| {label} | {name} | {fit['std']:.2f} | {fit['r2']:.2f} | "
                         + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n", out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("campaigns", nargs="+", metavar="LABEL=FOLDER")
    p.add_argument("--out", type=Path, default=Path("results/mc_modes"))
    p.add_argument("--update-docs", action="store_true")
    p.add_argument("--figure-modes", type=int, default=None, metavar="N",
                   help="only the first N modes in the figure (default: all)")
    args = p.parse_args(argv)
    modes = {}
    for item in args.campaigns:
        label, sep, folder = item.partition("=")
        if not sep:
            print(f"mc_modes: {item!r}: expected LABEL=FOLDER", file=sys.stderr)
            return 2
        modes[label] = read_rows(Path(folder) / "runs.csv")
    args.out.mkdir(parents=True, exist_ok=True)
    table, stats = mode_table(modes)
    cause, reg = cause_table(modes)
    (args.out / "modes.json").write_text(json.dumps({"modes": stats, "regression": reg},
                                                    indent=2) + "\n")
    shown = list(modes)[:args.figure_modes] if args.figure_modes else list(modes)
    floor_figure({k: modes[k] for k in shown}, args.out / "floor_errors.png")
    print(table)
    print(cause)
    if args.update_docs:
        update_doc("table:modes", table, RESULTS)
        update_doc("table:cause", cause, RESULTS)
    return 0


if __name__ == "__main__":
    code = main()
    sys.stdout.flush()
    os._exit(code)
