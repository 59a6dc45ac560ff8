"""The guidance's actuator model (controller/bank_model.py) against the plant's actuator
(plant/actuator.py, written separately), and the guidance computer with and without it:
told the plant's limits, the model says at every sample the bank the plant flies; told no
limits, the computer is the one without a model, output for output, bit for bit."""

from __future__ import annotations

import math
import random

import numpy as np
import pytest

from entry_cosim.controller import (GuidanceComputer, GuidanceGains, GuidanceInputs,
                                    GuidanceModel, GuidanceSettings, ReferenceProfile)
from entry_cosim.controller.bank_model import (LEAD, BankModel, slew, slew_duration,
                                               slew_state, wrap_angle)
from entry_cosim.controller.lateral import LateralSettings
from entry_cosim.controller.modes import EnergyReference, RangeUpdateSettings
from entry_cosim.plant.actuator import BankActuator, BankProfile, reversal_time
from entry_cosim.plant.flight import EntryFlight
from entry_cosim.plant.parameters import PlantParameters

DEG = math.pi / 180.0
RATE, ACCEL = 20.0 * DEG, 5.0 * DEG  # the actuator
MC_GAINS = GuidanceGains(20.0, 20.0, 5.0, 2.0, 1.0, 0.45)
PROFILE = ReferenceProfile.load()
TARGET = 12.2 * DEG * 3397.0e3


@pytest.mark.parametrize("limits", [(RATE, ACCEL), (RATE, 0.0), (0.0, ACCEL)])
def test_a_slew_is_the_plants_profile_for_any_turn_below_half_a_turn(limits):
    """From random banks, rates and commands: the model's slew by the wrapped error is the
    plant's BankProfile at random instants (the same closed form written twice), and its
    duration the rest-to-rest time when it starts at rest."""
    rng = random.Random(3)
    worst = 0.0
    for _ in range(3000):
        s0, cmd = rng.uniform(-math.pi, math.pi), rng.uniform(-math.pi, math.pi)
        w0 = rng.uniform(-RATE, RATE) if limits[1] > 0.0 else 0.0
        tau = rng.uniform(0.0, 15.0)
        e = wrap_angle(cmd - s0)
        phases, w_used = slew(e, w0, *limits)
        turned, rate = slew_state(phases, w_used, e, tau)
        want, want_rate = BankProfile(s0, w0, cmd, *limits).state(tau)
        worst = max(worst, abs(s0 + turned - want), abs(rate - want_rate))
        if w0 == 0.0:
            assert slew_duration(phases) == pytest.approx(reversal_time(e, *limits), abs=1e-12)
    assert worst < 1e-12


def test_the_long_way_round_turns_more_than_half_a_turn_and_ends_at_rest():
    phases, w0 = slew(-1.6 * math.pi, 0.1, RATE, ACCEL)
    d = slew_duration(phases)
    assert slew_state(phases, w0, -1.6 * math.pi, d + 1.0) == (-1.6 * math.pi, 0.0)
    turned, rate = slew_state(phases, w0, -1.6 * math.pi, d)
    assert turned == pytest.approx(-1.6 * math.pi, abs=1e-12) and abs(rate) < 1e-12
    # braking first (the rate 0.1 rad/s the other way), then the bang-coast-bang
    assert phases[0][1] < 0.0 and phases[1][2] == -RATE


def test_the_model_flies_the_commands_as_the_plants_actuator_does():
    """A command sequence with reversals through 0 and through 180 deg, held over steps of
    0.5 s: the model's bank and rate after each step are the plant actuator's, and its mean
    cos over the step is the plant's profile's (Simpson against a 2000-point midpoint
    rule)."""
    model, plant = BankModel(RATE, ACCEL), BankActuator(RATE, ACCEL)
    rng = random.Random(5)
    h = 0.5
    for k in range(400):
        target = rng.choice([1, -1]) * rng.uniform(10 * DEG, 170 * DEG) if k % 30 == 0 \
            else (model.angle if k else 0.3)
        cmd, _e, direction = model.plan(target, math.cos(target), False, 0.0)
        if k == 0:
            plant.angle = wrap_angle(cmd)  # both start at rest on the first command
        model.hold(cmd, direction)
        prof = plant.profile(cmd)
        mean = model.step(h)
        plant.advance(cmd, h)
        want = np.mean([math.cos(prof.angle(h * (i + 0.5) / 2000)) for i in range(2000)])
        assert abs(wrap_angle(model.angle - plant.angle)) < 1e-12
        assert model.rate == pytest.approx(plant.rate, abs=1e-12)
        assert mean == pytest.approx(want, abs=1e-6)


