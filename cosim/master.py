"""A fixed-step co-simulation master.

The master knows components, connections and a clock; it does not know what they model.

Communication points are t_k = t0 + k h, computed from the integer k (never accumulated).
At each t_k the master exchanges values, records every output, checks the stop signal,
and then steps every component from t_k to t_k + h.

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

Both schemes start with one Gauss-Seidel exchange at t0 after initialization, so that every
input has a consistent value before the first step. A component that fails (an FMI call
returns discard, error or fatal) stops the run; the master first finishes the step for the
other components so that every failure at that point is reported together, and the result
recorded so far travels with the error.
"""

from __future__ import annotations

import math
import zlib
from collections import deque
from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from .component import Component
from .errors import ComponentError, ConfigurationError, CosimulationError

SCHEMES = ("gauss-seidel", "jacobi")
_OPS = {"<=": lambda a, b: a <= b, "<": lambda a, b: a < b,
        ">=": lambda a, b: a >= b, ">": lambda a, b: a > b}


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

    def problems(self) -> list[str]:
        out = []
        if self.stop_when is not None:
            sw = tuple(self.stop_when)
            x = sw[3] if len(sw) == 4 else None
            if isinstance(x, tuple) and len(x) == 3 and isinstance(x[0], str):
                x = x[1] + x[2]  # (parameter, a, b): its numbers must be finite
            if len(sw) != 4 or sw[2] not in _OPS or not (
                    isinstance(x, (int, float)) and math.isfinite(x)):
                out.append(f"stop_when = {self.stop_when!r}: must be (component, output, op, "
                           "finite threshold) with op one of " + ", ".join(_OPS))
        rates = dict(self.rates)
        for name, n in rates.items():
            if isinstance(n, bool) or not isinstance(n, int) or n < 1:
                out.append(f"rates[{name!r}] = {n!r}: must be a whole number of base steps >= 1")
        h = self.comm_step
        h_ok = isinstance(h, (int, float)) and math.isfinite(h) and h > 0.0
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
        if not (isinstance(self.comm_step, (int, float)) and math.isfinite(self.comm_step)
                and self.comm_step > 0.0):
            out.append(f"comm_step = {self.comm_step}: must be a finite number > 0 s")
        if self.scheme not in SCHEMES:
            out.append(f"scheme = {self.scheme!r}: must be one of {', '.join(SCHEMES)}")
        if not (math.isfinite(self.start_time) and math.isfinite(self.stop_time)
                and self.stop_time > self.start_time):
            out.append(f"stop_time = {self.stop_time}: must be finite and after "
                       f"start_time = {self.start_time}")
        return out


@dataclass
class Result:
    """What a run recorded: one row per communication point.

    time[k] = t0 + k h; columns["component.output"][k] is that output at t_k (after the
    exchange at t_k). `ended_by` is 'stop-signal', 'stop-condition', 'terminate-simulation'
    (a component's FMU asked to end: metadata['terminated'] = {component: the time its state
    reached}) or 'stop-time'.
    """

    time: np.ndarray
    columns: dict[str, np.ndarray]
    settings: Settings
    ended_by: str
    steps: int
    metadata: dict = field(default_factory=dict)
    # base-step indices at which each component sampled (exchanged and stepped), for the
    # components whose samples are not every row (multi-rate, jitter)
    samples: dict[str, np.ndarray] = field(default_factory=dict)

    def __getitem__(self, key: str) -> np.ndarray:
        try:
            return self.columns[key]
        except KeyError:
            raise KeyError(f"no recorded output {key!r}; have {', '.join(self.columns)}") from None

    def final(self, key: str) -> float:
        return float(self[key][-1])


_MASK64 = (1 << 64) - 1


def _splitmix64(x: int) -> int:
    x = (x + 0x9E3779B97F4A7C15) & _MASK64
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & _MASK64
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & _MASK64
    return x ^ (x >> 31)


def jitter_draw(seed: int, component: str, j: int) -> float:
    """u_j in [-1, 1], uniform: a pure function of (seed, component name, sample j)."""
    key = zlib.crc32(component.encode())
    x = _splitmix64((seed * 0x632BE59BD9B4E019 + key * 0x8CB92BA72F3D8DD7 + j) & _MASK64)
    return ((x >> 11) / 9007199254740991.0) * 2.0 - 1.0  # (x >> 11) / (2**53 - 1)


