"""Both native FMUs (FMI 2.0, and the FMI 3.0 builds) under abuse, through fmpy: random call
orders, NaN/inf/huge values for inputs and parameters, unknown value references, steps after
an error, many instances at once, thousands of instantiate/free cycles. Never a crash (it
would take the test process with it), a hang (every call is bounded) or a leak; every refused
call returns an FMI error status (discard or error) and logs a message that names the cause.

Hypothesis runs derandomized (the same examples on every machine) with a bounded number of
examples; the sequences are short, so the whole module takes a few seconds."""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from entry_cosim.components.factory import open_component

pytestmark = pytest.mark.fmu

SPECIAL = [math.nan, math.inf, -math.inf, 1e308, -1e308, 5e-324, 0.0, -0.0, 1e-300]
FLOATS = st.one_of(st.sampled_from(SPECIAL), st.floats(allow_nan=True, allow_infinity=True),
                   st.floats(-1e7, 1e7))
WORDS = st.one_of(st.sampled_from(["observer", "measured", "exact", "euler", "rk4", "time",
                                   "energy", ""]),
                  st.text(max_size=12))


def _ops(n_vars):
    vr = st.integers(0, n_vars + 3)  # a few beyond the last variable
    return st.lists(st.one_of(
        st.tuples(st.just("setup"), FLOATS),
        st.tuples(st.just("enter")), st.tuples(st.just("exit")),
        st.tuples(st.just("terminate")), st.tuples(st.just("reset")),
        st.tuples(st.just("set_real"), vr, FLOATS),
        st.tuples(st.just("set_string"), vr, WORDS),
        st.tuples(st.just("set_integer"), vr, st.integers(-2**31, 2**31 - 1)),
        st.tuples(st.just("set_boolean"), vr, st.booleans()),
        st.tuples(st.just("get_boolean"), vr),
        st.tuples(st.just("get_real"), st.lists(vr, max_size=5)),
        st.tuples(st.just("get_integer"), vr), st.tuples(st.just("get_string"), vr),
        st.tuples(st.just("step"), st.booleans(), FLOATS),
        st.tuples(st.just("state"),),
    ), max_size=30)


@pytest.fixture(scope="module")
def unzipped(native_plant_fmu, native_guidance_fmu, tmp_path_factory):
    from fmpy import extract

    out = {}
    for fmu in (native_plant_fmu, native_guidance_fmu):
        out[fmu.stem] = (fmu, extract(str(fmu), str(tmp_path_factory.mktemp(fmu.stem))))
    return out


def _outputs(comp):
    """Value references of the Real outputs that must be finite (MAY_BE_INFINITE: never
    NaN, but +-inf allowed)."""
    from entry_cosim.fmu_src.native.models import MAY_BE_INFINITE

    return {v.valueReference for v in comp.model_description.modelVariables
            if v.causality == "output" and v.type in ("Real", "Float64")
            and v.name not in MAY_BE_INFINITE}


