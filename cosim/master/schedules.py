"""The master's algorithm: how values are exchanged and components stepped at each base step.

Two schedules share one interface (Master.run drives them, cosim/master/algorithm.py describes what
each scheme, rate, latency and jitter means):

  first()               the Gauss-Seidel exchange at t0 after initialization (any scheme)
  exchange(k)           the exchange at base step k > 0
  step(t, terminated)   step the components due at t; returns the ComponentErrors raised,
                        and files {component: time reached} of those that asked to end
  sampled               {component: [base steps at which it sampled]}, for the components
                        whose samples are not every base step

PlainSchedule: every component exchanges and steps every base step h (Gauss-Seidel or
Jacobi). TimedSchedule: multi-rate, latency and jitter; N = 1, no latency and no jitter
everywhere is exactly PlainSchedule.

A plan is one PlanEntry per component in the system's order (Master.plan): the component,
the InputGroup of its inputs fed by components earlier in the order (forward) and that of
those fed by itself or later ones (backward).
"""

from __future__ import annotations

import math
import zlib
from collections import deque
from typing import NamedTuple

from ..errors import ComponentError, NonFiniteOutput
from .live_rows import WHERE


class InputGroup(NamedTuple):
    """Some inputs of one component and what feeds them."""

    handles: object  # the component's handles for these inputs, None when there are none
    sources: list  # (component index, output position) feeding each input
    transform: list | None  # (gain, offset) per input, None when every one is the identity


class PlanEntry(NamedTuple):
    """One component of the plan with its forward and backward input groups."""

    component: object
    forward: InputGroup  # fed by components earlier in the order
    backward: InputGroup  # fed by itself or components later in the order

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


class SampleClock:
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


def _reader(outputs):
    """values(sources, transform): the inputs a group receives from `outputs`."""
    def values(sources, transform):
        if transform is None:
            return [outputs[j][p] for j, p in sources]
        return [outputs[j][p] * g + o for (j, p), (g, o) in zip(sources, transform)]
    return values


def checked_outputs(c):
    """c.get_outputs, checked: every value finite (one sum for the common case), else
    NonFiniteOutput naming the component, its FMU file and the first output at fault; so
    that an FMU's NaN stops the run where it is read, not one step later as another
    component's complaint about its input."""
    get, isfinite = c.get_outputs, math.isfinite
    kinds = getattr(c, "output_kinds", None)
    # the columns that can be non-finite: floats (text cells and wide integers cannot)
    numeric = (None if kinds is None or all(k == "float" for k in kinds) else
               [i for i, k in enumerate(kinds) if k == "float"])

    def read():
        values = get()
        checked = values if numeric is None else [values[i] for i in numeric]
        if not isfinite(sum(checked)):  # a NaN or an inf among them (or a sum that overflowed)
            for name, v in zip(c.output_names, values):
                if isinstance(v, float) and not isfinite(v):
                    path = getattr(c, "path", None)
                    raise NonFiniteOutput(c.name, getattr(path, "name", "") if path else "",
                                          name, v)
        return values
    return read


def _set_after_read(plan):
    """(index, get_outputs) of the components whose inputs the Gauss-Seidel exchange sets
    after reading their outputs (a backward group): after the exchange at t0 they are read
    again, for the row at t0 only (Master.run)."""
    return [(i, checked_outputs(entry.component)) for i, entry in enumerate(plan)
            if entry.backward.handles is not None]


class PlainSchedule:
    """Every component exchanges and steps every base step h."""

    def __init__(self, plan, outputs, scheme: str, h: float):
        self.sampled: dict = {}
        values = _reader(outputs)
        # bound methods looked up once: this runs every communication step
        forward = [(i, c.set_inputs, h1, s1, t1, checked_outputs(c))
                   for i, (c, (h1, s1, t1), _back) in enumerate(plan)]
        backward = [(c.set_inputs, h2, s2, t2) for c, _fwd, (h2, s2, t2) in plan
                    if h2 is not None]

        def gauss_seidel(k=0):
            for i, set_inputs, handles, sources, tf, get_outputs in forward:
                if handles is not None:
                    set_inputs(handles, values(sources, tf))
                outputs[i] = get_outputs()
            for set_inputs, handles, sources, tf in backward:
                set_inputs(handles, values(sources, tf))

        readers = [checked_outputs(entry.component) for entry in plan]

        def jacobi(k=0):
            for i, read in enumerate(readers):
                outputs[i] = read()
            for c, fwd, back in plan:
                for handles, sources, tf in (fwd, back):
                    if handles is not None:
                        c.set_inputs(handles, values(sources, tf))

        late = _set_after_read(plan)

        def first():
            gauss_seidel()
            for i, get_outputs in late:
                outputs[i] = get_outputs()

        self.first = first
        self.exchange = gauss_seidel if scheme == "gauss-seidel" else jacobi
        self._h = h
        self._do_steps = [entry.component.do_step for entry in plan]
        self._names = [entry.component.name for entry in plan]

    # live_rows' header (Master.run sets it when this process keeps one): the index + 1 of
    # the component being stepped goes into where[WHERE], for a process watching a crash
    where = None

    def step(self, t: float, terminated: dict) -> list:
        h, names, errors, where = self._h, self._names, [], self.where
        for i, do_step in enumerate(self._do_steps):
            if where is not None:
                where[WHERE] = i + 1
            try:
                if (reached := do_step(t, h)) is not None:
                    terminated[names[i]] = reached
            except ComponentError as exc:
                errors.append(exc)
        return errors


