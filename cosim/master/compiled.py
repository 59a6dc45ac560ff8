"""The master's step loop compiled: Master.run's exchange, stepping, stop checks and
recording in C (cosim/master/compiled_loop.c), calling the FMI functions of FMUs that fmpy
loaded, instantiated and initialized, through the function pointers fmpy resolved.

Master.run calls run_compiled(master, settings, when_x) once its components are
initialized; it returns the Result (or raises CosimulationError, with the partial result,
as the Python loop does), or None when this run is not for the compiled loop, and the
Python loop runs it. Covered: FMI 2.0 and 3.0
co-simulation FMUs with a native binary, FMI 2.0 and 3.0 Model Exchange FMUs with a native
binary (integrated in C between communication points: me_integrator.c, compiled_me.py, the
Python ME path's RK45 steps and events), constant sources (the floor flights' command),
Gauss-Seidel and Jacobi, multi-rate, latency, jitter, gains and offsets, the stop signal
and stop condition, an FMU's request to terminate. Every Real output is checked finite as
it is read (NonFiniteOutput, as the Python loop's schedules do), and with live_rows on
(entry-cosim run's child, a campaign's workers) the rows, the time reached and the component
being called are written where a watching process reads them after a crash. Not covered
(the Python loop, said once per reason in the log `entry_cosim.master.compiled`): outputs or
connected inputs of other types than Real/Float64, Integer/Int32 and Boolean scalars
(Float32, 8-, 16- and 64-bit integers, Enumeration, String, Binary, arrays: a component's
compiled_problem),
pythonfmu FMUs (their time is spent inside the FMU), a Model Exchange FMU asked for DOP853,
any other component class (user components), and a machine without a C compiler.

The library (compiled_loop.c and me_integrator.c) is compiled on first use with the C
compiler the native FMUs use, into $ENTRY_COSIM_CACHE (default: ~/.cache/entry-cosim), named
by a hash of its sources and flags
(`entry-cosim build` compiles it too). ENTRY_COSIM_LOOP=python turns the compiled loop off;
Master.loop = "python" does the same for one master.
"""

from __future__ import annotations

import ctypes
import hashlib
import logging
import math
import os
import subprocess
import tempfile
import weakref
import zlib
from ctypes import POINTER, c_double, c_int32, c_int64, c_uint32, c_uint64, c_void_p
from pathlib import Path

import numpy as np

from ..components.constant import ConstantSource
from ..components.fmu import FmuComponent
from ..errors import ComponentError, CosimulationError, NonFiniteOutput
from . import live_rows
from .comparisons import CODES
from .compiled_me import MePlant
from .result import ERROR, STOP_CONDITION, STOP_SIGNAL, STOP_TIME, TERMINATE_SIMULATION, Result
from ..fmu_src.native import binaries

LOG = logging.getLogger("entry_cosim.master.compiled")
FLAGS = ("-O2", "-std=c99", "-ffp-contract=off", "-fno-fast-math", "-Wall", "-shared", "-fPIC")
TERMINATED = TERMINATE_SIMULATION  # ended_by when an FMU asked to end it (as Master.run)
_ENDED = {0: STOP_TIME, 1: STOP_SIGNAL, 2: STOP_CONDITION, 3: TERMINATED}
_KIND = {"Float64": "Real", "Int32": "Integer"}
_FIELDS = {"Real": ("n_real", "vr_real"), "Integer": ("n_int", "vr_int"),
           "Boolean": ("n_bool", "vr_bool")}


class _Comp(ctypes.Structure):
    _fields_ = [("kind", c_int32), ("n_real", c_int32), ("n_int", c_int32), ("n_bool", c_int32),
                ("instance", c_void_p),
                ("get_real", c_void_p), ("get_int", c_void_p), ("get_bool", c_void_p),
                ("set_real", c_void_p), ("do_step", c_void_p),
                ("vr_real", c_void_p), ("vr_int", c_void_p), ("vr_bool", c_void_p),
                ("constant", c_void_p),
                ("out_offset", c_int32), ("n_out", c_int32),
                ("n_in", c_int32 * 2), ("in_vr", c_void_p * 2), ("in_src", c_void_p * 2),
                ("in_gain", c_void_p * 2), ("in_off", c_void_p * 2),
                ("rate", c_int32), ("delay", c_int32), ("jitter", c_double),
                ("jitter_key", c_uint64), ("sampled", c_int32),
                ("samples", c_void_p), ("n_samples", c_int64), ("terminated", c_int32),
                ("on_stop", c_void_p), ("reached", c_double), ("stopped", c_int32),
                ("me", c_void_p)]


