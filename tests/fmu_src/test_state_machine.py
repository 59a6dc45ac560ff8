"""The native FMUs' state machine, as the FMI 2.0 and 3.0 state tables give it, under random
call sequences (co-simulation and Model Exchange instances, FMI 2.0 and 3.0 builds), called
through ctypes in this process (a crash would take the test run with it).

The oracle below is the standard's table written again from the specification (the modes each
function is allowed in, and where each call leads), not the FMU's own masks: every call it
does not allow must return Error and log "not allowed"; every call it allows must not be
refused for its mode (it may still be refused for its arguments, with the reason logged).
The sequences reach Terminate, Reset, a failed (discarded) step and the error state."""

from __future__ import annotations

import ctypes
import math
from collections import Counter

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

pytestmark = pytest.mark.fmu

INST, INIT, STEP, FAILED, EVENT, CONT, TERM, ERROR = (
    "instantiated", "init", "step", "failed", "event", "cont", "terminated", "error")
ANY = {INST, INIT, STEP, FAILED, EVENT, CONT, TERM, ERROR}
GET = {INIT, EVENT, CONT, STEP, FAILED, TERM, ERROR}
ALLOWED = {  # FMI 2.0 (and FMI 3.0 where the line below says otherwise)
    "setup": {INST}, "enter": {INST}, "exit": {INIT}, "terminate": {EVENT, CONT, STEP, FAILED},
    "reset": ANY, "get_real": GET, "get_integer": GET, "get_string": GET,
    "set_real": {INST, INIT, EVENT, CONT, STEP}, "set_integer": {INST, INIT, EVENT, STEP},
    "set_string": {INST, INIT, EVENT, STEP}, "step": {STEP}, "state": ANY,
    "enter_event": {EVENT, CONT}, "new_discrete": {EVENT}, "enter_cont": {EVENT},
    "completed": {CONT}, "set_time": {EVENT, CONT}, "set_states": {CONT},
    "get_derivatives": {EVENT, CONT, TERM, ERROR},
    "get_indicators": {INIT, EVENT, CONT, TERM, ERROR},
    "get_states": {INIT, EVENT, CONT, TERM, ERROR},
}
ALLOWED3 = {**ALLOWED, "enter_event": {CONT},
            "get_derivatives": {INIT, EVENT, CONT, TERM, ERROR}}
ME_OPS = ("enter_event", "new_discrete", "enter_cont", "completed", "set_time", "set_states",
          "get_derivatives", "get_indicators", "get_states")
TALLY = Counter()

FLOATS = st.one_of(st.sampled_from([math.nan, math.inf, 1e200, -1.0, 0.0, 50.0, 0.1, 1e9]),
                   st.floats(-1e4, 1e4))


def _ops(n_vars, me):
    vr = st.integers(0, n_vars + 2)
    common = [st.tuples(st.just(k)) for k in ("setup", "enter", "exit", "terminate", "reset",
                                              "state")]
    common += [st.tuples(st.just("set_real"), vr, FLOATS),
               st.tuples(st.just("set_integer"), vr, st.integers(-5, 5)),
               st.tuples(st.just("set_string"), vr, st.sampled_from(["energy", "x"])),
               st.tuples(st.just("get_real"), st.lists(vr, min_size=1, max_size=4)),
               st.tuples(st.just("get_integer"), vr), st.tuples(st.just("get_string"), vr)]
    if me:
        common += [st.tuples(st.just(k)) for k in ME_OPS if k not in ("set_time", "set_states")]
        common += [st.tuples(st.just("set_time"), FLOATS),
                   st.tuples(st.just("set_states"), FLOATS)]
    else:
        common += [st.tuples(st.just("step"), st.booleans(), FLOATS)]
    return st.lists(st.one_of(*common), min_size=1, max_size=40)


