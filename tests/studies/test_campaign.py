"""Monte Carlo campaigns: reproducible draws, Dask equals serial, nothing lost."""

from __future__ import annotations

import csv
import json
import math
import os
import signal
import subprocess
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from entry_cosim.studies.campaign import runner as mc
from entry_cosim.studies.campaign import config as campaign_config
from entry_cosim.studies.campaign.config import CampaignConfig
from entry_cosim.studies.campaign.resume import resume_plan
from entry_cosim.studies.campaign.stats import summarize_runs
from entry_cosim.studies.campaign.dispersions import Dispersion, TABLE_2, load_dispersions
from entry_cosim.studies.campaign import store
from entry_cosim.entry import experiment as ex
from entry_cosim.entry import fly as flight
from entry_cosim.entry.outputs import jsonable
from entry_cosim.cli.main import EXIT_USAGE, run_cli
from entry_cosim.errors import ConfigurationError

from ..oracles import paper_reference as pr

ROOT = Path(__file__).resolve().parents[2]


def small_config(fmu_dir, runs=6, seed=7, dispersions=TABLE_2, comm_step=0.5):
    return CampaignConfig(runs=runs, seed=seed, dispersions=dispersions,
                             base=ex.EntryExperiment(fmu_dir=fmu_dir, comm_step=comm_step))


def read_rows(path):
    with open(path) as fh:
        return list(csv.DictReader(fh))


# -- draws ------------------------------------------------------------------------------------

def test_draws_depend_only_on_seed_and_run_index():
    a = CampaignConfig(runs=50, seed=3)
    forward = [a.draw(i) for i in range(50)]
    backward = [a.draw(i) for i in reversed(range(50))][::-1]
    assert forward == backward
    assert CampaignConfig(runs=10, seed=3).draw(4) == forward[4]  # not on the run count
    assert CampaignConfig(seed=4).draw(4) != forward[4]
    assert len({tuple(d.values()) for d in forward}) == 50


# The paper's Table 2, written here: uniform, [Delta-, Delta+] of mass, atmospheric
# density, C_L and C_D, as deviations from nominal.
PAPER_TABLE_2 = {"plant.mass_factor": (-0.05, 0.05), "plant.density_factor": (-0.20, 0.20),
                 "plant.cl_factor": (-0.30, 0.30), "plant.cd_factor": (-0.30, 0.30)}
# Its Monte Carlo gains: eps0 = 20, a = 20, b = 5, l1 = 2 l2 = 2, eps = 0.45
PAPER_MC_GAINS = {"eps0": 20.0, "a": 20.0, "b": 5.0, "l1": 2.0, "l2": 1.0, "eps": 0.45}


def test_table_2_is_the_papers():
    assert {d.variable: (d.distribution, d.low, d.high) for d in TABLE_2} == {
        k: ("uniform", 1.0 + lo, 1.0 + hi) for k, (lo, hi) in PAPER_TABLE_2.items()}
    assert CampaignConfig().dispersions == TABLE_2  # the default campaign
    assert campaign_config.PAPER_MC_GAINS == PAPER_MC_GAINS
    assert CampaignConfig().experiment().controller_parameters == PAPER_MC_GAINS


def test_table_2_draws_stay_in_range_and_fill_it():
    """The draws against the paper's bounds (not the project's table)."""
    cfg = CampaignConfig(seed=1)
    names = list(cfg.draw(0))
    assert names == list(PAPER_TABLE_2)
    draws = np.array([list(cfg.draw(i).values()) for i in range(2000)])
    for col, name in enumerate(names):
        lo, hi = (1.0 + x for x in PAPER_TABLE_2[name])
        x = draws[:, col]
        assert x.min() >= lo and x.max() <= hi
        # uniform on [lo, hi]: reaches both ends (within 0.5 % of the width, which 2000
        # draws miss with probability 2 x 0.995^2000 = 9e-5), mean in the middle within 4
        # standard errors, std (hi - lo)/sqrt(12) within 5 %
        assert x.min() < lo + 0.005 * (hi - lo) and x.max() > hi - 0.005 * (hi - lo)
        assert abs(x.mean() - (lo + hi) / 2) < 4 * (hi - lo) / math.sqrt(12) / math.sqrt(2000)
        assert x.std() == pytest.approx((hi - lo) / math.sqrt(12), rel=0.05)


