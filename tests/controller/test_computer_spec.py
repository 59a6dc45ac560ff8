"""controller/ is the guidance's one specification: the C guidance (DragGuidanceC.fmu, built
from fmu_src/native/csrc/drag_guidance/model.c) walked over the same inputs as the Python guidance
computer (controller/computer.py) gives the same outputs at every sample, and refuses the
same parameters with the same messages, from the one parameter table
(controller/parameters.py)."""

from __future__ import annotations

import dataclasses
import math
import os

import numpy as np
import pytest

from entry_cosim.components.fmu import FmuComponent
from entry_cosim.controller import (DATA_FILE, GuidanceComputer, GuidanceInputs,
                                    GuidanceOutputs, GuidanceSettings, ReferenceProfile,
                                    parameters)
from entry_cosim.controller.lateral import PARAMETERS as LATERAL_PARAMETERS
from entry_cosim.controller.lateral import LateralSettings
from entry_cosim.controller.modes import INDEXINGS, EnergyReference
from entry_cosim.controller.observer import DISCRETIZATIONS
from entry_cosim.errors import ComponentError
from entry_cosim.fmu_src.contract import interface
from entry_cosim.fmu_src.native.models import CSRC

pytestmark = pytest.mark.fmu

MODEL_H = CSRC / "drag_guidance" / "model.h"
DEG = math.pi / 180.0
STARTS = {v.name: v.start for v in interface.GUIDANCE_VARIABLES if v.causality == "parameter"}


# -- the parameter table ----------------------------------------------------------------

def test_the_c_parameter_table_is_the_one_written_from_controller():
    """model.h holds c_table() between its markers; ENTRY_COSIM_REGENERATE=1 rewrites it."""
    text = MODEL_H.read_text()
    head, _, rest = text.partition(parameters.BEGIN_C)
    _, _, tail = rest.partition(parameters.END_C)
    current = head + parameters.c_table() + tail
    if os.environ.get("ENTRY_COSIM_REGENERATE") == "1" and current != text:
        MODEL_H.write_text(current)
    assert parameters.BEGIN_C in text and parameters.END_C in text
    assert text == current, "model.h is out of date: ENTRY_COSIM_REGENERATE=1 pytest " + __file__


def test_the_parameter_table_agrees_with_the_variable_table():
    """Every table row is a guidance parameter of the same kind and unit; its limits are the
    variable's declared min/max; the allowed words are the contract's. The variable table's
    other parameters are the Booleans range_update and lateral and target_downrange (any
    value). The lateral_* rows are controller/lateral.py's table, defaults included."""
    var = {v.name: v for v in interface.GUIDANCE_VARIABLES}
    for p in parameters.PARAMETERS:
        v = var[p.name]
        assert v.causality == "parameter" and v.kind == p.kind, p.name
        assert (v.unit if v.kind == "Real" else "") == p.unit, p.name
        if p.limits is not None:
            assert p.limits == (v.min, v.max), p.name
        elif p.kind == "Real":
            assert (v.min, v.max) == (p.lower, None), p.name
        assert p.accepts(v.start), p.name  # the start values pass
    assert set(STARTS) - set(parameters.NAMES) == {"range_update", "lateral",
                                                   "target_downrange"}
    defaults = LateralSettings()
    assert len(interface.LATERAL_PARAMETERS) == len(LATERAL_PARAMETERS)
    for (name, unit, low, high, _), row in zip(LATERAL_PARAMETERS,
                                               interface.LATERAL_PARAMETERS):
        assert row[:4] + row[5:] == (name, unit, low, high, getattr(defaults, name)), name
        v, p = var["lateral_" + name], parameters.PARAMETERS[parameters.NAMES.index(
            "lateral_" + name)]
        assert (v.start, v.min, v.max, p.lower, p.upper) == (
            getattr(defaults, name), low, high, low, high), name
    # the computer's own defaults of the lateral settings are the FMU's start values
    settings = GuidanceSettings.from_parameters(STARTS)
    for f in dataclasses.fields(GuidanceSettings):
        if f.default is not dataclasses.MISSING:
            assert getattr(settings, f.name) == f.default, f.name
    assert parameters.DRAG_RATE_SOURCES == interface.DRAG_RATE_SOURCES
    assert INDEXINGS == interface.INDEXINGS
    assert [p.words for p in parameters.PARAMETERS if p.kind == "String"] == [
        parameters.DRAG_RATE_SOURCES, DISCRETIZATIONS, INDEXINGS]