class TimedSchedule:
    """Components sample at their own instants (multi-rate, jitter) and their outputs may
    arrive late (latency): at base step k only the components at a sample instant have
    inputs set and outputs read; the others' outputs and inputs stay as they were (held).
    Consumers read `seen`: a component's outputs as they arrive after its latency.
    Gauss-Seidel and Jacobi keep their meaning among the components that take part."""

    def __init__(self, plan, outputs, scheme: str, h: float, rates, delays, jitters,
                 jitter_seed: int):
        self._plan, self._outputs, self._scheme, self._h = plan, outputs, scheme, h
        self._delays = delays
        self._seen = list(outputs)  # what each component's consumers see (delayed outputs)
        self._queues = [deque() if d else None for d in delays]
        self._values = _reader(self._seen)
        self.clocks = []
        for (c, *_), n, jit in zip(plan, rates, jitters):
            offset = None
            if jit > 0.0:
                def offset(j, name=c.name, jit=jit, seed=jitter_seed):
                    return jitter_offset(seed, name, j, jit, h)
            self.clocks.append(SampleClock(n, offset))
        self.sampled = {entry.component.name: [0] for entry, s in zip(plan, self.clocks)
                        if s.n != 1 or s.offset is not None}
        self._sampled_index = [(i, self.sampled[entry.component.name]) for i, entry in enumerate(plan)
                               if entry.component.name in self.sampled]
        self.active = [True] * len(plan)
        self._readers = [checked_outputs(entry.component) for entry in plan]

    def _read(self, i, k, now):
        self._outputs[i] = fresh = self._readers[i]()
        if self._queues[i] is None or now:
            self._seen[i] = fresh
        else:
            self._queues[i].append((k + self._delays[i], fresh))

    def _arrive(self, k):
        for i, q in enumerate(self._queues):
            while q and q[0][0] <= k:
                self._seen[i] = q.popleft()[1]

    def _exchange(self, k, active, scheme, now=False):
        plan, values = self._plan, self._values
        self._arrive(k)
        if scheme == "gauss-seidel":
            for i, (c, (handles, sources, tf), _back) in enumerate(plan):
                if active[i]:
                    if handles is not None:
                        c.set_inputs(handles, values(sources, tf))
                    self._read(i, k, now)
            groups = [(i, *p.backward) for i, p in enumerate(plan)]
        else:
            for i in range(len(plan)):
                if active[i]:
                    self._read(i, k, now)
            groups = [(i, *p.forward) for i, p in enumerate(plan)]
            groups += [(i, *p.backward) for i, p in enumerate(plan)]
        for i, handles, sources, tf in groups:
            if active[i] and handles is not None:
                plan[i].component.set_inputs(handles, values(sources, tf))

    def first(self):
        """Gauss-Seidel at t0, whatever the scheme; the outputs read there count as arrived
        at once (the initial command, applied until the first one arrives). The outputs of
        those whose inputs were set after their outputs were read are read again for the
        row at t0 (what the consumers received is unchanged)."""
        self._exchange(0, [True] * len(self._plan), "gauss-seidel", True)
        for i, get_outputs in _set_after_read(self._plan):
            self._outputs[i] = get_outputs()
        for s in self.clocks:
            s.at(0)

    def exchange(self, k: int):
        self.active = active = [s.at(k) for s in self.clocks]
        self._exchange(k, active, self._scheme)
        for i, ks in self._sampled_index:
            if active[i]:
                ks.append(k)

    where = None  # as PlainSchedule's

    def step(self, t: float, terminated: dict) -> list:
        errors, where = [], self.where
        for i, ((c, *_), s, on) in enumerate(zip(self._plan, self.clocks, self.active)):
            if not on:
                continue  # inside its sample period: still stepping
            if where is not None:
                where[WHERE] = i + 1
            try:
                reached = c.do_step(t, s.length * self._h)
                if reached is not None:
                    terminated[c.name] = reached
            except ComponentError as exc:
                errors.append(exc)
        return errors


__all__ = ["PlainSchedule", "SampleClock", "TimedSchedule", "jitter_draw", "jitter_offset"]
