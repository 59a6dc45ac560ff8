"""Guidance modes beyond the paper's law: energy indexing and a range-correcting drag update.

Both keep the paper's law (guidance.guidance_law) and observer (observer.HighGainObserver)
unchanged; they change only the reference terms (D*, D*', D*'') the law is given.

1. Energy indexing
------------------
The reference is tabulated against the specific energy (J/kg = m^2/s^2)

  E = V^2 / 2 - mu / r,

which decreases strictly along any flight with drag: with V' = -D - g sin(gamma),
r' = V sin(gamma), g = mu / r^2 (lift is normal to the velocity and does no work),

  E' = V V' + (mu / r^2) r' = -D V.                                             (E1)

The tracking error keeps time as the independent variable of the closed loop, so the gains
keep their meaning (eps0 in seconds) and the observer is the paper's; only D* becomes a
function of the state through E:

  x1 = D - D*(E),  x2 = x1' = D' - D*_E E' = D' + D*_E D V,                      (E2)

  x1'' = D'' - D*_EE E'^2 - D*_E E''
       = f + g0 u - D*_EE D^2 V^2 + D*_E (D' V - D (D + g sin(gamma))),          (E3)

using E'' = -(D' V + D V') = -(D' V - D (D + g sin(gamma))); D'' = f + g0 u is Eq. 10.
E'' holds no u (neither D' nor V' depends on the bank), so (E3) is affine in u with the
same g0 as the time-indexed law. Written like the paper's error dynamics, x1'' = f + g0 u
- D*_eff'' with

  D*_eff'  = -D*_E D V                                                           (E4)
  D*_eff'' = D*_EE D^2 V^2 - D*_E (D' V - D (D + g sin(gamma)))                  (E5)

and the paper's Eq. 14 with (D*(E), D*_eff', D*_eff'') in place of (D*(t), D*'(t), D*''(t))
gives x1'' = -(a/eps0^2) x1 - (b/eps0) x2 while unsaturated. D' in (E5) is the drag rate
the law uses (the observer's estimate D*_eff' + xh2, or the measured rate).

D*(E), D*_E, D*_EE come from the reference table's columns energy, drag_energy_slope and
drag_energy_curvature (exact node values, from D*' / E' and (D*'' E' - D*' E'') / E'^3 on
the reference flight), interpolated by the quintic Hermite polynomial in E on each interval
(the same polynomial as the time-indexed table, with h = E_(i+1) - E_i < 0). Above the first
node (E > E_0) the first node's values are held, below the last (E < E_f) D* is held and its
slopes are 0.

2. Range-correcting drag update (Shuttle / Apollo style)
---------------------------------------------------------
Range to go on the reference at the current index (time or energy) R*(s) = S*_f - S*(s)
(S* the reference downrange, linear between nodes); range to go of the vehicle
R = S_target - S, S its downrange. Since dS/dE = -cos(gamma) (r0/r) / D ~ -1/D, flying
k D*(E) leaves R*/k to go. The flight ends at the velocity trigger V_f, not at the
reference's final energy E_f: a vehicle that tracks the drag flies at a height offset
dr = r - r*(E) from the reference at the same energy (dr ~ h_s ln(rho C_D / m ratio), about
constant once the drag is tracked), so it reaches V_f at E_f + g_f dr and has
g_f dr / D*_f less range to fly than R*(E) (to first order). With the energy index the
reference range to go is therefore taken to this vehicle's trigger,

  R*_trig(E, r) = R*(E) - g_f (r - r*(E)) / D*_f,
  r*(E) = mu / (V*(E)^2 / 2 - E),  g_f = mu / r_f^2,  r_f = mu / (V_f^2 / 2 - E_f)

(V*(E) the reference velocity, linear between nodes; D*_f the reference's final drag); with
the time index R*_trig = R*(t). The raw scale is

  k_raw = clip(R*_trig / R, K_MIN, K_MAX),   K_MIN = 0.5, K_MAX = 2 (R <= 0: K_MAX),

and the scale the law uses is filtered with time constant tau, exactly discretized over each
sample period T (the raw value held over the period):

  k(n+1) = k(n) + (1 - exp(-T / tau)) (k_raw(n) - k(n)),   k(0) = 1,

and frozen (held for the rest of the flight) from the first sample at which R < R_freeze.
The law is then given k D*, k D*_eff', k D*_eff'' (k is held over the sample: its rate is
not fed forward).

3. Numeric spec for a port (all SI; everything else is the paper's law)
-----------------------------------------------------------------------
At each sample t_n, inputs D, L, V, gamma, r, S (downrange), parameters mu, h_s, tau,
R_freeze, state k (1 at start), frozen (false at start), observer (xh1, xh2):
  time:   (D*, D*', D*'') = table in t;                    R* = S*_f - interp_t(S*)
  energy: E = V^2/2 - mu/r; (D*, D*_E, D*_EE) = table in E;
          R* = S*_f - interp_E(S*) - g_f (r - mu / (interp_E(V*)^2/2 - E)) / D*_f
          Ddot = D*_eff' + xh2 (observer) or the measured rate, with D*_eff' = -D*_E D V
          D*_eff'' = D*_EE D^2 V^2 - D*_E (Ddot V - D (D + (mu/r^2) sin gamma))
  scale:  q = k if range_update else 1;  D*, D*', D*'' (or eff) all times q
  law:    x1 = D - q D*; x2 = Ddot - q D*'; u = Eq. 14 with D*'' -> q D*''
  then over [t_n, t_n + T]: observer step with x1 held; if range_update and not frozen:
          R = S_target - S; frozen = R < R_freeze; if not frozen:
          k += (1 - exp(-T/tau)) (clip(R*/R, 0.5, 2) - k)   (R <= 0 -> k_raw = 2)
Check values: test_modes.py (a constructed case of the update with its closed form).
"""

