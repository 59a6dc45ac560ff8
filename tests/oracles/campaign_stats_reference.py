"""The campaign statistics as they were computed before issue 27, from every row in memory
(cosim/studies/campaign/stats.py and studies/floor.py's floor_statistics at commit e6d53ca,
unchanged but for this docstring): the independent reference the streamed summary of
runs.csv is checked against (tests/studies/test_streamed_summary.py)."""

from __future__ import annotations

from typing import Iterable, Mapping, Sequence

import numpy as np

from entry_cosim.studies.campaign.config import CampaignConfig
from entry_cosim.studies.campaign.stats import mode_label


def floor_statistics(rows: Sequence[Mapping[str, object]]) -> dict:
    """The campaign's floor: std and max |.| of the downrange floor [km], how many draws
    cannot reach the target, and the altitude floor's std / max |.| [km]."""

    fl = np.array([float(r["floor_km"]) for r in rows if r.get("floor_km", "") != ""])
    alt = np.array([float(r["altitude_floor_km"]) for r in rows
                    if r.get("altitude_floor_km", "") != ""])
    if len(fl) == 0:
        return {"count": 0}
    return {
        "count": int(len(fl)),
        "downrange_floor_std_km": float(fl.std(ddof=1)) if len(fl) > 1 else 0.0,
        "downrange_floor_rms_km": float(np.sqrt(np.mean(fl * fl))),
        "downrange_floor_max_abs_km": float(np.abs(fl).max()),
        "unreachable": int(np.sum(fl != 0.0)),
        "unreachable_short": int(np.sum(fl < 0.0)),
        "unreachable_long": int(np.sum(fl > 0.0)),
        "altitude_floor_std_km": float(alt.std(ddof=1)) if len(alt) > 1 else 0.0,
        "altitude_floor_max_abs_km": float(np.abs(alt).max()) if len(alt) else None,
    }


def _stats(values: Iterable[float]) -> dict:
    x = np.array([float(v) for v in values], dtype=float)
    if len(x) == 0:
        return {"count": 0}
    return {
        "count": int(len(x)),
        "minimum": float(x.min()),
        "maximum": float(x.max()),
        "mean": float(x.mean()),
        "standard_deviation": float(x.std(ddof=1)) if len(x) > 1 else 0.0,
        "smallest_absolute": float(np.abs(x).min()),
    }


def summarize_runs(rows: list[dict], config: CampaignConfig) -> dict:
    """Table 3 (over the runs that reached the velocity trigger) and the counts."""
    ok = [r for r in rows if r["status"] == "ok" and r["termination"] == "velocity-trigger"]
    by_reason: dict[str, int] = {}
    for r in rows:
        reason = r["termination"] or "none"
        by_reason[reason] = by_reason.get(reason, 0) + 1
    return {
        "table_3": {
            "downrange_error_km": _stats(r["downrange_error_km"] for r in ok),
            "altitude_error_km": _stats(r["altitude_error_km"] for r in ok),
        },
        "paper_table_3": {
            "downrange_error_km": {"minimum": 0.0028, "maximum": 24.3249, "mean": 2.3957,
                                   "standard_deviation": 6.7809},
            "altitude_error_km": {"minimum": -0.0013, "maximum": 3.9263, "mean": 0.6369,
                                  "standard_deviation": 0.8584},
        },
        "runs": len(rows),
        "runs_requested": config.runs,
        "ok": sum(r["status"] == "ok" for r in rows),
        "failed": sum(r["status"] == "failed" for r in rows),
        "terminations": dict(sorted(by_reason.items())),
        "statistics_over": "runs with status ok that ended at the velocity trigger",
        "lateral": lateral_summary(ok),
        **({"floor": floor_summary(ok),
            "mode": mode_label(config.experiment().parameters()["controller"])}
           if config.floor else {}),
        "campaign": config.describe(),
    }


def _number(value) -> float | None:
    if value is None or value == "":
        return None
    return float(value)


def _lateral_stats(rows: list[dict], key: str) -> dict:
    """mean, std (ddof 1), max |x| over the rows that give key; the 99th percentile of |x|
    (numpy's linear interpolation) over those whose floor is 0 (the draws that can reach the
    target), None without floor columns."""
    have = [(x, _number(r.get("floor_km"))) for r in rows
            if (x := _number(r.get(key))) is not None]
    if not have:
        return {"count": 0}
    x = np.array([v for v, _ in have])
    reach = np.array([v for v, fl in have if fl == 0.0])
    with_floor = any(fl is not None for _, fl in have)
    return {
        "count": int(len(x)),
        "mean": float(x.mean()),
        "standard_deviation": float(x.std(ddof=1)) if len(x) > 1 else 0.0,
        "max_abs": float(np.abs(x).max()),
        "reachable_count": int(len(reach)) if with_floor else None,
        "reachable_abs_p99": (float(np.percentile(np.abs(reach), 99)) if len(reach)
                              else None),
    }


def lateral_summary(rows: list[dict]) -> dict:
    """The lateral channel over rows (those of Table 3): crossrange_km (from the entry great
    circle, which passes through the target) and miss_km (the great-circle distance to the
    target at the trigger) as _lateral_stats, and bank_reversals' max and mean over the runs
    whose guidance gives it (count 0: a guidance without that output)."""
    rev = np.array([v for r in rows if (v := _number(r.get("bank_reversals"))) is not None])
    return {
        "crossrange_km": _lateral_stats(rows, "crossrange_km"),
        "miss_km": _lateral_stats(rows, "miss_km"),
        "bank_reversals": ({"count": int(len(rev)), "maximum": int(rev.max()),
                            "mean": float(rev.mean())} if len(rev) else {"count": 0}),
    }


def floor_summary(rows: list[dict]) -> dict:
    """The campaign's floor statistics and how close this mode comes to them, over the same
    draws: std of the error against std of the floor, and the std of the errors of the
    draws that can reach the target (floor 0)."""
    out = floor_statistics(rows)
    both = [r for r in rows if r.get("floor_km", "") != ""]
    if not both:
        return out
    err = np.array([float(r["downrange_error_km"]) for r in both])
    fl = np.array([float(r["floor_km"]) for r in both])
    reach = err[fl == 0.0]
    with_alt = [r for r in both if r.get("altitude_floor_km", "") != ""]
    alt = np.array([float(r["altitude_error_km"]) for r in with_alt])
    alt_fl = np.array([float(r["altitude_floor_km"]) for r in with_alt])
    out.update(
        downrange_std_km=float(err.std(ddof=1)) if len(err) > 1 else 0.0,
        downrange_std_over_floor_std=(float(err.std(ddof=1) / out["downrange_floor_std_km"])
                                      if len(err) > 1 and out["downrange_floor_std_km"] > 0
                                      else None),
        reachable_count=int(len(reach)),
        reachable_downrange_std_km=float(reach.std(ddof=1)) if len(reach) > 1 else None,
        reachable_downrange_max_abs_km=float(np.abs(reach).max()) if len(reach) else None,
        excess_over_floor_rms_km=float(np.sqrt(np.mean((err - fl) ** 2))),
        altitude_minus_floor_std_km=float((alt - alt_fl).std(ddof=1)) if len(alt) > 1 else None,
        altitude_minus_floor_mean_km=float((alt - alt_fl).mean()) if len(alt) else None,
    )
    return out