def test_a_command_is_never_more_than_the_lead_from_the_models_bank():
    model = BankModel(RATE, ACCEL)
    model.hold(0.2, 0.0)
    model.step(0.1)
    for target in np.linspace(-math.pi, math.pi, 101):
        for rev in (False, True):
            cmd, e, _ = model.plan(float(target), 0.0, rev, -1.0)
            assert abs(e) <= LEAD and abs(wrap_angle(cmd - model.angle) - e) < 1e-12


def test_a_reversal_passes_the_side_of_less_lift_error_and_keeps_it():
    """From +100 deg (lift a little down) to -100 deg: through lift down (pi) when the law
    wants lift down, through lift up (0) when it wants lift up; the way is kept while the
    model's bank has not crossed, though the shorter way flips."""
    for u, through_up in ((-0.6, False), (0.6, True)):
        model = BankModel(RATE, ACCEL)
        model.hold(100 * DEG, 0.0)
        model.step(0.1)
        cmd, e, direction = model.plan(-100 * DEG, u, True, -1.0)
        assert (e < 0.0) == through_up and direction == math.copysign(1.0, e)
        for _ in range(200):
            model.hold(cmd, direction)
            model.step(0.1)
            cmd, e, direction = model.plan(-100 * DEG, -u, False, -1.0)
            if model.angle < 0.0:
                break
            assert (e < 0.0) == through_up  # kept, whatever the lift wanted now
        assert model.angle < 0.0 and direction == 0.0


def _settings(rate=0.0, accel=0.0, **kw):
    return GuidanceSettings(MC_GAINS, GuidanceModel(), 0.0, "observer", "exact", "energy",
                            True, RangeUpdateSettings(), TARGET, True, LateralSettings(),
                            bank_rate_limit=rate, bank_acceleration_limit=accel, **kw)


def _fly(settings, plant_limits, period=0.5, draw=(1.02, 0.9, 1.2, 0.85)):
    """One closed-loop flight: the plant (plant/flight.py) with the actuator limits, the
    guidance computer sampled every period; per sample (outputs, model bank, plant's bank
    flown at the sample)."""
    p = PlantParameters(mass_factor=draw[0], density_factor=draw[1], cl_factor=draw[2],
                        cd_factor=draw[3], bank_rate_limit=plant_limits[0],
                        bank_acceleration_limit=plant_limits[1], max_step=0.1)
    flight = EntryFlight(p)
    computer = GuidanceComputer(settings, PROFILE, EnergyReference(PROFILE))
    rows, t = [], 0.0
    while not flight.ended:
        o = flight.outputs()
        out = computer.sample(t, GuidanceInputs(
            o["drag_accel"], o["lift_accel"], o["velocity"], o["flight_path_angle"],
            o["radius"], o["drag_rate"], o["downrange"], o["longitude"], o["latitude"],
            o["heading"]))
        model = computer.bank_model
        rows.append((out, model.angle if model is not None and model.started else math.nan,
                     o["bank_angle_flown"]))
        computer.step(period)
        flight.advance(t + period, out.bank_angle)
        t = (len(rows)) * period
    return rows, flight.outputs()


def test_told_no_limits_the_computer_is_the_one_without_a_model_bit_for_bit():
    """Limits 0 (the parameters' start values): every output of every sample of a flight
    the same bits as the computer built without the fields (today's law)."""
    plain = GuidanceSettings(MC_GAINS, GuidanceModel(), 0.0, "observer", "exact", "energy",
                             True, RangeUpdateSettings(), TARGET, True, LateralSettings())
    a, end_a = _fly(plain, (RATE, ACCEL))
    b, end_b = _fly(_settings(0.0, 0.0, bank_model_feed=1.0), (RATE, ACCEL))
    assert [r[0] for r in a] == [r[0] for r in b] and end_a == end_b
    assert a[-1][0].bank_reversals >= 2


def test_told_the_plants_limits_the_model_says_the_bank_the_plant_flies():
    """At every sample after the first, the model's bank is the plant's flown bank (the
    plant's actuator starts at rest on the first command, as the model does), and the
    command never more than LEAD from it; the flight reverses and ends near the target."""
    rows, end = _fly(_settings(RATE, ACCEL), (RATE, ACCEL))
    diff = [abs(wrap_angle(m - f)) for _o, m, f in rows[1:]]
    assert max(diff) < 1e-9
    assert max(abs(wrap_angle(o.bank_angle - m)) for o, m, _f in rows[1:]) <= LEAD + 1e-12
    assert rows[-1][0].bank_reversals >= 2
    assert abs(end["downrange"] - TARGET) < 3.0e3 and abs(end["crossrange"]) < 3.0e3
