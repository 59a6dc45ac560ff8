"""SSP system files: export, read back, run on our master with parameter bindings (inline and
.ssv) and LinearTransformations; unsupported elements are refused by name."""

from __future__ import annotations

import math
import re
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import pytest

from entry_cosim.entry import experiment as ex
from entry_cosim.entry import fly as flight
from entry_cosim.errors import ConfigurationError
from entry_cosim.system.mapping import load_mapping
from entry_cosim.master.algorithm import Connection, Master, Settings
from entry_cosim.system.ssp import SSD, SSD_NAME, read_ssp, write_ssp
from entry_cosim.system.description import run_system
from entry_cosim.entry.system import entry_loop_system
from entry_cosim.system.native_pair import MAPPING_DESCRIPTION, native_mapping
from tests.master.test_master import make_controller, make_plant

ROOT = Path(__file__).resolve().parents[2]
C_MAPPING = ROOT / "examples" / "EntryPlantC.mapping.toml"
DISPERSED = {"density_factor": 1.1, "cd_factor": 0.9}


def test_linear_transformation_in_the_exchange():
    """Mock loop x' = u, u = -K y' with y' = g y + o on the plant -> controller connection:
    the controller sees exactly g x + o (gain and offset applied once per exchange)."""
    for scheme in ("gauss-seidel", "jacobi"):
        plant, ctrl = make_plant(), make_controller(K=0.5)
        conns = [Connection("plant", "y", "controller", "y", gain=3.0, offset=0.25),
                 Connection("controller", "u", "plant", "u")]
        res = Master([plant, ctrl], conns, {"plant": {"x0": 1.0}}).run(
            Settings(comm_step=0.1, stop_time=1.0, scheme=scheme))
        x, u = res["plant.y"], res["controller.u"]
        assert u[0] == pytest.approx(-0.5 * (3.0 * x[0] + 0.25), abs=1e-15)
        if scheme == "gauss-seidel":
            assert u == pytest.approx(-0.5 * (3.0 * x + 0.25), abs=1e-15)
        else:  # one step of delay after t0
            assert u[1:] == pytest.approx(-0.5 * (3.0 * x[:-1] + 0.25), abs=1e-15)


def test_non_finite_gain_is_refused():
    with pytest.raises(ConfigurationError, match="gain and offset must be finite"):
        Master([make_plant(), make_controller()],
               [Connection("plant", "y", "controller", "y", gain=math.inf)])


def test_shipped_c_plant_mapping_is_current():
    from entry_cosim.system.mapping import dump_mapping

    assert C_MAPPING.read_text() == dump_mapping(native_mapping(), MAPPING_DESCRIPTION)
    m = load_mapping(C_MAPPING, "plant")
    assert m.get("bank_angle").name == "bank_cmd_deg"
    assert m.get("bank_angle").gain == pytest.approx(180.0 / math.pi, rel=1e-15)


@pytest.fixture(scope="module")
def exported(tmp_path_factory, plant_fmu, controller_fmu):
    """The project's loop, dispersed, exported with inline parameter bindings."""
    exp = ex.EntryExperiment(plant_fmu=plant_fmu, controller_fmu=controller_fmu,
                             plant_parameters=DISPERSED)
    out = tmp_path_factory.mktemp("ssp") / "loop.ssp"
    write_ssp(entry_loop_system(plant_fmu, controller_fmu, parameters=exp.parameters()), out)
    return out