# per master, what it prepared for the compiled loop (False: the Python loop flies it)
_PREPARED: "weakref.WeakKeyDictionary" = weakref.WeakKeyDictionary()

_STOP_CB = ctypes.CFUNCTYPE(c_int32, c_int32, c_double, c_double, POINTER(c_double))


def _stop_callback(comps, kinds):
    """compiled_loop.c's stop_cb for these components: the FMU's own stop decided, and the
    component left, as its do_step leaves it (an FmuComponent in co-simulation)."""
    def on_stop(i, t, h, reached):
        try:
            c = comps[i]
            if kinds[i] == 2:
                # FMI 2.0: a discard is the FMU's stop when it logged no error and says
                # fmi2Terminated; the time reached is its fmi2LastSuccessfulTime
                if any(level >= 3 for level, _ in c.messages) or not c.fmi_status("Boolean", 3):
                    return 0
                last = c.fmi_status("Real", 2)
                reached[0] = float(last) if last is not None else t + h
            c.mark_stopped()
            c.messages.clear()
            return 1
        except Exception:  # noqa: BLE001 (a callback must not raise into C)
            return 0
    return _STOP_CB(on_stop)


class _Run(ctypes.Structure):
    _fields_ = [("n_comp", c_int32), ("n_cols", c_int32), ("scheme", c_int32),
                ("general", c_int32), ("t0", c_double), ("h", c_double), ("n_max", c_int64),
                ("stop_col", c_int32), ("when_col", c_int32), ("when_op", c_int32),
                ("_pad", c_int32), ("when_x", c_double), ("jitter_seed", c_uint64),
                ("rows", c_void_p), ("n_rows", c_int64), ("k", c_int64),
                ("ended", c_int32), ("n_err", c_int32), ("t_err", c_double),
                ("err_comp", c_void_p), ("err_func", c_void_p), ("err_status", c_void_p),
                ("err_h", c_void_p), ("where", c_void_p)]


_LIB: list = []  # [ctypes function] once loaded, [None] when it cannot be
_SAID: set = set()


def _say_once(reason: str) -> None:
    if reason not in _SAID:
        _SAID.add(reason)
        LOG.info("the Python exchange loop runs this system: %s", reason)


def cache_dir() -> Path:
    return Path(os.environ.get("ENTRY_COSIM_CACHE") or Path.home() / ".cache" / "entry-cosim")


def source() -> Path:
    """compiled_loop.c, package data beside this module (installed or in the repository)."""
    return Path(__file__).resolve().parent / "compiled_loop.c"


def me_sources() -> tuple[Path, Path]:
    """me_integrator.c and its header (Model Exchange plants), compiled with the loop."""
    here = Path(__file__).resolve().parent
    return here / "me_integrator.c", here / "me_integrator.h"


def library_path() -> Path:
    text = b"".join(p.read_bytes() for p in (source(), *me_sources()))
    digest = hashlib.sha256(text + " ".join(FLAGS).encode()).hexdigest()[:16]
    return cache_dir() / f"libentry_fastloop-{digest}.so"


