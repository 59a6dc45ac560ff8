"""An FMI 3.0 supplier plant as a Modelica tool exports one (examples/suppliers/supplier_plant3.c):
structured names, km and deg through unit definitions, rad only through
declaredType="Modelica.Units.SI.Angle", value references out of list order, calculated outputs,
no stop output. Through suggest, check, the mapping's units and stop_when, and a flight against
the paper's equations (tests/oracles/paper_reference.py); with the messages and refusals that go with
it."""

from __future__ import annotations

import csv
import math
import tomllib
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from entry_cosim.studies.campaign import runner as mc
from entry_cosim.studies.campaign.config import CampaignConfig
from entry_cosim.studies.campaign.dispersions import Dispersion
from entry_cosim.entry import experiment as ex
from entry_cosim.entry import fly as flight
from entry_cosim.studies.sweep import runner as sw
from entry_cosim.system.contract import check_fmu, errors, resolve
from entry_cosim.cli.main import EXIT_OK, EXIT_USAGE, run_cli
from entry_cosim.errors import ConfigurationError, FmuLoadError
from entry_cosim.system.mapping import load_mapping, parse_mapping, resolve_entry, unit_of

from ..oracles import paper_reference as pr

pytestmark = pytest.mark.fmu

ROOT = Path(__file__).resolve().parents[2]
MAP3 = ROOT / "examples" / "SupplierPlant3.mapping.toml"
DISPERSED = {"density_factor": 1.1, "cd_factor": 0.9}
ANGLE = "Modelica.Units.SI.Angle"

# The plant mapping written by hand from the FMU's documentation (examples/suppliers/build_suppliers.py), not
# from the draft: what every line of --suggest-mapping should say.
EXPECTED = {
    "bank_angle": "bank.phi", "mass_factor": "disp.mass", "density_factor": "disp.rho",
    "cl_factor": "disp.Cl", "cd_factor": "disp.Cd", "trigger_velocity": "event.v_stop",
    "altitude": "pos.h", "radius": "pos.r", "velocity": "vel.V",
    "flight_path_angle": "vel.gamma", "heading": "heading", "longitude": "pos.lon",
    "latitude": "pos.lat", "downrange": "range.down", "density": "atm.rho",
    "drag_accel": "accel.drag", "lift_accel": "accel.lift", "drag_rate": "accel.dragRate",
}


def test_supplier_plant3_is_fmi3_as_a_modelica_tool_writes_it(supplier3):
    assert validate_fmu(str(supplier3)) == []
    md = read_model_description(str(supplier3))
    assert md.fmiVersion == "3.0" and md.defaultExperiment.stepSize == "0.05"
    v = {x.name: x for x in md.modelVariables}
    for name in ("pos.lon", "pos.lat", "heading"):  # fmpy: no unit, the declared type's rad
        assert v[name].unit is None and v[name].declaredType.name == ANGLE
        assert v[name].declaredType.unit == "rad" and unit_of(v[name]) == "rad"
    assert unit_of(v["pos.h"]) == "km" and unit_of(v["disp.Cd"]) == ""
    outputs = [x for x in md.modelVariables if x.causality == "output"]
    assert all(x.initial == "calculated" and x.start is None for x in outputs)
    assert {x.type for x in md.modelVariables} == {"Float64"}  # no stop output of any type
    vrs = [x.valueReference for x in md.modelVariables]
    assert vrs != sorted(vrs)


def test_suggest_maps_every_line_of_the_fmi3_supplier(supplier3, tmp_path):
    """Measured: 18 of 18 draft lines equal the hand-written mapping. Before FMI 3.0 types
    compared by kind: none mapped; with kinds only: 14 lines as written (17 names right, the
    three angles drafted with a gain to fill in); with declaredType units too: 17 (disp.mass
    taken for the contract's mass [kg]); with a unitless variable a weaker candidate for a
    dimensional contract variable: 18."""
    from entry_cosim.system.suggest import render

    text, guesses = render(supplier3, "plant")
    draft = tomllib.loads(text)["variables"]
    right = sum(draft.get(k) == name for k, name in EXPECTED.items())
    assert (right, len(draft)) == (len(EXPECTED), len(EXPECTED))
    assert "# not mapped:" not in text
    # no stop output: the draft proposes the condition on the FMU's own stop parameter
    assert '# stop_when = "velocity <= trigger_velocity"' in text
    assert "heading = \"heading\"   # rad from its declared type Modelica.Units.SI.Angle" in text
    assert guesses == len(EXPECTED)  # 17 guesses and the commented stop_when
    out = tmp_path / "draft.toml"
    assert run_cli(["check", str(supplier3), "--role", "plant", "--suggest-mapping",
                    str(out)]) == EXIT_OK
    assert tomllib.loads(out.read_text())["variables"] == EXPECTED
    # the shipped example is that draft, every guess checked, stop_when uncommented
    assert {k: m.name for k, m in load_mapping(MAP3).variables.items()} == EXPECTED


