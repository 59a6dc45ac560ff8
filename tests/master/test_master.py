"""The co-simulation master's logic in isolation: mock components made of plain functions
(no FMU, no fmpy)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import entry_cosim.components.component
from entry_cosim.errors import ComponentError, ConfigurationError, CosimulationError
from entry_cosim.master.algorithm import Connection, Master, Result, Settings


# -- mock component ------------------------------------------------------------------------


class FunctionComponent(entry_cosim.components.component.Component):
    """A component whose behaviour is three plain functions.

    init(t0, parameters) -> state
    outputs(t, state, inputs) -> list[float]       (inputs: {name: value}; feedthrough ok)
    step(t, h, state, inputs) -> state

    `log` records every call in order: ('init', t0, params), ('set', t, {name: value}),
    ('get', t, [outputs]), ('step', t, h), ('reset', t). do_step raises ComponentError
    at the times in `fail_at`, get_outputs at the times in `fail_get_at`.
    Like an FMU, it refuses to be initialized twice without a reset in between.
    """

    def __init__(self, name, output_names, input_names, init, outputs, step,
                 fail_at=(), fail_get_at=()):
        self.name = name
        self.output_names = tuple(output_names)
        self.input_names = tuple(input_names)
        self._init, self._outputs, self._step = init, outputs, step
        self.fail_at = tuple(fail_at)
        self.fail_get_at = tuple(fail_get_at)
        self.log: list[tuple] = []
        self.time = None
        self.state = None
        self.inputs = {n: 0.0 for n in self.input_names}
        self.initialized = False

    def initialize(self, start_time, parameters):
        assert not self.initialized, f"{self.name}: initialize() twice without reset()"
        self.log.append(("init", start_time, dict(parameters)))
        self.time = start_time
        self.state = self._init(start_time, dict(parameters))
        self.initialized = True

    def input_handles(self, names):
        return [self.input_names.index(n) for n in names]

    def set_inputs(self, handles, values):
        assert self.initialized
        values = [float(v) for v in values]
        for i, v in zip(handles, values):
            self.inputs[self.input_names[i]] = v
        self.log.append(("set", self.time, {self.input_names[i]: v
                                            for i, v in zip(handles, values)}))

    def get_outputs(self):
        assert self.initialized
        if any(_same(self.time, x) for x in self.fail_get_at):
            self.log.append(("get", self.time, None))
            raise ComponentError(self.name, "fmi2GetReal", 3, [f"get failed at {self.time}"])
        out = [float(v) for v in self._outputs(self.time, self.state, dict(self.inputs))]
        assert len(out) == len(self.output_names)
        self.log.append(("get", self.time, list(out)))
        return out

    def do_step(self, t, h):
        assert self.initialized
        self.log.append(("step", t, h))
        if any(_same(t, x) for x in self.fail_at):
            raise ComponentError(self.name, f"fmi2DoStep(t={t:g}, h={h:g})", 3,
                                 [f"step failed at {t}"])
        self.state = self._step(t, h, self.state, dict(self.inputs))
        self.time = t + h

    def reset(self):
        self.log.append(("reset", self.time))
        self.initialized = False
        self.state = None
        self.time = None
        self.inputs = {n: 0.0 for n in self.input_names}

    # helpers for the tests
    def calls(self, kind):
        return [e for e in self.log if e[0] == kind]


def _same(a, b):
    return a is not None and math.isclose(a, b, rel_tol=0.0, abs_tol=1e-12)


# -- building blocks -----------------------------------------------------------------------


def make_plant(name="plant", **kw):
    """x' = u, exact step x += u h, output y = x; parameter x0 (default 1)."""
    return FunctionComponent(
        name, ["y"], ["u"],
        init=lambda t0, p: float(p.get("x0", 1.0)),
        outputs=lambda t, x, u: [x],
        step=lambda t, h, x, u: x + u["u"] * h,
        **kw)


def make_controller(name="controller", K=2.0, **kw):
    """u = -K y, pure feedthrough, no state."""
    return FunctionComponent(
        name, ["u"], ["y"],
        init=lambda t0, p: None,
        outputs=lambda t, s, i: [-K * i["y"]],
        step=lambda t, h, s, i: s,
        **kw)


