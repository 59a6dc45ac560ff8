"""FMI 3.0 co-simulation FMUs as master components, through fmpy's FMU3Slave.

open_component(name, path) (cosim/components/factory.py) returns an Fmu3Component when the FMU is
FMI 3.0 co-simulation, so every caller takes either version and mixed 2.0/3.0 loops. The same Component interface and call order (see component.py); FMI 3.0
names: Float64 for Real, Int32 for Integer (every other type through its own functions:
cosim/components/variables.py). Co-simulation without event mode: after
fmi3ExitInitializationMode the instance is in step mode.
"""

from __future__ import annotations

import ctypes
from pathlib import Path
from typing import Mapping

from .fmi2 import _LOG_IDS, _LOG_SINKS, FmuComponent, _Inputs
from ..errors import ComponentError, FmuLoadError
from fmpy.fmi3 import fmi3LogMessageCallback
from fmpy.fmi3 import (FMU3Slave, fmi3Boolean, fmi3Float64, fmi3Int32,
                       fmi3IntermediateUpdateCallback, fmi3ValueReference)

_LOGGER3 = []


def _process_logger3():
    """One process-wide fmi3LogMessageCallback, filing messages by instanceEnvironment."""
    if not _LOGGER3:

        def dispatch(env, status, category, message):
            sink = _LOG_SINKS.get(env or 0)
            if sink is not None:
                sink.append((int(status), message.decode("utf-8", "replace") if message else ""))

        _LOGGER3.append(fmi3LogMessageCallback(dispatch))
    return _LOGGER3[0]


class Fmu3Component(FmuComponent):
    """An FMI 3.0 co-simulation FMU through fmpy's FMU3Slave (see FmuComponent)."""

    api = "fmi3"

    _BASIC = ("Float64", "Int32", "Boolean")  # the fast path's (one raw call per group)

    def __init__(self, name: str, path: str | Path, unzip_dir: str | Path | None = None):
        self._open(name, path, unzip_dir, "3.0")
        self._raw = {n: getattr(self._fmu, n) for n in ("fmi3GetFloat64", "fmi3GetInt32",
                                                        "fmi3GetBoolean", "fmi3SetFloat64",
                                                        "fmi3DoStep")}
        self._vr_type, self._real_type = fmi3ValueReference, fmi3Float64
        self._flags = (fmi3Boolean(), fmi3Boolean(), fmi3Boolean(), fmi3Float64())
        self._flag_refs = tuple(ctypes.byref(f) for f in self._flags)
        self._initialized = False
        self._stopped = False
        self._wire_outputs()

    def _wire_outputs(self) -> None:
        self.__dict__.pop("get_outputs", None)
        self._groups = []
        if not self.basic_outputs:
            self._read_all_types()
            return
        ctypes_of = {"Float64": fmi3Float64, "Int32": fmi3Int32, "Boolean": fmi3Boolean}
        for f in self._BASIC:
            vrs = [p.vr for p in self.ports if p.type == f]
            if vrs:
                self._groups.append((self._raw[f"fmi3Get{f}"],
                                     (fmi3ValueReference * len(vrs))(*vrs),
                                     (ctypes_of[f] * len(vrs))(), len(vrs), f == "Float64"))

    def _make_instance(self) -> None:
        md = self.model_description
        self._fmu = fmu = FMU3Slave(guid=md.guid, unzipDirectory=self._unzip_dir,
                                    modelIdentifier=md.coSimulation.modelIdentifier,
                                    instanceName=self.name)
        self._log_id = next(_LOG_IDS)
        _LOG_SINKS[self._log_id] = self.messages
        self._logger = _process_logger3()
        self._no_update = fmi3IntermediateUpdateCallback()
        resources = str(Path(self._unzip_dir) / "resources") + "/"
        fmu.component = fmu.fmi3InstantiateCoSimulation(
            self.name.encode(), md.guid.encode(), resources.encode(), fmi3Boolean(False),
            fmi3Boolean(True), fmi3Boolean(False), fmi3Boolean(False),
            (fmi3ValueReference * 0)(), 0, self._log_id, self._logger, self._no_update)
        if not fmu.component:
            _LOG_SINKS.pop(self._log_id, None)
            raise FmuLoadError(f"{self.name}: could not instantiate {self.path}"
                               + self._message_tail())
        self._component = fmu.component

    def initialize(self, start_time: float, parameters: Mapping[str, object]) -> None:
        self.check_parameters(parameters)
        structural, parameters = self._split_structural(parameters)
        self._configure_instance(structural)
        fmu = self._fmu
        step = "fmi3EnterInitializationMode"
        try:
            fmu.enterInitializationMode(startTime=start_time)
            for key, value in parameters.items():
                self._set_value(self.variables[key], value)
            step = "fmi3ExitInitializationMode"
            fmu.exitInitializationMode()
        except ComponentError:
            raise
        except Exception as exc:
            raise self._fail(step, exc) from None
        self.messages.clear()
        self._initialized = True
        self._stopped = False
        self._input_values = {}

    def _fast_handles(self, vrs):
        n = len(vrs)
        return (self._vr_type * n)(*vrs), n, (self._real_type * n)()

    def set_inputs(self, handles, values) -> None:
        if self._stopped:
            return  # it asked to end the simulation: no more inputs or steps
        if isinstance(handles, _Inputs):
            self._set_any(handles, values)
            return
        vrs, n, buf = handles
        buf[:] = values
        status = self._raw["fmi3SetFloat64"](self._component, vrs, n, buf, n)
        if status > 1:
            raise self._fail("fmi3SetFloat64", status)

    def get_outputs(self) -> list[float]:
        out = []
        comp = self._component
        for getter, vrs, vals, n, is_real in self._groups:
            status = getter(comp, vrs, n, vals, n)
            if status > 1:
                raise self._fail("fmi3Get", status)
            out += vals[:] if is_real else map(float, vals)
        return out

    def do_step(self, t: float, h: float) -> float | None:
        e, term, early, last = self._flag_refs
        status = self._raw["fmi3DoStep"](self._component, t, h, True, e, term, early, last)
        # FMI 3.0's own stop: terminateSimulation (with OK, warning or discard), the state
        # at lastSuccessfulTime
        if self._flags[1].value and status <= 2:
            self._stopped = True
            self.messages.clear()
            reached = float(self._flags[3].value)
            return reached if t <= reached <= t + h else t + h  # (one that does not say)
        if status > 1:
            raise self._fail(f"fmi3DoStep(t={t:g}, h={h:g})", status)
        if self._flags[0].value or self._flags[2].value:  # no event mode, no early return
            raise ComponentError(self.name, f"fmi3DoStep(t={t:g}, h={h:g})", 3,
                                 ["the FMU asked for event handling or returned early, which "
                                  "this master does not do"])
        return None



__all__ = ["Fmu3Component"]
