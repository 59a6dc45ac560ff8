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

Two further models below: the actuator as a delay linearised at the command's step per
sample (delayed_loop_matrix, actuator_period_limit), and the drag-tracking RMS of the loop
with the nonlinear servo and saturation along a flown trajectory (reduced_loop_rms), which
predicts the flights' sample-rate limit criterion directly.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .bank_model import LEAD, QUADRATURE, SIMPSON_PANEL
from .guidance import GuidanceGains, GuidanceModel
from .lateral import LateralSettings
from .modes import K_MAX, K_MIN, RangeUpdateSettings
from .observer import discretize, disturbance_gain, observer_matrices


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


__all__ = ["LoopForcing", "actuator_latency", "actuator_period_limit", "delayed_loop_matrix",
           "drag_dynamics_arrays", "forcing_from_trace", "latency_limit", "reduced_loop_rms",
           "sampled_loop_matrix", "spectral_radius"]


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


# ---- the loop with the nonlinear servo, linearised along a flown trajectory -------------
#
# The linear models above predict where the sampled loop loses stability. With the actuator
# the flights degrade well before that: the drag-tracking RMS grows smoothly with T from the
# shortest period on, and what the flights' criterion reads (the RMS reaching 1.2 x its
# T = 0.1 s value) is then the loop's response to what disturbs it (the capture of the
# reference at the drag pulse, the reversals' slews, the saturated phases, the range
# update's steps), not its stability alone. reduced_loop_rms predicts that RMS with the
# vehicle's motion linearised along one flown trajectory per draw (LoopForcing: the flight
# at the plant step h = 0.1 s, the criterion's own T = 0.1 s reference), the loop itself
# nonlinear:
#
#   plant:    delta = (dr, dv, dgamma, dlon, dlat, dchi),
#             delta' = A(t) delta + B(t) (cbar - cbar_flown, sbar - sbar_flown): the point
#             mass (benchmarks/lateral_study.derivs: D and L proportional to
#             exp(-(r - R)/h_s) v^2, the bank's cos in gamma', its sin in chi') linearised at
#             the flown state, cbar and sbar the mean cos and sin of the bank over a plant
#             step (Simpson), integrated by Heun's method at h;
#   guidance: at each sample, evaluated at the perturbed state: the law (Eq. 15) with the
#             drag error against the energy reference k D*(E) (D* to second order in dE),
#             f and g0 (controller/guidance.drag_dynamics), D*' and D*'' with the
#             observer's rate estimate, the saturation |cos sigma| <= cos(bank margin); the
#             observer discretized for T (fed g0 (cos sigma_flown - u) for today's guidance
#             with an actuator, the saturation deficit g0 u - nu for the aware one); the
#             aware law's prediction over its horizon, its implicit step and a reversal's
#             way round (controller/bank_model.py's, as benchmarks/actuator_study.fly writes
#             it for arrays); the lateral logic on the perturbed crossrange offset (linear
#             in dlon, dlat, dchi) with its corridor, interval and swing rules
#             (controller/lateral.LateralLogic), so the reversals move; the range update's
#             filtered k on the perturbed range to go and reference range (linear in dr,
#             dv, dlon), frozen below its freeze range;
#   servo:    the rate- and acceleration-limited bank, the plant's time-optimal profile
#             re-planned at each plant step to the held command, the shorter way (or an
#             instantaneous bank).
#
# What it assumes: the perturbation of the trajectory stays small enough to be linear (a
# drag error of a few m/s^2 against drags of tens; the density and the reference's
# range-to-go partials taken at the flown state), the draw ends when the T = 0.1 s flight
# did (the RMS counts the same samples' times), and nothing else of the flight depends on
# T. At the plant step it flies the recorded flight again exactly (delta stays 0); at
# longer periods it is the T = 0.1 s flight plus this linear model, and never flies the
# plant (or an FMU) at T. Twelve states a draw besides the recorded trajectory (delta,
# the observer's two, the bank and its rate, the guidance's model of them for the aware
# law), vectorised over the draws.

