"""The FMI 2.0 part of an FMU component: how an FMI 2.0 instance is made, initialized, read,
written and stepped (fmpy's FMU2Slave / FMU2Model underneath).

cosim/components/fmu.py's FmuComponent is given this part when its modelDescription says FMI
2.0; the interface part (co-simulation or Model Exchange) is the other. Nothing here keeps
state of a run: the part holds the callbacks that must live as long as the instance.
"""

from __future__ import annotations

from ctypes import byref, c_int, c_void_p
from functools import partial

from fmpy import calloc, free
from fmpy.fmi2 import (FMU2Model, FMU2Slave, fmi2Boolean, fmi2CallbackAllocateMemoryTYPE,
                       fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                       fmi2CallbackLoggerTYPE, fmi2Integer, fmi2Real, fmi2ValueReference)
from fmpy.logging import addLoggerProxy

from . import messages
from .binary import hot_functions

_LOGGER = []


def process_logger():
    """The process's one fmi2CallbackLogger (see cosim/components/messages.py)."""
    if not _LOGGER:

        def dispatch(env, instance, status, category, message):
            messages.deliver(env, status, message)

        _LOGGER.append(fmi2CallbackLoggerTYPE(dispatch))  # lives as long as the process
    return _LOGGER[0]


class Fmi2:
    """FMI 2.0: the functions' prefix, its scalar types, instantiation and stepping."""

    version, api = "2.0", "fmi2"
    # the project's own kinds, exchanged through the fast path (one raw call per kind)
    BASIC = ("Real", "Integer", "Boolean")
    FAST_INPUT = "Real"  # the input function of the fast path (one Real scalar per handle)
    CTYPES = {"Real": fmi2Real, "Integer": fmi2Integer, "Boolean": fmi2Boolean}
    vr_type, real_type = fmi2ValueReference, fmi2Real
    # the functions the hot path calls directly, by role
    HOT = {"Real": "fmi2GetReal", "Integer": "fmi2GetInteger", "Boolean": "fmi2GetBoolean",
           "set_real": "fmi2SetReal", "do_step": "fmi2DoStep"}
    UPDATE = "fmi2NewDiscreteStates"

    def instantiate(self, name: str, md, unzip_dir: str, env: int, model_exchange: bool):
        """fmpy's FMU2Slave or FMU2Model, instantiated with the process logger filing its
        messages under env; raises what fmpy raises when the FMU returns no instance."""
        cls, interface = ((FMU2Model, md.modelExchange) if model_exchange
                          else (FMU2Slave, md.coSimulation))
        fmu = cls(guid=md.guid, unzipDirectory=unzip_dir,
                  modelIdentifier=interface.modelIdentifier, instanceName=name)
        cb = fmi2CallbackFunctions()
        cb.logger = process_logger()
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        cb.componentEnvironment = env
        try:
            addLoggerProxy(byref(cb))
        except Exception:  # the proxy only formats printf-style messages
            pass
        self.callbacks = cb  # keep alive as long as the instance
        fmu.instantiate(callbacks=cb, loggingOn=True)
        return fmu

    def initialization(self, fmu, start_time: float, tolerance: float | None):
        """The calls that take an instance into initialization mode, named for messages."""
        return [("fmi2SetupExperiment",
                 lambda: fmu.setupExperiment(tolerance=tolerance, startTime=start_time)),
                ("fmi2EnterInitializationMode", fmu.enterInitializationMode)]

    def configuration(self, fmu, structural, set_value):
        """The calls that set structural parameters before initialization: none in FMI 2.0
        (None: it has no Configuration Mode)."""
        return None

    def update_discrete_states(self, fmu):
        """(more, terminate, nominals changed, values changed, next time defined, next time)."""
        return fmu.newDiscreteStates()

    def state_counts(self, fmu, md) -> tuple[int, int]:
        """(continuous states, event indicators): FMI 2.0's from the modelDescription."""
        return md.numberOfContinuousStates, md.numberOfEventIndicators

    # -- the hot path ---------------------------------------------------------------------

    def hot_functions(self, fmu, roles) -> dict:
        """The functions of these roles (HOT's keys), GIL kept (cosim/components/binary.py)."""
        return hot_functions(fmu, {r: self.HOT[r] for r in roles}, typed=("do_step",))

    def array_call(self, raw, instance: c_void_p):
        """f(vrs, n, values) -> status for a get/set function (n: a c_size_t)."""
        return partial(raw, instance)

    def co_simulation_step(self, component, raw):
        """do_step(t, h) of a co-simulation instance: None, or the time reached when the FMU
        ends the simulation (FMI 2.0's own stop: fmi2Discard with fmi2GetBooleanStatus(
        fmi2Terminated) true and no error logged; any other discard, or an FMU that cannot
        say, is a failed step; pythonfmu FMUs say Terminated after every refused step, with
        the error)."""
        instance, log = component.native_handle().instance, component.messages

        def do_step(t: float, h: float) -> float | None:
            status = raw(instance, t, h, 1)
            if status > 1:
                if status == 2 and not any(s >= 3 for s, _ in log) \
                        and component.fmi_status("Boolean", 3):
                    component.mark_stopped()
                    log.clear()
                    reached = component.fmi_status("Real", 2)  # fmi2LastSuccessfulTime
                    return float(reached) if reached is not None else t + h
                raise component.failure(f"fmi2DoStep(t={t:g}, h={h:g})", status)
            return None
        return do_step

    def status(self, fmu, instance: c_void_p, kind: str, status_kind: int):
        """fmi2Get<kind>Status(status_kind): its value, or None when the FMU does not say."""
        value = (fmi2Boolean if kind == "Boolean" else fmi2Real)()
        f = getattr(fmu.dll, f"fmi2Get{kind}Status", None)
        if f is None:
            return None
        f.restype = c_int
        if f(instance, c_int(status_kind), byref(value)) != 0:
            return None
        return value.value if kind == "Real" else bool(value.value)


__all__ = ["Fmi2", "process_logger"]
