"""DragGuidanceC, the guidance in C: the same law, observer, reference profile, parameters,
limits and messages as the Python guidance (the executable specification), with the
contract's own names, and no Python in its shared object."""

from __future__ import annotations

import ctypes
import math
import shutil
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu
from scipy.linalg import expm

from entry_cosim.system.contract import check_fmu
from entry_cosim.components.factory import open_component
from entry_cosim.errors import ComponentError, CosimulationError
from entry_cosim.entry.experiment import EntryExperiment
from entry_cosim.entry.fly import run
from entry_cosim.controller.computer import U_RAW_LIMIT
from entry_cosim.fmu_src.contract import interface
from entry_cosim.fmu_src.native.binaries import compiler
from entry_cosim.fmu_src.native.models import CSRC, REFERENCE_CSV

pytestmark = pytest.mark.fmu


def test_validates_with_the_contract_names_units_and_reference_table(native_guidance_fmu):
    assert validate_fmu(str(native_guidance_fmu)) == []
    md = read_model_description(str(native_guidance_fmu))
    var = {v.name: v for v in md.modelVariables}
    for v in interface.GUIDANCE_VARIABLES:
        assert var[v.name].causality == v.causality and var[v.name].type == v.kind
        assert (var[v.name].unit or "") == (v.unit if v.kind == "Real" else "")
        if v.start is not None:
            start = var[v.name].start
            if v.kind == "Real":
                assert float(start) == v.start, v.name
            elif v.kind == "Boolean":
                assert (start in ("true", "1", True)) == v.start, v.name
            else:
                assert start == v.start, v.name
        for bound in ("min", "max"):  # the limits of the variable table, or none
            declared = getattr(var[v.name], bound)
            assert (None if declared is None else float(declared)) == getattr(v, bound), v.name
    assert float(md.defaultExperiment.stepSize) == 0.1  # a str or a float, by fmpy version
    assert md.coSimulation.canGetAndSetFMUstate and not md.coSimulation.canSerializeFMUstate
    assert not md.coSimulation.needsExecutionTool
    inputs = sorted(v.valueReference for v in md.modelVariables if v.causality == "input")
    for out in md.outputs:  # direct feedthrough from every input
        assert sorted(d.valueReference for d in out.dependencies) == inputs
    assert len(md.initialUnknowns) == len(md.outputs)
    with zipfile.ZipFile(native_guidance_fmu) as z:
        assert z.read("resources/reference_trajectory.csv") == REFERENCE_CSV.read_bytes()
        names = z.namelist()
    assert "binaries/linux64/DragGuidanceC.so" in names
    assert {"sources/model.c", "sources/fmi2_glue.c", "sources/expm3.c"} <= set(names)
    assert [f for f in check_fmu(native_guidance_fmu, "controller") if f.severity == "error"] == []


@pytest.mark.skipif(shutil.which("nm") is None, reason="needs binutils' nm")
def test_shared_object_has_no_python_symbols(native_guidance_fmu, native_plant_fmu, tmp_path):
    for fmu in (native_guidance_fmu, native_plant_fmu):
        with zipfile.ZipFile(fmu) as z:
            so = next(n for n in z.namelist() if n.endswith(".so"))
            z.extract(so, tmp_path)
        undefined = subprocess.run(["nm", "-D", "--undefined-only", str(tmp_path / so)],
                                   capture_output=True, text=True, check=True).stdout.split()
        assert "acos@GLIBC_2.2.5" in undefined or any(s.startswith("acos") for s in undefined) \
            or fmu == native_plant_fmu  # the listing is real
        assert not [s for s in undefined if s.startswith(("Py", "_Py"))]
        needed = subprocess.run(["readelf", "-d", str(tmp_path / so)], capture_output=True,
                                text=True).stdout
        assert "python" not in needed.lower()


