"""Stability of the sampled guidance loop with a flight computer's timing: a command
latency L and, optionally, an integrating (averaging) accelerometer.

Model: the linearized drag-error dynamics under the law. At each sample t_j the law
cancels f, g0 and D*'' and commands the virtual control
    nu_j = -(a / eps0^2) y_j - (b / eps0) z_j,
with y_j the drag error the computer measured (x1(t_j), or its mean over the last period
for an averaging accelerometer) and z_j the drag-rate error it uses (the observer's xh2(j),
or the true x2(t_j) for the state-feedback case). Between samples the error is a double
integrator x1'' = nu held: nu_(j-1) over [t_j, t_j + L), nu_j over [t_j + L, t_(j+1)).
Over a time tau with nu held from (x1, x2):
    x1 <- x1 + x2 tau + nu tau^2 / 2,   x2 <- x2 + nu tau,
    int x1 dt = x1 tau + x2 tau^2 / 2 + nu tau^3 / 6.
The observer is the computer's own discretization: xh(j+1) = Phi xh(j) + Gamma y_j
(controller.observer.discretize).

The sampled closed loop is xi(j+1) = F xi(j) with
    xi = (x1, x2, xh1, xh2, nu_(j-1) [, y_j for an averaging accelerometer]),
and it is stable when the spectral radius of F is below 1. The model leaves out the slow
drift of f, g0 and D*'' over a period (they act as forcing, not on stability) and the
bank's saturation (which bounds what an unstable loop can do in flight).
"""

from __future__ import annotations

import math

import numpy as np

from .guidance import GuidanceGains
from .observer import discretize, observer_matrices


def _hold(tau: float):
    """(A, B, C, E) of the double integrator held for tau: x+ = A x + B nu,
    int x1 = C x + E nu."""
    a = np.array([[1.0, tau], [0.0, 1.0]])
    b = np.array([0.5 * tau * tau, tau])
    c = np.array([tau, 0.5 * tau * tau])
    return a, b, c, tau ** 3 / 6.0


def sampled_loop_matrix(gains: GuidanceGains, period: float, latency: float = 0.0,
                        method: str = "exact", drag_rate: str = "observer",
                        averaging: bool = False, compensated: bool = False) -> np.ndarray:
    """F of the sampled loop (see the module docstring); period T and latency L in s,
    0 <= L <= T. averaging: the drag is measured as its mean over the last period;
    compensated: the guidance brings that mean forward by half a period with its own rate
    estimate (drag_average_period = T), so it uses y_j + (T/2) xh2_j."""
    if not (period > 0.0 and 0.0 <= latency <= period * (1.0 + 1e-12)):
        raise ValueError(f"latency = {latency} s: must lie in [0, T = {period} s]")
    latency = min(latency, period)
    g = gains
    m, n = observer_matrices(g.a, g.b, g.eps0, g.l1, g.l2, g.eps)
    phi, gam = discretize(m, n, period, method)
    size = 6 if averaging else 5
    iy = 5 if averaging else 0  # where y_j sits in xi
    used = np.zeros(size)  # the drag error the computer uses at t_j
    used[iy] = 1.0
    if averaging and compensated:
        used[3] += period / 2.0
    k = -g.a / g.eps0 ** 2 * used  # nu_j = k . xi_j
    if drag_rate == "observer":
        k[3] += -g.b / g.eps0
    elif drag_rate == "measured":
        k[1] += -g.b / g.eps0
    else:
        raise ValueError(f"drag_rate = {drag_rate!r}: must be 'observer' or 'measured'")
    a1, b1, c1, e1 = _hold(latency)
    a2, b2, c2, e2 = _hold(period - latency)
    # x at t_j + L = a1 x_j + b1 nu_(j-1);  x_(j+1) = a2 x(t_j + L) + b2 nu_j
    mid = np.zeros((2, size))
    mid[:, :2] = a1
    mid[:, 4] = b1
    f = np.zeros((size, size))
    f[:2] = a2 @ mid + np.outer(b2, k)
    f[2:4, 2:4] = phi
    f[2:4] += np.outer(gam, used)
    f[4] = k
    if averaging:  # y_(j+1) = mean of x1 over [t_j, t_(j+1)]
        row = np.zeros(size)
        row[:2] += c1
        row[4] += e1
        row += c2 @ mid + e2 * k
        f[5] = row / period
    return f


def spectral_radius(gains: GuidanceGains, period: float, latency: float = 0.0, **kw) -> float:
    return float(np.max(np.abs(np.linalg.eigvals(sampled_loop_matrix(gains, period, latency,
                                                                      **kw)))))


def latency_limit(gains: GuidanceGains, period: float, **kw) -> float:
    """Largest latency L in [0, T] for which the sampled loop is stable (keyword arguments
    as sampled_loop_matrix): T when every
    latency up to a full period is, nan when even L = 0 is not (bisection; the spectral
    radius grows with L over [0, T] for these loops)."""
    if spectral_radius(gains, period, 0.0, **kw) >= 1.0:
        return math.nan
    if spectral_radius(gains, period, period, **kw) < 1.0:
        return period
    lo, hi = 0.0, period
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if spectral_radius(gains, period, mid, **kw) < 1.0 else (lo, mid)
    return lo