class _Player:
    """One instance of a native FMU (FMI 2.0 or 3.0, CS or ME) and the oracle's mode."""

    def __init__(self, fmu, unzip_dir, version, me):
        from fmpy import read_model_description

        self.md = md = read_model_description(str(fmu))
        self.version, self.me, self.messages = version, me, []
        ident = (md.modelExchange if me else md.coSimulation).modelIdentifier
        kw = {"guid": md.guid, "unzipDirectory": unzip_dir, "modelIdentifier": ident,
              "instanceName": "sm"}
        if version == "2.0":
            from fmpy import calloc, free
            from fmpy.fmi2 import (
                FMU2Model,
                FMU2Slave,
                fmi2CallbackAllocateMemoryTYPE,
                fmi2CallbackFreeMemoryTYPE,
                fmi2CallbackFunctions,
                fmi2CallbackLoggerTYPE,
            )

            self.fmu = (FMU2Model if me else FMU2Slave)(**kw)
            self._log = fmi2CallbackLoggerTYPE(
                lambda env, name, status, cat, msg: self.messages.append((status, msg.decode())))
            cb = fmi2CallbackFunctions()
            cb.logger, cb.allocateMemory = self._log, fmi2CallbackAllocateMemoryTYPE(calloc)
            cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            self._cb = cb
            self.fmu.instantiate(callbacks=cb, loggingOn=True)
        else:
            from fmpy.fmi3 import FMU3Model, FMU3Slave

            self.fmu = (FMU3Model if me else FMU3Slave)(**kw)
            self.fmu.instantiate(loggingOn=True, logMessage=lambda env, status, cat, msg:
                                 self.messages.append((status, msg.decode())))
        self.n_x = len(md.derivatives)
        self.mode, self.t = INST, 0.0
        self.allowed = ALLOWED if version == "2.0" else ALLOWED3

    def free(self):
        (self.fmu.fmi2FreeInstance if self.version == "2.0" else self.fmu.fmi3FreeInstance)(
            self.fmu.component)

    def _call(self, op):
        f, kind, v2 = self.fmu, op[0], self.version == "2.0"
        if kind == "setup":
            f.setupExperiment(startTime=0.0) if v2 else f.enterInitializationMode(startTime=0.0)
        elif kind == "enter":
            f.enterInitializationMode() if v2 else f.enterInitializationMode(startTime=0.0)
        elif kind == "exit":
            f.exitInitializationMode()
        elif kind == "terminate":
            f.terminate()
        elif kind == "reset":
            f.reset()
        elif kind == "set_real":
            (f.setReal if v2 else f.setFloat64)([op[1]], [op[2]])
        elif kind == "set_integer":
            (f.setInteger if v2 else f.setInt32)([op[1]], [op[2]])
        elif kind == "set_string":
            f.setString([op[1]], [op[2]])
        elif kind == "get_real":
            (f.getReal if v2 else f.getFloat64)(op[1])
        elif kind == "get_integer":
            (f.getInteger if v2 else f.getInt32)([op[1]])
        elif kind == "get_string":
            f.getString([op[1]])
        elif kind == "step":
            start = self.t if op[1] else op[2]
            f.doStep(start, abs(op[2]) if op[1] else 0.1)
            self.t = start + (abs(op[2]) if op[1] else 0.1)
        elif kind == "state":
            s = f.getFMUstate() if v2 else f.getFMUState()
            (f.setFMUstate if v2 else f.setFMUState)(s)
            (f.freeFMUstate if v2 else f.freeFMUState)(s)
        elif kind == "enter_event":
            f.enterEventMode()
        elif kind == "new_discrete":
            f.newDiscreteStates() if v2 else f.updateDiscreteStates()
        elif kind == "enter_cont":
            f.enterContinuousTimeMode()
        elif kind == "completed":
            f.completedIntegratorStep()
        elif kind == "set_time":
            f.setTime(op[1])
        else:
            x = (ctypes.c_double * self.n_x)(*([op[1]] * self.n_x) if kind == "set_states"
                                             else ())
            fn = {"set_states": f.setContinuousStates, "get_states": f.getContinuousStates,
                  "get_indicators": f.getEventIndicators,
                  "get_derivatives": f.getDerivatives if v2 else
                  f.getContinuousStateDerivatives}[kind]
            if kind == "get_indicators":
                x = (ctypes.c_double * 3)()
                fn(x, 3)
            else:
                fn(x, self.n_x)

    def play(self, op):
        from fmpy.fmi1 import FMICallException

        kind = op[0]
        allowed = self.mode in self.allowed[kind]
        TALLY[f"calls in {self.mode}"] += 1
        self.messages.clear()
        try:
            self._call(op)
            status = 0
        except FMICallException as exc:
            status = exc.status
        texts = [m for s, m in self.messages if s >= 2]
        TALLY["calls"] += 1
        if not allowed:
            TALLY["refused"] += 1
            assert status == 3, (self.mode, op, status)
            assert texts and "not allowed" in texts[-1], (self.mode, op, texts)
            return
        assert not any("not allowed" in m for m in texts), (self.mode, op, texts)
        if status >= 2:
            assert texts and len(texts[-1]) > 10, (op, self.messages)
            TALLY["refused for a reason"] += 1
        self._advance(kind, status, texts)

    def _advance(self, kind, status, texts):
        """Where an allowed call leads (the state diagrams)."""
        if kind == "reset":
            self.mode, self.t = INST, 0.0
        elif kind == "setup" and self.version == "3.0" and status == 0 or kind == "enter" and status == 0:
            self.mode = INIT
        elif kind == "exit":
            self.mode = ERROR if status else (EVENT if self.me else STEP)
        elif kind == "terminate" and status == 0:
            self.mode = TERM
        elif kind == "step":
            if status == 2:
                self.mode = FAILED
            elif status == 3 and any("became non-finite" in m for m in texts):
                self.mode = ERROR
        elif kind == "enter_event" and status == 0:
            self.mode = EVENT
        elif kind == "enter_cont" and status == 0:
            self.mode = CONT