def clock(name="clock", **kw):
    """No inputs; output 'n' = number of steps taken, 't' = time given to the last step."""
    return FunctionComponent(
        name, ["n", "t"], [],
        init=lambda t0, p: (0, t0),
        outputs=lambda t, s, i: [s[0], s[1]],
        step=lambda t, h, s, i: (s[0] + 1, t),
        **kw)


def loop(K=2.0, plant_first=True, **plant_kw):
    plant, ctrl = make_plant(**plant_kw), make_controller(K=K)
    conns = [Connection("plant", "y", "controller", "y"),
             Connection("controller", "u", "plant", "u")]
    comps = [plant, ctrl] if plant_first else [ctrl, plant]
    return plant, ctrl, Master(comps, conns, {"plant": {"x0": 1.0}})


def input_before_each_step(comp, name):
    """The value of input `name` at each do_step of `comp`, in step order."""
    current, out = 0.0, []
    for e in comp.log:
        if e[0] == "set" and name in e[2]:
            current = e[2][name]
        elif e[0] == "step":
            out.append(current)
    return out


def last_get_before_each_step(comp):
    """comp's output vector as last read before each of its do_step calls."""
    current, out = None, []
    for e in comp.log:
        if e[0] == "get":
            current = e[2]
        elif e[0] == "step":
            out.append(current)
    return out


# -- 1. time from an integer counter -------------------------------------------------------


def test_time_is_t0_plus_k_h_without_drift():
    c = clock()
    n_steps = 5000  # also grows the recorder past its initial 4096 rows
    h = 0.1
    res = Master([c], []).run(Settings(comm_step=h, start_time=0.0, stop_time=n_steps * h))
    n = n_steps + 1
    assert res.ended_by == "stop-time"
    assert res.steps == n_steps
    assert len(res.time) == n
    expected = np.arange(n) * 0.1
    # bitwise: t_k = t0 + k h is one correctly rounded IEEE product (and a sum with t0 = 0),
    # the same on every machine
    assert np.array_equal(res.time, expected)
    step_ts = np.array([e[1] for e in c.calls("step")])
    assert len(step_ts) == n_steps
    assert np.array_equal(step_ts, expected[:-1])
    assert all(e[2] == h for e in c.calls("step"))
    assert np.array_equal(res["clock.n"], np.arange(n))

    # the contrast: accumulating t += h drifts, so the exact comparison above is sharp
    naive = np.empty(n)
    acc = 0.0
    for k in range(n):
        naive[k] = acc
        acc += h
    assert not np.array_equal(naive, expected)
    assert not np.array_equal(res.time, naive)


def test_time_with_nonzero_start():
    c = clock()
    t0, h, n_steps = 12.3, 0.05, 1200
    res = Master([c], []).run(Settings(comm_step=h, start_time=t0,
                                       stop_time=t0 + n_steps * h + 0.25 * h))
    k = np.arange(n_steps + 1)
    assert np.array_equal(res.time, t0 + k * h)
    assert c.calls("init") == [("init", t0, {})]
    assert np.array_equal([e[1] for e in c.calls("step")], t0 + k[:-1] * h)


# -- 2. Gauss-Seidel: zero-delay sampled-data loop -----------------------------------------


@pytest.mark.parametrize("K,h", [(2.0, 0.1), (0.7, 0.25), (15.0, 0.1)])
def test_gauss_seidel_zero_delay_loop(K, h):
    plant, ctrl, m = loop(K=K)
    n_steps = 40
    res = m.run(Settings(comm_step=h, stop_time=n_steps * h))
    x = res["plant.y"]
    assert len(x) == n_steps + 1

    # the same Python float operations as the mock, in the same order: bitwise
    ref = [1.0]
    for _ in range(n_steps):
        ref.append(ref[-1] + (-K * ref[-1]) * h)
    assert np.array_equal(x, ref)
    # the analytic recursion x_{k+1} = (1 - K h) x_k
    np.testing.assert_allclose(x, (1.0 - K * h) ** np.arange(n_steps + 1), rtol=1e-12,
                               atol=1e-300)

    # the command applied over [t_k, t_k + h] comes from the plant's output at t_k
    applied = input_before_each_step(plant, "u")
    assert len(applied) == n_steps
    assert np.array_equal(applied, -K * x[:-1])
    assert np.array_equal(res["controller.u"], -K * x)
    # the controller was given y(t_k) before its outputs were read at t_k
    assert np.array_equal(input_before_each_step(ctrl, "y"), x[:-1])


