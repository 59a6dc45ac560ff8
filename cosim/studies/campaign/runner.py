"""Monte Carlo campaigns of dispersed guided entries, on Dask (or in this process).

Data flow: CampaignConfig (runs, seed, dispersions, the base EntryExperiment) ->
run i's parameters, drawn from numpy's SeedSequence([seed, i]) (so they depend only on the
seed and i, whatever the engine, the number of workers or the order runs finish in) ->
tasks on a Dask cluster (each worker process extracts and instantiates both FMUs once and
resets them between runs) -> one CSV row per run, appended and flushed as each finishes ->
summary.json (the paper's Table 3 and counts) and figures (Fig. 11 and histograms), both
computed from runs.csv a chunk of rows at a time (stats.py, figures.py): the client keeps no
row, so its memory does not grow with the campaign's runs.
With the floor on (the default), each row also carries the draw's physical floor: its plant
flown alone at full lift up and down (cosim/studies/floor.py), and summary.json the campaign's floor
statistics next to the mode's errors on the same draws.

Failures are data: a run whose FMU reports an error, gives a NaN, or does not end before the
stop time, is a row with status 'failed' and the reason (on one line). A run whose FMU
kills its worker (a crash), runs past run_timeout seconds of wall clock or takes the worker
past its memory limit fails alone, named (`plant FMU F.fmu died with SIGSEGV at t ≈ 100.0
s`, cosim/studies/guard.py); the other runs its worker held are flown again
(cosim/studies/engine.py). An interrupted campaign continues with resume=True: the rows on
disk are kept, a torn last line is dropped, and only the missing runs are flown.

Here: one run (fly) and the campaign (run_campaign). Elsewhere: the dispersions
(dispersions.py), the configuration (config.py), what a process keeps open between
runs (worker_cache.py), the Dask engine (engine.py), resuming (resume.py), the
statistics (stats.py) and the folder (store.py).
"""

from __future__ import annotations

import csv
import hashlib
import json
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from . import store
from ...entry import experiment as ex
from ...entry.checks import check, check_dispersed_names, require_swapped_contracts
from ...entry import fly as flight
from ...entry.system import ensure_fmus
from ...entry.outputs import jsonable
from .config import RESULT_COLUMNS, CampaignConfig, config_from_json, config_to_json
from .figures import FigureSample, campaign_plots
from .resume import ResumePlan, plan_resume
from .stats import mode_label, summarize_file
from .store import CampaignWriteError, prepare_out_folder
from ..engine import ProgressBar, check_scheduler, on_worker, run_tasks
from ...errors import ConfigurationError, CosimulationError, EntryCosimError
from ..guard import DEFAULT_RUN_TIMEOUT_S, DEFAULT_WORKER_MEMORY_GB, InProcessGuard, flying
from ..worker_cache import floor_of, master_for, system_key
from ...entry.plots import CAMPAIGN_FIGURES, remove_stale

# Setting this variable to a run index makes the worker process flying that run die (tests).
FAULT_KILL_RUN = "ENTRY_COSIM_FAULT_KILL_RUN"
# ... and this one makes a campaign flown in this process (workers=0) stop before that run
# and wait, so a test can interrupt it at a known point.
FAULT_HANG_RUN = "ENTRY_COSIM_FAULT_HANG_RUN"


def fly(config: CampaignConfig, i: int, exp_override: ex.EntryExperiment | None = None,
        values: dict | None = None) -> dict:
    """Fly run i and return its CSV row (never raises for a failing flight); values: its
    draw, when the caller has it already."""
    values = config.draw(i) if values is None else values
    row = {"run": i, **values}
    exp = exp_override or config.run_experiment(values)
    system = system_key(exp)  # the master's and the floor flyer's
    try:
        result = flight.run(exp, master=master_for(exp, system), row_only=True)
        s = result.summary
        status, error = ("ok", "") if s["status"] == "ok" else ("failed", "no termination "
                                                                  f"before {exp.stop_time:g} s")
    except CosimulationError as err:
        run_ = getattr(err, "partial_run", None)
        s = run_.summary if run_ is not None else {}
        status, error = "failed", store.one_line(str(err))
    except EntryCosimError as err:
        s, status, error = {}, "failed", store.one_line(str(err))
    for key in RESULT_COLUMNS[:-2]:
        row[key] = s.get(key, "")
    row["status"], row["error"] = status, error
    if config.floor:
        row.update(floor_of(exp, system))
    return row



