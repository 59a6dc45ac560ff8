"""The independent reference (tests/oracles/paper_reference.py) checked on its own, and the plant
FMU flown open loop against it on an inclined entry."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from entry_cosim.components.factory import open_component
from entry_cosim.master.algorithm import Master, Settings

from . import paper_reference as pr


def test_paper_reference_f_and_g0_are_the_second_derivative_of_drag():
    """Along a flight with the bank held (u = cos 60 deg), D'' from central differences of
    a tight DOP853 solution equals f + g0 u (Eq. 10 with the one sign correction);
    measured: 3e-8 relative, the finite-difference error. With the printed sign the
    difference is the term 2 D v^2 cos^2(gamma) / (r h_s), several percent of D''."""
    veh = pr.Vehicle()
    sigma = math.radians(60.0)
    sol = solve_ivp(lambda t, y: pr.eom(y, sigma, veh), (0.0, 150.0), veh.x0, method="DOP853",
                    rtol=1e-13, atol=1e-12, dense_output=True)

    def drag(t):
        x = sol.sol(t)
        return veh.lift_drag(x[0], x[3])[1]

    dt = 0.01
    for t in (40.0, 80.0, 120.0):
        x = sol.sol(t)
        lift, d = veh.lift_drag(x[0], x[3])
        fd = (drag(t + dt) - 2 * d + drag(t - dt)) / dt**2
        f, g0 = pr.paper_f_g0(d, lift, x[3], x[4], x[0])
        assert f + g0 * math.cos(sigma) == pytest.approx(fd, rel=1e-6), t
        printed = 2 * d * x[3] ** 2 * math.cos(x[4]) ** 2 / (x[0] * pr.HS)
        assert abs(printed) > 0.02 * abs(fd)
        # and D' = true_drag_rate, against central differences
        fd1 = (drag(t + dt) - drag(t - dt)) / (2 * dt)
        assert pr.true_drag_rate(x, veh) == pytest.approx(fd1, rel=1e-6)


def test_paper_reference_profile_interpolates_the_table():
    """At the nodes the quintic returns the table's D*, D*', D*''; between nodes its
    derivative agrees with central differences of its value (measured: 1e-9 relative)."""
    ref = pr.QuinticReference()
    for i in (0, 500, 1200, ref.n):
        y, dy, ddy = ref(ref.t[i])
        assert (y, dy, ddy) == pytest.approx((ref.d[i], ref.d1[i], ref.d2[i]), rel=1e-12,
                                             abs=1e-15)
    t, e = 100.037, 1e-4
    y, dy, ddy = ref(t)
    assert dy == pytest.approx((ref(t + e)[0] - ref(t - e)[0]) / (2 * e), rel=1e-6)
    assert ddy == pytest.approx((ref(t + e)[1] - ref(t - e)[1]) / (2 * e), rel=1e-6)
    assert ref(ref.t[-1] + 1.0) == (ref.d[-1], 0.0, 0.0)  # held after the last node


def test_paper_reference_ranges_on_the_papers_entry():
    """Equatorial, due east: downrange = r0 * longitude, crossrange = r0 * latitude."""
    veh = pr.Vehicle()
    down, cross = pr.ranges(0.2, -0.01, veh)
    assert down == pytest.approx(pr.R0 * 0.2, rel=1e-14)
    assert cross == pytest.approx(pr.R0 * -0.01, rel=1e-12)
    assert pr.TARGET_DOWNRANGE_M / 1e3 == pytest.approx(723.32, abs=0.005)  # paper, Sec. 4


INCLINED = {"initial_longitude": math.radians(-35.0), "initial_latitude": math.radians(20.0),
            "initial_heading": math.radians(60.0)}


@pytest.mark.fmu
@pytest.mark.parametrize("comm_step", [0.01, 1.0])
def test_plant_fmu_open_loop_on_an_inclined_entry_matches_the_papers_equations(plant_fmu,
                                                                               comm_step):
    """Bank held at 60 deg from longitude -35, latitude 20, heading 60 deg. Measured against
    the reference: 0.33 um downrange, 0.12 um crossrange, 1e-13 rad in the angles, 0.2 ns
    in the trigger time (the plant's RK4 at 0.1 s)."""
    comp = open_component("plant", plant_fmu)
    try:
        res = Master([comp], [], {"plant": {**INCLINED, "bank_angle": math.radians(60.0)}}).run(
            Settings(comm_step=comm_step, stop_signal=("plant", "termination")))
    finally:
        comp.close()
    veh = pr.Vehicle(longitude=INCLINED["initial_longitude"],
                     latitude=INCLINED["initial_latitude"], heading=INCLINED["initial_heading"])
    ref = pr.open_loop(veh, math.radians(60.0))
    assert res.final("plant.termination") == 1
    assert abs(res.final("plant.downrange") - ref.downrange) < 3e-6
    assert abs(res.final("plant.crossrange") - ref.crossrange) < 3e-6
    assert abs(res.final("plant.altitude") - ref.altitude) < 3e-6
    for name, idx in (("longitude", 1), ("latitude", 2), ("heading", 5)):
        assert abs(res.final("plant." + name) - ref.state[idx]) < 3e-12, name
    assert abs(res.final("plant.state_time") - ref.time) < 2e-9
    assert abs(res.final("plant.velocity") - 503.0) < 1e-6
    # a case where the geometry matters: neither on the equator nor heading east
    assert abs(ref.crossrange) > 30e3 and ref.state[2] > math.radians(24.0)
    assert np.isclose(ref.downrange, pr.open_loop(pr.Vehicle(), math.radians(60.0)).downrange,
                      rtol=0, atol=1e-6)  # spherical symmetry
