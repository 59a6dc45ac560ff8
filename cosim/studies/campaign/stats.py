"""A campaign's statistics for summary.json: the paper's Table 3 over the runs that
reached the velocity trigger, the counts, the floor statistics next to the mode's, and the
lateral channel's (crossrange, miss distance, bank reversals).

Computed as a stream of chunks of columns (columns.py), never from every row at once:
summarize_file reads runs.csv CHUNK_ROWS rows at a time, so the client's memory does not grow
with the campaign's runs; summarize_runs, lateral_summary and floor_summary give the same
numbers for rows in memory (one chunk). What each number is and how exact:

- counts, minimum, maximum, smallest |x|, max |x|: exact (the same float as numpy's).
- mean, standard deviation (ddof 1), RMS: numpy's own for one chunk, bit for bit; over
  several chunks combined pairwise (columns.Moments), equal to numpy's over all the values
  to rounding (the summation order differs; ~1e-16 relative measured on a 10^4-run campaign).
- reachable_abs_p99 (the 99th percentile of |crossrange| and |miss| over the draws that can
  reach the target): exact, numpy's linear np.percentile, from the largest 1 % of the values
  kept while streaming (columns.Largest: 8 bytes a value, 0.08 bytes a run).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from .columns import CHUNK_ROWS, Largest, Moments, largest_needed, numbers, read_chunks, rows_in
from .config import CampaignConfig

PAPER_TABLE_3 = {
    "downrange_error_km": {"minimum": 0.0028, "maximum": 24.3249, "mean": 2.3957,
                           "standard_deviation": 6.7809},
    "altitude_error_km": {"minimum": -0.0013, "maximum": 3.9263, "mean": 0.6369,
                          "standard_deviation": 0.8584},
}
NUMBERS = ("downrange_error_km", "altitude_error_km", "crossrange_km", "miss_km",
           "bank_reversals", "floor_km", "altitude_floor_km")
# the columns of runs.csv the summary reads
SUMMARY_COLUMNS = ("status", "termination") + NUMBERS
P = 99.0  # the lateral percentile


def reached_trigger(chunk: dict) -> np.ndarray:
    """The rows of a chunk that Table 3 is over: status ok, ended at the velocity trigger."""
    return np.fromiter((s == "ok" and t == "velocity-trigger"
                        for s, t in zip(chunk["status"], chunk["termination"])),
                       bool, len(chunk["status"]))


def _numbers(chunk: dict) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    return {k: numbers(chunk[k]) for k in NUMBERS if k in chunk}


def _table_3(m: Moments) -> dict:
    if m.count == 0:
        return {"count": 0}
    return {"count": m.count, "minimum": m.minimum, "maximum": m.maximum, "mean": m.mean,
            "standard_deviation": m.std(), "smallest_absolute": m.min_abs}


class _LateralOne:
    """_lateral_stats of one column: over the rows that give it, and its |x| over those
    whose floor is 0 (the draws that can reach the target)."""

    def __init__(self, n_max: int):
        self.all = Moments()
        self.reach = Largest(largest_needed(n_max, P))
        self.reach_count = 0
        self.with_floor = False

    def add(self, x, present, fl, fl_present, mask) -> None:
        have = mask & present
        self.all.add(x[have])
        self.with_floor |= bool(fl_present[have].any())
        reach = x[have & fl_present & (fl == 0.0)]
        self.reach_count += len(reach)
        self.reach.add(np.abs(reach))

    def result(self) -> dict:
        m = self.all
        if m.count == 0:
            return {"count": 0}
        return {"count": m.count, "mean": m.mean, "standard_deviation": m.std(),
                "max_abs": m.max_abs,
                "reachable_count": self.reach_count if self.with_floor else None,
                "reachable_abs_p99": (self.reach.percentile(self.reach_count, P)
                                      if self.reach_count else None)}


class LateralStream:
    """lateral_summary of the rows added (add: the chunk's numbers and which rows count)."""

    def __init__(self, n_max: int):
        self.crossrange, self.miss = _LateralOne(n_max), _LateralOne(n_max)
        self.reversals = Moments()

    def add(self, nums: dict, mask: np.ndarray) -> None:
        blank = (np.full(len(mask), math.nan), np.zeros(len(mask), bool))
        fl, fl_present = nums.get("floor_km", blank)
        for one, key in ((self.crossrange, "crossrange_km"), (self.miss, "miss_km")):
            x, present = nums.get(key, blank)
            one.add(x, present, fl, fl_present, mask)
        rev, present = nums.get("bank_reversals", blank)
        self.reversals.add(rev[mask & present])

    def result(self) -> dict:
        rev = self.reversals
        return {"crossrange_km": self.crossrange.result(), "miss_km": self.miss.result(),
                "bank_reversals": ({"count": rev.count, "maximum": int(rev.maximum),
                                    "mean": rev.mean} if rev.count else {"count": 0})}


class FloorStream:
    """floor_summary of the rows added: the floor statistics (studies/floor.py's
    floor_statistics) and how close the mode comes to them, over the same draws."""

    def __init__(self):
        self.floor, self.floor_sq, self.alt_floor = Moments(), Moments(), Moments()
        self.err, self.reach, self.excess_sq, self.alt_minus = (Moments(), Moments(),
                                                                Moments(), Moments())
        self.unreachable = self.short = self.long = 0

    def add(self, nums: dict, mask: np.ndarray) -> None:
        blank = (np.full(len(mask), math.nan), np.zeros(len(mask), bool))
        fl, fl_present = nums.get("floor_km", blank)
        hf, hf_present = nums.get("altitude_floor_km", blank)
        dr = nums.get("downrange_error_km", blank)[0]
        dh = nums.get("altitude_error_km", blank)[0]
        both = mask & fl_present
        f, err = fl[both], dr[both]
        self.floor.add(f)
        self.floor_sq.add(f * f)
        self.unreachable += int(np.sum(f != 0.0))
        self.short += int(np.sum(f < 0.0))
        self.long += int(np.sum(f > 0.0))
        self.alt_floor.add(hf[mask & hf_present])
        self.err.add(err)
        self.reach.add(err[f == 0.0])
        self.excess_sq.add((err - f) ** 2)
        with_alt = both & hf_present
        self.alt_minus.add(dh[with_alt] - hf[with_alt])

    def result(self) -> dict:
        fl = self.floor
        if fl.count == 0:
            return {"count": 0}
        out = {
            "count": fl.count,
            "downrange_floor_std_km": fl.std(),
            "downrange_floor_rms_km": math.sqrt(self.floor_sq.mean),
            "downrange_floor_max_abs_km": fl.max_abs,
            "unreachable": self.unreachable,
            "unreachable_short": self.short,
            "unreachable_long": self.long,
            "altitude_floor_std_km": self.alt_floor.std(),
            "altitude_floor_max_abs_km": (self.alt_floor.max_abs if self.alt_floor.count
                                          else None),
        }
        err, reach, d = self.err, self.reach, self.alt_minus
        out.update(
            downrange_std_km=err.std(),
            downrange_std_over_floor_std=(err.std() / out["downrange_floor_std_km"]
                                          if err.count > 1
                                          and out["downrange_floor_std_km"] > 0 else None),
            reachable_count=reach.count,
            reachable_downrange_std_km=reach.std() if reach.count > 1 else None,
            reachable_downrange_max_abs_km=reach.max_abs if reach.count else None,
            excess_over_floor_rms_km=math.sqrt(self.excess_sq.mean),
            altitude_minus_floor_std_km=d.std() if d.count > 1 else None,
            altitude_minus_floor_mean_km=d.mean if d.count else None,
        )
        return out


class SummaryStream:
    """summarize_runs of the chunks added (add(chunk): {column: cells}, SUMMARY_COLUMNS);
    n_max: at most how many rows will be added (it sizes the percentile's kept values)."""

    names = SUMMARY_COLUMNS

    def __init__(self, config: CampaignConfig, n_max: int):
        self.config = config
        self.runs = self.ok = self.failed = 0
        self.by_reason: dict[str, int] = {}
        self.downrange, self.altitude = Moments(), Moments()
        self.lateral = LateralStream(n_max)
        self.floor = FloorStream() if config.floor else None

    def add(self, chunk: dict) -> None:
        status = chunk["status"]
        self.runs += len(status)
        self.ok += sum(s == "ok" for s in status)
        self.failed += sum(s == "failed" for s in status)
        for t in chunk["termination"]:
            reason = t or "none"
            self.by_reason[reason] = self.by_reason.get(reason, 0) + 1
        mask = reached_trigger(chunk)
        nums = _numbers(chunk)
        self.downrange.add(nums["downrange_error_km"][0][mask])
        self.altitude.add(nums["altitude_error_km"][0][mask])
        self.lateral.add(nums, mask)
        if self.floor is not None:
            self.floor.add(nums, mask)

    def result(self) -> dict:
        config = self.config
        return {
            "table_3": {"downrange_error_km": _table_3(self.downrange),
                        "altitude_error_km": _table_3(self.altitude)},
            "paper_table_3": {k: dict(v) for k, v in PAPER_TABLE_3.items()},
            "runs": self.runs,
            "runs_requested": config.runs,
            "ok": self.ok,
            "failed": self.failed,
            "terminations": dict(sorted(self.by_reason.items())),
            "statistics_over": "runs with status ok that ended at the velocity trigger",
            "lateral": self.lateral.result(),
            **({"floor": self.floor.result(),
                "mode": mode_label(config.experiment().parameters()["controller"])}
               if self.floor is not None else {}),
            "campaign": config.describe(),
        }


def _chunk_of(rows: Sequence[dict], names: Iterable[str]) -> dict[str, list]:
    return {n: [r.get(n) for r in rows] for n in names}


def scan(path: str | Path, consumers: Sequence, chunk_rows: int = CHUNK_ROWS) -> None:
    """One pass over runs.csv: every consumer's add(chunk), a chunk holding the columns
    each names (consumer.names)."""
    names = list(dict.fromkeys(n for c in consumers for n in c.names))
    for chunk in read_chunks(path, names, chunk_rows):
        for c in consumers:
            c.add(chunk)
        del chunk  # not alive while the next one is read: one chunk in memory at a time


def summarize_file(path: str | Path, config: CampaignConfig, also: Sequence = (),
                   chunk_rows: int = CHUNK_ROWS) -> dict:
    """summary.json's statistics of the runs.csv at path, read in chunks of chunk_rows rows;
    also: other consumers fed in the same pass (the figures' sample)."""
    stream = SummaryStream(config, rows_in(path))
    scan(path, [stream, *also], chunk_rows)
    return stream.result()


def summarize_runs(rows: list[dict], config: CampaignConfig) -> dict:
    """Table 3 (over the runs that reached the velocity trigger) and the counts, of rows in
    memory (dicts of cells or of values)."""
    stream = SummaryStream(config, len(rows))
    if rows:
        stream.add(_chunk_of(rows, SUMMARY_COLUMNS))
    return stream.result()


def lateral_summary(rows: list[dict]) -> dict:
    """The lateral channel over rows (those of Table 3): crossrange_km (from the entry great
    circle, which passes through the target) and miss_km (the great-circle distance to the
    target at the trigger): mean, std (ddof 1), max |x| over the rows that give it, the 99th
    percentile of |x| (numpy's linear interpolation) over those whose floor is 0 (None
    without floor columns); and bank_reversals' max and mean over the runs whose guidance
    gives it (count 0: a guidance without that output)."""
    stream = LateralStream(len(rows))
    if rows:
        stream.add(_numbers(_chunk_of(rows, NUMBERS)), np.ones(len(rows), bool))
    return stream.result()


def mode_label(controller_parameters: dict) -> str:
    """'time', 'energy', 'energy + range update', ... from the guidance parameters."""
    label = str(controller_parameters.get("indexing", "time"))
    return label + (" + range update" if controller_parameters.get("range_update") else "")


def floor_summary(rows: list[dict]) -> dict:
    """The campaign's floor statistics and how close this mode comes to them, over the same
    draws: std of the error against std of the floor, and the std of the errors of the
    draws that can reach the target (floor 0)."""
    stream = FloorStream()
    if rows:
        stream.add(_numbers(_chunk_of(rows, NUMBERS)), np.ones(len(rows), bool))
    return stream.result()


__all__ = ["FloorStream", "LateralStream", "SUMMARY_COLUMNS", "SummaryStream",
           "floor_summary", "lateral_summary", "mode_label", "reached_trigger", "scan",
           "summarize_file", "summarize_runs"]