@pytest.fixture(scope="module")
def expm3(tmp_path_factory):
    """The C expm3 of the guidance, compiled alone for ctypes."""
    lib = tmp_path_factory.mktemp("expm3") / "expm3.so"
    subprocess.run([compiler(), "-O2", "-std=c99", "-ffp-contract=off", "-shared", "-fPIC",
                    str(CSRC / "drag_guidance" / "expm3.c"), "-o", str(lib), "-lm"], check=True)
    f = ctypes.CDLL(str(lib)).expm3
    arr = ctypes.c_double * 9

    def call(a):
        out = arr()
        f(arr(*np.asarray(a, float).ravel()), out)
        return np.array(out[:]).reshape(3, 3)

    return call


def test_expm3_agrees_with_scipy_on_observer_matrices(expm3):
    """exp of the augmented observer matrix [[M T, N T], [0, 0]] over gains and periods far
    beyond the paper's (eps 0.03-10 s, T 1 ms-10 s). Measured on 20000 draws, the largest
    difference from scipy's expm relative to max(1, |exp|): 6.7e-16 for ||A||_1 < 1,
    4.8e-14 below 10, 2.1e-13 below 100, 1.3e-11 up to 1e4 (where scaling and squaring
    loses digits in both)."""
    rng = np.random.default_rng(0)
    bounds = {1.0: 2e-15, 10.0: 2e-13, 100.0: 1e-12, math.inf: 5e-11}
    worst = dict.fromkeys(bounds, 0.0)
    for _ in range(4000):
        eps0, a, b = 10 ** rng.uniform(-1, 2), 10 ** rng.uniform(-1, 2), 10 ** rng.uniform(-1, 1.5)
        l1, l2, eps = 10 ** rng.uniform(-1, 1), 10 ** rng.uniform(-1, 1), 10 ** rng.uniform(-1.5, 1)
        t = 10 ** rng.uniform(-3, 1)
        aug = np.zeros((3, 3))
        aug[:2, :2] = np.array([[-l1 / eps, 1.0], [-l2 / eps**2, -b / eps0]]) * t
        aug[:2, 2] = np.array([l1 / eps, l2 / eps**2 - a / eps0**2]) * t
        ref = expm(aug)
        err = np.max(np.abs(expm3(aug) - ref)) / max(1.0, np.max(np.abs(ref)))
        norm = np.linalg.norm(aug, 1)
        key = next(k for k in bounds if norm < k)
        worst[key] = max(worst[key], err)
    for key, bound in bounds.items():
        assert worst[key] <= bound, (key, worst[key])
    # the paper's case exactly: (Phi, Gamma) for T = 0.1 s
    assert worst[1.0] > 0 or worst[10.0] > 0  # something was compared
    assert np.array_equal(expm3(np.zeros((3, 3))), np.eye(3))
    assert np.all(np.isnan(expm3(np.full((3, 3), np.nan))))


CASES = {
    "nominal": {},
    "dispersed": {"plant_parameters": {"density_factor": 1.1, "cd_factor": 0.9}},
    "measured": {"drag_rate": "measured"},
    "noisy": {"plant_parameters": {"accel_noise_std": 0.02, "noise_seed": 3}},
    **{f"Tc={tc:g},{disc}": {"controller_period": tc,
                             "controller_parameters": {"observer_discretization": disc}}
       for tc in (0.5, 1.0) for disc in ("exact", "euler", "rk4")},
    # the guidance modes (controller/modes.py) and the averaging accelerometer told to it
    "energy": {"controller_parameters": {"indexing": "energy"}},
    "energy,update,dispersed": {
        "plant_parameters": {"density_factor": 1.1, "cd_factor": 0.9},
        "controller_parameters": {"indexing": "energy", "range_update": True}},
    "time,update,dispersed": {
        "plant_parameters": {"density_factor": 1.1, "cd_factor": 0.9},
        "controller_parameters": {"range_update": True}},
    "averaged,Tc=1": {"controller_period": 1.0, "plant_parameters": {"accel_average_period": 1.0},
                      "controller_parameters": {"drag_average_period": 1.0}},
    "averaged,energy,Tc=1": {
        "controller_period": 1.0, "plant_parameters": {"accel_average_period": 1.0},
        "controller_parameters": {"drag_average_period": 1.0, "indexing": "energy"}},
}


