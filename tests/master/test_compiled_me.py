"""Model Exchange in the compiled loop (cosim/master/me_integrator.c, compiled_me.py).

First without an FMU: the C integrator driven through ctypes on a harness whose FMI
functions are Python callbacks (a harmonic oscillator x'' = -x, so x = cos t: known
crossings and a known solution), against scipy's RK45 stepped as the Python ME path steps
it and against the analytic solution. Then real FMUs (EntryPlantC as ME, the supplier ME
plants, FMI 2.0 and 3.0) flown by the compiled loop against the Python ME path.
"""
from __future__ import annotations

import ctypes
import logging
import math
import subprocess
from ctypes import POINTER, c_double, c_int, c_size_t, c_void_p
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import scipy.integrate

from build_suppliers import build_me_plant, build_me_plant3
from entry_cosim.components.constant import ConstantSource
from entry_cosim.components.factory import open_component
from entry_cosim.entry import experiment as ex
from entry_cosim.entry import fly as flight
from entry_cosim.entry.summary import TARGET_ALTITUDE, TARGET_DOWNRANGE, reference
from entry_cosim.entry.system import describe
from entry_cosim.fmu_src.native import binaries
from entry_cosim.errors import CosimulationError
from entry_cosim.master import compiled as fl
from entry_cosim.master.algorithm import Connection, Master, Settings
from entry_cosim.master.compiled_me import EmePlant, MePlant
from entry_cosim.studies.floor import SystemFloorFlyer, floor_row
from tests.oracles import paper_reference as pr

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "cosim" / "master"


@pytest.fixture(scope="module")
def eme(tmp_path_factory):
    """me_integrator.c compiled alone (the loop's library links the same file)."""
    out = tmp_path_factory.mktemp("eme") / "libeme.so"
    subprocess.run([binaries.compiler(), "-O2", "-std=c99", "-ffp-contract=off", "-shared", "-fPIC",
                    str(SRC / "me_integrator.c"), "-o", str(out), "-lm"], check=True)
    lib = ctypes.CDLL(str(out))
    lib.eme_do_step.argtypes = [POINTER(EmePlant), c_double, c_double, POINTER(c_double)]
    lib.eme_do_step.restype = c_int
    lib.eme_work_size.argtypes = [ctypes.c_int32, ctypes.c_int32]
    lib.eme_work_size.restype = ctypes.c_int64
    return lib


class _Info(ctypes.Structure):
    _fields_ = [("more", c_int), ("terminate", c_int), ("nominals", c_int), ("values", c_int),
                ("next_defined", c_int), ("next_time", c_double)]


SET_TIME = ctypes.CFUNCTYPE(c_int, c_void_p, c_double)
VEC = ctypes.CFUNCTYPE(c_int, c_void_p, POINTER(c_double), c_size_t)
INST = ctypes.CFUNCTYPE(c_int, c_void_p)
NEW_DISCRETE = ctypes.CFUNCTYPE(c_int, c_void_p, POINTER(_Info))
COMPLETED = ctypes.CFUNCTYPE(c_int, c_void_p, c_int, POINTER(c_int), POINTER(c_int))
GET_REAL = ctypes.CFUNCTYPE(c_int, c_void_p, POINTER(ctypes.c_uint32), c_size_t, POINTER(c_double))


