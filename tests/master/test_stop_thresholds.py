"""Master branches the other master tests do not enter: a stop threshold given as
(parameter, a, b) with b != 0 (a mapping with an offset), and the compiled loop on a run
whose only timing is a latency (no rate, no jitter)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from entry_cosim.entry import experiment as ex
from entry_cosim.entry import fly as flight
from entry_cosim.master.algorithm import Connection, Master, Settings

from tests.master.test_compiled_loop import assert_same, both_loops
from tests.master.test_master import FunctionComponent, clock


def _ramp():
    """y = 100 - 10 t (falls through the threshold), parameter p (start 5)."""
    c = FunctionComponent("src", ["y"], [], init=lambda t0, p: dict(p),
                          outputs=lambda t, s, i: [100.0 - 10.0 * t],
                          step=lambda t, h, s, i: s)

    class _Var:
        start = 5.0

    c.variables = {"p": _Var()}
    return c


@pytest.mark.parametrize("params,threshold", [({}, 2.0 * 5.0 + 30.0),
                                              ({"src": {"p": 20.0}}, 2.0 * 20.0 + 30.0)])
def test_a_parameter_threshold_is_a_times_the_value_plus_b(params, threshold):
    """stop_when y <= (p, a = 2, b = 30): the threshold is 2 p + 30 (p its start value 5, or
    20 as set), so y = 100 - 10 t first reaches it at t = (70 - 2 p) / 10."""
    m = Master([_ramp(), clock("ck")], [])
    r = m.run(Settings(comm_step=0.5, stop_time=20.0,
                       stop_when=("src", "y", "<=", ("p", 2.0, 30.0))), params)
    assert r.ended_by == "stop-condition"
    assert r.metadata["stop_threshold"] == threshold
    assert r.time[-1] == pytest.approx((100.0 - threshold) / 10.0, abs=1e-12)
    assert r["src.y"][-2] > threshold >= r["src.y"][-1]


@pytest.fixture(scope="module")
def native_master(fmu_dir, native_plant_fmu, native_guidance_fmu):
    exp = ex.EntryExperiment(plant_fmu=native_plant_fmu, controller_fmu=native_guidance_fmu,
                             fmus="native")
    master = flight.open_master(exp)
    yield exp, master
    master.close()


@pytest.mark.fmu
@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_a_latency_alone_runs_the_same_in_the_compiled_loop(native_master, scheme):
    """latency 1 step, rate 1, no jitter (test_fastloop's timings always add a rate): the
    compiled loop takes the timed exchange and gives the Python loop's bits; the command
    really arrives a step late (the run differs from the one without latency)."""
    exp, master = native_master
    base = replace(flight.run_settings(exp, master.system), scheme=scheme)
    params = flight.run_parameters(exp, master)
    slow, fast = both_loops(master, replace(base, latency={"controller": 1}), params)
    assert_same(slow, fast)
    plain = master.run(base, params)
    bank = "controller.bank_angle"
    n = min(len(plain.time), len(fast.time))
    assert not np.array_equal(plain[bank][:n], fast[bank][:n])


def test_the_timed_exchange_at_t0_is_gauss_seidel_under_jacobi():
    """Under Jacobi with a rate (the timed exchange), the first exchange at t0 is still
    Gauss-Seidel: the feedthrough dst (after src in the order) is given src's t0 output (7)
    before its outputs are read at t0, as in the plain exchange (a Jacobi pass would read
    dst first: 0)."""
    for timing in ({}, {"rates": {"dst": 2}}, {"latency": {"src": 1}}):
        src = FunctionComponent("src", ["y"], [], init=lambda t0, p: None,
                                outputs=lambda t, s, i: [7.0], step=lambda t, h, s, i: s)
        dst = FunctionComponent("dst", ["u"], ["u"], init=lambda t0, p: None,
                                outputs=lambda t, s, i: [i["u"]], step=lambda t, h, s, i: s)
        r = Master([src, dst], [Connection("src", "y", "dst", "u")]).run(
            Settings(comm_step=1.0, stop_time=4.0, scheme="jacobi", **timing))
        assert r["dst.u"][0] == 7.0, timing


@pytest.mark.fmu
@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_the_compiled_loop_applies_connection_offsets(native_plant_fmu, native_guidance_fmu,
                                                      scheme):
    """The C pair wired by hand with an offset on the bank command (+2 deg on top of the
    rad -> deg gain) and on the velocity the guidance sees (-1 m/s): the compiled loop gives
    the Python loop's bits, and the offsets change the flight."""
    from entry_cosim.components.factory import open_component

    from tests.fmu_src.test_c_plant import c_loop_connections

    def wired(offsets):
        out = []
        for c in c_loop_connections():
            off = offsets.get(c.input, 0.0)
            out.append(Connection(c.source, c.output, c.destination, c.input, c.gain, off))
        return out

    def flown(offsets, both=False):
        comps = [open_component("plant", native_plant_fmu),
                 open_component("controller", native_guidance_fmu)]
        try:
            master = Master(comps, wired(offsets))
            settings = Settings(comm_step=0.5, scheme=scheme,
                                stop_signal=("plant", "flight_end"))
            return both_loops(master, settings, {}) if both else master.run(settings)
        finally:
            for c in comps:
                c.close()

    slow, fast = flown({"bank_cmd_deg": 2.0, "velocity": -1.0}, both=True)
    assert_same(slow, fast)
    plain = flown({})
    assert abs(plain.final("plant.downrange") - fast.final("plant.downrange")) > 100.0
