"""Monte Carlo campaigns of dispersed guided entries, on Dask (or in this process).

Data flow: CampaignConfig (runs, seed, dispersions, the base EntryExperiment) ->
run i's parameters, drawn from numpy's SeedSequence([seed, i]) (so they depend only on the
seed and i, whatever the engine, the number of workers or the order runs finish in) ->
tasks on a Dask cluster (each worker process extracts and instantiates both FMUs once and
resets them between runs) -> one CSV row per run, appended and flushed as each finishes ->
summary.json (the paper's Table 3 and counts) and figures (Fig. 11 and histograms).
With the floor on (the default), each row also carries the draw's physical floor: its plant
flown alone at full lift up and down (cosim/floor.py), and summary.json the campaign's floor
statistics next to the mode's errors on the same draws.

Failures are data: a run whose FMU reports an error, or that does not end before the stop
time, is a row with status 'failed' and the reason. A worker process that dies loses only
the run it was flying; Dask reschedules it once, and if it kills a worker again it is
recorded as failed. An interrupted campaign continues with resume=True: the rows on disk
are kept, a torn last line is dropped, and only the missing runs are flown.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import time
import tomllib
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Callable, Iterable

import numpy as np

from . import campaign_store as store
from .campaign_store import prepare_out_folder
from . import experiment as ex
from .errors import ConfigurationError, CosimulationError, EntryCosimError
from .floor import FLOOR_COLUMNS, SystemFloorFlyer, floor_row, floor_statistics

DEFAULT_SCALE_HEIGHT = 9354.5  # [m] the guidance's h_s unless set (interface start value)

PAPER_MC_GAINS = {"eps0": 20.0, "a": 20.0, "b": 5.0, "l1": 2.0, "l2": 1.0, "eps": 0.45}
DISTRIBUTIONS = ("uniform", "normal")
# Setting this variable to a run index makes the worker process flying that run die (tests).
FAULT_KILL_RUN = "ENTRY_COSIM_FAULT_KILL_RUN"
# ... and this one makes a campaign flown in this process (workers=0) stop before that run
# and wait, so a test can interrupt it at a known point.
FAULT_HANG_RUN = "ENTRY_COSIM_FAULT_HANG_RUN"
RESULT_COLUMNS = ("downrange_error_km", "altitude_error_km", "crossrange_km", "final_time_s",
                  "final_velocity_mps", "drag_error_rms", "saturated_fraction", "termination",
                  "status", "error")


@dataclass(frozen=True)
class Dispersion:
    """One dispersed FMU parameter, `component.variable`.

    uniform: low <= x <= high. normal: mean, std, truncated to [low, high] when given.
    """

    variable: str
    distribution: str = "uniform"
    low: float | None = None
    high: float | None = None
    mean: float | None = None
    std: float | None = None

    @property
    def component(self) -> str:
        return self.variable.partition(".")[0]

    @property
    def name(self) -> str:
        return self.variable.partition(".")[2]

    def problems(self) -> list[str]:
        label = f"dispersion {self.variable!r}"
        if not isinstance(self.variable, str):
            return [f"{label}: variable must be a name in quotes, COMPONENT.VARIABLE"]
        if not isinstance(self.distribution, str):
            return [f"{label}: distribution = {self.distribution!r} must be one of "
                    + ", ".join(DISTRIBUTIONS) + " (in quotes)"]
        comp, dot, name = self.variable.partition(".")
        out = []
        if not dot or comp not in ex.COMPONENTS or not name:
            out.append(f"{label}: must be COMPONENT.VARIABLE with COMPONENT one of "
                       + ", ".join(ex.COMPONENTS))
        if self.distribution not in DISTRIBUTIONS:
            return out + [f"{label}: distribution {self.distribution!r} must be one of "
                          + ", ".join(DISTRIBUTIONS)]
        nums = {k: getattr(self, k) for k in ("low", "high", "mean", "std")}
        for k, v in nums.items():
            if isinstance(v, bool):
                out.append(f"{label}: {k} = {str(v).lower()} is true/false, not a number")
            elif v is not None and not (isinstance(v, (int, float)) and math.isfinite(v)):
                out.append(f"{label}: {k} = {v!r} must be a finite number")
        if out:
            return out
        if self.distribution == "uniform":
            if self.low is None or self.high is None or not self.low <= self.high:
                out.append(f"{label}: uniform needs low <= high (got low={self.low}, "
                           f"high={self.high})")
        else:
            if self.mean is None or self.std is None or self.std < 0:
                out.append(f"{label}: normal needs mean and std >= 0")
            lo = -math.inf if self.low is None else self.low
            hi = math.inf if self.high is None else self.high
            if self.mean is not None and not lo <= self.mean <= hi:
                out.append(f"{label}: mean {self.mean} lies outside its bounds [{lo}, {hi}]")
        return out

    def sample(self, rng: np.random.Generator) -> float:
        if self.distribution == "uniform":
            return float(rng.uniform(self.low, self.high))
        if self.std == 0:
            return float(self.mean)
        lo = -math.inf if self.low is None else self.low
        hi = math.inf if self.high is None else self.high
        for _ in range(10_000):  # rejection: exact for any bounds that keep some mass
            x = float(rng.normal(self.mean, self.std))
            if lo <= x <= hi:
                return x
        raise ConfigurationError(f"dispersion {self.variable!r}: its bounds [{lo}, {hi}] keep "
                                 "almost none of the normal distribution")


# The paper's Table 2: uniform, mass +-5 %, density +-20 %, C_L +-30 %, C_D +-30 %.
TABLE_2 = (
    Dispersion("plant.mass_factor", "uniform", 0.95, 1.05),
    Dispersion("plant.density_factor", "uniform", 0.80, 1.20),
    Dispersion("plant.cl_factor", "uniform", 0.70, 1.30),
    Dispersion("plant.cd_factor", "uniform", 0.70, 1.30),
)


def load_dispersions(path: str | Path) -> tuple[Dispersion, ...]:
    """Read a TOML dispersion file: one [[dispersion]] table per variable, e.g.

        [[dispersion]]
        variable = "plant.density_factor"
        distribution = "normal"   # or "uniform"
        mean = 1.0
        std = 0.07
        low = 0.8                 # bounds (the range, for uniform)
        high = 1.2
    """
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigurationError(f"dispersion file {path}: no such file") from None
    except IsADirectoryError:
        raise ConfigurationError(f"dispersion file {path}: is a folder") from None
    except OSError as exc:
        raise ConfigurationError(f"dispersion file {path}: cannot be read ({exc.strerror})"
                                 ) from None
    except UnicodeDecodeError as exc:
        raise ConfigurationError(f"dispersion file {path}: is not UTF-8 text (byte "
                                 f"{exc.start})") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigurationError(f"dispersion file {path}: not valid TOML: {exc}") from None
    entries = data.get("dispersion")
    if not isinstance(entries, list) or not entries or not all(
            isinstance(e, dict) for e in entries):
        raise ConfigurationError(f"dispersion file {path}: needs at least one [[dispersion]] "
                                 "table (dispersion = [...] of anything else is not one)")
    unknown_top = sorted(set(data) - {"dispersion"})
    if unknown_top:
        raise ConfigurationError(f"dispersion file {path}: unknown keys {unknown_top} (only "
                                 "[[dispersion]] tables)")
    allowed = {"variable", "distribution", "low", "high", "mean", "std"}
    out, problems = [], []
    for k, entry in enumerate(entries, start=1):
        unknown = set(entry) - allowed
        if unknown or "variable" not in entry:
            problems.append(f"dispersion #{k}: " + (f"unknown keys {sorted(unknown)}" if unknown
                                                    else "needs a 'variable'"))
            continue
        d = Dispersion(**entry)
        found = d.problems()
        problems += [p.replace(f"dispersion {d.variable!r}", f"dispersion #{k}")
                     if not isinstance(d.variable, str) else p for p in found]
        out.append(d)
    names = [d.variable for d in out if isinstance(d.variable, str)]
    problems += [f"dispersion {n!r}: given twice" for n in sorted(set(names))
                 if names.count(n) > 1]
    if problems:
        raise ConfigurationError(f"dispersion file {path}: " + "; ".join(problems))
    return tuple(out)


@dataclass(frozen=True)
class CampaignConfig:
    """A campaign: `runs` flights of `base` with `dispersions` drawn from `seed`.

    The base experiment's controller parameters default to the paper's Monte Carlo gains
    (eps0 = 20, a = 20, b = 5, l1 = 2, l2 = 1, eps = 0.45); anything set in base overrides.
    """

    runs: int = 1000
    seed: int = 0
    dispersions: tuple[Dispersion, ...] = TABLE_2
    base: ex.EntryExperiment = field(default_factory=ex.EntryExperiment)
    # Fly each draw's plant alone at full lift up and down too: the floor columns of
    # runs.csv (cosim/floor.py), through the system's own wiring: our plant, a swapped one
    # through its mapping, or an SSP's.
    floor: bool = True

    @property
    def with_floor(self) -> bool:
        return self.floor

    def experiment(self) -> ex.EntryExperiment:
        """The base experiment with the Monte Carlo gains filled in (set where the guidance
        has them: a swapped guidance without them flies with its own values)."""
        given = dict(self.base.controller_parameters)
        ctrl = {**PAPER_MC_GAINS, **given}
        optional = tuple(self.base.optional_parameters) + tuple(
            f"controller.{k}" for k in PAPER_MC_GAINS if k not in given)
        return replace(self.base, controller_parameters=ctrl,
                       optional_parameters=tuple(dict.fromkeys(optional)))

    def problems(self) -> list[str]:
        out = []
        if not isinstance(self.runs, int) or self.runs < 1:
            out.append(f"runs = {self.runs!r}: must be a whole number >= 1")
        if not isinstance(self.seed, int) or self.seed < 0:
            out.append(f"seed = {self.seed!r}: must be a whole number >= 0")
        for d in self.dispersions:
            out += d.problems()
        base = self.experiment()
        fixed = {f"{c}.{k}" for c, ps in base.parameters().items() for k in ps}
        out += [f"dispersion {d.variable!r}: also set with --set; choose one"
                for d in self.dispersions if d.variable in fixed and
                d.name in dict(getattr(self.base, f"{d.component}_parameters"))]
        return out

    def draw(self, i: int) -> dict[str, float]:
        """Run i's dispersed values {component.variable: value}; depends only on (seed, i)."""
        rng = np.random.default_rng(np.random.SeedSequence([self.seed, i]))
        return {d.variable: d.sample(rng) for d in self.dispersions}

    def run_experiment(self, values: dict[str, float]) -> ex.EntryExperiment:
        base = self.experiment()
        params = {c: dict(p) for c, p in base.parameters().items()}
        for key, value in values.items():
            comp, _, name = key.partition(".")
            params[comp][name] = value
        ctrl = dict(params["controller"])
        drag_rate = ctrl.pop("drag_rate_source", base.drag_rate)
        return replace(base, plant_parameters=params["plant"], controller_parameters=ctrl,
                       drag_rate=drag_rate)

    def describe(self) -> dict:
        """Everything that defines the campaign's results (stored with them)."""
        base = self.experiment()
        return {
            "runs": self.runs,
            "seed": self.seed,
            "sampling": "numpy default_rng(SeedSequence([seed, run])); dispersions drawn in "
                        "the order listed",
            "dispersions": [asdict(d) for d in self.dispersions],
            "comm_step_s": base.comm_step,
            "scheme": base.scheme,
            "drag_rate_source": base.drag_rate,
            "stop_time_s": base.stop_time,
            "parameters": base.parameters(),
            "plant_fmu": str(base.fmu_path("plant")),
            "controller_fmu": str(base.fmu_path("controller")),
            "ssp": None if base.ssp is None else str(base.ssp),
            "plant_mapping": base.mapping_label("plant"),
            "controller_mapping": base.mapping_label("controller"),
            "floor": self.with_floor,
        }

    def columns(self) -> list[str]:
        floor = list(FLOOR_COLUMNS) if self.with_floor else []
        # the floor before termination, status, error: those stay the last three
        return (["run"] + [d.variable for d in self.dispersions] + list(RESULT_COLUMNS[:-3])
                + floor + list(RESULT_COLUMNS[-3:]))