class LoopForcing(NamedTuple):
    """A flown trajectory at every plant step k (arrays (K, n): K steps, n draws) and what
    reduced_loop_rms holds along it (forcing_from_trace builds it)."""

    h: float  # the plant step [s]
    r: np.ndarray  # radius [m]
    v: np.ndarray  # speed [m/s]
    gamma: np.ndarray  # flight-path angle [rad]
    drag: np.ndarray  # [m/s^2]
    lift: np.ndarray  # [m/s^2]
    energy: np.ndarray  # v^2/2 - mu/r [J/kg] (the guidance's mu)
    ref: np.ndarray  # (3, K, n): the reference D*(E) and its first two E-derivatives
    k: np.ndarray  # the range update's factor k (D_ref = k D*(E))
    togo: np.ndarray  # the range to go [m]
    ref_togo: np.ndarray  # the reference's range to go at (E, r) [m]
    ref_togo_e: np.ndarray  # its partial in E [m/(J/kg)]
    ref_togo_r: np.ndarray  # its partial in r [-]
    lon: np.ndarray  # longitude [rad]
    lat: np.ndarray  # latitude [rad]
    chi: np.ndarray  # heading [rad]
    offset: np.ndarray  # the crossrange offset from the target plane [m] (lateral logic's)
    offset_lon: np.ndarray  # its partials in lon, lat, chi [m/rad]
    offset_lat: np.ndarray
    offset_chi: np.ndarray
    cbar: np.ndarray  # the flown bank's mean cos over the step [-]
    sbar: np.ndarray  # and its mean sin [-]
    sign: np.ndarray  # the lateral logic's bank sign (+1, -1): its start, all of it if lateral is None
    active: np.ndarray  # the draw still flying (bool)
    ok: np.ndarray  # (n,) the draw reached the trigger (the RMS is over these)
    bank_limit: float  # cos of the bank margin: |u| <= bank_limit
    scale_height: float  # the plant's h_s [m]
    mu: float  # the plant's mu [m^3/s^2]
    radius: float  # the planet's radius [m] (downrange = radius * longitude)
    range_update: RangeUpdateSettings
    lateral: LateralSettings | None  # the lateral logic (None: the sign as flown)
    model: GuidanceModel  # the guidance's planet model


def forcing_from_trace(trace: dict, ok: np.ndarray, h: float, bank_limit: float,
                       scale_height: float, mu: float, radius: float,
                       range_update: RangeUpdateSettings = RangeUpdateSettings(),
                       lateral: LateralSettings | None = None,
                       model: GuidanceModel = GuidanceModel()) -> LoopForcing:
    """LoopForcing from a flight's per-step record (benchmarks/actuator_study.fly(trace=True):
    the fields of LoopForcing by name, d, d_e, d_ee for ref)."""
    a = {key: np.asarray(val, float) for key, val in trace.items()}
    return LoopForcing(h, a["r"], a["v"], a["gamma"], a["drag"], a["lift"], a["energy"],
                       np.array([a["d"], a["d_e"], a["d_ee"]]), a["k"], a["togo"],
                       a["ref_togo"], a["ref_togo_e"], a["ref_togo_r"], a["lon"], a["lat"],
                       a["chi"], a["offset"], a["offset_lon"], a["offset_lat"],
                       a["offset_chi"], a["cbar"], a["sbar"], a["sign"],
                       a["active"].astype(bool), np.asarray(ok, bool), bank_limit,
                       scale_height, mu, radius, range_update, lateral, model)


def drag_dynamics_arrays(drag, lift, v, gamma, r, m: GuidanceModel):
    """controller/guidance.drag_dynamics for arrays: (f, g0)."""
    hs = m.scale_height
    g = m.mu / (r * r)
    s, c = np.sin(gamma), np.cos(gamma)
    a_ = -v * s / hs - 2.0 * drag / v - 2.0 * g * s / v
    drag_dot = drag * a_
    v_dot = -drag - g * s
    g_dot = -2.0 * g * v * s / r
    gamma_dot0 = (v / r - g / v) * c
    a_dot0 = (-(v_dot * s + v * c * gamma_dot0) / hs
              - 2.0 * (drag_dot * v - drag * v_dot) / (v * v)
              - 2.0 * (g_dot * s + g * c * gamma_dot0) / v
              + 2.0 * g * s * v_dot / (v * v))
    return drag * a_ * a_ + drag * a_dot0, -(v / hs + 2.0 * g / v) * lift * drag * c / v
_TWO_PI = 2.0 * math.pi