def test_dispersion_file_with_bounded_normal(tmp_path):
    f = tmp_path / "disp.toml"
    f.write_text('[[dispersion]]\nvariable = "plant.density_factor"\ndistribution = "normal"\n'
                 'mean = 1.0\nstd = 0.2\nlow = 0.9\nhigh = 1.1\n\n'
                 '[[dispersion]]\nvariable = "controller.eps"\nlow = 0.3\nhigh = 0.6\n')
    disp = load_dispersions(f)
    assert [d.variable for d in disp] == ["plant.density_factor", "controller.eps"]
    cfg = CampaignConfig(seed=2, dispersions=disp)
    x = np.array([cfg.draw(i)["plant.density_factor"] for i in range(2000)])
    assert x.min() >= 0.9 and x.max() <= 1.1
    assert x.std() > 0.05  # truncated, not collapsed to the mean
    exp = cfg.run_experiment(cfg.draw(0))
    assert exp.controller_parameters["eps"] == cfg.draw(0)["controller.eps"]
    assert exp.controller_parameters["eps0"] == 20.0  # the paper's Monte Carlo gains


@pytest.mark.parametrize("text,needle", [
    ('[[dispersion]]\nvariable = "plant.mass_factor"\ndistribution = "cauchy"\n', "cauchy"),
    ('[[dispersion]]\nvariable = "plant.mass_factor"\nlow = 2\nhigh = 1\n', "low <= high"),
    ('[[dispersion]]\nvariable = "plant.mass_factor"\nlow = 0.9\nhgih = 1\n', "hgih"),
    ('[[dispersion]]\nvariable = "mass_factor"\nlow = 0.9\nhigh = 1\n', "COMPONENT.VARIABLE"),
    ("this is = = not toml", "not valid TOML"),
    ("", "at least one [[dispersion]]"),
])
def test_bad_dispersion_files_are_named(tmp_path, text, needle):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(ConfigurationError, match="bad.toml") as info:
        load_dispersions(f)
    assert needle in str(info.value)


def test_cli_refuses_bad_campaign_input_before_running(tmp_path, capsys):
    for args, needle in ((["--runs", "0"], "--runs: 0: must be a number of runs >= 1"),
                         (["--set", "plant.mass=-2"], "mass"),
                         (["--dispersions", str(tmp_path / "missing.toml")], "no such file")):
        code = run_cli(["mc", "--workers", "0", "--out", str(tmp_path / "o")] + args)
        assert code == EXIT_USAGE
        assert needle in capsys.readouterr().err
    assert not (tmp_path / "o" / "runs.csv").exists()


def test_summary_is_table_3_of_the_rows():
    rows = [{"run": i, "status": "ok", "termination": "velocity-trigger",
             "downrange_error_km": str(x), "altitude_error_km": str(-x / 10)}
            for i, x in enumerate([3.0, -1.5, 0.25, 8.0])]
    rows.append({"run": 4, "status": "failed", "termination": "", "downrange_error_km": "",
                 "altitude_error_km": ""})
    s = summarize_runs(rows, CampaignConfig(runs=5))
    d = s["table_3"]["downrange_error_km"]
    x = np.array([3.0, -1.5, 0.25, 8.0])
    assert (d["minimum"], d["maximum"], d["smallest_absolute"]) == (-1.5, 8.0, 0.25)
    assert d["mean"] == pytest.approx(x.mean()) and d["standard_deviation"] == pytest.approx(
        x.std(ddof=1))
    assert (s["runs"], s["ok"], s["failed"]) == (5, 4, 1)
    assert s["terminations"] == {"none": 1, "velocity-trigger": 4}


# -- flights ----------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def serial_reference(fmu_dir, tmp_path_factory):
    """The small campaign flown run by run in this process (the reference)."""
    out = tmp_path_factory.mktemp("serial")
    res = mc.run_campaign(small_config(fmu_dir), out, workers=0, progress=False, plots=False)
    return {r["run"]: r for r in read_rows(out / "runs.csv")}, res