def test_suggest_on_fmi3_maps_what_it_maps_on_fmi2(native_plant_fmu, native_fmi3,
                                                   native_guidance_fmu):
    """Our C FMUs built as FMI 2.0 and 3.0 (Real/Float64, Integer/Int32): the same drafts."""
    from entry_cosim.system.suggest import render

    for fmi2, fmi3, role in ((native_plant_fmu, native_fmi3["plant"], "plant"),
                             (native_guidance_fmu, native_fmi3["controller"], "controller")):
        a, b = (tomllib.loads(render(p, role)[0]) for p in (fmi2, fmi3))
        assert a == b and len(a["variables"]) > 30


def test_units_from_unit_definitions_and_declared_types_by_hand(supplier3):
    """FMU value = gain * SI value: km -> 1e-3, deg -> 180/pi (BaseUnit factor pi/180), and the
    declared type's rad -> 1, none of it explicit."""
    resolved, found = resolve(supplier3, "plant", load_mapping(MAP3))
    assert errors(found) == []
    g = {k: m.gain for k, m in resolved.variables.items()}
    for key in ("altitude", "downrange"):
        assert g[key] == pytest.approx(1e-3, rel=1e-15)
    for key in ("flight_path_angle", "bank_angle"):
        assert g[key] == pytest.approx(180.0 / math.pi, rel=1e-15)
    for key in ("heading", "longitude", "latitude", "velocity", "radius", "density"):
        assert g[key] == 1.0
    assert not any(m.is_explicit for m in resolved.variables.values())


FMI2_MD = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{0}" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="M"/>
  <UnitDefinitions>
    <Unit name="deg"><BaseUnit rad="1" factor="0.017453292519943295"/></Unit>
    <Unit name="km_above_r0"><BaseUnit m="1" factor="1000" offset="3397000"/></Unit>
    <Unit name="km"><BaseUnit m="1" factor="1000"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Angle_deg"><Real quantity="Angle" unit="deg"/></SimpleType>
    <SimpleType name="Radius"><Real unit="km_above_r0"/></SimpleType>
  </TypeDefinitions>
  <ModelVariables>
    <ScalarVariable name="psi" valueReference="0" causality="output" initial="calculated">
      <Real declaredType="Angle_deg"/></ScalarVariable>
    <ScalarVariable name="rr" valueReference="1" causality="output" initial="calculated">
      <Real declaredType="Radius"/></ScalarVariable>
    <ScalarVariable name="gam" valueReference="2" causality="output" initial="calculated">
      <Real declaredType="Angle_deg" unit="km"/></ScalarVariable>
    <ScalarVariable name="heading" valueReference="3" causality="output" initial="calculated">
      <Real/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="1"/><Unknown index="2"/><Unknown index="3"/>
    <Unknown index="4"/>
  </Outputs></ModelStructure>
