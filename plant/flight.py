"""One entry flight: the plant's state, its integrator and the end-of-flight events.

The integrator is the classical fourth-order Runge-Kutta method with a fixed step: every
communication step [t, t + H] is split into n = ceil(H / max_step) equal substeps, so the
trajectory does not depend on H beyond the (tiny) RK4 truncation error, and the bank angle
is held over the whole communication step (zero-order hold, as a sampled-data guidance
computer holds its command).

Bank-angle actuator (plant.actuator; bank_rate_limit, bank_acceleration_limit, 0 = no
limit): with a limit set, the bank held over the step is the command, and the bank flown
follows it time-optimally. The actuator starts at rest on the first command (the one held
over the first step: the vehicle enters at its commanded attitude; a master sets the inputs
only before the first step, so at initialization the input is still its start value). Each
communication step builds the step's BankProfile from the actuator's state and the held
command; every RK4 stage (and the event refinement) evaluates the flown bank at its own
instant, so the flight does not depend on the communication step beyond the integrator's
error. Both limits 0 (the default): the bank is the command, held, the code path as before.

Events end the flight inside a substep, located to ~1e-9 s:
  velocity trigger  v = trigger_velocity, v decreasing   -> Termination.VELOCITY_TRIGGER
  ground impact     r = r0 (altitude 0), r decreasing    -> Termination.GROUND_IMPACT
  skip-out          r = r0 + skip_out_altitude, rising   -> Termination.SKIP_OUT
An event function is one state component minus a constant; its crossing is first bracketed
by the cubic Hermite interpolant of the substep, then refined by Newton iterations on the
length tau of a single RK4 step from the substep's start, so the final state is an RK4
state at the event time, not an interpolated one.
"""

from __future__ import annotations

import enum
import math

from .actuator import BankActuator, wrap_angle
from .dynamics import Coefficients, aerodynamics, derivatives, drag_rate_at
from .geometry import EntryFrame
from .parameters import PlantParameters
from .sensors import DRAG, LIFT, measure


class Termination(enum.IntEnum):
    """Why a flight ended (the plant FMU's `termination` output)."""

    IN_FLIGHT = 0
    VELOCITY_TRIGGER = 1
    GROUND_IMPACT = 2
    SKIP_OUT = 3

    @property
    def label(self) -> str:
        return self.name.lower().replace("_", "-")


def rk4_step(t: float, x: tuple, sigma: float, h: float, c: Coefficients, k1=None,
             sigma_mid: float | None = None, sigma_end: float | None = None) -> tuple:
    """One RK4 step of length h from (t, x) with the bank angle sigma held, or, with
    sigma_mid and sigma_end given, the bank sigma at t, sigma_mid at t + h/2 and sigma_end
    at t + h (the actuator's flown bank at the stages' instants).

    Written out component by component: generator expressions over 6-tuples cost more
    than the right-hand side itself.
    """
    if sigma_mid is None:
        sigma_mid = sigma_end = sigma
    x0, x1, x2, x3, x4, x5 = x
    if k1 is None:
        k1 = derivatives(t, x, sigma, c)
    a0, a1, a2, a3, a4, a5 = k1
    hh = 0.5 * h
    b0, b1, b2, b3, b4, b5 = derivatives(
        t + hh, (x0 + hh * a0, x1 + hh * a1, x2 + hh * a2, x3 + hh * a3, x4 + hh * a4,
                 x5 + hh * a5), sigma_mid, c)
    c0, c1, c2, c3, c4, c5 = derivatives(
        t + hh, (x0 + hh * b0, x1 + hh * b1, x2 + hh * b2, x3 + hh * b3, x4 + hh * b4,
                 x5 + hh * b5), sigma_mid, c)
    d0, d1, d2, d3, d4, d5 = derivatives(
        t + h, (x0 + h * c0, x1 + h * c1, x2 + h * c2, x3 + h * c3, x4 + h * c4, x5 + h * c5),
        sigma_end, c)
    h6 = h / 6.0
    return (
        x0 + h6 * (a0 + 2.0 * (b0 + c0) + d0),
        x1 + h6 * (a1 + 2.0 * (b1 + c1) + d1),
        x2 + h6 * (a2 + 2.0 * (b2 + c2) + d2),
        x3 + h6 * (a3 + 2.0 * (b3 + c3) + d3),
        x4 + h6 * (a4 + 2.0 * (b4 + c4) + d4),
        x5 + h6 * (a5 + 2.0 * (b5 + c5) + d5),
    )


