"""benchmarks/mc_modes.py's table of guidance modes against the floor, on rows written here
with known statistics (the numbers checked against numpy on the same rows)."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]


def _mc_modes():
    sys.path.insert(0, str(ROOT / "benchmarks"))  # it imports readme_block beside it
    try:
        path = ROOT / "benchmarks" / "mc_modes.py"
        spec = importlib.util.spec_from_file_location("mc_modes", path)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
    finally:
        sys.path.remove(str(ROOT / "benchmarks"))
    return mod


def _rows(errors, floors, altitudes, altitude_floors):
    return [{"status": "ok", "termination": "velocity-trigger", "downrange_error_km": str(e),
             "floor_km": str(f), "altitude_error_km": str(a), "altitude_floor_km": str(af)}
            for e, f, a, af in zip(errors, floors, altitudes, altitude_floors)]


def _cells(table: str, label: str) -> list[str]:
    line = next(x for x in table.splitlines() if x.startswith(f"| {label} |"))
    return [c.strip() for c in line.strip("|").split("|")]


def test_a_mode_against_a_floor_its_ratio_and_reachable_spread():
    err = [0.5, -1.5, 2.0, 0.25, -0.75, 4.0]
    fl = [0.0, -1.0, 1.5, 0.0, 0.0, 3.0]
    alt, alt_fl = [0.1, 0.2, -0.3, 0.0, 0.4, -0.1], [0.0, 0.1, -0.1, 0.05, 0.2, 0.0]
    table, stats = _mc_modes().mode_table({"m": _rows(err, fl, alt, alt_fl)})
    cells = _cells(table, "m")
    e, f = np.array(err), np.array(fl)
    reach = e[f == 0.0]
    assert cells[0:5] == ["m", f"{e.std(ddof=1):.2f}", f"{np.abs(e).max():.2f}",
                          f"{e.std(ddof=1) / f.std(ddof=1):.2f}", f"{reach.std(ddof=1):.2f}"]
    d = np.array(alt) - np.array(alt_fl)
    assert cells[6] == f"{d.mean():+.2f}, {d.std(ddof=1):.2f}"
    assert stats["m"]["unreachable"] == 3


def test_a_small_campaign_whose_draws_all_reach_the_target():
    """Every floor 0 (a 20-run campaign here had none that could not reach): the ratio to
    the floor's std is undefined and reads n/a (it raised a TypeError)."""
    err = [0.5, -1.5, 2.0]
    table, _ = _mc_modes().mode_table({"m": _rows(err, [0.0] * 3, [0.1, 0.2, 0.3], [0.0] * 3)})
    cells = _cells(table, "m")
    assert cells[3] == "n/a"
    assert cells[4] == f"{np.std(err, ddof=1):.2f}"  # every draw reachable: the same spread
    assert "0 of 3 draws cannot reach" in table