class Oscillator:
    """An FMI 2.0 ME model in Python: x = (cos t, -sin t); indicator x0 - 0.5 when
    `indicator`; time events at `time_events`; terminate at the `stop_at`-th event;
    CompletedIntegratorStep asks for event mode at its first call past `step_event_after`
    (terminateSimulation instead when `completed_terminates`); outputs vr 0, 1: x0, x1."""
    def __init__(self, indicator=False, time_events=(), stop_at=None, step_event_after=None,
                 completed_terminates=False):
        self.t, self.x = 0.0, [1.0, 0.0]
        self.nz = 1 if indicator else 0
        self.time_events = list(time_events)
        self.stop_at = stop_at
        self.events: list[float] = []
        self.x_at_events: list[list[float]] = []
        self.completed = 0
        self.asked = None
        self.calls: list[str] = []

        def set_time(_c, t):
            self.t = t
            return 0

        def set_x(_c, x, n):
            self.x = [x[i] for i in range(n)]
            return 0

        def get_dx(_c, dx, _n):
            dx[0], dx[1] = self.x[1], -self.x[0]
            return 0

        def get_z(_c, z, _n):
            z[0] = self.x[0] - 0.5
            return 0

        def get_x(_c, x, n):
            for i in range(n):
                x[i] = self.x[i]
            return 0

        def nominal(_c, x, n):
            for i in range(n):
                x[i] = 1.0
            return 0

        def enter_event(_c):
            self.calls.append("event")
            return 0

        def new_discrete(_c, info):
            self.events.append(self.t)
            self.x_at_events.append(list(self.x))
            info[0].more = 0
            info[0].terminate = int(self.stop_at is not None and len(self.events) >= self.stop_at)
            upcoming = [te for te in self.time_events if te > self.t + 1e-12]
            info[0].next_defined = int(bool(upcoming))
            info[0].next_time = upcoming[0] if upcoming else 0.0
            return 0

        def enter_cont(_c):
            return 0

        def completed(_c, _no_set, enter, terminate):
            self.completed += 1
            enter[0], terminate[0] = 0, 0
            if step_event_after is not None and self.t > step_event_after and not self.asked:
                self.asked = self.t
                (terminate if completed_terminates else enter)[0] = 1
            return 0

        def get_real(_c, vr, n, out):
            for i in range(n):
                out[i] = self.x[vr[i]]
            return 0

        self._keep = [SET_TIME(set_time), VEC(set_x), VEC(get_dx), VEC(get_z), VEC(get_x),
                      VEC(nominal), INST(enter_event), NEW_DISCRETE(new_discrete),
                      INST(enter_cont), COMPLETED(completed), GET_REAL(get_real)]
        self.functions = dict(zip(
            ("set_time", "set_x", "get_dx", "get_z", "get_x", "get_nominal", "enter_event",
             "update", "enter_continuous", "completed", "get_real"),
            (ctypes.cast(f, c_void_p).value for f in self._keep)))

    def plant(self, eme, rtol=1e-8, event_tol=1e-10):
        p = MePlant(2, self.nz, 2, 1, self.functions, rtol, event_tol, math.inf, True,
                    eme.eme_work_size)
        p.x[:2] = [1.0, 0.0]
        p.atol[:2] = rtol
        p.z[:1] = 0.5
        p.struct.time = 0.0
        upcoming = [te for te in self.time_events if te > 0.0]
        p.struct.has_next_event = int(bool(upcoming))
        p.struct.next_event = upcoming[0] if upcoming else 0.0
        return p


def _fly(eme, p, h, t_stop):
    """eme_do_step from 0 to t_stop by h: [(t, x0, x1)], the time the FMU stopped or None."""
    rows, k, reached = [(0.0, 1.0, 0.0)], 0, c_double(0.0)
    while k * h < t_stop - 1e-9:
        t = k * h
        s = eme.eme_do_step(ctypes.byref(p.struct), t, h, ctypes.byref(reached))
        assert s >= 0, (p.struct.err_where, p.struct.err_status)
        if s == 1:
            return rows, reached.value
        k += 1
        rows.append((k * h, p.x[0], p.x[1]))
    return rows, None


def _scipy_flight(h, t_stop, rtol=1e-8):
    """The Python ME path's stepping without events: one RK45 per communication interval,
    started from the step the last one proposed (ModelExchange._integrate)."""
    def f(_t, x):
        return np.array([x[1], -x[0]])
    x, h_try, rows, steps = np.array([1.0, 0.0]), None, [(0.0, 1.0, 0.0)], 0
    k = 0
    while k * h < t_stop - 1e-9:
        t0, t1 = k * h, k * h + h
        s = scipy.integrate.RK45(f, t0, x, t1, rtol=rtol, atol=rtol * np.ones(2),
                                 first_step=min(h_try, t1 - t0) if h_try else None)
        while s.status == "running":
            s.step()
            steps += 1
            h_try = s.h_abs
        x = s.y
        k += 1
        rows.append((k * h, x[0], x[1]))
    return rows, steps