@pytest.mark.parametrize("case", list(CASES))
def test_closed_loop_equals_the_python_guidance(case, plant_fmu, controller_fmu,
                                                native_guidance_fmu):
    """The Python plant flown by either guidance. Every recorded column agrees to 1e-10 of
    its own peak (measured: at most 4.4e-12, in drag_rate_error_estimate at T_c = 1 s, exact;
    2e-14 at T_c = 0.1 s; the difference is the last bits of numpy's BLAS 2x2 products and of
    scipy's expm against the C code). With `euler` the arithmetic is the same IEEE sequence
    (same libm, no matrix products): bit-identical.

    The modes and the told averaging accelerometer (measured, worst column relative to its
    peak): energy indexing 2.1e-14; time + range update (density x1.1, C_D x0.9: the scale
    moves 7.9 % off 1, 5.2 % with energy indexing) 1.1e-11; averaged T_c = 1 s, time 2.2e-14 and energy 2.2e-14; energy +
    range update dispersed 9.7e-10 in bank_angle: the first last-bit difference (t = 33 s)
    is amplified by the saturating loop near the end of the flight (4.9e-12 m/s2 in the drag
    error, 5e-9 m in downrange at t = 231 s), so that case gets 3e-9."""
    kw = CASES[case]
    py, py_error = _fly(EntryExperiment(plant_fmu=plant_fmu, controller_fmu=controller_fmu, **kw))
    c, c_error = _fly(EntryExperiment(plant_fmu=plant_fmu, controller_fmu=native_guidance_fmu,
                                      **kw))
    if case == "Tc=1,euler":  # beyond Euler's limit T_c < 0.698 s: both stop, same place
        assert "observer diverged at t = 91.0 s (step 1.0 s, euler)" in py_error
        assert py_error.splitlines()[-1] == c_error.splitlines()[-1]
    else:
        assert py_error is None and c_error is None
        assert py.summary["termination"] == c.summary["termination"] == "velocity-trigger"
    assert len(py.result.time) == len(c.result.time)
    assert set(py.result.columns) == set(c.result.columns)
    worst = {}
    for name, x in py.result.columns.items():
        y = c.result.columns[name]
        if "euler" in case:
            assert np.array_equal(x, y, equal_nan=True), name
        scale = max(1e-300, float(np.nanmax(np.abs(x))))
        worst[name] = float(np.nanmax(np.abs(x - y))) / scale
    bound = 3e-9 if case == "energy,update,dispersed" else 1e-10
    for name, w in worst.items():
        assert w <= bound, (name, w)
    if "update" in case:  # a draw where the update matters: the scale moves off 1
        assert np.nanmax(np.abs(py.result.columns["controller.range_scale"] - 1.0)) > 0.01
    assert c.summary["downrange_error_km"] == pytest.approx(py.summary["downrange_error_km"],
                                                            rel=1e-9, abs=1e-9)


def _fly(exp):
    """(the run, None) or (the partial run, the error message)."""
    try:
        return run(exp), None
    except CosimulationError as err:
        return err.partial_run, str(err)


