"""The loop with the nonlinear servo linearised along a flown trajectory
(controller/timing.reduced_loop_rms) against independent references: the point mass's
equations differentiated numerically, the guidance's scalar drag dynamics, the plant's
actuator profile, and the vectorised flight it is built from (benchmarks/actuator_study.fly)
at the plant step (where it must fly the same loop) and at a longer period (where it is a
prediction of that flight)."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from entry_cosim.controller import timing
from entry_cosim.controller.guidance import GuidanceGains, GuidanceModel, drag_dynamics
from entry_cosim.controller.lateral import LateralSettings
from entry_cosim.controller.modes import RangeUpdateSettings
from entry_cosim.plant.actuator import BankProfile
from entry_cosim.plant.parameters import PlantParameters

DEG = math.pi / 180.0
BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"


def _point_mass(x, cos_s, sin_s, lift_over_drag, k_drag, p):
    """The point mass over a spherical, non-rotating planet, written here from its textbook
    form (r, lon, lat, v, gamma, chi), drag k_drag rho v^2 and lift L/D times it."""
    r, _lon, lat, v, gam, chi = x
    rho = p.density_surface * math.exp(-(r - p.planet_radius) / p.scale_height)
    drag = k_drag * rho * v * v
    lift = lift_over_drag * drag
    g = p.mu / (r * r)
    return np.array([
        v * math.sin(gam),
        v * math.cos(gam) * math.sin(chi) / (r * math.cos(lat)),
        v * math.cos(gam) * math.cos(chi) / r,
        -drag - g * math.sin(gam),
        lift * cos_s / v - (g / v - v / r) * math.cos(gam),
        lift * sin_s / (v * math.cos(gam)) + v * math.cos(gam) * math.sin(chi) * math.tan(lat) / r,
    ])


def test_the_plants_jacobian_is_the_point_mass_differentiated():
    """A and B of _plant_jacobian against central differences of the equations of motion
    (r, v, gamma, lon, lat, chi; the bank's cos and sin), at states of an entry."""
    p = PlantParameters()
    rng = np.random.default_rng(3)
    k_drag, ld = 1.0e-4, 0.24
    n = 6
    xs = np.array([p.planet_radius + rng.uniform(20e3, 80e3, n), rng.uniform(0.0, 0.1, n),
                   rng.uniform(-0.02, 0.02, n), rng.uniform(1500.0, 5500.0, n),
                   rng.uniform(-0.2, 0.02, n), rng.uniform(1.2, 1.9, n)])
    cs, sn = rng.uniform(-0.9, 0.9, n), rng.uniform(-0.9, 0.9, n)
    rho = p.density_surface * np.exp(-(xs[0] - p.planet_radius) / p.scale_height)
    drag = k_drag * rho * xs[3] ** 2
    z = np.zeros((1, n))
    fo = timing.LoopForcing(
        h=0.1, r=xs[0][None], v=xs[3][None], gamma=xs[4][None], drag=drag[None],
        lift=(ld * drag)[None], energy=z, ref=np.zeros((3, 1, n)), k=z, togo=z, ref_togo=z,
        ref_togo_e=z, ref_togo_r=z, lon=xs[1][None], lat=xs[2][None], chi=xs[5][None],
        offset=z, offset_lon=z, offset_lat=z, offset_chi=z, cbar=cs[None], sbar=sn[None],
        sign=z, active=z.astype(bool), ok=np.ones(n, bool), bank_limit=1.0,
        scale_height=p.scale_height, mu=p.mu, radius=p.planet_radius,
        range_update=RangeUpdateSettings(), lateral=None, model=GuidanceModel())
    a, b = timing._plant_jacobian(fo, 0)
    order = [0, 3, 4, 1, 2, 5]  # delta's order in the state (r, lon, lat, v, gamma, chi)
    for j in range(n):
        x = xs[:, j]
        for col, i in enumerate(order):
            step = 1.0 if i == 0 else (1e-3 if i == 3 else 1e-7)
            up, down = x.copy(), x.copy()
            up[i] += step
            down[i] -= step
            fd = (_point_mass(up, cs[j], sn[j], ld, k_drag, p)
                  - _point_mass(down, cs[j], sn[j], ld, k_drag, p)) / (2 * step)
            np.testing.assert_allclose(a[:, col, j], fd[order], rtol=1e-5,
                                       atol=1e-12 * max(1.0, np.abs(fd).max()))
        for col, (dc, ds) in enumerate(((1e-6, 0.0), (0.0, 1e-6))):
            fd = (_point_mass(x, cs[j] + dc, sn[j] + ds, ld, k_drag, p)
                  - _point_mass(x, cs[j] - dc, sn[j] - ds, ld, k_drag, p)) / 2e-6
            np.testing.assert_allclose(b[:, col, j], fd[order], rtol=1e-6, atol=1e-12)


def test_the_arrays_drag_dynamics_are_the_guidances():
    m = GuidanceModel()
    rng = np.random.default_rng(4)
    d, lift = rng.uniform(1.0, 150.0, 20), rng.uniform(0.1, 40.0, 20)
    v, gam = rng.uniform(1000.0, 6000.0, 20), rng.uniform(-0.25, 0.05, 20)
    r = 3.3962e6 + rng.uniform(10e3, 100e3, 20)
    f, g0 = timing.drag_dynamics_arrays(d, lift, v, gam, r, m)
    for i in range(20):
        want = drag_dynamics(d[i], lift[i], v[i], gam[i], r[i], m)
        assert (f[i], g0[i]) == pytest.approx(want, rel=1e-12)


def test_the_servo_is_the_plants_actuator():
    """_profile/_state from a state at any rate to a command (the shorter way) against
    plant/actuator.BankProfile, and _mean_cos against the profile's cos integrated finely."""
    rng = np.random.default_rng(5)
    n = 400
    sig0, cmd = rng.uniform(-math.pi, math.pi, n), rng.uniform(-math.pi, math.pi, n)
    w0 = rng.uniform(-20 * DEG, 20 * DEG, n)
    tau = rng.uniform(0.0, 12.0, n)
    prof = timing.slew_profile(timing.wrap_angle(cmd - sig0), w0, 20 * DEG, 5 * DEG)
    got, rate = timing.slew_state(prof, sig0, tau, 5 * DEG)
    for i in range(n):
        want = BankProfile(sig0[i], w0[i], cmd[i], 20 * DEG, 5 * DEG).state(tau[i])
        assert timing.wrap_angle(got[i] - want[0]) == pytest.approx(0.0, abs=1e-9)
        assert rate[i] == pytest.approx(want[1], abs=1e-9)
    j = np.arange(5)
    t = np.linspace(0.0, 4.0, 4001)
    fine = np.array([[math.cos(BankProfile(sig0[i], w0[i], cmd[i], 20 * DEG, 5 * DEG)
                               .state(x)[0]) for x in t] for i in j])
    mean = timing.slew_mean_cos(tuple(q[j] for q in prof), sig0[j], 4.0, 5 * DEG)
    np.testing.assert_allclose(mean, np.trapezoid(fine, t, axis=1) / 4.0, atol=2e-4)


@pytest.fixture(scope="module")
def study():
    sys.path.insert(0, str(BENCHMARKS))
    try:
        import actuator_study
        import lateral_study
    finally:
        sys.path.remove(str(BENCHMARKS))
    return actuator_study, lateral_study


CASES = {"instantaneous": (0.0, 0.0, False), "today's, 20 deg/s, 5 deg/s2":
         (20 * DEG, 5 * DEG, False), "aware, 20 deg/s, 5 deg/s2": (20 * DEG, 5 * DEG, True)}


_FLOWN: dict = {}  # (case, eps, period) -> (result, RMS): each flight flown once


def _flights(study, case, eps, periods, runs=3):
    actuator_study, lateral_study = study
    rate, accel, aware = CASES[case]
    f = lateral_study.draws(runs)
    lat = LateralSettings()
    kw = {"aware": {"rate": rate, "accel": accel}} if aware else {"flown_observer": rate > 0}
    out = []
    for t in periods:
        key = (case, eps, t)
        if key not in _FLOWN:
            res = actuator_study.fly(f, lateral=lat, rate=rate, accel=accel, period=t,
                                     gains={"eps": eps}, trace=t == 0.1, **kw)
            ok = res["termination"] == 1
            _FLOWN[key] = res, math.sqrt(res["obs_x1_sq"][ok].sum()
                                         / res["obs_samples"][ok].sum())
        out.append(_FLOWN[key])
    p = PlantParameters()
    forcing = timing.forcing_from_trace(out[0][0]["forcing"], out[0][0]["termination"] == 1,
                                        0.1, math.cos(lat.bank_margin), p.scale_height, p.mu,
                                        p.planet_radius, RangeUpdateSettings(), lat)
    g = GuidanceGains(20.0, 20.0, 5.0, 2.0, 1.0, eps)
    return forcing, g, rate, accel, aware, out


@pytest.mark.slow
@pytest.mark.parametrize("case", list(CASES))
def test_at_the_plant_step_the_reduced_loop_is_its_flight(study, case):
    """delta stays 0 when the loop is sampled as the recorded flight was: the same law,
    observer, servo, lateral logic and range update, sample for sample."""
    forcing, g, rate, accel, aware, out = _flights(study, case, 0.481, (0.1,))
    assert timing.reduced_loop_rms(forcing, g, 0.1, rate, accel, aware) == pytest.approx(
        out[0][1], rel=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("case,eps,period", [("instantaneous", 0.481, 2.0),
                                             ("today's, 20 deg/s, 5 deg/s2", 0.3, 0.5),
                                             ("aware, 20 deg/s, 5 deg/s2", 0.481, 1.0)])
def test_at_longer_periods_the_reduced_loop_predicts_the_flights_rms(study, case, eps, period):
    """At a period where the flight's drag-tracking RMS has grown above 1.15 x its T = 0.1 s
    value, the reduced loop's (built from the 0.1 s flight only) is within 10 % of the
    flight's growth (measured: 1.00, 1.00, 1.07). Measured on these cases: the trajectory
    held as flown (no linearised plant) misses by 0.47, 0.86, 0.68 x; the lateral logic held
    as flown (the reversals at their 0.1 s times) by 1.14 x in the aware case; a sign error
    in one entry of the plant's Jacobian by less (1.01-1.10 x): the Jacobian's own test
    catches that."""
    forcing, g, rate, accel, aware, out = _flights(study, case, eps, (0.1, period))
    base, flown = out[0][1], out[1][1]
    assert flown > 1.15 * base  # the period degrades the flight: the check has teeth
    got = timing.reduced_loop_rms(forcing, g, period, rate, accel, aware)
    assert (got / base) / (flown / base) == pytest.approx(1.0, abs=0.10)


def test_the_limit_search_finds_the_first_crossing_to_a_plant_step(study):
    """actuator_study.period_limit on RMS curves known in closed form: a ramp from 0.55 s
    crosses 1.2 x at 0.65 s, between the multiples 0.6 and 0.7 s (interpolated in log T:
    sqrt(0.6 0.7)), each period evaluated once and none past the coarse bracket; a ramp from
    2.55 s crosses inside the coarse 2-3 s interval, between 2.9 and 3 s; a curve that stays
    below 1.2 x up to 4 s has no limit."""
    actuator_study, _ = study
    calls = []

    def ramp(t):
        calls.append(t)
        return 1.0 + 2.0 * max(0.0, t - 0.55)

    t_star, seen = actuator_study.period_limit(ramp)
    assert t_star == pytest.approx(math.sqrt(0.6 * 0.7), rel=1e-12)
    assert len(calls) == len(set(calls)) == len(seen)  # each period evaluated once
    assert {0.6, 0.7} <= set(seen) and max(seen) == 1.0  # nothing past the bracket flown
    late, _ = actuator_study.period_limit(lambda t: 1.0 + 0.5 * max(0.0, t - 2.55))
    assert late == pytest.approx(math.exp(0.5 * (math.log(2.9) + math.log(3.0))), rel=1e-12)
    assert actuator_study.period_limit(lambda t: 1.0 + 0.01 * t)[0] is None