def _play(fmu, unzip_dir, ops):
    from fmpy.fmi1 import FMICallException

    comp = open_component("fuzz", fmu, unzip_dir=unzip_dir)
    s, msgs = comp.fmu, comp.messages
    n_vars = len(comp.model_description.modelVariables)
    outputs = _outputs(comp)
    all_outputs = {v.valueReference for v in comp.model_description.modelVariables
                   if v.causality == "output"}
    t = 0.0
    try:
        for op in ops:
            msgs.clear()
            try:
                kind = op[0]
                if kind == "setup":
                    s.setupExperiment(startTime=op[1])
                    t = op[1]
                elif kind == "enter":
                    s.enterInitializationMode()
                elif kind == "exit":
                    s.exitInitializationMode()
                elif kind == "terminate":
                    s.terminate()
                elif kind == "reset":
                    s.reset()
                    t = 0.0
                elif kind == "set_real":
                    s.setReal([op[1]], [op[2]])
                elif kind == "set_string":
                    s.setString([op[1]], [op[2]])
                elif kind == "set_integer":
                    s.setInteger([op[1]], [op[2]])
                elif kind == "set_boolean":
                    s.setBoolean([op[1]], [op[2]])
                elif kind == "get_boolean":
                    s.getBoolean([op[1]])
                elif kind == "get_real":  # an output returned with OK is a number
                    for vr, x in zip(op[1], s.getReal(op[1])):
                        assert vr not in outputs or math.isfinite(x), (op, x)
                        assert not math.isnan(x) or vr not in all_outputs, (op, x)
                elif kind == "get_integer":
                    s.getInteger([op[1]])
                elif kind == "get_string":
                    s.getString([op[1]])
                elif kind == "step":
                    start = t if op[1] else op[2]
                    h = abs(op[2]) if op[1] else 0.1
                    s.doStep(start, h)
                    t = start + h
                elif kind == "state":
                    state = s.getFMUstate()
                    s.setFMUstate(state)
                    s.freeFMUstate(state)
            except FMICallException as exc:
                assert exc.status in (2, 3), (op, exc.status)
                texts = [m for status, m in msgs if status >= 2]
                assert texts and all(len(m) > 10 for m in texts), (op, msgs)
                if kind in ("set_real", "set_string", "set_integer", "set_boolean",
                            "get_integer", "get_string", "get_boolean") and op[1] >= n_vars \
                        and "not allowed in" not in texts[-1]:  # (a call refused in its mode)
                    assert f"value reference {op[1]}" in texts[-1], texts
                continue
            # accepted: nothing at error level was logged
            assert not [m for status, m in msgs if status >= 3], (op, msgs)
    finally:
        comp.close()


