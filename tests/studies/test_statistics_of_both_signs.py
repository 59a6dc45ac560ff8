"""The campaign's statistics (studies/campaign/stats.py, studies/floor.py) on the hand-made
rows of tests/entry/test_summary_fields.py and on their mirror image (every signed column
negated: the errors, the floors, the crossrange). A magnitude (std, rms, max |.|, smallest
|.|, the 99th percentile of |.|, counts) must not change, a signed statistic (mean, min,
max) must change sign, and the short and long unreachable draws trade places: a field
computed without its abs(), or with one too many, passes on data whose extremes are of one
sign and fails here."""

from __future__ import annotations

import pytest
from entry_cosim.studies.campaign.config import CampaignConfig
from entry_cosim.studies.campaign.stats import lateral_summary, summarize_runs
from entry_cosim.studies.floor import floor_statistics

from tests.entry.test_summary_fields import _lateral_rows, _rows

SIGNED = ("downrange_error_km", "altitude_error_km", "floor_km", "altitude_floor_km",
          "crossrange_km")


def _mirror(rows):
    out = []
    for r in rows:
        m = dict(r)
        for k in SIGNED:
            if m.get(k, "") != "":
                m[k] = repr(-float(m[k]))
        out.append(m)
    return out


def test_table_3_and_the_floor_of_the_mirrored_campaign():
    cfg = CampaignConfig(runs=7)
    a, b = summarize_runs(_rows(), cfg), summarize_runs(_mirror(_rows()), cfg)
    for key in ("downrange_error_km", "altitude_error_km"):
        ta, tb = a["table_3"][key], b["table_3"][key]
        assert tb["count"] == ta["count"]
        assert tb["minimum"] == -ta["maximum"] and tb["maximum"] == -ta["minimum"]
        assert tb["mean"] == pytest.approx(-ta["mean"], rel=1e-15)
        assert tb["standard_deviation"] == pytest.approx(ta["standard_deviation"], rel=1e-15)
        assert tb["smallest_absolute"] == ta["smallest_absolute"]
    fa, fb = a["floor"], b["floor"]
    assert set(fa) == set(fb)
    for key in fa:
        if key == "unreachable_short":
            assert fb[key] == fa["unreachable_long"]
        elif key == "unreachable_long":
            assert fb[key] == fa["unreachable_short"]
        elif key == "altitude_minus_floor_mean_km":
            assert fb[key] == pytest.approx(-fa[key], rel=1e-15)
        else:  # a magnitude
            assert fb[key] == pytest.approx(fa[key], rel=1e-15), key
    # over every row (not only the trigger runs) there are 1 short and 2 long: swapped
    sa, sb = floor_statistics(_rows()), floor_statistics(_mirror(_rows()))
    assert (sa["unreachable_short"], sa["unreachable_long"]) == (1, 2)
    assert (sb["unreachable_short"], sb["unreachable_long"]) == (2, 1)
    assert sb["downrange_floor_max_abs_km"] == sa["downrange_floor_max_abs_km"] == 4.0
    assert sb["altitude_floor_max_abs_km"] == sa["altitude_floor_max_abs_km"] == 1.0
    # the extremes of |.| are of different signs across the two campaigns
    assert fa["downrange_floor_max_abs_km"] == 4.0 == fb["downrange_floor_max_abs_km"]
    assert fa["reachable_downrange_max_abs_km"] == 2.0 == fb["reachable_downrange_max_abs_km"]


def test_lateral_statistics_of_the_mirrored_campaign():
    a, b = lateral_summary(_lateral_rows()), lateral_summary(_mirror(_lateral_rows()))
    ca, cb = a["crossrange_km"], b["crossrange_km"]
    assert cb["mean"] == pytest.approx(-ca["mean"], abs=1e-15)
    for key in ("count", "standard_deviation", "max_abs", "reachable_count",
                "reachable_abs_p99"):
        assert cb[key] == pytest.approx(ca[key], rel=1e-15), key
    assert b["miss_km"] == a["miss_km"]  # a distance: not signed, not mirrored
    assert cb["reachable_abs_p99"] == pytest.approx(1.99, rel=1e-14)