def jitter_offset(seed: int, component: str, j: int, jitter: float, h: float) -> int:
    """Whole base steps by which sample j moves (0 for sample 0)."""
    if j == 0 or jitter == 0.0:
        return 0
    x = jitter_draw(seed, component, j) * jitter / h
    return int(math.floor(x + 0.5)) if x >= 0.0 else -int(math.floor(-x + 0.5))


class _Schedule:
    """The base steps at which one component samples: s_j = j N + m_j (m_j: jitter).
    at(k), called with k = 0, 1, 2, ... in order, says whether k is a sample; length is
    the number of base steps from the current sample to the next."""

    __slots__ = ("n", "offset", "j", "current", "next")

    def __init__(self, n: int, offset=None):
        self.n, self.offset = n, offset
        self.j, self.current = 0, 0
        self.next = self._s(1)

    def _s(self, j: int) -> int:
        return j * self.n + (self.offset(j) if self.offset is not None else 0)

    def at(self, k: int) -> bool:
        if k == self.next:
            self.j += 1
            self.current, self.next = self.next, self._s(self.j + 1)
        return k == self.current

    @property
    def length(self) -> int:
        return self.next - self.current


class _Recorder:
    """Rows of floats, kept as Python lists while running (appending a list is cheaper than
    writing a numpy row) and turned into one array at the end."""

    def __init__(self, width: int):
        self.width = width
        self.data: list[list[float]] = []
        self.add = self.data.append

    def rows(self) -> np.ndarray:
        return np.array(self.data, dtype=float).reshape(len(self.data), self.width)