</fmiModelDescription>
"""


def test_fmi2_simple_type_units_convert_with_factor_and_offset(tmp_path):
    """FMI 2.0 TypeDefinitions: fmpy gives the SimpleType as declaredType; its unit converts
    like the variable's own, BaseUnit factor and offset (deg: gain 180/pi; a radius in km
    above r0 = 3397 km: SI = 1000 x + 3397000, so x = 1e-3 SI - 3397). A variable's own unit
    wins over its type's (gam in km is another dimension than an angle)."""
    from entry_cosim.system.mapping import Mapped

    xml = tmp_path / "modelDescription.xml"
    xml.write_text(FMI2_MD)
    md = read_model_description(str(xml), validate=False)
    v = {x.name: x for x in md.modelVariables}
    assert v["psi"].unit is None and v["psi"].declaredType.unit == "deg"
    m, problem, _ = resolve_entry("plant", "heading", Mapped("psi"), md, v["psi"])
    assert problem is None and m.gain == pytest.approx(180.0 / math.pi, rel=1e-15)
    assert m.offset == 0.0
    m, problem, _ = resolve_entry("plant", "radius", Mapped("rr"), md, v["rr"])
    assert problem is None and not m.is_explicit
    assert (m.gain, m.offset) == pytest.approx((1e-3, -3397.0), rel=1e-15)
    # no unit at all: a mapping entry by name is refused (docs/own-fmu.md), even under the contract's
    # own name; a contract name the mapping leaves alone keeps the contract's unit
    _, problem, _ = resolve_entry("plant", "heading", Mapped("heading"), md, v["heading"])
    assert "contract heading [rad] and heading [no unit]: the FMU declares no unit" in problem
    m, problem, note = resolve_entry("plant", "heading", Mapped("heading"), md, v["heading"],
                                     listed=False)
    assert problem is None and m.gain == 1.0 and "not in the mapping: taken as rad" in note
    assert unit_of(v["gam"]) == "km"
    _, problem, _ = resolve_entry("plant", "flight_path_angle", Mapped("gam"), md, v["gam"])
    assert "another dimension" in problem


def test_dispersed_case_against_the_papers_equations_units_only_from_definitions(
        supplier3, fmu_dir):
    """Density x1.1, C_D x0.9, observer, h = 0.1 s, our guidance, the mapping naming only
    names (no gain anywhere), stop_when on the FMU's own stop parameter: against
    tests/oracles/paper_reference.py (DOP853 at rtol 1e-12, the crossing located exactly). Measured:
    1.03 mm downrange, 1.43 mm altitude, 6 us in time: the master's linear interpolation of
    the end within one communication step; the FMU's RK4 at 0.05 s adds nanometres."""
    r = flight.run(ex.EntryExperiment(fmu_dir=fmu_dir, comm_step=0.1, plant_fmu=supplier3,
                                  plant_mapping=MAP3, plant_parameters=DISPERSED))
    s = r.summary
    ref = pr.closed_loop(pr.Vehicle(**DISPERSED), h=0.1)
    assert s["termination"] == "velocity-trigger"
    assert s["end_located_by"] == "communication-point"
    assert s["stop"] == "plant.velocity <= trigger_velocity"
    assert s["communication_steps"] == ref.samples
    assert s["final_velocity_mps"] == pytest.approx(503.0, abs=1e-9)
    assert abs(s["final_downrange_km"] * 1e3 - ref.downrange) < 2e-3
    assert abs(s["final_altitude_km"] * 1e3 - ref.altitude) < 3e-3
    assert abs(s["final_time_s"] - ref.time) < 1.5e-5
    # the angles in rad (declared type), the flight-path angle from deg, altitude from km
    res = r.result
    # (measured 1e-12 rad, 3e-10 rad, 1.4e-10 rad, 6e-8 rad: at the interpolated end)
    for col, i, tol in (("plant.heading", 5, 1e-10), ("plant.longitude", 1, 2e-9),
                        ("plant.latitude", 2, 1e-9), ("plant.flight_path_angle", 4, 5e-7)):
        assert abs(res.final(col) - ref.state[i]) < tol, col
    assert res.final("plant.altitude") == pytest.approx(res.final("plant.pos.h") * 1e3,
                                                       rel=1e-12)
    assert r.units["plant.heading"] == "rad"  # the CSV's unit, from the declared type