# -- one run, on whichever process flies it -------------------------------------------------

_MASTERS: dict = {}  # per process: system_key(exp) -> open Master


def system_key(exp: ex.EntryExperiment) -> tuple:
    """What makes two experiments' systems differ: the FMU (or SSP) files, the mappings,
    the Model Exchange solver and the plant's interface (parameters are set at each run)."""
    return (str(exp.fmu_path("plant")), str(exp.fmu_path("controller")), exp.ssp is not None,
            repr(exp.plant_mapping), repr(exp.controller_mapping), repr(exp.solver()),
            exp.plant_interface)


def _master_for(exp: ex.EntryExperiment):
    key = system_key(exp)
    master = _MASTERS.get(key)
    if master is None:
        master = ex.open_master(exp)
        _MASTERS[key] = master
    return master


def fly(config: CampaignConfig, i: int, exp_override: ex.EntryExperiment | None = None,
        values: dict | None = None) -> dict:
    """Fly run i and return its CSV row (never raises for a failing flight); values: its
    draw, when the caller has it already."""
    values = config.draw(i) if values is None else values
    row = {"run": i, **values}
    exp = exp_override or config.run_experiment(values)
    try:
        result = ex.run(exp, master=_master_for(exp))
        s = result.summary
        status, error = ("ok", "") if s["status"] == "ok" else ("failed", "no termination "
                                                                  f"before {exp.stop_time:g} s")
    except CosimulationError as err:
        run_ = getattr(err, "partial_run", None)
        s = run_.summary if run_ is not None else {}
        status, error = "failed", str(err).replace("\n", " | ")
    except EntryCosimError as err:
        s, status, error = {}, "failed", str(err).replace("\n", " | ")
    for key in RESULT_COLUMNS[:-2]:
        row[key] = s.get(key, "")
    row["status"], row["error"] = status, error
    if config.with_floor:
        row.update(_floor_of(exp))
    return row


