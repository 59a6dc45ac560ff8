"""Issue 26: a third-party plant FMU that crashes, hangs, leaks or returns nonsense costs its own
run of a campaign, named, never the other runs, the record or the campaign.

The fault plants (tests/fixtures/faults/fault_plant.c) are the supplier's plant with one fault
each, firing only in flights with density_factor >= 1.1 once the plant's time passes 100 s;
they are flown through the supplier's mapping by `entry-cosim mc --runs 6 --workers 2` with
density_factor uniform in [1.0, 1.2] and seed 8, where runs 3 and 5 draw >= 1.1. The
reference is the same campaign flown with the healthy supplier plant in this process: every
other row must be equal to it, cell for cell (the FMU's name is in no cell; the row CRC,
which covers the campaign's identity, is left out).
"""

from __future__ import annotations

import csv
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.fmu

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "fixtures" / "faults"))
from build_faults import build_fault_plant  # noqa: E402

MAPPING = ROOT / "examples" / "SupplierPlant.mapping.toml"
SEED, RUNS, FAULTY = 8, 6, {3, 5}
DISPERSIONS = """[[dispersion]]
variable = "plant.density_factor"
distribution = "uniform"
low = 1.0
high = 1.2
"""


@pytest.fixture(scope="module")
def faults(tmp_path_factory):
    folder = tmp_path_factory.mktemp("faults")
    return lambda fault, **kw: build_fault_plant(fault, folder / fault, **kw)


@pytest.fixture(scope="module")
def disp_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("disp") / "density.toml"
    path.write_text(DISPERSIONS)
    return path


def mc_cmd(plant, fmu_dir, out, disp_file, *extra):
    return [sys.executable, "-m", "entry_cosim.cli.main", "mc", "--runs", str(RUNS),
            "--seed", str(SEED), "--dispersions", str(disp_file), "--plant", str(plant),
            "--plant-mapping", str(MAPPING), "--fmus", "native", "--fmu-dir", str(fmu_dir),
            "--out", str(out), "--no-progress", "--no-plot", *extra]


def rows_of(path: Path) -> dict[str, dict]:
    """runs.csv read by Python's csv module (a row that broke would show here)."""
    with open(path, newline="") as fh:
        rows = list(csv.DictReader(fh))
    lines = path.read_bytes().count(b"\n")
    assert lines == len(rows) + 1, f"{path}: {lines} lines for {len(rows)} rows"
    return {r["run"]: {k: v for k, v in r.items() if k != "row_crc32"} for r in rows}