class Master:
    """Runs a system of components with fixed communication steps.

    components: in Gauss-Seidel order. connections: source.output -> destination.input,
    each input fed at most once. parameters: {component: {variable: value}}.
    """

    system = None  # the SystemDescription it was opened from, if any
    loop = "auto"  # "python": never the compiled exchange loop (cosim/fastloop.py)

    def __init__(self, components: Sequence[Component], connections: Sequence[Connection],
                 parameters: Mapping[str, Mapping[str, object]] | None = None):
        self.components = list(components)
        self.by_name = {c.name: c for c in self.components}
        if len(self.by_name) != len(self.components):
            raise ConfigurationError("component names must be unique")
        self.connections = list(connections)
        self.parameters = {k: dict(v) for k, v in (parameters or {}).items()}
        self._plan = self._make_plan()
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
                groups.append((handles, sources, transform))
            plan.append((c, *groups[0], *groups[1]))
        return plan

    def run(self, settings: Settings = Settings(),
            parameters: Mapping[str, Mapping[str, object]] | None = None) -> Result:
        """Initialize every component, run to the stop signal or stop time, return the record.

        parameters, when given, replace the master's parameters for this run only.
        """
        params = self.parameters if parameters is None else parameters
        problems = settings.problems()
        problems += [f"parameters for unknown component {n!r}" for n in params
                     if n not in self.by_name]
        if settings.stop_signal is not None:
            comp, out = settings.stop_signal
            if comp not in self.by_name or out not in self.by_name[comp].output_names:
                problems.append(f"stop_signal {comp}.{out}: no such output")
        if settings.stop_when is not None and not settings.problems():
            comp, out = settings.stop_when[:2]
            if comp not in self.by_name or out not in self.by_name[comp].output_names:
                problems.append(f"stop_when {comp}.{out}: no such output")
            x = settings.stop_when[3]
            if isinstance(x, tuple) and comp in self.by_name and x[0] not in params.get(
                    comp, {}) and x[0] not in getattr(self.by_name[comp], "variables", {}):
                problems.append(f"stop_when {comp}.{out}: its threshold parameter {x[0]!r} is "
                                "neither set nor a variable of the component")
        problems += [f"rates for unknown component {n!r}" for n in dict(settings.rates)
                     if n not in self.by_name]
        if problems:
            raise ConfigurationError("; ".join(problems))
        if self._runs:
            for c in self.components:
                c.reset()
        self._runs += 1

        t0, h = float(settings.start_time), float(settings.comm_step)
        for c in self.components:
            c.initialize(t0, params.get(c.name, {}))
        when_x = None
        if settings.stop_when is not None:
            comp, _out, _op, when_x = settings.stop_when
            if isinstance(when_x, tuple):  # (parameter, a, b): this run's parameter value
                pname, a, b = when_x
                value = params.get(comp, {}).get(pname)
                if value is None:
                    value = getattr(self.by_name[comp], "variables", {})[pname].start
                when_x = a * float(value) + b
        from .fastloop import run_compiled  # noqa: PLC0415

        # this run's loop in C, if it covers it
        compiled = run_compiled(self, settings, Result, when_x)
        if compiled is not None:
            if when_x is not None:
                compiled.metadata["stop_threshold"] = when_x
            return compiled

        names = [f"{c.name}.{n}" for c in self.components for n in c.output_names]
        offsets = np.cumsum([0] + [len(c.output_names) for c in self.components])
        stop_col = None
        if settings.stop_signal is not None:
            comp, out = settings.stop_signal
            ci = self.components.index(self.by_name[comp])
            stop_col = offsets[ci] + self.by_name[comp].output_names.index(out)
        when_col = when_op = None
        if settings.stop_when is not None:
            comp, out, op, _x = settings.stop_when
            ci = self.components.index(self.by_name[comp])
            when_col = offsets[ci] + self.by_name[comp].output_names.index(out) + 1
            when_op = _OPS[op]
        rec = _Recorder(len(names) + 1)
        plan = self._plan
        n_max = max(0, math.floor((settings.stop_time - t0) / h + 1e-9))
        outputs = [None] * len(plan)

        def values(sources, transform):
            if transform is None:
                return [outputs[j][p] for j, p in sources]
            return [outputs[j][p] * g + o for (j, p), (g, o) in zip(sources, transform)]

        # bound methods looked up once: this runs every communication step
        forward = [(i, c.set_inputs, h1, s1, t1, c.get_outputs)
                   for i, (c, h1, s1, t1, _h2, _s2, _t2) in enumerate(plan)]
        backward = [(c.set_inputs, h2, s2, t2) for c, _h1, _s1, _t1, h2, s2, t2 in plan
                    if h2 is not None]

        def gauss_seidel():
            for i, set_inputs, handles, sources, tf, get_outputs in forward:
                if handles is not None:
                    set_inputs(handles, values(sources, tf))
                outputs[i] = get_outputs()
            for set_inputs, handles, sources, tf in backward:
                set_inputs(handles, values(sources, tf))

        def jacobi():
            for i, entry in enumerate(plan):
                outputs[i] = entry[0].get_outputs()
            for c, h1, s1, t1, h2, s2, t2 in plan:
                for handles, sources, tf in ((h1, s1, t1), (h2, s2, t2)):
                    if handles is not None:
                        c.set_inputs(handles, values(sources, tf))

        exchange = gauss_seidel if settings.scheme == "gauss-seidel" else jacobi
        rates = [int(dict(settings.rates).get(c.name, 1)) for c in self.components]
        delays = [int(dict(settings.latency).get(c.name, 0)) for c in self.components]
        jitters = [float(dict(settings.jitter).get(c.name, 0.0)) for c in self.components]
        general = any(n != 1 for n in rates) or any(delays) or any(jitters)
        schedules = []
        for c, n, jit in zip(self.components, rates, jitters):
            offset = None
            if jit > 0.0:
                def offset(j, name=c.name, jit=jit, seed=settings.jitter_seed):
                    return jitter_offset(seed, name, j, jit, h)
            schedules.append(_Schedule(n, offset))
        if general:
            seen = list(outputs)  # what each component's consumers see (delayed outputs)
            exchange = self._timed_exchange(settings.scheme, outputs, seen, delays)
            values = exchange.values
            first_exchange = exchange.first
        else:
            first_exchange = gauss_seidel

        k, t, ended_by = 0, t0, "stop-time"
        active = [True] * len(plan)
        do_steps = [c.do_step for c in self.components]
        names_c = [c.name for c in self.components]
        terminated: dict[str, float] = {}  # component -> the time its state reached
        sampled = {c.name: [0] for c, s in zip(self.components, schedules)
                   if s.n != 1 or s.offset is not None}
        sampled_index = [(i, sampled[c.name]) for i, c in enumerate(self.components)
                         if c.name in sampled]
        try:
            first_exchange()  # consistent inputs at t0, whatever the scheme
            for s in schedules:
                s.at(0)
            while True:
                t = t0 + k * h
                if k > 0:
                    if general:
                        active = [s.at(k) for s in schedules]
                        exchange(k, active)
                        for i, ks in sampled_index:
                            if active[i]:
                                ks.append(k)
                    else:
                        exchange()
                row = [t]
                for o in outputs:
                    row += o
                rec.add(row)
                if stop_col is not None and row[stop_col + 1] != 0.0:
                    ended_by = "stop-signal"
                    break
                if when_col is not None and when_op(row[when_col], when_x):
                    ended_by = "stop-condition"
                    break
                if terminated:
                    ended_by = "terminate-simulation"
                    break
                if k >= n_max:
                    break
                errors = []
                if general:
                    for c, s, on in zip(self.components, schedules, active):
                        if not on:
                            continue  # inside its sample period: still stepping
                        try:
                            reached = c.do_step(t, s.length * h)
                            if reached is not None:
                                terminated[c.name] = reached
                        except ComponentError as exc:
                            errors.append(exc)
                else:  # every component steps every h: the hot path of a plain loop
                    for i, do_step in enumerate(do_steps):
                        try:
                            if (reached := do_step(t, h)) is not None:
                                terminated[names_c[i]] = reached
                        except ComponentError as exc:
                            errors.append(exc)
                if errors:
                    raise CosimulationError(t, errors, self._result(rec, names, settings,
                                                                    "error", k, sampled))
                k += 1
        except ComponentError as exc:
            raise CosimulationError(t, [exc], self._result(rec, names, settings, "error", k,
                                                           sampled)) from None
        result = self._result(rec, names, settings, ended_by, k, sampled)
        if when_x is not None:
            result.metadata["stop_threshold"] = when_x
        if terminated:
            result.metadata["terminated"] = dict(terminated)
        return result

    def _timed_exchange(self, scheme, outputs, seen, delays):
        """The exchange at base step k when components sample at their own instants
        (multi-rate, jitter) or their outputs arrive late (latency): only the components at
        a sample instant (active[i]) have inputs set and outputs read; the others' outputs
        and inputs stay as they were (held). Consumers read `seen`: a component's outputs as
        they arrive after its latency. Gauss-Seidel and Jacobi keep their meaning among the
        components that take part."""
        plan = self._plan
        queues = [deque() if d else None for d in delays]

        def values(sources, transform):
            if transform is None:
                return [seen[j][p] for j, p in sources]
            return [seen[j][p] * g + o for (j, p), (g, o) in zip(sources, transform)]

        def read(i, k, now):
            outputs[i] = fresh = plan[i][0].get_outputs()
            if queues[i] is None or now:
                seen[i] = fresh
            else:
                queues[i].append((k + delays[i], fresh))

        def arrive(k):
            for i, q in enumerate(queues):
                while q and q[0][0] <= k:
                    seen[i] = q.popleft()[1]

        def exchange(k, active, scheme=scheme, now=False):
            arrive(k)
            if scheme == "gauss-seidel":
                for i, (c, handles, sources, tf, _bh, _bs, _bt) in enumerate(plan):
                    if active[i]:
                        if handles is not None:
                            c.set_inputs(handles, values(sources, tf))
                        read(i, k, now)
                groups = [(i, p[4], p[5], p[6]) for i, p in enumerate(plan)]
            else:
                for i in range(len(plan)):
                    if active[i]:
                        read(i, k, now)
                groups = [(i, p[1], p[2], p[3]) for i, p in enumerate(plan)]
                groups += [(i, p[4], p[5], p[6]) for i, p in enumerate(plan)]
            for i, handles, sources, tf in groups:
                if active[i] and handles is not None:
                    plan[i][0].set_inputs(handles, values(sources, tf))

        def first():
            """Gauss-Seidel at t0, whatever the scheme; the outputs read there count as
            arrived at once (the initial command, applied until the first one arrives)."""
            exchange(0, [True] * len(plan), "gauss-seidel", True)

        exchange.values, exchange.first = values, first
        return exchange

    @staticmethod
    def _result(rec, names, settings, ended_by, k, sampled=None) -> Result:
        rows = rec.rows()
        columns = {n: rows[:, i + 1] for i, n in enumerate(names)}
        samples = {c: np.array([i for i in ks if i < len(rows)], dtype=int)
                   for c, ks in (sampled or {}).items()}
        return Result(rows[:, 0], columns, settings, ended_by, k, samples=samples)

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
