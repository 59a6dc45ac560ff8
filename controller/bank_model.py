"""The guidance's model of its bank actuator: what the vehicle can fly by the next sample.

Given the actuator's limits (the guidance parameters `bank_rate_limit` [rad/s] and
`bank_acceleration_limit` [rad/s^2]; both 0, the default: an instantaneous bank and the
computer exactly as without this module), the guidance keeps the bank the actuator flies as
the plant's actuator does (plant/actuator.py: time-optimal to the held command under
|w| <= w_max, |w'| <= a_max, at rest on it), from the commands it sent, and uses it four ways
(docs/lateral.md, "Guidance that knows its actuator"):

1. The law commands what the actuator can reach (a prediction over the actuator's lag).
   The drag error is predicted over the horizon tau = w_max / a_max (the time the actuator
   needs to reach its full rate: 4 s at 20 deg/s, 5 deg/s^2) with the bank the model says
   is flown over it,
     x1'' = f + g0 cos(sigma_model(t)) - D*'',  c = mean of cos(sigma_model) over [t, t + tau],
     x1(t + tau) = x1 + x2 tau + (f + g0 c - D*'') tau^2 / 2,
     x2(t + tau) = x2 + (f + g0 c - D*'') tau,
   and the law (Eq. 15) acts on the predicted error. The command sent now changes c
   itself: c = c_p + w (u - u_p) to first order (c_p, u_p: under the command held, w =
   command_weight, below 1 by the actuator's delay), so the law is solved for the command
   that is consistent with its own slew, one Newton step from the held one:
     nu (1 - B w) = nu_0 + B (f + g0 c_p - D*'' - g0 w u_p),   B = -(a/eps0^2) tau^2/2 - (b/eps0) tau,
   nu_0 the law on (x1 + x2 tau, x2). (Explicitly, with c under the held command only, the
   command alternates sample to sample: nu_j depends on nu_(j-1) with the factor B = -1.4
   at the Monte Carlo gains; measured: 4.3 deg per sample at T = 0.1 s, 0.23 deg solved.)
   What it commands now is what the actuator can have flown when it matters, not a bank
   it sees only after the lag. With one limit only (tau undefined) the law acts on the
   error now.
2. The command the actuator is sent is the bank the law wants, reached the way round the
   guidance chooses: the displacement from the model's bank is kept within +-LEAD
   (150 deg) so the actuator, which turns the shorter way, cannot take the other. A reversal
   passes through lift up (0) or lift down (pi): the way is chosen when the reversal starts,
   the one of least lift error integral_(slew) (cos sigma_model - u)^2 dt over the model's
   slew (QUADRATURE midpoints), and kept until the model's bank is on the new side.
3. The lateral logic's cheap-swing rule in time: a reversal waits while the model's slew to
   the reversed bank (from its bank and rate, the faster way round) takes longer than a
   rest-to-rest swing of `reversal_max_swing` at the same limits (the cost of the reversal
   from the actuator model, not from the command's magnitude).
4. The observer (controller/observer.py) is told the saturation (anti-windup): its model
   of x1'' is the unsaturated law's, so the deficit g0 (u - u_raw) = g0 u - nu of the
   saturated command is added to its x2 channel over the step; with `bank_model_feed` = 1
   also the lift the model's bank falls short of the command, g0 (mean cos sigma_model - u)
   (fed or not: docs/lateral.md measures both).
"""

from __future__ import annotations

import math

TWO_PI = 2.0 * math.pi
LEAD = 150.0 * (math.pi / 180.0)  # [rad] the largest displacement sent in one command
QUADRATURE = 8  # midpoints of the lift-error integral of a slew
SIMPSON_PANEL = 0.5  # [s] the longest Simpson panel pair of a mean cos over an interval
_CURVE_TOL = 1e-12  # [rad] as plant/actuator.py
_ONE_DEG = math.pi / 180.0


def wrap_angle(x: float) -> float:
    """x wrapped to [-pi, pi) [rad] (plant/actuator.py's; the guidance ships without the
    plant)."""
    y = math.fmod(x + math.pi, TWO_PI)
    if y < 0.0:
        y += TWO_PI
    return y - math.pi