def test_gauss_seidel_call_order():
    plant, ctrl, m = loop()
    m.run(Settings(comm_step=0.5, stop_time=1.0))
    # merge the two logs in real call order by re-running with a shared log
    shared = []
    for c in (plant, ctrl):
        c.log = _TaggedLog(shared, c.name)
    m.run(Settings(comm_step=0.5, stop_time=1.0))
    seq = [(who, e[0]) for who, e in shared]
    per_point = [("plant", "get"), ("controller", "set"), ("controller", "get"),
                 ("plant", "set")]
    steps = [("plant", "step"), ("controller", "step")]
    expected = ([("plant", "reset"), ("controller", "reset"),
                 ("plant", "init"), ("controller", "init")]
                + per_point           # initial exchange at t0
                + [("plant", "get")]  # read again: its input was set after its outputs
                + steps
                + per_point + steps   # t = 0.5
                + per_point)          # t = 1.0: recorded, no step
    assert seq == expected


class _TaggedLog(list):
    """A component log that also appends (component, entry) to a shared list."""

    def __init__(self, shared, who):
        super().__init__()
        self.shared, self.who = shared, who

    def append(self, entry):
        super().append(entry)
        self.shared.append((self.who, entry))


# -- 3. Jacobi: one step of delay in the measurement path -----------------------------------


@pytest.mark.parametrize("K,h", [(2.0, 0.1), (0.7, 0.25), (15.0, 0.1)])
def test_jacobi_one_step_delay(K, h):
    plant, ctrl, m = loop(K=K)
    n_steps = 40
    res = m.run(Settings(comm_step=h, stop_time=n_steps * h, scheme="jacobi"))
    x = res["plant.y"]
    assert len(x) == n_steps + 1

    # first step from the consistent initial exchange, then x_{k+1} = x_k - K h x_{k-1}
    ref = [1.0, 1.0 + (-K * 1.0) * h]
    for k in range(1, n_steps):
        ref.append(ref[k] + (-K * ref[k - 1]) * h)
    assert np.array_equal(x, ref)
    np.testing.assert_allclose(x[1], 1.0 - K * h, rtol=1e-15)
    np.testing.assert_allclose(x[2:], x[1:-1] - K * h * x[:-2], rtol=1e-9, atol=1e-12)

    applied = np.array(input_before_each_step(plant, "u"))
    assert applied[0] == -K * x[0]
    assert np.array_equal(applied[1:], -K * x[:-2])
    # what is recorded for the controller at t_k was computed from y(t_{k-1})
    assert np.array_equal(res["controller.u"][1:], -K * x[:-1])

    # and it is really different from Gauss-Seidel
    _, _, m2 = loop(K=K)
    gs = m2.run(Settings(comm_step=h, stop_time=n_steps * h))["plant.y"]
    assert gs[1] == x[1]
    assert not np.allclose(gs[2:], x[2:])


# -- 4. backward connection is fresh in Gauss-Seidel ---------------------------------------


def test_backward_connection_gets_fresh_value():
    # order (plant, controller): controller -> plant is a backward connection.
    # Make the controller's output also depend on its own time so freshness is visible.
    plant = make_plant()
    ctrl = FunctionComponent(
        "controller", ["u"], ["y"], init=lambda t0, p: None,
        outputs=lambda t, s, i: [-2.0 * i["y"] + math.sin(3.0 * t)],
        step=lambda t, h, s, i: s)
    m = Master([plant, ctrl], [Connection("plant", "y", "controller", "y"),
                               Connection("controller", "u", "plant", "u")])
    h, n_steps = 0.1, 30
    res = m.run(Settings(comm_step=h, stop_time=n_steps * h))
    applied = input_before_each_step(plant, "u")
    computed = [out[0] for out in last_get_before_each_step(ctrl)]
    assert len(applied) == n_steps
    assert applied == computed
    t = res.time[:-1]
    # (the mock's own clock is t_(k-1) + h, hence a tolerance here)
    np.testing.assert_allclose(applied, -2.0 * res["plant.y"][:-1] + np.sin(3.0 * t),
                               rtol=0, atol=1e-12)
    assert np.array_equal(applied, res["controller.u"][:-1])


