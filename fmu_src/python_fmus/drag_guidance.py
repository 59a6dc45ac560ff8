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
from operator import attrgetter
from pathlib import Path

from pythonfmu import Fmi2Slave

_PACKAGE = "@BUNDLE@"
numerics = import_module(_PACKAGE)
support = import_module(_PACKAGE + ".support")
modes = import_module(_PACKAGE + ".modes")
parameters = import_module(_PACKAGE + ".parameters")
computer = import_module(_PACKAGE + ".computer")
interface = import_module(_PACKAGE + ".interface")

# the guidance computer's inputs and outputs are the FMU's (tests/controller/test_computer_spec.py)
_READ_INPUTS = attrgetter(*computer.GuidanceInputs._fields)
_READ_OUTPUTS = attrgetter(*computer.GuidanceOutputs._fields)
_OUTPUT_NAMES = computer.GuidanceOutputs._fields
_START = {v.name: v.start for v in interface.GUIDANCE_VARIABLES}
_STARTS = computer.GuidanceInputs._make(_START[n] for n in computer.GuidanceInputs._fields)
_PARAMETERS = [v.name for v in interface.GUIDANCE_VARIABLES if v.causality == "parameter"]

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
                   "observer of the drag rate, and optional lateral logic (bank reversals)")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        support.register_table(self, interface.GUIDANCE_VARIABLES)
        self._output_vrs = {vr for vr, v in self.vars.items() if v.name in _OUTPUT_NAMES}
        self._asks_outputs = {}  # value-reference request -> does it include an output?
        support.install_fast_access(self)
        self._get_real, self._set_real = self.get_real, self.set_real
        self._get_integer = self.get_integer
        del self.get_real, self.set_real, self.get_integer  # the methods below wrap them
        self._time = 0.0
        self._ready = False
        self._initializing = False
        self._stepped = False
        self._dirty = True
        self._error = None

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._time = start_time

    def enter_initialization_mode(self):
        self._initializing = True

    def _initial_outputs(self):
        """In Initialization Mode: the outputs an importer may read before it sets any input,
        from the inputs' current values (their start values: the entry interface) and the
        parameters set so far, by a provisional computer (the guidance's own is made at the
        exit); nothing when a parameter is refused (the exit says why)."""
        values = {n: getattr(self, n) for n in _PARAMETERS}
        if parameters.problems({n: float(x) if isinstance(x, (int, float)) else x
                                for n, x in values.items() if n in parameters.NAMES}):
            return
        provisional = computer.GuidanceComputer(
            computer.GuidanceSettings.from_parameters(values), *_reference(self.resources))
        out = provisional.sample(self._time, computer.GuidanceInputs._make(_READ_INPUTS(self)))
        for name, value in zip(_OUTPUT_NAMES, out):
            setattr(self, name, value)

    def exit_initialization_mode(self):
        self._initializing = self._stepped = False  # (a reset run starts here again)
        try:
            values = {n: getattr(self, n) for n in _PARAMETERS}
            problems = parameters.problems(
                {n: float(x) if isinstance(x, (int, float)) else x for n, x in values.items()
                 if n in parameters.NAMES})
            if problems:
                self._error = "invalid parameters: " + "; ".join(problems)
                support.report(self, self._error)
                return
            self._computer = computer.GuidanceComputer(
                computer.GuidanceSettings.from_parameters(values), *_reference(self.resources))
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
        elif self._initializing and not self._output_vrs.isdisjoint(vrs):
            self._initial_outputs()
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

    def get_integer(self, vrs):
        if self._dirty and self._ready:  # bank_reversals: computed with the other outputs
            self._update_outputs()
        elif self._initializing:
            self._initial_outputs()
        return self._get_integer(vrs)

    def _non_finite_outputs(self, names=_OUTPUT_NAMES, inputs=None):
        """None if the outputs among names are numbers, else why (GuidanceComputer.explain:
        the message names the input at fault, as the C guidance's model_explain_outputs)."""
        if inputs is None:
            inputs = computer.GuidanceInputs._make(_READ_INPUTS(self))
        return self._computer.explain(self._time, inputs,
                                      computer.GuidanceOutputs._make(_READ_OUTPUTS(self)),
                                      _STARTS, names)

    def _update_outputs(self):
        """The guidance sample at the current time and inputs (direct feedthrough)."""
        self._dirty = False
        out = self._computer.sample(self._time, computer.GuidanceInputs._make(_READ_INPUTS(self)))
        for name, value in zip(_OUTPUT_NAMES, out):
            setattr(self, name, value)

    def do_step(self, current_time, step_size):
        if self._error is not None:
            support.report(self, f"cannot step: {self._error}")
            return False
        try:
            inputs = computer.GuidanceInputs._make(_READ_INPUTS(self))
            if not self._stepped and not any(inputs):
                # every input 0.0 at the first step: a master that has not set them yet
                # (fmpy's simulate_ssp starts every connector at 0); this sample takes their
                # start values (as the C guidance's model_do_step)
                for name, value in zip(computer.GuidanceInputs._fields, _STARTS):
                    setattr(self, name, value)
                inputs, self._dirty = _STARTS, True
                support.report(self, f"every input is 0.0 at the first step (t = "
                                     f"{current_time} s): not set by the importer; this step "
                                     "uses their start values (the entry interface)",
                               support.Fmi2Status.warning)
            problem = computer.input_problem(current_time, inputs)
            if problem:
                support.report(self, problem)
                return False
            if self._dirty:
                self._update_outputs()
            fault = self._non_finite_outputs(inputs=inputs)
            if fault:
                support.report(self, fault)
                return False
            self._computer.step(step_size)
            if self._computer.diverged:
                support.report(self, f"observer diverged at t = {current_time} s "
                                     f"(step {step_size} s, {self.observer_discretization})")
                return False
            self._time = current_time + step_size
            self._dirty = self._stepped = True
            return True
        except Exception:
            support.report_exception(self, f"do_step at t = {current_time} s")
            return False