from __future__ import annotations

import bisect
import math
from dataclasses import dataclass

import numpy as np

from .reference import ReferenceProfile, quintic_coefficients

INDEXINGS = ("time", "energy")
K_MIN, K_MAX = 0.5, 2.0


def specific_energy(v: float, r: float, mu: float) -> float:
    """E = V^2/2 - mu/r [m^2/s^2]."""
    return 0.5 * v * v - mu / r


def energy_derivatives(drag: float, drag_rate: float, v: float, gamma: float, r: float,
                       mu: float) -> tuple[float, float]:
    """(E', E'') along the flight [m^2/s^3, m^2/s^4] (Eqs. E1 and E3's E'')."""
    g = mu / (r * r)
    e_dot = -drag * v
    e_ddot = -(drag_rate * v - drag * (drag + g * math.sin(gamma)))
    return e_dot, e_ddot


def energy_reference_terms(d_e: tuple[float, float, float], drag: float, drag_rate: float,
                           v: float, gamma: float, r: float, mu: float):
    """(D*, D*_eff', D*_eff'') [m/s^2, m/s^3, m/s^4] of the energy-indexed law (E4, E5)
    from d_e = (D*(E), D*_E, D*_EE) and the state; drag_rate: the D' the law uses."""
    d, d_slope, d_curv = d_e
    e_dot, e_ddot = energy_derivatives(drag, drag_rate, v, gamma, r, mu)
    return d, d_slope * e_dot, d_curv * e_dot * e_dot + d_slope * e_ddot


