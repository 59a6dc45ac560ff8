"""Tests of the plant's pure numerics (plant/): dynamics, integrator, events, geometry,
parameters and dispersions.

References are independent of the code under test: the paper's Eqs. (1a-1f), (2)-(4)
re-implemented here, finite differences, spherical trigonometry, and scipy's DOP853 at
tight tolerance. Every random draw is seeded.
"""

from __future__ import annotations

import functools
import math
import re

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from entry_cosim.plant import (
    DEG,
    Coefficients,
    EntryFlight,
    EntryFrame,
    PlantParameters,
    Termination,
    aerodynamics,
    derivatives,
    drag_rate,
)

R0 = PlantParameters().planet_radius


# --------------------------------------------------------------------------------------
# Independent re-implementation of the paper's equations, straight from PlantParameters.
# --------------------------------------------------------------------------------------

def paper_forces(r, v, p: PlantParameters):
    """(rho, D, L, g) from Eqs. (2a-2b), (3), (4), with the dispersion factors applied to
    rho, C_D, C_L and m; C_D0 = m0 / (beta S), C_L0 = (L/D) C_D0 (nominal mass m0)."""
    cd0 = p.mass / (p.ballistic_coefficient * p.reference_area)
    cl0 = p.lift_to_drag * cd0
    m = p.mass * p.mass_factor
    rho = p.density_factor * p.density_surface * np.exp(-(r - p.planet_radius) / p.scale_height)
    drag = rho * v**2 * p.reference_area * (cd0 * p.cd_factor) / (2.0 * m)
    lift = rho * v**2 * p.reference_area * (cl0 * p.cl_factor) / (2.0 * m)
    return rho, drag, lift, p.mu / r**2


def paper_rhs(x, sigma, p: PlantParameters):
    """Eqs. (1a-1f) with numpy; x = (r, phi, theta, v, gamma, chi)."""
    r, _phi, theta, v, gamma, chi = x
    _rho, drag, lift, g = paper_forces(r, v, p)
    return np.array([
        v * np.sin(gamma),
        v * np.cos(gamma) * np.sin(chi) / (r * np.cos(theta)),
        v * np.cos(gamma) * np.cos(chi) / r,
        -drag - g * np.sin(gamma),
        lift * np.cos(sigma) / v - (g / v - v / r) * np.cos(gamma),
        lift * np.sin(sigma) / (v * np.cos(gamma))
        + v * np.cos(gamma) * np.sin(chi) * np.tan(theta) / r,
    ])


def initial_state(p: PlantParameters):
    return np.array([p.planet_radius + p.initial_altitude, p.initial_longitude,
                     p.initial_latitude, p.initial_velocity, p.initial_flight_path_angle,
                     p.initial_heading])


def random_states(rng, n):
    """n plausible entry states (r, phi, theta, v, gamma, chi)."""
    return [np.array([
        R0 + rng.uniform(5e3, 130e3),
        rng.uniform(-3.0, 3.0),
        rng.uniform(-1.2, 1.2),
        rng.uniform(400.0, 7000.0),
        rng.uniform(-0.6, 0.6),
        rng.uniform(0.0, 2.0 * math.pi),
    ]) for _ in range(n)]


def random_dispersed_params(rng):
    return PlantParameters(
        mass_factor=rng.uniform(0.95, 1.05), density_factor=rng.uniform(0.8, 1.2),
        cl_factor=rng.uniform(0.7, 1.3), cd_factor=rng.uniform(0.7, 1.3),
    )


# --------------------------------------------------------------------------------------
# 1. derivatives vs the paper's equations
# --------------------------------------------------------------------------------------

@pytest.mark.parametrize("dispersed", [False, True])
def test_derivatives_match_paper_equations(dispersed):
    rng = np.random.default_rng(20240101 + dispersed)
    p = random_dispersed_params(rng) if dispersed else PlantParameters()
    c = Coefficients(p)
    for x in random_states(rng, 8):
        sigma = rng.uniform(-math.pi, math.pi)
        got = np.array(derivatives(0.0, tuple(x), sigma, c))
        want = paper_rhs(x, sigma, p)
        # Same formula evaluated in a different order: agreement to rounding (rtol 1e-12,
        # atol 1e-15 for components that happen to be ~0).
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-15)
        rho, drag, lift, g = aerodynamics(x[0], x[3], c)
        np.testing.assert_allclose([rho, drag, lift, g], paper_forces(x[0], x[3], p),
                                   rtol=1e-12, atol=0.0)


# --------------------------------------------------------------------------------------
# 2. drag_rate vs a central finite difference along the flow
# --------------------------------------------------------------------------------------

