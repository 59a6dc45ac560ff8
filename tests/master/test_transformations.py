"""Transformations away from the identity: a non-zero mapping offset, an offset in a unit
definition (BaseUnit offset: an altitude above a datum), gain and offset composed through two
mappings in series (the plant's output mapping, then the guidance's input mapping), a
mapping's gain/offset checked against the FMUs' declared units, and the master's stop
condition. Each against a hand computation."""

from __future__ import annotations

import math
import zipfile
from xml.etree import ElementTree as ET

import pytest

from entry_cosim.entry import experiment as ex
from entry_cosim.entry import fly as flight
from entry_cosim.system.contract import check_fmu, errors, resolve
from entry_cosim.errors import ConfigurationError
from entry_cosim.entry.system import entry_loop_system
from entry_cosim.system.mapping import Mapped, Mapping, fmu_unit, load_mapping
from entry_cosim.master.algorithm import Master, Settings
from tests.system.test_suppliers import GUIDANCE_MAP, PLANT_MAP
from tests.master.test_master import make_plant

pytestmark = pytest.mark.fmu


def _edit_md(src, dest, edit):
    """A copy of the FMU at src whose modelDescription.xml edit(root) has changed."""
    with zipfile.ZipFile(src) as z:
        members = {i.filename: z.read(i.filename) for i in z.infolist()}
    root = ET.fromstring(members["modelDescription.xml"])
    edit(root)
    members["modelDescription.xml"] = ET.tostring(root, encoding="UTF-8", xml_declaration=True)
    with zipfile.ZipFile(dest, "w") as z:
        for name, data in members.items():
            z.writestr(name, data)
    return dest


def _var(root, name):
    return next(sv for sv in root.find("ModelVariables") if sv.get("name") == name)


def datum_guidance(src, dest):
    """SupplierGuidance whose alt_nav_km is declared in 'km above 10 km': SI value =
    1000 * x + 10000 (BaseUnit factor 1000, offset 10000)."""
    def edit(root):
        unit = ET.SubElement(root.find("UnitDefinitions"), "Unit", name="km_above_10km")
        ET.SubElement(unit, "BaseUnit", m="1", factor="1000.0", offset="10000.0")
        _var(root, "alt_nav_km").find("Real").set("unit", "km_above_10km")
    return _edit_md(src, dest, edit)


def _connection(system, dst_input):
    return next(c for c in system.connections if c.input == dst_input)


def test_two_mappings_in_series_compose_gain_and_offset(supplier):
    """Plant output mapping h: FMU = 0.001 * x + 0.5, guidance input mapping
    alt_nav_km: FMU = 0.001 * x - 10. By hand: x = (h - 0.5) / 0.001, so the input is
    0.001 (h - 0.5) / 0.001 - 10 = h - 10.5: gain 1, offset -10.5."""
    pm = load_mapping(PLANT_MAP)
    cm = load_mapping(GUIDANCE_MAP)
    pm = Mapping("plant", {**pm.variables, "altitude": Mapped("h", 0.001, 0.5)}, "p")
    cm = Mapping("controller", {**cm.variables, "altitude": Mapped("alt_nav_km", 0.001, -10.0)},
                 "c")
    system = entry_loop_system(supplier[0], supplier[1], pm, cm)
    c = _connection(system, "alt_nav_km")
    assert (c.output, c.gain, c.offset) == ("h", 1.0, -10.5)
    # the velocity path composes the units' own conversions: m/s -> km/s
    v = _connection(system, "v_nav_kms")
    assert v.output == "V" and v.gain == pytest.approx(1e-3, rel=1e-15) and v.offset == 0.0
    # the command: deg out of the guidance, deg into the plant: the identity
    b = _connection(system, "sigma_deg")
    assert b.gain == pytest.approx(1.0, rel=1e-15) and b.offset == pytest.approx(0.0, abs=1e-15)
    # and the contract-named alias of the plant's h undoes the plant mapping: (h - 0.5) / 0.001
    a = system.alias("plant", "altitude")
    assert a.factor == pytest.approx(1000.0, rel=1e-12) and a.offset == pytest.approx(-500.0)


