"""Exit code 2's promise (cosim/cli.py): bad input is one line naming it, nothing run or
written; one input with several faults is that line and one indented line per fault."""

from __future__ import annotations

import pytest

from entry_cosim.cli.main import run_cli

pytestmark = pytest.mark.fmu


def test_a_plant_fmu_without_its_mapping_is_one_headline_and_its_faults(
        tmp_path, capsys, fmu_dir, native_plant_fmu):
    """`run --plant EntryPlantC.fmu` without --plant-mapping, against the pythonfmu guidance:
    the headline names the FMU, the contract and the fix; then one indented line for each
    difference (its bank input, and each guidance input it does not feed)."""
    out = tmp_path / "run"
    code = run_cli(["run", "--plant", str(native_plant_fmu), "--fmu-dir", str(fmu_dir),
                    "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2, err
    head, *faults = err.rstrip("\n").split("\n")
    assert head.startswith("entry-cosim run: error: plant FMU EntryPlantC.fmu does not meet "
                           "the interface contract")
    assert "--plant-mapping" in head
    assert faults and all(f.startswith("  ") and not f.startswith("   ") for f in faults), err
    assert any("bank_angle" in f for f in faults)
    # each guidance input EntryPlantC's names do not match (its own: V, gamma, r, ...)
    for signal in ("drag_accel", "velocity", "flight_path_angle", "radius"):
        assert any(f"'{signal}'" in f for f in faults), (signal, err)
    assert "Traceback" not in err and not out.exists()


def test_a_one_fault_input_is_one_line(tmp_path, capsys):
    assert run_cli(["run", "--comm-step", "0", "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--comm-step" in err