def test_drag_rate_matches_finite_difference_along_flow():
    rng = np.random.default_rng(7)
    for p in (PlantParameters(), random_dispersed_params(rng)):
        c = Coefficients(p)
        for x in random_states(rng, 8):
            xdot = np.array(derivatives(0.0, tuple(x), rng.uniform(0, math.pi), c))
            h = 1e-4  # [s]; truncation ~ (h r'/h_s)^2 ~ 1e-10, rounding ~ 1e-16/h = 1e-12
            xp, xm = x + h * xdot, x - h * xdot
            fd = (aerodynamics(xp[0], xp[3], c)[1] - aerodynamics(xm[0], xm[3], c)[1]) / (2 * h)
            got = drag_rate(tuple(x), c)
            assert got == pytest.approx(fd, rel=1e-7), (x, got, fd)


# --------------------------------------------------------------------------------------
# 3. Open-loop integration accuracy, independent of the communication step
# --------------------------------------------------------------------------------------

PROFILE_RNG = np.random.default_rng(12345)
PIECEWISE_BANK = PROFILE_RNG.uniform(20.0, 90.0, 1000) * DEG  # one value per whole second


def bank_constant(t):
    return 60.0 * DEG


def bank_piecewise(t):
    # the value for the second containing t (1e-9 guards k*H landing a hair below an integer)
    return float(PIECEWISE_BANK[int(math.floor(t + 1e-9))])


PROFILES = {"constant": bank_constant, "piecewise": bank_piecewise}


@functools.lru_cache(maxsize=None)
def reference_flight(profile: str):
    """DOP853 (rtol 1e-12, atol 1e-9) of the paper's equations, one segment per second
    with the bank held, terminal event at v = trigger_velocity. Returns (t_f, x_f)."""
    p = PlantParameters()
    bank = PROFILES[profile]

    def trigger(t, x):
        return x[3] - p.trigger_velocity

    trigger.terminal, trigger.direction = True, -1
    t, x = 0.0, initial_state(p)
    for _ in range(1000):
        sigma = bank(t)
        sol = solve_ivp(lambda _t, y: paper_rhs(y, sigma, p), (t, t + 1.0), x,
                        method="DOP853", rtol=1e-12, atol=1e-9, events=trigger)
        assert sol.success
        if sol.status == 1:
            return float(sol.t_events[0][0]), sol.y_events[0][0]
        t, x = t + 1.0, sol.y[:, -1]
    raise AssertionError("reference flight never reached the velocity trigger")


@pytest.mark.parametrize("profile, H", [(prof, H) for prof in sorted(PROFILES)
                                         for H in (0.01, 0.1, 0.25, 1.0)]
                         # long steps (constant bank only): must still be split into substeps
                         + [("constant", 5.0), ("constant", 10.0)])
def test_open_loop_flight_independent_of_communication_step(profile, H):
    p = PlantParameters()
    bank = PROFILES[profile]
    flight = EntryFlight(p)
    k = 0
    while not flight.ended:
        assert k < 10000 / H, "flight did not end"
        flight.advance((k + 1) * H, bank(k * H))  # zero-order hold over [kH, (k+1)H]
        k += 1
    out = flight.outputs()
    t_ref, x_ref = reference_flight(profile)
    frame_downrange = R0 * x_ref[1]  # paper's entry: downrange = r0 * longitude
    assert flight.termination == Termination.VELOCITY_TRIGGER
    # Results independent of H. Measured against the reference: trigger time within
    # 3.2e-10 s, downrange 3.9e-7 m, altitude 9e-9 m (RK4 at its 0.1 s substeps, or H when
    # shorter); the tolerances are about ten times that.
    assert abs(out["state_time"] - t_ref) < 3e-9, (out["state_time"], t_ref)
    assert abs(out["downrange"] - frame_downrange) < 4e-6, (out["downrange"], frame_downrange)
    assert abs(out["altitude"] - (x_ref[0] - p.planet_radius)) < 1e-7
    # The event is located inside the step: v is at the trigger (measured: exactly).
    assert abs(out["velocity"] - p.trigger_velocity) < 1e-9


# --------------------------------------------------------------------------------------
# 4. Ground impact, skip-out, and a frozen state after the end
# --------------------------------------------------------------------------------------

def reference_event_time(p: PlantParameters, sigma: float, level: float, direction: int):
    """DOP853 (rtol 1e-12, atol 1e-9) time at which r crosses level in direction."""

    def event(t, x):
        return x[0] - level

    event.terminal, event.direction = True, direction
    sol = solve_ivp(lambda _t, y: paper_rhs(y, sigma, p), (0.0, 2000.0), initial_state(p),
                    method="DOP853", rtol=1e-12, atol=1e-9, events=event)
    assert sol.status == 1
    return float(sol.t_events[0][0]), sol.y_events[0][0]


