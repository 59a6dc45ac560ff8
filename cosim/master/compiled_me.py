"""Model Exchange plants in the compiled loop: the Python side of me_integrator.c.

An FmuComponent given the Model Exchange interface (FMI 2.0 or 3.0, a native binary) goes
into the compiled exchange loop as a component whose doStep is "integrate from t to t + h":
me_integrator.c does what ModelExchange.do_step (cosim/components/model_exchange.py) does (the same calls in the same order, scipy's RK45 written again
in C), through the FMI functions fmpy resolved. Python still instantiates and initializes
the FMU (the initial event iteration included); bind() hands the C integrator the FMU's
functions, load() the integration's state after initialization (states, absolute
tolerances, indicators, next time event, the step the solver proposed), store() gives it
back to the component after the run (so its statistics, a later Python step or a reset see
what C did), and error() turns a failure into the ComponentError the Python path raises.
The component is reached through its public hook only (native_handle, failure, and its
interface part's completed_needed, integration_state, set_integration_state).
"""

from __future__ import annotations

import ctypes
import math
from ctypes import POINTER, c_double, c_int32, c_int64, c_uint32, c_void_p

import numpy as np

from ..errors import ComponentError
from .comparisons import CODES

__all__ = ["EmePlant", "MePlant", "STEP_FAILED"]

# eme_plant.err_where (me_integrator.h) -> what the Python path names in its error
_WHERE = {1: "derivatives at t = {t:g}", 2: "SetTime", 3: "SetContinuousStates",
          4: "GetEventIndicators", 5: "GetContinuousStates", 6: "GetNominals",
          7: "{api}EnterEventMode (t={t:g})", 8: "{update} (t={t:g})",
          9: "{api}EnterContinuousTimeMode (t={t:g})",
          10: "CompletedIntegratorStep (t={t:g})"}
STEP_FAILED = "RK45: Required step size is less than spacing between numbers."
MAX_WATCH = 4  # EME_MAX_WATCH
# a watched output's type in C (EME_FLOAT64, EME_INT32, EME_BOOL, EME_FLOAT32)
_WATCH_TYPE = {"Real": 0, "Float64": 0, "Integer": 1, "Int32": 1, "Boolean": 2, "Float32": 3}
_STOPPED_BY = {1: "terminate", 2: "watch"}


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
                ("work", POINTER(c_double)),
                ("n_watch", c_int32), ("stopped_by", c_int32),
                ("get_real", c_void_p), ("get_int", c_void_p), ("get_bool", c_void_p),
                ("get_float32", c_void_p),
                ("watch_vr", c_uint32 * MAX_WATCH), ("watch_type", c_int32 * MAX_WATCH),
                ("watch_op", c_int32 * MAX_WATCH), ("watch_x", c_double * MAX_WATCH),
                ("completed_steps", c_int64), ("step_events", c_int64)]


