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
from entry_cosim.entry.summary import at_communication_time, contract_parameter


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
