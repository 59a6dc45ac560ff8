"""Model Exchange plants in the compiled loop: the Python side of me_integrator.c.

An FmuMEComponent (FMI 2.0 or 3.0, a native binary) goes into the compiled exchange loop as
a component whose doStep is "integrate from t to t + h": me_integrator.c does what
FmuMEComponent.do_step does (the same calls in the same order, scipy's RK45 written again
in C), through the FMI functions fmpy resolved. Python still instantiates and initializes
the FMU (the initial event iteration included); bind() hands the C integrator the FMU's
functions, load() the integration's state after initialization (states, absolute
tolerances, indicators, next time event, the step the solver proposed), store() gives it
back to the component after the run (so its statistics, a later Python step or a reset see
what C did), and error() turns a failure into the ComponentError the Python path raises.
"""

from __future__ import annotations

import ctypes
import math
from ctypes import POINTER, c_double, c_int32, c_int64, c_void_p

import numpy as np

from ..errors import ComponentError

__all__ = ["EmePlant", "MePlant", "STEP_FAILED"]

# eme_plant.err_where (me_integrator.h) -> what the Python path names in its error
_WHERE = {1: "derivatives at t = {t:g}", 2: "SetTime", 3: "SetContinuousStates",
          4: "GetEventIndicators", 5: "GetContinuousStates", 6: "GetNominals",
          7: "{api}EnterEventMode (t={t:g})", 8: "{update} (t={t:g})",
          9: "{api}EnterContinuousTimeMode (t={t:g})",
          10: "CompletedIntegratorStep (t={t:g})"}
STEP_FAILED = "RK45: Required step size is less than spacing between numbers."


class EmePlant(ctypes.Structure):
    """me_integrator.h's eme_plant."""

    _fields_ = [("fmi", c_int32), ("nx", c_int32), ("nz", c_int32),
                ("completed_needed", c_int32), ("instance", c_void_p),
                ("set_time", c_void_p), ("set_x", c_void_p), ("get_dx", c_void_p),
                ("get_z", c_void_p), ("get_x", c_void_p), ("get_nominal", c_void_p),
                ("enter_event", c_void_p), ("update", c_void_p),
                ("enter_continuous", c_void_p), ("completed", c_void_p),
                ("rtol", c_double), ("event_tol", c_double), ("max_step", c_double),
                ("x", POINTER(c_double)), ("atol", POINTER(c_double)),
                ("z", POINTER(c_double)),
                ("time", c_double), ("next_event", c_double), ("h_try", c_double),
                ("has_next_event", c_int32), ("stopped", c_int32),
                ("rhs", c_int64), ("steps", c_int64), ("state_events", c_int64),
                ("time_events", c_int64),
                ("err_where", c_int32), ("err_status", c_int32), ("err_t", c_double),
                ("work", POINTER(c_double))]


def _names(fmi3: bool) -> dict[str, str]:
    p = "fmi3" if fmi3 else "fmi2"
    return {"set_time": f"{p}SetTime", "set_x": f"{p}SetContinuousStates",
            "get_dx": "fmi3GetContinuousStateDerivatives" if fmi3 else "fmi2GetDerivatives",
            "get_z": f"{p}GetEventIndicators", "get_x": f"{p}GetContinuousStates",
            "get_nominal": f"{p}GetNominalsOfContinuousStates",
            "enter_event": f"{p}EnterEventMode",
            "update": "fmi3UpdateDiscreteStates" if fmi3 else "fmi2NewDiscreteStates",
            "enter_continuous": f"{p}EnterContinuousTimeMode",
            "completed": f"{p}CompletedIntegratorStep"}


class MePlant:
    """One ME component's eme_plant and the arrays it points into (kept for its life)."""

    def __init__(self, nx: int, nz: int, fmi: int, instance: int, functions: dict[str, int],
                 rtol: float, event_tol: float, max_step: float, completed_needed: bool,
                 work_size):
        s = self.struct = EmePlant()
        s.fmi, s.nx, s.nz, s.instance = fmi, nx, nz, instance
        for key, address in functions.items():
            setattr(s, key, address)
        s.rtol, s.event_tol = float(rtol), float(event_tol)
        s.max_step = float(max_step) if math.isfinite(max_step) else math.inf
        s.completed_needed = int(bool(completed_needed))
        self.x, self.atol, self.z = (np.zeros(max(nx, 1)), np.zeros(max(nx, 1)),
                                     np.zeros(max(nz, 1)))
        self.work = np.zeros(int(work_size(nx, nz)))
        for name in ("x", "atol", "z", "work"):
            setattr(s, name, getattr(self, name).ctypes.data_as(POINTER(c_double)))

    @classmethod
    def bind(cls, c, work_size) -> MePlant:
        """The eme_plant of an FmuMEComponent, its functions from the library fmpy loaded."""
        dll = c._fmu.dll
        functions = {key: ctypes.cast(dll[name], c_void_p).value
                     for key, name in _names(c.fmi3).items()}
        sv = c.solver
        return cls(c.nx, c.nz, 3 if c.fmi3 else 2, c._component, functions, sv.rtol,
                   sv.event_tol, sv.max_step, c._completed_needed, work_size)

    def address(self) -> int:
        return ctypes.addressof(self.struct)

    def load(self, c) -> None:
        """The component's integration state after its initialization, for C."""
        s = self.struct
        s.instance = c._component
        nx, nz = c.nx, c.nz
        if nx:
            self.x[:nx] = c._x
            self.atol[:nx] = c._atol
        if nz:
            self.z[:nz] = c._z
        s.time = float(c._time)
        s.has_next_event = int(c._next_event is not None)
        s.next_event = float(c._next_event) if c._next_event is not None else 0.0
        s.h_try = float(c._h_try) if c._h_try else 0.0
        s.stopped = int(bool(c._stopped))
        s.rhs, st = c._counts[0], c._stats
        s.steps, s.state_events, s.time_events = (st["steps"], st["state_events"],
                                                  st["time_events"])
        s.err_where, s.err_status = 0, 0

    def store(self, c) -> None:
        """What C did, back into the component (as if its own do_step had run)."""
        s = self.struct
        nx, nz = c.nx, c.nz
        if nx:
            c._x = self.x[:nx].copy()
            c._atol = self.atol[:nx].copy()
        if nz:
            c._z = self.z[:nz].tolist()
        c._time = float(s.time)
        c._next_event = float(s.next_event) if s.has_next_event else None
        c._h_try = float(s.h_try) if s.h_try > 0 else None
        c._stopped = bool(s.stopped)
        c._counts[0] = int(s.rhs)
        c._stats = {"steps": int(s.steps), "state_events": int(s.state_events),
                    "time_events": int(s.time_events)}

    def error(self, c) -> ComponentError:
        """The failure C recorded, as the Python path's do_step raises it."""
        s = self.struct
        where, t = int(s.err_where), float(s.err_t)
        if where == 11:
            return ComponentError(c.name, f"{c.api} event iteration (t={t:g})", 3,
                                  ["the discrete states did not settle in 1000 iterations"])
        if where == 12:
            return ComponentError(c.name, f"integration (t={t:g})", 3, [
                "more than 10000 events in one communication step (a time event that "
                "does not move on?)"])
        if where == 13:
            return ComponentError(c.name, f"integration (t={t:g})", 3, [STEP_FAILED])
        update = "fmi3UpdateDiscreteStates" if c.fmi3 else "fmi2NewDiscreteStates"
        text = _WHERE.get(where, "integration (t={t:g})").format(t=t, api=c.api, update=update)
        return c._fail(text, int(s.err_status) or 3)