def test_backward_source_value_is_from_current_point():
    # a clock later in the order feeding the plant: the plant must step with the clock's
    # value at t_k (n = k), not the one from t_(k-1)
    plant, c = make_plant(), clock()
    m = Master([plant, c], [Connection("clock", "n", "plant", "u")])
    res = m.run(Settings(comm_step=0.1, stop_time=2.0))
    applied = input_before_each_step(plant, "u")
    assert applied == list(range(20))
    assert np.array_equal(res["clock.n"], np.arange(21))


# -- 5. stop signal and stop time ----------------------------------------------------------


def monitor(after_steps):
    """Output 'stop' becomes 1 once `after_steps` steps have been taken."""
    return FunctionComponent(
        "monitor", ["stop", "n"], [], init=lambda t0, p: 0,
        outputs=lambda t, n, i: [1.0 if n >= after_steps else 0.0, n],
        step=lambda t, h, n, i: n + 1)


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_stop_signal_ends_run(scheme):
    mon = monitor(7)
    plant, ctrl = make_plant(), make_controller()
    m = Master([plant, ctrl, mon], [Connection("plant", "y", "controller", "y"),
                                    Connection("controller", "u", "plant", "u")])
    res = m.run(Settings(comm_step=0.1, stop_time=100.0, scheme=scheme,
                         stop_signal=("monitor", "stop")))
    assert res.ended_by == "stop-signal"
    assert len(res.time) == 8
    assert res.steps == 7
    assert res.time[-1] == 7 * 0.1
    stop = res["monitor.stop"]
    assert stop[-1] == 1.0 and np.all(stop[:-1] == 0.0)
    # no component was stepped from the point where the signal appeared
    for c in (plant, ctrl, mon):
        ts = [e[1] for e in c.calls("step")]
        assert len(ts) == 7 and ts[-1] == 6 * 0.1


def test_stop_signal_already_set_at_t0():
    res = Master([monitor(0)], []).run(Settings(stop_signal=("monitor", "stop")))
    assert res.ended_by == "stop-signal"
    assert len(res.time) == 1 and res.steps == 0


@pytest.mark.parametrize("t0,h,stop", [(0.0, 0.1, 1.0), (0.0, 0.1, 1.05), (0.0, 0.25, 2.05),
                                       (1.0, 0.5, 3.9), (0.0, 1.0, 0.5)])
def test_stop_time(t0, h, stop):
    mon = monitor(10**9)
    res = Master([mon], []).run(Settings(comm_step=h, start_time=t0, stop_time=stop,
                                         stop_signal=("monitor", "stop")))
    n_rows = math.floor((stop - t0) / h) + 1
    assert res.ended_by == "stop-time"
    assert len(res.time) == n_rows
    assert res.steps == n_rows - 1
    assert len(mon.calls("step")) == n_rows - 1
    assert res.time[-1] <= stop


def test_stop_time_exact_multiple_includes_last_point():
    # 0.3 / 0.1 = 2.9999999999999996 in floating point: the point t = 3 h is still recorded
    res = Master([clock()], []).run(Settings(comm_step=0.1, stop_time=0.3))
    assert len(res.time) == 4 and res.time[-1] == 3 * 0.1


# -- 6. component errors -------------------------------------------------------------------


def test_component_error_stops_run_with_partial_result():
    plant = make_plant(fail_at=[0.5])
    ctrl = make_controller()
    m = Master([plant, ctrl], [Connection("plant", "y", "controller", "y"),
                               Connection("controller", "u", "plant", "u")])
    with pytest.raises(CosimulationError) as info:
        m.run(Settings(comm_step=0.1, stop_time=2.0))
    err = info.value
    assert err.time == 0.5
    assert len(err.errors) == 1
    assert isinstance(err.errors[0], ComponentError)
    assert err.errors[0].component == "plant"
    assert "plant" in str(err) and "0.5" in str(err)
    part = err.partial
    assert isinstance(part, Result)
    assert part.ended_by == "error"
    assert np.array_equal(part.time, np.arange(6) * 0.1)
    assert part.time[-1] == 0.5
    assert len(part["plant.y"]) == 6 and len(part["controller.u"]) == 6
    # the other component still finished its step at t = 0.5 before the run stopped
    assert [e[1] for e in ctrl.calls("step")][-1] == 0.5
    assert len(plant.calls("step")) == 6