def test_exported_ssp_is_complete(exported):
    with zipfile.ZipFile(exported) as z:
        names = z.namelist()
        root = ET.fromstring(z.read(SSD_NAME))
    assert {"resources/plant_EntryPlant.fmu", "resources/controller_DragGuidance.fmu"} <= set(names)
    ns = {"ssd": SSD}
    comps = root.findall("ssd:System/ssd:Elements/ssd:Component", ns)
    assert [c.get("name") for c in comps] == ["plant", "controller"]
    conns = root.findall("ssd:System/ssd:Connections/ssd:Connection", ns)
    assert len(conns) == 11  # the paper's 7, downrange (range update), longitude, latitude,
    # heading (lateral logic)
    plant_connectors = {c.get("name"): c.get("kind") for c in
                        comps[0].findall("ssd:Connectors/ssd:Connector", ns)}
    assert plant_connectors["bank_angle"] == "input"
    assert plant_connectors["downrange"] == "output"
    assert plant_connectors["density_factor"] == "parameter"
    assert comps[0].find("ssd:ParameterBindings", ns) is not None
    sysd = read_ssp(exported)
    try:
        assert sysd.parameters["plant"] == DISPERSED
        assert sysd.parameters["controller"] == {"drag_rate_source": "observer"}
        assert sysd.stop_signal == ("plant", "termination")
    finally:
        sysd.cleanup()


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_master_runs_exported_ssp_like_the_experiment(exported, loop, fmu_dir, scheme):
    """The SSP (parameters bound inline) on our master gives the experiment's flight exactly."""
    direct = flight.run(ex.EntryExperiment(fmu_dir=fmu_dir, plant_parameters=DISPERSED, scheme=scheme),
                    master=loop)
    sysd = read_ssp(exported)
    try:
        res = run_system(sysd, comm_step=0.1, scheme=scheme)
    finally:
        sysd.cleanup()
    assert res.final("plant.termination") == 1
    assert res.final("plant.downrange") == pytest.approx(
        direct.result.final("plant.downrange"), abs=1e-9)
    assert len(res.time) == len(direct.result.time)
    # the binding is applied: the dispersed flight ends 1.6 km short (the nominal: 2 m)
    assert direct.summary["downrange_error_km"] < -1.0


def test_parameters_from_ssv_file_and_c_plant_through_mapping(tmp_path, plant_fmu, controller_fmu,
                                                              native_plant_fmu):
    """The C plant, bank in degrees, connected by the mapping's LinearTransformation, with its
    parameters in an .ssv file: same flight as the Python plant (within 1 um)."""
    params = {"plant": DISPERSED, "controller": {"drag_rate_source": "observer"}}
    c_ssp = write_ssp(entry_loop_system(native_plant_fmu, controller_fmu,
                                        load_mapping(C_MAPPING), parameters=params),
                      tmp_path / "c.ssp", parameters_in_ssv=True)
    with zipfile.ZipFile(c_ssp) as z:
        assert "resources/plant.ssv" in z.namelist()
        ssd = z.read(SSD_NAME).decode()
    assert "LinearTransformation" in ssd and "bank_cmd_deg" in ssd
    py_ssp = write_ssp(entry_loop_system(plant_fmu, controller_fmu, parameters=params),
                       tmp_path / "py.ssp")
    results = []
    for path in (py_ssp, c_ssp):
        sysd = read_ssp(path)
        try:
            results.append(run_system(sysd, comm_step=0.5))
        finally:
            sysd.cleanup()
    py, c = results
    assert c.final("plant.flight_end") == 1
    # the C plant repeats the Python plant's arithmetic (tests/fmu_src/test_c_plant.py: equal to the
    # bit here; the tolerance allows other compilers' FMA contraction or another libm)
    assert abs(c.final("plant.downrange") - py.final("plant.downrange")) < 1e-6
    # aliases give the contract names too
    assert c.final("plant.velocity") == c.final("plant.speed")
    assert c.final("plant.state_time") == pytest.approx(py.final("plant.state_time"), abs=1e-9)


def _ssd_with(tmp_path, plant_fmu, edit) -> Path:
    """An unpacked SSP folder whose SSD has been changed by edit(root)."""
    src = tmp_path / "base.ssp"
    write_ssp(entry_loop_system(plant_fmu, plant_fmu.parent / "DragGuidance.fmu"), src)
    folder = tmp_path / "unpacked"
    with zipfile.ZipFile(src) as z:
        z.extractall(folder)
    tree = ET.parse(folder / SSD_NAME)
    edit(tree.getroot())
    tree.write(folder / SSD_NAME)
    return folder


def _q(tag):
    return f"{{{SSD}}}{tag}"


