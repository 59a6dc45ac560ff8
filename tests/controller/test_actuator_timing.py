"""The sampled loop with the bank actuator (controller/timing.py, delayed_loop_matrix,
actuator_latency) against independent references: the latency model of sampled_loop_matrix
where both apply, a time-domain simulation of the same loop written out sample by sample,
and the plant's actuator profile."""

from __future__ import annotations

import math

import numpy as np
import pytest

from entry_cosim.controller.guidance import GuidanceGains
from entry_cosim.controller.observer import discretize, observer_matrices
from entry_cosim.controller.timing import (actuator_latency, actuator_period_limit,
                                           delayed_loop_matrix, sampled_loop_matrix)
from entry_cosim.plant.actuator import BankProfile

DEG = math.pi / 180.0
GAINS = GuidanceGains(20.0, 20.0, 5.0, 2.0, 1.0, 0.481)


def _rho(f):
    return float(np.max(np.abs(np.linalg.eigvals(f))))


@pytest.mark.parametrize("period,latency", [(0.5, 0.0), (1.0, 0.3), (2.0, 1.2), (0.1, 0.07)])
def test_a_delay_within_the_period_is_the_latency_model(period, latency):
    assert _rho(delayed_loop_matrix(GAINS, period, latency)) == pytest.approx(
        _rho(sampled_loop_matrix(GAINS, period, latency)), rel=1e-12)


def test_the_delayed_loop_is_the_loop_written_out_sample_by_sample():
    """delayed_loop_matrix's F against the loop stepped by hand (the double integrator over
    the two pieces of the period, the observer fed x1 at the sample, the command applied
    `latency` after it was sent): delays of 0.3, 1.7 and 2.4 periods, with and without the
    aware law's horizon, 60 samples."""
    g = GAINS
    m, n = observer_matrices(g.a, g.b, g.eps0, g.l1, g.l2, g.eps)
    ka, kb = -g.a / g.eps0 ** 2, -g.b / g.eps0
    for period, latency, horizon in ((1.0, 0.3, 0.0), (0.5, 0.85, 0.0), (0.4, 0.96, 4.0),
                                     (2.5, 0.6, 4.0)):
        phi, gam = discretize(m, n, period, "exact")
        f = delayed_loop_matrix(g, period, latency, horizon)
        # the same loop written out: one sample of the double integrator, the observer fed
        # x1 at the sample, the command applied `latency` after it is sent
        k_lag = int(latency // period)
        r = latency - k_lag * period
        w = min(1.0, max(0.0, 1.0 - latency / horizon)) if horizon else 1.0
        big_b = ka * horizon ** 2 / 2 + kb * horizon
        rng = np.random.default_rng(1)
        x, xh = rng.normal(size=2), rng.normal(size=2)
        nus = [0.0] * (k_lag + 2)  # nu_(j-1), nu_(j-2), ...
        xi = np.concatenate([x, xh, nus[:k_lag + 1]])
        for _ in range(60):
            flown = nus[k_lag] if r > 0 else (nus[k_lag - 1] if k_lag >= 1 else None)
            nu = ka * (x[0] + xh[1] * horizon) + kb * xh[1]
            if horizon and flown is not None:
                nu += big_b * (1 - w) * flown
            if horizon:
                nu /= 1 - big_b * w
            first = nus[k_lag]
            second = nu if k_lag == 0 else nus[k_lag - 1]
            x = np.array([x[0] + x[1] * r + first * r * r / 2, x[1] + first * r])
            s = period - r
            x1_sample = xi[0]
            x = np.array([x[0] + x[1] * s + second * s * s / 2, x[1] + second * s])
            xh = phi @ xh + gam * x1_sample
            nus = [nu] + nus[:-1]
            xi = f @ xi
            assert np.allclose(xi, np.concatenate([x, xh, nus[:k_lag + 1]]), rtol=1e-9,
                               atol=1e-9 * max(1.0, np.abs(xi).max()))


def test_the_latency_is_the_mean_delay_of_the_plants_actuator():
    """int (1 - sigma(t)/A) dt of the plant's profile for a step A from rest."""
    for rate, accel, step in ((20 * DEG, 5 * DEG, 2 * DEG), (20 * DEG, 5 * DEG, 120 * DEG),
                              (20 * DEG, 0.0, 10 * DEG), (0.0, 5 * DEG, 3 * DEG)):
        prof = BankProfile(0.0, 0.0, step, rate, accel)
        t = np.linspace(0.0, prof.duration, 20001)
        y = 1.0 - np.array([prof.state(x)[0] for x in t]) / step
        assert actuator_latency(step, rate, accel) == pytest.approx(
            np.trapezoid(y, t), rel=1e-6)


def test_an_instantaneous_bank_gives_the_linear_limit():
    """Both limits 0: the period limit of the loop without the actuator (2.02 s at
    eps = 0.481, docs/lateral.md), where the spectral radius crosses 1."""
    t_star = actuator_period_limit(GAINS, 0.0, 0.0, 0.0)
    assert _rho(sampled_loop_matrix(GAINS, t_star * 0.999)) < 1.0
    assert _rho(sampled_loop_matrix(GAINS, t_star * 1.001)) >= 1.0