def _messages(fmu, parameters, steps=(), unchecked=False):
    """Initialize a guidance FMU and step it; the messages of the first failure. unchecked:
    the values go to the FMU without the master's own check of min/max first."""
    comp = open_component("controller", fmu)
    if unchecked:
        comp.check_parameters = lambda values: None
    try:
        comp.initialize(0.0, parameters)
        handles = comp.input_handles([v.name for v in interface.GUIDANCE_VARIABLES
                                      if v.causality == "input"])
        t = 0.0
        for values, h in steps:
            comp.set_inputs(handles, values)
            comp.get_outputs()
            comp.do_step(t, h)
            t += h
    except ComponentError as err:  # (pythonfmu adds its own line when a get refuses: fatal)
        return err.function.split("(")[0].replace("fmi2", ""), [
            m for m in err.messages if not m.startswith("Fatal py exception")]
    finally:
        comp.close()
    return None, ()


# the inputs longitude, latitude, heading at their start values (the entry point, east)
TAIL = [0.0, 0.0, 0.5 * math.pi]
GOOD = [0.05, 0.01, 6000.0, -0.2, 3.52e6, 0.0, 1.0e5, *TAIL]  # ..., drag_rate, downrange, ...


@pytest.mark.parametrize("parameters,steps", [
    ({"eps": 0.0, "mu": 0.0, "observer_discretization": "trapezoid"}, []),
    ({"drag_rate_source": "guess"}, []),
    ({"indexing": "altitude", "range_update": True, "eps0": 0.0}, []),
    ({}, [(GOOD, 0.1), ([math.nan, 0.01, 6000.0, math.inf, 3.52e6, 0.0, math.nan, *TAIL], 0.1)]),
    ({}, [(GOOD, 0.1), ([0.05, 0.01, -3.0, -0.2, 3.52e6, 0.0, 1.0e5, *TAIL], 0.1)]),
    ({"observer_discretization": "euler"}, [(GOOD, 1.0)] * 40),
    ({}, [(GOOD, 0.1), ([0.05, 0.01, 1e200, -0.2, 3.52e6, 0.0, 1.0e5, *TAIL], 0.1)]),
    ({"lateral": True}, [(GOOD, 0.1), (GOOD[:7] + [0.1, math.nan, math.inf], 0.1)]),
    ({"lateral": True, "lateral_corridor_velocity_high": 100.0}, []),  # (below its low end)
], ids=["bad-parameters", "bad-source", "bad-modes", "non-finite-input", "negative-velocity",
        "divergence", "absurd-input", "non-finite-lateral-input", "bad-lateral"])
def test_error_messages_are_the_python_guidance_messages(controller_fmu, native_guidance_fmu,
                                                         parameters, steps, request):
    where_py, msgs_py = _messages(controller_fmu, parameters, steps)
    where_c, msgs_c = _messages(native_guidance_fmu, parameters, steps)
    assert msgs_py and msgs_c
    if request.node.callspec.id in ("non-finite-input", "absurd-input", "non-finite-lateral-input"):
        # non-finite outputs: the C guidance refuses the get, the Python one (which cannot
        # refuse a get through pythonfmu) logs the same message there and refuses the step
        assert (where_c, where_py) == ("Get", "DoStep")
    else:
        assert where_py == where_c
    assert msgs_c[-1] == msgs_py[-1]


@pytest.mark.parametrize("parameters", [
    {"drag_average_period": -1.0, "range_update_time_constant": 0.0,
     "range_update_freeze_range": -5.0},
    {"drag_average_period": math.inf, "range_update_time_constant": math.nan,
     "indexing": "altitude", "a": -1.0},
], ids=["negative", "non-finite"])
def test_mode_parameter_messages_are_the_python_guidance_messages(
        controller_fmu, native_guidance_fmu, parameters):
    """Values the master's min/max check would stop, sent to the FMUs as they are: both
    refuse them at the same call with the same message."""
    where_py, msgs_py = _messages(controller_fmu, parameters, unchecked=True)
    where_c, msgs_c = _messages(native_guidance_fmu, parameters, unchecked=True)
    assert msgs_py and msgs_c and where_py == where_c
    assert msgs_c[-1] == msgs_py[-1]
    assert "range_update_time_constant" in msgs_c[-1]


