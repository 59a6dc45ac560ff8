"""Drag dynamics and the ISS drag-tracking guidance law (the paper's Section 3.1).

Nominal model of the guidance (no uncertainty: delta = 0, C = C_D0'/C_D0 = 0), with
s = sin(gamma), c = cos(gamma), g = mu / r^2:

  D'  = D A,   A = -v s / h_s - 2 D / v - 2 g s / v                       (Eq. 9)
  D'' = f + g0 u,   u = cos(sigma)                                          (Eq. 10)

Differentiating A along v' = -D - g s, g' = -2 g v s / r and
gamma' = (L / v) u + (v / r - g / v) c gives

  A' = -(v' s + v c gamma') / h_s - 2 (D' v - D v') / v^2 - 2 (g' s + g c gamma') / v
       + 2 g s v' / v^2

whose u-part is -(v / h_s + 2 g / v) c (L / v) u. Hence

  g0 = -(v / h_s + 2 g / v) L D c / v                                       (paper's g0)
  f  = D A^2 + D A'|_{u=0}.

Expanded, f is the paper's printed expression after Eq. 10 with one sign corrected: the
term v^2 cos^2(gamma) / (r h_s) inside D(...) enters with a minus sign, not a plus (a
symbolic expansion gives the difference 2 v^2 cos^2(gamma) / (r h_s); the printed sign is
8-31 % off the finite-difference D'' along a flight, the corrected one agrees to 1e-16).

The guidance law (Eq. 14), with x1 = D - D*, x2 = D' - D*':

  u = g0^-1 (-f + D*'' - (a / eps0^2) x1 - (b / eps0) x2),  saturated to [-1, 1],
  sigma = arccos(u) in [0, pi] (bank magnitude; the sign is taken positive as in the paper).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple


@dataclass(frozen=True)
class GuidanceModel:
    """The guidance's own planet model: scale height h_s [m] and mu [m^3/s^2]."""

    scale_height: float = 9354.5
    mu: float = 4.2828e13


def drag_rate_model(drag: float, v: float, gamma: float, r: float, m: GuidanceModel) -> float:
    """D' [m/s^3] from the nominal drag dynamics (Eq. 9)."""
    g = m.mu / (r * r)
    s = math.sin(gamma)
    return drag * (-v * s / m.scale_height - 2.0 * drag / v - 2.0 * g * s / v)


def drag_dynamics(
    drag: float, lift: float, v: float, gamma: float, r: float, m: GuidanceModel
) -> tuple[float, float]:
    """(f, g0) of D'' = f + g0 u (Eq. 10) for the nominal model; f [m/s^4], g0 [m/s^4]."""
    hs = m.scale_height
    g = m.mu / (r * r)
    s, c = math.sin(gamma), math.cos(gamma)
    a_ = -v * s / hs - 2.0 * drag / v - 2.0 * g * s / v
    drag_dot = drag * a_
    v_dot = -drag - g * s
    g_dot = -2.0 * g * v * s / r
    gamma_dot0 = (v / r - g / v) * c
    a_dot0 = (
        -(v_dot * s + v * c * gamma_dot0) / hs
        - 2.0 * (drag_dot * v - drag * v_dot) / (v * v)
        - 2.0 * (g_dot * s + g * c * gamma_dot0) / v
        + 2.0 * g * s * v_dot / (v * v)
    )
    f = drag * a_ * a_ + drag * a_dot0
    g0 = -(v / hs + 2.0 * g / v) * lift * drag * c / v
    return f, g0


@dataclass(frozen=True)
class GuidanceGains:
    """Gains of the guidance law and the high-gain observer (the paper's nominal values).

    eps0 [s], a [-], b [-]: the closed loop x1'' = -(a / eps0^2) x1 - (b / eps0) x1'.
    l1 [-], l2 [-], eps [s]: the observer (Eq. 16); its poles are the roots of
    s^2 + (l1 / eps) s + l2 / eps^2. What each accepts: controller/parameters.py.
    """

    eps0: float = 5.0
    a: float = 1.982
    b: float = 3.0
    l1: float = 2.0
    l2: float = 1.0
    eps: float = 0.481


class Command(NamedTuple):
    """One evaluation of the guidance law."""

    u_raw: float  # unsaturated cos(sigma) [-]
    u: float  # saturated to [-1, 1]
    bank_angle: float  # arccos(u) [rad]
    saturated: bool


def guidance_law(
    f: float, g0: float, drag_ddot_ref: float, x1: float, x2: float, gains: GuidanceGains
) -> Command:
    """The paper's Eq. 14 (Eq. 15 when x2 is the observer's estimate)."""
    e0 = gains.eps0
    nu = -f + drag_ddot_ref - gains.a / (e0 * e0) * x1 - gains.b / e0 * x2
    return command_from_nu(nu, g0)


def command_from_nu(nu: float, g0: float) -> Command:
    """The command for the drag acceleration nu = g0 u [m/s^4] (guidance_law's end)."""
    if g0 != 0.0:
        u_raw = nu / g0
    else:  # no lift or no drag: no authority; g0 -> 0- so u -> -sign(nu) * inf
        u_raw = -math.copysign(math.inf, nu) if nu != 0.0 else 0.0
    if u_raw != u_raw:  # NaN in, NaN out (min/max would turn it into a full bank)
        return Command(u_raw, u_raw, u_raw, False)
    u = 1.0 if u_raw > 1.0 else -1.0 if u_raw < -1.0 else u_raw
    return Command(u_raw, u, math.acos(u), u != u_raw)


def window_mean_to_now(drag_mean: float, lift_mean: float, drag_rate: float, drag_ddot: float,
                       window: float) -> tuple[float, float]:
    """(D, L) at t from their means over [t - P, t] (an integrating accelerometer).

    The mean of a smooth D over the window is D - D' P/2 + D'' P^2/6 + O(P^3), so
    D(t) = mean + D' P/2 - D'' P^2/6 to that order, with the guidance's own estimates of
    D' and D''. L / D is the same at every instant (C_L / C_D constant), so L is scaled
    with D."""
    drag = drag_mean + drag_rate * window / 2.0 - drag_ddot * window * window / 6.0
    lift = lift_mean * (drag / drag_mean) if drag_mean != 0.0 else lift_mean
    return drag, lift
