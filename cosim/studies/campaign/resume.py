"""Resuming a campaign: which rows on disk are kept, which runs are flown again, and the
refusals (nothing written) when the folder holds another campaign.

runs.csv is read one line at a time (store.iter_rows), never held whole: what a resume keeps
in memory is, per run, the position of its kept line and whether it is ok (Chooser: 5 bytes a
run, 50 MB at 10^7 runs, while the plan is made), and then the runs left to fly.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from . import store
from ...entry.outputs import jsonable
from .config import CampaignConfig
from ...errors import ConfigurationError


class Chooser:
    """One kept row per run, chosen as the rows go by in file order: an ok row wins over a
    failed one, else the first. Per run: the position of the chosen row (-1: none) and
    whether it is ok, in arrays that grow to the largest run seen."""

    def __init__(self, runs: int = 0):
        self.pos = np.full(max(0, runs), -1, dtype=np.int32)
        self.ok = np.zeros(max(0, runs), dtype=bool)
        self.rows = 0  # rows seen
        self.max_run = -1

    def add(self, pos: int, run: int, ok: bool) -> None:
        if pos >= np.iinfo(np.int32).max:
            raise ValueError(f"runs.csv line {pos}: more lines than a resume counts")
        if run >= len(self.pos):
            size = max(run + 1, 2 * len(self.pos))
            self.pos = np.concatenate([self.pos, np.full(size - len(self.pos), -1, np.int32)])
            self.ok = np.concatenate([self.ok, np.zeros(size - len(self.ok), bool)])
        self.rows += 1
        self.max_run = max(self.max_run, run)
        if self.pos[run] < 0 or (ok and not self.ok[run]):
            self.pos[run], self.ok[run] = pos, ok

    def kept(self, retry_failed: bool) -> np.ndarray:
        """Whether each run (0 .. largest seen) keeps a row."""
        return (self.pos >= 0) & (self.ok | (not retry_failed))

    def todo(self, runs: int, retry_failed: bool) -> list[int]:
        """The runs of range(runs) without a kept row, in increasing order."""
        kept = self.kept(retry_failed)[:runs]
        return np.flatnonzero(~kept).tolist() + list(range(len(kept), runs))

    def positions(self, retry_failed: bool) -> np.ndarray:
        """The file positions of the kept rows, in file order."""
        return np.sort(self.pos[self.kept(retry_failed)])


def resume_plan(rows: list[dict], runs: int, retry_failed: bool = False
                ) -> tuple[list[dict], list[int]]:
    """(rows to keep, run indices to fly) when a campaign of `runs` runs resumes with these
    complete rows in memory (as read from runs.csv, store.read_rows): Chooser's choice, in
    the order of the rows; with retry_failed the failed rows are dropped, so those runs are
    flown again. The runs to fly are those of range(runs) without a kept row."""
    chooser = Chooser(runs)
    for pos, r in enumerate(rows):
        chooser.add(pos, int(r["run"]), r["status"] == "ok")
    kept = [rows[p] for p in chooser.positions(retry_failed)]
    return kept, chooser.todo(runs, retry_failed)


@dataclass
class ResumePlan:
    """What a resume does: keeps `kept` rows of runs.csv (rewriting it first with only the
    lines at keep_positions when it holds anything else; None: as it is), flies `todo` (in
    increasing order; a fresh campaign's is a range, nothing per run in memory)."""

    kept: int
    todo: Sequence[int]
    warnings: list[str] = field(default_factory=list)
    keep_positions: np.ndarray | None = None


def _stored_campaign(out: Path) -> dict | None:
    """campaign.json of the folder, or None if there is none; refuses one that is damaged."""
    stored = out / "campaign.json"
    if not stored.exists():
        return None
    try:
        before = json.loads(stored.read_text(encoding="utf-8"))
    except (ValueError, UnicodeDecodeError, OSError) as exc:
        raise ConfigurationError(f"--resume: {stored} cannot be read ({exc}); it says which "
                                 "campaign the folder holds: restore it, or choose another "
                                 "--out") from None
    if not isinstance(before, dict):
        raise ConfigurationError(f"--resume: {stored} is not a campaign description; restore "
                                 "it, or choose another --out")
    return before


def _check_resume(out: Path, description: dict, before: dict | None) -> None:
    """Refuse to resume a folder that holds another campaign, or fewer runs than it has."""
    if before is None:
        return
    now = json.loads(json.dumps(jsonable(description)))
    skip = ("runs", "campaign_key")
    diff = sorted(k for k in (set(before) | set(now)) - set(skip)
                  if before.get(k) != now.get(k))
    if diff:
        raise ConfigurationError(f"--resume: {out} holds a campaign with different "
                                 f"{', '.join(diff)}; use the same settings or another --out")
    stored_runs = before.get("runs")
    if isinstance(stored_runs, int) and description["runs"] < stored_runs:
        raise ConfigurationError(f"--resume --runs {description['runs']}: {out} holds a "
                                 f"campaign of {stored_runs} runs; give --runs {stored_runs} "
                                 "or more (a resume adds runs, it never drops any)")


def plan_resume(out: Path, runs_csv: Path, config: CampaignConfig, key: str,
                retry_failed: bool) -> ResumePlan:
    """The plan of a resume (one pass over runs.csv, a line at a time); refuses (nothing
    written) when the folder is not this campaign's."""
    description = config.describe()
    before = _stored_campaign(out)
    _check_resume(out, description, before)
    found = store.Found()
    chooser = Chooser(config.runs)
    for pos, row, _line in store.iter_rows(runs_csv, config.columns(), key, found):
        chooser.add(pos, int(row["run"]), row["status"] == "ok")
    if before is None and found.complete_lines and not chooser.rows:
        raise ConfigurationError(
            f"--resume: {runs_csv} holds rows but {out / 'campaign.json'} is missing and "
            "none of the rows is of this campaign (another seed, dispersions, --set or "
            "FMUs); use the settings of that campaign, or another --out")
    if chooser.max_run >= config.runs:
        raise ConfigurationError(f"--resume --runs {config.runs}: {runs_csv} holds run "
                                 f"{chooser.max_run}; give --runs {chooser.max_run + 1} or more")
    positions = chooser.positions(retry_failed)
    warnings = []
    if found.damaged:
        warnings.append(f"{runs_csv}: {found.damaged} damaged line(s) dropped (torn, glued, "
                        "edited, or of another campaign: their row_crc32 does not match); "
                        "their runs are flown again")
    # the file is rewritten with only the kept lines when it holds anything else
    rewrite = found.rewrite or len(positions) != chooser.rows
    return ResumePlan(len(positions), chooser.todo(config.runs, retry_failed), warnings,
                      positions if rewrite else None)


__all__ = ["Chooser", "ResumePlan", "plan_resume", "resume_plan"]
