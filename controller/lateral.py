"""Lateral guidance: the sign of the bank chosen by a bank-reversal logic (plain floats).

The paper's law gives the bank magnitude |sigma| = arccos(u) from the drag tracking; the
sign decides the turn: chi' = L sin(sigma) / (V cos gamma) + ..., so sigma > 0 turns right
(the heading, from north towards east, grows). The vertical lift L cos(sigma) is the same
for +sigma and -sigma, so the sign is free for the lateral channel.

1. The lateral error: the distance of the target from the velocity plane
------------------------------------------------------------------------
With r_hat the unit position, v_hat the unit horizontal velocity (heading chi) and
n = r_hat x v_hat (the velocity plane's normal, to the left of the velocity),

  delta = R0 asin(t_hat . n)        [m], positive when the target is to the left,

t_hat the target's unit position. delta is the crossrange the vehicle would have at the
target if it flew on along its current great circle (no lateral lift): it is finite at
every range to go and tends to the vehicle's crossrange from the target as the range to go
goes to 0. It is preferred to the heading error to the target's azimuth (Apollo's and
Shuttle's delta-azimuth), which grows without bound near the target and must be given a
corridor in angle that widens with range; delta is one number in metres whose corridor can
be stated against the miss it allows. (Flight-path angle does not enter: the vertical
velocity lies in the plane.)

2. The corridor (velocity-scheduled deadband)
---------------------------------------------
  d(V) = d_low + (d_high - d_low) clip((V - V_low) / (V_high - V_low), 0, 1)^p

d_low [m] at V <= V_low (the trigger velocity), d_high [m] at V >= V_high (entry), shape
exponent p (1: linear in V; p > 1 narrows faster early). Wide at entry (the lateral lift
has all the flight to correct, reversals there cost vertical lift for little), narrow at
the end (the final crossrange is what is left inside the corridor).

3. Reversals
------------
The bank sign s (+1 turns right) is reversed at a sample when all hold:
  * the target is outside the corridor on the side the vehicle turns away from:
      s = +1 and delta > +d(V),  or  s = -1 and delta < -d(V)
    (turning right moves the target to the left, so delta grows while s = +1); the
    hysteresis is the corridor itself: after a reversal delta must cross the whole width
    2 d(V) before the next;
  * at least `reversal_min_interval` [s] since the last reversal (rate-limited in the
    logic, so noise or a bank transient cannot chatter it);
  * the range update is not frozen, and V > `reversal_min_velocity` (no reversal so late
    that its transient is still on at the trigger);
  * the swing is cheap, unless the crossrange is critical: a reversal turns the bank by
    2 min(|sigma|, pi - |sigma|) (through lift up or lift down, the shorter way), which
    at the actuator's limits takes seconds of the wrong vertical lift; it waits while
    that swing exceeds `reversal_max_swing` [rad], unless |delta| >
    `critical_corridor_factor` d(V). Near full lift up or down (the drag law saturated,
    |sigma| at the bank margin) the swing is 2 m and the vertical lift barely changes.
The first sample takes s = -sign(delta) (+1 when delta = 0), with no reversal counted.

4. What the vertical channel knows about the actuator
-----------------------------------------------------
  * a bank-magnitude margin: |sigma| kept in [m, pi - m] (`bank_margin` [rad]); the drag
    law's cos is clipped to [-cos m, cos m] (saturation at cos m), so there is always
    lateral lift and the magnitude never jumps 0 <-> 180 deg, which a rate-limited
    bank cannot follow;
  * the observer is fed the lift actually flown: its model x2' = -(a/eps0^2) x1 -
    (b/eps0) x2 holds only while the flown cos(sigma) is the commanded u; with the flown
    bank from the navigation (the plant's `bank_angle_flown`, sampled), the mismatch
    g0 (cos(sigma_flown) - u) is added to the x2 channel (observer_mismatch_gain);
  * no reversal once the range update is frozen (above).
The actuator moves the shorter way round, so a reversal from +sigma to -sigma passes lift
up when |sigma| < 90 deg (u > 0: the law wants lift up) and lift down otherwise: the
transient lift is on the side the law asks for.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def unit_position(longitude: float, latitude: float) -> tuple[float, float, float]:
    ct = math.cos(latitude)
    return ct * math.cos(longitude), ct * math.sin(longitude), math.sin(latitude)


def velocity_plane_normal(longitude: float, latitude: float, heading: float):
    """n = r_hat x v_hat: unit normal of the velocity plane, to the left of the velocity."""
    cp, sp = math.cos(longitude), math.sin(longitude)
    ct, st = math.cos(latitude), math.sin(latitude)
    ch, sh = math.cos(heading), math.sin(heading)
    r = (ct * cp, ct * sp, st)
    v = (-ch * st * cp - sh * sp, -ch * st * sp + sh * cp, ch * ct)  # ch north + sh east
    return (r[1] * v[2] - r[2] * v[1], r[2] * v[0] - r[0] * v[2], r[0] * v[1] - r[1] * v[0])


def target_offset(longitude: float, latitude: float, heading: float,
                  target_longitude: float, target_latitude: float, radius: float) -> float:
    """delta [m]: the target's distance from the velocity plane, positive to the left."""
    n = velocity_plane_normal(longitude, latitude, heading)
    t = unit_position(target_longitude, target_latitude)
    s = n[0] * t[0] + n[1] * t[1] + n[2] * t[2]
    return radius * math.asin(max(-1.0, min(1.0, s)))