def _refused(fmu, values):
    """The C guidance's messages at exit of initialization with these parameter values sent
    as they are (the master's own min/max check off), [] if it accepts them."""
    comp = FmuComponent("controller", fmu)
    comp.check_parameters = lambda values: None
    try:
        comp.initialize(0.0, values)
    except ComponentError as err:
        return [m for m in err.messages if "invalid parameters" in m]
    finally:
        comp.close()
    return []


def _bad_values(p):
    if p.kind == "String":
        return ["nonsense", ""]
    edge = p.lower - 1.0 if p.closed else p.lower
    above = [math.nextafter(p.upper, math.inf)] if p.upper < math.inf else []
    return [edge, math.nan, math.inf, -math.inf] + above


def test_every_rule_refuses_in_c_what_the_table_refuses_with_its_message(native_guidance_fmu):
    """Each row: its refused values (the edge of the rule, non-finite numbers, an unknown
    word) give the C guidance's "invalid parameters: <problems()>" message; its edge values
    that the rule accepts pass; all rows wrong at once are said in the table's order."""
    everything = {}
    for p in parameters.PARAMETERS:
        for x in _bad_values(p):
            said = _refused(native_guidance_fmu, {p.name: x})
            want = parameters.problems({p.name: x})
            assert len(want) == 1 and said == [f"[controller] invalid parameters: {want[0]}"]
        everything[p.name] = _bad_values(p)[0]
        if p.kind == "Real":  # the accepted edge: the bound itself when closed, else just above
            ok = [p.lower if p.closed else math.nextafter(p.lower, math.inf)]
            ok += [p.upper] if p.upper < math.inf else []
            for x in ok:
                if p.name in (parameters.CORRIDOR_LOW, parameters.CORRIDOR_HIGH):
                    continue  # (their edges meet the rule between the two: below)
                assert parameters.problems({p.name: x}) == []
                assert _refused(native_guidance_fmu, {p.name: x}) == [], p.name
    want = parameters.problems(everything)
    assert len(want) == len(parameters.PARAMETERS)
    assert _refused(native_guidance_fmu, everything) == [
        "[controller] invalid parameters: " + "; ".join(want)]
    # the corridor's wide end must be above its narrow end (each alone in its range)
    for values in ({parameters.CORRIDOR_HIGH: 400.0},
                   {parameters.CORRIDOR_LOW: 7000.0, parameters.CORRIDOR_HIGH: 7000.0}):
        want = parameters.problems(values)
        assert want == [f"lateral_corridor_velocity_high = {values[parameters.CORRIDOR_HIGH]}: "
                        "must be above lateral_corridor_velocity_low = "
                        f"{values.get(parameters.CORRIDOR_LOW, 503.0)}"]
        assert _refused(native_guidance_fmu, values) == [
            f"[controller] invalid parameters: {want[0]}"]
    assert _refused(native_guidance_fmu, {parameters.CORRIDOR_LOW: 0.0,
                                          parameters.CORRIDOR_HIGH: 1.0e4}) == []


def test_a_configuration_is_held_to_the_declared_range_else_to_the_rule():
    assert parameters.problems({"range_update_time_constant": 0}, configuration=True) == [
        "range_update_time_constant = 0: outside [0.001, 10000] s"]
    assert parameters.problems({"range_update_time_constant": 0}) == [
        "range_update_time_constant = 0: must be a finite number > 0 s"]
    assert parameters.problems({"range_update_freeze_range": 2e6, "eps": -1},
                               configuration=True) == [
        "eps = -1: must be a finite number > 0",
        "range_update_freeze_range = 2e+06: outside [0, 1e+06] m"]


# -- the walk ---------------------------------------------------------------------------

PROFILE = ReferenceProfile.load(DATA_FILE)
INPUT_NAMES = [v.name for v in interface.GUIDANCE_VARIABLES if v.causality == "input"]
OUTPUT_NAMES = [v.name for v in interface.GUIDANCE_VARIABLES if v.causality == "output"]
REAL_OUTPUTS = [v.name for v in interface.GUIDANCE_VARIABLES
                if v.causality == "output" and v.kind == "Real"]