@pytest.mark.fmu
def test_serial_campaign_writes_everything(serial_reference):
    rows, res = serial_reference
    assert sorted(rows) == [str(i) for i in range(6)]
    assert all(r["status"] == "ok" and r["termination"] == "velocity-trigger"
               for r in rows.values())
    stored = json.loads((res.out_dir / "campaign.json").read_text())
    assert stored["seed"] == 7 and stored["runs"] == 6
    assert stored["parameters"]["controller"]["eps0"] == 20.0
    assert json.loads((res.out_dir / "summary.json").read_text())["ok"] == 6
    # the dispersions are real: they spread the end points
    errs = [float(r["downrange_error_km"]) for r in rows.values()]
    assert max(errs) - min(errs) > 1.0
    # and each is applied as the paper means it: two runs against the loop written from
    # the paper's equations with the paper's Monte Carlo gains (measured: ~1 um)
    for i in ("0", "3"):
        r = rows[i]
        veh = pr.Vehicle(**{k: float(r[f"plant.{k}"]) for k in
                            ("mass_factor", "density_factor", "cl_factor", "cd_factor")})
        ref = pr.closed_loop(veh, gains=PAPER_MC_GAINS, h=0.5)
        assert float(r["downrange_error_km"]) * 1e3 == pytest.approx(
            ref.downrange - pr.TARGET_DOWNRANGE_M, abs=1.5e-5), i
        assert float(r["altitude_error_km"]) * 1e3 == pytest.approx(
            ref.altitude - pr.TABLE_1["hf_m"], abs=5e-7), i


@pytest.mark.fmu
def test_rows_and_summary_carry_the_lateral_channel(serial_reference):
    """miss_km is the arc to the target: with the target on the entry great circle, the
    spherical Pythagoras of the row's downrange error and crossrange; bank_reversals is
    blank (or 0) for a guidance without lateral logic; summary.json has their statistics."""
    rows, res = serial_reference
    r0 = 3397.0e3
    for r in rows.values():
        m, dx, c = (float(r[k]) * 1e3 / r0 for k in ("miss_km", "downrange_error_km",
                                                   "crossrange_km"))
        assert math.cos(m) == pytest.approx(math.cos(dx) * math.cos(c), rel=1e-13)
        assert abs(c) > 1e-3  # the magnitude-only law turns to one side
        assert r["bank_reversals"] in ("", "0")
    lateral = json.loads((res.out_dir / "summary.json").read_text())["lateral"]
    cr = [float(r["crossrange_km"]) for r in rows.values()]
    assert lateral["crossrange_km"]["count"] == 6
    assert lateral["crossrange_km"]["mean"] == pytest.approx(sum(cr) / 6, rel=1e-12)
    assert lateral["crossrange_km"]["max_abs"] == max(map(abs, cr))
    assert lateral["miss_km"]["max_abs"] == max(float(r["miss_km"]) for r in rows.values())


@pytest.mark.fmu
def test_resume_refuses_an_old_runs_csv_without_the_new_columns(serial_reference, fmu_dir,
                                                                  tmp_path, capsys):
    """A runs.csv written before miss_km and bank_reversals existed is not continued (its
    rows cannot be completed): refused in one line naming the missing columns, nothing
    written."""
    _, res = serial_reference
    out = tmp_path / "old"
    out.mkdir()
    (out / "campaign.json").write_bytes((res.out_dir / "campaign.json").read_bytes())
    lines = (res.out_dir / "runs.csv").read_text().splitlines()
    head = lines[0].split(",")
    drop = [head.index("miss_km"), head.index("bank_reversals")]
    old = "".join(",".join(f for k, f in enumerate(line.split(",")) if k not in drop) + "\r\n"
                  for line in lines[:4])
    (out / "runs.csv").write_bytes(old.encode())
    with pytest.raises(ConfigurationError,
                       match=r"columns do not match.*missing: miss_km, bank_reversals\)"):
        mc.run_campaign(small_config(fmu_dir), out, workers=0, progress=False, plots=False,
                        resume=True)
    assert (out / "runs.csv").read_bytes() == old.encode()
    assert sorted(p.name for p in out.iterdir()) == ["campaign.json", "runs.csv"]
    code = run_cli(["mc", "--runs", "6", "--seed", "7", "--comm-step", "0.5", "--workers", "0",
                    "--fmu-dir", str(fmu_dir), "--out", str(out), "--resume", "--no-progress",
                    "--no-plot"])
    err = capsys.readouterr().err.strip()
    assert code == EXIT_USAGE
    assert len(err.splitlines()) == 1 and "missing: miss_km, bank_reversals" in err, err
    assert (out / "runs.csv").read_bytes() == old.encode()