def fly(p: PlantParameters, sigma: float, H: float = 1.0, t_max: float = 2000.0):
    flight = EntryFlight(p)
    k = 0
    while not flight.ended and (k + 1) * H <= t_max:
        flight.advance((k + 1) * H, sigma)
        k += 1
    return flight


def assert_frozen_after_end(flight: EntryFlight, sigma: float):
    before = (flight.t, flight.x, flight.termination, flight.outputs())
    for dt in (0.5, 3.0, 100.0):
        flight.advance(flight.t + dt, sigma + 0.3)
        assert (flight.t, flight.x, flight.termination, flight.outputs()) == before


def test_steep_entry_ends_with_ground_impact():
    p = PlantParameters(initial_flight_path_angle=-80.0 * DEG)
    sigma = 180.0 * DEG
    flight = fly(p, sigma)
    assert flight.termination == Termination.GROUND_IMPACT
    out = flight.outputs()
    assert abs(out["altitude"]) < 1e-6  # measured: 0
    assert out["velocity"] > p.trigger_velocity
    t_ref, x_ref = reference_event_time(p, sigma, p.planet_radius, -1)
    # measured: 6e-10 s, 1.8e-5 m/s (RK4 at 1 s steps against DOP853)
    assert abs(out["state_time"] - t_ref) < 1e-8, (out["state_time"], t_ref)
    assert abs(out["velocity"] - x_ref[3]) < 2e-4
    assert_frozen_after_end(flight, sigma)


def test_shallow_lifting_entry_ends_with_skip_out():
    p = PlantParameters(initial_flight_path_angle=-1.0 * DEG, lift_to_drag=0.5)
    sigma = 0.0
    flight = fly(p, sigma)
    assert flight.termination == Termination.SKIP_OUT
    out = flight.outputs()
    assert abs(out["altitude"] - p.skip_out_altitude) < 1e-6  # measured: 0
    t_ref, x_ref = reference_event_time(p, sigma, p.planet_radius + p.skip_out_altitude, +1)
    # measured: 6e-11 s, 3e-9 m/s, 1e-12 rad
    assert abs(out["state_time"] - t_ref) < 1e-9, (out["state_time"], t_ref)
    assert abs(out["velocity"] - x_ref[3]) < 3e-8
    assert out["flight_path_angle"] == pytest.approx(x_ref[4], rel=1e-9)
    assert out["flight_path_angle"] > 0.0
    assert_frozen_after_end(flight, sigma)


def test_velocity_trigger_state_frozen_after_end():
    flight = fly(PlantParameters(), 60.0 * DEG, H=2.0)
    assert flight.termination == Termination.VELOCITY_TRIGGER
    assert_frozen_after_end(flight, 60.0 * DEG)


# --------------------------------------------------------------------------------------
# 5. Geometry of the entry frame
# --------------------------------------------------------------------------------------

def test_paper_entry_frame_is_the_equator():
    frame = EntryFrame(0.0, 0.0, 90.0 * DEG, R0)
    rng = np.random.default_rng(5)
    for lon, lat in zip(rng.uniform(-3.1, 3.1, 20), rng.uniform(-1.5, 1.5, 20)):
        down, cross = frame.ranges(lon, lat)
        # exact up to rounding of atan2/asin of the same numbers: rtol 1e-12, atol 1e-6 m
        assert down == pytest.approx(R0 * lon, rel=1e-12, abs=1e-6)
        assert cross == pytest.approx(R0 * lat, rel=1e-12, abs=1e-6)


def destination(lon1, lat1, bearing, dist):
    """Point at angular distance dist along the initial bearing (from north, towards east)
    from (lon1, lat1): the spherical-trigonometry 'direct problem'."""
    lat2 = math.asin(math.sin(lat1) * math.cos(dist)
                     + math.cos(lat1) * math.sin(dist) * math.cos(bearing))
    lon2 = lon1 + math.atan2(math.sin(bearing) * math.sin(dist) * math.cos(lat1),
                             math.cos(dist) - math.sin(lat1) * math.sin(lat2))
    return lon2, lat2


LON0, LAT0, CHI0 = 30.0 * DEG, 20.0 * DEG, 40.0 * DEG