def test_stop_when_follows_the_parameter_set_for_the_run(supplier3, fmu_dir, tmp_path):
    """--set plant.trigger_velocity=480: the flight ends at 480 m/s, against the paper's
    equations with a 480 m/s trigger (measured 1.4 mm downrange); the same through a sweep
    and a campaign dispersing it."""
    base = dict(fmu_dir=fmu_dir, plant_fmu=supplier3, plant_mapping=MAP3)
    r = flight.run(ex.EntryExperiment(**base, comm_step=0.1,
                                  plant_parameters={**DISPERSED, "trigger_velocity": 480.0}))
    ref = pr.closed_loop(pr.Vehicle(**DISPERSED, trigger_velocity=480.0), h=0.1)
    assert r.summary["final_velocity_mps"] == pytest.approx(480.0, abs=1e-9)
    assert abs(r.summary["final_downrange_km"] * 1e3 - ref.downrange) < 2e-3
    assert r.warnings == []
    # by its FMU name too (FMU units: m/s)
    r2 = flight.run(ex.EntryExperiment(**base, comm_step=0.1, plant_parameters={
        **DISPERSED, "event.v_stop": 480.0}))
    assert r2.summary["final_downrange_km"] == r.summary["final_downrange_km"]
    res = sw.run_sweep(ex.EntryExperiment(**base, comm_step=1.0),
                       [sw.parse_axis("plant.trigger_velocity", "470,503")], tmp_path / "sw",
                       workers=0, progress=False, plots=False)
    for row in res.rows:
        one = flight.run(ex.EntryExperiment(**base, comm_step=1.0, plant_parameters={
            "trigger_velocity": row["plant.trigger_velocity"]})).summary
        assert row["final_time_s"] == one["final_time_s"]
    assert len({row["final_time_s"] for row in res.rows}) == 2
    cfg = CampaignConfig(runs=2, seed=5, floor=False, dispersions=(
        Dispersion("plant.trigger_velocity", "uniform", 460.0, 500.0),),
        base=ex.EntryExperiment(**base, comm_step=1.0))
    out = mc.run_campaign(cfg, tmp_path / "mc", workers=0, progress=False, plots=False)
    with open(tmp_path / "mc" / "runs.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["status"] for r in rows] == ["ok", "ok"] and out.rows
    for row in rows:
        assert float(row["final_velocity_mps"]) == pytest.approx(
            float(row["plant.trigger_velocity"]), abs=1e-9)


def test_a_fixed_stop_when_against_a_set_trigger_is_one_warning(supplier3, fmu_dir):
    fixed = parse_mapping({**tomllib.loads(MAP3.read_text()),
                           "stop_when": "velocity <= 503"}, "fixed")
    r = flight.run(ex.EntryExperiment(fmu_dir=fmu_dir, comm_step=1.0, plant_fmu=supplier3,
                                  plant_mapping=fixed,
                                  plant_parameters={"trigger_velocity": 480.0}))
    (w,) = r.warnings
    assert "\n" not in w and "fixed 503 m/s" in w and "trigger_velocity is set to 480" in w
    assert 'stop_when = "velocity <= trigger_velocity"' in w
    assert r.summary["final_velocity_mps"] == pytest.approx(503.0, abs=1e-9)
    same = flight.run(ex.EntryExperiment(fmu_dir=fmu_dir, comm_step=1.0, plant_fmu=supplier3,
                                     plant_mapping=fixed,
                                     plant_parameters={"trigger_velocity": 503.0}))
    assert same.warnings == []


# -- messages ------------------------------------------------------------------------------


def test_stop_when_naming_the_fmus_variable_says_the_contracts_name():
    with pytest.raises(ConfigurationError) as info:
        parse_mapping({"role": "plant", "stop_when": "speed <= 503",
                       "variables": {"velocity": "speed"}}, "m")
    msg = str(info.value)
    assert "'speed' is the FMU's name, the contract's is 'velocity'" in msg
    assert 'stop_when = "velocity <= 503"' in msg
    with pytest.raises(ConfigurationError, match=r"\(did you mean 'velocity'\?\)"):
        parse_mapping({"role": "plant", "stop_when": "velocty <= 503"}, "m")
    with pytest.raises(ConfigurationError, match=r"did you mean 'trigger_velocity'"):
        parse_mapping({"role": "plant", "stop_when": "velocity <= triger_velocity"}, "m")
    # the parameter by the FMU's name through the mapping: the contract's parameter
    m = parse_mapping({"role": "plant", "stop_when": "velocity <= event.v_stop",
                       "variables": {"trigger_velocity": "event.v_stop"}}, "m")
    assert (m.stop_when.parameter, m.stop_when.threshold) == ("trigger_velocity", None)
    assert str(m.stop_when) == "velocity <= trigger_velocity"
    with pytest.raises(ConfigurationError, match=r"'velocty' is not a plant variable of the "
                       r"contract \(docs/interface.md\) \(did you mean 'velocity' or"):
        parse_mapping({"role": "plant", "variables": {"velocty": "vel.V"}}, "m")


def test_a_typo_in_the_mapping_says_the_fmu_lacks_it_and_suggests_its_name(supplier3,
                                                                            supplier):
    data = tomllib.loads(MAP3.read_text())
    data["variables"]["velocity"] = "vel.v"
    (f,) = [f for f in errors(check_fmu(supplier3, "plant", parse_mapping(data, "typo")))
            if f.variable.startswith("velocity")]
    assert f.message.startswith("the FMU has no 'vel.v' (did you mean 'vel.V'?)")
    assert "missing output (Float64, m/s)" in f.message  # FMI 3.0: the FMU's type name
    # the case on the FMI 2.0 supplier: velocity = "sped" for its V... and speed
    fmi2 = tomllib.loads((ROOT / "examples" / "SupplierPlant.mapping.toml").read_text())
    fmi2["variables"]["velocity"] = "VV"
    (f,) = [f for f in errors(check_fmu(supplier[0], "plant", parse_mapping(fmi2, "typo")))
            if f.variable.startswith("velocity")]
    assert "the FMU has no 'VV' (did you mean 'V'?)" in f.message
    assert "missing output (Real, m/s)" in f.message  # FMI 2.0: Real


def test_stop_when_on_a_parameter_the_fmu_lacks_is_an_error_naming_it(supplier3):
    data = tomllib.loads(MAP3.read_text())
    data["variables"]["trigger_velocity"] = "event.v_stp"
    found = errors(check_fmu(supplier3, "plant", parse_mapping(data, "m")))
    assert [f.message for f in found] == [
        "the FMU has no parameter 'event.v_stp' for trigger_velocity (did you mean "
        "'event.v_stop'?)"]


def test_type_mismatch_names_the_fmus_type_and_the_contracts(native_fmi3):
    m = parse_mapping({"role": "plant", "variables": {"velocity": "flight_end",
                                                      "termination": "velocity"}}, "m")
    found = errors(check_fmu(native_fmi3["plant"], "plant", m))
    (f,) = [f for f in found if f.variable.startswith("velocity")]
    assert f.message == "type is Int32, must be Float64 (the contract's Real)"


# -- refusals --------------------------------------------------------------------------------


def _other_platform(src: Path, dst: Path, folder: str) -> Path:
    with zipfile.ZipFile(src) as a, zipfile.ZipFile(dst, "w") as b:
        for name in a.namelist():
            data = a.read(name)
            if name.startswith("binaries/"):
                name = f"binaries/{folder}/" + name.rsplit("/", 1)[1].replace(".so", ".dylib")
            b.writestr(name, data)
    return dst


def test_an_fmu_without_a_binary_for_this_platform_is_refused_in_one_line(
        supplier3, supplier, fmu_dir, tmp_path, capsys):
    for src, folder, mapping in ((supplier3, "aarch64-darwin", MAP3),
                                 (supplier[0], "darwin64",
                                  ROOT / "examples" / "SupplierPlant.mapping.toml")):
        fmu = _other_platform(src, tmp_path / f"other_{src.name}", folder)
        with pytest.raises(FmuLoadError, match=f"no co-simulation or model-exchange binary for "
                           f"this platform .*it has binaries for: {folder}; it ships C sources"):
            check_fmu(fmu, "plant", load_mapping(mapping))
        capsys.readouterr()
        assert run_cli(["check", str(fmu), "--role", "plant", "--plant-mapping",
                        str(mapping)]) == EXIT_USAGE
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and "binaries for" in err
        out = tmp_path / "never"
        assert run_cli(["run", "--plant", str(fmu), "--plant-mapping", str(mapping),
                        "--fmu-dir", str(fmu_dir), "--out", str(out)]) == EXIT_USAGE
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
        assert not out.exists()


def test_a_mapping_or_fmu_of_the_other_role_is_refused_in_one_line(
        supplier3, supplier, fmu_dir, tmp_path, capsys):
    guidance = fmu_dir / "DragGuidance.fmu"
    cases = [
        (["check", str(guidance), "--role", "plant"], "looks like a guidance (controller), "
         "not a plant: 11 of the 11 inputs and outputs named by the plant contract have the "
         "other causality (bank_angle = 'bank_angle' is its output)"),
        (["check", str(supplier[1]), "--role", "plant", "--plant-mapping",
          str(ROOT / "examples" / "SupplierPlant.mapping.toml")],
         "plant FMU SupplierGuidance.fmu: has none of the 18 variables the plant mapping"),
        (["check", str(supplier3), "--role", "controller", "--controller-mapping", str(MAP3)],
         "is for the plant, given for the controller"),
        (["run", "--plant", str(guidance), "--fmu-dir", str(fmu_dir), "--out",
          str(tmp_path / "never")], "plant FMU DragGuidance.fmu looks like a guidance"),
        (["run", "--controller", str(supplier3), "--controller-mapping", str(MAP3),
          "--fmu-dir", str(fmu_dir), "--out", str(tmp_path / "never")],
         "is for the plant, given for the controller"),
    ]
    for argv, text in cases:
        capsys.readouterr()
        assert run_cli(argv) == EXIT_USAGE, argv
        err = capsys.readouterr().err.strip()
        assert text in err and len(err.splitlines()) == 1, err
    assert not (tmp_path / "never").exists()


def test_the_fmu_asks_to_terminate_at_its_stop_velocity(supplier3):
    """The FMU alone through fmpy's FMU3Slave, bank 60 deg held, h = 1 s, a dispersed vehicle
    and event.v_stop = 480: fmi3DoStep returns terminateSimulation first at the communication
    point just past the crossing that tests/oracles/paper_reference.py locates (DOP853), never before;
    and its state in its own units (km, deg, rad by declared type) is the paper's state at
    200 s (measured: 1.5e-8 m altitude, 2.5e-13 rad flight-path angle, 1.3e-13 rad
    heading: the FMU's RK4 at its 0.05 s substeps)."""
    from fmpy import extract
    from fmpy.fmi3 import FMU3Slave

    veh = pr.Vehicle(density_factor=1.1, cd_factor=0.9, trigger_velocity=480.0)
    ref = pr.open_loop(veh, math.radians(60.0), h=1.0)
    md = read_model_description(str(supplier3))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu = FMU3Slave(guid=md.guid, unzipDirectory=extract(str(supplier3)),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="p")
    fmu.instantiate()
    try:
        fmu.enterInitializationMode()
        fmu.setFloat64([vr["disp.rho"], vr["disp.Cd"], vr["event.v_stop"], vr["bank.phi"]],
                       [1.1, 0.9, 480.0, 60.0])
        fmu.exitInitializationMode()
        k, asked, at200 = 0, False, None
        while not asked and k < 1000:
            _event, asked, _early, last = fmu.doStep(float(k), 1.0)
            k += 1
            if k == 200:
                at200 = fmu.getFloat64([vr[n] for n in ("pos.h", "vel.gamma", "heading")])
        assert asked and last == float(k)
        assert k == math.ceil(ref.time) and fmu.getFloat64([vr["vel.V"]])[0] <= 480.0
        fmu.terminate()
    finally:
        fmu.freeInstance()
    from scipy.integrate import solve_ivp

    sol = solve_ivp(lambda _t, y: pr.eom(y, math.radians(60.0), veh), (0.0, 200.0), veh.x0,
                    method="DOP853", rtol=1e-12, atol=1e-12 * np.maximum(1.0, np.abs(veh.x0)))
    x = sol.y[:, -1]
    assert abs(at200[0] * 1e3 - (x[0] - pr.R0)) < 2e-7
    assert abs(math.radians(at200[1]) - x[4]) < 3e-12
    assert abs(at200[2] - x[5]) < 2e-12


def test_master_takes_the_stop_threshold_from_the_runs_parameter():
    """The master alone (mock components): stop_when's threshold (parameter, a, b) is
    a * value + b with the value set for that run; one left unset and unknown is refused."""
    from entry_cosim.master.algorithm import Master, Settings

    from ..master.test_master import clock

    c = clock()
    master = Master([c], [])
    s = Settings(comm_step=0.5, stop_when=("clock", "n", ">=", ("n_stop", 2.0, 1.0)))
    for n_stop, steps in ((2, 5), (3, 7)):  # n >= 2 n_stop + 1
        res = master.run(s, {"clock": {"n_stop": n_stop}})
        assert res.ended_by == "stop-condition" and res.final("clock.n") == steps
        assert res.metadata["stop_threshold"] == 2.0 * n_stop + 1.0
    with pytest.raises(ConfigurationError, match="threshold parameter 'n_stop' is neither set"):
        master.run(s, {})