@pytest.mark.parametrize("h", [0.1, 1.0])
def test_steps_as_scipy_rk45_and_the_analytic_solution(eme, h):
    model = Oscillator()
    p = model.plant(eme)
    rows, stopped = _fly(eme, p, h, 20.0)
    ref, steps = _scipy_flight(h, 20.0)
    assert stopped is None
    assert p.struct.steps == steps  # the same steps, hence the same step sizes
    assert model.completed == steps  # CompletedIntegratorStep after every accepted step
    got, want = np.array(rows), np.array(ref)
    assert np.max(np.abs(got - want)) < 1e-13  # scipy's arithmetic up to BLAS's grouping
    exact = np.stack([got[:, 0], np.cos(got[:, 0]), -np.sin(got[:, 0])], axis=1)
    err = np.max(np.abs(got - exact))
    assert 1e-10 < err < 1e-6  # RK45 at rtol 1e-8 over 20 s: an error, and a small one


def test_state_events_located_and_time_events_hit(eme):
    """cos t = 0.5 at pi/3 and 5 pi/3; time events at 0.25 and 2.05 (inside a step);
    the FMU asks to terminate at its fourth event (5 pi/3)."""
    model = Oscillator(indicator=True, time_events=(0.25, 2.05), stop_at=4)
    p = model.plant(eme, event_tol=1e-10)
    rows, reached = _fly(eme, p, 0.1, 10.0)
    # the crossings to RK45's own error at rtol 1e-8 (a few 1e-9 s here), the time events
    # exactly; at the located instant the indicator has changed sign, by at most the
    # bracket (event_tol 1e-10 s) times its slope (|x0'| < 1)
    assert model.events[:2] == [0.25, pytest.approx(math.pi / 3, abs=1e-8)]
    assert model.events[2] == 2.05
    assert reached == model.events[3] == pytest.approx(5 * math.pi / 3, abs=1e-8)
    assert -1e-10 < model.x_at_events[1][0] - 0.5 <= 0.0
    assert 0.0 < model.x_at_events[3][0] - 0.5 < 1e-10
    assert (p.struct.state_events, p.struct.time_events) == (2, 2)
    assert rows[-1][0] == pytest.approx(5.2, abs=1e-12)  # the last full interval [5.1, 5.2]


def test_a_failing_derivative_is_reported_with_where_and_when(eme):
    """An FMU whose derivatives fail (status error) past t = 0.5: eme_do_step returns -1
    with the call (the right-hand side), the status and the time of the failing call."""
    model = Oscillator()
    bad = ctypes.CFUNCTYPE(c_int, c_void_p, POINTER(c_double), c_size_t)(
        lambda _c, dx, _n: 3 if model.t > 0.5 else (dx.__setitem__(0, model.x[1]),
                                                    dx.__setitem__(1, -model.x[0]), 0)[2])
    model._keep.append(bad)
    model.functions["get_dx"] = ctypes.cast(bad, c_void_p).value
    p = model.plant(eme)
    reached, k = c_double(0.0), 0
    while (s := eme.eme_do_step(ctypes.byref(p.struct), k * 0.1, 0.1, ctypes.byref(reached))) == 0:
        k += 1
    assert s == -1 and k == 5  # the interval [0.5, 0.6]
    assert (p.struct.err_where, p.struct.err_status) == (1, 3)
    assert 0.5 < p.struct.err_t <= 0.6


# -- real FMUs: the compiled loop against the Python ME path ------------------------------