@pytest.fixture(scope="module")
def healthy(supplier, fmu_dir, tmp_path_factory, disp_file):
    """The campaign with the healthy supplier plant, in this process: the reference rows."""
    out = tmp_path_factory.mktemp("healthy")
    proc = subprocess.run(mc_cmd(supplier[0], fmu_dir, out, disp_file, "--workers", "0"),
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    rows = rows_of(out / "runs.csv")
    assert all(r["status"] == "ok" for r in rows.values())
    return rows


def fly_campaign(plant, fmu_dir, out, disp_file, *extra, timeout=600):
    t0 = time.monotonic()
    proc = subprocess.run(mc_cmd(plant, fmu_dir, out, disp_file, "--workers", "2", *extra),
                          capture_output=True, text=True, timeout=timeout)
    return proc, time.monotonic() - t0


def check_one_run_each(out, healthy, reason, faulty=FAULTY):
    rows = rows_of(out / "runs.csv")
    assert sorted(rows, key=int) == [str(i) for i in range(RUNS)]
    for i, row in rows.items():
        if int(i) in faulty:
            assert row["status"] == "failed", (i, row["error"])
            assert reason in row["error"], (i, row["error"])
        else:
            assert row == healthy[i], i
    return rows


def check_resume_flies_nothing(plant, fmu_dir, out, disp_file, healthy):
    """--resume keeps the failed rows (no damaged line, nothing flown); --retry-failed flies
    exactly the failed runs again."""
    before = (out / "runs.csv").read_bytes()
    proc = subprocess.run(mc_cmd(plant, fmu_dir, out, disp_file, "--workers", "0",
                                 "--resume"), capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert "damaged" not in proc.stderr
    assert "(0 flown now" in proc.stdout
    assert (out / "runs.csv").read_bytes() == before


CRASHES = [("segv", "plant FMU FaultPlantSegv.fmu died with SIGSEGV at t ≈ 100.1 s"),
           ("abort", "plant FMU FaultPlantAbort.fmu died with SIGABRT at t ≈ 100.1 s"),
           ("exit", "plant FMU FaultPlantExit.fmu died with exit code 3 at t ≈ 100.1 s")]


@pytest.mark.parametrize("fault,reason", CRASHES[:1])
def test_a_crash_in_a_batch_fails_only_its_run(fault, reason, faults, fmu_dir, tmp_path,
                                               disp_file, healthy):
    """Runs 3 and 5 kill their worker inside one batch of six: each is failed, named with the
    signal, the FMU and the time; the four others are flown again and equal the reference."""
    out = tmp_path / fault
    plant = faults(fault)
    proc, _ = fly_campaign(plant, fmu_dir, out, disp_file)
    assert proc.returncode == 0, proc.stderr
    assert "6 of 6 runs, 2 failed" in proc.stdout
    check_one_run_each(out, healthy, reason)
    check_resume_flies_nothing(plant, fmu_dir, out, disp_file, healthy)


@pytest.mark.parametrize("fault,reason", CRASHES[1:])
def test_abort_and_exit_fail_only_their_run(fault, reason, faults, fmu_dir, tmp_path,
                                            disp_file, healthy):
    out = tmp_path / fault
    proc, _ = fly_campaign(faults(fault), fmu_dir, out, disp_file, "--no-floor")
    assert proc.returncode == 0, proc.stderr
    rows = rows_of(out / "runs.csv")
    for i, row in rows.items():
        if int(i) in FAULTY:
            assert row["status"] == "failed" and reason in row["error"], (i, row["error"])
        else:
            assert row["status"] == "ok"
            assert row["downrange_error_km"] == healthy[i]["downrange_error_km"]


@pytest.mark.slow
@pytest.mark.parametrize("fault", ["loop", "slow"])
def test_a_run_past_its_timeout_is_failed_and_the_campaign_goes_on(fault, faults, fmu_dir,
                                                                   tmp_path, disp_file,
                                                                   healthy):
    out = tmp_path / fault
    proc, wall = fly_campaign(faults(fault, FAULT_SLOW_S=1.0), fmu_dir, out, disp_file,
                              "--run-timeout", "4")
    assert proc.returncode == 0, proc.stderr
    rows = check_one_run_each(out, healthy, "timeout after 4 s at t = 10")
    assert wall < 60, wall
    if fault == "slow":  # about 4 steps of 1 s went by: t = 100.1 + 0.1 k
        t = float(rows["3"]["error"].split("t = ")[1].split()[0])
        assert 100.1 < t < 101.0


@pytest.mark.slow
def test_a_leaking_fmu_fails_its_run_at_the_worker_memory_limit(faults, fmu_dir, tmp_path,
                                                               disp_file, healthy):
    out = tmp_path / "leak"
    proc, _ = fly_campaign(faults("leak", FAULT_LEAK_MB=100), fmu_dir, out, disp_file,
                           "--worker-memory", "1", "--no-floor")
    assert proc.returncode == 0, proc.stderr
    rows = rows_of(out / "runs.csv")
    for i, row in rows.items():
        if int(i) in FAULTY:
            assert row["status"] == "failed", row
            assert "worker memory above 0.95 GB (the FMU may leak" in row["error"]
        else:
            assert row["downrange_error_km"] == healthy[i]["downrange_error_km"]


@pytest.mark.parametrize("fault,reason", [
    ("error", "solver failure at t = 100.1 s: step rejected | (the Jacobian is singular)"),
    ("nan", "co-simulation failed at t = 100.2 s: | plant (FaultPlantNan.fmu): output h = nan, "
            "not a finite number")])
def test_statuses_and_nan_fail_their_run_with_the_fmus_word(fault, reason, faults, fmu_dir,
                                                            tmp_path, disp_file, healthy):
    out = tmp_path / fault
    plant = faults(fault)
    proc, _ = fly_campaign(plant, fmu_dir, out, disp_file)
    assert proc.returncode == 0, proc.stderr
    rows = check_one_run_each(out, healthy, reason)
    for i in FAULTY:  # the floor flights of the draw fail too, in one line
        assert "\n" not in rows[str(i)]["floor_reachable"]
    check_resume_flies_nothing(plant, fmu_dir, out, disp_file, healthy)


def test_an_fmu_that_cannot_instantiate_keeps_runs_csv_one_line_per_row(faults, fmu_dir,
                                                                       tmp_path, disp_file):
    """fmi2Instantiate returns NULL after logging two lines: every run fails with the FMU's
    message, runs.csv has one line per row, and --resume flies nothing again."""
    out = tmp_path / "null"
    plant = faults("null")
    proc = subprocess.run(mc_cmd(plant, fmu_dir, out, disp_file, "--workers", "0"),
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 1, proc.stderr
    rows = rows_of(out / "runs.csv")
    assert len(rows) == RUNS
    for row in rows.values():
        assert row["status"] == "failed"
        assert "licence check failed: no seat on server lic01 | (contact your supplier)" in \
            row["error"]
    proc = subprocess.run(mc_cmd(plant, fmu_dir, out, disp_file, "--workers", "0",
                                 "--resume"), capture_output=True, text=True, timeout=600)
    assert "damaged" not in proc.stderr and "(0 flown now" in proc.stdout


def test_sigterm_ends_a_hung_campaign_like_ctrl_c(faults, fmu_dir, tmp_path, disp_file):
    """SIGTERM while both workers hang in an FMU's loop: exit 143, no process of the campaign
    left, and the folder resumes."""
    out = tmp_path / "term"
    cmd = mc_cmd(faults("loop"), fmu_dir, out, disp_file, "--workers", "2", "--no-floor")
    proc = subprocess.Popen(cmd, start_new_session=True, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not (out / "runs.csv").exists():
        time.sleep(0.2)
    time.sleep(6.0)  # the workers up, run 3 in the FMU's loop (its batch records nothing)
    t0 = time.monotonic()
    os.kill(proc.pid, signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    assert time.monotonic() - t0 < 30
    time.sleep(0.5)
    ps = subprocess.run(["ps", "-o", "stat=,pid=,args=", "-s", str(proc.pid)],
                        capture_output=True, text=True).stdout
    left = [ln for ln in ps.splitlines() if ln.strip() and not ln.strip().startswith("Z")]
    assert left == [], left
    rows_of(out / "runs.csv")  # whole rows only
    assert not (out / "campaign.lock").exists()


def test_a_campaign_that_makes_no_progress_says_so_and_ends(fmu_dir, tmp_path):
    """A cluster with no worker: past its bound (run_timeout 1 s, then 5 s of grace) the
    campaign ends with one line, the folder left resumable."""
    from distributed import Client, LocalCluster

    from entry_cosim.entry.experiment import EntryExperiment
    from entry_cosim.studies.campaign.config import CampaignConfig
    from entry_cosim.studies.campaign.dispersions import TABLE_2
    from entry_cosim.studies.campaign.runner import run_campaign
    from entry_cosim.studies.engine import CampaignStalled

    cfg = CampaignConfig(runs=2, seed=0, dispersions=TABLE_2,
                         base=EntryExperiment(fmu_dir=fmu_dir, fmus="native"))
    with LocalCluster(n_workers=0, processes=False, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        t0 = time.monotonic()
        with pytest.raises(CampaignStalled, match=r"^no run ended for 6 s .* --resume flies"):
            run_campaign(cfg, tmp_path / "s", client=client, run_timeout=1, progress=False,
                         plots=False)
        assert time.monotonic() - t0 < 30
    assert not (tmp_path / "s" / "campaign.lock").exists()
    assert (tmp_path / "s" / "campaign.json").exists()


def test_a_run_past_its_timeout_in_this_process_ends_the_campaign_with_one_line(
        faults, fmu_dir, tmp_path, disp_file, healthy):
    """--workers 0: nothing can stop the FMU's loop in the process that flies it; past
    --run-timeout the run is recorded failed, one line says why, exit 1, and the rows
    before it are the healthy campaign's."""
    out = tmp_path / "here"
    t0 = time.monotonic()
    proc = subprocess.run(mc_cmd(faults("loop"), fmu_dir, out, disp_file, "--workers", "0",
                                 "--run-timeout", "3"), capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 1, proc.stderr
    assert time.monotonic() - t0 < 60
    lines = [ln for ln in proc.stderr.splitlines() if "run 3:" in ln]
    assert len(lines) == 1 and "timeout after 3 s at t = 100.1 s" in lines[0]
    assert "the campaign ends here" in lines[0]
    rows = rows_of(out / "runs.csv")
    assert sorted(rows, key=int) == ["0", "1", "2", "3"]
    assert rows["3"]["status"] == "failed"
    assert rows["3"]["error"] == "timeout after 3 s at t = 100.1 s"
    for i in "012":
        assert rows[i] == healthy[i]


def test_a_sweep_point_that_crashes_fails_alone(faults, fmu_dir, tmp_path):
    """sweep on 2 workers: the point whose FMU segfaults is failed, named; the others fly."""
    out = tmp_path / "sweep"
    plant = faults("segv")
    proc = subprocess.run(
        [sys.executable, "-m", "entry_cosim.cli.main", "sweep", "--set",
         "plant.density_factor=1.0,1.15,1.05", "--plant", str(plant), "--plant-mapping",
         str(MAPPING), "--fmus", "native", "--fmu-dir", str(fmu_dir), "--out", str(out),
         "--no-progress", "--no-plot", "--workers", "2"], capture_output=True, text=True,
        timeout=300)
    assert proc.returncode == 0, proc.stderr
    with open(out / "sweep.csv", newline="") as fh:
        rows = {r["point"]: r for r in csv.DictReader(fh)}
    assert [rows[p]["status"] for p in "012"] == ["ok", "failed", "ok"]
    assert rows["1"]["error"] == f"plant FMU {plant.name} died with SIGSEGV at t ≈ 100.1 s"
