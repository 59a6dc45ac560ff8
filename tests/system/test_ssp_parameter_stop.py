"""SSP keeps parameters as parameters: a stop_when on a parameter (SupplierPlant3's
`velocity <= trigger_velocity`) is written by export-ssp as a parameter reference in our
annotation, so `run --ssp S --set plant.trigger_velocity=480` ends at 480 m/s, exactly as
`run --plant ... --set plant.trigger_velocity=480` does."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path

import pytest

from entry_cosim.cli.main import EXIT_OK, run_cli
from entry_cosim.system.ssp import read_ssp

pytestmark = pytest.mark.fmu

MAPPING = Path(__file__).resolve().parents[2] / "examples" / "SupplierPlant3.mapping.toml"


def _summary(out: Path) -> dict:
    return json.loads((out / "summary.json").read_text())


def test_a_parameter_threshold_travels_in_the_ssp_and_set_moves_it(supplier3, fmu_dir,
                                                                    tmp_path):
    ssp = tmp_path / "s3.ssp"
    assert run_cli(["export-ssp", str(ssp), "--plant", str(supplier3), "--plant-mapping",
                    str(MAPPING), "--fmu-dir", str(fmu_dir)]) == EXIT_OK
    ssd = zipfile.ZipFile(ssp).read("SystemStructure.ssd").decode()
    assert 'parameter="event.v_stop"' in ssd  # the reference, not only the number
    system = read_ssp(ssp)
    try:
        sc = system.stop_condition
        assert (sc.parameter, sc.scale) == ("event.v_stop", (1.0, 0.0))
    finally:
        system.cleanup()
    ends = {}
    for label, args in (
            ("ssp", ["--ssp", str(ssp)]),
            ("ssp 480", ["--ssp", str(ssp), "--set", "plant.trigger_velocity=480"]),
            ("fmu 480", ["--plant", str(supplier3), "--plant-mapping", str(MAPPING),
                         "--fmu-dir", str(fmu_dir), "--set", "plant.trigger_velocity=480"])):
        out = tmp_path / label.replace(" ", "_")
        assert run_cli(["run", *args, "--out", str(out)]) == EXIT_OK
        ends[label] = _summary(out)
    assert ends["ssp"]["final_velocity_mps"] == pytest.approx(503.0, abs=1e-6)
    assert ends["ssp 480"]["final_velocity_mps"] == pytest.approx(480.0, abs=1e-6)
    for key in ("final_velocity_mps", "final_downrange_km", "final_altitude_km",
                "final_time_s"):
        assert ends["ssp 480"][key] == pytest.approx(ends["fmu 480"][key], rel=1e-12), key
    assert ends["ssp 480"]["final_downrange_km"] > ends["ssp"]["final_downrange_km"]