@pytest.fixture(scope="module")
def builds(native_plant_fmu, native_guidance_fmu, native_fmi3, tmp_path_factory):
    from fmpy import extract

    out = []
    for version, fmu in (("2.0", native_plant_fmu), ("2.0", native_guidance_fmu),
                         ("3.0", native_fmi3["plant"]), ("3.0", native_fmi3["controller"])):
        out.append((version, fmu, extract(str(fmu), str(tmp_path_factory.mktemp(fmu.stem)))))
    return out


def _prefix(player, how):
    """A start that reaches deeper states than random calls would: initialized, a step
    taken (or continuous-time mode), a failed step."""
    if how == "none":
        return []
    ops = [("setup",), ("enter",), ("exit",)]
    if how == "error":  # a parameter refused at exit: the error state
        par = next(v.valueReference for v in player.md.modelVariables
                   if v.causality == "parameter" and v.type in ("Real", "Float64"))
        return ops[:2] + [("set_real", par, math.nan)] + ops[2:]
    if player.me:
        return ops + [("new_discrete",), ("enter_cont",)]
    first = next(v.valueReference for v in player.md.modelVariables if v.causality == "input")
    ops += [("set_real", first, 50.0 if player.md.modelName == "EntryPlantC" else 0.05),
            ("step", True, 0.1)]
    return ops + ([("set_real", first, math.nan), ("step", True, 0.1)] if how == "fail"
                  else [])