_FLOORS: dict = {}  # per process: system_key(exp) -> open floor flyer


def _floor_of(exp: ex.EntryExperiment) -> dict:
    """The floor columns of this draw (its plant parameters), flown with the same plant."""
    key = system_key(exp)  # the plant's wiring depends on both mappings
    try:
        if key not in _FLOORS:
            _FLOORS[key] = _open_floor_flyer(exp)
        flyer = _FLOORS[key].use(exp)
        ctrl = exp.parameters()["controller"]
        return floor_row(flyer, exp.plant_parameters, ex.TARGET_DOWNRANGE, ex.TARGET_ALTITUDE,
                         ex.reference().final_drag,
                         float(ctrl.get("scale_height", DEFAULT_SCALE_HEIGHT)))
    except EntryCosimError as err:
        return {k: "" for k in FLOOR_COLUMNS} | {"floor_reachable": f"failed: {err}"[:200]}


class _OwnedFloorFlyer(SystemFloorFlyer):
    """A SystemFloorFlyer that frees the system description's files (an SSP's) on close."""

    def __init__(self, system, exp):
        self.described = system
        super().__init__(system, exp)

    def close(self) -> None:
        try:
            super().close()
        finally:
            self.described.cleanup()


def _open_floor_flyer(exp: ex.EntryExperiment):
    """The floor flyer of the experiment's plant: its own, swapped through a mapping, or an
    SSP's (the flyer reads the system's names, units, stop and an SSP's bindings)."""
    from .loop import describe  # noqa: PLC0415

    system = describe(exp)
    if exp.ssp is None:
        # A loop's parameters are each draw's, which each flight sets (as open_master's)
        system.parameters = {}
    try:
        return _OwnedFloorFlyer(system, exp)
    except Exception:
        system.cleanup()
        raise


