"""Flight-summary fields and branches the other tests leave unchecked: the rows where the
plant's state time is the communication time when the two differ in the last bits, a
contract parameter read through an alias with an offset, and the timing fields in seconds."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from entry_cosim.entry import experiment as ex
from entry_cosim.entry import fly as flight
from entry_cosim.system.description import Alias, SystemDescription
from entry_cosim.entry.summary import (TARGET_ALTITUDE, TARGET_DOWNRANGE, at_communication_time,
                                       contract_parameter, summarize)
from entry_cosim.master.algorithm import Settings
from entry_cosim.master.result import STOP_SIGNAL, Result


def test_state_times_a_few_ulps_off_the_communication_times_are_synced():
    """The plant reaches t_k + h by its own sum, the master's t_(k+1) = t0 + (k+1) h: over
    2000 steps of 0.1 s from t0 = 3 s the two differ in the last bits at many rows (counted
    here), and every row is still a communication-time row; the last row of a flight that
    ended 0.4 s into its step is not."""
    h, t0 = 0.1, 3.0
    time = t0 + h * np.arange(2001)
    state = np.empty_like(time)
    t = t0
    for k in range(2001):
        state[k] = t
        t = t + h
    assert np.count_nonzero(state != time) > 100
    assert at_communication_time(state, time).all()
    state[-1] = time[-2] + 0.04
    synced = at_communication_time(state, time)
    assert synced[:-1].all() and not synced[-1]


def test_a_contract_parameter_through_an_alias_with_an_offset():
    """planet_radius = 1000 r_km + 5 (an alias in km with an offset): the FMU's bound value
    3397 gives 3397005 m; with the value set by the experiment, that value as it is."""
    system = SystemDescription(name="s", components=[], connections=[],
                               aliases=[Alias("plant", "planet_radius", "r_km", 1000.0, 5.0)],
                               parameters={"plant": {"r_km": 3397.0}})
    master = SimpleNamespace(system=system, by_name={"plant": SimpleNamespace(variables={})})
    assert contract_parameter(ex.EntryExperiment(), master, "planet_radius") == 3397005.0
    exp = ex.EntryExperiment(plant_parameters={"planet_radius": 3.4e6})
    assert contract_parameter(exp, master, "planet_radius") == 3.4e6


@pytest.mark.fmu
def test_the_timing_fields_are_in_seconds(fmu_dir, native_plant_fmu, native_guidance_fmu):
    """h = 0.1 s, T_c = 0.5 s (5 steps), latency 0.3 s (3 steps): the summary gives seconds."""
    exp = ex.EntryExperiment(fmu_dir=fmu_dir, fmus="native", comm_step=0.1,
                             controller_period=0.5, latency=0.3)
    s = flight.run(exp).summary
    assert s["comm_step_s"] == 0.1
    assert s["controller_period_s"] == pytest.approx(0.5, rel=1e-15)
    assert s["latency_s"] == pytest.approx(0.3, rel=1e-15)
    assert s["status"] == "ok"


# -- the summary's signed fields on data of both signs --------------------------------------

def _hand_flight(sign, cross_sign=None):
    """A 4-row flight ending on the trigger, every signed quantity given `sign`: the end
    sign x 1.5 km past the target downrange, sign x 250 m above 10 km, sign x 2 km of
    crossrange; the estimate's errors 0.1 and -0.3 sign (the largest is of the other sign
    than the first); the bank falling (sign > 0) or rising at 10 deg/s at most;
    u_raw -1.5, 0.5, 1.2, -0.9 (times sign): half the samples saturated."""
    cross_sign = sign if cross_sign is None else cross_sign
    t = np.array([0.0, 1.0, 2.0, 3.0])
    rate = np.array([0.5, -0.2, 0.1, 0.0])
    cols = {
        "plant.state_time": t.copy(),
        "plant.altitude": np.array([20e3, 15e3, 12e3, TARGET_ALTITUDE + sign * 250.0]),
        "plant.downrange": np.array([0.0, 1e5, 5e5, TARGET_DOWNRANGE + sign * 1500.0]),
        "plant.crossrange": np.array([0.0, 0.0, cross_sign * 1e3, cross_sign * 2000.0]),
        "plant.flight_path_angle": np.full(4, -0.2),
        "plant.velocity": np.array([900.0, 700.0, 600.0, 503.0]),
        "plant.termination": np.array([0.0, 0.0, 0.0, 1.0]),
        "plant.drag_accel": np.full(4, 5.0),
        "plant.drag_rate": rate,
        "controller.drag_rate_estimate": rate + sign * np.array([0.1, -0.3, 0.05, 0.0]),
        "controller.bank_cos_unsaturated": sign * np.array([-1.5, 0.5, 1.2, -0.9]),
        "controller.bank_angle": np.radians(np.array([60.0, 55.0, 45.0, 44.0]) * sign),
        "controller.bank_reversals": np.zeros(4),
    }
    return Result(time=t, columns=cols, settings=Settings(comm_step=1.0), ended_by=STOP_SIGNAL,
                  steps=3)


def test_signed_fields_keep_their_sign_and_the_absolute_ones_do_not():
    """downrange_error, altitude_error and crossrange are signed (+ past the target, above
    it, to the left); miss_km, the estimate error's max |.|, the peak bank rate and the
    saturated fraction are magnitudes, the same for the mirrored flight. A field computed
    with abs() or with a sign flipped passes on data of one sign; here both are flown."""
    s = {sign: summarize(_hand_flight(sign), ex.EntryExperiment()) for sign in (1.0, -1.0)}
    for sign in (1.0, -1.0):
        assert s[sign]["termination"] == "velocity-trigger"
        assert s[sign]["downrange_error_km"] == pytest.approx(sign * 1.5, rel=1e-9)
        assert s[sign]["altitude_error_km"] == pytest.approx(sign * 0.25, rel=1e-9)
        assert s[sign]["crossrange_km"] == pytest.approx(sign * 2.0, rel=1e-12)
        assert s[sign]["final_altitude_km"] == pytest.approx(10.0 + sign * 0.25, rel=1e-12)
        assert s[sign]["final_flight_path_angle_deg"] == pytest.approx(-0.2 * 180 / np.pi)
        assert s[sign]["drag_rate_estimate_error_max"] == pytest.approx(0.3, rel=1e-12)
        assert s[sign]["peak_bank_rate_degps"] == pytest.approx(10.0, rel=1e-12)
        assert s[sign]["saturated_fraction"] == 0.5
        # the miss: the arc to the target, about sqrt(1.5^2 + 2^2) = 2.5 km either way
        assert s[sign]["miss_km"] == pytest.approx(2.5, rel=1e-3)
    # the crossrange's side does not change the miss (the target is on the great circle)
    mirror = summarize(_hand_flight(1.0, cross_sign=-1.0), ex.EntryExperiment())
    assert mirror["crossrange_km"] == pytest.approx(-2.0, rel=1e-12)
    assert mirror["miss_km"] == pytest.approx(s[1.0]["miss_km"], rel=1e-12)
    assert s[1.0]["drag_rate_estimate_error_rms"] == s[-1.0]["drag_rate_estimate_error_rms"]