def wrap_angle(x):
    return np.mod(x + math.pi, _TWO_PI) - math.pi


def slew_profile(e, w0, wm, am):
    """controller/bank_model.slew for arrays (wm, am > 0): the time-optimal motion by e [rad]
    (not wrapped) from rate w0 to rest, as (t1, t2, t3, s, wp, w0, e)."""
    w0 = np.clip(w0, -wm, wm)
    margin = e - w0 * np.abs(w0) / (2 * am)
    on = np.abs(margin) <= 1e-12
    s = np.where(margin > 0, 1.0, -1.0)
    big_e, big_w0 = s * e, s * w0
    wp = np.minimum(wm, np.sqrt(np.maximum(0.0, (2 * am * big_e + big_w0 ** 2) / 2)))
    t1 = np.maximum(0.0, (wp - big_w0) / am)
    t2 = np.where(wp > 0, np.maximum(0.0, (big_e - (2 * wp ** 2 - big_w0 ** 2) / (2 * am))
                                     / np.where(wp > 0, wp, 1.0)), 0.0)
    s = np.where(on, np.where(w0 >= 0, 1.0, -1.0), s)
    wp = np.where(on, np.abs(w0), wp)
    t1 = np.where(on, 0.0, t1)
    t2 = np.where(on, 0.0, t2)
    return t1, t2, wp / am, s, wp, w0, e


def slew_state(prof, sig0, tau, am):
    """(bank [rad], rate [rad/s]) at tau of a slew_profile from sig0 (not wrapped)."""
    t1, t2, t3, s, wp, w0, e = prof
    a = s * am
    x1 = np.minimum(tau, t1)
    sig = sig0 + w0 * x1 + 0.5 * a * x1 * x1
    w = w0 + a * x1
    x2 = np.clip(tau - t1, 0.0, t2)
    sig = sig + s * wp * x2
    x3 = np.clip(tau - t1 - t2, 0.0, t3)
    sig = sig + s * wp * x3 - 0.5 * a * x3 * x3
    w = np.where(tau > t1, s * wp - a * x3, w)
    done = tau >= t1 + t2 + t3
    return np.where(done, sig0 + e, sig), np.where(done, 0.0, w)


def slew_mean_cos(prof, sig0, interval, am):
    """Mean cos of the bank over [0, interval] of a slew_profile (BankModel.mean_cos)."""
    m = max(1, math.ceil(interval / SIMPSON_PANEL))
    h = interval / (2 * m)
    acc = 0.0
    for j in range(2 * m + 1):
        wt = 1 if j in (0, 2 * m) else (4 if j % 2 else 2)
        acc = acc + wt * np.cos(slew_state(prof, sig0, j * h, am)[0])
    return acc * h / 3 / interval


def slew_lift_cost(prof, sig0, u, am):
    """BankModel.lift_cost for arrays."""
    d = prof[0] + prof[1] + prof[2]
    c = 0.0
    for i in range(QUADRATURE):
        c = c + (np.cos(slew_state(prof, sig0, d * (i + 0.5) / QUADRATURE, am)[0]) - u) ** 2
    return c * d / QUADRATURE


def _rest_to_rest(delta: float, rate_limit: float, acceleration_limit: float) -> float:
    """controller/bank_model.reversal_time."""
    d, wm, am = abs(delta), rate_limit, acceleration_limit
    if d <= wm * wm / am:
        return 2.0 * math.sqrt(d / am)
    return d / wm + wm / am


def _swing_time(sm, wm, target, rate_limit, acceleration_limit):
    """The model's slew time from (sm, wm) to target, the faster way round
    (benchmarks/actuator_study.swing_ok)."""
    e1 = wrap_angle(target - sm)
    e2 = e1 - np.where(e1 >= 0, _TWO_PI, -_TWO_PI)
    p1 = slew_profile(e1, wm, rate_limit, acceleration_limit)
    p2 = slew_profile(e2, wm, rate_limit, acceleration_limit)
    return np.minimum(p1[0] + p1[1] + p1[2], p2[0] + p2[1] + p2[2])


