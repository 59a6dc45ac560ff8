"""Model Exchange FMUs (FMI 2.0 and 3.0) as master components: the master integrates them.

ModelExchange is the interface part an FmuComponent (cosim/components/fmu.py) is given when
open_component (cosim/components/factory.py) opens an FMU that offers Model Exchange and no
Co-Simulation, or one whose Model Exchange interface is asked for (interface=
"model-exchange": an FMU with both, such as EntryPlantC), so a plant exported as ME only goes
wherever a co-simulation plant goes (run, mc, sweep, floor flights, SSPs). The same
Component interface and call order (see component.py). do_step(t, h) integrates the FMU's
continuous states from t to t + h with the inputs held at their values set at t:

* the integrator is scipy's RK45 (Dormand-Prince 5(4); DOP853 on request: the classes
  solve_ivp drives, stepped here one step at a time) on the FMU's derivatives, restarted at
  every communication point (the held input jumps there), with relative tolerance `rtol` and
  absolute tolerance rtol times each state's nominal (FMI's own convention, fmpy's too);
* state events: after every accepted solver step the event indicators are read; where one
  changes sign ((z > 0) turns), the crossing is bracketed on the step's dense output and
  bisected to `event_tol` seconds, keeping the right end of the bracket (where the sign has
  changed, as CVODE does); the step is cut back to that instant and the FMU is put into
  event mode there;
* time events: the integration stops at the FMU's nextEventTime;
* step events: fmi2CompletedIntegratorStep / fmi3CompletedIntegratorStep at the end of every
  accepted solver step (the located event's instant for a step cut back), with the state set
  there, unless the FMU says it needs none (FMI 2.0 completedIntegratorStepNotNeeded, FMI 3.0
  without needsCompletedIntegratorStep); its enterEventMode starts event mode at that point,
  its terminateSimulation ends the flight there; an FMU without states gets one call at the
  communication point;
* in event mode, fmi2NewDiscreteStates / fmi3UpdateDiscreteStates are iterated until the
  FMU needs no more; a changed state vector is read back; terminateSimulation there ends
  the flight at that instant;
* the master's own stops on this FMU's outputs (watch(): the stop signal, non-zero; the stop
  condition `output op threshold`) are tested after every accepted step and after every
  event: one that holds inside a step is located like a state event (the first instant it
  holds, to event_tol, on the dense output), one that turns in event mode (a stop flag set
  at the FMU's event) ends the flight at that event.

Wherever the flight ends (stopped_by "terminate": the FMU asked; "watch": a master's stop),
do_step returns the time reached and the state stays there: the master steps the others to
the next communication point, records this FMU's outputs at that instant, and ends the run
(Result.metadata['end_event'] says the end was located here, nothing is interpolated). This
is the semantics the compiled loop mirrors for Model Exchange.

Why a one-step Runge-Kutta method and not CVODE (fmpy.sundials, BDF, a multistep method
that restarts at low order after every communication point): benchmarks/bench_me.py,
measured on SupplierMEPlant (docs/own-fmu.md). On the dispersed case
RK45 at rtol 1e-8 is 4e-8 m (h = 0.1 s) and 6e-5 m (h = 1 s) from the paper's equations in
downrange, 5-8 orders below the communication step's own error; CVODE at the same rtol was
metres off at about the same cost.
"""

from __future__ import annotations

import ctypes
import math
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from ..errors import ComponentError, ConfigurationError
from .fmu import Inputs

__all__ = ["ModelExchange", "SolverOptions", "DEFAULT_SOLVER", "METHODS"]


METHODS = ("DOP853", "RK45")
# what ModelExchange.statistics counts besides the derivative evaluations
_STATS = ("steps", "completed_steps", "state_events", "step_events", "time_events")


@dataclass(frozen=True)
class SolverOptions:
    """How the master integrates a Model Exchange FMU between communication points.

    rtol: relative tolerance (absolute: rtol x each state's nominal); event_tol [s]: a state
    event is located within this time; max_step [s]: the solver's largest step (inf: none).
    """

    rtol: float = 1e-8
    event_tol: float = 1e-10
    max_step: float = math.inf
    method: str = "RK45"

    def problems(self) -> list[str]:
        out = []
        if not (isinstance(self.rtol, (int, float)) and 1e-14 <= self.rtol <= 1e-2):
            out.append(f"me_rtol = {self.rtol!r}: must be a number in [1e-14, 1e-2]")
        if not (isinstance(self.event_tol, (int, float)) and 0 < self.event_tol <= 1e-2):
            out.append(f"me_event_tol = {self.event_tol!r}: must be a number of seconds in "
                       "(0, 1e-2]")
        if self.method not in METHODS:
            out.append(f"me_method = {self.method!r}: must be one of {', '.join(METHODS)}")
        if not (isinstance(self.max_step, (int, float)) and self.max_step > 0):
            out.append(f"me_max_step = {self.max_step!r}: must be a number of seconds > 0")
        return out


