"""DragGuidance: the drag-tracking guidance law and high-gain observer as an FMI 2.0
co-simulation slave (template; the build replaces @BUNDLE@, see entry_plant.py).

Timing (a sampled-data guidance computer with period h = the communication step):
  * The outputs at time t_k are a direct feedthrough of the inputs at t_k: after the importer
    sets the inputs, getReal returns the command u_k = law(inputs(t_k), xh(t_k), D*(t_k)).
  * do_step(t_k, h) advances the observer over [t_k, t_k + h] with the sample x1(t_k) held.
So a master that sets the plant's outputs at t_k and then reads bank_angle gets a zero-delay
loop; one that reads all outputs before setting any input (Jacobi) gets a command computed
from the inputs of the previous step.
"""

import math
from importlib import import_module
from pathlib import Path

from pythonfmu import Fmi2Slave

_PACKAGE = "@BUNDLE@"
numerics = import_module(_PACKAGE)
support = import_module(_PACKAGE + ".support")
modes = import_module(_PACKAGE + ".modes")
interface = import_module(_PACKAGE + ".interface")

_INPUTS = [v.name for v in interface.GUIDANCE_VARIABLES if v.causality == "input"]
_OUTPUTS = {v.name for v in interface.GUIDANCE_VARIABLES if v.causality == "output"}
_REAL_OUTPUTS = [v.name for v in interface.GUIDANCE_VARIABLES
                 if v.causality == "output" and v.kind == "Real"]
_STARTS = {v.name: v.start for v in interface.GUIDANCE_VARIABLES}
# may be -inf/+inf (never NaN): the cosine before saturation when the law has no control
# authority (no drag and lift measured), the command then saturated (fmu_src/native.py)
_MAY_BE_INFINITE = {"bank_cos_unsaturated"}


def _number_ok(name, x):
    return math.isfinite(x) or (math.isinf(x) and name in _MAY_BE_INFINITE)
_GAINS = ("eps0", "a", "b", "l1", "l2", "eps")
_REFERENCES = {}  # (time profile, energy profile) by file, loaded once per process


def _reference(resources):
    """The reference table of *this* instance's resources folder. (Not the module's own
    __file__: the module may have been imported from another extraction of this FMU, since
    all pythonfmu FMUs of a process share one sys.modules.)"""
    path = Path(resources) / _PACKAGE / "data" / numerics.DATA_FILE.name
    if path not in _REFERENCES:
        profile = numerics.ReferenceProfile.load(path)
        _REFERENCES[path] = (profile, modes.EnergyReference(profile))
    return _REFERENCES[path]