INTEGER_OUTPUTS = [v.name for v in interface.GUIDANCE_VARIABLES
                   if v.causality == "output" and v.kind == "Integer"]


def test_the_computer_speaks_the_fmu_variables():
    """The Python FMU copies by these names, the C one by field: the same lists, in order."""
    assert list(GuidanceInputs._fields) == INPUT_NAMES
    assert list(GuidanceOutputs._fields) == OUTPUT_NAMES


def _inputs(h: float, n: int) -> np.ndarray:
    """n samples t_k = k h along the reference flight, with the drag off its reference by up
    to 4 % (the law, open loop here, saturates often but not always), the lift at L/D = 0.18,
    the drag rate that of the perturbed drag, the downrange 3 % short of the reference's (so
    a range update moves the scale), the vehicle on the equator at the reference's
    downrange with its heading swinging 1.5 deg either side of east every 50 s (the target
    offset crosses the lateral corridor both ways). Columns in INPUT_NAMES order."""
    t = np.arange(n) * h
    w = 2.0 * math.pi / 40.0
    factor = 1.0 + 0.04 * np.sin(w * t)
    d_ref = PROFILE.drag_values(t)
    d_rate = np.array([PROFILE.drag(x)[1] for x in t])
    drag = d_ref * factor
    rate = d_rate * factor + d_ref * 0.04 * w * np.cos(w * t)
    radius = PROFILE.state("altitude", t) + 3397.0e3
    return np.column_stack([drag, 0.18 * drag, PROFILE.state("velocity", t),
                            PROFILE.state("flight_path_angle", t), radius, rate,
                            0.97 * PROFILE.state("downrange", t),
                            PROFILE.state("downrange", t) / 3397.0e3, 0.0 * t,
                            0.5 * math.pi + 1.5 * DEG * np.sin(2.0 * math.pi * t / 50.0)])


def _walk_python(params: dict, h: float, u: np.ndarray) -> np.ndarray:
    computer = GuidanceComputer(GuidanceSettings.from_parameters({**STARTS, **params}),
                                PROFILE, EnergyReference(PROFILE))
    out, t = [], 0.0
    for k, row in enumerate(u):
        out.append(computer.sample(t, GuidanceInputs(*row.tolist())))
        computer.step(h)
        assert not computer.diverged
        t = k * h + h  # the time both FMUs keep after doStep(t_k = k h, h)
    return np.array(out)


def _walk_c(fmu, params: dict, h: float, u: np.ndarray) -> np.ndarray:
    """The C guidance through fmpy: set the inputs at t_k, read the outputs, step."""
    comp = FmuComponent("controller", fmu)
    try:
        comp.initialize(0.0, params)
        s = comp.fmu
        vr = {v.name: v.valueReference for v in comp.model_description.modelVariables}
        ins, outs = [vr[n] for n in INPUT_NAMES], [vr[n] for n in REAL_OUTPUTS]
        ints = [vr[n] for n in INTEGER_OUTPUTS]
        out = []
        for k, row in enumerate(u):
            s.setReal(ins, row.tolist())
            got = dict(zip(REAL_OUTPUTS, s.getReal(outs)))
            got.update(zip(INTEGER_OUTPUTS, s.getInteger(ints)))
            out.append([got[n] for n in OUTPUT_NAMES])
            s.doStep(k * h, h)
    finally:
        comp.close()
    return np.array(out)


