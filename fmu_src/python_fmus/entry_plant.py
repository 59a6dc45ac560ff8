"""EntryPlant: the Mars entry vehicle as an FMI 2.0 co-simulation slave (template).

The build (fmu_src/python_fmus/build.py) copies this file into the FMU with @BUNDLE@ replaced by the
name of the FMU's own numerics package (the `plant` package plus interface and support
modules, renamed so that no other FMU in the same interpreter can shadow it).

Timing: the bank_angle input is held over each step [t, t + h]; the outputs after a step
describe the state at t + h, or at the event once the flight has ended inside the step.
Before the first step, bank_angle_flown is the bank_angle input as set (the actuator starts
at rest on the first command).
"""

import math
from importlib import import_module

from pythonfmu import Fmi2Slave

_PACKAGE = "@BUNDLE@"
numerics = import_module(_PACKAGE)
support = import_module(_PACKAGE + ".support")
interface = import_module(_PACKAGE + ".interface")

_PARAMETERS = [v.name for v in interface.PLANT_VARIABLES if v.causality == "parameter"]


class EntryPlant(Fmi2Slave):
    author = "entry-cosim"
    description = ("Point-mass Mars entry vehicle over a non-rotating planet with an "
                   "exponential atmosphere and multiplicative dispersions; RK4 with events")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        support.register_table(self, interface.PLANT_VARIABLES)
        support.install_fast_access(self)
        self._start_time = 0.0
        self._flight = None
        self._error = None
        self._fast_get_real = self.get_real

    @property
    def bank_angle(self):
        return self._bank_command

    @bank_angle.setter
    def bank_angle(self, value):
        self._bank_command = value
        flight = self.__dict__.get("_flight")
        if flight is not None and flight.hold_bank(value):
            self.bank_angle_flown = flight.bank_flown

    def _get_real_initializing(self, vrs):
        self._publish_entry_state()
        return self._fast_get_real(vrs)

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._start_time = start_time

    def enter_initialization_mode(self):
        self.get_real = self._get_real_initializing  # until fmi2ExitInitializationMode

    def _publish_entry_state(self):
        """Outputs are calculated initial unknowns: read in initialization mode (libcosim
        propagates them before fmi2ExitInitializationMode) they describe the entry state of
        the parameters set so far, or stay as they are while those are invalid."""
        try:
            params = self._parameters()
            if not params.problems():
                self._flight = numerics.EntryFlight(params, self._start_time)
                self._flight.hold_bank(self.bank_angle)
                self._publish()
        except Exception:  # checked and reported at fmi2ExitInitializationMode
            pass

    def _parameters(self):
        return numerics.PlantParameters(**{n: float(getattr(self, n)) for n in _PARAMETERS})

    def exit_initialization_mode(self):
        self.get_real = self._fast_get_real  # the hot path: no initialization check
        try:
            params = self._parameters()
            problems = params.problems()
            if problems:
                self._error = "invalid parameters: " + "; ".join(problems)
                support.report(self, self._error)
                return
            self._flight = numerics.EntryFlight(params, self._start_time)
            self._flight.hold_bank(self.bank_angle)
            self._publish()
        except Exception:
            self._error = "initialization failed"
            support.report_exception(self, "exit_initialization_mode")

    def do_step(self, current_time, step_size):
        if self._error is not None:
            support.report(self, f"cannot step: {self._error}")
            return False
        try:
            if not math.isfinite(self.bank_angle):
                support.report(self, f"non-finite input at t = {current_time} s: "
                                     f"bank_angle = {self.bank_angle}")
                return False
            self._flight.advance(current_time + step_size, self.bank_angle)
            self._publish()
            return True
        except Exception:
            support.report_exception(self, f"do_step at t = {current_time} s")
            return False

    def _publish(self):
        # the keys of outputs() are exactly the output names (a test checks it)
        self.__dict__.update(self._flight.outputs())