class DragGuidance(Fmi2Slave):
    author = "entry-cosim"
    description = ("ISS drag-tracking entry guidance (bank-angle magnitude) with a high-gain "
                   "observer of the drag rate")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        support.register_table(self, interface.GUIDANCE_VARIABLES)
        self._output_vrs = {vr for vr, v in self.vars.items() if v.name in _OUTPUTS}
        self._asks_outputs = {}  # value-reference request -> does it include an output?
        support.install_fast_access(self)
        self._get_real, self._set_real = self.get_real, self.set_real
        del self.get_real, self.set_real  # the methods below wrap them
        self._time = 0.0
        self._ready = False
        self._dirty = True
        self._error = None

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._time = start_time

    def exit_initialization_mode(self):
        try:
            problems = []
            gains = numerics.GuidanceGains(**{n: float(getattr(self, n)) for n in _GAINS})
            problems += gains.problems()
            for name in ("scale_height", "mu"):
                value = float(getattr(self, name))
                if not (math.isfinite(value) and value > 0.0):
                    problems.append(f"{name} = {value}: must be a finite number > 0")
            window = float(self.drag_average_period)
            if not (math.isfinite(window) and window >= 0.0):
                problems.append(f"drag_average_period = {window}: must be a finite number >= 0")
            if self.drag_rate_source not in interface.DRAG_RATE_SOURCES:
                problems.append(f"drag_rate_source = {self.drag_rate_source!r}: must be one of "
                                + ", ".join(interface.DRAG_RATE_SOURCES))
            if self.observer_discretization not in numerics.DISCRETIZATIONS:
                problems.append(f"observer_discretization = {self.observer_discretization!r}: "
                                "must be one of " + ", ".join(numerics.DISCRETIZATIONS))
            if self.indexing not in modes.INDEXINGS:
                problems.append(f"indexing = {self.indexing!r}: must be one of "
                                + ", ".join(modes.INDEXINGS))
            update = modes.RangeUpdateSettings(float(self.range_update_time_constant),
                                               float(self.range_update_freeze_range))
            problems += update.problems()
            if problems:
                self._error = "invalid parameters: " + "; ".join(problems)
                support.report(self, self._error)
                return
            self._gains = gains
            self._model = numerics.GuidanceModel(float(self.scale_height), float(self.mu))
            self._measured = self.drag_rate_source == "measured"
            self._window = float(self.drag_average_period)
            self._observer = numerics.HighGainObserver(
                gains.a, gains.b, gains.eps0, gains.l1, gains.l2, gains.eps,
                self.observer_discretization)
            self._ref, self._ref_energy = _reference(self.resources)
            self._energy = self.indexing == "energy"
            self._update = modes.RangeUpdate(update) if self.range_update else None
            self._ready = True
            self._dirty = True
        except Exception:
            self._error = "initialization failed"
            support.report_exception(self, "exit_initialization_mode")

    def set_real(self, vrs, values):
        self._set_real(vrs, values)
        self._dirty = True

    def get_real(self, vrs):
        if self._dirty and self._ready:
            key = tuple(vrs)
            wants_outputs = self._asks_outputs.get(key)
            if wants_outputs is None:
                wants_outputs = self._asks_outputs[key] = not self._output_vrs.isdisjoint(key)
            if wants_outputs:
                self._update_outputs()
        values = self._get_real(vrs)
        if self._ready and not math.isfinite(sum(values)):
            # A get cannot be refused here: pythonfmu 0.7 turns an exception raised in get_real
            # into fmi2Fatal, and that path corrupts the host process (a segfault after a few
            # such calls, measured). So the values go out with the reason logged as an error,
            # and the next do_step is refused (discard) with the same message.
            fault = self._non_finite_outputs(
                [self.vars[vr].name for vr, x in zip(vrs, values) if not math.isfinite(x)])
            if fault:
                support.report(self, fault)
        return values

    def _non_finite_outputs(self, names=_REAL_OUTPUTS):
        """None if the outputs among names are finite, else the message that names the input
        at fault (the C guidance's model_explain_outputs): each finite input is put back to
        its start value alone; those that alone make the outputs finite are at fault."""
        if all(n not in _OUTPUTS or _number_ok(n, getattr(self, n)) for n in names):
            return None
        bad = [f"{n} = {getattr(self, n)}" for n in _REAL_OUTPUTS
               if not _number_ok(n, getattr(self, n))]
        nan_in = support.non_finite(self, _INPUTS)
        if nan_in:
            return f"non-finite input at t = {self._time} s: {', '.join(nan_in)}"
        fault = []
        for name in _INPUTS:
            keep = getattr(self, name)
            setattr(self, name, _STARTS[name])
            self._update_outputs()
            setattr(self, name, keep)
            if all(_number_ok(n, getattr(self, n)) for n in _REAL_OUTPUTS):
                fault.append(f"{name} = {keep}")
        self._update_outputs()
        named = ", ".join(fault or [f"{n} = {getattr(self, n)}" for n in _INPUTS])
        return (f"non-finite output at t = {self._time} s: {', '.join(bad)}: "
                + ("input " + named + " is" if len(fault) == 1 else "inputs " + named + " are")
                + " out of the guidance's range")

    def _update_outputs(self):
        """Evaluate the guidance law at the current time and inputs (direct feedthrough)."""
        self._dirty = False
        obs = self._observer
        d_ref = dd_ref = ddd_ref = x1 = rate = energy = math.nan
        k = self._update.scale if self._update is not None else 1.0
        drag, lift = self.drag_accel, self.lift_accel
        try:
            energy = modes.specific_energy(self.velocity, self.radius, self._model.mu)
            if self._window:  # an integrating accelerometer's mean, brought forward to t_k
                if self._energy:  # the nominal drag-rate model (Eq. 9)
                    now_rate, now_ddot = numerics.drag_rate_model(
                        drag, self.velocity, self.flight_path_angle, self.radius,
                        self._model), 0.0
                else:  # the guidance's own estimate D*' + xh2, and D*''
                    _d, dd_t, ddd_t = self._ref.drag(self._time)
                    now_rate, now_ddot = k * dd_t + obs.x2_hat, k * ddd_t
                drag, lift = numerics.window_mean_to_now(drag, lift, now_rate, now_ddot,
                                                         self._window)
            if self._energy:
                d_e = self._ref_energy.drag(energy)
                d_ref, dd_ref, _ = modes.energy_reference_terms(
                    d_e, drag, 0.0, self.velocity, self.flight_path_angle,
                    self.radius, self._model.mu)
            else:
                d_ref, dd_ref, ddd_ref = self._ref.drag(self._time)
            d_ref, dd_ref = k * d_ref, k * dd_ref
            x1 = drag - d_ref
            rate = self.drag_rate if self._measured else dd_ref + obs.x2_hat
            if self._energy:  # D*_eff'' needs the drag rate the law uses (modes.py, E5)
                ddd_ref = k * modes.energy_reference_terms(
                    d_e, drag, rate, self.velocity, self.flight_path_angle,
                    self.radius, self._model.mu)[2]
            elif k != 1.0:
                ddd_ref = k * ddd_ref
            f, g0 = numerics.drag_dynamics(drag, lift, self.velocity,
                                           self.flight_path_angle, self.radius, self._model)
            cmd = numerics.guidance_law(f, g0, ddd_ref, x1, rate - dd_ref, self._gains)
            u_raw, u, sigma = cmd.u_raw, cmd.u, cmd.bank_angle
        except (ZeroDivisionError, ValueError):
            u_raw = u = sigma = math.nan
        self._energy_now = energy
        self.bank_angle = sigma
        self.bank_cos = u
        self.bank_cos_unsaturated = u_raw
        self.drag_ref = d_ref
        self.drag_rate_ref = dd_ref
        self.drag_ddot_ref = ddd_ref
        self.drag_error = x1
        self.drag_rate_estimate = dd_ref + obs.x2_hat
        self.drag_error_estimate = obs.x1_hat
        self.drag_rate_error_estimate = obs.x2_hat
        self.drag_rate_used = rate
        self.range_scale = k
        self.specific_energy = energy

    def do_step(self, current_time, step_size):
        if self._error is not None:
            support.report(self, f"cannot step: {self._error}")
            return False
        try:
            bad = support.non_finite(self, _INPUTS)
            if bad:
                support.report(self, f"non-finite input at t = {current_time} s: {', '.join(bad)}")
                return False
            for name in ("velocity", "radius"):
                if getattr(self, name) <= 0.0:
                    support.report(self, f"input {name} = {getattr(self, name)} at "
                                         f"t = {current_time} s: must be > 0")
                    return False
            if self._dirty:
                self._update_outputs()
            fault = self._non_finite_outputs()
            if fault:
                support.report(self, fault)
                return False
            self._observer.step(self.drag_error, step_size)
            if self._update is not None:
                ref_togo = (self._ref_energy.range_to_trigger(self._energy_now, self.radius,
                                                              self._model.mu)
                            if self._energy else modes.time_range_to_go(self._ref, self._time))
                self._update.step(ref_togo, float(self.target_downrange) - self.downrange,
                                  step_size)
            if self._observer.diverged:
                support.report(self, f"observer diverged at t = {current_time} s "
                                     f"(step {step_size} s, {self.observer_discretization})")
                return False
            self._time = current_time + step_size
            self._dirty = True
            return True
        except Exception:
            support.report_exception(self, f"do_step at t = {current_time} s")
            return False
