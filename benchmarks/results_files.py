"""Where a benchmark writes what it measured.

The committed benchmarks/results_*.json are the numbers docs/speed.md (and docs/results.md)
are made of, and tests/project check the pages against them: a benchmark writes its committed
file only when asked (--update-docs, which also rewrites its block of the page). Otherwise
it writes a scratch copy under results/benchmarks/ (ignored by git) and says where, so a trial
run on a busy laptop cannot overwrite the measured numbers the docs cite.
"""

from __future__ import annotations

import json
from pathlib import Path

HERE = Path(__file__).resolve().parent
SCRATCH = HERE.parent / "results" / "benchmarks"

UPDATE_DOCS_HELP = ("write the committed benchmarks/results_NAME.json and the page's block "
                    "(default: a scratch copy under results/benchmarks/, the committed numbers "
                    "untouched)")


def results_path(name: str, update_docs: bool) -> Path:
    """benchmarks/results_<name>.json when update_docs, else results/benchmarks/<same>."""
    file = f"results_{name}.json"
    return HERE / file if update_docs else SCRATCH / file


def write_results(name: str, data, update_docs: bool, indent: int = 2) -> Path:
    """Write the results (JSON) where results_path says, and say where in one line."""
    path = results_path(name, update_docs)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=indent) + "\n")
    note = "" if update_docs else " (a scratch copy; --update-docs writes the committed one)"
    print(f"wrote {path}{note}")
    return path


__all__ = ["SCRATCH", "UPDATE_DOCS_HELP", "results_path", "write_results"]
