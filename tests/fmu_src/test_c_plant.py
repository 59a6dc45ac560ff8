"""The native C plant (EntryPlantC): a third-party-style FMU with its own names and a bank
input in degrees. It validates, and the guidance flown with it through a mapping gives the
Python plant's downrange at the trigger."""

from __future__ import annotations

import math
import zipfile

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from entry_cosim.components.factory import open_component
from entry_cosim.master.algorithm import Connection, Master, Settings
from entry_cosim.fmu_src.contract import interface
from entry_cosim.fmu_src.native.models import CPLANT_RENAMED, DEG_PER_RAD
from entry_cosim.fmu_src.native.build import native_is_current

pytestmark = pytest.mark.fmu


def c_loop_connections():
    """LOOP_CONNECTIONS in the C plant's names; the bank command converted rad -> deg."""
    out = []
    for src, o, dst, i in interface.LOOP_CONNECTIONS:
        if src == "plant":
            out.append(Connection(src, CPLANT_RENAMED.get(o, o), dst, i))
        else:
            out.append(Connection(src, o, dst, CPLANT_RENAMED[i], gain=DEG_PER_RAD))
    return out


def fly(plant_fmu, controller_fmu, comm_step, connections, stop, scheme="gauss-seidel",
        plant_parameters=None):
    comps = [open_component("plant", plant_fmu), open_component("controller", controller_fmu)]
    try:
        master = Master(comps, connections, {"plant": dict(plant_parameters or {})})
        return master.run(Settings(comm_step=comm_step, scheme=scheme,
                                   stop_signal=("plant", stop)))
    finally:
        for c in comps:
            c.close()


def test_native_plant_validates_and_declares_degrees(native_plant_fmu):
    assert validate_fmu(str(native_plant_fmu)) == []
    md = read_model_description(str(native_plant_fmu))
    var = {v.name: v for v in md.modelVariables}
    assert "bank_angle" not in var and var["bank_cmd_deg"].unit == "deg"
    assert var["bank_cmd_deg"].causality == "input"
    deg = next(u for u in md.unitDefinitions if u.name == "deg")
    assert deg.baseUnit.rad == 1 and deg.baseUnit.factor == pytest.approx(math.pi / 180, rel=1e-15)
    assert all(v.description for v in md.modelVariables)
    de = md.defaultExperiment
    assert (float(de.startTime), float(de.stopTime), float(de.stepSize)) == (0.0, 1000.0, 0.1)
    with zipfile.ZipFile(native_plant_fmu) as z:
        names = z.namelist()
    assert "binaries/linux64/EntryPlantC.so" in names and "sources/model.c" in names
    assert native_is_current(native_plant_fmu)


# An entry that is neither equatorial nor due east: on the paper's entry downrange is
# r0 * longitude exactly and crossrange r0 * latitude, so a geometry bug would not show.
INCLINED = {"initial_longitude": math.radians(-35.0), "initial_latitude": math.radians(20.0),
            "initial_heading": math.radians(60.0)}
# (Python plant name, C plant name) of what the comparison covers
COMPARED = (("downrange", "downrange"), ("crossrange", "crossrange"), ("latitude", "latitude"),
            ("longitude", "longitude"), ("heading", "chi"), ("altitude", "altitude"),
            ("state_time", "t_state"))
# The C code repeats the Python arithmetic operation for operation and both call the same
# libm, so on this machine (x86-64, gcc -O2 without FMA) the end states were equal to the
# bit except the closed-loop heading at h = 1 s (8.9e-16 rad). A compiler that contracts
# a*b+c into an FMA, or another libm, changes the last bits: the tolerances allow that
# (about 1e-12 relative over the flight), no more.
TOL = {"downrange": 1e-6, "crossrange": 1e-6, "altitude": 1e-6, "latitude": 1e-12,
       "longitude": 1e-12, "heading": 1e-12, "state_time": 1e-9}


def open_loop(fmu, bank_input, bank, params, comm_step, stop):
    comp = open_component("plant", fmu)
    try:
        return Master([comp], [], {"plant": {**params, bank_input: bank}}).run(
            Settings(comm_step=comm_step, stop_signal=("plant", stop)))
    finally:
        comp.close()