TIMINGS = {
    "gauss-seidel": {},
    "jacobi": {"scheme": "jacobi"},
    "multi-rate": {"rates": {"controller": 5}},
    "rate+latency+jitter": {"rates": {"controller": 5}, "latency": {"controller": 3},
                            "jitter": {"controller": 0.2}, "jitter_seed": 7},
    "jacobi+rate+latency+jitter": {"scheme": "jacobi", "rates": {"controller": 4},
                                   "latency": {"controller": 4},
                                   "jitter": {"controller": 0.1}},
}
DISPERSED = {"density_factor": 1.1, "cd_factor": 0.9}
# the rows of the two paths: the same steps, the same events, the same sample instants; the
# values equal to rounding (scipy's sums grouped by BLAS), which the closed loop carries on:
# measured at most 2.6e-12 of a state's largest magnitude, 1.2e-10 of the bank command's
# (Jacobi, h = 1 s), under the integrator's rtol 1e-8
REL = 1e-9


def _both(master, settings, params):
    """(Python ME path's result, compiled loop's result) of one run on the same master,
    with the plant's integration statistics of each."""
    master.loop = "python"
    try:
        slow = master.run(settings, params)
        slow_stats = dict(master.components[0].interface.statistics)
    finally:
        master.loop = "auto"
    fast = master.run(settings, params)
    prep = fl.prepared(master)
    assert isinstance(prep, fl._Prepared) and prep.me  # C flew it
    return slow, fast, slow_stats, dict(master.components[0].interface.statistics)


def _assert_rows(slow, fast):
    assert (slow.ended_by, slow.steps) == (fast.ended_by, fast.steps)
    assert slow.time.tobytes() == fast.time.tobytes()
    assert list(slow.columns) == list(fast.columns)
    for k in slow.columns:
        scale = float(np.max(np.abs(slow.columns[k]))) if len(slow.time) else 0.0
        np.testing.assert_allclose(fast.columns[k], slow.columns[k], rtol=0,
                                   atol=REL * scale, err_msg=k)
    assert {k: v.tolist() for k, v in slow.samples.items()} == \
        {k: v.tolist() for k, v in fast.samples.items()}
    assert slow.metadata.get("terminated") == fast.metadata.get("terminated")


@pytest.fixture(scope="module")
def me_masters(native_plant_fmu, native_guidance_fmu, native_fmi3):
    """EntryPlantC through its Model Exchange interface with DragGuidanceC, FMI 2.0 and 3.0,
    h = 1 s (the Python ME path's flights stay short)."""
    out = {}
    for version, fmus in (("2.0", {"plant": native_plant_fmu,
                                   "controller": native_guidance_fmu}), ("3.0", native_fmi3)):
        exp = ex.EntryExperiment(plant_fmu=fmus["plant"], controller_fmu=fmus["controller"],
                                 fmus="native", plant_parameters=DISPERSED, comm_step=1.0,
                                 plant_interface="model-exchange")
        out[version] = (exp, flight.open_master(exp))
    yield out
    for _exp, master in out.values():
        master.close()


@pytest.mark.fmu
@pytest.mark.parametrize("timing", list(TIMINGS))
@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_entry_plant_c_as_me_rows_of_the_python_me_path(me_masters, version, timing):
    exp, master = me_masters[version]
    assert master.components[0].interface.name == "model-exchange"
    settings = replace(flight.run_settings(exp, master.system), **TIMINGS[timing])
    slow, fast, s_stats, f_stats = _both(master, settings, flight.run_parameters(exp, master))
    _assert_rows(slow, fast)
    assert s_stats == f_stats and f_stats["state_events"] == 1  # the trigger, located
    assert fast.ended_by == "stop-signal" and fast.steps > 100


@pytest.fixture(scope="module")
def supplier_me(fmu_dir, native_guidance_fmu):
    """SupplierMEPlant (FMI 2.0) and SupplierMEPlant3 (FMI 3.0): time events every 2.5 s,
    terminateSimulation from the event update at the trigger."""
    return {"2.0": build_me_plant(fmu_dir / "me_c"), "3.0": build_me_plant3(fmu_dir / "me_c")}