def _hermite_root(y0: float, d0: float, y1: float, d1: float, h: float) -> float:
    """Fraction s in [0, 1] where the cubic Hermite interpolant of (y0, d0)-(y1, d1) over a
    step h first crosses zero (y0 and y1 of opposite sign or y1 == 0); bisection + secant."""

    def y(s: float) -> float:
        s2, s3 = s * s, s * s * s
        return (
            (2 * s3 - 3 * s2 + 1) * y0
            + (s3 - 2 * s2 + s) * h * d0
            + (-2 * s3 + 3 * s2) * y1
            + (s3 - s2) * h * d1
        )

    # Scan for the first sign change (the cubic may cross more than once).
    n = 8
    lo, ylo = 0.0, y0
    for i in range(1, n + 1):
        hi = i / n
        yhi = y(hi)
        if (ylo > 0.0) != (yhi > 0.0) or yhi == 0.0:
            break
        lo, ylo = hi, yhi
    else:
        hi, yhi = 1.0, y1
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        ym = y(mid)
        if (ylo > 0.0) != (ym > 0.0) or ym == 0.0:
            hi, yhi = mid, ym
        else:
            lo, ylo = mid, ym
        if hi - lo < 1e-13:
            break
    return hi


# (state index, event name) for each event; the level depends on the parameters.
_V, _R = 3, 0


