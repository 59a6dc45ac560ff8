"""Interface check against docs/interface.md, and the master's refusal of a swapped FMU that
does not meet it (the whole list), unless a mapping covers each difference."""

from __future__ import annotations

import math
import re
import zipfile
from xml.etree import ElementTree as ET

import pytest

from entry_cosim.entry import experiment as ex
from entry_cosim.entry import fly as flight
from entry_cosim.system.contract import check_fmu, errors
from entry_cosim.cli.main import EXIT_FAILED, EXIT_OK, EXIT_USAGE, run_cli
from entry_cosim.errors import ConfigurationError
from entry_cosim.system.mapping import Mapped, Mapping, load_mapping
from tests.system.test_ssp import C_MAPPING

pytestmark = pytest.mark.fmu


def _broken_plant(src, dest):
    """EntryPlant.fmu with five contract violations in its modelDescription."""
    with zipfile.ZipFile(src) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
        members = {i.filename: z.read(i.filename) for i in z.infolist()}
    units = root.find("UnitDefinitions")
    km = ET.SubElement(units, "Unit", name="km")
    ET.SubElement(km, "BaseUnit", m="1", factor="1000.0")
    for sv in root.find("ModelVariables"):
        name = sv.get("name")
        if name == "velocity":
            sv.set("name", "speed")  # missing output
        elif name == "bank_angle":
            sv.set("causality", "parameter")  # wrong causality
            sv.set("variability", "fixed")
        elif name == "altitude":
            sv.find("Real").set("unit", "km")  # a scale the contract does not have
        elif name == "drag_accel":
            sv.find("Real").set("unit", "m/s")  # another dimension
        elif name == "termination":
            sv.remove(sv.find("Integer"))  # wrong type
            ET.SubElement(sv, "Real")
    members["modelDescription.xml"] = ET.tostring(root, encoding="UTF-8", xml_declaration=True)
    with zipfile.ZipFile(dest, "w") as z:
        for name, data in members.items():
            z.writestr(name, data)
    return dest


EXPECTED = {
    "velocity": "missing output",
    "bank_angle": "causality is parameter, must be input",
    "drag_accel": "another dimension",
}
# Not errors any more: a stop signal may be Real, and altitude in km (declared through its
# unit definition) converts by itself.
ACCEPTED = ("termination", "altitude")


def test_our_fmus_meet_the_contract(plant_fmu, controller_fmu):
    assert check_fmu(plant_fmu, "plant") == []
    assert check_fmu(controller_fmu, "controller") == []


def test_wrong_fmu_gets_the_whole_list(tmp_path, plant_fmu):
    bad = _broken_plant(plant_fmu, tmp_path / "Broken.fmu")
    found = errors(check_fmu(bad, "plant"))
    assert {f.variable for f in found} == set(EXPECTED)
    for f in found:
        assert EXPECTED[f.variable] in f.message, f
    # the refusal names both sides and both units
    (dim,) = [f for f in found if f.variable == "drag_accel"]
    assert "contract drag_accel [m/s2]" in dim.message and "drag_accel [m/s]" in dim.message
    from entry_cosim.system.contract import resolve

    mapping, _ = resolve(bad, "plant")
    assert mapping.get("altitude").gain == pytest.approx(1e-3, rel=1e-15)  # m -> km
    assert mapping.get("termination").name == "termination"


def test_master_refuses_a_wrong_fmu_with_the_whole_list(tmp_path, plant_fmu, fmu_dir):
    bad = _broken_plant(plant_fmu, tmp_path / "Broken.fmu")
    with pytest.raises(ConfigurationError) as info:
        flight.run(ex.EntryExperiment(plant_fmu=bad, fmu_dir=fmu_dir))
    text = str(info.value)
    assert "Broken.fmu does not meet the interface contract" in text
    for var, message in EXPECTED.items():
        if var != "velocity":
            assert re.search(rf"{var}: .*{re.escape(message)}", text), var
    # a signal the guidance reads and the plant lacks: refused naming both
    assert ("controller FMU DragGuidance.fmu: its input 'velocity' needs the plant's velocity, "
            "which plant FMU Broken.fmu does not provide") in text
    # the same through the CLI: exit 2, no traceback
    code = run_cli(["run", "--plant", str(bad), "--fmu-dir", str(fmu_dir),
                    "--out", str(tmp_path / "out")])
    assert code == EXIT_USAGE and not (tmp_path / "out").exists()


