"""One flight from Python, as a notebook would do it (docs/api.md, "From Python").

    python examples/python_api.py [--fmu-dir build/fmu] [--fmus native|python]

An experiment is a frozen configuration; `problems` lists everything wrong with one before
anything is built or run; `run` builds the pair when missing (silently: a library call
prints nothing unless asked), flies it and returns the summary and the recorded `Result`,
which is indexed by column name ("time" included), has a length (its rows), an array view
and, with pandas installed, a DataFrame view. The native C pair is the default here: it
builds in seconds where a C compiler is present and flies in about a second.
"""

from __future__ import annotations

import argparse
import os
import sys
from dataclasses import replace
from pathlib import Path

from entry_cosim.entry.checks import problems
from entry_cosim.entry.experiment import EntryExperiment
from entry_cosim.entry.fly import run


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fmu-dir", type=Path, default=Path("build/fmu"),
                    help="where the pair is (built there if missing; default build/fmu)")
    ap.add_argument("--fmus", default="native", choices=("native", "python"),
                    help="the project's pair: native (C, default) or python (pythonfmu)")
    args = ap.parse_args(argv)

    exp = EntryExperiment(fmus=args.fmus, fmu_dir=args.fmu_dir,
                          plant_parameters={"density_factor": 1.1, "cd_factor": 0.9})

    # Everything wrong with an experiment at once, as a list (nothing built or run):
    bad = replace(exp, comm_step=-0.1, plant_parameters={"density_factr": 1.1})
    for problem in problems(bad):
        print("problem:", problem)
    assert problems(exp) == []

    r = run(exp)
    res = r.result  # one row per communication point
    print(f"rows: {len(res)}, ended by {res.ended_by} at t = {res['time'][-1]:.1f} s")
    print("columns:", ", ".join(res.names[:5]), "...")
    print(f"altitude at the trigger: {res['plant.altitude'][-1]:.1f} m")
    print(f"downrange error: {r.summary['downrange_error_km']:.4f} km")
    table = res.array()  # rows x (time + every column), in res.names order
    print(f"array view: {table.shape[0]} x {table.shape[1]}")
    try:
        df = res.to_pandas()
    except ImportError as exc:  # pandas is optional
        print(f"no DataFrame view: {exc}")
    else:
        print(f"DataFrame view: {len(df)} rows, mean speed {df['plant.velocity'].mean():.1f} m/s")
    return 0


if __name__ == "__main__":
    code = main()
    sys.stdout.flush()
    os._exit(code)  # a pythonfmu FMU can abort a process at exit (docs/architecture.md)
