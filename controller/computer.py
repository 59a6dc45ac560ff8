"""The guidance computer: one guidance sample and the state held between samples.

A sampled-data computer with period h. At each sample t_k, `sample(t_k, inputs)` gives the
command and the diagnostics from the inputs at t_k, the observer state xh(t_k) and the
range-update scale k (a direct feedthrough); `step(h)` then advances the observer over
[t_k, t_k + h] with the sample's drag error x1(t_k) held, and the range-update scale with
the sample's ranges held. The numeric spec of the modes is controller/modes.py section 3.

This is the guidance's one specification: the Python FMU (fmu_src/python_fmus/drag_guidance.py) copies
its variables into GuidanceInputs, calls sample / step and copies GuidanceOutputs back;
the C FMU (fmu_src/native/csrc/drag_guidance/model.c) has a twin of each function here, operation
for operation (tests/controller/test_computer_spec.py walks both over the same inputs).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from .bank_model import BankModel
from .guidance import (GuidanceGains, GuidanceModel, command_from_nu, drag_dynamics,
                       drag_rate_model, guidance_law, window_mean_to_now)
from .lateral import PARAMETERS as LATERAL_PARAMETERS
from .lateral import LateralLogic, LateralSettings, margin_cos, target_offset
from .modes import (EnergyReference, RangeUpdate, RangeUpdateSettings,
                    energy_reference_terms, specific_energy, time_range_to_go)
from .observer import HighGainObserver
from .reference import ReferenceProfile


class GuidanceInputs(NamedTuple):
    """One sample's inputs (the FMU's input variables, in their order; SI units)."""

    drag_accel: float  # D [m/s^2] (its window mean when drag_average_period > 0)
    lift_accel: float  # L [m/s^2] (likewise)
    velocity: float  # V [m/s]
    flight_path_angle: float  # gamma [rad]
    radius: float  # r [m]
    drag_rate: float  # measured D' [m/s^3] (used with drag_rate_source = measured)
    downrange: float  # S [m] (used with range_update)
    # (used with lateral; the defaults are the FMU's start values, the entry point heading east)
    longitude: float = 0.0  # [rad]
    latitude: float = 0.0  # [rad]
    heading: float = 0.5 * math.pi  # chi [rad], from north towards east


class GuidanceOutputs(NamedTuple):
    """One sample's outputs (the FMU's output variables, in their order; SI units)."""

    bank_angle: float  # sigma = arccos(u) [rad]; signed by the lateral logic with lateral
    bank_cos: float  # u, saturated to [-1, 1] ([-cos m, cos m] with lateral: the bank margin)
    bank_cos_unsaturated: float  # the law's u before saturation, within +-U_RAW_LIMIT
    drag_ref: float  # k D* [m/s^2]
    drag_rate_ref: float  # k D*' [m/s^3]
    drag_ddot_ref: float  # k D*'' [m/s^4]
    drag_error: float  # x1 = D - k D* [m/s^2]
    drag_rate_estimate: float  # k D*' + xh2 [m/s^3]
    drag_error_estimate: float  # xh1 [m/s^2]
    drag_rate_error_estimate: float  # xh2 [m/s^3]
    drag_rate_used: float  # the D' the law used [m/s^3]
    range_scale: float  # k
    specific_energy: float  # E = V^2/2 - mu/r [m^2/s^2]
    target_offset: float  # delta [m], the target's distance left of the velocity plane
    lateral_corridor: float  # d(V) [m], the lateral logic's corridor half-width
    bank_reversals: int  # the lateral logic's reversals so far (0 without it)


# may be -inf/+inf (never NaN): the cosine before saturation when the law has no control
# authority (no drag and lift measured); the command is then saturated and finite
MAY_BE_INFINITE = ("bank_cos_unsaturated",)
# the unsaturated u as an output: the law divides by the measured drag, which a quantized
# accelerometer reads as 0 before the atmosphere; an FMU output is a finite number (masters
# refuse inf), so u_raw is clipped here, keeping its sign and any test |u_raw| > 1
U_RAW_LIMIT = 1e300


def number_ok(name: str, x: float) -> bool:
    """Is x a value the output `name` may take (finite, or infinite where allowed)?"""
    return math.isfinite(x) or (math.isinf(x) and name in MAY_BE_INFINITE)


def input_problem(t: float, u: GuidanceInputs) -> str | None:
    """Why the computer cannot step from the inputs u at t [s] (a non-finite input, a
    velocity or radius not above 0), None if it can."""
    if not math.isfinite(sum(u)):  # (one pass for the common case: all finite)
        bad = [f"{n} = {x}" for n, x in zip(u._fields, u) if not math.isfinite(x)]
        if bad:  # (else only the sum overflowed)
            return f"non-finite input at t = {t} s: {', '.join(bad)}"
    for name in ("velocity", "radius"):
        if getattr(u, name) <= 0.0:
            return f"input {name} = {getattr(u, name)} at t = {t} s: must be > 0"
    return None


@dataclass(frozen=True)
class GuidanceSettings:
    """The computer's parameters (controller/parameters.py says what each accepts)."""

    gains: GuidanceGains
    model: GuidanceModel
    drag_average_period: float  # P [s]; 0: the drag and lift inputs are instantaneous
    drag_rate_source: str  # observer | measured
    observer_discretization: str  # exact | euler | rk4
    indexing: str  # time | energy
    range_update: bool
    range_update_settings: RangeUpdateSettings
    target_downrange: float  # [m]
    lateral: bool = False
    lateral_settings: LateralSettings = LateralSettings()
    target_longitude: float = 12.2 * (math.pi / 180.0)  # [rad] (the range update's target)
    target_latitude: float = 0.0  # [rad]
    planet_radius: float = 3397.0e3  # r0 [m] of the target offset
    # the actuator the guidance is told of (controller/bank_model.py; both 0: instantaneous,
    # the computer as without a model, operation for operation)
    bank_rate_limit: float = 0.0  # [rad/s]
    bank_acceleration_limit: float = 0.0  # [rad/s^2]
    bank_model_feed: float = 0.0  # [-] share of the model's lift shortfall fed to the observer

    @classmethod
    def from_parameters(cls, p) -> "GuidanceSettings":
        """From a mapping of the FMU's parameter names to values (checked before)."""
        return cls(
            GuidanceGains(*(float(p[n]) for n in ("eps0", "a", "b", "l1", "l2", "eps"))),
            GuidanceModel(float(p["scale_height"]), float(p["mu"])),
            float(p["drag_average_period"]), p["drag_rate_source"],
            p["observer_discretization"], p["indexing"], bool(p["range_update"]),
            RangeUpdateSettings(float(p["range_update_time_constant"]),
                                float(p["range_update_freeze_range"])),
            float(p["target_downrange"]), bool(p["lateral"]),
            LateralSettings(**{n: float(p["lateral_" + n]) for n, *_ in LATERAL_PARAMETERS}),
            float(p["target_longitude"]), float(p["target_latitude"]),
            float(p["planet_radius"]),
            float(p["bank_rate_limit"]), float(p["bank_acceleration_limit"]),
            float(p["bank_model_feed"]))


