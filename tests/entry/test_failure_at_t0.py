"""A failure at t = 0 is a failure like any other, on the entry pair's run paths too: the
error lines, the run's folder with a summary.json that says it failed and the (empty)
trajectory, exit code 1; never an internal error and no folder missing (issue 30)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from entry_cosim.cli.main import run_cli

ROOT = Path(__file__).resolve().parents[2]
EXIT_FAILED = 1


def _assert_failed_at_t0(out: Path, err: str) -> None:
    assert "non-finite output at t = 0.0 s: drag_acc = inf" in err
    assert "internal error" not in err and "Traceback" not in err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "failed" and summary["communication_steps"] == 0
    assert "drag_acc = inf" in summary["error"]
    lines = (out / "trajectory.csv").read_text().splitlines()
    assert len(lines) == 1 and lines[0].startswith("time [s],plant.")  # the header only


@pytest.mark.fmu
def test_the_native_pair_failing_at_its_first_get_writes_a_failed_run(
        fmu_dir, native_plant_fmu, native_guidance_fmu, tmp_path, capsys):
    """A surface density so absurd that the plant's first outputs are infinite."""
    out = tmp_path / "out"
    code = run_cli(["run", "--fmu-dir", str(fmu_dir), "--fmus", "native", "--out", str(out),
                    "--set", "plant.density_surface=1e308"])
    assert code == EXIT_FAILED
    _assert_failed_at_t0(out, capsys.readouterr().err)


@pytest.mark.fmu
def test_a_mapped_plant_failing_at_its_first_get_writes_a_failed_run(
        fmu_dir, native_plant_fmu, tmp_path, capsys):
    """The same through a mapping (--plant with --plant-mapping)."""
    out = tmp_path / "out"
    code = run_cli(["run", "--fmu-dir", str(fmu_dir), "--plant", str(native_plant_fmu),
                    "--plant-mapping", str(ROOT / "examples" / "EntryPlantC.mapping.toml"),
                    "--out", str(out), "--set", "plant.density_surface=1e308"])
    assert code == EXIT_FAILED
    _assert_failed_at_t0(out, capsys.readouterr().err)