DEFAULT_SOLVER = SolverOptions()


class ModelExchange:
    """The Model Exchange interface: the master integrates the FMU's states (one part of an
    FmuComponent, given to it by open_component)."""

    name = "model-exchange"
    model_exchange = True

    def __init__(self, solver: SolverOptions | None = None):
        self.solver = solver or DEFAULT_SOLVER
        bad = self.solver.problems()
        if bad:
            raise ConfigurationError("; ".join(bad))
        self.stopped_by = None  # "terminate" (the FMU asked) or "watch" (a master's stop)
        self._watch = []
        self._stats = dict.fromkeys(_STATS, 0)
        self._counts = [0]

    @property
    def tolerance(self) -> float:
        """The tolerance the FMU is told at initialization (its own iterations follow it)."""
        return self.solver.rtol

    def attach(self, component) -> None:
        """Bind to the component once its instance exists: the state counts and the
        functions of the right-hand side."""
        self.c = component
        md = component.model_description
        # FMI 2.0: needed unless completedIntegratorStepNotNeeded; FMI 3.0: if it says
        # needsCompletedIntegratorStep. fmpy reads both into needsCompletedIntegratorStep.
        self.completed_needed = bool(md.modelExchange.needsCompletedIntegratorStep)
        self.nx, self.nz = component.fmi.state_counts(component.fmu, md)
        self._bind_raw()

    def instance_sized(self) -> None:
        """The structural parameters were set: the states' number follows the sizes."""
        nx, nz = self.nx, self.nz
        c = self.c
        self.nx, self.nz = c.fmi.state_counts(c.fmu, c.model_description)
        if (nx, nz) != (self.nx, self.nz):
            self._bind_raw()

    @property
    def statistics(self) -> dict:
        """This flight's integration: derivative evaluations, solver steps, events."""
        return {"rhs": self._counts[0], **self._stats}

    # -- the compiled loop's hook (master/compiled_me.py integrates it in C) -------------

    def integration_state(self) -> dict:
        """What the integration carries from one communication step to the next: the states
        x, their absolute tolerances atol, the event indicators z, the time, the next time
        event (or None), the step the solver proposed (h_try, or None), whether the flight
        stopped, and the statistics (rhs: derivative evaluations, and the counts)."""
        return {"x": self._x, "atol": self._atol, "z": self._z, "time": self._time,
                "next_event": self._next_event, "h_try": self._h_try,
                "stopped": self.c.stopped, "rhs": self._counts[0], "stats": dict(self._stats)}

    def set_integration_state(self, state: Mapping[str, object]) -> None:
        """Take back the state the compiled loop's integrator carried on (the keys of
        integration_state; statistics it does not count are left as they are)."""
        self._x, self._atol, self._z = state["x"], state["atol"], state["z"]
        self._time, self._next_event = state["time"], state["next_event"]
        self._h_try, self.c.stopped = state["h_try"], state["stopped"]
        self._counts[0] = state["rhs"]
        self._stats = {k: state["stats"].get(k, v) for k, v in self._stats.items()}
        if "stopped_by" in state:
            self.stopped_by = state["stopped_by"]

    # -- the right-hand side ---------------------------------------------------------------

    def _bind_raw(self) -> None:
        """The functions of the right-hand side, called directly (ctypes, GIL kept): they run
        a few hundred times per flight-second."""
        c = self.c
        lib = ctypes.PyDLL(c.fmu.dll._name, handle=c.fmu.dll._handle)
        p = c.api
        dbl, vp, sz = ctypes.c_double, ctypes.c_void_p, ctypes.c_size_t
        pd = ctypes.POINTER(dbl)
        names = {"time": f"{p}SetTime", "set_x": f"{p}SetContinuousStates",
                 "dx": f"{p}GetContinuousStateDerivatives" if c.fmi3 else "fmi2GetDerivatives",
                 "z": f"{p}GetEventIndicators", "get_x": f"{p}GetContinuousStates",
                 "nominal": f"{p}GetNominalsOfContinuousStates"}
        self._raw = {}
        for key, fname in names.items():
            f = getattr(lib, fname)
            f.argtypes = [vp, dbl] if key == "time" else [vp, pd, sz]
            f.restype = ctypes.c_int
            self._raw[key] = f
        n, m = max(self.nx, 1), max(self.nz, 1)
        self._xbuf, self._dxbuf, self._zbuf = (dbl * n)(), (dbl * n)(), (dbl * m)()
        self._x_view = np.ctypeslib.as_array(self._xbuf)
        self._dx_view = np.ctypeslib.as_array(self._dxbuf)
        self._z_view = np.ctypeslib.as_array(self._zbuf)
        self._c_comp = vp(c.native_handle().instance)
        self._rhs = self._make_rhs()

    def _make_rhs(self):
        """f(t, x) for the integrator: the FMU's derivatives at (t, x), as one closure over
        the ctypes objects (about 5 us a call)."""
        raw, cc, nx, fail = self._raw, self._c_comp, self.nx, self.c.failure
        set_time, set_x, get_dx = raw["time"], raw["set_x"], raw["dx"]
        xv, xb, dxb, dxv = self._x_view, self._xbuf, self._dxbuf, self._dx_view
        counts = self._counts

        def rhs(t, x):
            xv[:] = x
            status = max(set_time(cc, t), set_x(cc, xb, nx), get_dx(cc, dxb, nx))
            if status > 1:
                raise fail(f"derivatives at t = {t:g}", status)
            counts[0] += 1
            return dxv.copy()
        return rhs

    def _call(self, function: str, status: int) -> None:
        if status > 1:
            raise self.c.failure(function, status)

    # -- the FMU at (t, x) ---------------------------------------------------------------

    def _set_state(self, t: float, x) -> None:
        raw, cc = self._raw, self._c_comp
        self._call("SetTime", raw["time"](cc, t))
        if self.nx:
            self._x_view[:] = x
            self._call("SetContinuousStates", raw["set_x"](cc, self._xbuf, self.nx))

    def _indicators(self) -> list[float]:
        if not self.nz:
            return []
        self._call("GetEventIndicators", self._raw["z"](self._c_comp, self._zbuf, self.nz))
        return self._zbuf[:]

    def _read_states(self) -> np.ndarray:
        if not self.nx:
            return np.zeros(0)
        self._call("GetContinuousStates", self._raw["get_x"](self._c_comp, self._xbuf, self.nx))
        return self._x_view.copy()

    def _nominals(self) -> np.ndarray:
        if not self.nx:
            return np.zeros(0)
        self._call("GetNominals", self._raw["nominal"](self._c_comp, self._xbuf, self.nx))
        nominal = np.abs(self._x_view.copy())
        nominal[~(nominal > 0) | ~np.isfinite(nominal)] = 1.0
        return nominal

    # -- the run ---------------------------------------------------------------------------

    def initialized(self, start_time: float) -> None:
        """After exitInitializationMode (which ends in event mode): the discrete states
        iterated, the continuous states, tolerances and indicators read."""
        self._discrete = {}  # the discrete inputs' values as last set (in event mode)
        self.stopped_by = None
        self._time = float(start_time)
        self._next_event = None
        self._h_try = None
        self._stats = dict.fromkeys(_STATS, 0)
        self._counts[0] = 0
        self._event_iteration(self._time)
        if not self.c.stopped:
            self._x = self._read_states()
            self._atol = self.solver.rtol * self._nominals()
            self._z = self._indicators()

    def _event_iteration(self, t: float) -> None:
        """In event mode at t: iterate the discrete states; then continuous-time mode, or
        stopped when the FMU asks to terminate."""
        c = self.c
        fmu, fmi = c.fmu, c.fmi
        for _ in range(1000):
            try:
                (more, terminate, _nominals, values, next_defined,
                 next_time) = fmi.update_discrete_states(fmu)
            except Exception as exc:
                raise c.failure(f"{fmi.UPDATE} (t={t:g})", exc) from None
            if terminate:
                self._stop_at(t, "terminate")
                return
            if not more:
                break
        else:
            raise ComponentError(c.name, f"{c.api} event iteration (t={t:g})", 3,
                                 ["the discrete states did not settle in 1000 iterations"])
        self._next_event = float(next_time) if next_defined else None
        try:
            fmu.enterContinuousTimeMode()
        except Exception as exc:
            raise c.failure(f"{c.api}EnterContinuousTimeMode (t={t:g})", exc) from None
        self._x = self._read_states()
        if _nominals:
            self._atol = self.solver.rtol * self._nominals()
        self._z = self._indicators()

    def _event(self, t: float, x) -> None:
        self._set_state(t, x)
        self._enter_event_mode(t)
        self._event_iteration(t)

    def _enter_event_mode(self, t: float) -> None:
        try:
            self.c.fmu.enterEventMode()
        except Exception as exc:
            raise self.c.failure(f"{self.c.api}EnterEventMode (t={t:g})", exc) from None

    # -- inputs ------------------------------------------------------------------------------

    def _discrete_input(self, port) -> bool:
        return self.c.variables[port.name].variability == "discrete"

    def input_handles(self, handles, elements):
        """Inputs of discrete variability always as Inputs, which set_inputs sets in event
        mode (the standard allows them nowhere else after initialization)."""
        if not isinstance(handles, Inputs) and any(self._discrete_input(p) for p, _ in elements):
            return Inputs(elements)
        return handles

    def set_inputs(self, component, handles: Inputs, values) -> None:
        """Inputs of any type: in event mode when a discrete one changes, else the
        continuous ones now."""
        changed = [(p.columns[k], v) for (p, k), v in zip(handles.elements, values)
                   if self._discrete_input(p) and self._discrete.get(p.columns[k], object()) != v]
        if changed:
            self._set_state(self._time, self._x)
            self._enter_event_mode(self._time)
            component.set_any_inputs(handles, values)
            self._discrete.update(changed)
            self._event_iteration(self._time)
            return
        keep = [(e, v) for e, v in zip(handles.elements, values) if not self._discrete_input(e[0])]
        if keep:
            component.set_any_inputs(Inputs(e for e, _ in keep), [v for _, v in keep])

    # -- the master's stops, located by the integrator ------------------------------------

    def watch(self, stops: Sequence[tuple[str, object]]) -> None:
        """The master's stops on this component's outputs, for the next run: (output name,
        test(value) -> bool) pairs (the stop signal: non-zero; the stop condition: `output op
        threshold`). do_step ends where one first holds: inside a step, the instant is
        located as a state event to event_tol (on the step's dense output, keeping the end
        of the bracket where it holds), or it is the event at which it turned (a stop flag set
        in event mode); the state stays there, and do_step returns that time."""
        self._watch = []
        for name, test in stops:
            port = next(p for p in self.c.ports if name in p.columns)
            self._watch.append((self.c.access.reader([port]), port.columns.index(name), test))

    def _watched(self) -> bool:
        """Does any watched stop hold at the FMU's current (t, x)?"""
        for get, index, test in self._watch:
            if test(float(get()[index])):  # the reader names the getter when it fails
                return True
        return False

    def _stop_at(self, t: float, by: str) -> float:
        self.c.stopped, self._time, self.stopped_by = True, t, by
        return t

    # -- one communication step ----------------------------------------------------------

    def do_step(self, t: float, h: float) -> float | None:
        """Integrate from t to t + h; None, or the time where the flight stopped (the FMU's
        terminateSimulation, or a watched stop): the state stays there."""
        if self.c.stopped:
            return self._time
        t_end = t + h
        x = self._x
        self._set_state(t, x)
        z = self._indicators()  # an input jump at t may itself cross an indicator
        if _crossed(self._z, z):
            self._stats["state_events"] += 1
            self._event(t, x)
            if self.c.stopped:
                return t
            if self._watch and self._watched():
                return self._stop_at(t, "watch")
            x, z = self._x, self._z
        self._z = z
        tc, events = t, 0
        while tc < t_end:
            events += 1
            if events > 10000:
                raise ComponentError(self.c.name, f"integration (t={tc:g})", 3, [
                    "more than 10000 events in one communication step (a time event that "
                    "does not move on?)"])
            te = self._next_event
            time_event = te is not None and te <= t_end + 1e-12 * max(1.0, abs(t_end))
            t_stop = max(te, tc) if time_event else t_end
            tc, x, why = self._integrate(tc, x, t_stop)
            self._x = x
            if self.c.stopped:  # terminateSimulation from CompletedIntegratorStep
                return self._time
            if why == "watch":  # a stop condition located inside the step
                return self._stop_at(tc, "watch")
            if why or (time_event and tc >= t_stop):
                self._stats[f"{why}_events" if why else "time_events"] += 1
                self._event(tc, x)
                if self.c.stopped:
                    return tc
                x = self._x
                if self._watch and self._watched():  # a stop flag set at the event
                    return self._stop_at(tc, "watch")
                at_end = t_stop >= t_end - 1e-12 * max(1.0, abs(t_end))
                if time_event and not why and at_end:
                    break  # the time event was at the communication point itself
        if self.nx == 0 and self.completed_needed:  # no integrator steps: one at the end
            self._set_state(t_end, x)
            enter, terminate = self._completed(t_end)
            if terminate:
                return self._stop_at(t_end, "terminate")
            if enter:
                self._stats["step_events"] += 1
                self._event(t_end, x)
                if self.c.stopped:
                    return t_end
        self._set_state(t_end, self._x)
        self._time = t_end
        self._z = self._indicators()
        return None

    def _completed(self, t: float) -> tuple[bool, bool]:
        """fmi2/fmi3CompletedIntegratorStep at the accepted point t (the state set there):
        (enterEventMode, terminateSimulation)."""
        self._stats["completed_steps"] += 1
        try:
            enter, terminate = self.c.fmu.completedIntegratorStep()
        except Exception as exc:
            raise self.c.failure(f"CompletedIntegratorStep (t={t:g})", exc) from None
        return bool(enter), bool(terminate)

    def _integrate(self, t0: float, x0, t1: float):
        """The solver (RK45 or DOP853) from (t0, x0) towards t1, one accepted step at a time.
        After each: the event indicators and the watched stops at its end; where one has
        turned, the step is cut back to the instant located on its dense output; at that
        accepted point CompletedIntegratorStep is called (when the FMU needs it). Returns
        (time reached, state there, why it stopped there): "state" (a state event), "step"
        (CompletedIntegratorStep asked for event mode), "watch" (a watched stop holds), or
        None (t1 reached); terminateSimulation from CompletedIntegratorStep sets
        self.c.stopped."""
        import scipy.integrate  # start-up: scipy.integrate, 0.7 s of a plain import

        if t1 <= t0 or self.nx == 0:
            return t1, x0, None
        method = getattr(scipy.integrate, self.solver.method)
        solver = method(self._rhs, t0, np.asarray(x0, dtype=float), t1,
                        max_step=self.solver.max_step, rtol=self.solver.rtol, atol=self._atol,
                        first_step=min(self._h_try, t1 - t0) if self._h_try else None)
        z0 = self._z
        watch = bool(self._watch)
        while solver.status == "running":
            msg = solver.step()
            if solver.status == "failed":
                raise ComponentError(self.c.name, f"integration (t={solver.t:g})", 3,
                                     [f"{self.solver.method}: {msg}"])
            self._stats["steps"] += 1
            self._h_try = solver.h_abs  # the step it proposes next: where the next starts
            t, x, why = solver.t, solver.y, None
            self._set_state(t, x)
            if self.nz or watch:
                z1 = self._indicators()
                if _crossed(z0, z1) or (watch and self._watched()):
                    t, x = self._locate(solver.dense_output(), solver.t_old, t, z0)
                    self._set_state(t, x)
                    why = "state" if _crossed(z0, self._indicators()) else "watch"
                z0 = z1
            if self.completed_needed:
                enter, terminate = self._completed(t)
                if terminate:
                    self._stop_at(t, "terminate")
                    return t, x, why
                if enter and why != "state":
                    why = "step"
            if why:
                return t, x, why
        return solver.t, solver.y, None

    def _locate(self, dense, ta: float, tb: float, z0):
        """Bisect [ta, tb] on the step's dense output to event_tol for the first instant where
        an indicator has changed sign or a watched stop holds, keeping the right end (where
        it has): (t, x) there."""
        tol = self.solver.event_tol
        xb = dense(tb)
        for _ in range(200):
            if tb - ta <= tol:
                break
            tm = 0.5 * (ta + tb)
            xm = dense(tm)
            self._set_state(tm, xm)
            if _crossed(z0, self._indicators()) or (self._watch and self._watched()):
                tb, xb = tm, xm
            else:
                ta = tm
        return tb, xb


def _crossed(z0, z1) -> bool:
    """Has any event indicator changed domain ((z > 0) turned, FMI's definition)?"""
    return len(z0) == len(z1) and any((a > 0.0) != (b > 0.0) for a, b in zip(z0, z1))