def reversal_time(delta: float, rate_limit: float, acceleration_limit: float) -> float:
    """Time [s] to turn the bank by |delta| [rad] from rest to rest (plant/actuator.py's)."""
    d, wm, am = abs(delta), rate_limit, acceleration_limit
    if am <= 0.0:
        return d / wm if wm > 0.0 else 0.0
    if wm <= 0.0 or d <= wm * wm / am:
        return 2.0 * math.sqrt(d / am)
    return d / wm + wm / am


def slew(e: float, w0: float, rate_limit: float, acceleration_limit: float) -> tuple:
    """The time-optimal motion turning the bank by e [rad] (not wrapped: the way round is
    the sign of e) from rate w0 [rad/s] to rest, as plant/actuator.BankProfile's phases:
    ((duration [s], acceleration [rad/s^2], start rate [rad/s]), ...), and the start rate
    the motion uses (w0 clipped to the rate limit). The same closed form as
    plant/actuator.py, for a displacement of any size."""
    wm, am = rate_limit, acceleration_limit
    if am <= 0.0:  # the rate jumps
        if wm <= 0.0 or e == 0.0:
            return (), 0.0
        return ((abs(e) / wm, 0.0, math.copysign(wm, e)),), 0.0
    w0 = max(-wm, min(wm, w0)) if wm > 0.0 else w0
    margin = e - w0 * abs(w0) / (2.0 * am)
    if abs(margin) <= _CURVE_TOL:
        if w0 == 0.0:
            return (), 0.0
        return ((abs(w0) / am, -math.copysign(am, w0), w0),), w0
    s = 1.0 if margin > 0.0 else -1.0
    big_e, big_w0 = s * e, s * w0
    wp = math.sqrt(max(0.0, (2.0 * am * big_e + big_w0 * big_w0) / 2.0))
    if wm > 0.0 and wp > wm:
        wp = wm
    t1 = max(0.0, (wp - big_w0) / am)
    t2 = max(0.0, (big_e - (2.0 * wp * wp - big_w0 * big_w0) / (2.0 * am)) / wp) \
        if wp > 0.0 else 0.0
    return ((t1, s * am, w0), (t2, 0.0, s * wp), (wp / am, -s * am, s * wp)), w0


def slew_state(phases: tuple, w0: float, e: float, tau: float) -> tuple[float, float]:
    """(bank turned [rad], rate [rad/s]) at tau [s] of a slew (slew()'s phases and start
    rate, its displacement e)."""
    turned, w = 0.0, w0
    left = tau
    for dt, acc, w_start in phases:
        w = w_start
        if left <= dt:
            return turned + w * left + 0.5 * acc * left * left, w + acc * left
        turned += w * dt + 0.5 * acc * dt * dt
        left -= dt
    return e, 0.0


def slew_duration(phases: tuple) -> float:
    return sum(p[0] for p in phases)