__all__ = ["latency_limit", "sampled_loop_matrix", "spectral_radius"]


# ---- the loop with the bank actuator ---------------------------------------------------
#
# The actuator is taken in linearised at the amplitude the command takes per sample: the law's
# command moves by about A = Omega T per period (Omega [rad/s]: the bank rate the law asks
# for, measured in flight), and the actuator (plant/actuator.py) follows each such step
# from rest in the time-optimal triangle (or trapezoid) profile, whose mean delay is
#   L(A) = sqrt(A / a_max)                    (A <= w_max^2 / a_max),
#          (A / w_max + w_max / a_max) / 2    (above the knee), A / (2 w_max) rate only.
# The delay can exceed the period (the actuator still turning to the last command when the
# next comes): the applied virtual control over [t_j, t_(j+1)) is nu_(j-K-1) for the first r
# seconds and nu_(j-K) after, L = K T + r. The actuator-aware law (controller/bank_model.py)
# acts on the error predicted over tau, solved for the command consistent with its own slew:
#   nu_j (1 - B w) = -(a/eps0^2)(y + z tau) - (b/eps0) z + B (1 - w) nu_flown,
#   B = -(a/eps0^2) tau^2/2 - (b/eps0) tau,
# linearised: the mean acceleration over the horizon is w nu_j + (1 - w) nu_flown, the
# command taking effect after the actuator's delay (w = 1 - L/tau in [0, 1]) and nu_flown
# the one the actuator applies at t_j.


def actuator_latency(step: float, rate_limit: float, acceleration_limit: float) -> float:
    """The mean delay [s] of the actuator's response from rest to a command step [rad]."""
    a, w = acceleration_limit, rate_limit
    if a <= 0.0:
        return step / (2.0 * w) if w > 0.0 else 0.0
    if w <= 0.0 or step <= w * w / a:
        return math.sqrt(step / a)
    return 0.5 * (step / w + w / a)


def delayed_loop_matrix(gains: GuidanceGains, period: float, latency: float,
                        horizon: float = 0.0) -> np.ndarray:
    """F of the sampled loop (observer, exact discretization) with a command delay of any
    length (latency may exceed the period) and, with horizon tau > 0, the actuator-aware law
    (see above). xi = (x1, x2, xh1, xh2, nu_(j-1), ..., nu_(j-K-1))."""
    g = gains
    m, n = observer_matrices(g.a, g.b, g.eps0, g.l1, g.l2, g.eps)
    phi, gam = discretize(m, n, period, "exact")
    k_lag = int(latency // period)
    r = latency - k_lag * period
    hist = k_lag + 1  # nu_(j-1) ... nu_(j-K-1)
    size = 4 + hist
    ka, kb = -g.a / g.eps0 ** 2, -g.b / g.eps0
    law = np.zeros(size)  # nu_j = law . xi
    law[0] = ka
    law[3] = kb
    if horizon > 0.0:
        w = min(1.0, max(0.0, 1.0 - latency / horizon))
        big_b = ka * horizon * horizon / 2.0 + kb * horizon
        law[3] += ka * horizon
        flown = 4 + k_lag if r > 0.0 else (4 + k_lag - 1 if k_lag >= 1 else None)
        if flown is not None:
            law[flown] += big_b * (1.0 - w)
        law /= 1.0 - big_b * w
    a1, b1, _c1, _e1 = _hold(r)
    a2, b2, _c2, _e2 = _hold(period - r)
    f = np.zeros((size, size))
    # nu applied over [t_j, t_j + r): nu_(j-K-1) (index 4 + K); after: nu_(j-K) (the new
    # command when K = 0, else index 4 + K - 1)
    first = np.zeros(size)
    first[4 + k_lag] = 1.0
    second = law.copy() if k_lag == 0 else np.eye(size)[4 + k_lag - 1]
    mid = np.zeros((2, size))
    mid[:, :2] = a1
    mid += np.outer(b1, first)
    f[:2] = a2 @ mid + np.outer(b2, second)
    f[2:4, 2:4] = phi
    f[2:4, 0] += gam
    f[4] = law
    for i in range(1, hist):
        f[4 + i, 4 + i - 1] = 1.0
    return f


def actuator_period_limit(gains: GuidanceGains, rate_limit: float, acceleration_limit: float,
                          slew_rate: float, horizon: float = 0.0, t_max: float = 4.0,
                          grid: float = 0.01) -> float:
    """T* [s]: the shortest period at which the loop with the actuator linearised at the step
    slew_rate T [rad] (delayed_loop_matrix) has a spectral radius >= 1; inf if none up to
    t_max. Both limits 0: the instantaneous bank (latency 0)."""
    def rho(t):
        lat = actuator_latency(slew_rate * t, rate_limit, acceleration_limit)
        return float(np.max(np.abs(np.linalg.eigvals(
            delayed_loop_matrix(gains, t, lat, horizon)))))
    ts = np.arange(grid, t_max + grid / 2, grid)
    prev = ts[0]
    for t in ts:
        if rho(t) >= 1.0:
            lo, hi = prev, t
            for _ in range(30):
                mid = 0.5 * (lo + hi)
                lo, hi = (mid, hi) if rho(mid) < 1.0 else (lo, mid)
            return hi
        prev = t
    return math.inf