def test_non_zero_offset_shifts_what_the_guidance_sees(supplier, fmu_dir):
    """The guidance given 'altitude above 10 km' (controller mapping offset -10) with its
    reference altitudes lowered by 10 km computes the same command: the flight is the
    original one (hand computation: (h - 10) - (116.1 - 116.1 s) = h - (126.1 - 116.1 s))."""
    cm = load_mapping(GUIDANCE_MAP)
    shifted = Mapping("controller", {**cm.variables,
                                     "altitude": Mapped("alt_nav_km", 0.001, -10.0)}, "c")
    base = dict(fmu_dir=fmu_dir, controller_fmu=supplier[1], comm_step=0.5)
    a = flight.run(ex.EntryExperiment(**base, controller_mapping=GUIDANCE_MAP,
                                  controller_parameters={"k_alt": 0.2}))
    b = flight.run(ex.EntryExperiment(**base, controller_mapping=shifted, controller_parameters={
        "k_alt": 0.2, "alt0_km": 116.1, "altf_km": 0.0}))
    c = flight.run(ex.EntryExperiment(**base, controller_mapping=shifted,
                                  controller_parameters={"k_alt": 0.2}))
    # measured: identical (0 m); the tolerance allows for rounding of the two forms
    assert abs(a.summary["final_downrange_km"] - b.summary["final_downrange_km"]) * 1e3 < 1e-6
    # without the lowered references the offset does act: 10 km * 0.2 deg/km = 2 deg more bank
    assert abs(a.summary["final_downrange_km"] - c.summary["final_downrange_km"]) > 1.0
    # the check says the explicit offset overrides what the units would give
    found = check_fmu(supplier[1], "controller", shifted)
    (w,) = [f for f in found if f.severity == "warning"]
    assert "alt_nav_km" in w.variable and "override" in w.message and "-10.0" in w.message


def test_offset_in_a_unit_definition(supplier, fmu_dir, tmp_path):
    """alt_nav_km declared in 'km above 10 km' (BaseUnit factor 1000, offset 10000) and
    mapped by name only: by hand, FMU value = (SI - 10000) / 1000, so gain 0.001 and
    offset -10 on the guidance side; in series with our plant's altitude [m] the connection
    is 0.001 * altitude - 10, with the supplier plant's h [km] it is h - 10."""
    g = datum_guidance(supplier[1], tmp_path / "DatumGuidance.fmu")
    md_unit = fmu_unit(__import__("fmpy").read_model_description(str(g)), "km_above_10km")
    assert md_unit == ({"m": 1}, 1000.0, 10000.0)
    resolved, found = resolve(g, "controller", load_mapping(GUIDANCE_MAP))
    assert errors(found) == []
    alt = resolved.get("altitude")
    assert alt.gain == pytest.approx(1e-3, rel=1e-15) and alt.offset == pytest.approx(-10.0)
    ours = entry_loop_system(fmu_dir / "EntryPlant.fmu", g, None, load_mapping(GUIDANCE_MAP))
    c = _connection(ours, "alt_nav_km")
    assert c.output == "altitude" and c.gain == pytest.approx(1e-3, rel=1e-15)
    assert c.offset == pytest.approx(-10.0, rel=1e-15)
    theirs = entry_loop_system(supplier[0], g, load_mapping(PLANT_MAP),
                               load_mapping(GUIDANCE_MAP))
    c = _connection(theirs, "alt_nav_km")
    assert c.output == "h" and c.gain == pytest.approx(1.0, rel=1e-15)
    assert c.offset == pytest.approx(-10.0, rel=1e-15)
    # flown: the same as the km guidance with its reference altitudes 10 km lower
    base = dict(fmu_dir=fmu_dir, comm_step=0.5, controller_mapping=GUIDANCE_MAP)
    a = flight.run(ex.EntryExperiment(**base, controller_fmu=supplier[1],
                                  controller_parameters={"k_alt": 0.2}))
    b = flight.run(ex.EntryExperiment(**base, controller_fmu=g, controller_parameters={
        "k_alt": 0.2, "alt0_km": 116.1, "altf_km": 0.0}))
    assert abs(a.summary["final_downrange_km"] - b.summary["final_downrange_km"]) * 1e3 < 1e-6


