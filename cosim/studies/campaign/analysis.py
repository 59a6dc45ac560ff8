"""What explains a Monte Carlo campaign's spread: least-squares regression of the end errors
on the dispersions and the saturated fraction.

For an error y (downrange or altitude error of each run) and terms x_j, the fit is
y = c0 + sum_j c_j x_j (numpy lstsq). Reported per term:

  r2_alone   R^2 of y on that term alone (with an intercept): how much of the variance it
             explains by itself;
  r2_partial partial R^2 when it enters last: (SSE_without_j - SSE_all) / SSE_without_j,
             the fraction of what the other terms leave unexplained that this one explains;
  coef       its coefficient in the full fit (units of y per unit of x_j);

and r2 of the full fit. The campaign's terms (runs.csv columns):

  ln_ballistic   ln(density_factor cd_factor / mass_factor): the drag per unit dynamic
                 pressure, rho C_D / m, relative to nominal;
  ln_lift_drag   ln(cl_factor / cd_factor): the lift-to-drag ratio relative to nominal;
  saturated_fraction  share of guidance samples with |u| > 1.

    python -m entry_cosim.studies.campaign.analysis results/mc/runs.csv      # prints the table as JSON

The command reads runs.csv by columns, a chunk of rows at a time (columns.py), keeping only
the columns of the fit as float arrays: 8 bytes a run a column (a least-squares fit needs
every value), not the rows as dicts (~3 kB a run).
"""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from .columns import numbers, read_chunks
from .stats import reached_trigger

ERRORS = ("downrange_error_km", "altitude_error_km")
DISPERSED = ("plant.density_factor", "plant.cd_factor", "plant.mass_factor", "plant.cl_factor")


def _sse(y: np.ndarray, columns: Sequence[np.ndarray]) -> tuple[float, np.ndarray]:
    a = np.column_stack([np.ones_like(y)] + list(columns))
    coef, *_ = np.linalg.lstsq(a, y, rcond=None)
    res = y - a @ coef
    return float(res @ res), coef


def regress(y, terms: Mapping[str, Sequence[float]]) -> dict:
    """Full fit of y on the terms, with each term's r2_alone, r2_partial and coef."""
    y = np.asarray(y, dtype=float)
    x = {k: np.asarray(v, dtype=float) for k, v in terms.items()}
    sst = float(((y - y.mean()) ** 2).sum())
    sse_all, coef = _sse(y, list(x.values()))
    out = {"r2": 1.0 - sse_all / sst if sst > 0 else 1.0, "intercept": float(coef[0]),
           "count": int(len(y)), "std": float(y.std(ddof=1)) if len(y) > 1 else 0.0,
           "terms": {}}
    for j, name in enumerate(x):
        sse_alone, _ = _sse(y, [x[name]])
        sse_without, _ = _sse(y, [v for k, v in x.items() if k != name])
        out["terms"][name] = {
            "coef": float(coef[j + 1]),
            "r2_alone": 1.0 - sse_alone / sst if sst > 0 else 0.0,
            "r2_partial": (sse_without - sse_all) / sse_without if sse_without > 0 else 0.0,
        }
    return out


def campaign_terms(rows: Sequence[Mapping[str, object]]) -> dict[str, np.ndarray]:
    """The regression terms of a campaign's rows (Table 2 dispersion columns)."""
    names = DISPERSED + (("saturated_fraction",) if rows and "saturated_fraction" in rows[0]
                         else ())
    return _terms({n: np.array([float(r[n]) for r in rows]) for n in names})


def _terms(col: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    terms = {
        "ln_ballistic": np.log(col["plant.density_factor"] * col["plant.cd_factor"]
                               / col["plant.mass_factor"]),
        "ln_lift_drag": np.log(col["plant.cl_factor"] / col["plant.cd_factor"]),
    }
    if "saturated_fraction" in col:
        terms["saturated_fraction"] = col["saturated_fraction"]
    return terms


def explain(rows: Sequence[Mapping[str, object]]) -> dict:
    """The regression of each end error on campaign_terms, over the runs that ended ok at
    the velocity trigger."""
    ok = [r for r in rows if r.get("status") == "ok" and r.get("termination") == "velocity-trigger"]
    terms = campaign_terms(ok)
    return {err: regress([float(r[err]) for r in ok], terms) for err in ERRORS}


def read_columns(path: str | Path) -> dict[str, np.ndarray]:
    """The columns explain_file fits (the errors, the dispersions, saturated_fraction when
    the file has it) of the runs that ended ok at the trigger, read a chunk at a time.
    KeyError names a column the file does not have."""
    with open(path, newline="") as fh:
        head = next(csv.reader(fh), [])
    for name in ERRORS + DISPERSED:
        if name not in head:
            raise KeyError(name)
    names = ERRORS + DISPERSED + (("saturated_fraction",) if "saturated_fraction" in head
                                  else ())
    parts: dict[str, list] = {n: [] for n in names}
    for chunk in read_chunks(path, ("status", "termination") + names):
        mask = reached_trigger(chunk)
        for n in names:
            parts[n].append(numbers(chunk[n])[0][mask])
    return {n: np.concatenate(v) if v else np.empty(0) for n, v in parts.items()}


def explain_file(path: str | Path) -> dict:
    """explain of the runs.csv at path, read by columns."""
    col = read_columns(path)
    terms = _terms(col)
    return {err: regress(col[err], terms) for err in ERRORS}


def read_rows(path: str | Path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) != 1:
        print("usage: python -m entry_cosim.studies.campaign.analysis RUNS.csv", file=sys.stderr)
        return 2
    try:
        print(json.dumps(explain_file(argv[0]), indent=2))
    except (OSError, KeyError, ValueError) as exc:
        print(f"entry_cosim.studies.campaign.analysis: error: {argv[0]}: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())


__all__ = ["campaign_terms", "explain", "explain_file", "read_columns", "regress"]
