"""Every field of the campaign's summary, not only its totals: Table 3's statistics of
both errors, the counts by status and termination, the floor statistics and the mode's
distance to the floor (floor_statistics, floor_summary, summarize_runs), each from
hand-made rows against numbers worked out here by hand (no FMU)."""

from __future__ import annotations

import math

import pytest
from entry_cosim.campaign_config import CampaignConfig
from entry_cosim.campaign_stats import floor_summary, mode_label, summarize_runs
from entry_cosim.floor import floor_statistics

# run: downrange error, altitude error, floor, altitude floor (km); status; termination
ROWS = [
    (0, 1.0, 0.5, 0.0, 0.25, "ok", "velocity-trigger"),
    (1, -3.0, -1.0, -2.0, -0.5, "ok", "velocity-trigger"),
    (2, 2.0, 1.5, 0.0, "", "ok", "velocity-trigger"),
    (3, 6.0, 0.0, 4.0, 1.0, "ok", "velocity-trigger"),
    (4, 9.0, 9.0, "", "", "ok", "stop-time"),
    (5, "", "", "", "", "failed", ""),
    (6, 7.0, 2.0, 1.0, 0.0, "ok", "ground-impact"),
]


def _rows():
    keys = ("run", "downrange_error_km", "altitude_error_km", "floor_km",
            "altitude_floor_km", "status", "termination")
    return [dict(zip(keys, (r[0],) + tuple(str(x) for x in r[1:]))) for r in ROWS]


def _std(x):
    m = sum(x) / len(x)
    return math.sqrt(sum((v - m) ** 2 for v in x) / (len(x) - 1))


def test_counts_by_status_and_termination():
    s = summarize_runs(_rows(), CampaignConfig(runs=9, floor=False))
    assert (s["runs"], s["runs_requested"], s["ok"], s["failed"]) == (7, 9, 6, 1)
    assert s["terminations"] == {"ground-impact": 1, "none": 1, "stop-time": 1,
                                 "velocity-trigger": 4}
    assert list(s["terminations"]) == sorted(s["terminations"])
    assert "floor" not in s and "mode" not in s
    assert s["campaign"]["runs"] == 9


def test_table_3_of_both_errors_over_the_runs_that_reached_the_trigger():
    """Runs 0-3 only (ok and velocity-trigger): downrange 1, -3, 2, 6; altitude 0.5, -1,
    1.5, 0. By hand: means 1.5 and 0.25, std (ddof 1) sqrt(13.667..) and sqrt(1.0833..)."""
    s = summarize_runs(_rows(), CampaignConfig(runs=7, floor=False))
    d, a = s["table_3"]["downrange_error_km"], s["table_3"]["altitude_error_km"]
    assert d == pytest.approx({"count": 4, "minimum": -3.0, "maximum": 6.0, "mean": 1.5,
                               "standard_deviation": math.sqrt(41.0 / 3.0),
                               "smallest_absolute": 1.0}, rel=1e-15)
    assert a == pytest.approx({"count": 4, "minimum": -1.0, "maximum": 1.5, "mean": 0.25,
                               "standard_deviation": math.sqrt(3.25 / 3.0),
                               "smallest_absolute": 0.0}, rel=1e-15)
    one = summarize_runs(_rows()[:1], CampaignConfig(runs=1, floor=False))
    assert one["table_3"]["downrange_error_km"]["standard_deviation"] == 0.0
    none = summarize_runs(_rows()[5:6], CampaignConfig(runs=1, floor=False))
    assert none["table_3"]["downrange_error_km"] == {"count": 0}


def test_floor_statistics_field_by_field():
    """Floors of runs 0-3 and 6: 0, -2, 0, 4, 1; altitude floors 0.25, -0.5, 1, 0."""
    f = floor_statistics(_rows())
    fl = [0.0, -2.0, 0.0, 4.0, 1.0]
    assert f == pytest.approx({
        "count": 5, "downrange_floor_std_km": _std(fl),
        "downrange_floor_rms_km": math.sqrt(21.0 / 5.0), "downrange_floor_max_abs_km": 4.0,
        "unreachable": 3, "unreachable_short": 1, "unreachable_long": 2,
        "altitude_floor_std_km": _std([0.25, -0.5, 1.0, 0.0]),
        "altitude_floor_max_abs_km": 1.0}, rel=1e-15)
    assert floor_statistics([{"floor_km": ""}]) == {"count": 0}


def test_floor_summary_the_mode_against_its_floor():
    """Over the trigger runs 0-3: errors 1, -3, 2, 6 and floors 0, -2, 0, 4; reachable
    (floor 0): runs 0 and 2, errors 1 and 2; with an altitude floor: runs 0, 1, 3, altitude
    minus floor 0.25, -0.5, -1."""
    s = summarize_runs(_rows(), CampaignConfig(runs=7))
    f = s["floor"]
    err, fl = [1.0, -3.0, 2.0, 6.0], [0.0, -2.0, 0.0, 4.0]
    d_alt = [0.25, -0.5, -1.0]
    want = {
        "count": 4, "downrange_floor_std_km": _std(fl),
        "downrange_floor_rms_km": math.sqrt(5.0), "downrange_floor_max_abs_km": 4.0,
        "unreachable": 2, "unreachable_short": 1, "unreachable_long": 1,
        "altitude_floor_std_km": _std([0.25, -0.5, 1.0]), "altitude_floor_max_abs_km": 1.0,
        "downrange_std_km": _std(err),
        "downrange_std_over_floor_std": _std(err) / _std(fl),
        "reachable_count": 2, "reachable_downrange_std_km": _std([1.0, 2.0]),
        "reachable_downrange_max_abs_km": 2.0,
        "excess_over_floor_rms_km": math.sqrt((1.0 + 1.0 + 4.0 + 4.0) / 4.0),
        "altitude_minus_floor_std_km": _std(d_alt),
        "altitude_minus_floor_mean_km": sum(d_alt) / 3.0,
    }
    assert set(f) == set(want)
    assert f == pytest.approx(want, rel=1e-14)
    assert s["mode"] == "time"
    # one reachable draw: no spread to give, its |error| still the maximum
    f1 = floor_summary(_rows()[:2])
    assert f1["reachable_count"] == 1 and f1["reachable_downrange_std_km"] is None
    assert f1["reachable_downrange_max_abs_km"] == 1.0


@pytest.mark.parametrize("params,label", [({}, "time"), ({"indexing": "energy"}, "energy"),
                                          ({"indexing": "energy", "range_update": True},
                                           "energy + range update"),
                                          ({"range_update": False}, "time")])
def test_mode_label(params, label):
    assert mode_label(params) == label
