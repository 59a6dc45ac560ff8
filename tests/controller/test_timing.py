"""The sampled loop with a flight computer's timing (controller.timing) against independent
references: a direct simulation of the linear sampled-data loop with solve_ivp, the
continuous-time poles, and flights through the FMUs."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from entry_cosim.controller import GuidanceGains
from entry_cosim.controller.timing import latency_limit, sampled_loop_matrix, spectral_radius

G = GuidanceGains()


def simulate_one_period(xi, T, L, g, drag_rate="observer", averaging=False, compensated=False):
    """One period of the linear sampled loop, integrated by solve_ivp (rtol 1e-12) with the
    virtual control held: nu_(j-1) over [0, L), nu_j over [L, T); the observer advanced by
    the exact zero-order-hold solution of its own ODE with the sample held (expm)."""
    x1, x2, z1, z2, nu_prev = xi[:5]
    y = xi[5] if averaging else x1
    if averaging and compensated:
        y = y + T / 2 * z2  # the mean brought forward with the observer's rate estimate
    nu = -g.a / g.eps0 ** 2 * y - g.b / g.eps0 * (z2 if drag_rate == "observer" else x2)

    def rhs(t, s):
        v = nu_prev if t < L else nu
        return [s[1], v, s[0]]

    s0 = [x1, x2, 0.0]
    if L > 0:
        s0 = solve_ivp(rhs, (0, L), s0, rtol=1e-12, atol=1e-14).y[:, -1]
    s1 = solve_ivp(lambda t, s: [s[1], nu, s[0]], (L, T), s0, rtol=1e-12, atol=1e-14).y[:, -1] \
        if L < T else s0
    m = np.array([[-g.l1 / g.eps, 1.0], [-g.l2 / g.eps ** 2, -g.b / g.eps0]])
    n = np.array([g.l1 / g.eps, g.l2 / g.eps ** 2 - g.a / g.eps0 ** 2])
    aug = np.zeros((3, 3))
    aug[:2, :2], aug[:2, 2] = m * T, n * T
    e = expm(aug)
    z = e[:2, :2] @ [z1, z2] + e[:2, 2] * y
    out = [s1[0], s1[1], z[0], z[1], nu]
    if averaging:
        out.append(s1[2] / T)
    return np.array(out)


@pytest.mark.parametrize("T,L", [(0.5, 0.0), (1.0, 0.3), (2.0, 2.0), (1.5, 0.75)])
@pytest.mark.parametrize("drag_rate", ["observer", "measured"])
@pytest.mark.parametrize("averaging,compensated", [(False, False), (True, False), (True, True)])
def test_loop_matrix_is_one_period_of_the_sampled_loop(T, L, drag_rate, averaging, compensated):
    rng = np.random.default_rng(7)
    f = sampled_loop_matrix(G, T, L, drag_rate=drag_rate, averaging=averaging,
                            compensated=compensated)
    for _ in range(3):
        xi = rng.normal(size=6 if averaging else 5)
        ref = simulate_one_period(xi, T, L, G, drag_rate, averaging, compensated)
        np.testing.assert_allclose(f @ xi, ref, rtol=1e-9, atol=1e-11)


def test_without_latency_the_state_feedback_loop_has_the_continuous_poles():
    """measured drag rate, L = 0, T -> 0: the law's closed loop x1'' = -(a/eps0^2) x1 -
    (b/eps0) x1' gives eigenvalues exp(lambda T) with lambda the roots of
    s^2 + (b/eps0) s + a/eps0^2 (to O(T^2) relative)."""
    T = 1e-3
    ev = np.linalg.eigvals(sampled_loop_matrix(G, T, 0.0, drag_rate="measured"))
    lam = np.roots([1.0, G.b / G.eps0, G.a / G.eps0 ** 2])
    radius = max(abs(np.exp(lam * T)))
    law = sorted(ev, key=lambda e: abs(abs(e) - radius))[0]
    assert abs(law) == pytest.approx(radius, rel=1e-6)


def test_latency_limit_is_where_the_spectral_radius_crosses_one():
    for T in (1.5, 2.0):
        lmax = latency_limit(G, T)
        assert 0.0 < lmax < T
        assert spectral_radius(G, T, lmax * (1 - 1e-6)) < 1.0 < spectral_radius(G, T, lmax * (1 + 1e-6))
    assert latency_limit(G, 0.5) == 0.5  # a whole period is tolerated
    assert math.isnan(latency_limit(G, 3.0))  # unstable even without latency
    # an averaging accelerometer adds about T/2 of lag: less latency is tolerated
    assert latency_limit(G, 1.5, averaging=True) < latency_limit(G, 1.5) - 0.5


def test_latency_outside_the_period_is_refused():
    with pytest.raises(ValueError, match="latency"):
        sampled_loop_matrix(G, 1.0, 1.5)


def test_window_mean_brought_forward_recovers_the_present_value():
    """For a cubic D(s) = c0 + c1 s + c2 s^2 + c3 s^3 the mean over [-P, 0] is exactly
    c0 - c1 P/2 + c2 P^2/3 - c3 P^3/4, so the correction leaves exactly -c3 P^3 / 4;
    L scales with D."""
    from entry_cosim.controller import window_mean_to_now

    c0, c1, c2, c3 = 40.0, 3.0, -0.4, 0.02
    for P in (0.2, 1.0, 2.0):
        mean = (c0 * P - c1 * P**2 / 2 + c2 * P**3 / 3 - c3 * P**4 / 4) / P
        drag, lift = window_mean_to_now(mean, 0.18 * mean, c1, 2 * c2, P)
        assert drag - c0 == pytest.approx(-c3 * P**3 / 4, rel=1e-9, abs=1e-13)
        assert lift == pytest.approx(0.18 * drag, rel=1e-15)
