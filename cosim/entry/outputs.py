"""A run's files: trajectory.csv (one row per communication point, units in the header)
and summary.json, and the JSON form of a summary (paths as strings, no NaN)."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np

from .fly import EntryRun


def write_outputs(run_: EntryRun, out_dir: str | Path) -> list[Path]:
    """trajectory.csv (one row per communication point, units in the header) and
    summary.json in out_dir."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    traj = out / "trajectory.csv"
    names = list(run_.result.columns)
    with open(traj, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time [s]"] + [f"{n} [{run_.units.get(n, '')}]" if run_.units.get(n)
                                   else n for n in names])
        cols = [run_.result.time] + [run_.result.columns[n] for n in names]
        if all(c.dtype.kind == "f" for c in cols):
            for row in np.column_stack(cols):
                w.writerow([repr(float(x)) for x in row])
        else:  # Int64/UInt64 columns as written (no double between), String/Binary as text
            for k in range(len(cols[0])):
                w.writerow([repr(float(c[k])) if c.dtype.kind == "f" else str(c[k])
                            for c in cols])
    summ = out / "summary.json"
    summ.write_text(json.dumps(jsonable(run_.summary), indent=2) + "\n")
    return [traj, summ]


def jsonable(obj):
    if isinstance(obj, dict):
        return {k: jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, Path):
        return str(obj)
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj



__all__ = ["jsonable", "write_outputs"]