@pytest.mark.parametrize("values,output,named", [
    ([0.05, 0.01, 1e200, -0.2, 3.52e6, 0.0, 1.0e5, *TAIL], "bank_angle",
     "input velocity = 1e+200 is"),
    ([0.05, 0.01, 6000.0, -0.2, 1e-160, 0.0, 1.0e5, *TAIL], "bank_angle",
     "input radius = 1e-160 is"),
    ([0.05, 0.01, 1e200, -0.2, 1e-160, 0.0, 1.0e5, *TAIL], "bank_angle",  # neither alone: all
     "inputs drag_accel = 0.05, lift_accel = 0.01, velocity = 1e+200, flight_path_angle = "
     "-0.2, radius = 1e-160, drag_rate = 0.0, downrange = 100000.0, longitude = 0.0, "
     "latitude = 0.0, heading = 1.5707963267948966 are"),
], ids=["huge-velocity", "tiny-radius", "two-at-fault"])
def test_a_finite_absurd_input_never_gives_an_ok_nan(controller_fmu, native_guidance_fmu,
                                                     values, output, named):
    """Finite inputs the law cannot compute with (its bank command came out NaN with OK,
    and the plant refused it a step later): the C guidance refuses the output (discard from
    fmi2GetReal) and the step, naming the input at fault (put back to its start value
    alone, it gives finite outputs; when none does alone, all are named). The Python
    guidance logs the same message at the get, which pythonfmu cannot refuse safely, and
    refuses the step with it."""
    from fmpy.fmi1 import FMICallException

    ins = [v.name for v in interface.GUIDANCE_VARIABLES if v.causality == "input"]
    said = []
    for fmu in (native_guidance_fmu, controller_fmu):
        md, comp, messages = _slave(fmu)
        s = comp.fmu
        vr = {v.name: v.valueReference for v in md.modelVariables}
        try:
            s.setupExperiment(startTime=0.0)
            s.enterInitializationMode()
            s.exitInitializationMode()
            s.setReal([vr[n] for n in ins], values)
            if fmu == native_guidance_fmu:
                with pytest.raises(FMICallException) as info:
                    s.getReal([vr[output]])
                assert info.value.status == 2
                assert s.getReal([vr["drag_ref"]])[0] > 0.0  # a finite output still reads
            else:
                assert not math.isfinite(s.getReal([vr[output]])[0])
            text = messages[-1][1]
            assert messages[-1][0] == 3
            assert f"non-finite output at t = 0.0 s: {output} = " in text
            assert named in text and text.endswith("out of the guidance's range")
            messages.clear()
            with pytest.raises(FMICallException) as info:
                s.doStep(0.0, 0.1)
            assert info.value.status == 2 and messages[-1][1] == text
            said.append(text)
        finally:
            comp.close()
    assert said[0] == said[1]


def test_no_control_authority_saturates_with_an_unbounded_unsaturated_cosine(
        controller_fmu, native_guidance_fmu):
    """No drag and no lift measured (a quantized accelerometer before the atmosphere): the
    law has no control authority, its cosine before saturation is -inf, output as the
    finite -U_RAW_LIMIT (masters refuse an infinite output; the sign and |u| > 1 kept), and
    the command the saturated pi: both guidances return it with OK and take the step."""
    ins = [v.name for v in interface.GUIDANCE_VARIABLES if v.causality == "input"]
    for fmu in (native_guidance_fmu, controller_fmu):
        md, comp, messages = _slave(fmu)
        s = comp.fmu
        vr = {v.name: v.valueReference for v in md.modelVariables}
        try:
            s.setupExperiment(startTime=0.0)
            s.enterInitializationMode()
            s.exitInitializationMode()
            s.setReal([vr[n] for n in ins], [0.0, 0.0, 6000.0, -0.2, 3.52e6, 0.0, 1.0e5, *TAIL])
            assert s.getReal([vr["bank_angle"], vr["bank_cos_unsaturated"]]) == [
                math.pi, -U_RAW_LIMIT]
            s.doStep(0.0, 0.1)
            assert not [m for st, m in messages if st >= 2]
        finally:
            comp.close()