class EnergyReference:
    """D*(E), D*_E, D*_EE and the reference range to go R*(E) from a reference table with
    the energy columns (see the module docstring)."""

    def __init__(self, profile: ReferenceProfile):
        e = profile.column("energy")
        if np.any(np.diff(e) >= 0.0):
            raise ValueError("reference table: energy must decrease strictly")
        y = np.column_stack([profile.column("drag"), profile.column("drag_energy_slope"),
                             profile.column("drag_energy_curvature")])
        h = np.diff(e)
        coef = np.column_stack(quintic_coefficients(h, y[:-1, 0], y[:-1, 1], y[:-1, 2],
                                                    y[1:, 0], y[1:, 1], y[1:, 2]))
        self._coef = [tuple(row) for row in coef.tolist()]
        self._h = h.tolist()
        self._e = e.tolist()
        self._neg_e = (-e).tolist()  # increasing, for bisect
        self.n = len(e) - 1
        self._first = tuple(float(v) for v in y[0])
        self._last = float(y[-1, 0])
        downrange = profile.column("downrange")
        self._range_to_go = (downrange[-1] - downrange).tolist()
        self._velocity = profile.column("velocity").tolist()
        v_f = self._velocity[-1]
        self._mu_over_rf = 0.5 * v_f * v_f - self._e[-1]  # mu / r_f, from E_f = V_f^2/2 - mu/r_f

    def _locate(self, energy: float) -> tuple[int, float] | None:
        i = bisect.bisect_right(self._neg_e, -energy) - 1
        if i < 0 or i > self.n:
            return None
        i = min(i, self.n - 1)
        return i, (energy - self._e[i]) / self._h[i]

    def drag(self, energy: float) -> tuple[float, float, float]:
        """(D*, D*_E, D*_EE) at energy E [m^2/s^2]."""
        if energy >= self._e[0]:
            return self._first
        if energy <= self._e[-1]:
            return self._last, 0.0, 0.0
        i, s = self._locate(energy)
        c0, c1, c2, c3, c4, c5 = self._coef[i]
        h = self._h[i]
        y = c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))))
        dy = c1 + s * (2.0 * c2 + s * (3.0 * c3 + s * (4.0 * c4 + s * 5.0 * c5)))
        ddy = 2.0 * c2 + s * (6.0 * c3 + s * (12.0 * c4 + s * 20.0 * c5))
        return y, dy / h, ddy / (h * h)

    def range_to_go(self, energy: float) -> float:
        """R*(E) [m], linear in E between nodes, held beyond the ends."""
        if energy >= self._e[0]:
            return self._range_to_go[0]
        if energy <= self._e[-1]:
            return 0.0
        i, s = self._locate(energy)
        return self._range_to_go[i] + s * (self._range_to_go[i + 1] - self._range_to_go[i])


    def reference_radius(self, energy: float, mu: float) -> float:
        """r*(E) [m]: the reference's radius at energy E, mu / (V*(E)^2 / 2 - E), with V*
        linear in E between nodes (held beyond the ends)."""
        if energy >= self._e[0]:
            v = self._velocity[0]
        elif energy <= self._e[-1]:
            v = self._velocity[-1]
        else:
            i, s = self._locate(energy)
            v = self._velocity[i] + s * (self._velocity[i + 1] - self._velocity[i])
        return mu / (0.5 * v * v - energy)

    def range_to_trigger(self, energy: float, r: float, mu: float) -> float:
        """R*_trig [m]: the reference range to go corrected to this vehicle's trigger,
        R*(E) - g_f (r - r*(E)) / D*_f (module docstring, section 2)."""
        r_f = mu / self._mu_over_rf
        g_f = mu / (r_f * r_f)
        dr = r - self.reference_radius(energy, mu)
        return self.range_to_go(energy) - g_f * dr / self._last


def time_range_to_go(profile: ReferenceProfile, t: float) -> float:
    """R*(t) [m] of the time-indexed reference (linear between nodes, held at the ends)."""
    d = profile.column("downrange")
    return float(d[-1] - np.interp(t, profile.table[:, 0], d))


@dataclass(frozen=True)
class RangeUpdateSettings:
    """tau [s]: time constant of the filtered scale; freeze_range [m]: the scale is held
    once the vehicle's range to go falls below it (what each accepts:
    controller/parameters.py)."""

    time_constant: float = 2.0
    freeze_range: float = 3.0e3


def raw_scale(reference_range_to_go: float, range_to_go: float) -> float:
    """k_raw = clip(R*/R, K_MIN, K_MAX); R <= 0 (at or past the target): K_MAX."""
    if range_to_go <= 0.0:
        return K_MAX
    return min(K_MAX, max(K_MIN, reference_range_to_go / range_to_go))


class RangeUpdate:
    """The filtered, frozen drag-reference scale k (module docstring, section 2)."""

    def __init__(self, settings: RangeUpdateSettings = RangeUpdateSettings()):
        self.settings = settings
        self.scale = 1.0
        self.frozen = False

    def step(self, reference_range_to_go: float, range_to_go: float, period: float) -> None:
        """Advance over one sample period T [s] with the sample's ranges held."""
        if self.frozen:
            return
        if range_to_go < self.settings.freeze_range:
            self.frozen = True
            return
        alpha = 1.0 - math.exp(-period / self.settings.time_constant)
        self.scale += alpha * (raw_scale(reference_range_to_go, range_to_go) - self.scale)


__all__ = ["EnergyReference", "INDEXINGS", "K_MAX", "K_MIN", "RangeUpdate",
           "RangeUpdateSettings", "energy_derivatives", "energy_reference_terms", "raw_scale",
           "specific_energy", "time_range_to_go"]