# (parameters, sample period h [s])
WALKS = {
    "time": ({}, 0.1),
    "time,measured": ({"drag_rate_source": "measured"}, 0.1),
    "time,update": ({"range_update": True}, 0.1),
    "time,update,euler": ({"range_update": True, "observer_discretization": "euler"}, 0.2),
    "time,window,rk4": ({"drag_average_period": 0.5, "observer_discretization": "rk4"}, 0.5),
    "energy": ({"indexing": "energy"}, 0.1),
    "energy,update,measured": ({"indexing": "energy", "range_update": True,
                                "drag_rate_source": "measured"}, 0.1),
    "energy,window,euler": ({"indexing": "energy", "drag_average_period": 0.5,
                             "observer_discretization": "euler"}, 0.5),
    "energy,update,rk4": ({"indexing": "energy", "range_update": True,
                           "observer_discretization": "rk4"}, 0.5),
    # the lateral logic: its defaults; reversals at any swing 5 s apart with a 1 rad margin
    # and the range update frozen at 500 km (target_downrange short of the walk's end);
    # Euler's observer and the measured drag rate (bit for bit)
    "time,lateral": ({"lateral": True}, 0.1),
    "energy,update,lateral,swing,frozen": ({
        "indexing": "energy", "range_update": True, "lateral": True,
        "target_downrange": 500.0e3, "lateral_reversal_min_interval": 5.0,
        "lateral_reversal_max_swing": math.pi, "lateral_bank_margin": 1.0}, 0.1),
    "time,lateral,euler,measured": ({"lateral": True, "observer_discretization": "euler",
                                     "drag_rate_source": "measured",
                                     "lateral_corridor_exponent": 2.0}, 0.2),
    # the guidance told its actuator (controller/bank_model.py): the limits with the
    # lateral logic (reversals the way the lift cost picks, the swing's cost from the
    # model), a slower one fed to the observer with Euler's (bit for bit), rate only, and
    # without the lateral logic at a long period
    "energy,update,lateral,actuator": ({"indexing": "energy", "range_update": True,
                                        "lateral": True, "bank_rate_limit": 20.0 * DEG,
                                        "bank_acceleration_limit": 5.0 * DEG}, 0.1),
    "time,lateral,actuator,feed,euler": ({"lateral": True, "observer_discretization": "euler",
                                          "bank_rate_limit": 10.0 * DEG,
                                          "bank_acceleration_limit": 2.0 * DEG,
                                          "bank_model_feed": 1.0,
                                          "lateral_reversal_min_interval": 5.0}, 0.2),
    "time,lateral,actuator,rate-only": ({"lateral": True, "bank_rate_limit": 20.0 * DEG}, 0.1),
    "energy,actuator,rk4": ({"indexing": "energy", "observer_discretization": "rk4",
                             "bank_rate_limit": 20.0 * DEG,
                             "bank_acceleration_limit": 5.0 * DEG}, 0.5),
}