@pytest.mark.fmu
@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_supplier_me_plants_time_events_and_terminate(supplier_me, native_guidance_fmu,
                                                      version):
    exp = ex.EntryExperiment(plant_fmu=supplier_me[version], controller_fmu=native_guidance_fmu,
                             fmus="native", comm_step=1.0, plant_parameters=DISPERSED,
                             plant_mapping=ROOT / "examples" / "SupplierMEPlant.mapping.toml")
    master = flight.open_master(exp)
    try:
        settings = flight.run_settings(exp, master.system)
        slow, fast, s_stats, f_stats = _both(master, settings, flight.run_parameters(exp, master))
        _assert_rows(slow, fast)
        assert s_stats == f_stats and f_stats["time_events"] > 50
        assert fast.ended_by == "stop-signal" and "plant" in fast.metadata["terminated"]
    finally:
        master.close()


@pytest.mark.fmu
@pytest.mark.parametrize("h", [0.1, 1.0])
def test_dispersed_case_against_the_paper_reference(native_plant_fmu, native_guidance_fmu, h):
    """The compiled ME flight's downrange and time at the trigger against the paper's
    equations (DOP853 at rtol 1e-12): RK45 at rtol 1e-8 is 4e-8 m (h = 0.1 s) and 8e-5 m
    (h = 1 s) off, as the Python ME path (docs/native.md)."""
    exp = ex.EntryExperiment(plant_fmu=native_plant_fmu, controller_fmu=native_guidance_fmu,
                             fmus="native", comm_step=h, plant_parameters=DISPERSED,
                             plant_interface="model-exchange")
    master = flight.open_master(exp)
    try:
        s = flight.run(exp, master=master).summary
        assert fl.prepared(master).me
    finally:
        master.close()
    ref = pr.closed_loop(pr.Vehicle(**DISPERSED), h=h)
    assert s["communication_steps"] == ref.samples
    assert abs(s["final_downrange_km"] * 1e3 - ref.downrange) < (1e-6 if h < 0.5 else 2e-4)
    assert abs(s["final_time_s"] - ref.time) < (1e-9 if h < 0.5 else 2e-7)


def test_a_watched_stop_condition_is_located_inside_the_step(eme):
    """The master's stop condition x0 <= 0.5 on the FMU's output (no indicator for it):
    located at pi/3 like a state event, the flight ended there (stopped by the watch), no
    event mode entered; then x1 = -sin t >= 0.8 (from pi + asin 0.8 on) likewise."""
    for op, x, vr, first in ((0, 0.5, 0, math.pi / 3),
                             (2, 0.8, 1, math.pi + math.asin(0.8))):
        model = Oscillator()
        p = model.plant(eme)
        s = p.struct
        s.n_watch, s.watch_vr[0], s.watch_type[0], s.watch_op[0], s.watch_x[0] = 1, vr, 0, op, x
        rows, reached = _fly(eme, p, 0.1, 10.0)
        assert reached == pytest.approx(first, abs=3e-8)  # RK45's own error over 4 s
        assert s.stopped_by == 2 and model.events == [] and model.calls == []
        assert rows[-1][0] == pytest.approx(math.floor(first * 10) / 10, abs=1e-12)
        value = model.x[vr]  # the FMU holds the located instant: the test holds there ...
        assert (value <= x) if op == 0 else (value >= x)
        assert abs(value - x) < 1e-9  # ... to event_tol times the slope


@pytest.mark.parametrize("terminates", [False, True])
def test_completed_integrator_step_asks_for_event_mode_or_to_terminate(eme, terminates):
    """CompletedIntegratorStep after every accepted step: its enterEventMode starts event
    mode at that point (a step event), its terminateSimulation ends the flight there."""
    model = Oscillator(step_event_after=0.3, completed_terminates=terminates)
    p = model.plant(eme)
    rows, reached = _fly(eme, p, 0.1, 1.0)
    assert 0.3 < model.asked <= 0.4 + 1e-12
    if terminates:
        assert reached == model.asked and p.struct.stopped_by == 1 and model.events == []
    else:
        assert reached is None and model.events == [model.asked]
        assert p.struct.step_events == 1 and p.struct.completed_steps == model.completed


