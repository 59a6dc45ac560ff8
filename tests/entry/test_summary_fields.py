"""Every field of the campaign's summary, not only its totals: Table 3's statistics of
both errors, the counts by status and termination, the floor statistics and the mode's
distance to the floor (floor_statistics, floor_summary, summarize_runs), each from
hand-made rows against numbers worked out here by hand (no FMU)."""

from __future__ import annotations

import math

import pytest
from entry_cosim.studies.campaign.config import CampaignConfig
from entry_cosim.studies.campaign.stats import (floor_summary, lateral_summary, mode_label,
                                        summarize_runs)
from entry_cosim.entry.summary import TARGET_DOWNRANGE, miss_distance
from entry_cosim.studies.floor import floor_statistics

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


# -- the lateral channel ----------------------------------------------------------------------

# run: crossrange, miss (km), bank reversals, floor (km)
LATERAL = [(0, 1.0, 2.0, 3, 0.0), (1, -3.0, 4.0, 5, -2.0), (2, 2.0, 2.5, "", 0.0),
           (3, "", "", 1, 0.0)]


def _lateral_rows(floor=True):
    keys = ("run", "crossrange_km", "miss_km", "bank_reversals", "floor_km")
    rows = [dict(zip(keys, (r[0],) + tuple(str(x) for x in r[1:]))) for r in LATERAL]
    for r in rows:
        r.update(status="ok", termination="velocity-trigger")
        if not floor:
            del r["floor_km"]
    return rows


def test_lateral_statistics_field_by_field():
    """Crossrange of runs 0-2: 1, -3, 2 (mean 0, std sqrt(14/2)); reachable (floor 0): runs
    0 and 2, |x| = 1, 2, whose 99th percentile (linear) is 1 + 0.99 = 1.99. Miss 2, 4, 2.5:
    std sqrt(13/12), reachable 2, 2.5 -> 2.495. Reversals of runs 0, 1, 3: 3, 5, 1."""
    s = lateral_summary(_lateral_rows())
    assert s["crossrange_km"] == pytest.approx({
        "count": 3, "mean": 0.0, "standard_deviation": math.sqrt(7.0), "max_abs": 3.0,
        "reachable_count": 2, "reachable_abs_p99": 1.99}, rel=1e-14, abs=1e-15)
    assert s["miss_km"] == pytest.approx({
        "count": 3, "mean": 8.5 / 3, "standard_deviation": math.sqrt(13.0 / 12.0),
        "max_abs": 4.0, "reachable_count": 2, "reachable_abs_p99": 2.495}, rel=1e-14)
    assert s["bank_reversals"] == {"count": 3, "maximum": 5, "mean": 3.0}
    # no floor columns: no reachable set; a guidance without bank_reversals: count 0
    rows = _lateral_rows(floor=False)
    for r in rows:
        r["bank_reversals"] = ""
    s = lateral_summary(rows)
    assert s["crossrange_km"]["reachable_count"] is None
    assert s["crossrange_km"]["reachable_abs_p99"] is None
    assert s["bank_reversals"] == {"count": 0}
    assert lateral_summary([])["miss_km"] == {"count": 0}


def test_summary_json_has_the_lateral_statistics_of_the_trigger_runs_only():
    rows = _lateral_rows()
    rows.append({"run": "4", "crossrange_km": "90.0", "miss_km": "95.0", "bank_reversals": "9",
                 "floor_km": "0.0", "status": "ok", "termination": "ground-impact"})
    for r in rows:
        r.update(downrange_error_km="0.0", altitude_error_km="0.0")
    s = summarize_runs(rows, CampaignConfig(runs=5, floor=False))
    assert s["lateral"] == lateral_summary(rows[:4])
    assert s["lateral"]["crossrange_km"]["max_abs"] == 3.0


def test_miss_distance_is_the_great_circle_arc_to_the_target():
    """In the entry frame the target is at (target_downrange, 0): along the great circle the
    miss is the downrange difference, at the target's downrange it is the crossrange, and in
    general the spherical Pythagoras cos(m/R) = cos(dx/R) cos(c/R) holds (a right spherical
    triangle: the crossrange arc meets the great circle at a right angle)."""
    r0 = 3397.0e3
    t = TARGET_DOWNRANGE
    assert miss_distance(t + 1234.5, 0.0, r0) == pytest.approx(1234.5, rel=1e-12)
    assert miss_distance(t - 50.0e3, 0.0, r0) == pytest.approx(50.0e3, rel=1e-12)
    assert miss_distance(t, -4321.0, r0) == pytest.approx(4321.0, rel=1e-12)
    for dx, c in ((300.0e3, 200.0e3), (-40.0e3, 75.0e3), (1.0e6, -1.5e6)):
        m = miss_distance(t + dx, c, r0)
        assert math.cos(m / r0) == pytest.approx(math.cos(dx / r0) * math.cos(c / r0),
                                                 rel=1e-13)
    # small misses keep their digits (haversine; the law of cosines would lose them): a
    # 0.3-0.4-0.5 m triangle 723 km from the entry point, measured 2e-12 relative
    assert miss_distance(t + 0.3, 0.4, r0) == pytest.approx(0.5, rel=1e-10)
    assert miss_distance(t + math.pi * r0, 0.0, r0) == pytest.approx(math.pi * r0, rel=1e-12)
    assert miss_distance(t, 0.0, r0) == 0.0