def _fly_task(config_json: str, i: int, _unused=None) -> dict:
    """The Dask task: configs travel as JSON, FMUs by the paths the worker plugin wrote."""
    config = config_from_json(config_json)
    if os.environ.get(FAULT_KILL_RUN) == str(i):  # fault injection for the tests
        os._exit(70)
    return fly(config, i, on_worker(config.run_experiment(config.draw(i))))


NATIVE_BATCH = 8  # the fewest runs per Dask task for the native pair
MAX_BATCH = 256  # the most (a task of ~5 s on the compiled loop)


def batch_size(runs: int) -> int:
    """Runs per Dask task for a campaign of `runs` native runs: about 48 tasks (a Dask task
    costs ~10 ms of scheduler and client time on this machine, a compiled-loop run with its
    floor flights ~20 ms), so the per-task cost stays near 2 % while the last tasks still
    balance over the workers; between NATIVE_BATCH and MAX_BATCH."""
    return min(MAX_BATCH, max(NATIVE_BATCH, runs // 48))


def _fly_batch_task(config_json: str, ids: tuple, _unused=None) -> list[dict]:
    """The Dask task of a batch of runs (the native pair): their rows, in order."""
    config = config_from_json(config_json)
    rows = []
    for i in ids:
        if os.environ.get(FAULT_KILL_RUN) == str(i):  # fault injection for the tests
            os._exit(70)
        values = config.draw(i)
        rows.append(fly(config, i, on_worker(config.run_experiment(values)), values))
    return rows


def on_worker(exp: ex.EntryExperiment) -> ex.EntryExperiment:
    """The experiment with its FMU (or SSP) files replaced by this worker's copies."""
    plant, controller = _worker_fmus()
    if exp.ssp is not None:
        return replace(exp, ssp=Path(plant))
    return replace(exp, plant_fmu=Path(plant), controller_fmu=Path(controller))


# -- the FMUs on the workers ------------------------------------------------------------------

def _worker_fmus() -> tuple[str, str]:
    from distributed import get_worker  # noqa: PLC0415

    paths = getattr(get_worker(), "entry_cosim_fmus", None)
    if paths is None:
        raise RuntimeError("no FMUs on this worker: the campaign's worker plugin did not run")
    return paths


try:
    from distributed.diagnostics.plugin import WorkerPlugin as _WorkerPlugin
except ImportError:  # Dask is only needed for campaigns on a cluster
    _WorkerPlugin = object


class EntryFmuPlugin(_WorkerPlugin):
    """Writes both FMUs into each worker's local folder at setup (so a cluster without a
    shared file system works the same as this machine) and frees the worker's FMU
    instances at teardown."""

    def __init__(self, plant: Path, controller: Path):
        self.blobs = {"plant": plant.read_bytes(), "controller": controller.read_bytes()}
        self.names = {"plant": plant.name, "controller": controller.name}
        digest = hashlib.sha256(self.blobs["plant"] + self.blobs["controller"]).hexdigest()
        self.name = f"entry-cosim-fmus-{digest[:12]}"

    def setup(self, worker):
        folder = Path(worker.local_directory) / self.name
        paths = []
        for comp in ("plant", "controller"):
            target = folder / comp / self.names[comp]
            target.parent.mkdir(parents=True, exist_ok=True)
            if not target.exists():
                tmp = target.with_suffix(".part")
                tmp.write_bytes(self.blobs[comp])
                tmp.replace(target)
            paths.append(str(target))
        worker.entry_cosim_fmus = tuple(paths)

    def teardown(self, worker):
        for master in list(_MASTERS.values()):
            try:
                ex.close_master(master)
            except Exception:
                pass
        _MASTERS.clear()
        for flyer in list(_FLOORS.values()):
            try:
                flyer.close()
            except Exception:
                pass
        _FLOORS.clear()


def config_to_json(config: CampaignConfig) -> str:
    d = {"runs": config.runs, "seed": config.seed,
         "dispersions": [asdict(x) for x in config.dispersions],
         "base": config.base.to_dict(), "floor": config.floor}
    return json.dumps(d, sort_keys=True)


def config_from_json(text: str) -> CampaignConfig:
    d = json.loads(text)
    return CampaignConfig(runs=d["runs"], seed=d["seed"],
                          dispersions=tuple(Dispersion(**x) for x in d["dispersions"]),
                          base=ex.EntryExperiment.from_dict(d["base"]),
                          floor=d.get("floor", True))


# -- the campaign -----------------------------------------------------------------------------

@dataclass
class CampaignResult:
    out_dir: Path
    rows: list[dict]
    summary: dict
    files: list[Path]
    wall_time_s: float
    warnings: list[str] = field(default_factory=list)


def _read_rows(path: Path, columns: list[str], key: str) -> store.OnDisk:
    """The rows on disk that prove to be this campaign's (campaign_store.read_rows)."""
    return store.read_rows(path, columns, key)


def resume_plan(rows: list[dict], runs: int, retry_failed: bool = False
                ) -> tuple[list[dict], list[int]]:
    """(rows to keep, run indices to fly) when a campaign of `runs` runs resumes with the
    complete rows read from runs.csv (_read_rows).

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


class CampaignWriteError(EntryCosimError, OSError):
    """runs.csv (or another file of the campaign) could not be written mid-campaign; the
    rows already on disk are kept and --resume completes the campaign."""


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
    now = json.loads(json.dumps(ex._jsonable(description)))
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


def _plan_resume(out: Path, runs_csv: Path, config: "CampaignConfig", key: str,
                 retry_failed: bool) -> tuple[list[dict], list[int], list[str], list | None]:
    """(rows kept, runs to fly, warnings, the lines to rewrite runs.csv with or None) for a
    resume; refuses (nothing written) when the folder is not this campaign's."""
    description = config.describe()
    before = _stored_campaign(out)
    _check_resume(out, description, before)
    disk = _read_rows(runs_csv, config.columns(), key)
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


def run_campaign(config: CampaignConfig, out_dir: str | Path, *, workers: int | None = None,
                 scheduler: str | None = None, resume: bool = False, progress: bool = True,
                 plots: bool = True, on_row: Callable[[dict], None] | None = None,
                 client=None, retry_failed: bool = False,
                 warn: Callable[[str], None] | None = None) -> CampaignResult:
    """Fly the campaign and write runs.csv, campaign.json, summary.json and figures.

    workers: Dask worker processes of a LocalCluster on this machine (default: the number of
    cores); 0 flies every run in this process, one after the other. scheduler: the address
    of an existing Dask scheduler instead. client: an existing distributed.Client.
    resume: keep the rows already in out_dir/runs.csv and fly only the missing runs;
    retry_failed (with resume): fly the runs recorded as failed again too (their old rows
    are dropped, so every run still appears once). The folder is a small database
    (cosim/campaign_store.py): a resume completes it to the rows of an uninterrupted
    campaign, dropping and flying again the damaged rows (warn(text) says how many; default:
    printed to stderr), or refuses with a ConfigurationError and changes nothing.
    """
    problems = config.problems()
    if retry_failed and not resume:
        problems.append("retry_failed (--retry-failed) continues a campaign: it needs --resume")
    if workers is not None and (not isinstance(workers, int) or workers < 0):
        problems.append(f"workers = {workers!r}: must be a whole number >= 0")
    if problems:
        raise ConfigurationError("; ".join(problems))
    base = config.experiment()
    ex.check(base)  # every fixed name and value, before anything runs
    ex.check_dispersed_names(base, [d.variable for d in config.dispersions])
    ex.require_swapped_contracts(base)
    if scheduler and client is None:
        check_scheduler(scheduler)
    out = prepare_out_folder(out_dir)
    lock = store.CampaignLock(out).acquire()  # one writer; refused if another holds it
    try:
        return _run_locked(config, base, out, workers, scheduler, resume, progress, plots,
                           on_row, client, retry_failed, warn)
    finally:
        lock.release()


SCHEDULER_TIMEOUT_S = 5.0


def check_scheduler(address: str, timeout: float = SCHEDULER_TIMEOUT_S) -> None:
    """Fail fast (before any file is written) when a tcp:// Dask scheduler cannot be reached
    within timeout seconds; other protocols are left to Dask."""
    import socket  # noqa: PLC0415

    proto, sep, rest = str(address).partition("://")
    if not sep:
        proto, rest = "tcp", str(address)
    if proto != "tcp":
        return
    host, colon, port = rest.rpartition(":")
    host = host.strip("[]")
    if not colon or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise ConfigurationError(f"--scheduler {address}: expected tcp://HOST:PORT, e.g. "
                                 "tcp://10.0.0.5:8786")
    try:
        socket.create_connection((host, int(port)), timeout=timeout).close()
    except OSError as exc:
        why = "timed out" if isinstance(exc, TimeoutError) else (exc.strerror or str(exc))
        raise ConfigurationError(f"--scheduler {address}: cannot connect ({why} within "
                                 f"{timeout:g} s)") from None


def _run_locked(config, base, out, workers, scheduler, resume, progress, plots, on_row, client,
                retry_failed, warn) -> "CampaignResult":
    description = config.describe()
    key = store.campaign_key(ex._jsonable(description))
    runs_csv = out / "runs.csv"
    columns = config.columns()
    warnings: list[str] = []
    if resume:
        done, todo, warnings, lines = _plan_resume(out, runs_csv, config, key, retry_failed)
        for w in warnings:
            (warn or _warn)(w)
    else:
        if runs_csv.exists() and (runs_csv.is_dir() or runs_csv.stat().st_size > 0):
            raise ConfigurationError(f"{runs_csv} exists: pass --resume to continue that "
                                     "campaign, or choose another --out")
        done, todo, lines = [], list(range(config.runs)), []
    stored = {**ex._jsonable(description), "campaign_key": key}
    try:  # campaign.json first: rows on disk always have their campaign beside them
        store.atomic_write_text(out / "campaign.json", json.dumps(stored, indent=2) + "\n")
        if lines is not None:
            store.rewrite(runs_csv, columns, lines)
    except OSError as exc:
        raise ConfigurationError(f"--out {out}: cannot be written ({exc.strerror})") from None
    if base.own_fmu("plant") or base.own_fmu("controller"):
        ex.ensure_fmus(base.fmu_dir, fmus=base.fmus)

    t_start = time.perf_counter()
    new_rows: list[dict] = []
    try:
        # unbuffered: each row reaches the file as it is written, and a write that fails
        # leaves nothing behind in a buffer to fail again at close
        fh = open(runs_csv, "ab", buffering=0)
    except OSError as exc:
        raise ConfigurationError(f"{runs_csv}: cannot be written ({exc.strerror})") from None
    with fh:
        bar = _progress(len(todo), len(done), progress)

        def record(row):
            try:
                store.write_all(fh, store.format_row(row, columns, key))
            except OSError as exc:
                raise CampaignWriteError(
                    f"{runs_csv}: cannot be written ({exc.strerror}) after {len(new_rows)} of "
                    f"the {len(todo)} runs to fly; the rows on disk are kept: fix it and run "
                    "again with --resume to complete the campaign") from None
            new_rows.append(row)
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
                    for i in todo:
                        if os.environ.get(FAULT_HANG_RUN) == str(i):  # fault injection
                            time.sleep(3600.0)
                        record(fly(config, i))
                else:
                    _run_on_dask(config, todo, record, workers, scheduler, client)
        finally:
            bar.close()
    rows = sorted(done + new_rows, key=lambda r: int(r["run"]))
    summary = summarize_runs(rows, config)
    summary["wall_time_s"] = time.perf_counter() - t_start
    summary["runs_flown_now"] = len(new_rows)
    files = [runs_csv, out / "campaign.json", out / "summary.json"]
    try:
        store.atomic_write_text(out / "summary.json",
                                json.dumps(ex._jsonable(summary), indent=2) + "\n")
    except OSError as exc:
        raise CampaignWriteError(f"{out / 'summary.json'}: cannot be written ({exc.strerror}); "
                                 "every run is in runs.csv: --resume writes it") from None
    if plots:
        from .plots import campaign_figures  # noqa: PLC0415

        files += campaign_figures(rows, out)
        if config.with_floor:
            from .plots import floor_figure  # noqa: PLC0415

            label = mode_label(base.parameters()["controller"])
            fig = floor_figure({label: rows}, out / "floor_errors.png")
            files += [fig] if fig is not None else []
    return CampaignResult(out, rows, summary, files, summary["wall_time_s"], warnings)


def _warn(text: str) -> None:
    import sys  # noqa: PLC0415

    print(f"warning: {text}", file=sys.stderr)


def _run_on_dask(config, todo, record, workers, scheduler, client) -> None:
    base = config.experiment()
    payload = config_to_json(config)
    tag = hashlib.sha256(payload.encode()).hexdigest()[:12]

    def failed(i, exc):
        return {"run": i, **config.draw(i), **{k: "" for k in RESULT_COLUMNS},
                "status": "failed", "error": f"{type(exc).__name__}: {exc}".replace("\n", " | ")}

    if base.fmus == "native" and base.ssp is None and len(todo) > 1:
        # A native run takes ~20 ms, about two scheduler round trips: fly batch_size() runs
        # per task. A batch that fails as a task (it killed its worker twice) is flown again
        # run by run below, so a run that kills its worker still takes no other run with it.
        size = batch_size(len(todo))
        batches = [tuple(todo[k:k + size]) for k in range(0, len(todo), size)]
        retry: list[int] = []

        def record_batch(rows):
            for row in rows or ():
                record(row)

        def failed_batch(first, exc):
            retry.extend(next(b for b in batches if b[0] == first))
            return None

        run_tasks(_fly_batch_task, {b[0]: (payload, b, None) for b in batches}, record_batch,
                  failed_batch, base.fmu_path("plant"), base.fmu_path("controller"),
                  key=f"entry-batch-{tag}", workers=workers, scheduler=scheduler,
                  client=client)
        todo = sorted(retry)
        if not todo:
            return
    run_tasks(_fly_task, {i: (payload, i, None) for i in todo}, record, failed,
              base.fmu_path("plant"), base.fmu_path("controller"), key=f"entry-run-{tag}",
              workers=workers, scheduler=scheduler, client=client)


def run_tasks(fn, tasks: dict, record, failed, plant_fmu: Path, controller_fmu: Path, *,
              key: str, workers=None, scheduler=None, client=None) -> None:
    """Run fn(*tasks[i]) for every i on Dask and call record(row) as each finishes.

    The worker processes get both FMUs through EntryFmuPlugin. A task that raises, or that
    kills its worker twice (it is rescheduled once), becomes the row failed(i, exc).
    workers: processes of a LocalCluster on this machine (default: one per core);
    scheduler: the address of an existing cluster; client: an existing Client.
    """
    import dask  # noqa: PLC0415
    from distributed import Client, LocalCluster, as_completed  # noqa: PLC0415

    plugin = EntryFmuPlugin(Path(plant_fmu), Path(controller_fmu))
    cluster = own_client = None
    # allowed-failures 1: a task that kills its worker is rescheduled once, then reported
    # as KilledWorker. worker-saturation 1.0: a worker holds only the task it is running,
    # so when it dies no innocent task queued behind it is counted as a suspect.
    with dask.config.set({"distributed.scheduler.allowed-failures": 1,
                          "distributed.scheduler.worker-saturation": 1.0}):
        try:
            if client is None:
                if scheduler:
                    try:
                        client = own_client = Client(scheduler, timeout=SCHEDULER_TIMEOUT_S)
                    except OSError as exc:
                        raise ConfigurationError(f"--scheduler {scheduler}: cannot connect "
                                                 f"({exc})") from None
                else:
                    n = workers if workers else (os.cpu_count() or 1)
                    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                           dashboard_address=None)
                    client = own_client = Client(cluster)
            client.register_plugin(plugin)
            futures = {client.submit(fn, *args, key=f"{key}-{i}", pure=False): i
                       for i, args in tasks.items()}
            for fut in as_completed(futures):
                i = futures[fut]
                try:
                    row = fut.result()
                except Exception as exc:  # KilledWorker or an unexpected task failure
                    row = failed(i, exc)
                record(row)
        finally:
            if own_client is not None:
                own_client.close()
            if cluster is not None:
                cluster.close()


class _Bar:
    """tqdm with runs done, failures and time left; silent when progress is off."""

    def __init__(self, total, initial, enabled):
        self.failures = 0
        self.bar = None
        if enabled:
            from tqdm import tqdm  # noqa: PLC0415

            import sys  # noqa: PLC0415

            tty = sys.stderr.isatty()
            self.bar = tqdm(total=total + initial, initial=initial, unit="run",
                            desc="entry-cosim mc", dynamic_ncols=True,
                            mininterval=0.2 if tty else 15.0)

    def update(self, failed: bool):
        self.failures += failed
        if self.bar is not None:
            self.bar.update(1)
            self.bar.set_postfix(failed=self.failures, refresh=False)

    def close(self):
        if self.bar is not None:
            self.bar.close()


def _progress(total, initial, enabled):
    return _Bar(total, initial, enabled)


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
        **({"floor": floor_summary(ok),
            "mode": mode_label(config.experiment().parameters()["controller"])}
           if config.with_floor else {}),
        "campaign": config.describe(),
    }


def mode_label(controller_parameters: dict) -> str:
    """'time', 'energy', 'energy + range update', ... from the guidance parameters."""
    label = str(controller_parameters.get("indexing", "time"))
    return label + (" + range update" if controller_parameters.get("range_update") else "")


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