def _plant_jacobian(fo: LoopForcing, k: int):
    """(A, B) of delta' = A delta + B (dc, ds) at step k: delta = (dr, dv, dgamma, dlon,
    dlat, dchi), dc and ds the changes of the bank's mean cos and sin over the step; the
    point mass (benchmarks/lateral_study.derivs) linearised at the flown state."""
    r, v, gm = fo.r[k], fo.v[k], fo.gamma[k]
    th, chi = fo.lat[k], fo.chi[k]
    drag, lift, c, sb = fo.drag[k], fo.lift[k], fo.cbar[k], fo.sbar[k]
    hs = fo.scale_height
    g = fo.mu / (r * r)
    g_r = -2.0 * g / r
    sg, cg = np.sin(gm), np.cos(gm)
    sc, cc = np.sin(chi), np.cos(chi)
    ct, tt = np.cos(th), np.tan(th)
    d_r, d_v = -drag / hs, 2.0 * drag / v
    l_r, l_v = -lift / hs, 2.0 * lift / v
    w = v * cg / r  # v cos(gamma) / r
    w_r, w_v, w_g = -w / r, cg / r, -v * sg / r
    z = np.zeros_like(r)
    # chi' = lift sin(sigma) / (v cos g) + w sin(chi) tan(th)
    p = lift / (v * cg)
    p_r, p_v, p_g = l_r / (v * cg), l_v / (v * cg) - lift / (v * v * cg), lift * sg / (v * cg * cg)
    a = np.array([
        [z, sg, v * cg, z, z, z],
        [-d_r - g_r * sg, -d_v, -g * cg, z, z, z],
        [c * l_r / v - (g_r / v + v / (r * r)) * cg,
         c * (l_v / v - lift / (v * v)) + (g / (v * v) + 1.0 / r) * cg,
         (g / v - v / r) * sg, z, z, z],
        [w_r * sc / ct, w_v * sc / ct, w_g * sc / ct, z, w * sc * tt / ct, w * cc / ct],
        [w_r * cc, w_v * cc, w_g * cc, z, z, -w * sc],
        [sb * p_r + w_r * sc * tt, sb * p_v + w_v * sc * tt, sb * p_g + w_g * sc * tt, z,
         w * sc / (ct * ct), w * cc * tt]])
    b = np.array([[z, z], [z, z], [lift / v, z], [z, z], [z, z], [z, p]])
    return a, b


def _law_inputs(fo: LoopForcing, k: int, delta, xh2, kk):
    """(x1, f, g0, D*'') the guidance computes at step k with the state perturbed by
    delta, its drag-rate error estimate xh2 and the range update's kk
    (benchmarks/actuator_study.fly's formulas)."""
    m = fo.model
    dr, dv, dg = delta[0], delta[1], delta[2]
    r, v, gm = fo.r[k] + dr, fo.v[k] + dv, fo.gamma[k] + dg
    scale = 1.0 - dr / fo.scale_height + 2.0 * dv / fo.v[k]
    drag, lift = fo.drag[k] * scale, fo.lift[k] * scale
    de = fo.v[k] * dv + m.mu / (fo.r[k] ** 2) * dr
    d0, d1, d2 = fo.ref[0][k], fo.ref[1][k], fo.ref[2][k]
    d_e = d1 + d2 * de
    x1 = drag - kk * (d0 + d1 * de + 0.5 * d2 * de * de)
    g = m.mu / (r * r)
    e_dot = -drag * v
    rate_used = kk * d_e * e_dot + xh2
    e_ddot = -(rate_used * v - drag * (drag + g * np.sin(gm)))
    ddd = kk * (d2 * e_dot * e_dot + d_e * e_ddot)
    f, g0 = drag_dynamics_arrays(drag, lift, v, gm, r, m)
    return x1, f, g0, ddd