def build_library(force: bool = False) -> Path:
    """Compile the loop into the cache (atomically: workers may do it at the same time)."""

    out = library_path()
    if out.exists() and not force:
        return out
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=".so", dir=out.parent)
    os.close(fd)
    try:
        me_c, me_h = me_sources()
        proc = subprocess.run([binaries.compiler(), *FLAGS, f"-I{me_h.parent}", str(source()),
                               str(me_c), "-o", tmp, "-lm"],
                              check=False, capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(f"compiling {source().name} failed: {proc.stderr.strip()[:400]}")
        os.replace(tmp, out)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return out


def _library():
    if not _LIB:
        try:
            lib = ctypes.CDLL(str(build_library()))
            f = lib.efl_run_loop
            f.argtypes = [POINTER(_Run), POINTER(_Comp)]
            f.restype = ctypes.c_int
            lib.eme_work_size.argtypes = [c_int32, c_int32]
            lib.eme_work_size.restype = c_int64
            f.work_size = lib.eme_work_size
            _LIB.append(f)
        except (RuntimeError, OSError) as exc:
            _LIB.append(None)
            _say_once(f"the compiled loop is not available ({exc}); it needs a C compiler "
                      "(cc, gcc or clang)")
    return _LIB[0]


class _Prepared:
    """What the C loop needs of one master's components and plan (kept for its life)."""

    def __init__(self, master, kinds, work_size):
        self.keep = []  # ctypes and numpy objects the structures point into
        self.kinds = list(kinds)
        self.me = {}  # index -> MePlant: the Model Exchange components
        comps = master.components
        self.offsets = [0]
        for c in comps:
            self.offsets.append(self.offsets[-1] + len(c.output_names))
        self.n_cols = self.offsets[-1]
        self.array = (_Comp * len(comps))()
        self.constants = []
        self.fmus = [(i, c) for i, (c, kind) in enumerate(zip(comps, kinds)) if kind]
        for i, (c, kind) in enumerate(zip(comps, kinds)):
            s = self.array[i]
            s.kind, s.out_offset, s.n_out = kind, self.offsets[i], len(c.output_names)
            if kind == 0:
                buf = (c_double * max(1, s.n_out))()
                self.constants.append((i, c, buf))
                s.constant = ctypes.addressof(buf)
                self.keep.append(buf)
            elif kind in (4, 5):  # Model Exchange: the API of FMI 2.0 or 3.0, integrated in C
                s.kind = kind - 2
                self._fmu(s, c, s.kind, model_exchange=True)
                self.me[i] = MePlant.bind(c, work_size)
                s.me = self.me[i].address()
            else:
                self._fmu(s, c, kind)
        for i, entry in enumerate(master.plan):
            for g, (handles, sources, tf) in enumerate((entry.forward, entry.backward)):
                if handles is None:
                    continue
                vrs = handles[0]
                cols = np.array([self.offsets[j] + p for j, p in sources], dtype=np.int32)
                self.keep += [vrs, cols]
                self.array[i].n_in[g] = len(sources)
                self.array[i].in_vr[g] = ctypes.addressof(vrs)
                self.array[i].in_src[g] = cols.ctypes.data
                if tf is not None:
                    gain = np.array([x for x, _ in tf], dtype=float)
                    off = np.array([o for _, o in tf], dtype=float)
                    self.keep += [gain, off]
                    self.array[i].in_gain[g] = gain.ctypes.data
                    self.array[i].in_off[g] = off.ctypes.data
        self.names = [f"{c.name}.{n}" for c in comps for n in c.output_names]
        self.on_stop = _stop_callback(list(comps), list(kinds))
        for i, _c in self.fmus:
            self.array[i].on_stop = ctypes.cast(self.on_stop, c_void_p).value

    def _fmu(self, s, c, kind, model_exchange=False):
        dll, s.instance = c.native_handle()
        names = (("fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean", "fmi2SetReal",
                  "fmi2DoStep") if kind == 2 else
                 ("fmi3GetFloat64", "fmi3GetInt32", "fmi3GetBoolean", "fmi3SetFloat64",
                  "fmi3DoStep"))
        if model_exchange:  # no doStep (an ME-only FMU has none): me_integrator.c steps it
            names = names[:4]
        addr = [ctypes.cast(dll[n], c_void_p).value for n in names]
        s.get_real, s.get_int, s.get_bool, s.set_real = addr[:4]
        s.do_step = addr[4] if len(addr) > 4 else None
        by_kind = {"Real": [], "Integer": [], "Boolean": []}
        for name in c.output_names:  # grouped Real, Integer, Boolean as get_outputs reads them
            var = c.variables[name]
            by_kind[_KIND.get(var.type, var.type)].append(var.valueReference)
        for label, vrs in by_kind.items():
            arr = (c_uint32 * max(1, len(vrs)))(*vrs)
            self.keep.append(arr)
            setattr(s, _FIELDS[label][0], len(vrs))
            setattr(s, _FIELDS[label][1], ctypes.addressof(arr))


def _kinds(master):
    """Per component 0 (constant source), 2 or 3 (native co-simulation FMU), 4 or 5 (native
    Model Exchange FMU, FMI 2.0 or 3.0), or a reason it is not for the compiled loop."""
    kinds = []
    for c in master.components:
        if type(c) is ConstantSource:
            kinds.append(0)
        elif type(c) is FmuComponent:
            me = c.interface.model_exchange
            if me and c.interface.solver.method != "RK45":
                return (f"{c.name} is integrated with {c.interface.solver.method}, which only "
                        "the Python loop does")
            if not me and c.is_pythonfmu():
                return f"{c.name} is a pythonfmu FMU"
            if c.compiled_problem:  # types or arrays beyond Real/Float64, Integer/Int32, Boolean
                return f"{c.name}: {c.compiled_problem}, which only the Python loop exchanges"
            kinds.append((3 if c.fmi3 else 2) + (2 if me else 0))
        else:
            return f"{c.name} is a {type(c).__name__}, which only the Python loop steps"
    return kinds


def prepared(master):
    """What the compiled loop prepared for master: a _Prepared, False (the Python loop flies
    it) or None (not decided yet)."""
    return _PREPARED.get(master)


def forget(master) -> None:
    """Decide again, at master's next run, which loop flies it."""
    _PREPARED.pop(master, None)


def run_compiled(master, settings, when_x=None):
    """Master.run's loop for this run in C, after its components' initialization: the
    Result, or None for the Python loop (see the module's docstring). when_x: the stop
    condition's threshold as a number (Master.run resolves one that names a parameter)."""
    if master.loop == "python" or os.environ.get("ENTRY_COSIM_LOOP") == "python":
        return None
    prep = _PREPARED.get(master)
    if prep is None:
        kinds = _kinds(master)
        if isinstance(kinds, str):
            _say_once(kinds)
            _PREPARED[master] = False
            return None
        if _library() is None:
            return None
        prep = _PREPARED[master] = _Prepared(master, kinds, _library().work_size)
    elif prep is False:
        return None
    elif any(getattr(c, "closed", False) for c in master.components):
        return None  # a component was closed: the Python loop reports it as it does
    elif any(prep.array[i].instance != c.native_handle().instance for i, c in prep.fmus):
        prep = _PREPARED[master] = _Prepared(master, prep.kinds, _library().work_size)
    run_loop = _library()
    if run_loop is None:
        return None
    return _run(master, prep, run_loop, settings, when_x)


def _end_event(master, settings, result) -> None:
    """Result.metadata['end_event'] as Master.run writes it (issue 25): the component whose
    stop ended the run, when it is a Model Exchange plant that stopped where its integrator
    located the end (a watched stop, or its terminateSimulation at an event)."""
    owner = getattr(type(master), "_stop_owner", None)
    if owner is None:
        return
    stopper = owner(settings, result.ended_by)
    reached = result.metadata["terminated"]
    if stopper in reached and getattr(master.by_name[stopper], "stopped_by", None) in (
            "watch", "terminate"):
        result.metadata["end_event"] = {"component": stopper, "time": reached[stopper]}


def _run(master, prep, run_loop, settings, when_x):
    comps = master.components
    for i, c, buf in prep.constants:  # a constant source's outputs for this run
        buf[:len(c.output_names)] = [float(v) for v in c.get_outputs()]
    t0, h = float(settings.start_time), float(settings.comm_step)
    n_max = max(0, math.floor((settings.stop_time - t0) / h + 1e-9))
    r = _Run()
    r.n_comp, r.n_cols = len(comps), prep.n_cols
    r.scheme = 0 if settings.scheme == "gauss-seidel" else 1
    r.t0, r.h, r.n_max = t0, h, n_max
    index = {c.name: i for i, c in enumerate(comps)}

    def column(comp, out):
        i = index[comp]
        return prep.offsets[i] + comps[i].output_names.index(out)

    r.stop_col = column(*settings.stop_signal) if settings.stop_signal is not None else -1
    r.when_col, r.when_op = -1, 0
    if settings.stop_when is not None:
        comp, out, op, _x = settings.stop_when
        r.when_col, r.when_op, r.when_x = column(comp, out), CODES[op], float(when_x)
    r.jitter_seed = int(settings.jitter_seed) & ((1 << 64) - 1)
    rates, latency, jitter = dict(settings.rates), dict(settings.latency), dict(settings.jitter)
    general = False
    samples = {}
    for i, c in enumerate(comps):
        s = prep.array[i]
        s.rate = int(rates.get(c.name, 1))
        s.delay = int(latency.get(c.name, 0))
        s.jitter = float(jitter.get(c.name, 0.0))
        s.jitter_key = zlib.crc32(c.name.encode())
        general = general or s.rate != 1 or s.delay != 0 or s.jitter != 0.0
        s.sampled = int(s.rate != 1 or s.jitter > 0.0)
        if s.sampled:
            samples[c.name] = buf = np.empty(n_max + 2, dtype=np.int64)
            s.samples = buf.ctypes.data
        else:
            s.samples = None
    r.general = int(general)
    width = prep.n_cols + 1
    rows, header = live_rows.array(comps, n_max + 1, width, t0, h)  # rows None: not shared
    if rows is None:
        rows = np.empty((n_max + 1, width))
    r.rows = rows.ctypes.data
    r.where = None if header is None else header.ctypes.data + 8 * live_rows.WHERE
    n = len(comps)
    err = [np.zeros(n, dtype=np.int32) for _ in range(3)] + [np.zeros(n)]
    r.err_comp, r.err_func, r.err_status, r.err_h = (e.ctypes.data for e in err)
    me = getattr(prep, "me", {})  # the Model Exchange plants (MePlant by index)
    for i, plant in me.items():  # their state after their initialization
        plant.load(comps[i])
        plant.watch(comps[i], settings, when_x)
    try:
        if run_loop(ctypes.byref(r), prep.array) != 0:
            raise MemoryError("the compiled exchange loop could not allocate its buffers")
    finally:
        for i, plant in me.items():  # what C did, back into the components
            plant.store(comps[i])
    m = int(r.n_rows)
    data = rows[:m]  # the pages past row m were never touched: they take no memory
    columns = {name: data[:, i + 1] for i, name in enumerate(prep.names)}
    sampled = {name: buf[:prep.array[index[name]].n_samples] for name, buf in samples.items()}
    sampled = {name: ks[ks < m] for name, ks in sampled.items()}
    ended = int(r.ended)
    stopped = [(i, c) for i, c in enumerate(comps) if prep.array[i].terminated]
    if ended != 4:
        result = Result(data[:, 0], columns, settings, _ENDED[ended], int(r.k), samples=sampled)
        if stopped:
            result.metadata["terminated"] = {c.name: float(prep.array[i].reached)
                                             for i, c in stopped}
            _end_event(master, settings, result)
        return result
    failures = [(comps[int(err[0][q])], int(err[1][q]), int(err[2][q]), float(err[3][q]))
                for q in range(int(r.n_err))]
    partial = Result(data[:, 0], columns, settings, ERROR, int(r.k), samples=sampled)
    errors = []
    t = float(r.t_err)
    for c, func, status, hq in failures:
        v = "fmi2" if prep.array[index[c.name]].kind == 2 else "fmi3"
        if func == 1:  # named as FmuComponent's get_outputs and set_inputs name them
            errors.append(c.failure(f"{v}Get", status))
        elif func == 2:
            errors.append(c.failure(f"{v}SetReal" if v == "fmi2" else "fmi3SetFloat64", status))
        elif func == 5:
            errors.append(me[index[c.name]].error(c))
        elif func == 3:
            errors.append(c.failure(f"{v}DoStep(t={t:g}, h={hq:g})", status))
        elif func == 6:  # status: which Real output is not finite; hq: its value
            reals = [n for n in c.output_names
                     if _KIND.get(c.variables[n].type, c.variables[n].type) == "Real"]
            errors.append(NonFiniteOutput(c.name, c.path.name, reals[status], hq))
        else:
            errors.append(ComponentError(
                c.name, f"fmi3DoStep(t={t:g}, h={hq:g})", 3,
                [("the FMU asked for event handling or returned early, which this master "
                  "does not do")]))
    raise CosimulationError(t, errors, partial)


__all__ = ["TERMINATED", "build_library", "forget", "library_path", "prepared", "run_compiled"]
