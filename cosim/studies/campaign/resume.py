"""Resuming a campaign: which rows on disk are kept, which runs are flown again, and the
refusals (nothing written) when the folder holds another campaign."""

from __future__ import annotations

import json
from pathlib import Path

from . import store
from ...entry.outputs import jsonable
from .config import CampaignConfig
from ...errors import ConfigurationError


def resume_plan(rows: list[dict], runs: int, retry_failed: bool = False
                ) -> tuple[list[dict], list[int]]:
    """(rows to keep, run indices to fly) when a campaign of `runs` runs resumes with the
    complete rows read from runs.csv (campaign_store.read_rows).

    One row per run is kept, in the order on disk: of several rows of the same run (an
    append that was repeated), an ok row wins over a failed one, else the first. With
    retry_failed the failed rows are dropped, so those runs are flown again. The runs to
    fly are those of range(runs) without a kept row, in increasing order.
    """
    chosen: dict[int, int] = {}  # run -> position in rows
    for pos, r in enumerate(rows):
        i = int(r["run"])
        if i not in chosen or (rows[chosen[i]]["status"] != "ok" and r["status"] == "ok"):
            chosen[i] = pos
    keep = sorted(pos for pos in chosen.values()
                  if not (retry_failed and rows[pos]["status"] != "ok"))
    kept = [rows[pos] for pos in keep]
    have = {int(r["run"]) for r in kept}
    return kept, [i for i in range(runs) if i not in have]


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
                 retry_failed: bool) -> tuple[list[dict], list[int], list[str], list | None]:
    """(rows kept, runs to fly, warnings, the lines to rewrite runs.csv with or None) for a
    resume; refuses (nothing written) when the folder is not this campaign's."""
    description = config.describe()
    before = _stored_campaign(out)
    _check_resume(out, description, before)
    disk = store.read_rows(runs_csv, config.columns(), key)
    if before is None and disk.complete_lines:
        if not disk.rows:
            raise ConfigurationError(
                f"--resume: {runs_csv} holds rows but {out / 'campaign.json'} is missing and "
                "none of the rows is of this campaign (another seed, dispersions, --set or "
                "FMUs); use the settings of that campaign, or another --out")
    beyond = sorted({int(r["run"]) for r in disk.rows if int(r["run"]) >= config.runs})
    if beyond:
        raise ConfigurationError(f"--resume --runs {config.runs}: {runs_csv} holds run "
                                 f"{beyond[-1]}; give --runs {beyond[-1] + 1} or more")
    done, todo = resume_plan(disk.rows, config.runs, retry_failed)
    warnings = []
    if disk.damaged:
        warnings.append(f"{runs_csv}: {disk.damaged} damaged line(s) dropped (torn, glued, "
                        "edited, or of another campaign: their row_crc32 does not match); "
                        "their runs are flown again")
    lines = None  # the file is rewritten with only these, when it holds anything else
    if disk.rewrite or len(done) != len(disk.rows):
        line_of = {id(r): line for r, line in zip(disk.rows, disk.lines)}
        lines = [line_of[id(r)] for r in done]
    return done, todo, warnings, lines


__all__ = ["plan_resume", "resume_plan"]