def test_two_failures_at_same_step_are_both_reported():
    plant = make_plant(fail_at=[0.5])
    ctrl = make_controller(fail_at=[0.5])
    third = clock()
    m = Master([plant, ctrl, third], [Connection("plant", "y", "controller", "y"),
                                      Connection("controller", "u", "plant", "u")])
    with pytest.raises(CosimulationError) as info:
        m.run(Settings(comm_step=0.1, stop_time=2.0))
    err = info.value
    assert err.time == 0.5
    assert [e.component for e in err.errors] == ["plant", "controller"]
    assert len(third.calls("step")) == 6  # stepped after the two failures
    assert err.partial.time[-1] == 0.5


def test_error_while_exchanging_is_a_cosimulation_error():
    ctrl = make_controller(fail_get_at=[0.3])
    plant = make_plant()
    m = Master([plant, ctrl], [Connection("plant", "y", "controller", "y"),
                               Connection("controller", "u", "plant", "u")])
    with pytest.raises(CosimulationError) as info:
        m.run(Settings(comm_step=0.1, stop_time=2.0))
    err = info.value
    assert err.time == pytest.approx(0.3, abs=1e-15)
    assert [e.component for e in err.errors] == ["controller"]
    assert len(err.partial.time) == 3  # t = 0, 0.1, 0.2; nothing recorded at 0.3


# -- 7. configuration errors ---------------------------------------------------------------


def _system():
    return [make_plant(), make_controller()]


GOOD = [Connection("plant", "y", "controller", "y"), Connection("controller", "u", "plant", "u")]


@pytest.mark.parametrize("comm_step", [0, 0.0, -1, -0.1, float("nan"), float("inf")])
def test_bad_comm_step(comm_step):
    m = Master(_system(), GOOD)
    with pytest.raises(ConfigurationError, match="comm_step") as info:
        m.run(Settings(comm_step=comm_step))
    assert isinstance(info.value, ValueError)
    assert all(not c.calls("init") for c in m.components)


def test_unknown_scheme():
    with pytest.raises(ConfigurationError, match="leapfrog"):
        Master(_system(), GOOD).run(Settings(scheme="leapfrog"))


def test_bad_stop_time():
    with pytest.raises(ConfigurationError, match="stop_time"):
        Master(_system(), GOOD).run(Settings(start_time=1.0, stop_time=1.0))


@pytest.mark.parametrize("conn,name", [
    (Connection("nosuch", "y", "controller", "y"), "nosuch"),
    (Connection("controller", "u", "nosuch", "u"), "nosuch"),
    (Connection("plant", "ydot", "controller", "y"), "ydot"),
    (Connection("plant", "y", "controller", "yref"), "yref"),
])
def test_bad_connection(conn, name):
    with pytest.raises(ConfigurationError, match=name) as info:
        Master(_system(), [GOOD[1], conn])
    assert isinstance(info.value, ValueError)


def test_input_fed_twice():
    c = clock()
    conns = GOOD + [Connection("clock", "n", "plant", "u")]
    with pytest.raises(ConfigurationError, match=r"plant\.u"):
        Master(_system() + [c], conns)
    with pytest.raises(ConfigurationError, match="already fed"):
        Master(_system() + [c], conns)


def test_parameters_for_unknown_component():
    with pytest.raises(ConfigurationError, match="ghost"):
        Master(_system(), GOOD, {"plant": {"x0": 2.0}, "ghost": {"a": 1}})


def test_duplicate_component_names():
    with pytest.raises(ConfigurationError, match="unique"):
        Master([make_plant(), make_plant()], [])


@pytest.mark.parametrize("signal,name", [(("plant", "stop"), "plant.stop"),
                                         (("ghost", "y"), "ghost.y")])