@pytest.mark.fmu
@pytest.mark.slow
def test_local_cluster_with_two_workers_equals_serial(fmu_dir, tmp_path, serial_reference):
    rows, _ = serial_reference
    out = tmp_path / "dask"
    res = mc.run_campaign(small_config(fmu_dir), out, workers=2, progress=False, plots=True)
    got = {r["run"]: r for r in read_rows(out / "runs.csv")}
    # Identical to the last digit, whatever ran where: every worker runs the same code on
    # the same interpreter, numpy, scipy and libm as this process, with each run's inputs a
    # function of (seed, i) only and the FMUs reset between runs, so a run is the same
    # sequence of IEEE operations wherever it is flown.
    assert got == rows
    assert (out / "fig11_errors.png").stat().st_size > 10_000
    assert res.summary["ok"] == 6


@pytest.mark.fmu
def test_failed_run_is_recorded_and_the_rest_are_right(fmu_dir, tmp_path, serial_reference):
    """A dispersion that sometimes gives an invalid (negative) mass factor: those runs are
    recorded as failed with the reason, the campaign finishes, the others are unaffected."""
    rows_ref, _ = serial_reference
    disp = (Dispersion("plant.mass_factor", "uniform", -1.0, 1.05),) + TABLE_2[1:]
    cfg = small_config(fmu_dir, runs=8, dispersions=disp)
    res = mc.run_campaign(cfg, tmp_path / "f", workers=0, progress=False, plots=False)
    rows = {r["run"]: r for r in read_rows(tmp_path / "f" / "runs.csv")}
    assert len(rows) == 8
    bad = [r for r in rows.values() if float(r["plant.mass_factor"]) < 0]
    good = [r for r in rows.values() if float(r["plant.mass_factor"]) >= 0]
    assert bad and good
    for r in bad:
        assert r["status"] == "failed" and "mass_factor" in r["error"]
    for r in good:
        assert r["status"] == "ok" and r["termination"] == "velocity-trigger"
    assert res.summary["failed"] == len(bad)
    # a good run equals the same parameters flown alone
    r = good[0]
    alone = flight.run(cfg.run_experiment(cfg.draw(int(r["run"]))))
    assert float(r["downrange_error_km"]) == alone.summary["downrange_error_km"]


@pytest.mark.fmu
@pytest.mark.slow
def test_worker_death_loses_one_run_named(fmu_dir, tmp_path, monkeypatch, serial_reference):
    """The worker flying run 2 dies (exit 70, before the flight's first row): run 2 alone
    is failed, saying so; every other run equals the serial reference."""
    rows_ref, _ = serial_reference
    monkeypatch.setenv(mc.FAULT_KILL_RUN, "2")
    out = tmp_path / "k"
    res = mc.run_campaign(small_config(fmu_dir), out, workers=2, progress=False, plots=False)
    rows = {r["run"]: r for r in read_rows(out / "runs.csv")}
    assert sorted(rows) == [str(i) for i in range(6)]
    assert rows["2"]["status"] == "failed" and rows["2"]["error"] == "its worker died with exit code 70"
    for i in ("0", "1", "3", "4", "5"):
        assert rows[i] == rows_ref[i]
    assert res.summary["failed"] == 1