def _slave(fmu):
    """(model description, fmpy slave, the list its log messages go to): an open_component's
    instance, called directly."""
    comp = open_component("g", fmu)
    return comp.model_description, comp, comp.messages


@pytest.mark.parametrize("modes", [False, True], ids=["time", "energy+update+lateral"])
def test_fmu_state_restores_and_rollback_without_it_is_refused(native_guidance_fmu, modes):
    """The FMU state holds the observer and, with the modes, the range-update scale and the
    lateral logic's state."""
    from fmpy.fmi1 import FMICallException

    md, comp, messages = _slave(native_guidance_fmu)
    s = comp.fmu
    log = _Texts(messages)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    ins = [vr[v.name] for v in interface.GUIDANCE_VARIABLES if v.causality == "input"]
    outs = [vr["bank_angle"], vr["drag_error_estimate"], vr["drag_rate_error_estimate"],
            vr["range_scale"]]
    try:
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        if modes:
            s.setString([vr["indexing"]], ["energy"])
            s.setBoolean([vr["range_update"], vr["lateral"]], [True, True])
        s.exitInitializationMode()
        s.setReal(ins, GOOD)
        s.doStep(0.0, 0.1)
        state = s.getFMUstate()
        s.setReal(ins, GOOD)
        s.doStep(0.1, 0.1)
        after = s.getReal(outs)
        with pytest.raises(FMICallException):  # back in time without a state: refused
            s.doStep(0.1, 0.1)
        assert "no rollback" in log[-1] and "0.1" in log[-1]
        s.setFMUstate(state)
        s.setReal(ins, GOOD)
        s.doStep(0.1, 0.1)
        assert s.getReal(outs) == after
        assert (after[3] != 1.0) == modes  # the scale moved (and was restored)
        with pytest.raises(FMICallException):
            s.serializeFMUstate(state)
        assert "canSerializeFMUstate is false" in log[-1]
        s.freeFMUstate(state)
    finally:
        comp.close()


class _Texts:
    """The message texts of a list of (status, text)."""

    def __init__(self, messages):
        self.messages = messages

    def __getitem__(self, i):
        return self.messages[i][1]


def test_reference_table_with_more_columns_loads_and_a_broken_one_is_refused(
        native_guidance_fmu, tmp_path):
    """A table with columns after the ten it needs (a later table format) gives the same
    guidance; a table it cannot read fails fmi2Instantiate with the file and line named."""
    from fmpy import extract

    from entry_cosim.errors import FmuLoadError

    def with_table(lines, name):
        folder = extract(str(native_guidance_fmu), str(tmp_path / name))
        (tmp_path / name / "resources" / "reference_trajectory.csv").write_text(
            "\n".join(lines) + "\n")
        return folder

    lines = REFERENCE_CSV.read_text().splitlines()
    wider = [ln if ln.startswith("#") else ln + (",extra_col" if ln.startswith("time") else ",1.5")
             for ln in lines]
    outs = []
    for folder in (extract(str(native_guidance_fmu), str(tmp_path / "plain")),
                   with_table(wider, "wider")):
        comp = open_component("controller", native_guidance_fmu, unzip_dir=folder)
        try:
            comp.initialize(0.0, {})
            handles = comp.input_handles([v.name for v in interface.GUIDANCE_VARIABLES
                                          if v.causality == "input"])
            comp.set_inputs(handles, GOOD)
            comp.do_step(0.0, 0.1)
            comp.do_step(0.1, 0.1)
            outs.append(comp.get_outputs())
        finally:
            comp.close()
    assert outs[0] == outs[1]
    broken = lines[:20] + [lines[20].replace(",", ";", 1)]
    with pytest.raises(FmuLoadError, match=r"reference_trajectory.csv, line 21"):
        open_component("controller", native_guidance_fmu, unzip_dir=with_table(broken, "broken"))


