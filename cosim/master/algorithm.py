"""A fixed-step co-simulation master.

The master knows components, connections and a clock; it does not know what they model.

Communication points are t_k = t0 + k h, computed from the integer k (never accumulated).
At each t_k the master exchanges values, records every output, checks the stop signal,
and then steps every component from t_k to t_k + h.

The parts, as libcosim separates algorithm, observer and slave: Master.check validates a
run's settings against the system and _make_plan wires it (once per master); the schedule
(cosim/master/schedules.py: PlainSchedule, TimedSchedule) exchanges and steps; the Recorder
(cosim/master/recorder.py) keeps the rows; the components (cosim/components/fmu.py) are the FMUs.
Master.run drives them in this order: check, reset (after the first run), initialize, the
compiled loop when it covers the run (cosim/master/compiled.py), else first(), then at each t_k
exchange(k) (k > 0), record, stop checks, step.

Coupling schemes (what each means for a plant -> controller -> plant loop, with a
controller whose command is a direct feedthrough of its inputs, like DragGuidance):

* gauss-seidel (default): components are visited in the system's order; each one's inputs
  fed by components earlier in the order are set from their current outputs, then its
  outputs are read; after the pass, the inputs fed by components later in the order are set
  from their (now current) outputs. A component placed before one of its sources must
  therefore not have direct feedthrough from that input (that would be an algebraic loop,
  which this master does not iterate); the plant has none. With the
  order (plant, controller), the command held over [t_k, t_k + h] is computed from the
  plant's outputs at t_k: a zero-delay sampled-data loop, which is what a guidance
  computer sampling at 1/h and commanding immediately does.
* jacobi: every component's outputs are read first, then every input is set. The command
  held over [t_k, t_k + h] was computed by the controller from the plant outputs it was
  given at t_(k-1): one communication step of delay in the measurement path (plus the
  hold). This is the fixed-step algorithm of libcosim and of fmpy's simulate_ssp.

Multi-rate (Settings.rates): a component with rate N exchanges and steps only at every
N-th communication point, with step N h; between its samples the others step with its
outputs held. For a controller with period T_c = N h: under Gauss-Seidel the command held
over [t_k, t_k + T_c] is computed from the plant's outputs at t_k (zero delay); under
Jacobi, from the plant's outputs at the previous controller sample, t_k - T_c (one
controller period of delay). N = 1 everywhere is exactly the single-rate master.

Flight-computer timing (Settings.latency, Settings.jitter), for any component, e.g. a
guidance FMU from another supplier:

* latency {component: d}: the component's outputs reach the inputs they feed d base steps
  (L = d h) after the sample at which they were read, and stay there until the next
  sample's outputs arrive: the command computed from the sample at t_k is applied over
  [t_k + L, t_(k+1) + L). Before the first sample's outputs would arrive (t0 to t0 + L),
  they are applied from t0 (a flight computer's initial command). 0 <= d <= N (its rate).
  The component's own recorded outputs are those it computed, at its sample times.
* jitter {component: J [s]}: its j-th sample instant moves from t0 + j N h by m_j whole
  base steps, m_j = round(u_j J / h) with u_j uniform in [-1, 1] drawn by a counter-based
  generator from (jitter_seed, component name, j) alone: reproducible, and the same draw
  whatever the plant's step (the applied offset then differs by at most h / 2). Sample 0
  stays at t0. The component is stepped from one actual sample to the next, so the step
  size it receives is the actual elapsed time. Needs 2 round(J / h) < N, which keeps the
  samples in order.

The standard's own stop: a component whose do_step says that its FMU asks to end the
simulation (FMI 3.0 fmi3DoStep's terminateSimulation; FMI 2.0 fmi2DoStep returning
fmi2Discard with fmi2GetBooleanStatus(fmi2Terminated) true; Model Exchange the flag of
fmi2NewDiscreteStates / fmi3UpdateDiscreteStates or fmi2CompletedIntegratorStep) is stepped
no more: the master finishes that step for the others, exchanges and records at the next
communication point and ends there (ended_by 'terminate-simulation', unless the stop signal
or the stop condition holds at that point: those are checked first, as at any point).

A component that integrates its own states for the master (a Model Exchange FMU:
components/model_exchange.py, watch) is handed this run's stop signal and stop condition on its outputs
before the first step; it locates where one first holds inside a step (a state event, to
its event tolerance) and stops there, as it stops at its FMU's terminateSimulation: the
run then ends at the next communication point with that component's outputs of that
instant, ended_by 'stop-signal' or 'stop-condition', and result.metadata['end_event'] =
{component, time} says the end was located there (nothing to interpolate).

Both schemes start with one Gauss-Seidel exchange at t0 after initialization, so that every
input has a consistent value before the first step; the components whose inputs it set after
reading their outputs are read again for the row at t0 (an output that follows an input
directly, as the plant's bank_angle_flown before the first step, shows the value set; the
consumers keep what they received). A component that fails (an FMI call
returns discard, error or fatal) stops the run; the master first finishes the step for the
other components so that every failure at that point is reported together, and the result
recorded so far travels with the error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from .comparisons import OPERATORS
from ..components.component import Component
from ..errors import ComponentError, ConfigurationError, CosimulationError
from .compiled import run_compiled
from .recorder import Recorder
from .result import (ERROR, GROUND, STOP_CONDITION, STOP_SIGNAL, STOP_TIME, TERMINATE_SIMULATION,
                     Result)
from .schedules import InputGroup, PlainSchedule, PlanEntry, TimedSchedule

SCHEMES = ("gauss-seidel", "jacobi")


def _nonzero(value: float) -> bool:
    return value != 0.0


@dataclass(frozen=True)
class Connection:
    """source.output -> destination.input, with the input set to gain * output + offset
    (an SSP LinearTransformation; identity by default, e.g. gain = 180/pi for rad -> deg)."""

    source: str
    output: str
    destination: str
    input: str
    gain: float = 1.0
    offset: float = 0.0

    @property
    def is_identity(self) -> bool:
        return self.gain == 1.0 and self.offset == 0.0

    def __str__(self) -> str:
        text = f"{self.source}.{self.output} -> {self.destination}.{self.input}"
        if not self.is_identity:
            text += f" (x {self.gain:g} + {self.offset:g})"
        return text


def comm_step_problem(h) -> str | None:
    """Why h is not a communication step (a finite number of seconds > 0), or None: the one
    check of a step, wherever one enters (Settings, export-fmu, another master's run)."""
    if isinstance(h, bool) or not isinstance(h, (int, float)) or not math.isfinite(h) \
            or h <= 0.0:
        return f"comm_step = {h!r}: must be a finite number > 0 s"
    return None


@dataclass(frozen=True)
class Settings:
    """Communication step h [s], coupling scheme, start and stop time [s].

    stop_signal: (component, output) that ends the run when it becomes non-zero (an Integer,
    a Boolean read as 0/1, or a Real), or None.
    stop_when: (component, output, op, threshold) with op one of <=, <, >=, >: ends the run
    at the first communication point where `output op threshold` holds (ended_by
    'stop-condition'), or None. threshold may be (parameter, a, b): a * value + b with the
    value that parameter of the same component has in the run (its start value when not
    set); the number used is result.metadata['stop_threshold'].
    rates: multi-rate co-simulation, {component: N}: that component exchanges values and
    steps only every N base steps, with step N h (its sample period); the others keep
    stepping every h with its outputs held. Components not named step every h.
    limit: (component, output, op, threshold): a bound the run does not cross, a stop
    condition of its own (ended_by 'ground': the entry loop's altitude <= 0), checked after
    stop_signal and stop_when at each point; threshold as stop_when's (the number used is
    result.metadata['limit_threshold']).
    """

    comm_step: float = 0.1
    scheme: str = "gauss-seidel"
    start_time: float = 0.0
    stop_time: float = 1000.0
    stop_signal: tuple[str, str] | None = None
    rates: Mapping[str, int] = field(default_factory=dict)
    stop_when: tuple[str, str, str, float] | None = None
    latency: Mapping[str, int] = field(default_factory=dict)
    jitter: Mapping[str, float] = field(default_factory=dict)
    jitter_seed: int = 0
    limit: tuple[str, str, str, float] | None = None

    def problems(self) -> list[str]:
        out = []
        for label, cond in (("stop_when", self.stop_when), ("limit", self.limit)):
            if cond is None:
                continue
            sw = tuple(cond)
            x = sw[3] if len(sw) == 4 else None
            if isinstance(x, tuple) and len(x) == 3 and isinstance(x[0], str):
                x = x[1] + x[2]  # (parameter, a, b): its numbers must be finite
            if len(sw) != 4 or sw[2] not in OPERATORS or not (
                    isinstance(x, (int, float)) and math.isfinite(x)):
                out.append(f"{label} = {cond!r}: must be (component, output, op, "
                           "finite threshold) with op one of " + ", ".join(OPERATORS))
        rates = dict(self.rates)
        for name, n in rates.items():
            if isinstance(n, bool) or not isinstance(n, int) or n < 1:
                out.append(f"rates[{name!r}] = {n!r}: must be a whole number of base steps >= 1")
        h = self.comm_step
        h_problem = comm_step_problem(h)
        h_ok = h_problem is None
        for name, d in dict(self.latency).items():
            n = rates.get(name, 1)
            n = n if isinstance(n, int) and n >= 1 else 1
            if isinstance(d, bool) or not isinstance(d, int) or not 0 <= d <= n:
                out.append(f"latency[{name!r}] = {d!r}: must be a whole number of base steps "
                           f"from 0 to its sample period ({n} steps)")
        for name, j in dict(self.jitter).items():
            n = rates.get(name, 1)
            n = n if isinstance(n, int) and n >= 1 else 1
            if isinstance(j, bool) or not isinstance(j, (int, float)) or not math.isfinite(j) \
                    or j < 0.0:
                out.append(f"jitter[{name!r}] = {j!r}: must be a number of seconds >= 0")
            elif h_ok and 2 * round(j / h) >= n:
                out.append(f"jitter[{name!r}] = {j:g} s: must stay below half its sample period "
                           f"({n} x {h:g} s), so that its samples keep their order")
        seed = self.jitter_seed
        if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
            out.append(f"jitter_seed = {seed!r}: must be a whole number >= 0")
        if h_problem is not None:
            out.append(h_problem)
        if self.scheme not in SCHEMES:
            out.append(f"scheme = {self.scheme!r}: must be one of {', '.join(SCHEMES)}")
        if not (math.isfinite(self.start_time) and math.isfinite(self.stop_time)
                and self.stop_time > self.start_time):
            out.append(f"stop_time = {self.stop_time}: must be finite and after "
                       f"start_time = {self.start_time}")
        return out


def _cut_at_limit(result: Result | None, settings: Settings, limit_x) -> Result | None:
    """A compiled run's record ended where the Python loop ends it, at the first row before
    its own end where settings.limit holds (rows depend only on those before them, so the
    cut record is the Python loop's); None when the limit never held before its end."""
    if result is None or settings.limit is None or not len(result.time):
        return None
    comp, out, op, _x = settings.limit
    key = f"{comp}.{out}"
    if key not in result.columns:
        return None
    hits = np.flatnonzero(OPERATORS[op](np.asarray(result.columns[key], dtype=float), limit_x))
    last = len(result.time) - 1
    j = int(hits[0]) if len(hits) else None
    # the run's own end at row `last` wins when the limit holds there first (Python order:
    # stop signal and stop condition are checked before the limit)
    if j is None or (j == last and result.ended_by in (STOP_SIGNAL, STOP_CONDITION)):
        return None
    result.time = result.time[:j + 1]
    result.columns = {k: v[:j + 1] for k, v in result.columns.items()}
    result.samples = {k: v[v <= j] for k, v in result.samples.items()}
    result.ended_by, result.steps = GROUND, j
    reached = {c: t for c, t in result.metadata.get("terminated", {}).items()
               if t <= float(result.time[-1]) + 0.5 * settings.comm_step}
    result.metadata.pop("terminated", None)
    if reached:
        result.metadata["terminated"] = reached
    return result


class Master:
    """Runs a system of components with fixed communication steps.

    components: in Gauss-Seidel order. connections: source.output -> destination.input,
    each input fed at most once. parameters: {component: {variable: value}}.
    """

    def __init__(self, components: Sequence[Component], connections: Sequence[Connection],
                 parameters: Mapping[str, Mapping[str, object]] | None = None, *,
                 system=None, loop: str = "auto"):
        """system: the SystemDescription it was opened from, if any (read by the studies);
        loop: "python" never flies the compiled exchange loop (cosim/master/compiled.py),
        "auto" flies it where it covers the run (a master's loop may be changed between runs)."""
        if loop not in ("auto", "python"):
            raise ConfigurationError(f"loop = {loop!r}: must be 'auto' or 'python'")
        self.system = system
        self.loop = loop
        self.components = list(components)
        self.by_name = {c.name: c for c in self.components}
        if len(self.by_name) != len(self.components):
            raise ConfigurationError("component names must be unique")
        self.connections = list(connections)
        self.parameters = {k: dict(v) for k, v in (parameters or {}).items()}
        self.plan = self._make_plan()
        self._runs = 0

    def _make_plan(self):
        problems = []
        for comp_name in self.parameters:
            if comp_name not in self.by_name:
                problems.append(f"parameters for unknown component {comp_name!r}")
        fed = {}
        out_index = {}
        for c in self.components:
            out_index[c.name] = {n: i for i, n in enumerate(c.output_names)}
        incoming = {c.name: [] for c in self.components}
        for conn in self.connections:
            src = self.by_name.get(conn.source)
            dst = self.by_name.get(conn.destination)
            if src is None or dst is None:
                missing = conn.source if src is None else conn.destination
                problems.append(f"{conn}: no component named {missing!r}")
                continue
            if conn.output not in out_index[src.name]:
                problems.append(f"{conn}: {src.name} has no output {conn.output!r}")
            if conn.input not in dst.input_names:
                problems.append(f"{conn}: {dst.name} has no input {conn.input!r}")
            if not (math.isfinite(conn.gain) and math.isfinite(conn.offset)):
                problems.append(f"{conn}: gain and offset must be finite numbers")
            key = (conn.destination, conn.input)
            if key in fed:
                problems.append(f"{conn}: input already fed by {fed[key]}")
            fed[key] = conn
            incoming[dst.name].append(conn)
        if problems:
            raise ConfigurationError("invalid system: " + "; ".join(problems))
        plan = []
        order = {c.name: i for i, c in enumerate(self.components)}
        for i, c in enumerate(self.components):
            groups = []
            for backward in (False, True):
                conns = [x for x in incoming[c.name] if (order[x.source] >= i) == backward]
                sources = [(order[x.source], out_index[x.source][x.output]) for x in conns]
                handles = c.input_handles([x.input for x in conns]) if conns else None
                # (gain, offset) per input, or None when every connection is the identity,
                # so that untransformed loops pay nothing for the feature.
                transform = (None if all(x.is_identity for x in conns)
                             else [(x.gain, x.offset) for x in conns])
                groups.append(InputGroup(handles, sources, transform))
            plan.append(PlanEntry(c, *groups))
        return plan

    def check(self, settings: Settings, parameters: Mapping[str, Mapping[str, object]]) -> None:
        """ConfigurationError naming every problem of this run's settings and parameters
        with this system (stop outputs, threshold parameter, rates' components)."""
        problems = settings.problems()
        problems += [f"parameters for unknown component {n!r}" for n in parameters
                     if n not in self.by_name]
        if settings.stop_signal is not None:
            comp, out = settings.stop_signal
            if comp not in self.by_name or out not in self.by_name[comp].output_names:
                problems.append(f"stop_signal {comp}.{out}: no such output")
        for label, cond in (("stop_when", settings.stop_when), ("limit", settings.limit)):
            if cond is None or settings.problems():
                continue
            comp, out = cond[:2]
            if comp not in self.by_name or out not in self.by_name[comp].output_names:
                problems.append(f"{label} {comp}.{out}: no such output")
            x = cond[3]
            if isinstance(x, tuple) and comp in self.by_name and x[0] not in parameters.get(
                    comp, {}) and x[0] not in getattr(self.by_name[comp], "variables", {}):
                problems.append(f"{label} {comp}.{out}: its threshold parameter {x[0]!r} is "
                                "neither set nor a variable of the component")
        problems += [f"rates for unknown component {n!r}" for n in dict(settings.rates)
                     if n not in self.by_name]
        if problems:
            raise ConfigurationError("; ".join(problems))

    def _threshold(self, settings: Settings, parameters, cond="stop_when") -> float | None:
        """The stop condition's (or the limit's) threshold as a number (a (parameter, a, b)
        threshold: a times that parameter's value in this run, its start value when not set,
        plus b)."""
        if getattr(settings, cond) is None:
            return None
        comp, _out, _op, when_x = getattr(settings, cond)[:4]
        if isinstance(when_x, tuple):
            pname, a, b = when_x
            value = parameters.get(comp, {}).get(pname)
            if value is None:
                value = getattr(self.by_name[comp], "variables", {})[pname].start
            when_x = a * float(value) + b
        return when_x

    def _schedule(self, settings: Settings, outputs):
        """The algorithm of this run: TimedSchedule when any component has a rate, a latency
        or a jitter, else PlainSchedule (cosim/master/schedules.py)."""
        h = float(settings.comm_step)
        rates = [int(dict(settings.rates).get(c.name, 1)) for c in self.components]
        delays = [int(dict(settings.latency).get(c.name, 0)) for c in self.components]
        jitters = [float(dict(settings.jitter).get(c.name, 0.0)) for c in self.components]
        if any(n != 1 for n in rates) or any(delays) or any(jitters):
            return TimedSchedule(self.plan, outputs, settings.scheme, h, rates, delays,
                                 jitters, settings.jitter_seed)
        return PlainSchedule(self.plan, outputs, settings.scheme, h)

    def run(self, settings: Settings = Settings(),
            parameters: Mapping[str, Mapping[str, object]] | None = None) -> Result:
        """Initialize every component, run to the stop signal or stop time, return the record.

        parameters, when given, replace the master's parameters for this run only.
        """
        params = self.parameters if parameters is None else parameters
        self.check(settings, params)
        if self._runs:
            for c in self.components:
                c.reset()
        self._runs += 1

        t0, h = float(settings.start_time), float(settings.comm_step)
        for c in self.components:
            c.initialize(t0, params.get(c.name, {}))
        when_x = self._threshold(settings, params)
        limit_x = self._threshold(settings, params, "limit")
        self._watch_stops(settings, when_x)

        # this run's loop in C, if it covers it (the limit: its record cut where it holds)
        try:
            compiled = run_compiled(self, settings, when_x)
        except CosimulationError as err:
            if _cut_at_limit(err.partial, settings, limit_x) is None:
                raise
            compiled = err.partial  # the limit was crossed before the failure
        if compiled is not None:
            _cut_at_limit(compiled, settings, limit_x)
            if when_x is not None:
                compiled.metadata["stop_threshold"] = when_x
            if limit_x is not None:
                compiled.metadata["limit_threshold"] = limit_x
            return compiled

        rec = Recorder(self.components)
        stop_col = when_col = when_op = None
        if settings.stop_signal is not None:
            stop_col = rec.column(*settings.stop_signal)
        if settings.stop_when is not None:
            comp, out, op, _x = settings.stop_when
            when_col, when_op = rec.column(comp, out), OPERATORS[op]
        limit_col = limit_op = None
        if settings.limit is not None:
            comp, out, op = settings.limit[:3]
            limit_col, limit_op = rec.column(comp, out), OPERATORS[op]
        n_max = max(0, math.floor((settings.stop_time - t0) / h + 1e-9))
        rec.stream(self.components, n_max + 1, t0, h)
        outputs = [None] * len(self.plan)
        schedule = self._schedule(settings, outputs)
        schedule.where = rec.live_header  # None unless a process watches (live_rows)
        exchange, step = schedule.exchange, schedule.step

        def result(ended_by):
            time, columns, samples = rec.record_so_far(schedule.sampled)
            return Result(time, columns, settings, ended_by, k, samples=samples)

        k, t, ended_by = 0, t0, STOP_TIME
        terminated: dict[str, float] = {}  # component -> the time its state reached
        try:
            schedule.first()  # consistent inputs at t0, whatever the scheme
            while True:
                t = t0 + k * h
                if k > 0:
                    exchange(k)
                row = rec.record(t, outputs)
                if stop_col is not None and row[stop_col] != 0.0:
                    ended_by = STOP_SIGNAL
                    break
                if when_col is not None and when_op(row[when_col], when_x):
                    ended_by = STOP_CONDITION
                    break
                if limit_col is not None and limit_op(row[limit_col], limit_x):
                    ended_by = GROUND
                    break
                if terminated:
                    ended_by = TERMINATE_SIMULATION
                    break
                if k >= n_max:
                    break
                errors = step(t, terminated)
                if errors:
                    raise CosimulationError(t, errors, result(ERROR))
                k += 1
        except ComponentError as exc:
            raise CosimulationError(t, [exc], result(ERROR)) from None
        out = result(ended_by)
        if when_x is not None:
            out.metadata["stop_threshold"] = when_x
        if limit_x is not None:
            out.metadata["limit_threshold"] = limit_x
        if terminated:
            out.metadata["terminated"] = dict(terminated)
            stopper = self._stop_owner(settings, ended_by)
            if stopper in terminated and getattr(self.by_name[stopper], "stopped_by",
                                                 None) in ("watch", "terminate"):
                # a Model Exchange component stopped where the master's integrator located
                # the end (a watched stop, or the FMU's terminate at an event there): its
                # state is there, no interpolation after it
                out.metadata["end_event"] = {"component": stopper,
                                             "time": terminated[stopper]}
        return out

    @staticmethod
    def _stop_owner(settings: Settings, ended_by: str) -> str | None:
        if ended_by == STOP_SIGNAL and settings.stop_signal is not None:
            return settings.stop_signal[0]
        if ended_by == STOP_CONDITION and settings.stop_when is not None:
            return settings.stop_when[0]
        return None

    def _watch_stops(self, settings: Settings, when_x) -> None:
        """Hand this run's stops to the components (Component.watch): those that locate them
        inside a step keep them (a Model Exchange FMU, whose states the master integrates:
        ModelExchange.watch); the others are stopped at communication points as before."""
        stops: dict[str, list] = {}
        if settings.stop_signal is not None:
            comp, out = settings.stop_signal
            stops.setdefault(comp, []).append((out, _nonzero))
        if settings.stop_when is not None:
            comp, out, op, _x = settings.stop_when
            test = OPERATORS[op]
            stops.setdefault(comp, []).append((out, lambda v, t=test, x=when_x: t(v, x)))
        for c in self.components:
            c.watch(stops.get(c.name, []))

    def close(self) -> None:
        """Free every component (collects and re-raises the first failure at the end)."""
        first = None
        for c in self.components:
            try:
                c.close()
            except Exception as exc:  # free the others regardless
                first = first or exc
        if first is not None:
            raise first

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
