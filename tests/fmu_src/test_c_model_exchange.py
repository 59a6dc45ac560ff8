"""EntryPlantC's Model Exchange interface (FMI 2.0 and 3.0, beside co-simulation in the
same FMU), run by fmpy's Model Exchange path with CVode: the same flight as the FMU's own
co-simulation interface (RK4 substeps, events located inside the step), and as a
tight-tolerance scipy solve of the project's Python plant equations (plant/dynamics.py,
written apart from the C model)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from entry_cosim.plant import Coefficients, PlantParameters, derivatives
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu
from scipy.integrate import solve_ivp

pytestmark = pytest.mark.fmu

BANK_DEG = 50.0
STATES = ("r", "longitude", "latitude", "speed", "gamma", "chi")
OUT = ["t_state", *STATES, "downrange", "flight_end"]


@pytest.fixture(scope="module", params=["2.0", "3.0"])
def plant(request, native_plant_fmu, native_fmi3):
    return native_plant_fmu if request.param == "2.0" else native_fmi3["plant"]


def _fixed_bank():
    return np.array([(0.0, BANK_DEG), (1000.0, BANK_DEG)],
                    dtype=[("time", float), ("bank_cmd_deg", float)])


def _me(fmu, **start):
    return simulate_fmu(str(fmu), fmi_type="ModelExchange", solver="CVode",
                        relative_tolerance=1e-12, stop_time=1000.0, output_interval=1.0,
                        input=_fixed_bank(), output=OUT, start_values=start)


def _cs(fmu, **start):
    return simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=1000.0,
                        output_interval=1.0, input=_fixed_bank(), output=OUT,
                        start_values={"max_step": 0.01, **start})


def test_the_plant_declares_model_exchange_and_validates(plant):
    assert validate_fmu(str(plant)) == []
    md = read_model_description(str(plant))
    assert md.modelExchange is not None and md.coSimulation is not None
    assert md.modelExchange.modelIdentifier == md.coSimulation.modelIdentifier
    states = [d.variable.derivative.name for d in md.derivatives]
    assert states == list(STATES)
    assert [d.variable.name for d in md.derivatives] == [f"der({s})" for s in STATES]
    if md.fmiVersion == "2.0":
        assert md.numberOfEventIndicators == 3
    else:
        assert [e.variable.name for e in md.eventIndicators] == [
            "trigger_indicator", "impact_indicator", "skip_out_indicator"]


def test_model_exchange_flies_the_co_simulation_flight(plant):
    """A fixed-bank flight to the velocity trigger. CVode (rtol 1e-12) against the FMU's
    co-simulation (1 s steps of 100 RK4 substeps): trigger time 1.35e-8 s apart, downrange
    2.9e-5 m, state at the trigger 1.5e-10 relative, r and speed along the flight 4.6e-12
    and 4.3e-10 relative (measured, FMI 2.0 and 3.0 alike). The Model Exchange run ends at
    the trigger (terminateSimulation from the event update)."""
    me, cs = _me(plant), _cs(plant)
    t_cs = cs["t_state"][-1]
    assert cs["flight_end"][-1] == 1
    assert me["time"][-1] == pytest.approx(t_cs, abs=1e-7)
    assert me["time"][-1] < 999.0  # stopped by the event, not by the stop time
    assert me["downrange"][-1] == pytest.approx(cs["downrange"][-1], abs=3e-4)
    for name in STATES:
        assert me[name][-1] == pytest.approx(cs[name][-1], rel=1e-9, abs=1e-10), name
    # along the flight, at the common output points
    n = len(me) - 1
    assert np.allclose(me["r"][:n], cs["r"][:n], rtol=5e-11, atol=0)
    assert np.allclose(me["speed"][:n], cs["speed"][:n], rtol=4e-9, atol=0)


def test_model_exchange_trigger_time_matches_an_independent_solve(plant):
    """The trigger time against DOP853 (rtol 1e-13) on plant/dynamics.py with the same
    parameters, the event located by scipy: measured 1.33e-8 s apart (the co-simulation
    interface 1.6e-10 s), r at the trigger 1.2e-6 m."""
    p = PlantParameters()
    c = Coefficients(p)
    x0 = [p.planet_radius + p.initial_altitude, p.initial_longitude, p.initial_latitude,
          p.initial_velocity, p.initial_flight_path_angle, p.initial_heading]

    def trigger(t, x):
        return x[3] - p.trigger_velocity
    trigger.terminal, trigger.direction = True, -1
    sol = solve_ivp(lambda t, x: derivatives(t, x, math.radians(BANK_DEG), c), (0, 1000), x0,
                    method="DOP853", rtol=1e-13, atol=1e-10, events=trigger)
    t_ref = sol.t_events[0][0]
    me = _me(plant)
    assert me["time"][-1] == pytest.approx(t_ref, abs=1e-7)
    assert me["r"][-1] == pytest.approx(sol.y_events[0][0][0], abs=1e-5)


def test_model_exchange_ground_impact_is_an_event_too(plant):
    """Lift down (bank 180 deg) and a trigger below any speed reached: the flight ends at
    the ground (after 106 s), in both interfaces at the same time (measured 2.6e-8 s
    apart)."""
    me = simulate_fmu(str(plant), fmi_type="ModelExchange", solver="CVode",
                      relative_tolerance=1e-12, stop_time=1000.0, output_interval=1.0,
                      input=np.array([(0.0, 180.0), (1000.0, 180.0)],
                                     dtype=[("time", float), ("bank_cmd_deg", float)]),
                      output=OUT, start_values={"trigger_velocity": 1.0})
    cs = simulate_fmu(str(plant), fmi_type="CoSimulation", stop_time=1000.0,
                      output_interval=1.0, output=OUT,
                      input=np.array([(0.0, 180.0), (1000.0, 180.0)],
                                     dtype=[("time", float), ("bank_cmd_deg", float)]),
                      start_values={"trigger_velocity": 1.0, "max_step": 0.01})
    assert cs["flight_end"][-1] == 2
    assert me["time"][-1] == pytest.approx(cs["t_state"][-1], abs=2e-7)
    assert me["r"][-1] == pytest.approx(3397.0e3, abs=1e-2)


def test_model_exchange_refuses_the_integrating_accelerometer(plant):
    """Its window means are sampled: there is no continuous-time equivalent, said at
    initialization."""
    with pytest.raises(Exception, match="ExitInitializationMode"):
        _me(plant, accel_average_period=1.0)