def test_c_plant_is_refused_without_mapping_and_accepted_with_it(native_plant_fmu):
    plain = errors(check_fmu(native_plant_fmu, "plant"))
    # the loop's signals; state_time and heading are diagnostics (notes, not errors), and
    # DragGuidance reads drag_rate only in its measured mode
    assert {f.variable for f in plain} == {
        "bank_angle", "radius", "velocity", "flight_path_angle",
        "drag_accel", "lift_accel"}
    # no stop signal and no stop_when: a warning, the flight may still end through the
    # standard's terminateSimulation
    (stop,) = [f for f in check_fmu(native_plant_fmu, "plant") if f.variable == "termination"]
    assert stop.severity == "warning" and "terminateSimulation" in stop.message
    assert errors(check_fmu(native_plant_fmu, "plant", load_mapping(C_MAPPING))) == []
    # a mapping that gives only the name converts through the declared units (deg)
    from entry_cosim.system.contract import resolve

    m = load_mapping(C_MAPPING)
    by_name = Mapping("plant", {**m.variables, "bank_angle": Mapped("bank_cmd_deg")})
    resolved, found = resolve(native_plant_fmu, "plant", by_name)
    assert errors(found) == []
    assert resolved.get("bank_angle").gain == pytest.approx(180 / math.pi, rel=1e-12)
    # an explicit gain overrides the units, and the check says so
    wrong = Mapping("plant", {**m.variables, "bank_angle": Mapped("bank_cmd_deg", 1.0,
                                                                  explicit=True)})
    found = check_fmu(native_plant_fmu, "plant", wrong)
    assert errors(found) == []
    (w,) = [f for f in found if f.severity == "warning"]
    assert w.variable == "bank_angle (as bank_cmd_deg)" and "57.29577951308232" in w.message


def test_check_command(tmp_path, plant_fmu, native_plant_fmu, capsys):
    assert run_cli(["check", str(plant_fmu), "--role", "plant"]) == EXIT_OK
    assert run_cli(["check", str(native_plant_fmu), "--role", "plant"]) == EXIT_FAILED
    out = capsys.readouterr().out
    assert "error: bank_angle: missing input" in out and "6 error(s)" in out
    assert run_cli(["check", str(native_plant_fmu), "--role", "plant", "--mapping",
                    str(C_MAPPING)]) == EXIT_OK
    bad_map = tmp_path / "m.toml"
    bad_map.write_text('role = "plant"\n[variables]\nbank = "x"\n')
    assert run_cli(["check", str(native_plant_fmu), "--role", "plant", "--mapping",
                    str(bad_map)]) == EXIT_USAGE
    assert "variables.bank: 'bank' is not a plant variable" in capsys.readouterr().err


def test_cli_runs_c_plant_through_mapping_and_ssp(tmp_path, native_plant_fmu, fmu_dir, capsys):
    """The worked example of docs/own-fmu.md: the C plant through its mapping, then as an SSP."""
    import json

    args = ["--plant", str(native_plant_fmu), "--plant-mapping", str(C_MAPPING),
            "--fmu-dir", str(fmu_dir)]
    assert run_cli(["run", *args, "--out", str(tmp_path / "a"), "--comm-step", "0.5"]) == EXIT_OK
    a = json.loads((tmp_path / "a" / "summary.json").read_text())
    assert a["termination"] == "velocity-trigger"
    ssp = tmp_path / "c.ssp"
    assert run_cli(["export-ssp", str(ssp), *args, "--set", "plant.density_factor=1.1"]) == EXIT_OK
    assert run_cli(["run", "--ssp", str(ssp), "--comm-step", "0.5", "--set",
                    "plant.density_factor=1.0", "--out", str(tmp_path / "b")]) == EXIT_OK
    b = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert b["downrange_error_km"] == pytest.approx(a["downrange_error_km"], abs=1e-6)
    assert run_cli(["run", "--ssp", str(ssp), "--comm-step", "0.5",
                    "--out", str(tmp_path / "c")]) == EXIT_OK
    c = json.loads((tmp_path / "c" / "summary.json").read_text())
    assert c["downrange_error_km"] < a["downrange_error_km"] - 1.0  # the binding acts
    header = (tmp_path / "c" / "trajectory.csv").read_text().splitlines()[0]
    assert "plant.bank_cmd_deg" not in header and "plant.speed [m/s]" in header
    assert run_cli(["run", "--ssp", str(tmp_path / "none.ssp")]) == EXIT_USAGE


def test_campaigns_and_sweeps_refuse_a_wrong_fmu_before_flying(tmp_path, plant_fmu, fmu_dir):
    from entry_cosim.studies.campaign import runner as mc
    from entry_cosim.studies.campaign.config import CampaignConfig
    from entry_cosim.studies.sweep import runner as sw

    bad = _broken_plant(plant_fmu, tmp_path / "Broken.fmu")
    base = ex.EntryExperiment(plant_fmu=bad, fmu_dir=fmu_dir)
    with pytest.raises(ConfigurationError, match="does not meet the interface contract"):
        mc.run_campaign(CampaignConfig(runs=2, base=base), tmp_path / "mc", workers=0,
                        progress=False)
    with pytest.raises(ConfigurationError, match="does not meet the interface contract"):
        sw.run_sweep(base, [sw.parse_axis("controller_period", "0.1,0.2")], tmp_path / "sw",
                     workers=0, progress=False)
    assert not (tmp_path / "mc" / "runs.csv").exists() and not (tmp_path / "sw").exists()