@settings(max_examples=120, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_random_call_sequences_never_crash_and_always_say_why(unzipped, data):
    for name in ("EntryPlantC", "DragGuidanceC"):
        fmu, folder = unzipped[name]
        from fmpy import read_model_description

        n = len(read_model_description(str(fmu)).modelVariables)
        ops = data.draw(_ops(n), label=name)
        _play(fmu, folder, ops)


@settings(max_examples=60, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(values=st.lists(FLOATS, min_size=10, max_size=10), gain=FLOATS, h=FLOATS,
       indexing=st.sampled_from(["time", "energy"]), update=st.booleans(),
       window=st.one_of(st.just(0.0), FLOATS), lateral=st.booleans())
def test_initialized_guidance_takes_any_inputs_and_gains(unzipped, values, gain, h, indexing,
                                                         update, window, lateral):
    """A sequence that gets past initialization: every input, a gain, the averaging window
    and the step size from the abusive set, in either indexing, with or without the range
    update and the lateral logic. Either the outputs are finite numbers and the step is
    taken, or the call is refused with the cause (a NaN or infinite output is never returned
    with OK)."""
    from entry_cosim.fmu_src.contract import interface

    vr = {v.name: i for i, v in enumerate(interface.GUIDANCE_VARIABLES)}
    inputs = [vr[v.name] for v in interface.GUIDANCE_VARIABLES if v.causality == "input"]
    outputs = [vr[v.name] for v in interface.GUIDANCE_VARIABLES
               if v.causality == "output" and v.kind == "Real"]
    ops = [("setup", 0.0), ("enter",), ("set_real", vr["l1"], gain),
           ("set_real", vr["drag_average_period"], window),
           ("set_string", vr["indexing"], indexing),
           ("set_boolean", vr["range_update"], update),
           ("set_boolean", vr["lateral"], lateral), ("exit",)]
    ops += [("set_real", i, v) for i, v in zip(inputs, values)]
    ops += [("get_real", outputs), ("step", True, h), ("step", True, 0.1)]
    fmu, folder = unzipped["DragGuidanceC"]
    _play(fmu, folder, ops)


def test_steps_after_an_error_are_refused_with_the_reason(unzipped):
    from fmpy.fmi1 import FMICallException

    fmu, folder = unzipped["EntryPlantC"]
    comp = open_component("p", fmu, unzip_dir=folder)
    s = comp.fmu
    vr = {v.name: v.valueReference for v in comp.model_description.modelVariables}
    try:
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.setReal([vr["mass"]], [math.nan])
        with pytest.raises(FMICallException):
            s.exitInitializationMode()
        assert "invalid parameter mass = nan" in comp.messages[-1][1]
        for _ in range(3):
            with pytest.raises(FMICallException):
                s.doStep(0.0, 0.1)
            assert "not allowed after an error" in comp.messages[-1][1]
            assert "invalid parameter" in comp.messages[-1][1]
        s.reset()  # and reset makes it usable again
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        s.setReal([vr["bank_cmd_deg"]], [50.0])
        s.doStep(0.0, 0.1)
        before = s.getFMUstate()
        with pytest.raises(FMICallException):  # a step of 1e9 s: 1e10 substeps, refused
            s.doStep(0.1, 1e9)
        assert "RK4 substeps" in comp.messages[-1][1]
        with pytest.raises(FMICallException):  # the step-failed state: no further step
            s.doStep(0.1, 0.1)
        assert "not allowed in the step-failed state" in comp.messages[-1][1]
        s.setFMUstate(before)  # a discarded step changed nothing: the state before it
        s.doStep(0.1, 0.1)
        s.freeFMUstate(before)
    finally:
        comp.close()


def _fly_steps(comp, density, n):
    """n steps of the plant with a constant bank, its downrange after them."""
    s = comp.fmu
    vr = {v.name: v.valueReference for v in comp.model_description.modelVariables}
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.setReal([vr["density_factor"]], [density])
    s.exitInitializationMode()
    s.setReal([vr["bank_cmd_deg"]], [50.0])
    return s, vr


def test_many_instances_at_once_keep_their_own_state(unzipped):
    fmu, folder = unzipped["EntryPlantC"]
    densities = np.linspace(0.8, 1.2, 48)
    comps = [open_component(f"p{i}", fmu, unzip_dir=folder) for i in range(len(densities))]
    try:
        slaves = [_fly_steps(c, d, 0) for c, d in zip(comps, densities)]
        for k in range(300):  # interleaved
            for s, _ in slaves:
                s.doStep(k * 0.1, 0.1)
        together = [s.getReal([vr["downrange"]])[0] for s, vr in slaves]
    finally:
        for c in comps:
            c.close()
    alone = []
    for d in densities[[0, 17, 47]]:
        c = open_component("solo", fmu, unzip_dir=folder)
        try:
            s, vr = _fly_steps(c, d, 0)
            for k in range(300):
                s.doStep(k * 0.1, 0.1)
            alone.append(s.getReal([vr["downrange"]])[0])
        finally:
            c.close()
    assert [together[0], together[17], together[47]] == alone
    assert len(set(together)) == len(together)


def _rss_kb() -> int:
    with open(f"/proc/{os.getpid()}/statm") as fh:
        return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") // 1024


@pytest.mark.skipif(not os.path.exists("/proc/self/statm"), reason="needs /proc")
def test_thousands_of_instantiate_free_cycles_do_not_leak(unzipped):
    """2000 instantiate / initialize / step / free cycles of each FMU on one loaded library
    (the guidance reads its 2300-row reference table each time). Resident memory after the
    first 200 cycles grows by less than 4 MB over the next 1800 (measured: < 0.3 MB; a leak
    of the table alone would be 100 MB)."""
    from fmpy.fmi2 import FMU2Slave

    for name in ("EntryPlantC", "DragGuidanceC"):
        fmu, folder = unzipped[name]
        comp = open_component("cycle", fmu, unzip_dir=folder)
        s: FMU2Slave = comp.fmu
        inputs = [v.valueReference for v in comp.model_description.modelVariables
                  if v.causality == "input"]
        values = [50.0] if name == "EntryPlantC" else [0.05, 0.01] + [None] * 5  # D, L > 0
        values = [x for x in values if x is not None]
        try:
            s.fmi2FreeInstance(s.component)  # (fmpy's freeInstance unloads the library too)
            before = None
            for i in range(2000):
                if i == 200:
                    before = _rss_kb()
                s.instantiate(callbacks=comp.fmi.callbacks, loggingOn=False)
                s.setupExperiment(startTime=0.0)
                s.enterInitializationMode()
                s.exitInitializationMode()
                s.setReal(inputs[:len(values)], values)
                s.doStep(0.0, 0.1)
                s.terminate()
                s.fmi2FreeInstance(s.component)
            grown = _rss_kb() - before
            assert grown < 4096, (name, grown)
            s.instantiate(callbacks=comp.fmi.callbacks, loggingOn=False)  # for comp.close()
            comp._component = s.component
        finally:
            comp._initialized = False
            comp.close()


def _play3(fmu, unzip_dir, ops):
    """The FMI 3.0 build under the same abuse (fmpy's FMU3Slave)."""
    from fmpy.fmi1 import FMICallException

    comp = open_component("fuzz3", fmu, unzip_dir=unzip_dir)
    s, msgs = comp.fmu, comp.messages
    outputs = _outputs(comp)
    all_outputs = {v.valueReference for v in comp.model_description.modelVariables
                   if v.causality == "output"}
    t = 0.0
    try:
        for op in ops:
            msgs.clear()
            kind = op[0]
            try:
                if kind == "setup":  # FMI 3.0: the start time comes with initialization
                    s.enterInitializationMode(startTime=op[1])
                    t = op[1]
                elif kind == "enter":
                    s.enterInitializationMode(startTime=0.0)
                    t = 0.0
                elif kind == "exit":
                    s.exitInitializationMode()
                elif kind == "terminate":
                    s.terminate()
                elif kind == "reset":
                    s.reset()
                    t = 0.0
                elif kind == "set_real":
                    s.setFloat64([op[1]], [op[2]])
                elif kind == "set_string":
                    s.setString([op[1]], [op[2]])
                elif kind == "set_integer":
                    s.setInt32([op[1]], [op[2]])
                elif kind == "get_real":  # an output returned with OK is a number
                    for vr, x in zip(op[1], s.getFloat64(op[1])):
                        assert vr not in outputs or math.isfinite(x), (op, x)
                        assert not math.isnan(x) or vr not in all_outputs, (op, x)
                elif kind == "get_integer":
                    s.getInt32([op[1]])
                elif kind == "get_string":
                    s.getString([op[1]])
                elif kind == "step":
                    start = t if op[1] else op[2]
                    h = abs(op[2]) if op[1] else 0.1
                    s.doStep(start, h)
                    t = start + h
                elif kind == "state":
                    state = s.getFMUState()
                    s.setFMUState(state)
                    s.freeFMUState(state)
            except FMICallException as exc:
                assert exc.status in (2, 3), (op, exc.status)
                texts = [m for status, m in msgs if status >= 2]
                assert texts and all(len(m) > 10 for m in texts), (op, msgs)
                continue
            assert not [m for status, m in msgs if status >= 3], (op, msgs)
    finally:
        comp.close()


@settings(max_examples=60, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_fmi3_builds_under_random_call_sequences(unzipped3, data):
    from fmpy import read_model_description

    for fmu, folder in unzipped3.values():
        n = len(read_model_description(str(fmu)).modelVariables)
        _play3(fmu, folder, data.draw(_ops(n), label=fmu.stem))


@pytest.fixture(scope="module")
def unzipped3(native_fmi3, tmp_path_factory):
    from fmpy import extract

    return {role: (fmu, extract(str(fmu), str(tmp_path_factory.mktemp(f"fmi3_{role}"))))
            for role, fmu in native_fmi3.items()}


def test_the_plant_never_returns_an_infinite_output_with_ok(unzipped):
    """A finite but absurd parameter (surface density 1e308): the drag comes out infinite at
    the entry state. The get is refused (discard) with the outputs and the state named; the
    first step then fails with the state non-finite (error)."""
    from fmpy.fmi1 import FMICallException

    fmu, folder = unzipped["EntryPlantC"]
    comp = open_component("p", fmu, unzip_dir=folder)
    s = comp.fmu
    vr = {v.name: v.valueReference for v in comp.model_description.modelVariables}
    try:
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.setReal([vr["density_surface"]], [1e308])
        s.exitInitializationMode()
        assert s.getReal([vr["speed"]]) == [6750.0]  # a finite output still reads
        with pytest.raises(FMICallException) as info:
            s.getReal([vr["speed"], vr["drag_acc"]])
        assert info.value.status == 2
        text = comp.messages[-1][1]
        assert text.startswith("fmi2GetReal: non-finite output at t = 0.0 s: drag_acc = inf")
        assert "at the state r = 3523100.0" in text and "speed = 6750.0" in text
        s.setReal([vr["bank_cmd_deg"]], [50.0])
        with pytest.raises(FMICallException) as info:
            s.doStep(0.0, 0.1)
        assert info.value.status == 3 and "became non-finite" in comp.messages[-1][1]
    finally:
        comp.close()