@pytest.mark.parametrize("which", ["c", "python"])
@pytest.mark.parametrize("target_longitude,sign", [(0.0, 1.0), (-0.0, 1.0), (5e-324, 1.0),
                                                   (-5e-324, -1.0)])
def test_first_lateral_sample_at_zero_offset_turns_right_in_both_guidances(
        controller_fmu, native_guidance_fmu, which, target_longitude, sign):
    """s = -sign(delta), +1 when delta = 0 (controller/lateral.py), in the C port too. Heading
    north from (0, 0) with the target on that meridian (target_latitude 0.1 rad): delta is
    exactly 0 and the first bank is positive; the target one denormal east (on the right,
    delta < 0) gives +, one west (delta > 0) gives -."""
    fmu = native_guidance_fmu if which == "c" else controller_fmu
    comp = open_component("controller", fmu)
    try:
        comp.initialize(0.0, {"lateral": True, "target_longitude": target_longitude,
                              "target_latitude": 0.1})
        names = ["heading", "longitude", "latitude", "drag_accel", "lift_accel"]
        comp.set_inputs(comp.input_handles(names), [0.0, 0.0, 0.0, 5.0, 1.0])
        comp.do_step(0.0, 1.0)
        out = dict(zip(comp.output_names, comp.get_outputs()))
    finally:
        comp.close()
    assert (out["target_offset"] == 0.0) == (target_longitude == 0.0)
    assert math.copysign(1.0, out["bank_angle"]) == sign and out["bank_angle"] != 0.0


def _two_lateral_samples(fmu, corridor=1000.0):
    """Two samples of the lateral logic, 30 s apart, heading north from (0, 0): the first
    with the target 1e-4 rad west (delta > 0: s = -1), the second from 2e-4 rad east of
    it (delta < 0). (second delta, the two banks)."""
    comp = open_component("controller", fmu)
    try:
        comp.initialize(0.0, {"lateral": True, "target_longitude": -1e-4,
                              "target_latitude": 0.1, "lateral_corridor_low": corridor,
                              "lateral_corridor_high": corridor,
                              "lateral_reversal_max_swing": math.pi})
        names = ["heading", "longitude", "latitude", "drag_accel", "lift_accel"]
        handles = comp.input_handles(names)
        comp.set_inputs(handles, [0.0, 0.0, 0.0, 5.0, 1.0])
        comp.do_step(0.0, 30.0)
        first = dict(zip(comp.output_names, comp.get_outputs()))
        comp.set_inputs(handles, [0.0, -2e-4, 0.0, 5.0, 1.0])
        comp.do_step(30.0, 30.0)
        second = dict(zip(comp.output_names, comp.get_outputs()))
    finally:
        comp.close()
    return second["target_offset"], first["bank_angle"], second["bank_angle"]


@pytest.mark.parametrize("which", ["c", "python"])
def test_reversal_exactly_at_the_corridor_edge_is_not_one(controller_fmu, native_guidance_fmu,
                                                          which):
    """s = -1 reverses when delta < -d, strictly (controller/lateral.py), in the C port too:
    the corridor set to exactly the second sample's |delta| keeps the sign; one ulp
    narrower, it reverses."""
    fmu = native_guidance_fmu if which == "c" else controller_fmu
    offset, b1, _ = _two_lateral_samples(fmu)
    assert b1 < 0.0 and offset < -300.0  # about -338 m
    edge = -offset
    _, b1, b2 = _two_lateral_samples(fmu, edge)
    assert b1 < 0.0 and b2 < 0.0  # on the edge: inside
    _, b1, b2 = _two_lateral_samples(fmu, math.nextafter(edge, 0.0))
    assert b1 < 0.0 and b2 > 0.0  # one ulp outside: reversed