def great_circle_distance(lon1: float, lat1: float, lon2: float, lat2: float,
                          radius: float) -> float:
    """Arc [m] between two points (haversine, accurate at small distances)."""
    s = (math.sin(0.5 * (lat2 - lat1)) ** 2
         + math.cos(lat1) * math.cos(lat2) * math.sin(0.5 * (lon2 - lon1)) ** 2)
    return 2.0 * radius * math.asin(min(1.0, math.sqrt(s)))


# name, unit, low, high, description: the parameter table (defaults from LateralSettings)
PARAMETERS = (
    ("corridor_low", "m", 0.0, 1.0e5, "corridor half-width at V <= corridor_velocity_low"),
    ("corridor_high", "m", 0.0, 1.0e6, "corridor half-width at V >= corridor_velocity_high"),
    ("corridor_velocity_low", "m/s", 0.0, 1.0e4, "velocity of the narrow end"),
    ("corridor_velocity_high", "m/s", 0.0, 1.0e4, "velocity of the wide end"),
    ("corridor_exponent", "-", 0.1, 10.0, "shape p of the corridor in velocity (1: linear)"),
    ("reversal_min_interval", "s", 0.0, 1.0e3, "least time between two reversals"),
    ("reversal_min_velocity", "m/s", 0.0, 1.0e4, "no reversal at or below this velocity"),
    ("reversal_max_swing", "rad", 0.0, math.pi,
     "a reversal needing a larger bank swing waits (unless the crossrange is critical)"),
    ("critical_corridor_factor", "-", 1.0, 100.0,
     "beyond this multiple of the corridor a reversal no longer waits for a cheap swing"),
    ("bank_margin", "rad", 0.0, 0.5 * math.pi, "|sigma| kept in [m, pi - m]"),
)


@dataclass(frozen=True)
class LateralSettings:
    """The lateral logic's parameters (see PARAMETERS for units and ranges). The defaults
    are the design tuned on the paper's 1000 draws with a 20 deg/s, 5 deg/s^2 actuator
    (benchmarks/lateral_study.py, docs/lateral.md)."""

    corridor_low: float = 250.0
    corridor_high: float = 7000.0
    corridor_velocity_low: float = 503.0
    corridor_velocity_high: float = 6750.0
    corridor_exponent: float = 1.0
    reversal_min_interval: float = 20.0
    reversal_min_velocity: float = 0.0
    reversal_max_swing: float = math.radians(30.0)
    critical_corridor_factor: float = 2.0
    bank_margin: float = math.radians(10.0)

    def problems(self) -> list[str]:
        out = []
        for name, unit, low, high, _ in PARAMETERS:
            value = getattr(self, name)
            if not (math.isfinite(value) and low <= value <= high):
                out.append(f"{name} = {value}: must be a number in [{low:g}, {high:g}] {unit}")
        if not out and self.corridor_velocity_high <= self.corridor_velocity_low:
            out.append(f"corridor_velocity_high = {self.corridor_velocity_high}: must be above "
                       f"corridor_velocity_low = {self.corridor_velocity_low}")
        return out

    def corridor(self, velocity: float) -> float:
        """d(V) [m], the corridor's half-width at velocity V [m/s]."""
        x = (velocity - self.corridor_velocity_low) / (
            self.corridor_velocity_high - self.corridor_velocity_low)
        x = 0.0 if x < 0.0 else min(x, 1.0)
        return self.corridor_low + (self.corridor_high - self.corridor_low) * x ** \
            self.corridor_exponent