NATIVE_BATCH = 8  # the fewest runs per Dask task for the native pair
MAX_BATCH = 256  # the most (a task of ~1.5 s on the compiled loop)
TASKS = 24  # a campaign's tasks, as far as the bounds allow


def batch_size(runs: int) -> int:
    """Runs per Dask task for a campaign of `runs` native runs: about TASKS = 24 tasks (a
    Dask task costs ~8 ms of the client's and the scheduler's CPU on this machine, and its
    worker waits for the next one; a compiled-loop run takes ~3 ms, ~5 ms with its floor
    flights), so the per-task cost stays near 5 % of a 1000-run campaign while its last
    tasks still balance over 2 workers (12 each); between NATIVE_BATCH and MAX_BATCH."""
    return min(MAX_BATCH, max(NATIVE_BATCH, runs // TASKS))


def _fly_batch_task(config_json: str, ids: tuple) -> list[dict]:
    """The Dask task of a batch of runs (one run, or several of the native pair): their
    rows, in order. Configs travel as JSON, FMUs by the paths the worker plugin wrote; the
    worker's note says which run it flies (cosim/guard.py)."""
    config = config_from_json(config_json)
    base = on_worker(config.experiment())  # the same for every run of the batch
    rows = []
    for i in ids:
        with flying(i):
            if os.environ.get(FAULT_KILL_RUN) == str(i):  # fault injection for the tests
                os._exit(70)
            values = config.draw(i)
            rows.append(fly(config, i, config.run_experiment(values, base), values))
    return rows



# -- the campaign -----------------------------------------------------------------------------

@dataclass
class CampaignResult:
    """A campaign's folder, its summary and the files written. Its rows are in runs.csv,
    not in memory: iter_rows() reads them one at a time, rows all at once."""

    out_dir: Path
    summary: dict
    files: list[Path]
    wall_time_s: float
    warnings: list[str] = field(default_factory=list)

    def iter_rows(self):
        """runs.csv's rows in file order, one at a time, the cells as values: an integer or
        a number as int or float (floats round-trip: runs.csv has their repr), a blank as
        "", text as str."""
        with open(self.out_dir / "runs.csv", newline="", encoding="utf-8") as fh:
            for row in csv.DictReader(fh):
                row.pop(store.CRC_COLUMN, None)
                yield {k: _value(v) for k, v in row.items()}

    @property
    def rows(self) -> list[dict]:
        """Every row of runs.csv (iter_rows), sorted by run: for a campaign that fits in
        memory (a row is ~3 kB as dicts)."""
        return sorted(self.iter_rows(), key=lambda r: r["run"])


def _value(cell: str):
    if cell == "":
        return cell
    try:
        return int(cell)
    except ValueError:
        pass
    try:
        return float(cell)
    except ValueError:
        return cell


def run_campaign(config: CampaignConfig, out_dir: str | Path, *, workers: int | None = None,
                 scheduler: str | None = None, resume: bool = False, progress: bool = False,
                 plots: bool = True, on_row: Callable[[dict], None] | None = None,
                 client=None, retry_failed: bool = False,
                 warn: Callable[[str], None] | None = None,
                 run_timeout: float | None = DEFAULT_RUN_TIMEOUT_S,
                 worker_memory_gb: float | None = DEFAULT_WORKER_MEMORY_GB) -> CampaignResult:
    """Fly the campaign and write runs.csv, campaign.json, summary.json and figures.

    workers: Dask worker processes of a LocalCluster on this machine (default: the number of
    cores); 0 flies every run in this process, one after the other. scheduler: the address
    of an existing Dask scheduler instead. client: an existing distributed.Client.
    resume: keep the rows already in out_dir/runs.csv and fly only the missing runs;
    retry_failed (with resume): fly the runs recorded as failed again too (their old rows
    are dropped, so every run still appears once). The folder is a small database
    (cosim/studies/campaign/store.py): a resume completes it to the rows of an uninterrupted
    campaign, dropping and flying again the damaged rows (warn(text) says how many; default:
    printed to stderr), or refuses with a ConfigurationError and changes nothing.
    progress: a progress bar on stderr (off by default: a library call is quiet; `mc` turns
    it on unless --no-progress).
    run_timeout: seconds of wall clock a run may take on a worker (default 600: healthy
    flights take seconds) before it is stopped and failed; worker_memory_gb: each worker's
    memory limit on this machine (default 2 GB), past 95 % of which the run is failed. A
    campaign in which no run ends for run_timeout + min(30 s, max(5 s, run_timeout)) raises
    engine.CampaignStalled (rows on disk kept). With workers=0 a run past run_timeout is
    recorded failed and ends the process (exit 1, one line): nothing can stop an FMU in
    this process and go on; the memory bound does not apply.
    """
    problems = config.problems()
    if retry_failed and not resume:
        problems.append("retry_failed (--retry-failed) continues a campaign: it needs --resume")
    if workers is not None and (not isinstance(workers, int) or workers < 0):
        problems.append(f"workers = {workers!r}: must be a whole number >= 0")
    if problems:
        raise ConfigurationError("; ".join(problems))
    base = config.experiment()
    check(base)  # every fixed name and value, before anything runs
    check_dispersed_names(base, [d.variable for d in config.dispersions])
    require_swapped_contracts(base)
    if scheduler and client is None:
        check_scheduler(scheduler)
    out = prepare_out_folder(out_dir)
    lock = store.CampaignLock(out).acquire()  # one writer; refused if another holds it
    try:
        return _run_locked(config, base, out, workers, scheduler, resume, progress, plots,
                           on_row, client, retry_failed, warn,
                           {"run_timeout": run_timeout, "worker_memory_gb": worker_memory_gb})
    finally:
        lock.release()


def _run_locked(config, base, out, workers, scheduler, resume, progress, plots, on_row, client,
                retry_failed, warn, bounds) -> CampaignResult:
    description = config.describe()
    key = store.campaign_key(jsonable(description))
    runs_csv = out / "runs.csv"
    columns = config.columns()
    warnings: list[str] = []
    if resume:
        plan = plan_resume(out, runs_csv, config, key, retry_failed)
        warnings = plan.warnings
        for w in warnings:
            (warn or _warn)(w)
    else:
        if runs_csv.exists() and (runs_csv.is_dir() or runs_csv.stat().st_size > 0):
            raise ConfigurationError(f"{runs_csv} exists: pass --resume to continue that "
                                     "campaign, or choose another --out")
        plan = ResumePlan(0, range(config.runs), [], keep_positions=[])
    todo = plan.todo
    stored = {**jsonable(description), "campaign_key": key}
    try:  # campaign.json first: rows on disk always have their campaign beside them
        store.atomic_write_text(out / "campaign.json", json.dumps(stored, indent=2) + "\n")
        if plan.keep_positions is not None:
            store.rewrite_keeping(runs_csv, columns, key, plan.keep_positions)
    except OSError as exc:
        raise ConfigurationError(f"--out {out}: cannot be written ({exc.strerror})") from None
    if base.own_fmu("plant") or base.own_fmu("controller"):
        ensure_fmus(base.fmu_dir, fmus=base.fmus)

    t_start = time.perf_counter()
    flown = [0]  # rows written now (the rows themselves are not kept: runs.csv has them)
    try:
        # unbuffered: each row reaches the file as it is written, and a write that fails
        # leaves nothing behind in a buffer to fail again at close
        fh = open(runs_csv, "ab", buffering=0)
    except OSError as exc:
        raise ConfigurationError(f"{runs_csv}: cannot be written ({exc.strerror})") from None
    with fh:
        bar = ProgressBar(len(todo), plan.kept, progress)

        def record(row):
            try:
                store.write_all(fh, store.format_row(row, columns, key))
            except OSError as exc:
                raise CampaignWriteError(
                    f"{runs_csv}: cannot be written ({exc.strerror}) after {flown[0]} of "
                    f"the {len(todo)} runs to fly; the rows on disk are kept: fix it and run "
                    "again with --resume to complete the campaign") from None
            flown[0] += 1
            bar.update(row["status"] != "ok")
            if on_row is not None:
                on_row(row)

        try:
            if fh.tell() == 0:
                try:
                    store.write_all(fh, store.header(columns))
                except OSError as exc:
                    raise ConfigurationError(f"{runs_csv}: cannot be written "
                                             f"({exc.strerror})") from None
            if todo:
                if workers == 0 and scheduler is None and client is None:
                    _run_here(config, todo, record, bounds["run_timeout"])
                else:
                    _run_on_dask(config, todo, record, workers, scheduler, client, bounds)
        finally:
            bar.close()
    first = FigureSample(config.seed) if plots else None
    summary = summarize_file(runs_csv, config, also=[first] if first is not None else [])
    summary["wall_time_s"] = time.perf_counter() - t_start
    summary["runs_flown_now"] = flown[0]
    files = [runs_csv, out / "campaign.json", out / "summary.json"]
    try:
        store.atomic_write_text(out / "summary.json",
                                json.dumps(jsonable(summary), indent=2) + "\n")
    except OSError as exc:
        raise CampaignWriteError(f"{out / 'summary.json'}: cannot be written ({exc.strerror}); "
                                 "every run is in runs.csv: --resume writes it") from None
    if first is not None:
        label = mode_label(base.parameters()["controller"]) if config.floor else None
        files += campaign_plots(runs_csv, out, first, label)
    else:  # no figures of this campaign: none of an earlier one's may pass for them
        remove_stale(out, CAMPAIGN_FIGURES, [])
    return CampaignResult(out, summary, files, summary["wall_time_s"], warnings)


def _run_here(config, todo, record, run_timeout) -> None:
    """Every run in this process, one after the other; a run past run_timeout ends the
    campaign (InProcessGuard), recorded failed, with one line saying why."""
    def on_timeout(i, reason):
        record(_failed_row(config, i, reason))
        print(f"entry-cosim mc: run {i}: {reason}; with --workers 0 nothing can stop an FMU "
              "in this process and go on: the campaign ends here (--resume flies the runs "
              "not on disk; --workers 1 or more goes on past such a run)", file=sys.stderr)
        sys.stderr.flush()

    guard = InProcessGuard(run_timeout, on_timeout) if run_timeout else None
    try:
        for i in todo:
            if os.environ.get(FAULT_HANG_RUN) == str(i):  # fault injection
                time.sleep(3600.0)
            if guard is not None:
                guard.begin(i)
            row = fly(config, i)
            if guard is not None:
                guard.end()
            record(row)
    finally:
        if guard is not None:
            guard.close()


def _failed_row(config, i, reason) -> dict:
    return {"run": i, **config.draw(i), **{k: "" for k in RESULT_COLUMNS},
            "status": "failed", "error": store.one_line(reason)}


def _warn(text: str) -> None:

    print(f"warning: {text}", file=sys.stderr)


def _run_on_dask(config, todo, record, workers, scheduler, client, bounds) -> None:
    base = config.experiment()
    payload = config_to_json(config)
    tag = hashlib.sha256(payload.encode()).hexdigest()[:12]

    def failed(i, reason):
        return _failed_row(config, i, reason)

    # A native run takes ~3 ms, less than a task's scheduler round trip: batch_size() runs
    # per task. A batch whose worker dies fails only the run it was flying (engine.run_tasks).
    batch = batch_size(len(todo)) if base.fmus == "native" and base.ssp is None else 1
    run_tasks(_fly_batch_task, lambda runs: (payload, runs), todo, record, failed,
              base.fmu_path("plant"), base.fmu_path("controller"), key=f"entry-run-{tag}",
              batch=batch, workers=workers, scheduler=scheduler, client=client, **bounds)