class BankModel:
    """The bank the actuator model says is flown (angle [rad] in [-pi, pi), rate [rad/s]),
    the way round of a reversal under way (+1, -1; 0: the shorter way) and the command
    being held [rad]."""

    def __init__(self, rate_limit: float, acceleration_limit: float):
        self.rate_limit = rate_limit
        self.acceleration_limit = acceleration_limit
        self.horizon = (rate_limit / acceleration_limit
                        if rate_limit > 0.0 and acceleration_limit > 0.0 else 0.0)
        self.angle = 0.0
        self.rate = 0.0
        self.started = False  # the model starts at rest on the first command
        self.direction = 0.0
        self.held = None  # the command sent last [rad]

    def _slew(self, e: float) -> tuple:
        return slew(e, self.rate, self.rate_limit, self.acceleration_limit)

    def mean_cos(self, phases: tuple, w0: float, e: float, interval: float) -> float:
        """Mean of cos(sigma_model) over [0, interval] of a slew (composite Simpson, panels
        of at most SIMPSON_PANEL)."""
        if interval <= 0.0:
            return math.cos(self.angle)
        m = max(1, math.ceil(interval / SIMPSON_PANEL))
        h = interval / (2 * m)
        acc = 0.0
        for j in range(2 * m + 1):
            w = 1.0 if j in (0, 2 * m) else (4.0 if j % 2 else 2.0)
            acc += w * math.cos(self.angle + slew_state(phases, w0, e, j * h)[0])
        return acc * h / 3.0 / interval

    def predicted_cos(self) -> float | None:
        """Mean cos of the bank over the next `horizon` under the command held (None before
        the first command or without a horizon)."""
        if self.held is None or self.horizon <= 0.0:
            return None
        e = wrap_angle(self.held - self.angle)
        phases, w0 = self._slew(e)
        return self.mean_cos(phases, w0, e, self.horizon)

    def command_weight(self, c: float) -> float:
        """w in [0, 1]: how much of a change of the held command's cos the mean cos over the
        horizon takes (c: its value under the held command), by a 1 deg move of the held
        command towards 90 deg (the actuator's own delay makes it below 1)."""
        held = self.held
        d = _ONE_DEG if abs(held) < 0.5 * math.pi else -_ONE_DEG
        if held < 0.0:
            d = -d
        e = wrap_angle(held + d - self.angle)
        phases, w0 = self._slew(e)
        w = (self.mean_cos(phases, w0, e, self.horizon) - c) / (math.cos(held + d)
                                                                - math.cos(held))
        return 0.0 if w < 0.0 else (1.0 if w > 1.0 else w)

    def lift_cost(self, e: float, u: float) -> float:
        """integral over the slew by e of (cos sigma_model - u)^2 dt (midpoint rule)."""
        phases, w0 = self._slew(e)
        d = slew_duration(phases)
        c = 0.0
        for i in range(QUADRATURE):
            turned = slew_state(phases, w0, e, d * (i + 0.5) / QUADRATURE)[0]
            dc = math.cos(self.angle + turned) - u
            c += dc * dc
        return c * d / QUADRATURE

    def cheap_reversal(self, reversed_bank: float, max_swing: float) -> bool:
        """Is the model's slew to reversed_bank [rad] (the faster way round) at most as long
        as a rest-to-rest swing of max_swing [rad]?"""
        e1 = wrap_angle(reversed_bank - self.angle)
        e2 = e1 - TWO_PI if e1 >= 0.0 else e1 + TWO_PI
        d = min(slew_duration(self._slew(e1)[0]), slew_duration(self._slew(e2)[0]))
        return d <= reversal_time(max_swing, self.rate_limit, self.acceleration_limit)

    def plan(self, target: float, u: float, reversed_now: bool, sign: float) -> tuple:
        """(command [rad], displacement e, direction) toward target [rad]: the way round
        chosen at a reversal (reversed_now) by the lift cost, kept while the model's bank is
        not yet on the side `sign` (+1, -1; 0 without lateral logic), the displacement kept
        within LEAD. The model's state is not changed (commit() does, at the step)."""
        if not self.started:
            return target, 0.0, 0.0
        e1 = wrap_angle(target - self.angle)
        direction = self.direction
        if reversed_now:
            e2 = e1 - TWO_PI if e1 >= 0.0 else e1 + TWO_PI
            direction = math.copysign(1.0, e2 if self.lift_cost(e2, u) < self.lift_cost(e1, u)
                                      else e1)
        if self.angle * sign > 0.0:
            direction = 0.0
        e = e1
        if direction != 0.0 and (e1 > 0.0) != (direction > 0.0) and e1 != 0.0:
            e = e1 + direction * TWO_PI
        e = LEAD if e > LEAD else max(e, -LEAD)
        return wrap_angle(self.angle + e), e, direction

    def hold(self, command: float, direction: float) -> None:
        """The command [rad] sent at the last sample and its way round (plan()'s), held over
        the coming step (called at the step, so a sample taken again at the same time
        plans from the same state)."""
        if not self.started:
            self.angle, self.rate, self.started = wrap_angle(command), 0.0, True
        self.direction = direction
        self.held = command

    def step(self, h: float) -> float:
        """Advance over h [s] with the held command, turning the shorter way as the actuator
        does; returns the mean cos of the model's bank over the step."""
        e = wrap_angle(self.held - self.angle)
        phases, w0 = self._slew(e)
        mean = self.mean_cos(phases, w0, e, h)
        turned, self.rate = slew_state(phases, w0, e, h)
        self.angle = wrap_angle(self.angle + turned)
        return mean


__all__ = ["LEAD", "BankModel", "reversal_time", "slew", "slew_duration", "slew_state",
           "wrap_angle"]