class GuidanceComputer:
    """The guidance's state between samples: the observer, the range-update scale and the
    sample held for the next step. reference, energy_reference: the reference profile in
    time and in energy (controller/reference.py, modes.EnergyReference)."""

    def __init__(self, settings: GuidanceSettings, reference: ReferenceProfile,
                 energy_reference: EnergyReference):
        s = settings
        g = s.gains
        self.settings = s
        self._gains = g
        self._model = s.model
        self._measured = s.drag_rate_source == "measured"
        self._window = s.drag_average_period
        self._energy = s.indexing == "energy"
        self._ref = reference
        self._ref_energy = energy_reference
        self._target = s.target_downrange
        self.observer = HighGainObserver(g.a, g.b, g.eps0, g.l1, g.l2, g.eps,
                                         s.observer_discretization)
        self.range_update = RangeUpdate(s.range_update_settings) if s.range_update else None
        self.lateral = LateralLogic(s.lateral_settings) if s.lateral else None
        self._corridor = s.lateral_settings.corridor
        self._bank_margin = s.lateral_settings.bank_margin
        self._target_place = (s.target_longitude, s.target_latitude, s.planet_radius)
        # the last sample, held over the next step: (t, x1, E, r, S_target - S)
        self._held = (0.0, 0.0, math.nan, math.nan, math.nan)
        self.bank_model = (BankModel(s.bank_rate_limit, s.bank_acceleration_limit)
                           if s.bank_rate_limit > 0.0 or s.bank_acceleration_limit > 0.0
                           else None)
        self._max_swing = s.lateral_settings.reversal_max_swing
        self._feed = s.bank_model_feed
        # with the model, the sample's (command, way round) and (g0, u, nu) for the step
        self._bank_held = (math.nan, 0.0)
        self._law_held = (0.0, 0.0, 0.0)

    def sample(self, t: float, u: GuidanceInputs) -> GuidanceOutputs:
        """The outputs at time t [s] from the inputs at t. Where the law cannot compute
        (a division by zero, the sine of an infinite angle) the values not yet computed are
        NaN: the caller refuses them (the FMUs name the input at fault)."""
        obs = self.observer
        d_ref = dd_ref = ddd_ref = x1 = rate = energy = math.nan
        k = self.range_update.scale if self.range_update is not None else 1.0
        drag, lift = u.drag_accel, u.lift_accel
        v, gamma, r = u.velocity, u.flight_path_angle, u.radius
        try:
            energy = specific_energy(v, r, self._model.mu)
            if self._window:  # an integrating accelerometer's mean, brought forward to t_k
                if self._energy:  # the nominal drag-rate model (Eq. 9)
                    now_rate, now_ddot = drag_rate_model(drag, v, gamma, r, self._model), 0.0
                else:  # the guidance's own estimate D*' + xh2, and D*''
                    _d, dd_t, ddd_t = self._ref.drag(t)
                    now_rate, now_ddot = k * dd_t + obs.x2_hat, k * ddd_t
                drag, lift = window_mean_to_now(drag, lift, now_rate, now_ddot, self._window)
            if self._energy:
                d_e = self._ref_energy.drag(energy)
                d_ref, dd_ref, _ = energy_reference_terms(d_e, drag, 0.0, v, gamma, r,
                                                          self._model.mu)
            else:
                d_ref, dd_ref, ddd_ref = self._ref.drag(t)
            d_ref, dd_ref = k * d_ref, k * dd_ref
            x1 = drag - d_ref
            rate = u.drag_rate if self._measured else dd_ref + obs.x2_hat
            if self._energy:  # D*_eff'' needs the drag rate the law uses (modes.py, E5)
                ddd_ref = k * energy_reference_terms(d_e, drag, rate, v, gamma, r,
                                                     self._model.mu)[2]
            elif k != 1.0:
                ddd_ref = k * ddd_ref
            f, g0 = drag_dynamics(drag, lift, v, gamma, r, self._model)
            x2 = rate - dd_ref
            model = self.bank_model
            c = model.predicted_cos() if model is not None else None
            if model is None:
                cmd = guidance_law(f, g0, ddd_ref, x1, x2, self._gains)
            else:  # the error the actuator's lag will meet, the law solved (bank_model.py, 1.)
                gn = self._gains
                e0 = gn.eps0
                ka, kb = -gn.a / (e0 * e0), -gn.b / e0
                if c is None:  # (the first sample: nothing sent yet)
                    nu = -f + ddd_ref + ka * x1 + kb * x2
                else:
                    tau = model.horizon
                    w = model.command_weight(c)
                    big_b = ka * tau * tau / 2.0 + kb * tau
                    nu0 = -f + ddd_ref + ka * (x1 + x2 * tau) + kb * x2
                    nu = (nu0 + big_b * (f + g0 * c - ddd_ref - g0 * w * math.cos(model.held))
                          ) / (1.0 - big_b * w)
                cmd = command_from_nu(nu, g0)
            u_raw, cos_sigma, sigma = cmd.u_raw, cmd.u, cmd.bank_angle
        except (ZeroDivisionError, ValueError):
            u_raw = cos_sigma = sigma = nu = g0 = math.nan
        try:
            offset = target_offset(u.longitude, u.latitude, u.heading, *self._target_place)
        except ValueError:  # the cosine of an infinite angle
            offset = math.nan
        corridor = self._corridor(v)
        reversals = 0
        model = self.bank_model
        sign, reversed_now = 0.0, False
        if self.lateral is not None:  # the sign from the lateral logic, the bank margin
            cos_sigma = margin_cos(u_raw, self._bank_margin)
            frozen = self.range_update is not None and self.range_update.frozen
            cheap = None
            if model is not None and model.started:  # the swing's cost from the model
                def cheap(reversed_bank):
                    return model.cheap_reversal(reversed_bank, self._max_swing)
            sigma = self.lateral.sample(t, math.acos(cos_sigma), offset, v, frozen, cheap)
            reversals = self.lateral.reversals
            sign = self.lateral.sign
            reversed_now = self.lateral.last_reversal == t and reversals > 0
        if model is not None:  # the way round, within what the actuator turns (2.)
            sigma, _e, direction = model.plan(sigma, cos_sigma, reversed_now, sign)
            self._bank_held = (sigma, direction)
            self._law_held = (g0, cos_sigma, nu)
        self._held = (t, x1, energy, r, self._target - u.downrange)
        u_out = (U_RAW_LIMIT if u_raw > U_RAW_LIMIT else -U_RAW_LIMIT if u_raw < -U_RAW_LIMIT
                 else u_raw)  # as the C model; a NaN stays NaN, refused as ever
        return GuidanceOutputs(sigma, cos_sigma, u_out, d_ref, dd_ref, ddd_ref, x1,
                               dd_ref + obs.x2_hat, obs.x1_hat, obs.x2_hat, rate, k, energy,
                               offset, corridor, reversals)

    def explain(self, t: float, u: GuidanceInputs, out: GuidanceOutputs,
                starts: GuidanceInputs, names=GuidanceOutputs._fields) -> str | None:
        """None if the outputs `out` of the sample (t, u) among names are numbers they may
        be, else the message that names the input at fault: each input put back alone to
        its value in starts (the FMU's start values: the nominal entry state); those that
        alone make every output a number are at fault (all inputs are named if none does)."""
        if names is GuidanceOutputs._fields and math.isfinite(sum(out)):
            return None  # (one pass for the common case: all finite)
        if all(number_ok(n, getattr(out, n)) for n in names if n in GuidanceOutputs._fields):
            return None
        bad = [f"{n} = {x}" for n, x in zip(out._fields, out) if not number_ok(n, x)]
        nan_in = [f"{n} = {x}" for n, x in zip(u._fields, u) if not math.isfinite(x)]
        if nan_in:
            return f"non-finite input at t = {t} s: {', '.join(nan_in)}"
        fault = []
        for name in u._fields:
            trial = self.sample(t, u._replace(**{name: getattr(starts, name)}))
            if all(number_ok(n, x) for n, x in zip(trial._fields, trial)):
                fault.append(f"{name} = {getattr(u, name)}")
        self.sample(t, u)  # the sample held for the step, as it was
        named = ", ".join(fault or [f"{n} = {x}" for n, x in zip(u._fields, u)])
        return (f"non-finite output at t = {t} s: {', '.join(bad)}: "
                + ("input " + named + " is" if len(fault) == 1 else "inputs " + named + " are")
                + " out of the guidance's range")

    def step(self, h: float) -> None:
        """Advance over [t, t + h] from the last sample (its x1 and ranges held)."""
        t, x1, energy, r, range_to_go = self._held
        model = self.bank_model
        if model is None:
            self.observer.step(x1, h)
        else:  # the model over the step; the observer told the saturation (4.)
            model.hold(*self._bank_held)
            mean = model.step(h)
            g0, u, nu = self._law_held
            d = g0 * u - nu
            if self._feed:
                d += self._feed * g0 * (mean - u)
            self.observer.step(x1, h, d)
        if self.range_update is not None:
            ref_togo = (self._ref_energy.range_to_trigger(energy, r, self._model.mu)
                        if self._energy else time_range_to_go(self._ref, t))
            self.range_update.step(ref_togo, range_to_go, h)

    @property
    def diverged(self) -> bool:
        """True once the observer's state is beyond what estimation can give."""
        return self.observer.diverged


__all__ = ["GuidanceComputer", "GuidanceInputs", "GuidanceOutputs", "GuidanceSettings",
           "MAY_BE_INFINITE", "input_problem", "number_ok"]