class EntryFlight:
    """State of one flight and its advance over communication steps.

    Use: flight = EntryFlight(params); flight.advance(t_end, sigma) repeatedly. After the
    flight has ended (flight.termination != IN_FLIGHT) the state stays at the event.
    """

    def __init__(self, p: PlantParameters, t0: float = 0.0):
        problems = p.problems()
        if problems:
            raise ValueError("invalid plant parameters: " + "; ".join(problems))
        self.p = p
        self.c = Coefficients(p)
        self.frame = EntryFrame(
            p.initial_longitude, p.initial_latitude, p.initial_heading, p.planet_radius
        )
        self.t = t0
        self.x = (
            p.planet_radius + p.initial_altitude,
            p.initial_longitude,
            p.initial_latitude,
            p.initial_velocity,
            p.initial_flight_path_angle,
            p.initial_heading,
        )
        self.termination = Termination.IN_FLIGHT
        # the bank actuator (None: instantaneous, the bank flown is the command held)
        self._actuator = None
        if p.bank_rate_limit > 0.0 or p.bank_acceleration_limit > 0.0:
            self._actuator = BankActuator(p.bank_rate_limit, p.bank_acceleration_limit)
        self._started = False  # stepped at least once
        self.bank_flown = 0.0  # [rad] in [-pi, pi); before the first step: the bank input
        ideal = p.accel_noise_std == 0.0 and p.accel_bias == 0.0 and p.accel_quantization == 0.0
        self._sensor = None if ideal else (p.accel_noise_std, p.accel_bias, p.accel_quantization,
                                           p.sensor_period, int(p.noise_seed))
        # integrating accelerometer: window index j (the window ending at t0 + j P), the
        # drag integral of the current window, and the mean of the last completed one
        self._avg = None
        if p.accel_average_period > 0.0:
            _rho, drag0, _lift, _g = aerodynamics(self.x[0], self.x[3], self.c)
            self._avg = [p.accel_average_period, t0, 1, 0.0, drag0]
        self._v_trigger = p.trigger_velocity
        self._r_ground = p.planet_radius
        self._r_skip = p.planet_radius + p.skip_out_altitude
        # (component, level, direction, reason); direction -1: falling through the level.
        self._events = (
            (_V, p.trigger_velocity, -1, Termination.VELOCITY_TRIGGER),
            (_R, p.planet_radius, -1, Termination.GROUND_IMPACT),
            (_R, p.planet_radius + p.skip_out_altitude, +1, Termination.SKIP_OUT),
        )

    @property
    def ended(self) -> bool:
        return self.termination != Termination.IN_FLIGHT

    def advance(self, t_end: float, sigma: float) -> None:
        """Integrate from self.t to t_end with the bank angle command sigma [rad] held (the
        bank flown: sigma, or the actuator's profile towards it); stop at an event."""
        if self.ended:
            return
        span = t_end - self.t
        if span <= 0.0:
            return
        n = max(1, math.ceil(span / self.p.max_step - 1e-9))
        h = span / n
        t0 = self.t
        c = self.c
        x = self.x
        prof = None
        if self._actuator is not None:
            act = self._actuator
            if not self._started:  # at rest on the first command
                act.angle, act.rate = wrap_angle(sigma), 0.0
            prof = act.profile(sigma)
        self._started = True
        for i in range(n):
            t = t0 + i * h
            if prof is None:
                k1 = derivatives(t, x, sigma, c)
                x_new = rk4_step(t, x, sigma, h, c, k1)
            else:
                u = i * h
                s0 = prof.state(u)[0]
                k1 = derivatives(t, x, s0, c)
                x_new = rk4_step(t, x, s0, h, c, k1, prof.state(u + 0.5 * h)[0],
                                 prof.state(u + h)[0])
            # The state before the substep is strictly inside every event's level (or the
            # flight would have ended), so a crossing needs the new state at or past one.
            if x_new[_V] > self._v_trigger and self._r_ground < x_new[_R] < self._r_skip:
                if self._avg is not None:
                    self._accumulate(t, h, x, x_new)
                x = x_new
                continue
            u = i * h
            hit = self._first_event(t, x, k1, x_new, sigma, h, prof, u)
            if hit is not None:
                tau, reason = hit
                self.x = self._rk4(t, x, sigma, tau, k1, prof, u) if tau > 0.0 else x
                if self._avg is not None and tau > 0.0:
                    self._accumulate(t, tau, x, self.x)
                self.t = t + tau
                self.termination = reason
                self._end_bank(sigma, prof, u + tau)
                return
            if self._avg is not None:
                self._accumulate(t, h, x, x_new)
            x = x_new
        self.x = x
        self.t = t_end
        self._end_bank(sigma, prof, span)

    def hold_bank(self, sigma: float) -> bool:
        """The bank input set before the first step: the actuator will start at rest on it,
        so it is the bank flown until then (bank_flown follows it). False once stepped."""
        if self._started or not math.isfinite(sigma):  # a bad input: the step says
            return False
        self.bank_flown = wrap_angle(sigma)
        return True

    def _end_bank(self, sigma, prof, u):
        """The actuator's state (and bank_flown) u [s] into the communication step."""
        if prof is None:
            self.bank_flown = wrap_angle(sigma)
            return
        act = self._actuator
        angle, act.rate = prof.state(u)
        act.angle = wrap_angle(angle)
        self.bank_flown = act.angle

    @staticmethod
    def _bank(sigma, prof, u):
        """The bank flown u [s] into the communication step: sigma held, or the profile."""
        return sigma if prof is None else prof.state(u)[0]

    def _rk4(self, t, x, sigma, tau, k1, prof, u):
        """One RK4 step of length tau from the substep's start (t, x), u [s] into the
        communication step, with the bank flown at the stages' instants."""
        if prof is None:
            return rk4_step(t, x, sigma, tau, self.c, k1)
        return rk4_step(t, x, prof.state(u)[0], tau, self.c, k1, prof.state(u + 0.5 * tau)[0],
                        prof.state(u + tau)[0])

    def _first_event(self, t, x, k1, x_new, sigma, h, prof=None, u=0.0):
        """(tau, reason) of the earliest event inside the substep [t, t + h] (u [s] into the
        communication step), or None."""
        best = None
        k_new = None
        for idx, level, direction, reason in self._events:
            y0 = direction * (x[idx] - level)
            y1 = direction * (x_new[idx] - level)
            # y goes from negative (before) to >= 0 (after) when the level is crossed.
            if not (y0 < 0.0 <= y1):
                continue
            if k_new is None:
                k_new = derivatives(t + h, x_new, self._bank(sigma, prof, u + h), self.c)
            s = _hermite_root(y0, direction * k1[idx], y1, direction * k_new[idx], h)
            tau = self._refine(t, x, k1, sigma, idx, level, s * h, prof, u)
            if best is None or tau < best[0]:
                best = (tau, reason)
        return best

    def _refine(self, t, x, k1, sigma, idx, level, tau, prof=None, u=0.0):
        """Newton on the RK4 step length tau so that component idx reaches level exactly."""
        for _ in range(8):
            xt = self._rk4(t, x, sigma, tau, k1, prof, u)
            err = xt[idx] - level
            rate = derivatives(t + tau, xt, self._bank(sigma, prof, u + tau), self.c)[idx]
            if rate == 0.0:
                break
            dtau = -err / rate
            tau += dtau
            if abs(dtau) < 1e-10:
                break
        return max(0.0, tau)

    def _accumulate(self, t: float, h: float, x0, x1) -> None:
        """Add the drag integral over the substep [t, t + h] to the accelerometer's window,
        completing every window that ends inside it. D(t) over the substep is the cubic
        Hermite interpolant of D and D' at its ends (fourth order, as the RK4 step), whose
        integral from 0 to s h is h (H00 y0 + H10 h d0 + H01 y1 + H11 h d1) with
        H00 = s^4/2 - s^3 + s, H10 = s^4/4 - 2 s^3/3 + s^2/2, H01 = s^3 - s^4/2,
        H11 = s^4/4 - s^3/3. Window ends are t0 + j P from the integer j."""
        c = self.c
        _rho, y0, _l, g0 = aerodynamics(x0[0], x0[3], c)
        _rho, y1, _l, g1 = aerodynamics(x1[0], x1[3], c)
        d0 = h * drag_rate_at(y0, g0, x0[3], x0[4], c.hs)
        d1 = h * drag_rate_at(y1, g1, x1[3], x1[4], c.hs)

        def integral(s):
            s2 = s * s
            s3, s4 = s2 * s, s2 * s2
            return h * ((0.5 * s4 - s3 + s) * y0 + (0.25 * s4 - 2.0 * s3 / 3.0 + 0.5 * s2) * d0
                        + (s3 - 0.5 * s4) * y1 + (0.25 * s4 - s3 / 3.0) * d1)

        avg = self._avg
        period, t_start = avg[0], avg[1]
        f_lo = 0.0
        while True:
            s = (t_start + avg[2] * period - t) / h  # where the current window ends
            if s > 1.0 + 1e-9:  # beyond this substep
                avg[3] += integral(1.0) - f_lo
                return
            s = min(s, 1.0)
            f = integral(s)
            avg[3] += f - f_lo
            avg[4] = avg[3] / period  # the window is complete: its mean is the output
            avg[2] += 1
            avg[3] = 0.0
            f_lo = f
            if s >= 1.0:
                return

    def outputs(self) -> dict:
        """Everything the plant reports about its current state, in SI units; the keys are
        the plant FMU's output names. drag_accel and lift_accel are what the accelerometers
        measure (plant.sensors), the *_true ones the physics."""
        r, phi, theta, v, gamma, chi = self.x
        rho, drag, lift, g = aerodynamics(r, v, self.c)
        downrange, crossrange = self.frame.ranges(phi, theta)
        drag_seen, lift_seen = drag, lift
        if self._avg is not None:  # L / D = k_lift / k_drag at every instant, so also on average
            drag_seen = self._avg[4]
            lift_seen = drag_seen * (self.c.k_lift / self.c.k_drag)
        if self._sensor is None:
            drag_meas, lift_meas = drag_seen, lift_seen
        else:
            std, bias, quantum, period, seed = self._sensor
            drag_meas = measure(drag_seen, self.t, DRAG, std, bias, quantum, period, seed)
            lift_meas = measure(lift_seen, self.t, LIFT, std, bias, quantum, period, seed)
        return {
            "state_time": self.t,
            "radius": r,
            "altitude": r - self.p.planet_radius,
            "longitude": phi,
            "latitude": theta,
            "velocity": v,
            "flight_path_angle": gamma,
            "heading": chi,
            "downrange": downrange,
            "crossrange": crossrange,
            "density": rho,
            "drag_accel": drag_meas,
            "lift_accel": lift_meas,
            "drag_accel_true": drag,
            "lift_accel_true": lift,
            "gravity": g,
            "drag_rate": drag_rate_at(drag, g, v, gamma, self.c.hs),
            "bank_angle_flown": self.bank_flown,
            "termination": int(self.termination),
        }
