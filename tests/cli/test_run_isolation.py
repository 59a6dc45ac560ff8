"""Issue 26 in `entry-cosim run`: the flight flies in a child process, so that a plant FMU that
crashes, hangs or leaks ends the flight with one line, exit 1 and the trajectory up to the
last communication point, and never takes the command line with it.

Each fault plant (tests/fixtures/faults/fault_plant.c, the supplier's plant with one fault)
is flown through the supplier's mapping with density_factor 1.1, where its fault fires once
the plant's time passes 100 s (the first step after t = 100 s starts at t = 100.1 s). The
partial trajectory is compared with the healthy supplier plant's flight, row for row.
"""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pytestmark = pytest.mark.fmu

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "tests" / "fixtures" / "faults"))
from build_faults import build_fault_plant  # noqa: E402

MAPPING = ROOT / "examples" / "SupplierPlant.mapping.toml"


@pytest.fixture(scope="module")
def faults(tmp_path_factory):
    folder = tmp_path_factory.mktemp("faults")
    return lambda fault, **kw: build_fault_plant(fault, folder / fault, **kw)


def run_cmd(plant, fmu_dir, out, *extra):
    return [sys.executable, "-m", "entry_cosim.cli.main", "run", "--plant", str(plant),
            "--plant-mapping", str(MAPPING), "--fmus", "native", "--fmu-dir", str(fmu_dir),
            "--set", "plant.density_factor=1.1", "--out", str(out), *extra]


def fly(plant, fmu_dir, out, *extra, timeout=120):
    t0 = time.monotonic()
    proc = subprocess.run(run_cmd(plant, fmu_dir, out, *extra), capture_output=True,
                          text=True, timeout=timeout)
    return proc, time.monotonic() - t0


def trajectory(path: Path) -> tuple[list[str], np.ndarray]:
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float)