@settings(max_examples=60, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_random_call_sequences_follow_the_state_machine(builds, data):
    for version, fmu, folder in builds:
        for me in ((False, True) if fmu.stem == "EntryPlantC" else (False,)):
            player = _Player(fmu, folder, version, me)
            n = len(player.md.modelVariables)
            how = data.draw(st.sampled_from(["none", "run", "fail", "error"]), label="prefix")
            try:
                for op in _prefix(player, how) + data.draw(_ops(n, me),
                                                           label=f"{fmu.stem} {version} {me}"):
                    player.play(op)
            finally:
                player.free()
            TALLY["sequences"] += 1


def test_the_sequences_reach_every_state_and_refuse_calls():
    """(Runs after the fuzz test above.) The random sequences were not all refused at the
    first call: they reached each state of the machine, and refused calls in them."""
    if not TALLY["sequences"]:
        pytest.skip("runs with test_random_call_sequences_follow_the_state_machine")
    print(dict(TALLY))
    assert TALLY["refused"] > 100 and TALLY["calls"] > 5 * TALLY["refused"] / 4
    for mode in (INST, INIT, STEP, FAILED, EVENT, CONT, TERM, ERROR):
        assert TALLY[f"calls in {mode}"] > 10, (mode, dict(TALLY))


def test_get_right_after_instantiate_is_refused(builds):
    """The case of the issue: fmi2GetReal before initialization returned OK and a value."""
    from fmpy.fmi1 import FMICallException

    for version, fmu, folder in builds:
        player = _Player(fmu, folder, version, False)
        try:
            with pytest.raises(FMICallException) as info:
                player._call(("get_real", [0]))
            assert info.value.status == 3
            assert "not allowed in the instantiated state" in player.messages[-1][1]
        finally:
            player.free()


def test_a_discarded_step_allows_only_rollback_terminate_or_reset(builds):
    """A step the plant refuses (a NaN bank command) leaves it in the step-failed state:
    another step is refused, restoring an FMU state taken before the step makes it usable
    again, and Terminate is allowed."""
    from fmpy.fmi1 import FMICallException

    version, fmu, folder = builds[0]
    p = _Player(fmu, folder, version, False)
    vr = {v.name: v.valueReference for v in p.md.modelVariables}
    f = p.fmu
    try:
        for op in (("setup",), ("enter",), ("exit",), ("set_real", vr["bank_cmd_deg"], 50.0),
                   ("step", True, 0.1)):
            p.play(op)
        good = f.getFMUstate()
        f.setReal([vr["bank_cmd_deg"]], [math.nan])
        with pytest.raises(FMICallException) as info:
            f.doStep(0.1, 0.1)
        assert info.value.status == 2 and "bank_cmd_deg = nan" in p.messages[-1][1]
        with pytest.raises(FMICallException):
            f.doStep(0.1, 0.1)
        assert "not allowed in the step-failed state" in p.messages[-1][1]
        f.setFMUstate(good)
        f.doStep(0.1, 0.1)  # back in step mode, bank 50 deg again
        assert f.getReal([vr["t_state"]]) == [pytest.approx(0.2, abs=1e-12)]
        f.terminate()
        f.freeFMUstate(good)
    finally:
        p.free()


def test_every_getter_is_checked_against_the_mode(builds):
    """Every getter of the glue, each variable type, FMI 2.0 and 3.0, co-simulation and Model
    Exchange (states, derivatives, event indicators): refused before initialization with Error
    and a logged "not allowed in the instantiated state" (the standard's tables allow no get
    there), and answered in the terminated state (where they allow every get)."""
    from fmpy.fmi1 import FMICallException

    checked = Counter()
    for version, fmu, folder in builds:
        for me in ((False, True) if fmu.stem == "EntryPlantC" else (False,)):
            p = _Player(fmu, folder, version, me)
            f, v2 = p.fmu, version == "2.0"
            first = {}
            for v in p.md.modelVariables:
                if v.causality != "independent":
                    first.setdefault(v.type, v.valueReference)
            getters = {"Real": f.getReal if v2 else None, "Float64": None if v2 else f.getFloat64,
                       "Integer": f.getInteger if v2 else None,
                       "Int32": None if v2 else f.getInt32,
                       "Boolean": f.getBoolean, "String": f.getString}
            calls = [(f"get {kind}", lambda g=getters[kind], vr=vr: g([vr]))
                     for kind, vr in first.items() if getters.get(kind)]
            if me:
                calls += [(kind, lambda kind=kind: p._call((kind,)))
                          for kind in ("get_states", "get_derivatives", "get_indicators")]
            try:
                for name, call in calls:
                    p.messages.clear()
                    with pytest.raises(FMICallException) as info:
                        call()
                    assert info.value.status == 3, (fmu.stem, version, me, name)
                    assert "not allowed in the instantiated state" in p.messages[-1][1], name
                for op in ((("setup",),) if v2 else ()) + (("enter",), ("exit",), ("terminate",)):
                    p._call(op)
                for name, call in calls:
                    call()  # raises if refused
                    checked[name] += 1
            finally:
                p.free()
    # every type the native FMUs have, and the Model Exchange getters, were checked
    assert {"get Real", "get Float64", "get Integer", "get Int32", "get Boolean",
            "get String", "get_states", "get_derivatives", "get_indicators"} <= set(checked)


# -- causality: a fixed parameter after initialization --------------------------------------

def _setters(p):
    """{type: (set(vr, value), get(vr) -> value, a parameter's vr, a new value)} for each
    type of parameter the FMU has (all of variability fixed)."""
    f, v2 = p.fmu, p.version == "2.0"
    out = {}
    for v in p.md.modelVariables:
        if v.causality != "parameter" or v.type in out:
            continue
        assert v.variability == "fixed"
        if v.type in ("Real", "Float64"):
            set_, get, new = (f.setReal, f.getReal, 1.5) if v2 else (f.setFloat64,
                                                                        f.getFloat64, 1.5)
            new = float(v.start) * 1.5 if v.start not in (None, "0", "0.0") else 1.5
        elif v.type == "Boolean":
            set_, get, new = f.setBoolean, f.getBoolean, v.start not in ("true", "1")
        elif v.type == "String":
            set_, get, new = f.setString, f.getString, "x"
        else:
            continue
        out[v.type] = (set_, get, v.valueReference, new)
    return out


@pytest.mark.parametrize("where", ["step", "event", "cont", "after-reset"])
def test_a_fixed_parameter_is_refused_after_initialization(builds, where):
    """FMI 2.0 and 3.0: a parameter of variability fixed may be set only in the instantiated
    state and initialization mode. After exitInitializationMode (step mode, event mode,
    continuous-time mode) every set of one is refused with Error, logged, and leaves its
    value as it was; after Reset it may be set again. Each type the FMUs have (Real, Boolean,
    String), co-simulation and Model Exchange, both versions."""
    from fmpy.fmi1 import FMICallException

    seen = Counter()
    for version, fmu, folder in builds:
        for me in ((False, True) if fmu.stem == "EntryPlantC" else (False,)):
            if (where in ("event", "cont")) != me and where != "after-reset":
                continue
            p = _Player(fmu, folder, version, me)
            try:
                setters = _setters(p)
                ops = (([("setup",)] if version == "2.0" else []) + [("enter",), ("exit",)]
                       + ([("new_discrete",), ("enter_cont",)] if where == "cont" else []))
                for op in ops:
                    p.play(op)
                if where == "after-reset":
                    p.play(("reset",))
                if where == "after-reset":  # allowed again, and taken
                    for set_, _get, vr, new in setters.values():
                        set_([vr], [new])
                    for op in ([("setup",)] if version == "2.0" else []) + [("enter",)]:
                        p.play(op)
                    for kind, (_set, get, vr, new) in setters.items():
                        got = get([vr])[0]
                        assert (got.decode() if isinstance(got, bytes) else got) == new, kind
                        seen[kind] += 1
                    continue
                for kind, (set_, get, vr, new) in setters.items():
                    before = get([vr])
                    p.messages.clear()
                    with pytest.raises(FMICallException) as info:
                        set_([vr], [new])
                    assert info.value.status == 3, (fmu.stem, version, me, kind)
                    text = p.messages[-1][1]
                    assert ("fixed after initialization" in text if where != "cont" else
                            "only if it is a continuous input" in text), text
                    assert get([vr]) == before, (fmu.stem, kind)
                    seen[kind] += 1
            finally:
                p.free()
    assert {"Real" if "Real" in seen else "Float64", "Boolean", "String"} <= set(seen) or \
        where in ("event", "cont")


# -- the FMI 2.0 status functions in every state --------------------------------------------

STATUS_ALLOWED = {STEP, FAILED, TERM}  # the standard's table (no asynchronous step here)


def _status_calls(p):
    """(name, call() -> (status, value)) of the five FMI 2.0 status functions, by ctypes."""
    from fmpy.fmi2 import fmi2Boolean, fmi2Integer, fmi2Real, fmi2Status, fmi2String

    dll, comp = p.fmu.dll, p.fmu.component

    def call(name, ctype, kind):
        def run():
            value = ctype()
            f = getattr(dll, name)
            f.restype = ctypes.c_int
            status = f(ctypes.c_void_p(comp), ctypes.c_int(kind), ctypes.byref(value))
            return status, value.value
        return name, kind, run

    return [call("fmi2GetStatus", fmi2Status, 0), call("fmi2GetRealStatus", fmi2Real, 2),
            call("fmi2GetIntegerStatus", fmi2Integer, 0),
            call("fmi2GetBooleanStatus", fmi2Boolean, 3),
            call("fmi2GetStringStatus", fmi2String, 1)]


@pytest.mark.parametrize("state", [INST, INIT, STEP, FAILED, TERM, ERROR, EVENT, CONT])
def test_status_functions_in_every_state(builds, state):
    """fmi2GetStatus, fmi2GetRealStatus, fmi2GetIntegerStatus, fmi2GetBooleanStatus and
    fmi2GetStringStatus: refused with Error and "not allowed" outside step complete, step
    failed and terminated (Model Exchange's event and continuous-time modes included: they
    are co-simulation functions); in those three, fmi2LastSuccessfulTime is the time the
    last successful step reached (in step failed: before the failed step), and the status
    it cannot give is fmi2Discard (FMI 2.0, 2.1.3), not fmi2Error."""
    count = 0
    for version, fmu, folder in builds:
        if version != "2.0":
            continue  # FMI 3.0 has no status functions
        me = state in (EVENT, CONT)
        if me and fmu.stem != "EntryPlantC":
            continue  # the guidance is co-simulation only
        p = _Player(fmu, folder, version, me)
        try:
            first = next(v.valueReference for v in p.md.modelVariables
                         if v.causality == "input")
            ok_input = 50.0 if p.md.modelName == "EntryPlantC" else 0.05
            ops = {INST: [], INIT: [("setup",), ("enter",)],
                   STEP: [("setup",), ("enter",), ("exit",), ("set_real", first, ok_input),
                          ("step", True, 0.5)],
                   EVENT: [("setup",), ("enter",), ("exit",)],
                   CONT: [("setup",), ("enter",), ("exit",), ("new_discrete",),
                          ("enter_cont",)]}
            ops[FAILED] = ops[STEP] + [("set_real", first, math.nan), ("step", True, 0.5)]
            ops[TERM] = ops[STEP] + [("terminate",)]
            par = next(v.valueReference for v in p.md.modelVariables
                       if v.causality == "parameter" and v.type == "Real")
            ops[ERROR] = [("setup",), ("enter",), ("set_real", par, math.nan), ("exit",)]
            for op in ops[state]:
                p.play(op)
            if p.mode != state:
                assert state == FAILED, (fmu.stem, p.mode)
                continue  # (an FMU whose step takes a NaN input without failing)
            for name, kind, run in _status_calls(p):
                p.messages.clear()
                status, value = run()
                if state not in STATUS_ALLOWED:
                    assert status == 3, (fmu.stem, state, name)
                    assert "not allowed" in p.messages[-1][1], (fmu.stem, state, name)
                elif name == "fmi2GetRealStatus":  # fmi2LastSuccessfulTime
                    assert status == 0 and value == pytest.approx(0.5, abs=1e-12), \
                        (fmu.stem, state)
                else:
                    assert status == 2, (fmu.stem, state, name, status)
                    assert not any("not allowed" in m for _, m in p.messages)
                count += 1
            if state in STATUS_ALLOWED:  # and the instance goes on: it was not an error
                p.play(("terminate",) if state != TERM else ("reset",))
        finally:
            p.free()
    assert count >= 5