def _names(fmi3: bool) -> dict[str, str]:
    p = "fmi3" if fmi3 else "fmi2"
    return {"set_time": f"{p}SetTime", "set_x": f"{p}SetContinuousStates",
            "get_dx": "fmi3GetContinuousStateDerivatives" if fmi3 else "fmi2GetDerivatives",
            "get_z": f"{p}GetEventIndicators", "get_x": f"{p}GetContinuousStates",
            "get_nominal": f"{p}GetNominalsOfContinuousStates",
            "enter_event": f"{p}EnterEventMode",
            "update": "fmi3UpdateDiscreteStates" if fmi3 else "fmi2NewDiscreteStates",
            "enter_continuous": f"{p}EnterContinuousTimeMode",
            "completed": f"{p}CompletedIntegratorStep",
            "get_real": f"{p}GetFloat64" if fmi3 else "fmi2GetReal",
            "get_int": "fmi3GetInt32" if fmi3 else "fmi2GetInteger",
            "get_bool": f"{p}GetBoolean"} | ({"get_float32": "fmi3GetFloat32"} if fmi3 else {})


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
        """The eme_plant of a Model Exchange FmuComponent, its functions from the library fmpy
        loaded."""
        dll, instance = c.native_handle()
        functions = {}
        me = c.interface
        for key, name in _names(c.fmi3).items():
            try:
                functions[key] = ctypes.cast(dll[name], c_void_p).value
            except AttributeError:  # an optional getter the FMU does not export
                if not key.startswith("get_") or key in ("get_x", "get_z", "get_dx"):
                    raise
        sv = me.solver
        return cls(me.nx, me.nz, 3 if c.fmi3 else 2, instance, functions, sv.rtol,
                   sv.event_tol, sv.max_step, me.completed_needed, work_size)

    def address(self) -> int:
        return ctypes.addressof(self.struct)

    def load(self, c) -> None:
        """The component's integration state after its initialization, for C."""
        s = self.struct
        s.instance = c.native_handle().instance
        state = c.interface.integration_state()
        nx, nz = c.interface.nx, c.interface.nz
        if nx:
            self.x[:nx] = state["x"]
            self.atol[:nx] = state["atol"]
        if nz:
            self.z[:nz] = state["z"]
        s.time = float(state["time"])
        s.has_next_event = int(state["next_event"] is not None)
        s.next_event = float(state["next_event"]) if state["next_event"] is not None else 0.0
        s.h_try = float(state["h_try"]) if state["h_try"] else 0.0
        s.stopped = int(bool(state["stopped"]))
        st = state["stats"]
        s.rhs, s.steps = state["rhs"], st.get("steps", 0)
        s.state_events, s.time_events = st.get("state_events", 0), st.get("time_events", 0)
        s.completed_steps, s.step_events = st.get("completed_steps", 0), st.get("step_events", 0)
        s.err_where, s.err_status, s.stopped_by = 0, 0, 0

    def watch(self, c, settings, when_x) -> None:
        """The master's stops on this component's outputs for this run, located inside a step
        as the Python path locates them (ModelExchange.watch, which Master.run calls): the
        stop signal (non-zero) and the stop condition (`output op threshold`)."""
        s = self.struct
        s.n_watch = 0
        stops = []
        if settings.stop_signal is not None and settings.stop_signal[0] == c.name:
            stops.append((settings.stop_signal[1], -1, 0.0))
        if settings.stop_when is not None and settings.stop_when[0] == c.name:
            _comp, out, op, _x = settings.stop_when
            stops.append((out, CODES[op], float(when_x)))
        for q, (name, op, x) in enumerate(stops[:MAX_WATCH]):
            var = c.variables[name]
            s.watch_vr[q], s.watch_type[q] = var.valueReference, _WATCH_TYPE[var.type]
            s.watch_op[q], s.watch_x[q] = op, x
        s.n_watch = len(stops[:MAX_WATCH])

    def store(self, c) -> None:
        """What C did, back into the component (as if its own do_step had run)."""
        s = self.struct
        nx, nz = c.interface.nx, c.interface.nz
        state = {"x": self.x[:nx].copy() if nx else np.zeros(0),
                 "atol": self.atol[:nx].copy() if nx else np.zeros(0),
                 "z": self.z[:nz].tolist(), "time": float(s.time),
                 "next_event": float(s.next_event) if s.has_next_event else None,
                 "h_try": float(s.h_try) if s.h_try > 0 else None,
                 "stopped": bool(s.stopped), "rhs": int(s.rhs),
                 "stats": {"steps": int(s.steps), "state_events": int(s.state_events),
                           "time_events": int(s.time_events),
                           "completed_steps": int(s.completed_steps),
                           "step_events": int(s.step_events)}}
        if s.stopped_by:
            state["stopped_by"] = _STOPPED_BY[int(s.stopped_by)]
        c.interface.set_integration_state(state)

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
        if where == 15:
            return c.failure("Get (stop output)", int(s.err_status) or 3)
        update = "fmi3UpdateDiscreteStates" if c.fmi3 else "fmi2NewDiscreteStates"
        text = _WHERE.get(where, "integration (t={t:g})").format(t=t, api=c.api, update=update)
        return c.failure(text, int(s.err_status) or 3)