def assert_same_end(py, c):
    for py_name, c_name in COMPARED:
        a, b = py.final("plant." + py_name), c.final("plant." + c_name)
        assert abs(a - b) <= TOL[py_name], (py_name, a, b)


@pytest.mark.parametrize("comm_step", [0.1, 1.0])
def test_c_plant_matches_python_plant_on_an_inclined_entry_open_loop(native_plant_fmu, plant_fmu,
                                                                      comm_step):
    """Bank held at 60 deg from latitude 20 deg, heading 60 deg: same end state."""
    py = open_loop(plant_fmu, "bank_angle", math.radians(60.0), INCLINED, comm_step,
                   "termination")
    c = open_loop(native_plant_fmu, "bank_cmd_deg", 60.0, INCLINED, comm_step, "flight_end")
    assert py.final("plant.termination") == c.final("plant.flight_end") == 1
    assert_same_end(py, c)
    # the entry really is inclined: the end point is far from the equator
    assert abs(math.degrees(py.final("plant.latitude"))) > 20.0


@pytest.mark.parametrize("comm_step", [0.1, 1.0])
def test_c_plant_matches_python_plant_on_an_inclined_entry_closed_loop(
        native_plant_fmu, plant_fmu, controller_fmu, comm_step):
    py = fly(plant_fmu, controller_fmu, comm_step,
             [Connection(*c) for c in interface.LOOP_CONNECTIONS], "termination",
             plant_parameters=INCLINED)
    c = fly(native_plant_fmu, controller_fmu, comm_step, c_loop_connections(), "flight_end",
            plant_parameters=INCLINED)
    assert py.final("plant.termination") == c.final("plant.flight_end") == 1
    assert_same_end(py, c)
    # Over a non-rotating spherical planet the flight relative to the entry great circle
    # does not depend on where the entry is or where it heads: downrange and crossrange
    # equal the paper's equatorial due-east entry's (measured: within 6e-9 m).
    eq = fly(plant_fmu, controller_fmu, comm_step,
             [Connection(*x) for x in interface.LOOP_CONNECTIONS], "termination")
    for name in ("downrange", "crossrange", "altitude"):
        assert abs(py.final("plant." + name) - eq.final("plant." + name)) < 1e-6, name
    assert abs(py.final("plant.crossrange")) > 40e3  # the paper's law turns to one side
    assert abs(py.final("plant.latitude") - eq.final("plant.latitude")) > 0.3


@pytest.mark.parametrize("comm_step", [0.1, 1.0])
def test_guidance_with_c_plant_matches_python_plant_within_1m(native_plant_fmu, plant_fmu,
                                                              controller_fmu, comm_step):
    """The paper's entry: same end state (see TOL; measured: equal to the bit here)."""
    py = fly(plant_fmu, controller_fmu, comm_step,
             [Connection(*c) for c in interface.LOOP_CONNECTIONS], "termination")
    c = fly(native_plant_fmu, controller_fmu, comm_step, c_loop_connections(), "flight_end")
    assert py.final("plant.termination") == c.final("plant.flight_end") == 1
    assert_same_end(py, c)
    assert len(c.time) == len(py.time)
    # The bank really goes through the degree conversion: without it the flight is another.
    wrong = [Connection(x.source, x.output, x.destination, x.input) for x in c_loop_connections()]
    off = fly(native_plant_fmu, controller_fmu, comm_step, wrong, "flight_end")
    assert abs(off.final("plant.downrange") - py.final("plant.downrange")) > 1e3


def test_native_plant_dispersed_case_matches(native_plant_fmu, plant_fmu, controller_fmu):
    disp = {"density_factor": 1.1, "cd_factor": 0.9}
    py = fly(plant_fmu, controller_fmu, 0.5, [Connection(*c) for c in interface.LOOP_CONNECTIONS],
             "termination", plant_parameters=disp)
    c = fly(native_plant_fmu, controller_fmu, 0.5, c_loop_connections(), "flight_end",
            plant_parameters=disp)
    assert_same_end(py, c)


def test_native_plant_refuses_bad_parameters_with_its_message(native_plant_fmu):
    from entry_cosim.errors import ComponentError

    comp = open_component("plant", native_plant_fmu)
    try:
        with pytest.raises(ComponentError) as info:
            comp.initialize(0.0, {"trigger_velocity": 9000.0})
    finally:
        comp.close()
    assert "trigger_velocity" in str(info.value) and "fmi2ExitInitializationMode" in str(info.value)