@pytest.mark.fmu
@pytest.mark.slow
def test_interrupted_campaign_resumes_with_every_run_once(fmu_dir, tmp_path, serial_reference):
    """Kill a running campaign (SIGKILL: no chance to clean up), then --resume it. The
    campaign waits before run 3 (a fault hook), so it is killed with exactly runs 0-2 on
    disk whatever the machine's load."""
    rows_ref, _ = serial_reference
    out = tmp_path / "r"
    cmd = [sys.executable, "-m", "entry_cosim.cli.main", "mc", "--runs", "6", "--seed", "7",
           "--comm-step", "0.5", "--workers", "0", "--fmu-dir", str(fmu_dir), "--out", str(out),
           "--no-progress", "--no-plot"]
    env = dict(os.environ, PYTHONPATH=str(ROOT), **{mc.FAULT_HANG_RUN: "3"})
    proc = subprocess.Popen(cmd, env=env, start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    runs_csv = out / "runs.csv"
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and proc.poll() is None:
        if runs_csv.exists() and len(runs_csv.read_text().splitlines()) >= 4:  # header + 3
            break
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    before = read_rows(runs_csv)
    assert [r["run"] for r in before] == ["0", "1", "2"]
    code = run_cli(cmd[3:-2] + ["--resume", "--no-progress", "--no-plot"])
    assert code == 0
    rows = read_rows(runs_csv)
    assert sorted(int(r["run"]) for r in rows) == list(range(6))  # every run exactly once
    assert {r["run"]: r for r in rows} == rows_ref
    # resuming a finished campaign flies nothing; a different seed is refused
    assert run_cli(cmd[3:-2] + ["--resume", "--no-progress", "--no-plot"]) == 0
    assert len(read_rows(runs_csv)) == 6
    other = [a if a != "7" else "8" for a in cmd[3:-2]]
    assert run_cli(other + ["--resume", "--no-progress", "--no-plot"]) == EXIT_USAGE


def test_existing_campaign_is_not_overwritten_without_resume(tmp_path, fmu_dir):
    out = tmp_path / "x"
    out.mkdir()
    (out / "runs.csv").write_text("run\n0\n")
    with pytest.raises(ConfigurationError, match="--resume"):
        mc.run_campaign(small_config(fmu_dir), out, workers=0, progress=False)
    assert (out / "runs.csv").read_text() == "run\n0\n"


def test_torn_last_line_is_dropped_on_resume(tmp_path):
    cfg = CampaignConfig(runs=3)
    cols = cfg.columns()
    path = tmp_path / "runs.csv"
    good = store.format_row(_row(cols, 0), cols, "k")
    path.write_bytes((store.header(cols) + good + "1,0.9,1.0").encode())
    disk = store.read_rows(path, cols, "k")
    assert [r["run"] for r in disk.rows] == ["0"] and disk.damaged == 1 and disk.rewrite
    assert replace(cfg, runs=4).columns() == cols


# -- resume bookkeeping (no flights) -----------------------------------------------------------

def _row(cols, run, status="ok", value="1"):
    row = dict.fromkeys(cols, value)
    row.update(run=str(run), termination="velocity-trigger" if status == "ok" else "",
               status=status, error="" if status == "ok" else "ValueError: boom")
    return row


def _write(path, cols, rows, tail="", key="k"):
    text = store.header(cols) + "".join(store.format_row(r, cols, key) for r in rows) + tail
    Path(path).write_bytes(text.encode())


def test_resume_plan_keeps_each_run_once_and_flies_the_missing():
    cols = CampaignConfig(runs=6).columns()
    rows = [_row(cols, 0), _row(cols, 2, "failed"), _row(cols, 3), _row(cols, 3, value="2"),
            _row(cols, 2), _row(cols, 5, "failed"), _row(cols, 5, "failed", value="3")]
    kept, todo = resume_plan(rows, 6)
    # run 3 twice: the first; run 2 failed then ok: the ok one; run 5 failed twice: the first
    assert [(r["run"], r["status"], r[cols[1]]) for r in kept] == [
        ("0", "ok", "1"), ("3", "ok", "1"), ("2", "ok", "1"), ("5", "failed", "1")]
    assert todo == [1, 4]
    kept, todo = resume_plan(rows, 6, retry_failed=True)
    assert [r["run"] for r in kept] == ["0", "3", "2"] and todo == [1, 4, 5]
    assert resume_plan([], 3) == ([], [0, 1, 2])
    assert resume_plan([_row(cols, i) for i in range(3)], 3)[1] == []


def test_rows_on_disk_drop_a_torn_line_and_incomplete_rows(tmp_path):
    cols = CampaignConfig(runs=4).columns()
    path = tmp_path / "runs.csv"
    good = [_row(cols, 0), _row(cols, 1, "failed"), _row(cols, 0)]
    other = store.format_row(_row(cols, 2), cols, "other")  # another campaign's row
    _write(path, cols, good, tail=other + "3,0.97,1.0")
    disk = store.read_rows(path, cols, "k")
    assert [(r["run"], r["status"]) for r in disk.rows] == [("0", "ok"), ("1", "failed"),
                                                           ("0", "ok")]
    assert disk.damaged == 2  # the other campaign's row and the torn tail
    kept, todo = resume_plan(disk.rows, 4, retry_failed=True)
    assert [r["run"] for r in kept] == ["0"] and todo == [1, 2, 3]


def test_resume_of_a_complete_campaign_with_duplicates_flies_nothing(fmu_dir, tmp_path):
    """The file is rewritten with each run once; nothing is flown."""
    cfg = small_config(fmu_dir, runs=3)
    cols = cfg.columns()
    (tmp_path / "campaign.json").write_text(json.dumps(jsonable(cfg.describe())))
    rows = [_row(cols, 0), _row(cols, 1), _row(cols, 2), _row(cols, 1, value="2")]
    key = store.campaign_key(jsonable(cfg.describe()))
    _write(tmp_path / "runs.csv", cols, rows, key=key)
    res = mc.run_campaign(cfg, tmp_path, workers=0, resume=True, progress=False, plots=False)
    assert res.summary["runs_flown_now"] == 0 and res.summary["ok"] == 3
    assert [r["run"] for r in read_rows(tmp_path / "runs.csv")] == ["0", "1", "2"]
    assert read_rows(tmp_path / "runs.csv")[1][cols[1]] == "1"


@pytest.mark.fmu
def test_run_without_termination_before_stop_time_is_failed(fmu_dir, tmp_path):
    cfg = CampaignConfig(runs=2, seed=1, base=ex.EntryExperiment(
        fmu_dir=fmu_dir, comm_step=1.0, stop_time=20.0))
    res = mc.run_campaign(cfg, tmp_path, workers=0, progress=False, plots=False)
    rows = read_rows(tmp_path / "runs.csv")
    assert [r["status"] for r in rows] == ["failed", "failed"]
    assert all("no termination before 20 s" in r["error"] for r in rows)
    assert res.summary["terminations"] == {"stop-time": 2}
    assert res.summary["table_3"]["downrange_error_km"] == {"count": 0}


@pytest.mark.fmu
@pytest.mark.slow
def test_campaign_on_an_existing_cluster_by_address(fmu_dir, tmp_path, serial_reference):
    """--scheduler ADDRESS: the same campaign on a cluster started elsewhere (here a
    LocalCluster the test starts itself, reached only through its address)."""
    from distributed import LocalCluster

    rows_ref, _ = serial_reference
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        res = mc.run_campaign(small_config(fmu_dir), tmp_path / "c",
                              scheduler=cluster.scheduler_address, progress=False, plots=False)
    assert {r["run"]: r for r in read_rows(tmp_path / "c" / "runs.csv")} == rows_ref
    assert res.summary["ok"] == 6


@pytest.mark.fmu
@pytest.mark.slow
def test_resume_with_retry_failed_flies_the_failed_runs_again(fmu_dir, tmp_path, monkeypatch,
                                                             serial_reference):
    """A run lost to a dying worker (an environment problem, not the flight) is flown again
    by --resume --retry-failed; every run then appears once, equal to the reference."""
    rows_ref, _ = serial_reference
    out = tmp_path / "r"
    monkeypatch.setenv(mc.FAULT_KILL_RUN, "3")
    mc.run_campaign(small_config(fmu_dir), out, workers=1, progress=False, plots=False)
    assert {r["run"]: r["status"] for r in read_rows(out / "runs.csv")}["3"] == "failed"
    monkeypatch.delenv(mc.FAULT_KILL_RUN)
    with pytest.raises(ConfigurationError, match="needs --resume"):
        mc.run_campaign(small_config(fmu_dir), out, workers=0, retry_failed=True,
                        progress=False)
    res = mc.run_campaign(small_config(fmu_dir), out, workers=0, resume=True,
                          retry_failed=True, progress=False, plots=False)
    rows = read_rows(out / "runs.csv")
    assert sorted(int(r["run"]) for r in rows) == list(range(6))
    assert {r["run"]: r for r in rows} == rows_ref
    assert res.summary["runs_flown_now"] == 1 and res.summary["failed"] == 0