def test_stop_signal_must_exist(signal, name):
    m = Master(_system(), GOOD)
    with pytest.raises(ConfigurationError, match=name.replace(".", r"\.")):
        m.run(Settings(stop_signal=signal))
    assert all(not c.calls("init") for c in m.components)


def test_several_problems_are_reported_together():
    with pytest.raises(ConfigurationError) as info:
        Master(_system(), [Connection("plant", "ydot", "controller", "yref")], {"ghost": {}})
    msg = str(info.value)
    assert "ydot" in msg and "yref" in msg and "ghost" in msg


# -- 8. reuse ------------------------------------------------------------------------------


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_run_twice_resets_and_repeats(scheme):
    plant, ctrl, m = loop(K=3.0)
    c = clock()
    m = Master([plant, ctrl, c], m.connections, {"plant": {"x0": 2.5}})
    s = Settings(comm_step=0.1, stop_time=3.0, scheme=scheme)
    first = m.run(s)
    for comp in (plant, ctrl, c):
        assert not comp.calls("reset")
        assert comp.calls("init") == [("init", 0.0, {"x0": 2.5} if comp is plant else {})]
    n_log = {comp.name: len(comp.log) for comp in (plant, ctrl, c)}
    second = m.run(s)
    for comp in (plant, ctrl, c):
        new = comp.log[n_log[comp.name]:]
        assert new[0][0] == "reset"  # reset first, before the new initialize
        assert new[1][0] == "init"
        assert len(comp.calls("reset")) == 1 and len(comp.calls("init")) == 2
    assert np.array_equal(first.time, second.time)
    assert first.columns.keys() == second.columns.keys()
    for key in first.columns:
        assert np.array_equal(first[key], second[key]), key
    assert (first.ended_by, first.steps) == (second.ended_by, second.steps)
    # the first result was not overwritten by the second run
    assert first["plant.y"][0] == 2.5


def test_run_after_failed_run_resets():
    plant = make_plant(fail_at=[0.2])
    m = Master([plant], [])
    with pytest.raises(CosimulationError):
        m.run(Settings(comm_step=0.1, stop_time=1.0))
    plant.fail_at = ()
    res = m.run(Settings(comm_step=0.1, stop_time=1.0))
    assert len(plant.calls("reset")) == 1
    assert len(res.time) == 11


# -- 9. recording --------------------------------------------------------------------------


def test_records_every_output_at_every_point():
    two = FunctionComponent(
        "two", ["a", "b"], ["in"], init=lambda t0, p: 0.0,
        outputs=lambda t, s, i: [s, 10.0 * i["in"] + t],
        step=lambda t, h, s, i: s + 1.0)
    c = clock()
    mute = FunctionComponent("mute", [], [], init=lambda t0, p: None,
                             outputs=lambda t, s, i: [], step=lambda t, h, s, i: s)
    m = Master([c, mute, two], [Connection("clock", "n", "two", "in")])
    res = m.run(Settings(comm_step=0.25, stop_time=5.0))
    n = 21
    assert set(res.columns) == {"clock.n", "clock.t", "two.a", "two.b"}
    for key, col in res.columns.items():
        assert col.shape == (n,), key
    # each recorded value is what the component returned at that point (last read)
    for comp in (c, two):
        gets = {}
        for e in comp.calls("get"):
            gets[e[1]] = e[2]
        for j, out_name in enumerate(comp.output_names):
            col = res[f"{comp.name}.{out_name}"]
            assert np.array_equal(col, [gets[t][j] for t in res.time])
    assert np.array_equal(res["two.a"], np.arange(n))
    assert np.array_equal(res["two.b"], 10.0 * np.arange(n) + res.time)
    assert res.final("two.b") == 10.0 * 20 + 5.0
    assert res.final("clock.n") == 20.0
    assert isinstance(res.final("clock.t"), float)
    assert res.final("clock.t") == res["clock.t"][-1] == 19 * 0.25


def test_missing_key_raises_keyerror_naming_it():
    res = Master([clock()], []).run(Settings(comm_step=0.5, stop_time=1.0))
    with pytest.raises(KeyError, match="missing"):
        res["missing"]
    with pytest.raises(KeyError, match="plant.q"):
        res.final("plant.q")
    assert "clock.n" in str(pytest.raises(KeyError, lambda: res["missing"]).value)
