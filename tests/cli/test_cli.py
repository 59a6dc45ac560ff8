"""The command line as a user drives it: files written, figures, exit codes."""

from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from entry_cosim.cli.main import EXIT_OK, run_cli

from ..oracles import paper_reference as pr

ROOT = Path(__file__).resolve().parents[2]
SUMMARY_KEYS = ("downrange_error_km", "altitude_error_km", "final_time_s", "final_velocity_mps",
                "termination", "comm_step_s", "scheme", "drag_error_rms",
                "drag_rate_estimate_error_rms")
FIGURES = ("drag.png", "altitude.png", "velocity.png", "bank_fpa.png", "downrange.png",
           "drag_rate.png", "ground_track.png", "lateral.png")

pytestmark = pytest.mark.fmu


def test_run_writes_trajectory_summary_and_figures(fmu_dir, tmp_path, capsys):
    out = tmp_path / "run"
    code = run_cli(["run", "--fmu-dir", str(fmu_dir), "--out", str(out), "--comm-step", "0.5",
                    "--plot"])
    printed = capsys.readouterr().out
    assert code == EXIT_OK
    assert "downrange_error_km" in printed and "paper's downrange error" in printed
    summary = json.loads((out / "summary.json").read_text())
    for key in SUMMARY_KEYS:
        assert key in summary, key
    assert summary["termination"] == "velocity-trigger"
    assert summary["comm_step_s"] == 0.5 and summary["scheme"] == "gauss-seidel"
    with open(out / "trajectory.csv") as fh:
        rows = list(csv.reader(fh))
    header = rows[0]
    assert header[0] == "time [s]"
    assert "plant.altitude [m]" in header and "controller.bank_angle [rad]" in header
    assert "plant.drag_accel [m/s2]" in header
    # the lateral figures say what they were drawn without (a guidance without lateral logic)
    absent = [c for c in ("controller.target_offset", "controller.lateral_corridor")
              if not any(h.startswith(c + " ") for h in header)]
    note = f"figure lateral.png drawn without {', '.join(absent)}: the FMUs do not give it"
    assert (note in printed) == bool(absent)
    assert "miss_km" in printed
    assert len(rows) - 1 == summary["communication_steps"] + 1  # one row per point
    times = [float(r[0]) for r in rows[1:]]
    assert times[:3] == [0.0, 0.5, 1.0]
    for name in FIGURES:
        assert (out / name).stat().st_size > 10_000, name  # a real PNG, not an empty file
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_set_drag_rate_source_is_the_same_as_the_flag(fmu_dir, tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    assert run_cli(["run", "--fmu-dir", str(fmu_dir), "--out", str(a), "--comm-step", "1",
                    "--drag-rate", "measured"]) == EXIT_OK
    assert run_cli(["run", "--fmu-dir", str(fmu_dir), "--out", str(b), "--comm-step", "1",
                    "--set", "controller.drag_rate_source=measured"]) == EXIT_OK
    sa = json.loads((a / "summary.json").read_text())
    sb = json.loads((b / "summary.json").read_text())
    assert sa["drag_rate_source"] == sb["drag_rate_source"] == "measured"
    assert sa["downrange_error_km"] == sb["downrange_error_km"]


def test_set_changes_the_flight(fmu_dir, tmp_path):
    base, disp = tmp_path / "base", tmp_path / "disp"
    run_cli(["run", "--fmu-dir", str(fmu_dir), "--out", str(base), "--comm-step", "1"])
    run_cli(["run", "--fmu-dir", str(fmu_dir), "--out", str(disp), "--comm-step", "1",
             "--set", "plant.density_factor=1.1", "--set", "plant.cd_factor=0.9"])
    s0 = json.loads((base / "summary.json").read_text())
    s1 = json.loads((disp / "summary.json").read_text())
    assert s1["parameters"]["plant"] == {"density_factor": 1.1, "cd_factor": 0.9}
    # the values: the loop written from the paper's equations (measured agreement ~1 um)
    for s, veh in ((s0, pr.Vehicle()), (s1, pr.Vehicle(density_factor=1.1, cd_factor=0.9))):
        ref = pr.closed_loop(veh, h=1.0)
        assert s["downrange_error_km"] * 1e3 == pytest.approx(
            ref.downrange - pr.TARGET_DOWNRANGE_M, abs=1.5e-5)
    assert abs(s1["downrange_error_km"] - s0["downrange_error_km"]) > 1.0


def test_swapped_fmus_are_used(fmu_dir, tmp_path):
    """--plant/--controller take FMU files from anywhere (here: copies of ours)."""
    import shutil

    other = tmp_path / "elsewhere"
    other.mkdir()
    shutil.copy(fmu_dir / "EntryPlant.fmu", other / "ThirdPartyPlant.fmu")
    out = tmp_path / "out"
    code = run_cli(["run", "--fmu-dir", str(fmu_dir), "--plant", str(other / "ThirdPartyPlant.fmu"),
                    "--out", str(out), "--comm-step", "1", "--set", "plant.mass=990"])
    assert code == EXIT_OK
    summary = json.loads((out / "summary.json").read_text())
    assert summary["plant_fmu"].endswith("ThirdPartyPlant.fmu")


@pytest.mark.slow
def test_cli_exit_code_is_true_three_times_in_a_row(fmu_dir, tmp_path):
    """pythonfmu can abort the interpreter at exit (code 134) after correct results; the CLI
    must end with its own code every time."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    for i in range(3):
        proc = subprocess.run([sys.executable, "-m", "entry_cosim.cli.main", "run", "--fmu-dir",
                               str(fmu_dir), "--out", str(tmp_path / f"r{i}"), "--comm-step", "1"],
                              capture_output=True, text=True, env=env, cwd=tmp_path, timeout=300)
        assert proc.returncode == 0, proc.stderr
        assert "velocity-trigger" in proc.stdout
    bad = subprocess.run([sys.executable, "-m", "entry_cosim.cli.main", "run", "--comm-step", "0"],
                         capture_output=True, text=True, env=env, cwd=tmp_path, timeout=300)
    assert bad.returncode == 2 and "--comm-step" in bad.stderr


def test_build_command_writes_both_fmus(tmp_path, capsys):
    """Both pythonfmu FMUs, and the native C FMUs (FMI 2.0 next to them, FMI 3.0 in fmi3/)
    compiled by the system compiler."""
    out = tmp_path / "fmu"
    assert run_cli(["build", "--out", str(out)]) == EXIT_OK
    assert sorted(p.name for p in out.glob("*.fmu")) == ["DragGuidance.fmu", "DragGuidanceC.fmu",
                                                         "EntryPlant.fmu", "EntryPlantC.fmu"]
    assert sorted(p.name for p in (out / "fmi3").glob("*.fmu")) == ["DragGuidanceC.fmu",
                                                                    "EntryPlantC.fmu"]


def test_interface_doc_is_current():
    from entry_cosim.fmu_src.contract.docs import main

    assert main(["--check"]) == 0, "docs/interface.md is stale: run python -m entry_cosim.fmu_src.contract.docs"


def test_reference_command_writes_the_table_or_says_why_not(tmp_path, capsys, monkeypatch):
    """`entry-cosim reference`: a table that meets the design's 1 mm rule (exit 0); a folder
    as --out is refused in one line (exit 2); a design that cannot converge says so in one
    line naming the targets and the last end errors (exit 1), no traceback."""
    from entry_cosim.controller import reference_design as rd
    from entry_cosim.controller.reference import ReferenceProfile

    out = tmp_path / "ref.csv"
    assert run_cli(["reference", "--out", str(out)]) == EXIT_OK
    meta = ReferenceProfile.load(out).meta
    assert abs(float(meta["end_downrange_error_m"])) < rd.END_TOLERANCE
    assert abs(float(meta["end_altitude_error_m"])) < rd.END_TOLERANCE
    capsys.readouterr()
    assert run_cli(["reference", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "is a folder" in err and "Traceback" not in err and err.count("\n") == 1
    targets = rd.ReferenceTargets
    monkeypatch.setattr(rd, "ReferenceTargets", lambda: targets(downrange=5000.0e3))
    assert run_cli(["reference", "--out", str(tmp_path / "never.csv")]) == 1
    err = capsys.readouterr().err
    assert err.startswith("entry-cosim reference: error: reference design did not converge")
    assert "downrange 5000000.000 m" in err and "last end errors" in err
    assert "Traceback" not in err and not (tmp_path / "never.csv").exists()


def test_export_fmu_without_fmpys_container_says_what_it_needs(tmp_path, capsys, monkeypatch):
    """fmpy < 0.3.28 has no container FMU: export-fmu says which fmpy it needs (exit 1)."""
    import sys

    for name in ("fmpy.container_fmu", "fmpy.container_fmu.cli", "fmpy.container_fmu.config"):
        monkeypatch.setitem(sys.modules, name, None)  # importing it raises ImportError
    assert run_cli(["export-fmu", str(tmp_path / "loop.fmu"), "--fmu-dir",
                    str(tmp_path / "fmu")]) == 1
    err = capsys.readouterr().err
    assert "fmpy >= 0.3.28" in err and "Traceback" not in err
    assert not (tmp_path / "loop.fmu").exists()


def test_every_option_is_defined_once():
    """Each flag has one definition across the CLI's modules: an OPTIONS entry or one
    add_argument/own call. A command that defines --scheme or --set again fails this."""
    import ast

    from entry_cosim.cli.options import OPTIONS

    defined = list(OPTIONS)
    for path in [*sorted((ROOT / "cosim" / "cli").glob("*.py")),
                 ROOT / "cosim" / "entry" / "export_fmu.py"]:
        for node in ast.walk(ast.parse(path.read_text())):
            func = getattr(node, "func", None)
            if isinstance(node, ast.Call) and getattr(func, "attr", getattr(func, "id", "")) in (
                    "add_argument", "own"):
                defined += [a.value for a in node.args if isinstance(a, ast.Constant)
                            and str(a.value).startswith("--")]
    twice = sorted({f for f in defined if defined.count(f) > 1})
    assert twice == [], twice
    assert {"--scheme", "--stop-time", "--plant", "--set", "--plant-interface",
            "--me-rtol", "--plot"} <= set(defined)  # the walk sees every kind of definition


@pytest.mark.parametrize("forms", [
    ("controller.range_update=1", "plant.density_factor=+1.1", "plant.trigger_velocity=5.03e2"),
    ("controller.range_update=TRUE", "plant.density_factor=11E-1", "plant.trigger_velocity=503."),
])
def test_set_takes_every_lexical_form_of_a_boolean_and_a_number(fmu_dir, tmp_path, forms):
    """--set with 1 or TRUE for a Boolean and numbers with a sign, an exponent or a
    trailing point: the same flight, and the same parameters in the summary, as the plain
    forms true, 1.1 and 503 (native pair, h = 1 s)."""
    plain = ("controller.range_update=true", "plant.density_factor=1.1",
             "plant.trigger_velocity=503")
    out = {}
    for name, sets in (("plain", plain), ("forms", forms)):
        args = ["run", "--fmus", "native", "--fmu-dir", str(fmu_dir), "--comm-step", "1",
                "--out", str(tmp_path / name)]
        for s in sets:
            args += ["--set", s]
        assert run_cli(args) == EXIT_OK
        out[name] = json.loads((tmp_path / name / "summary.json").read_text())
    a, b = out["plain"], out["forms"]
    assert a["parameters"] == b["parameters"]
    assert b["parameters"]["controller"]["range_update"] is True
    assert b["parameters"]["plant"] == {"density_factor": 1.1, "trigger_velocity": 503.0}
    assert a["downrange_error_km"] == b["downrange_error_km"]