def parameter_table(settings: LateralSettings = LateralSettings()) -> list[dict]:
    """The parameters as rows (name, unit, low, high, default, description)."""
    return [{"name": n, "unit": u, "low": lo, "high": hi, "default": getattr(settings, n),
             "description": d} for n, u, lo, hi, d in PARAMETERS]


def margin_cos(u: float, bank_margin: float) -> float:
    """The law's cos(sigma) clipped to [-cos m, cos m] (the bank-magnitude margin)."""
    c = math.cos(bank_margin)
    return c if u > c else max(u, -c)


class LateralLogic:
    """The bank sign's state: sign (+1 right, -1 left), time of the last reversal, count."""

    def __init__(self, settings: LateralSettings = LateralSettings()):
        self.settings = settings
        self.sign = 0.0  # 0: not yet sampled
        self.last_reversal = -math.inf
        self.reversals = 0
        self._t = None  # time of the last sample and the state before it
        self._before = None

    def sample(self, t: float, magnitude: float, offset: float, velocity: float,
               frozen: bool = False, cheap=None) -> float:
        """The signed bank command [rad] at time t [s], from the drag law's magnitude
        [rad] (in [0, pi]), the target offset delta [m] (target_offset), V [m/s] and
        whether the range update is frozen. The magnitude is
        returned with the sign (and clipped to the bank margin).

        Sampling again at the same t re-decides from the state before that sample (an FMU
        evaluates its outputs again when an input is set anew before the step): the
        last call at a given t is the one that counts.

        cheap: None, the cheap-swing rule on the magnitude (2 min(|sigma|, pi - |sigma|) <=
        reversal_max_swing); or a function of the reversed bank [rad] saying whether its
        swing is cheap (the guidance's actuator model, controller/bank_model.py)."""
        if t == self._t:
            self.sign, self.last_reversal, self.reversals = self._before
        else:
            self._t = t
            self._before = (self.sign, self.last_reversal, self.reversals)
        p = self.settings
        m = p.bank_margin
        magnitude = m if magnitude < m else min(magnitude, math.pi - m)
        if self.sign == 0.0:
            self.sign = -1.0 if offset > 0.0 else 1.0
            return self.sign * magnitude
        d = p.corridor(velocity)
        outside = offset > d if self.sign > 0.0 else offset < -d
        if (outside and not frozen and velocity > p.reversal_min_velocity
                and t - self.last_reversal >= p.reversal_min_interval
                and ((2.0 * min(magnitude, math.pi - magnitude) <= p.reversal_max_swing
                      if cheap is None else cheap(-self.sign * magnitude))
                     or abs(offset) > p.critical_corridor_factor * d)):
            self.sign = -self.sign
            self.last_reversal = t
            self.reversals += 1
        return self.sign * magnitude


def observer_mismatch_gain(m: np.ndarray, period: float) -> np.ndarray:
    """Gamma_d [2]: the zero-order-hold gain of a disturbance d held over the period
    entering the observer's x2 channel, xh' = M xh + N x1 + (0, 1) d, so
    xh(k+1) = Phi xh(k) + Gamma x1(k) + Gamma_d d(k); d = g0 (cos(sigma_flown) - u)."""
    from scipy.linalg import expm  # start-up: scipy.linalg, 0.5 s of a plain import

    aug = np.zeros((3, 3))
    aug[:2, :2] = m * period
    aug[1, 2] = period
    return expm(aug)[:2, 2]


__all__ = [
    "PARAMETERS",
    "LateralLogic",
    "LateralSettings",
    "great_circle_distance",
    "margin_cos",
    "observer_mismatch_gain",
    "parameter_table",
    "target_offset",
    "velocity_plane_normal",
]
