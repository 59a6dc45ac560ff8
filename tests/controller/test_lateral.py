"""The bank actuator (plant/actuator.py), the lateral logic (controller/lateral.py) and the
plant's lateral dynamics for a signed, reversing bank against tests/oracles/lateral_reference.py."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from entry_cosim.controller.lateral import (
    LateralLogic,
    LateralSettings,
    margin_cos,
    observer_mismatch_gain,
    parameter_table,
    target_offset,
)
from entry_cosim.controller.observer import observer_matrices
from entry_cosim.plant.actuator import (
    BankActuator,
    BankProfile,
    reversal_time,
    wrap_angle,
)
from entry_cosim.plant.flight import EntryFlight
from entry_cosim.plant.parameters import PlantParameters
from scipy.integrate import solve_ivp

from ..oracles import lateral_reference as ref

DEG = math.pi / 180.0


# -- the plant's lateral dynamics against the Cartesian reference --------------------------

def _project(schedule, p, h=0.1):
    flight, out, k = EntryFlight(p), [], 0
    for t_end, sigma in schedule:
        while k * h < t_end - 1e-9:
            k += 1
            flight.advance(k * h, sigma)
        out.append(flight.x)
    return out


@pytest.mark.parametrize("factors", [(1.0, 1.0, 1.0, 1.0), (1.03, 0.85, 1.25, 0.8)])
def test_reversing_bank_flight_matches_the_cartesian_reference(factors):
    p = PlantParameters(mass_factor=factors[0], density_factor=factors[1],
                        cl_factor=factors[2], cd_factor=factors[3])
    schedule = [(60.0, 60 * DEG), (130.0, -60 * DEG), (160.0, 60 * DEG)]
    y0 = ref.initial_state(p.initial_altitude, p.initial_velocity, p.initial_flight_path_angle,
                           p.initial_longitude, p.initial_latitude, p.initial_heading)
    want = ref.fly(schedule, y0, factors)
    got = _project(schedule, p)
    headings = []
    for (r, lon, lat, v, gamma, chi), (rr, rlon, rlat, rv, rgamma, rchi) in zip(got, want):
        headings.append(chi)
        # measured: |d lat|, |d lon| <= 2.4e-12 rad (8e-6 m), |d heading| <= 5e-11 rad,
        # |dr| <= 1e-6 m, |dv| <= 3.3e-7 m/s
        assert abs(lat - rlat) * ref.R0 < 1e-4
        assert abs(lon - rlon) * ref.R0 < 1e-4
        assert abs(chi - rchi) < 5e-10
        assert abs(r - rr) < 1e-5
        assert abs(v - rv) < 2e-6
    # the reversals are seen: the heading grows under +60 deg, falls under -60 deg, grows again
    assert headings[0] > 90 * DEG and headings[1] < 80 * DEG and headings[2] > headings[1]


def test_target_offset_is_the_crossrange_left_of_the_velocity_plane_and_constant_without_side_lift():
    # at the equator heading east, a target 10 km north is 10 km to the left: +10 km
    d = target_offset(0.0, 0.0, 90 * DEG, 0.2, 10e3 / ref.R0, ref.R0)
    assert d == pytest.approx(10e3, rel=1e-9)
    # with no side lift (sigma = 0) the velocity plane is fixed: delta must not change
    y0 = ref.initial_state(126.1e3, 6750.0, -14.4 * DEG, 0.1, 0.3, 40 * DEG)
    states = ref.fly([(50.0, 0.0), (120.0, 0.0), (180.0, 0.0)], y0)
    tgt = (0.25, 0.45)
    offsets = [target_offset(lon, lat, chi, *tgt, ref.R0) for _r, lon, lat, _v, _g, chi in states]
    first = target_offset(0.1, 0.3, 40 * DEG, *tgt, ref.R0)
    assert abs(first) > 1e3
    assert max(abs(o - first) for o in offsets) < 1e-3  # measured 2e-6 m


# -- the actuator -------------------------------------------------------------------------

def test_zero_limits_fly_the_command_instantly():
    act = BankActuator()
    act.advance(2.5, 0.1)
    assert act.angle == pytest.approx(2.5, abs=1e-15) and act.rate == 0.0


def test_rate_limit_only_is_a_ramp_at_the_rate():
    act = BankActuator(rate_limit=0.2)
    for k in range(1, 6):
        act.advance(1.0, 0.1)
        assert act.angle == pytest.approx(0.02 * k, abs=1e-14)
    assert act.profile(1.0).duration == pytest.approx((1.0 - 0.1) / 0.2, rel=1e-12)


@pytest.mark.parametrize("delta, wm, am", [(100 * DEG, 20 * DEG, 5 * DEG),   # trapezoid
                                           (30 * DEG, 20 * DEG, 5 * DEG),    # triangle
                                           (-2.0, 0.5, 0.1)])
def test_rate_and_acceleration_give_the_time_optimal_profile(delta, wm, am):
    p = BankProfile(0.0, 0.0, delta, wm, am)
    # closed form: 2 sqrt(|d| / a) (triangle) or |d| / w + w / a (trapezoid)
    d = abs(delta)
    want = 2 * math.sqrt(d / am) if d <= wm * wm / am else d / wm + wm / am
    assert p.duration == pytest.approx(want, rel=1e-12)
    assert reversal_time(delta, wm, am) == pytest.approx(want, rel=1e-12)
    # it arrives at rest on the command, and not a step earlier
    assert p.state(want)[0] == pytest.approx(delta, abs=1e-12)
    assert abs(p.state(want - 0.05)[0] - delta) > 0.0
    # the limits hold along the way
    ts = [want * i / 400 for i in range(401)]
    rates = [p.state(t)[1] for t in ts]
    assert max(abs(w) for w in rates) <= wm * (1 + 1e-12)
    acc = [(b - a) / (ts[1] - ts[0]) for a, b in itertools.pairwise(rates)]
    assert max(abs(a) for a in acc) <= am * (1 + 1e-9)


def test_wrap_around_takes_the_short_way():
    # +170 deg -> -170 deg: 20 deg through 180, not 340 deg through 0
    p = BankProfile(170 * DEG, 0.0, -170 * DEG, 20 * DEG, 5 * DEG)
    assert p.duration == pytest.approx(reversal_time(20 * DEG, 20 * DEG, 5 * DEG), rel=1e-12)
    mid = p.state(0.5 * p.duration)[0]
    assert wrap_angle(mid) == pytest.approx(-math.pi, abs=1e-9) or \
        wrap_angle(mid) == pytest.approx(math.pi, abs=1e-9)


def test_the_flown_bank_does_not_depend_on_the_step():
    # a command held over 6 s, flown in 1, 7, 60 steps (and a moving start): same state
    ends = []
    for n in (1, 7, 60):
        act = BankActuator(20 * DEG, 5 * DEG, angle=-0.3, rate=0.1)
        for _ in range(n):
            act.advance(1.2, 6.0 / n)
        ends.append((act.angle, act.rate))
    for a, w in ends[1:]:
        assert a == pytest.approx(ends[0][0], abs=1e-12)
        assert w == pytest.approx(ends[0][1], abs=1e-12)
    # and it tracks a reversing command sequence without overshooting the limits
    act = BankActuator(20 * DEG, 5 * DEG, angle=60 * DEG)
    seen = []
    for k in range(200):
        act.advance(-60 * DEG if k < 120 else 60 * DEG, 0.1)
        seen.append(act.angle)
        assert abs(act.rate) <= 20 * DEG * (1 + 1e-12)
    assert seen[119] == pytest.approx(-60 * DEG, abs=1e-9)
    assert min(seen) >= -60 * DEG - 1e-9


# -- the lateral logic ----------------------------------------------------------------------

def test_first_sample_turns_towards_the_target_and_keeps_the_magnitude():
    logic = LateralLogic()
    assert logic.sample(0.0, 0.7, offset=+500.0, velocity=6000.0) == pytest.approx(-0.7)
    logic = LateralLogic()
    assert logic.sample(0.0, 0.7, offset=-500.0, velocity=6000.0) == pytest.approx(0.7)
    assert logic.reversals == 0


def test_reversal_when_the_corridor_is_crossed_and_never_twice_within_the_interval():
    s = LateralSettings(corridor_low=1000.0, corridor_high=1000.0, reversal_min_interval=10.0,
                        reversal_max_swing=math.pi)
    logic = LateralLogic(s)
    logic.sample(0.0, 0.5, offset=-10.0, velocity=3000.0)  # turning right (+)
    assert logic.sample(1.0, 0.5, offset=999.0, velocity=3000.0) > 0  # inside: no reversal
    assert logic.sample(2.0, 0.5, offset=1001.0, velocity=3000.0) < 0  # crossed: reversed
    assert logic.reversals == 1
    # at once beyond the other side: must wait 10 s from the reversal at t = 2
    for t in (3.0, 6.0, 11.9):
        assert logic.sample(t, 0.5, offset=-5000.0, velocity=3000.0) < 0
    assert logic.sample(12.0, 0.5, offset=-5000.0, velocity=3000.0) > 0
    assert logic.reversals == 2


def test_sampling_again_at_the_same_time_re_decides():
    s = LateralSettings(reversal_max_swing=math.pi, corridor_low=100.0, corridor_high=100.0)
    logic = LateralLogic(s)
    logic.sample(0.0, 1.0, offset=-1.0, velocity=3000.0)
    assert logic.sample(30.0, 1.0, offset=500.0, velocity=3000.0) < 0  # reversed
    assert logic.sample(30.0, 1.0, offset=50.0, velocity=3000.0) > 0   # inputs set anew
    assert logic.reversals == 0
    assert logic.sample(30.0, 1.0, offset=500.0, velocity=3000.0) < 0
    assert logic.reversals == 1 and logic.last_reversal == 30.0


def test_corridor_schedule_frozen_and_saturated():
    s = LateralSettings()
    assert s.corridor(503.0) == pytest.approx(250.0)
    assert s.corridor(6750.0) == pytest.approx(7000.0)
    assert s.corridor((503.0 + 6750.0) / 2) == pytest.approx((250.0 + 7000.0) / 2)
    logic = LateralLogic(s)
    logic.sample(0.0, 1.0, offset=-1.0, velocity=1000.0)
    assert logic.sample(50.0, 1.0, offset=5e3, velocity=1000.0, frozen=True) > 0
    # a swing of 2 x 60 deg waits (max 40 deg) until the offset is critical (3 x 250 m),
    # a swing of 2 x 15 deg (near lift up) goes at once
    s2 = LateralSettings(reversal_max_swing=40 * DEG, critical_corridor_factor=3.0)
    logic = LateralLogic(s2)
    logic.sample(0.0, 60 * DEG, offset=-1.0, velocity=503.0)
    assert logic.sample(50.0, 60 * DEG, offset=600.0, velocity=503.0) > 0
    assert logic.sample(51.0, 60 * DEG, offset=800.0, velocity=503.0) < 0
    logic = LateralLogic(s2)
    logic.sample(0.0, 165 * DEG, offset=-1.0, velocity=503.0)
    assert logic.sample(50.0, 165 * DEG, offset=300.0, velocity=503.0) < 0


def test_bank_margin_and_the_parameter_table():
    s = LateralSettings(bank_margin=10 * DEG)
    logic = LateralLogic(s)
    assert logic.sample(0.0, 0.0, offset=-1.0, velocity=3000.0) == pytest.approx(10 * DEG)
    assert abs(logic.sample(1.0, math.pi, offset=-1.0, velocity=3000.0)) == \
        pytest.approx(170 * DEG)
    assert margin_cos(1.0, 10 * DEG) == pytest.approx(math.cos(10 * DEG))
    rows = parameter_table()
    assert {r["name"] for r in rows} >= {"corridor_low", "reversal_min_interval", "bank_margin"}
    assert all(r["low"] <= r["default"] <= r["high"] for r in rows)
    bad = LateralSettings(corridor_low=-1.0, corridor_velocity_high=100.0)
    assert any(p.startswith("corridor_low = -1.0") for p in bad.problems())
    assert LateralSettings(corridor_velocity_high=400.0).problems()


def test_observer_mismatch_gain_is_the_held_disturbance_response():
    m, _n = observer_matrices(20.0, 5.0, 20.0, 2.0, 1.0, 0.45)
    sol = solve_ivp(lambda _t, x: m @ x + np.array([0.0, 1.0]), (0.0, 0.1), [0.0, 0.0],
                    method="DOP853", rtol=1e-12, atol=1e-15)
    # measured agreement 1e-17 on entries of order 1e-3 .. 1e-1
    np.testing.assert_allclose(observer_mismatch_gain(m, 0.1), sol.y[:, -1], rtol=1e-9,
                               atol=1e-14)


# -- each documented boundary of the lateral logic, walked exactly ----------------------

TINY = 5e-324  # the smallest offset of either sign


@pytest.mark.parametrize("offset,sign", [(0.0, 1.0), (-0.0, 1.0), (TINY, -1.0), (-TINY, 1.0)])
def test_first_sample_sign_at_zero_offset_is_plus(offset, sign):
    """s = -sign(delta), +1 when delta = 0 (either zero): a rule written with >= 0 turns
    left on a target dead ahead."""
    assert LateralLogic().sample(0.0, 0.7, offset=offset, velocity=6000.0) == sign * 0.7


def _turning(sign, **settings):
    s = LateralSettings(corridor_low=1000.0, corridor_high=1000.0, reversal_min_interval=10.0,
                        reversal_max_swing=math.pi, **settings)
    logic = LateralLogic(s)
    logic.sample(0.0, 0.5, offset=-sign * 1.0, velocity=3000.0)
    assert logic.sign == sign
    return logic


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_reversal_at_the_corridor_edge_is_strictly_outside(sign):
    """s = +1 reverses when delta > +d, s = -1 when delta < -d: exactly on the edge (d =
    1000 m, exact in binary) is inside; the next double out is outside."""
    edge = sign * 1000.0
    assert _turning(sign).sample(20.0, 0.5, offset=edge, velocity=3000.0) == sign * 0.5
    beyond = math.nextafter(edge, sign * math.inf)
    assert _turning(sign).sample(20.0, 0.5, offset=beyond, velocity=3000.0) == -sign * 0.5


def test_reversal_interval_is_reached_exactly_at_its_end():
    """t - last_reversal >= reversal_min_interval: a reversal at t = 2 s, the next allowed
    at 12 s exactly, not one ulp before."""
    logic = _turning(1.0)
    assert logic.sample(2.0, 0.5, offset=2000.0, velocity=3000.0) < 0  # reversed at t = 2
    early = math.nextafter(12.0, 0.0)
    assert logic.sample(early, 0.5, offset=-2000.0, velocity=3000.0) < 0
    assert logic.sample(12.0, 0.5, offset=-2000.0, velocity=3000.0) > 0
    assert logic.reversals == 2


def test_no_reversal_at_the_minimum_velocity_itself():
    """V > reversal_min_velocity, strictly: at 1000 m/s none, one ulp above it reverses."""
    at = _turning(1.0, reversal_min_velocity=1000.0)
    assert at.sample(20.0, 0.5, offset=2000.0, velocity=1000.0) > 0
    above = _turning(1.0, reversal_min_velocity=1000.0)
    assert above.sample(20.0, 0.5, offset=2000.0, velocity=math.nextafter(1000.0, 2e3)) < 0


def test_swing_and_critical_factor_at_their_bounds():
    """A swing of 2 min(m, pi - m) <= reversal_max_swing goes at once (the bound itself
    included); a larger one waits until |delta| > critical_corridor_factor d, strictly."""
    swing, m = 0.5, 0.25  # 2 m == swing exactly
    s = LateralSettings(corridor_low=1000.0, corridor_high=1000.0, reversal_max_swing=swing,
                        critical_corridor_factor=3.0)
    logic = LateralLogic(s)
    logic.sample(0.0, m, offset=-1.0, velocity=3000.0)
    assert logic.sample(30.0, m, offset=1001.0, velocity=3000.0) < 0  # at the swing bound
    wide = math.nextafter(m, 1.0)  # a swing one ulp too wide: waits for 3 d
    for offset, reversed_ in ((3000.0, False), (math.nextafter(3000.0, 4e3), True)):
        logic = LateralLogic(s)
        logic.sample(0.0, wide, offset=-1.0, velocity=3000.0)
        assert (logic.sample(30.0, wide, offset=offset, velocity=3000.0) < 0) == reversed_


@pytest.mark.parametrize("command", [math.pi, -math.pi])
def test_a_half_turn_goes_the_negative_way(command):
    """e = wrap(sigma_c - sigma) in [-pi, pi): a command exactly half a turn away (from 0 to
    +pi or to -pi) is reached turning negative, both ways the same profile."""
    p = BankProfile(0.0, 0.0, command, 20 * DEG, 5 * DEG)
    assert p.state(0.25 * p.duration)[1] < 0.0
    assert p.state(0.5 * p.duration)[0] == pytest.approx(-math.pi / 2, abs=1e-12)
    assert p.state(p.duration)[0] == pytest.approx(-math.pi, abs=1e-12)
    rate_only = BankProfile(0.0, 0.0, command, 20 * DEG, 0.0)
    assert rate_only.phases[0][2] == -20 * DEG  # the rate, negative


def test_no_error_and_no_rate_is_at_rest_and_a_rate_alone_brakes():
    """e = 0 with w0 = 0 (on the switching curve): no motion; e = 0 with w0 != 0: it
    overshoots and comes back (the profile ends on the command at rest)."""
    still = BankProfile(0.3, 0.0, 0.3, 20 * DEG, 5 * DEG)
    assert still.duration == 0.0 and still.state(1.0) == (0.3, 0.0)
    moving = BankProfile(0.3, 10 * DEG, 0.3, 20 * DEG, 5 * DEG)
    assert moving.duration > 0.0
    sigma, w = moving.state(moving.duration)
    assert sigma == pytest.approx(0.3, abs=1e-12) and w == pytest.approx(0.0, abs=1e-12)
    assert moving.state(moving.duration / 4)[0] > 0.3  # it went on first