@pytest.mark.parametrize("case", list(WALKS))
def test_the_c_guidance_walks_as_the_python_computer(native_guidance_fmu, case):
    """Every output at every sample of a 200 s walk. Euler's observer is the same IEEE
    sequence in both (no matrix products): bit for bit. With `exact` and `rk4` the observer's
    (Phi, Gamma) come from scipy's expm / numpy's BLAS 2x2 products in Python and expm3.c /
    plain loops in C, which differ in the last bits; everything else is the same operation
    sequence, so what the observer does not feed is bit for bit: the first sample (observer
    at zero), and with the measured drag rate every output but the observer's own three.
    Measured, worst difference relative to the output's peak: the observer's outputs 2e-14
    (drag_rate_error_estimate), the command 5e-13 (bank_cos, time and energy indexing with
    the observer: u = nu / g0 with g0 near 0 early in the walk amplifies the observer's
    last bits); the range-update scale bit for bit in every case. The lateral logic: the
    target offset and the corridor bit for bit in every case, the reversals at the same
    samples, the bank's sign the same at every sample (measured: 8, 3 and 8 reversals; the
    bank 2e-13 of its peak with the observer, bit for bit with Euler's)."""
    params, h = WALKS[case]
    u = _inputs(h, int(round(200.0 / h)))
    py = _walk_python(params, h, u)
    c = _walk_c(native_guidance_fmu, params, h, u)
    assert np.isfinite(py).all() and py.shape == c.shape
    assert np.array_equal(py[0], c[0])
    observer = [OUTPUT_NAMES.index(n) for n in ("drag_rate_estimate", "drag_error_estimate",
                                                "drag_rate_error_estimate")]
    if "euler" in case:
        assert np.array_equal(py, c)
    if "measured" in case:
        rest = [i for i in range(len(OUTPUT_NAMES)) if i not in observer]
        assert np.array_equal(py[:, rest], c[:, rest])
    i_scale = OUTPUT_NAMES.index("range_scale")
    assert np.array_equal(py[:, i_scale], c[:, i_scale])
    rel = np.max(np.abs(py - c), axis=0) / np.maximum(np.max(np.abs(py), axis=0), 1e-300)
    # (told its actuator, the observer's disturbance gain adds an expm/BLAS difference of
    # its own: measured 5.9e-14 with rk4 at 0.5 s)
    assert max(rel[observer]) <= (1e-13 if "actuator" in case else 5e-14), rel
    assert max(rel) <= 1e-12, rel
    col = {n: py[:, i] for i, n in enumerate(OUTPUT_NAMES)}
    # what the walk covers: saturated and unsaturated commands, a moving scale with the update
    assert (np.abs(col["bank_cos_unsaturated"]) > 1.0).any()
    assert (np.abs(col["bank_cos_unsaturated"]) < 1.0).any()
    moved = np.max(np.abs(col["range_scale"] - 1.0))
    assert (moved > 1e-3) if "update" in case else (moved == 0.0)
    if "measured" in case:
        assert np.array_equal(col["drag_rate_used"], u[:, INPUT_NAMES.index("drag_rate")])
    else:
        assert np.array_equal(col["drag_rate_used"], col["drag_rate_estimate"])
    for name in ("target_offset", "lateral_corridor", "bank_reversals"):
        assert np.array_equal(col[name], c[:, OUTPUT_NAMES.index(name)]), name
    rev, bank = col["bank_reversals"], col["bank_angle"]
    if "actuator" in case:  # the command is the way to the law's bank the model plans
        law = np.arccos(col["bank_cos"])
        slewing = np.abs(np.abs(bank) - law) > 1e-3
        assert slewing.any() and (~slewing).any()
        assert (rev[-1] >= 2) if "lateral" in case else (rev == 0).all()
        if "lateral" in case:
            assert np.array_equal(np.sign(bank), np.sign(c[:, OUTPUT_NAMES.index("bank_angle")]))
        return
    if "lateral" not in case:
        assert (rev == 0).all() and (bank >= 0.0).all()
        return
    assert np.array_equal(np.sign(bank), np.sign(c[:, OUTPUT_NAMES.index("bank_angle")]))
    lat = LateralSettings(**{n[len("lateral_"):]: x for n, x in params.items()
                             if n.startswith("lateral_")})
    # the margin holds, and is reached (the law saturated), the cosine is the bank's
    mag = np.abs(bank)
    assert mag.min() >= lat.bank_margin and mag.max() <= math.pi - lat.bank_margin
    assert ((mag - lat.bank_margin < 1e-12) | (math.pi - lat.bank_margin - mag < 1e-12)).any()
    np.testing.assert_allclose(np.cos(bank), col["bank_cos"], rtol=0, atol=1e-15)
    # reversals happen, never closer than the least interval, each where the target left
    # the corridor on the side the bank turned away from
    k = np.flatnonzero(np.diff(rev)) + 1
    assert len(k) >= 3 and (np.diff(rev) >= 0).all()
    assert (np.diff(k * h) >= lat.reversal_min_interval - 1e-9).all()
    off, d = col["target_offset"], col["lateral_corridor"]
    assert (np.abs(off[k]) > d[k]).all()
    assert (np.sign(bank[k]) == -np.sign(bank[k - 1])).all()
    assert (np.sign(bank[k]) == -np.sign(off[k])).all()  # now turning towards the target
    if "frozen" in case:  # no reversal once the scale is held, though the target leaves
        frozen = np.flatnonzero(np.diff(col["range_scale"]))[-1] + 1
        assert k[-1] < frozen and (np.abs(off[frozen:]) > d[frozen:]).any()


def test_inputs_the_computer_cannot_step_from_are_named():
    from entry_cosim.controller.computer import input_problem

    good = GuidanceInputs(0.05, 0.01, 6000.0, -0.2, 3.52e6, 0.0, 1.0e5)
    assert input_problem(0.0, good) is None
    assert input_problem(0.0, good._replace(drag_accel=1e308, lift_accel=1e308)) is None
    assert input_problem(0.5, good._replace(drag_accel=math.nan, downrange=math.inf)) == (
        "non-finite input at t = 0.5 s: drag_accel = nan, downrange = inf")
    assert input_problem(1.0, good._replace(radius=0.0)) == (
        "input radius = 0.0 at t = 1.0 s: must be > 0")