def test_native_plant_discards_a_non_finite_input(native_plant_fmu):
    from entry_cosim.errors import ComponentError

    comp = open_component("plant", native_plant_fmu)
    try:
        comp.initialize(0.0, {})
        h = comp.input_handles(["bank_cmd_deg"])
        comp.set_inputs(h, [math.nan])
        with pytest.raises(ComponentError) as info:
            comp.do_step(0.0, 0.1)
    finally:
        comp.close()
    assert info.value.status == 2 and "bank_cmd_deg" in str(info.value)


def _trace(result, name):
    import numpy as np

    return np.asarray(result[name], float)


@pytest.mark.parametrize("period,comm_step", [(1.0, 1.0), (0.37, 1.0), (0.03, 0.1)])
def test_c_plant_integrating_accelerometer_equals_the_python_plant_open_loop(
        native_plant_fmu, plant_fmu, period, comm_step):
    """accel_average_period P: the window means (a cubic-Hermite quadrature over each RK4
    substep, windows ending at t0 + j P) equal the Python plant's over the whole flight:
    P = T_c, windows ending inside substeps (0.37 s) and several per substep (0.03 s with
    substeps of 0.1 s). Measured: the drag and lift traces equal to the bit here (the same
    operations); 1e-12 of the peak allows another compiler or libm."""
    import numpy as np

    params = {**INCLINED, "accel_average_period": period}
    py = open_loop(plant_fmu, "bank_angle", math.radians(60.0), params, comm_step,
                   "termination")
    c = open_loop(native_plant_fmu, "bank_cmd_deg", 60.0, params, comm_step, "flight_end")
    assert py.final("plant.termination") == c.final("plant.flight_end") == 1
    assert_same_end(py, c)
    for py_name, c_name in (("drag_accel", "drag_acc"), ("lift_accel", "lift_acc")):
        x, y = _trace(py, "plant." + py_name), _trace(c, "plant." + c_name)
        assert len(x) == len(y)
        assert np.max(np.abs(x - y)) <= 1e-12 * np.max(np.abs(x)), py_name
    # the averaging is on: the output lags the true drag (by about P/2 on the rising part)
    true = _trace(py, "plant.drag_accel_true")
    assert np.max(np.abs(true - _trace(c, "plant.drag_acc"))) > 1e-3 * np.max(true) * period
    # before the first window completes: the instantaneous drag at t0
    assert c["plant.drag_acc"][0] == py["plant.drag_accel"][0] == true[0]


def test_c_plant_integrating_accelerometer_equals_the_python_plant_closed_loop(
        native_plant_fmu, plant_fmu, controller_fmu):
    """T_c = 1 s, accel_average_period = 1 s, the guidance told (drag_average_period = 1 s):
    the same flight with either plant. Measured: the drag traces within 1.1e-12 m/s2 (2e-14
    of the peak), downrange within 1.0e-9 m, crossrange 3.5e-9 m: the bank's round trip
    through EntryPlantC's degrees changes its last bit (open loop: equal to the bit)."""
    import numpy as np

    comps = {}
    for key, plant, conns, stop in (
            ("py", plant_fmu, [Connection(*x) for x in interface.LOOP_CONNECTIONS],
             "termination"),
            ("c", native_plant_fmu, c_loop_connections(), "flight_end")):
        fmus = [open_component("plant", plant), open_component("controller", controller_fmu)]
        try:
            master = Master(fmus, conns, {"plant": {"accel_average_period": 1.0},
                                          "controller": {"drag_average_period": 1.0}})
            comps[key] = master.run(Settings(comm_step=1.0, stop_signal=("plant", stop)))
        finally:
            for f in fmus:
                f.close()
    py, c = comps["py"], comps["c"]
    assert py.final("plant.termination") == c.final("plant.flight_end") == 1
    assert_same_end(py, c)
    x, y = _trace(py, "plant.drag_accel"), _trace(c, "plant.drag_acc")
    assert np.max(np.abs(x - y)) <= 1e-12 * np.max(np.abs(x))
    assert np.max(np.abs(x - _trace(py, "plant.drag_accel_true"))) > 1e-3