def reduced_loop_rms(forcing: LoopForcing, gains: GuidanceGains, period: float,
                     rate_limit: float = 0.0, acceleration_limit: float = 0.0,
                     aware: bool = False, observer_feed: bool = True,
                     samples: list | None = None) -> float:
    """The drag-tracking RMS [m/s^2] (over the samples of the draws that reach the trigger,
    as the flights count it) of the loop along `forcing` at the guidance period T (a whole
    number of plant steps; the model: the comment above). rate_limit [rad/s],
    acceleration_limit [rad/s^2]: the servo (both 0: an instantaneous bank); aware: the
    guidance knows them (horizon rate/acceleration); observer_feed (today's guidance with an
    actuator): the observer is told g0 (cos sigma_flown - u) at each sample. samples: a list
    to which (step, drag error, command) of every sample is appended."""
    fo = forcing
    h = fo.h
    n_per = round(period / h)
    if n_per < 1 or abs(n_per * h - period) > 1e-9:
        raise ValueError(f"period = {period} s: must be a whole number of {h} s steps")
    smooth = rate_limit > 0.0 and acceleration_limit > 0.0
    if not smooth and (rate_limit > 0.0 or acceleration_limit > 0.0):
        raise ValueError("the servo needs both limits (or neither: an instantaneous bank)")
    if aware and not smooth:
        raise ValueError("the aware law needs both limits")
    g = gains
    ka, kb = -g.a / g.eps0 ** 2, -g.b / g.eps0
    m, nn = observer_matrices(g.a, g.b, g.eps0, g.l1, g.l2, g.eps)
    phi, gam = discretize(m, nn, period, "exact")
    gam_d = disturbance_gain(m, period, "exact")
    horizon = rate_limit / acceleration_limit if aware else 0.0
    big_b = ka * horizon * horizon / 2 + kb * horizon
    deg = math.pi / 180.0
    cmax = fo.bank_limit
    steps, n = fo.r.shape
    delta = np.zeros((6, n))
    lat_s = fo.lateral
    sign = fo.sign[0].copy()
    last_rev = np.full(n, -np.inf)
    if aware and lat_s is not None:
        t_swing = _rest_to_rest(lat_s.reversal_max_swing, rate_limit, acceleration_limit)
    xh1, xh2 = np.zeros(n), np.zeros(n)
    flown, flown_rate = np.zeros(n), np.zeros(n)
    cmd = np.zeros(n)
    sm, wm, rdir = np.zeros(n), np.zeros(n), np.zeros(n)
    sign_prev = fo.sign[0]
    sq, count = np.zeros(n), np.zeros(n)
    kk = fo.k[0].copy()
    frozen = np.zeros(n, bool)
    alpha = 1.0 - math.exp(-period / fo.range_update.time_constant)
    for k in range(steps):
        if k % n_per == 0:
            x1, f, g0, ddd = _law_inputs(fo, k, delta, xh2, kk)
            act = fo.active[k]
            sq += np.where(act, x1 * x1, 0.0)
            count += act
            if aware and k > 0:
                prof_p = slew_profile(wrap_angle(cmd - sm), wm, rate_limit, acceleration_limit)
                c_p = slew_mean_cos(prof_p, sm, horizon, acceleration_limit)
                acc_p = f + g0 * c_p - ddd
                toward = (np.where(np.abs(cmd) < math.pi / 2, 1.0, -1.0)
                          * np.where(cmd >= 0, 1.0, -1.0) * deg)
                c_d = slew_mean_cos(slew_profile(wrap_angle(cmd + toward - sm), wm, rate_limit,
                                         acceleration_limit), sm, horizon, acceleration_limit)
                w_c = np.clip((c_d - c_p) / (np.cos(cmd + toward) - np.cos(cmd)), 0.0, 1.0)
                nu0 = -f + ddd + ka * (x1 + xh2 * horizon) + kb * xh2
                nu = (nu0 + big_b * (acc_p - g0 * w_c * np.cos(cmd))) / (1 - big_b * w_c)
            else:
                nu = -f + ddd + ka * x1 + kb * xh2
            u = np.clip(nu / g0, -cmax, cmax)
            mag = np.arccos(u)
            if lat_s is None:
                sign = fo.sign[k]
            else:  # controller/lateral.LateralLogic.sample at the perturbed state
                v_now = fo.v[k] + delta[1]
                offset = (fo.offset[k] + fo.offset_lon[k] * delta[3]
                          + fo.offset_lat[k] * delta[4] + fo.offset_chi[k] * delta[5])
                xc = np.clip((v_now - lat_s.corridor_velocity_low)
                             / (lat_s.corridor_velocity_high - lat_s.corridor_velocity_low), 0, 1)
                dband = lat_s.corridor_low + (lat_s.corridor_high - lat_s.corridor_low) \
                    * xc ** lat_s.corridor_exponent
                outside = np.where(sign > 0, offset > dband, offset < -dband)
                if aware:
                    swing = _swing_time(sm, wm, -sign * mag, rate_limit,
                                        acceleration_limit) <= t_swing
                else:
                    swing = 2 * np.minimum(mag, math.pi - mag) <= lat_s.reversal_max_swing
                t = k * h
                rev_now = (outside & (k > 0) & ~frozen & (v_now > lat_s.reversal_min_velocity)
                           & (t - last_rev >= lat_s.reversal_min_interval)
                           & (swing | (np.abs(offset) > lat_s.critical_corridor_factor * dband))
                           & act)
                sign = np.where(rev_now, -sign, sign)
                last_rev = np.where(rev_now, t, last_rev)
            target = sign * mag
            dist = np.zeros(n)
            if aware:
                if k == 0:  # the model and the plant's actuator at rest on the first command
                    sm, flown = target.copy(), target.copy()
                e1 = wrap_angle(target - sm)
                rev = (sign != sign_prev) & act
                if rev.any():
                    e2 = e1 - np.where(e1 >= 0, _TWO_PI, -_TWO_PI)
                    c1 = slew_lift_cost(slew_profile(e1, wm, rate_limit, acceleration_limit), sm, u,
                                    acceleration_limit)
                    c2 = slew_lift_cost(slew_profile(e2, wm, rate_limit, acceleration_limit), sm, u,
                                    acceleration_limit)
                    rdir = np.where(rev, np.where(c2 < c1, np.sign(e2), np.sign(e1)), rdir)
                rdir = np.where(sm * sign > 0, 0.0, rdir)
                e = np.where((rdir != 0) & (np.sign(e1) != rdir), e1 + rdir * _TWO_PI, e1)
                e_sent = np.clip(e, -LEAD, LEAD)
                cmd = wrap_angle(sm + e_sent)
                dist = g0 * u - nu
                s_next, wm = slew_state(slew_profile(e_sent, wm, rate_limit, acceleration_limit), sm,
                                    period, acceleration_limit)
                sm = wrap_angle(s_next)
            else:
                cmd = target
                if smooth and observer_feed:
                    dist = g0 * (np.cos(flown) - u)
            sign_prev = sign
            if samples is not None:
                samples.append((k, x1, cmd))
            togo = fo.togo[k] - fo.radius * delta[3]
            frozen = frozen | (togo < fo.range_update.freeze_range)
            ref_togo = (fo.ref_togo[k] + fo.ref_togo_e[k] * (fo.v[k] * delta[1] + fo.model.mu
                                                               / fo.r[k] ** 2 * delta[0])
                        + fo.ref_togo_r[k] * delta[0])
            kraw = np.where(togo <= 0, K_MAX, np.clip(ref_togo / np.where(togo > 0, togo, 1.0),
                                                       K_MIN, K_MAX))
            kk = np.where(frozen, kk, kk + alpha * (kraw - kk))
            xh1, xh2 = (phi[0, 0] * xh1 + phi[0, 1] * xh2 + gam[0] * x1 + gam_d[0] * dist,
                        phi[1, 0] * xh1 + phi[1, 1] * xh2 + gam[1] * x1 + gam_d[1] * dist)
        if smooth:
            prof = slew_profile(wrap_angle(cmd - flown), flown_rate, rate_limit, acceleration_limit)
            s_half = slew_state(prof, flown, 0.5 * h, acceleration_limit)[0]
            s_end, w_end = slew_state(prof, flown, h, acceleration_limit)
            cbar = (np.cos(flown) + 4 * np.cos(s_half) + np.cos(s_end)) / 6
            sbar = (np.sin(flown) + 4 * np.sin(s_half) + np.sin(s_end)) / 6
            flown, flown_rate = wrap_angle(s_end), w_end
        else:
            cbar, sbar = np.cos(cmd), np.sin(cmd)
            flown = cmd
        a, b = _plant_jacobian(fo, k)
        act = fo.active[k]
        du = (b[:, 0] * np.where(act, cbar - fo.cbar[k], 0.0)
              + b[:, 1] * np.where(act, sbar - fo.sbar[k], 0.0))
        k1 = np.einsum("ijn,jn->in", a, delta) + du
        k2 = np.einsum("ijn,jn->in", a, delta + h * k1) + du
        delta = delta + 0.5 * h * (k1 + k2)
    ok = fo.ok
    return math.sqrt(sq[ok].sum() / max(count[ok].sum(), 1))
