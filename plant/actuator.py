"""The bank-angle actuator: the bank actually flown follows the command under a rate limit
and an acceleration limit, the shorter way round.

Model. The flown bank sigma [rad] and its rate w [rad/s] are the actuator's state. Over a
communication step the command sigma_c is held (a sampled guidance computer), and the
actuator moves time-optimally from (sigma, w) to (sigma_c, 0) under

  |w| <= w_max  (bank_rate_limit [rad/s]),   |w'| <= a_max  (bank_acceleration_limit [rad/s^2]),

0 meaning "no limit" for either (both 0, the default: the flown bank is the command, the
paper's plant unchanged). The error is taken the shorter way round,
e = wrap(sigma_c - sigma) in [-pi, pi), so a reversal from +170 deg to -170 deg turns 20 deg
through 180 deg, not 340 deg through 0.

Time-optimal profile (the classic bang-coast-bang of a double integrator with a velocity
bound). With s = sign(e - w |w| / (2 a_max)) (the side of the switching curve) and, in the
direction s, E = s e and W0 = s w:

  peak rate   W_p = min(w_max, sqrt((2 a_max E + W0^2) / 2))
  phase 1     accelerate at s a_max for t1 = (W_p - W0) / a_max
  phase 2     coast at s W_p     for t2 = (E - (2 W_p^2 - W0^2) / (2 a_max)) / W_p   (>= 0)
  phase 3     decelerate at -s a_max for t3 = W_p / a_max, ending at sigma_c with w = 0.

On the switching curve (s = 0) only phase 3 is left (braking with -sign(w) a_max). Rate limit
only (a_max = 0): the bank moves at w_max towards the command, w jumps. Acceleration limit
only (w_max = 0): W_p is not bounded (a triangle profile). After the three phases the bank
rests on the command.

The step is advanced analytically (each phase is a constant acceleration): no substeps, so
the result is exact to rounding and, for a command held over [t, t + H], flying one step of
H or n steps of H/n gives the same flown bank (the profile from any point of a time-optimal
profile is its remainder). `BankProfile.angle(tau)` gives the flown bank at any time tau of
the step, so the plant's RK4 stages see sigma(t) as flown, not a held value.

Where it sits: in the plant FMUs (Python and C), as parameters `bank_rate_limit` and
`bank_acceleration_limit` with the flown bank as an output (`bank_angle_flown`):
  * the issue's command `--set plant.bank_rate_limit=... --set plant.bank_acceleration_limit=...`
    addresses the plant, and works as written with no change to the master, SSP export or
    campaign (a third FMU would make every two-component path a three-component one);
  * the bank moves inside the communication step, which only the plant's integrator sees
    (a third FMU would hand the plant a bank held per step, i.e. a staircase at the
    communication rate, and the result would depend on H);
  * the actuator belongs to the vehicle (the guidance commands, the vehicle flies): a
    supplier's plant with its own actuator model replaces both at once, and one without
    it simply has both limits at 0.
"""

from __future__ import annotations

import math

TWO_PI = 2.0 * math.pi
_CURVE_TOL = 1e-12  # [rad] distance to the switching curve treated as on it (rounding)


def wrap_angle(x: float) -> float:
    """x wrapped to [-pi, pi) [rad]."""
    y = math.fmod(x + math.pi, TWO_PI)
    if y < 0.0:
        y += TWO_PI
    return y - math.pi