@pytest.mark.parametrize("edit,message", [
    (lambda r: ET.SubElement(r.find(_q("System")).find(_q("Elements")), _q("System"), name="sub"),
     "ssd:System is not supported"),
    (lambda r: ET.SubElement(ET.SubElement(r.find(_q("System")), _q("Connectors")), _q("Connector"),
                             name="x", kind="input"), "ssd:Connectors is not supported"),
    (lambda r: ET.SubElement(r.find(_q("System")).find(_q("Connections"))[0],
                             "{http://ssp-standard.org/SSP1/SystemStructureCommon}"
                             "BooleanMappingTransformation"),
     "ssc:BooleanMappingTransformation is not supported"),
    (lambda r: ET.SubElement(r.find(_q("System")), _q("SignalDictionaries")),
     "ssd:SignalDictionaries is not supported"),
    (lambda r: r.find(_q("System")).find(_q("Elements"))[0].set("type", "application/x-ssp-package"),
     "only FMUs"),
    (lambda r: r.find(_q("System")).find(_q("Elements"))[0].set("source", "resources/none.fmu"),
     "FMU 'resources/none.fmu' not found"),
])
def test_unsupported_ssp_elements_are_named(tmp_path, plant_fmu, edit, message):
    folder = _ssd_with(tmp_path, plant_fmu, edit)
    with pytest.raises(ConfigurationError, match=message.replace("(", r"\(")):
        read_ssp(folder)


def test_parameter_mapping_is_refused_by_name(tmp_path, plant_fmu):
    def edit(root):
        comp = root.find(_q("System")).find(_q("Elements"))[0]
        b = ET.SubElement(ET.SubElement(comp, _q("ParameterBindings")), _q("ParameterBinding"),
                          source="resources/p.ssv")
        ET.SubElement(b, _q("ParameterMapping"))

    with pytest.raises(ConfigurationError, match="ssd:ParameterMapping is not supported"):
        read_ssp(_ssd_with(tmp_path, plant_fmu, edit))


def test_not_an_ssp(tmp_path):
    bad = tmp_path / "x.ssp"
    bad.write_text("hello")
    with pytest.raises(ConfigurationError, match="not an SSP archive"):
        read_ssp(bad)
    with pytest.raises(ConfigurationError, match="no such SSP"):
        read_ssp(tmp_path / "missing.ssp")


def _ssp_with_values(tmp_path, plant_fmu, controller_fmu, replace):
    """An unpacked SSP of the loop with Boolean and Real parameter values, its SSD text
    changed by replace(text)."""
    params = {"plant": {"density_factor": 1.1},
              "controller": {"range_update": True, "lateral": False}}
    src = write_ssp(entry_loop_system(plant_fmu, controller_fmu, parameters=params),
                    tmp_path / "b.ssp")
    folder = tmp_path / "unpacked"
    with zipfile.ZipFile(src) as z:
        z.extractall(folder)
    ssd = folder / SSD_NAME
    text = ssd.read_text(encoding="utf-8")
    assert re.search(r'Boolean value="true"', text) and re.search(r'Boolean value="false"', text)
    assert text.count('Real value="1.1"') == 1
    ssd.write_text(replace(text), encoding="utf-8")
    return folder


@pytest.mark.parametrize("true,false,real", [("true", "false", "1.1"), ("1", "0", "+1.1"),
                                             ("1", "false", "11e-1"), ("true", "0", "1.1E0")])
def test_every_lexical_form_of_an_ssv_boolean_and_real(tmp_path, plant_fmu, controller_fmu,
                                                       true, false, real):
    """xs:boolean is true, false, 1 or 0; xs:double takes a sign and an exponent: each form
    reads as the value written (the Booleans as bools, not the number 1)."""
    folder = _ssp_with_values(tmp_path, plant_fmu, controller_fmu, lambda t: (
        t.replace('Boolean value="true"', f'Boolean value="{true}"')
         .replace('Boolean value="false"', f'Boolean value="{false}"')
         .replace('Real value="1.1"', f'Real value="{real}"')))
    sysd = read_ssp(folder)
    try:
        ctrl = sysd.parameters["controller"]
        assert ctrl["range_update"] is True and ctrl["lateral"] is False
        assert sysd.parameters["plant"]["density_factor"] == 1.1
    finally:
        sysd.cleanup()


@pytest.mark.parametrize("word", ["True", "yes", "2", ""])
def test_a_boolean_outside_xs_boolean_is_refused_naming_it(tmp_path, plant_fmu, controller_fmu,
                                                           word):
    folder = _ssp_with_values(tmp_path, plant_fmu, controller_fmu,
                              lambda t: t.replace('Boolean value="true"', f'Boolean value="{word}"'))
    with pytest.raises(ConfigurationError, match=rf"range_update.*ssv:Boolean value='{word}'"):
        read_ssp(folder)