def test_mapping_gain_and_offset_checked_against_declared_units(supplier, tmp_path):
    """An explicit gain that is the units' conversion: silent; one that is not: a warning
    with both; a name-only mapping of a variable with no declared unit: refused, naming the
    contract variable and unit and the FMU's variable."""
    cm = load_mapping(GUIDANCE_MAP)
    right = Mapping("controller", {**cm.variables, "velocity": Mapped("v_nav_kms", 0.001)}, "r")
    assert [f for f in check_fmu(supplier[1], "controller", right)
            if f.severity != "note"] == []
    wrong = Mapping("controller", {**cm.variables, "velocity": Mapped("v_nav_kms", 1.0,
                                                                      explicit=True)}, "w")
    (w,) = [f for f in check_fmu(supplier[1], "controller", wrong) if f.severity == "warning"]
    assert "contract velocity [m/s] and v_nav_kms [km/s]" in w.message and "0.001" in w.message

    def no_unit(root):
        del _var(root, "v_nav_kms").find("Real").attrib["unit"]
    bare = _edit_md(supplier[1], tmp_path / "Bare.fmu", no_unit)
    (e,) = errors(check_fmu(bare, "controller", cm))
    assert e.message.startswith("contract velocity [m/s] and v_nav_kms [no unit]: the FMU "
                                "declares no unit")
    # with the gain given explicitly it is accepted, and the loop uses that gain
    ok = entry_loop_system(supplier[0], bare, load_mapping(PLANT_MAP), right)
    assert _connection(ok, "v_nav_kms").gain == pytest.approx(1e-3, rel=1e-15)
    with pytest.raises(ConfigurationError, match="declares no unit"):
        entry_loop_system(supplier[0], bare, load_mapping(PLANT_MAP), cm)


def test_parameters_by_contract_name_through_units(supplier, fmu_dir):
    """--set plant.trigger_velocity is in m/s by the contract; a plant that declared V_stop
    in km/s would get 0.3: here V_stop is m/s, so the value passes as it is, and the flight
    ends at it (the hand check: the final speed is the value set)."""
    r = flight.run(ex.EntryExperiment(fmu_dir=fmu_dir, comm_step=0.5, plant_fmu=supplier[0],
                                  plant_mapping=PLANT_MAP,
                                  plant_parameters={"trigger_velocity": 600.0}))
    assert r.summary["final_velocity_mps"] == pytest.approx(600.0, abs=1e-6)
    assert r.summary["parameters"]["plant"] == {"trigger_velocity": 600.0}


def test_master_stop_condition_on_a_mock():
    """x' = -1 from x0 = 1, h = 0.1: x_k = 1 - 0.1 k first <= 0.55 at k = 5."""
    from tests.master.test_master import FunctionComponent

    plant = FunctionComponent("p", ["y"], [], init=lambda t0, p: 1.0,
                              outputs=lambda t, x, u: [x], step=lambda t, h, x, u: x - h)
    res = Master([plant], []).run(Settings(comm_step=0.1, stop_time=5.0,
                                           stop_when=("p", "y", "<=", 0.55)))
    assert res.ended_by == "stop-condition" and len(res.time) == 6
    assert res["p.y"][-1] == pytest.approx(0.5, abs=1e-12)
    with pytest.raises(ConfigurationError, match="stop_when"):
        Master([make_plant()], []).run(Settings(stop_when=("plant", "y", "=", 0.5)))
    with pytest.raises(ConfigurationError, match="stop_when plant.nope: no such output"):
        Master([make_plant()], []).run(Settings(stop_when=("plant", "nope", "<", 0.5)))
    assert math.isfinite(res.time[-1])