def test_great_circle_point_has_downrange_and_no_crossrange():
    frame = EntryFrame(LON0, LAT0, CHI0, R0)
    for a in (1e-4, 0.01, 0.2, 0.7, 1.5, 2.5):
        lon, lat = destination(LON0, LAT0, CHI0, a)
        down, cross = frame.ranges(lon, lat)
        # rounding of trig in a different formulation: 1e-6 m on ~1e7 m arcs
        assert down == pytest.approx(R0 * a, rel=1e-12, abs=1e-6)
        assert abs(cross) < 1e-6


def test_perpendicular_offset_crossrange_sign_and_size():
    frame = EntryFrame(LON0, LAT0, CHI0, R0)
    for b in (1e-3, 0.05, 0.3):
        # left of the heading (bearing chi0 - 90 deg) -> positive crossrange, zero downrange
        lon, lat = destination(LON0, LAT0, CHI0 - 90.0 * DEG, b)
        down, cross = frame.ranges(lon, lat)
        assert cross == pytest.approx(R0 * b, rel=1e-12)
        assert abs(down) < 1e-6
        lon, lat = destination(LON0, LAT0, CHI0 + 90.0 * DEG, b)
        down, cross = frame.ranges(lon, lat)
        assert cross == pytest.approx(-R0 * b, rel=1e-12)
        assert abs(down) < 1e-6


def test_ranges_of_random_points_match_spherical_trigonometry():
    """Along-track / cross-track distances of points given by (distance, bearing) from E,
    by the navigation formulas xt = asin(sin d sin(b - chi0)) (positive right of track),
    at = acos(cos d / cos xt)."""
    frame = EntryFrame(LON0, LAT0, CHI0, R0)
    rng = np.random.default_rng(99)
    for d, brg in zip(rng.uniform(0.01, 1.2, 20), rng.uniform(0.0, 2 * math.pi, 20)):
        lon, lat = destination(LON0, LAT0, brg, d)
        xt = math.asin(math.sin(d) * math.sin(brg - CHI0))
        at = math.copysign(math.acos(min(1.0, math.cos(d) / math.cos(xt))),
                           math.cos(brg - CHI0))
        down, cross = frame.ranges(lon, lat)
        assert cross == pytest.approx(-R0 * xt, rel=1e-9, abs=1e-3)  # positive to the left
        assert down == pytest.approx(R0 * at, rel=1e-9, abs=1e-3)


# --------------------------------------------------------------------------------------
# 6. Parameter validation
# --------------------------------------------------------------------------------------

def test_default_parameters_have_no_problems():
    assert PlantParameters().problems() == []


@pytest.mark.parametrize("kwargs, field", [
    ({"mass": 0.0}, "mass"),
    ({"mass": -1.0}, "mass"),
    ({"mass": float("nan")}, "mass"),
    ({"scale_height": float("nan")}, "scale_height"),
    ({"lift_to_drag": float("nan")}, "lift_to_drag"),
    ({"initial_velocity": float("inf")}, "initial_velocity"),
    ({"trigger_velocity": 6750.0}, "trigger_velocity"),
    ({"trigger_velocity": 7000.0}, "trigger_velocity"),
])
def test_problems_name_the_field(kwargs, field):
    problems = PlantParameters(**kwargs).problems()
    assert problems, kwargs
    # the field's own name as a whole word (so "mass_factor" would not count for "mass")
    assert any(re.search(rf"\b{field}\b", msg) for msg in problems), problems


def test_entry_flight_rejects_bad_parameters():
    with pytest.raises(ValueError, match="mass"):
        EntryFlight(PlantParameters(mass=-1))


# --------------------------------------------------------------------------------------
# 7. Dispersions
# --------------------------------------------------------------------------------------

@pytest.mark.parametrize("field, drag_scale, lift_scale", [
    ("density_factor", lambda k: k, lambda k: k),
    ("mass_factor", lambda k: 1.0 / k, lambda k: 1.0 / k),
    ("cd_factor", lambda k: k, lambda k: 1.0),
    ("cl_factor", lambda k: 1.0, lambda k: k),
])
def test_dispersion_factors_scale_drag_and_lift(field, drag_scale, lift_scale):
    rng = np.random.default_rng(31)
    nominal = Coefficients(PlantParameters())
    for k in (0.7, 0.95, 1.2):
        c = Coefficients(PlantParameters(**{field: k}))
        for x in random_states(rng, 4):
            _, d0, l0, g0 = aerodynamics(x[0], x[3], nominal)
            _, d1, l1, g1 = aerodynamics(x[0], x[3], c)
            # a single extra multiplication: rtol 1e-13
            assert d1 == pytest.approx(drag_scale(k) * d0, rel=1e-13)
            assert l1 == pytest.approx(lift_scale(k) * l0, rel=1e-13)
            assert g1 == g0
