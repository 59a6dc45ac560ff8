"""The FMUs themselves: they validate, declare what the interface tables say, and carry units."""

from __future__ import annotations

import dataclasses
import math
import zipfile
from xml.etree import ElementTree as ET

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from entry_cosim.controller import GuidanceGains
from entry_cosim.fmu_src.contract import interface
from entry_cosim.plant import PlantParameters

from ..oracles import paper_reference as pr

pytestmark = pytest.mark.fmu


@pytest.mark.parametrize("name", ["EntryPlant", "DragGuidance"])
def test_fmu_validates_clean(fmu_dir, name):
    problems = validate_fmu(str(fmu_dir / f"{name}.fmu"))
    assert problems == []


@pytest.mark.parametrize("name,table", [("EntryPlant", interface.PLANT_VARIABLES),
                                        ("DragGuidance", interface.GUIDANCE_VARIABLES)])
def test_model_description_follows_the_table(fmu_dir, name, table):
    md = read_model_description(str(fmu_dir / f"{name}.fmu"))
    assert md.fmiVersion == "2.0" and md.coSimulation is not None
    assert md.coSimulation.modelIdentifier == name
    got = {v.name: v for v in md.modelVariables}
    assert list(got) == [v.name for v in table]
    units = {u.name for u in md.unitDefinitions}
    for var in table:
        v = got[var.name]
        assert v.causality == var.causality, var.name
        assert v.type == var.kind, var.name
        assert v.description == var.description, var.name
        if var.kind == "Real":
            assert v.unit == var.unit and var.unit in units, var.name
        if var.causality in ("parameter", "input"):
            if var.kind == "Real":  # pythonfmu writes 16 significant digits, not repr():
                # -0.2513274122871835 for -0.25132741228718347 (a difference of 1 ulp)
                assert float(v.start) == pytest.approx(float(var.start), rel=1e-15), var.name
            elif var.kind == "Integer":
                assert int(v.start) == int(var.start), var.name
            elif var.kind == "Boolean":
                assert v.start in ("true", "false") and (v.start == "true") == bool(var.start)
            else:
                assert v.start == str(var.start), var.name
    assert float(md.defaultExperiment.stepSize) == 0.1  # a string in newer fmpy, a float in 0.3.20
    assert float(md.defaultExperiment.startTime) == 0.0


def test_output_dependencies_state_the_feedthrough(fmu_dir):
    """The plant has no direct feedthrough (so Gauss-Seidel can order plant first); every
    guidance output depends on its inputs."""
    for name, expected_dep in (("EntryPlant", False), ("DragGuidance", True)):
        with zipfile.ZipFile(fmu_dir / f"{name}.fmu") as z:
            root = ET.fromstring(z.read("modelDescription.xml"))
        outs = root.find("ModelStructure/Outputs")
        deps = {u.get("dependencies") for u in outs}
        assert (deps != {""}) == expected_dep, (name, deps)
        # InitialUnknowns: exactly the outputs (calculated from the parameters)
        initial = root.find("ModelStructure/InitialUnknowns")
        assert [u.get("index") for u in initial] == [u.get("index") for u in outs], name


def test_start_values_are_the_papers(fmu_dir):
    """The built FMUs start with the paper's vehicle, entry state (Table 1) and gains
    (Section 4), written in tests/oracles/paper_reference.py."""
    def starts(name):
        md = read_model_description(str(fmu_dir / f"{name}.fmu"))
        return {v.name: v.start for v in md.modelVariables if v.causality == "parameter"}

    plant, guidance = starts("EntryPlant"), starts("DragGuidance")
    t1 = pr.TABLE_1
    paper = {"reference_area": pr.AREA, "mass": pr.MASS, "lift_to_drag": pr.L_OVER_D,
             "ballistic_coefficient": pr.BALLISTIC, "initial_altitude": t1["h0_m"],
             "initial_velocity": t1["v0_mps"], "trigger_velocity": t1["vf_mps"],
             "initial_flight_path_angle": math.radians(t1["gamma0_deg"]),
             "initial_longitude": math.radians(t1["lon0_deg"]),
             "initial_latitude": math.radians(t1["lat0_deg"]),
             "initial_heading": math.radians(90.0),  # due east: the flight ends on the equator
             "planet_radius": pr.R0, "mu": pr.MU, "density_surface": pr.RHO0,
             "scale_height": pr.HS, "mass_factor": 1.0, "density_factor": 1.0,
             "cl_factor": 1.0, "cd_factor": 1.0}
    for name, value in paper.items():
        assert float(plant[name]) == pytest.approx(value, rel=1e-15, abs=1e-300), name
    for name, value in pr.PAPER_GAINS.items():
        assert float(guidance[name]) == value, name
    assert guidance["drag_rate_source"] == "observer"


def test_table_start_values_are_the_numerics_defaults():
    """One source of truth: the FMU start values equal the dataclass defaults."""
    plant = {v.name: v.start for v in interface.PLANT_VARIABLES if v.causality == "parameter"}
    assert plant == dataclasses.asdict(PlantParameters())
    gains = {v.name: v.start for v in interface.GUIDANCE_VARIABLES if v.name in
             {f.name for f in dataclasses.fields(GuidanceGains)}}
    assert gains == dataclasses.asdict(GuidanceGains())


def test_every_unit_in_the_tables_is_defined():
    for var in interface.PLANT_VARIABLES + interface.GUIDANCE_VARIABLES:
        if var.kind == "Real":
            assert var.unit in interface.UNITS, var.name


def test_bundles_have_names_unique_to_fmu_and_content(fmu_dir):
    """Every pythonfmu FMU shares one sys.modules: the bundled packages must not collide."""
    from entry_cosim.fmu_src.python_fmus.build import SPECS, bundle_name

    names = [bundle_name(s) for s in SPECS]
    assert len(set(names)) == 2
    for spec, bundle in zip(SPECS, names):
        with zipfile.ZipFile(fmu_dir / f"{spec.name}.fmu") as z:
            files = z.namelist()
            assert z.read("resources/slavemodule.txt").decode() == f"{bundle}_slave"
        assert f"resources/{bundle}/interface.py" in files
        assert not any(f.startswith("resources/plant/") or f.startswith("resources/controller/")
                       for f in files)
    with zipfile.ZipFile(fmu_dir / "DragGuidance.fmu") as z:
        files = z.namelist()
    assert any(f.endswith("data/reference_trajectory.csv") for f in files)
    assert not any(f.endswith("reference_design.py") for f in files)


def test_stale_fmu_is_detected(fmu_dir, tmp_path):
    from entry_cosim.entry.system import fmu_is_current
    from entry_cosim.fmu_src.python_fmus.build import SPECS

    plant = SPECS[0]
    assert fmu_is_current(fmu_dir / "EntryPlant.fmu", plant)
    assert not fmu_is_current(fmu_dir / "DragGuidance.fmu", plant)
    assert not fmu_is_current(tmp_path / "missing.fmu", plant)


def test_plant_numerics_publish_exactly_the_fmu_outputs():
    from entry_cosim.plant import EntryFlight

    outputs = {v.name for v in interface.PLANT_VARIABLES if v.causality == "output"}
    assert set(EntryFlight(PlantParameters()).outputs()) == outputs