@pytest.fixture(scope="module")
def healthy(supplier, fmu_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("healthy")
    proc, _ = fly(supplier[0], fmu_dir, out)
    assert proc.returncode == 0, proc.stderr
    return trajectory(out / "trajectory.csv")


def check_partial(out: Path, healthy, last_t: float):
    """trajectory.csv ends at last_t and equals the healthy flight on every row and column
    they share; summary.json says the flight failed."""
    names, data = trajectory(out / "trajectory.csv")
    ref_names, ref = healthy
    assert data[-1, 0] == pytest.approx(last_t, abs=1e-9)
    assert len(data) == int(round(last_t / 0.1)) + 1
    for j, name in enumerate(names):
        k = next(i for i, n in enumerate(ref_names) if n.split(" [")[0] == name.split(" [")[0])
        np.testing.assert_array_equal(data[:, j], ref[:len(data), k], err_msg=name)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "failed"
    return summary


def left_in_session(sid: int) -> list[str]:
    """The live processes of a session (a zombie, already dead, is not one)."""
    ps = subprocess.run(["ps", "-o", "stat=,pid=,args=", "-s", str(sid)], capture_output=True,
                        text=True).stdout
    return [ln for ln in ps.splitlines() if ln.strip() and not ln.strip().startswith("Z")]


def one_error_line(stderr: str) -> str:
    lines = [ln for ln in stderr.splitlines() if ln.strip()]
    errors = [ln for ln in lines if "error" in ln]
    assert len(errors) == 1, stderr
    assert "Traceback" not in stderr
    return errors[0]


@pytest.mark.parametrize("fault,how", [("segv", "SIGSEGV"), ("abort", "SIGABRT"),
                                       ("exit", "exit code 3")])
def test_a_crash_is_one_line_exit_1_and_the_trajectory_so_far(fault, how, faults, fmu_dir,
                                                              tmp_path, healthy):
    out = tmp_path / fault
    plant = faults(fault)
    proc, _ = fly(plant, fmu_dir, out)
    assert proc.returncode == 1, proc.stderr
    line = one_error_line(proc.stderr)
    assert f"plant FMU {plant.name} died with {how} at t ≈ 100.1 s" in line
    summary = check_partial(out, healthy, 100.1)
    assert how in summary["error"]


@pytest.mark.parametrize("fault", ["loop", "slow"])
def test_a_flight_past_run_timeout_is_stopped(fault, faults, fmu_dir, tmp_path, healthy):
    out = tmp_path / fault
    proc, wall = fly(faults(fault, FAULT_SLOW_S=1.0), fmu_dir, out, "--run-timeout", "3")
    assert proc.returncode == 1, proc.stderr
    line = one_error_line(proc.stderr)
    assert "timeout after 3 s at t = 10" in line
    assert wall < 20
    names, data = trajectory(out / "trajectory.csv")
    t = float(line.split("t = ")[1].split()[0])
    assert data[-1, 0] == pytest.approx(t, abs=0.05)


def test_a_leak_is_warned_of_once_and_the_flight_goes_on(supplier, faults, fmu_dir,
                                                        tmp_path):
    """20 MB a step from t = 100 s, 500 MB in all: one warning past the 0.3 GB given, none
    for the healthy plant under the same bound, and the flight ends."""
    plant = faults("leak", FAULT_LEAK_MB=20, FAULT_LEAK_MAX_MB=500)
    proc, _ = fly(supplier[0], fmu_dir, tmp_path / "ok", "--memory-warn", "0.3")
    assert proc.returncode == 0 and "resident memory" not in proc.stderr, proc.stderr
    proc, _ = fly(plant, fmu_dir, tmp_path / "leak", "--memory-warn", "0.3")
    assert proc.returncode == 0, proc.stderr
    warns = [ln for ln in proc.stderr.splitlines() if "resident memory" in ln]
    assert len(warns) == 1 and "past 0.3 GB: an FMU may leak" in warns[0], proc.stderr


def test_an_error_status_and_a_nan_are_named(faults, fmu_dir, tmp_path, healthy):
    out = tmp_path / "error"
    proc, _ = fly(faults("error"), fmu_dir, out)
    assert proc.returncode == 1, proc.stderr
    assert "solver failure at t = 100.1 s: step rejected" in proc.stderr
    check_partial(out, healthy, 100.1)
    out = tmp_path / "nan"
    proc, _ = fly(faults("nan"), fmu_dir, out)
    assert proc.returncode == 1, proc.stderr
    # the plant's own outputs are blamed at the point they are read, not the guidance later
    assert "co-simulation failed at t = 100.2 s:\nplant (FaultPlantNan.fmu): output h = nan, " \
        "not a finite number" in proc.stderr
    assert "sigma_deg" not in proc.stderr


def test_a_null_instance_is_bad_input(faults, fmu_dir, tmp_path):
    proc, _ = fly(faults("null"), fmu_dir, tmp_path / "null")
    assert proc.returncode == 2, proc.stderr
    assert "licence check failed" in proc.stderr


def test_sigterm_ends_a_hung_run_with_143(faults, fmu_dir, tmp_path):
    out = tmp_path / "term"
    proc = subprocess.Popen(run_cmd(faults("loop"), fmu_dir, out), start_new_session=True,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(4.0)  # the flight reaches t = 100 s in well under a second, then loops
    os.kill(proc.pid, signal.SIGTERM)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 143, err
    time.sleep(0.3)
    assert left_in_session(proc.pid) == []
    names, data = trajectory(out / "trajectory.csv")
    assert data[-1, 0] == pytest.approx(100.1)


def test_in_process_flies_without_a_child(supplier, fmu_dir, tmp_path, healthy):
    out = tmp_path / "inproc"
    proc, _ = fly(supplier[0], fmu_dir, out, "--in-process")
    assert proc.returncode == 0, proc.stderr
    names, data = trajectory(out / "trajectory.csv")
    np.testing.assert_array_equal(data, healthy[1])


def test_a_crash_on_the_python_loop_is_named_too(faults, fmu_dir, tmp_path, healthy):
    """With the pythonfmu guidance the flight runs on the Python loop, which writes the
    same shared rows and says which component it steps: the same line, the same rows."""
    out = tmp_path / "python-loop"
    plant = faults("segv")
    cmd = [a if a != "native" else "python" for a in run_cmd(plant, fmu_dir, out)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 1, proc.stderr
    line = one_error_line(proc.stderr)
    assert f"plant FMU {plant.name} died with SIGSEGV at t ≈ 100.1 s" in line
    names, data = trajectory(out / "trajectory.csv")
    assert data[-1, 0] == pytest.approx(100.1)
    assert len(data) == 1002