@pytest.mark.fmu
def test_dop853_keeps_the_python_me_path_and_says_so_once(native_plant_fmu,
                                                         native_guidance_fmu, caplog,
                                                         monkeypatch):
    """The compiled loop integrates RK45 only: a plant asked for DOP853 flies the Python ME
    path (the reference and the fallback), and the log says why, once."""
    monkeypatch.setattr(fl, "_SAID", set())
    exp = ex.EntryExperiment(plant_fmu=native_plant_fmu, controller_fmu=native_guidance_fmu,
                             fmus="native", comm_step=1.0, plant_parameters=DISPERSED,
                             plant_interface="model-exchange", me_method="DOP853")
    master = flight.open_master(exp)
    try:
        with caplog.at_level(logging.INFO, logger=fl.LOG.name):
            for _ in range(2):
                s = flight.run(exp, master=master).summary
        assert fl.prepared(master) is False and s["termination"] == "velocity-trigger"
        said = [r.getMessage() for r in caplog.records if "DOP853" in r.getMessage()]
        assert said == ["the Python exchange loop runs this system: plant is integrated with "
                        "DOP853, which only the Python loop does"]
    finally:
        master.close()


@pytest.mark.fmu
def test_floor_flights_of_an_me_plant(fmu_dir, native_plant_fmu):
    """The floor flights (a constant source and EntryPlantC as ME, 1 s steps) on the
    compiled loop: the row the Python ME path gives, to the integrator's rounding."""
    exp = ex.EntryExperiment(fmu_dir=fmu_dir, fmus="native", plant_interface="model-exchange")
    system = describe(exp)
    flyer = SystemFloorFlyer(system, exp)
    try:
        draw = {"density_factor": 0.85, "cd_factor": 1.2, "mass_factor": 1.03}
        args = (draw, TARGET_DOWNRANGE, TARGET_ALTITUDE, reference().final_drag, 9354.5)
        fast = floor_row(flyer, *args)
        prep = fl.prepared(flyer.master)
        assert isinstance(prep, fl._Prepared) and prep.me
        flyer.master.loop = "python"
        slow = floor_row(flyer, *args)
        assert isinstance(fast["floor_km"], float) and fast.keys() == slow.keys()
        for k, v in slow.items():
            assert fast[k] == (pytest.approx(v, rel=1e-9, abs=1e-12)
                               if isinstance(v, float) else v), k
    finally:
        flyer.close()
        system.cleanup()


@pytest.mark.fmu
def test_a_failing_me_plant_same_error_and_partial_result(native_plant_fmu):
    """EntryPlantC as ME at 1e200 m/s: its outputs are not finite from the start; both loops
    raise the same error (the FMU's message, the call named as the Python ME path names it)
    with the same partial record."""
    plant = open_component("plant", native_plant_fmu, interface="model-exchange")
    master = Master([ConstantSource("command", {"bank": 10.0}), plant],
                    [Connection("command", "bank", "plant", "bank_cmd_deg")])
    try:
        errs = []
        for loop in ("python", "auto"):
            master.loop = loop
            with pytest.raises(CosimulationError) as info:
                master.run(Settings(comm_step=0.5, stop_time=10.0),
                           {"plant": {"initial_velocity": 1e200}})
            errs.append(info.value)
        assert isinstance(fl.prepared(master), fl._Prepared) and fl.prepared(master).me
        slow, fast = errs
        # the same failure, said the same way: time, component, the function (the outputs'
        # getter, as a co-simulation FMU's is named), status and the FMU's own message
        assert slow.time == fast.time
        assert [(e.component, e.function, e.status, e.messages) for e in slow.errors] == \
            [(e.component, e.function, e.status, e.messages) for e in fast.errors]
        assert fast.errors[0].function == "fmi2Get" and "returned discard" in str(fast)
        assert slow.partial.time.tobytes() == fast.partial.time.tobytes()
        assert fast.partial.ended_by == "error"
    finally:
        master.close()