class BankProfile:
    """The flown bank over one step with the command held: up to three constant-acceleration
    phases from (sigma0, w0), then at rest on the command."""

    __slots__ = ("command", "duration", "phases", "sigma0", "w0")

    def __init__(self, sigma0: float, w0: float, command: float, rate_limit: float,
                 acceleration_limit: float):
        self.sigma0 = sigma0
        self.command = command
        e = wrap_angle(command - sigma0)
        wm, am = rate_limit, acceleration_limit
        self.phases: tuple = ()  # ((duration [s], acceleration [rad/s^2], start rate [rad/s]),)
        if am <= 0.0:  # infinite acceleration: the rate jumps
            self.w0 = 0.0
            if wm <= 0.0 or e == 0.0:
                self.duration = 0.0
                self.sigma0 = sigma0 + e
                return
            self.phases = ((abs(e) / wm, 0.0, math.copysign(wm, e)),)
            self.duration = abs(e) / wm
            return
        w0 = max(-wm, min(wm, w0)) if wm > 0.0 else w0
        self.w0 = w0
        margin = e - w0 * abs(w0) / (2.0 * am)
        if abs(margin) <= _CURVE_TOL:  # on the switching curve: brake
            if w0 == 0.0:
                self.duration = 0.0
                self.sigma0, self.w0 = sigma0 + e, 0.0
                return
            t3 = abs(w0) / am
            self.phases = ((t3, -math.copysign(am, w0), w0),)
            self.duration = t3
            return
        s = 1.0 if margin > 0.0 else -1.0
        big_e, big_w0 = s * e, s * w0
        wp = math.sqrt(max(0.0, (2.0 * am * big_e + big_w0 * big_w0) / 2.0))
        if wm > 0.0 and wp > wm:
            wp = wm
        t1 = max(0.0, (wp - big_w0) / am)
        t2 = max(0.0, (big_e - (2.0 * wp * wp - big_w0 * big_w0) / (2.0 * am)) / wp) \
            if wp > 0.0 else 0.0
        t3 = wp / am
        self.phases = ((t1, s * am, w0), (t2, 0.0, s * wp), (t3, -s * am, s * wp))
        self.duration = t1 + t2 + t3

    def state(self, tau: float) -> tuple[float, float]:
        """(flown bank [rad], its rate [rad/s]) at tau [s] into the step (bank unwrapped)."""
        sigma, w = self.sigma0, self.w0
        left = tau
        for dt, acc, w_start in self.phases:
            w = w_start
            if left <= dt:
                return sigma + w * left + 0.5 * acc * left * left, w + acc * left
            sigma += w * dt + 0.5 * acc * dt * dt
            left -= dt
        # at rest on the command (exactly, not the rounded sum of the phases)
        return self.sigma0 + wrap_angle(self.command - self.sigma0), 0.0

    def angle(self, tau: float) -> float:
        """Flown bank [rad] at tau [s] into the step, wrapped to [-pi, pi)."""
        return wrap_angle(self.state(tau)[0])


class BankActuator:
    """The actuator's state (flown bank, rate) advanced over steps with the command held."""

    __slots__ = ("acceleration_limit", "angle", "rate", "rate_limit")

    def __init__(self, rate_limit: float = 0.0, acceleration_limit: float = 0.0,
                 angle: float = 0.0, rate: float = 0.0):
        self.rate_limit = rate_limit
        self.acceleration_limit = acceleration_limit
        self.angle = wrap_angle(angle)
        self.rate = rate

    @property
    def instantaneous(self) -> bool:
        return self.rate_limit <= 0.0 and self.acceleration_limit <= 0.0

    def profile(self, command: float) -> BankProfile:
        """The flown bank over the coming step with `command` [rad] held."""
        return BankProfile(self.angle, self.rate, command, self.rate_limit,
                           self.acceleration_limit)

    def advance(self, command: float, h: float) -> BankProfile:
        """Move over a step of h [s] with the command held; returns the step's profile."""
        p = self.profile(command)
        sigma, self.rate = p.state(h)
        self.angle = wrap_angle(sigma)
        return p


def limits_problems(rate_limit: float, acceleration_limit: float) -> list[str]:
    """'name = value: reason' for each limit that is not a finite number >= 0."""
    out = []
    for name, value in (("bank_rate_limit", rate_limit),
                        ("bank_acceleration_limit", acceleration_limit)):
        if not (math.isfinite(value) and value >= 0.0):
            out.append(f"{name} = {value}: must be a finite number >= 0 (0: no limit)")
    return out


def reversal_time(delta: float, rate_limit: float, acceleration_limit: float) -> float:
    """Time [s] to turn the bank by |delta| [rad] from rest to rest (the trapezoid, or the
    triangle when the rate limit is not reached): the closed form the profile must meet."""
    d, wm, am = abs(delta), rate_limit, acceleration_limit
    if am <= 0.0:
        return d / wm if wm > 0.0 else 0.0
    if wm <= 0.0 or d <= wm * wm / am:
        return 2.0 * math.sqrt(d / am)
    return d / wm + wm / am


__all__ = ["BankActuator", "BankProfile", "limits_problems", "reversal_time", "wrap_angle"]
