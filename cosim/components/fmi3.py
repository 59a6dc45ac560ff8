"""The FMI 3.0 part of an FMU component: how an FMI 3.0 instance is made, configured,
initialized, read, written and stepped (fmpy's FMU3Slave / FMU3Model underneath).

cosim/components/fmu.py's FmuComponent is given this part when its modelDescription says FMI
3.0, so every caller takes either version and loops mix them. FMI 3.0 names: Float64 for
Real, Int32 for Integer (every other type through its own functions:
cosim/components/variables.py). Co-simulation without event mode: after
fmi3ExitInitializationMode the instance is in step mode.
"""

from __future__ import annotations

import ctypes
from pathlib import Path

from fmpy.fmi3 import (FMU3Model, FMU3Slave, fmi3Boolean, fmi3Float64, fmi3Int32,
                       fmi3IntermediateUpdateCallback, fmi3LogMessageCallback,
                       fmi3ValueReference)

from ..errors import ComponentError
from . import messages
from .binary import hot_functions

_LOGGER = []


def process_logger():
    """The process's one fmi3LogMessageCallback (see cosim/components/messages.py)."""
    if not _LOGGER:

        def dispatch(env, status, category, message):
            messages.deliver(env, status, message)

        _LOGGER.append(fmi3LogMessageCallback(dispatch))
    return _LOGGER[0]


class _NoInstance(Exception):
    pass


class Fmi3:
    """FMI 3.0: the functions' prefix, its scalar types, instantiation and stepping."""

    version, api = "3.0", "fmi3"
    BASIC = ("Float64", "Int32", "Boolean")  # the fast path's (one raw call per group)
    FAST_INPUT = "Float64"
    CTYPES = {"Float64": fmi3Float64, "Int32": fmi3Int32, "Boolean": fmi3Boolean}
    vr_type, real_type = fmi3ValueReference, fmi3Float64
    HOT = {"Float64": "fmi3GetFloat64", "Int32": "fmi3GetInt32", "Boolean": "fmi3GetBoolean",
           "set_real": "fmi3SetFloat64", "do_step": "fmi3DoStep"}
    UPDATE = "fmi3UpdateDiscreteStates"

    def instantiate(self, name: str, md, unzip_dir: str, env: int, model_exchange: bool):
        """fmpy's FMU3Slave or FMU3Model, instantiated with the process logger filing its
        messages under env."""
        resources = (str(Path(unzip_dir) / "resources") + "/").encode()
        self.logger = process_logger()
        if model_exchange:
            fmu = FMU3Model(guid=md.guid, unzipDirectory=unzip_dir,
                            modelIdentifier=md.modelExchange.modelIdentifier,
                            instanceName=name)
            fmu.component = fmu.fmi3InstantiateModelExchange(
                name.encode(), md.guid.encode(), resources, fmi3Boolean(False),
                fmi3Boolean(True), env, self.logger)
        else:
            fmu = FMU3Slave(guid=md.guid, unzipDirectory=unzip_dir,
                            modelIdentifier=md.coSimulation.modelIdentifier,
                            instanceName=name)
            self.no_update = fmi3IntermediateUpdateCallback()
            fmu.component = fmu.fmi3InstantiateCoSimulation(
                name.encode(), md.guid.encode(), resources, fmi3Boolean(False),
                fmi3Boolean(True), fmi3Boolean(False), fmi3Boolean(False),
                (fmi3ValueReference * 0)(), 0, env, self.logger, self.no_update)
        if not fmu.component:
            raise _NoInstance("it returned no instance")
        return fmu

    def initialization(self, fmu, start_time: float, tolerance: float | None):
        return [("fmi3EnterInitializationMode",
                 lambda: fmu.enterInitializationMode(tolerance=tolerance,
                                                     startTime=start_time))]

    def configuration(self, fmu, structural, set_value):
        """FMI 3.0 Configuration Mode: the calls that set the structural parameters before
        initialization, named for messages."""
        def set_all():
            for key, value in structural.items():
                set_value(key, value)
        return [("fmi3EnterConfigurationMode", fmu.enterConfigurationMode),
                ("fmi3EnterConfigurationMode", set_all),
                ("fmi3ExitConfigurationMode", fmu.exitConfigurationMode)]

    def update_discrete_states(self, fmu):
        return fmu.updateDiscreteStates()

    def state_counts(self, fmu, md) -> tuple[int, int]:
        """(continuous states, event indicators) from the instance (an array state counts
        its elements, sized by the structural parameters)."""
        return fmu.getNumberOfContinuousStates(), fmu.getNumberOfEventIndicators()

    # -- the hot path ---------------------------------------------------------------------

    def hot_functions(self, fmu, roles) -> dict:
        """The functions of these roles (HOT's keys), GIL kept (cosim/components/binary.py)."""
        return hot_functions(fmu, {r: self.HOT[r] for r in roles}, typed=("do_step",))

    def array_call(self, raw, instance):
        """f(vrs, n, values) -> status for a get/set function (FMI 3.0 takes nValues too)."""
        def call(vrs, n, values):
            return raw(instance, vrs, n, values, n)
        return call

    def co_simulation_step(self, component, raw):
        """do_step(t, h): None, or the time reached when the FMU ends the simulation (FMI
        3.0's own stop: terminateSimulation with OK, warning or discard, the state at
        lastSuccessfulTime)."""
        instance = component.native_handle().instance
        flags = (fmi3Boolean(), fmi3Boolean(), fmi3Boolean(), fmi3Float64())
        e, term, early, last = (ctypes.byref(f) for f in flags)

        def do_step(t: float, h: float) -> float | None:
            status = raw(instance, t, h, True, e, term, early, last)
            if flags[1].value and status <= 2:
                component.mark_stopped()
                component.messages.clear()
                reached = float(flags[3].value)
                return reached if t <= reached <= t + h else t + h  # (one that does not say)
            if status > 1:
                raise component.failure(f"fmi3DoStep(t={t:g}, h={h:g})", status)
            if flags[0].value or flags[2].value:  # no event mode, no early return
                raise ComponentError(component.name, f"fmi3DoStep(t={t:g}, h={h:g})", 3,
                                     ["the FMU asked for event handling or returned early, "
                                      "which this master does not do"])
            return None
        return do_step

    def status(self, fmu, instance, kind: str, status_kind: int):
        """FMI 3.0 has no status getters: None."""
        return None


__all__ = ["Fmi3", "process_logger"]
