"""What the master sees of a simulator: the Component interface, and its FMU implementation.

Call order for one run (the master keeps to it; an implementation may rely on it):

  initialize(start_time, parameters)   set parameters, enter and exit initialization
  repeat:  set_inputs(...) / get_outputs()   any number, at the current time
           do_step(t, h)                      advance from t to t + h; returns None, or
                                              the time reached when the simulator asks to
                                              end the simulation (FMI terminateSimulation)
  reset()                              back to the state before initialize (next run)
  close()                              free everything (once, at the end)

Outputs are addressed by position in `output_names`: every output variable's columns
(cosim/components/variables.py: the name of a scalar, name[1], name[2], ... of an array), Real
then Integer then Boolean (the project's own kinds, in that order, as always), then every other
type in modelDescription order, recorded as that module says (floats; Int64/UInt64 as ints;
String and Binary as text); a Clock output is not exchanged and named in
`skipped_outputs`. Inputs of every type by the handles that input_handles() returns.
"""

from __future__ import annotations

import itertools
import math
import shutil
from abc import ABC, abstractmethod
from ctypes import byref
from pathlib import Path
from typing import Mapping, NamedTuple, Sequence

from ..errors import ComponentError, ConfigurationError, FmuLoadError
from . import model_description, scratch
from .platforms import require_platform
from .variables import (Access, MasterRefusal, Port, function_of, items_of, ports_of,
                        record_kind, shape_of, to_fmu)
from fmpy.fmi2 import fmi2CallbackLoggerTYPE
import ctypes
from fmpy import extract
from fmpy.fmi2 import fmi2Boolean, fmi2Integer, fmi2Real, fmi2ValueReference
from ctypes import c_size_t, c_void_p
from fmpy.fmi2 import FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions
from fmpy import calloc, free
from fmpy.logging import addLoggerProxy
from ctypes import c_int


class Component(ABC):
    """A simulator with named inputs and outputs, stepped in time by the master."""

    name: str
    output_names: tuple[str, ...]
    input_names: tuple[str, ...]

    @abstractmethod
    def initialize(self, start_time: float, parameters: Mapping[str, object]) -> None: ...

    @abstractmethod
    def input_handles(self, names: Sequence[str]): ...

    @abstractmethod
    def set_inputs(self, handles, values: Sequence[float]) -> None: ...

    @abstractmethod
    def get_outputs(self) -> list[float]: ...

    @abstractmethod
    def do_step(self, t: float, h: float) -> float | None:
        """Advance from t to t + h. None, or the time its state reached when it asks to end
        the simulation there (FMI's terminateSimulation): the master then ends the run at
        the next communication point, stepping it no more."""

    def reset(self) -> None:
        pass

    def close(self) -> None:
        pass


_TYPES = ("Real", "Integer", "Boolean", "String")

# FMI 3.0 type -> the FMI 2.0 kind the project's tables and checks speak
KINDS = {"Float64": "Real", "Float32": "Real", "Int32": "Integer", "Int64": "Integer",
         "Int16": "Integer", "Int8": "Integer", "UInt32": "Integer", "UInt64": "Integer",
         "UInt16": "Integer", "UInt8": "Integer"}


def kind(var_type: str) -> str:
    """Real | Integer | Boolean | String | ... for a variable type of FMI 2.0 or 3.0."""
    return KINDS.get(var_type, var_type)


# Which interface of an FMU the master runs (open_component's interface=, cosim/components/factory.py):
# auto is co-simulation where the FMU has it, else model exchange.
INTERFACES = ("auto", "co-simulation", "model-exchange")

# FMU log messages reach one process-wide callback that files them by the
# componentEnvironment each instance was given. (fmpy's printf-formatting proxy keeps a
# single static pointer to "the" Python logger: with one callback per instance, every
# message went to the newest instance's callback, and once that instance was freed the
# next message from an older one called freed memory and crashed the process.)
_LOG_SINKS: dict[int, list] = {}
_LOG_IDS = itertools.count(1)
_LOGGER = []


def _process_logger():
    if not _LOGGER:

        def dispatch(env, instance, status, category, message):
            sink = _LOG_SINKS.get(env or 0)
            if sink is not None:
                sink.append((int(status), message.decode("utf-8", "replace") if message else ""))

        _LOGGER.append(fmi2CallbackLoggerTYPE(dispatch))  # lives as long as the process
    return _LOGGER[0]


class NativeHandle(NamedTuple):
    """What the compiled exchange loop calls an FMU through."""

    dll: object  # fmpy's ctypes library of the FMU's binary
    instance: int  # the fmi2Component / fmi3Instance pointer


class FmuComponent(Component):
    """An FMI 2.0 co-simulation FMU through fmpy's FMU2Slave (open_component in
    cosim/components/factory.py chooses this class, Fmu3Component or FmuMEComponent for an FMU).

    The FMU is extracted once; reset() reuses the same instance for the next run. Messages
    the FMU logs are kept (status, text); errors carry those at warning level and above.
    """

    def _open(self, name: str, path, unzip_dir, fmi_version: str,
              model_exchange: bool = False):
        """Read and check the FMU's modelDescription, extract it, instantiate it (the part
        every FMI version and interface shares); returns the model description."""

        self.name = name
        self.path = Path(path)
        md = model_description.read(self.path, name)
        if md.fmiVersion != fmi_version:
            raise FmuLoadError(f"{name}: {self.path} is FMI {md.fmiVersion}; FMI "
                               f"{fmi_version} is needed")

        require_platform(self.path, md)  # one line, not fmpy's "Cannot find shared library"
        if (md.modelExchange if model_exchange else md.coSimulation) is None:
            raise FmuLoadError(f"{name}: {self.path} has no "
                               f"{'model exchange' if model_exchange else 'co-simulation'} "
                               "interface")
        self.model_description = md
        self.variables = {v.name: v for v in md.modelVariables}
        self.messages: list[tuple[int, str]] = []
        self._owns_unzip_dir = unzip_dir is None
        if unzip_dir is None:  # under this process's scratch folder, gone at its exit
            unzip_dir = extract(str(self.path), scratch.extraction_folder(self.path.stem))
        self._unzip_dir = str(unzip_dir)
        self.fmi3 = md.fmiVersion.startswith("3")
        self._by_vr = {v.valueReference: v for v in md.modelVariables}
        self._structural: dict[str, object] = {}  # the values the ports were sized with
        self._input_values: dict[str, list] = {}  # arrays' elements as last set (_set_any)
        self._make_instance()
        self._access = Access(self._fmu, self.fmi3, name, self._fail)
        self._make_ports()
        return md

    # the functions of the project's own kinds: their outputs go through the fast path
    _BASIC = ("Real", "Integer", "Boolean")

    def _make_ports(self) -> None:
        """Ports, output_names, input_names, output_kinds from the modelDescription, arrays
        sized by the structural parameters' values in self._structural (else their start)."""
        md = self.model_description
        self.ports, self.skipped_outputs = ports_of(md.modelVariables, self.fmi3,
                                                    self._structural)
        self.output_names = tuple(c for p in self.ports for c in p.columns)
        self.output_kinds = tuple(record_kind(p) for p in self.ports for _ in p.columns)
        ins, _ = ports_of(md.modelVariables, self.fmi3, self._structural, "input")
        self.input_names = tuple(c for p in ins for c in p.columns)
        self._elements = {c: (p, k) for p in ins for k, c in enumerate(p.columns)}
        self.basic_outputs = all(p.type in self._BASIC and not p.shape for p in self.ports)
        odd = sorted({p.type + ("[]" if p.shape else "") for p in self.ports
                      if p.type not in self._BASIC or p.shape})
        # why the compiled loop (cosim/master/compiled.py) cannot fly it, or None
        self.compiled_problem = (f"it has outputs of type {', '.join(odd)}" if odd else None)

    def configure(self, values: Mapping[str, object]) -> None:
        """Size the arrays by these structural parameter values (the run's; others keep
        their start) before the system is wired: ports, output and input names follow."""
        structural = {k: v for k, v in values.items() if k in self.variables
                      and self.variables[k].causality == "structuralParameter"}
        if structural != self._structural:
            self._structural = dict(structural)
            self._make_ports()
            self._wire_outputs()

    def _read_all_types(self) -> None:
        """get_outputs for the current ports through the general reader (each class's
        _wire_outputs keeps its fast path where the outputs are all of its basic kinds)."""
        self.get_outputs = self._access.reader(self.ports)

    def _port(self, var, structural=None):
        """A Port of any variable (a parameter's too), sized as the run's (structural: values
        of structural parameters over those the ports were sized with)."""
        by_vr = self._by_vr
        f = function_of(var.type, self.fmi3)
        if f is None:
            raise ConfigurationError(f"{self.name}.{var.name}: type {var.type} is not set by "
                                     "this master")
        return Port(var.name, var.type, f, var.valueReference,
                    shape_of(var, by_vr, {**self._structural, **(structural or {})}),
                    items_of(var))

    api = "fmi2"  # the prefix of its FMI functions, for messages

    def __init__(self, name: str, path: str | Path, unzip_dir: str | Path | None = None):
        self._open(name, path, unzip_dir, "2.0")
        # The hot path calls the C functions directly (fmpy's checked wrappers cost ~6 us a
        # call, more than the call itself) and checks the returned status here.
        raw = _hot_functions(self._fmu)
        self._raw_get = {k: raw[f"fmi2Get{k}"] for k in self._BASIC}
        self._raw_set_real = raw["fmi2SetReal"]
        self._raw_do_step = raw["fmi2DoStep"]
        # Arguments as ready-made ctypes objects for the untyped get/set functions (ctypes
        # converts nothing then: 0.5 us a call instead of 1.2 us)

        self._c_component = c_void_p(self._component)
        self._c_size_t = c_size_t
        self._fmi2ValueReference, self._fmi2Real = fmi2ValueReference, fmi2Real
        self._initialized = False
        self._stopped = False  # it asked to end the simulation (no more inputs or steps)
        self._wire_outputs()

    def _wire_outputs(self) -> None:
        self.__dict__.pop("get_outputs", None)
        if not self.basic_outputs:
            self._groups = []
            self._read_all_types()
            return
        ctype = {"Real": fmi2Real, "Integer": fmi2Integer, "Boolean": fmi2Boolean}
        self._groups = []  # (C getter, vr array, value array, count, is_real)
        for kind in self._BASIC:
            vrs = [p.vr for p in self.ports if p.type == kind]
            if vrs:
                self._groups.append((self._raw_get[kind], (fmi2ValueReference * len(vrs))(*vrs),
                                     (ctype[kind] * len(vrs))(), c_size_t(len(vrs)),
                                     kind == "Real"))
        self.get_outputs = self._fast_get_outputs()

    def _fast_get_outputs(self):
        """get_outputs as a closure over the ctypes objects of the common layouts (Reals only;
        Reals then one Integer): the master calls it every communication step."""
        groups = self._groups
        comp, fail = self._c_component, self._fail
        if len(groups) == 1 and groups[0][4]:
            (g, vrs, vals, n, _), = groups

            def reals():
                status = g(comp, vrs, n, vals)
                if status > 1:
                    raise fail("fmi2Get", status)
                return vals[:]
            return reals
        if len(groups) == 2 and groups[0][4] and not groups[1][4] and groups[1][3].value == 1:
            (g, vrs, vals, n, _), (gi, ivrs, ivals, ni, _) = groups

            def reals_and_one_integer():
                status = g(comp, vrs, n, vals)
                status2 = gi(comp, ivrs, ni, ivals)
                if status > 1 or status2 > 1:
                    raise fail("fmi2Get", max(status, status2))
                out = vals[:]
                out.append(float(ivals[0]))
                return out
            return reals_and_one_integer
        return type(self).get_outputs.__get__(self)

    def _make_instance(self) -> None:

        md = self.model_description
        self._fmu = FMU2Slave(guid=md.guid, unzipDirectory=self._unzip_dir,
                              modelIdentifier=md.coSimulation.modelIdentifier,
                              instanceName=self.name)

        cb = fmi2CallbackFunctions()
        cb.logger = _process_logger()
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self._log_id = next(_LOG_IDS)
        _LOG_SINKS[self._log_id] = self.messages
        cb.componentEnvironment = self._log_id
        try:

            addLoggerProxy(byref(cb))
        except Exception:  # the proxy only formats printf-style messages
            pass
        self._callbacks = cb  # keep alive as long as the instance
        try:
            self._fmu.instantiate(callbacks=cb, loggingOn=True)
        except Exception as exc:
            _LOG_SINKS.pop(self._log_id, None)
            raise FmuLoadError(f"{self.name}: could not instantiate {self.path}: {exc}"
                               + self._message_tail()) from None
        self._component = self._fmu.component  # the fmi2Component, for the hot path

    def _message_tail(self) -> str:
        msgs = [m for s, m in self.messages if s >= 1]
        return ("\n" + "\n".join(f"  {m}" for m in msgs)) if msgs else ""

    def _fail(self, function: str, exc: Exception | int) -> ComponentError:
        status = exc if isinstance(exc, int) else getattr(exc, "status", 4)
        msgs = [m for s, m in self.messages if s >= 1]
        self.messages.clear()
        return ComponentError(self.name, function, status, msgs)

    # -- The compiled exchange loop's hook (cosim/master/compiled.py) --------------------
    # What it needs to call this FMU's functions itself and to leave the component as its
    # own do_step would: nothing else of the component is its business.

    def native_handle(self) -> NativeHandle:
        """The loaded binary (fmpy's ctypes library) and the FMU instance."""
        return NativeHandle(self._fmu.dll, self._component)

    @property
    def closed(self) -> bool:
        return getattr(self, "_fmu", None) is None

    def is_pythonfmu(self) -> bool:
        """Is it a pythonfmu FMU (whose time is spent in Python inside the FMU)?"""
        tool = (getattr(self.model_description, "generationTool", None) or "").lower()
        return tool.startswith("pythonfmu") or (
            Path(self._unzip_dir) / "resources" / "slavemodule.txt").exists()

    def fmi_status(self, kind: str, status_kind: int):
        """fmi2Get<kind>Status(status_kind) (FMI 2.0): its value, or None."""
        return self._status(kind, status_kind)

    def mark_stopped(self) -> None:
        """The FMU asked to end the simulation (no more inputs or steps)."""
        self._stopped = True

    def failure(self, function: str, status: int) -> ComponentError:
        """The ComponentError of a failed call, with the FMU's logged messages."""
        return self._fail(function, status)

    # -- Component interface ------------------------------------------------------------

    # the causalities a run may set
    SETTABLE = ("parameter", "input", "structuralParameter")

    def check_parameters(self, parameters: Mapping[str, object]) -> None:
        """Raise ConfigurationError for every name that is not a settable variable or a value
        of the wrong type (or size, for an array) or outside the declared min/max or its
        type's range."""
        problems = []
        structural = {k: v for k, v in parameters.items() if k in self.variables
                      and self.variables[k].causality == "structuralParameter"}
        for key, value in parameters.items():
            var = self.variables.get(key)
            if var is None:
                problems.append(f"{self.name}.{key}: no such variable in {self.path.name}")
                continue
            if var.causality not in self.SETTABLE or var.variability == "constant":
                problems.append(f"{self.name}.{key}: is {var.causality}, not a parameter")
                continue
            label = f"{self.name}.{key}"
            try:
                values = to_fmu(label, self._port(var, structural), value)
            except (ConfigurationError, ValueError) as exc:
                problems.append(str(exc))
                continue
            if len(values) == 1:
                problems += _check_value(label, var, values[0])
        if problems:
            raise ConfigurationError("; ".join(problems))

    def _split_structural(self, parameters):
        """(structural, the rest) of a run's parameters; ConfigurationError for a structural
        parameter whose value differs from the one the system was wired with (its arrays'
        sizes are fixed when the master is made)."""
        structural = {k: v for k, v in parameters.items()
                      if self.variables[k].causality == "structuralParameter"}
        for k, v in structural.items():
            wired = self._structural.get(k, self.variables[k].start)
            if to_fmu(k, self._port(self.variables[k]), v) != to_fmu(
                    k, self._port(self.variables[k]), wired):
                raise ConfigurationError(
                    f"{self.name}.{k} = {v}: a structural parameter, and the system was wired "
                    f"with {k} = {wired}; give it in the system's parameters (--set)")
        return structural, {k: v for k, v in parameters.items() if k not in structural}

    def _configure_instance(self, structural) -> None:
        """FMI 3.0 Configuration Mode: the structural parameters set before initialization."""
        if not structural:
            return
        if not self.fmi3:
            raise ConfigurationError(f"{self.name}: structural parameters are FMI 3.0's")
        step = "fmi3EnterConfigurationMode"
        try:
            self._fmu.enterConfigurationMode()
            for key, value in structural.items():
                self._set_value(self.variables[key], value)
            step = "fmi3ExitConfigurationMode"
            self._fmu.exitConfigurationMode()
        except ComponentError:
            raise
        except Exception as exc:
            raise self._fail(step, exc) from None

    def initialize(self, start_time: float, parameters: Mapping[str, object]) -> None:
        self.check_parameters(parameters)
        _, parameters = self._split_structural(parameters)  # (FMI 2.0 has none)
        fmu = self._fmu
        step = "fmi2SetupExperiment"
        try:
            fmu.setupExperiment(startTime=start_time)
            step = "fmi2EnterInitializationMode"
            fmu.enterInitializationMode()
            for key, value in parameters.items():
                self._set_value(self.variables[key], value)
            step = "fmi2ExitInitializationMode"
            fmu.exitInitializationMode()
        except ComponentError:
            raise
        except Exception as exc:
            raise self._fail(step, exc) from None
        errors = [m for s, m in self.messages if s >= 3]
        if errors:  # pythonfmu cannot fail exitInitializationMode; it logs instead
            raise ComponentError(self.name, "fmi2ExitInitializationMode", 3, errors)
        self.messages.clear()
        self._initialized = True
        self._stopped = False
        self._input_values = {}

    def _set_value(self, var, value) -> None:
        """Set a variable of any type (an array whole) through its own function."""
        port = self._port(var)
        self._access.set([port], [to_fmu(f"{self.name}.{var.name}", port, value)])

    # the input functions of the fast path (one Real/Float64 scalar per handle)
    _FAST_INPUT = ("Real", "Float64")

    def input_handles(self, names: Sequence[str]):
        """Handles of these inputs (column names: an array's elements are name[i]): the fast
        path's ctypes arrays where every one is a Real (Float64) scalar, else _Inputs."""
        elements = []
        for n in names:
            e = self._elements.get(n)
            if e is None:
                var = self.variables.get(n)
                why = ("an array: connect its elements, " + ", ".join(self._port(var).columns[:2])
                       + ", ..." if var is not None and var.causality == "input"
                       and getattr(var, "dimensions", None) else "not an input")
                raise ConfigurationError(f"{self.name}.{n}: {why} of {self.path.name}")
            elements.append(e)
        if all(p.type in self._FAST_INPUT and not p.shape for p, _ in elements):
            return self._fast_handles([p.vr for p, _ in elements])
        odd = sorted({p.type + ("[]" if p.shape else "") for p, _ in elements
                      if p.type not in self._FAST_INPUT or p.shape})
        self.compiled_problem = self.compiled_problem or (
            f"it has inputs of type {', '.join(odd)} connected")
        return _Inputs(elements)

    def _fast_handles(self, vrs):
        n = len(vrs)
        return (self._fmi2ValueReference * n)(*vrs), self._c_size_t(n), (self._fmi2Real * n)()

    def _set_any(self, handles, values) -> None:
        """set_inputs of inputs of any type: each value converted for its input (a value
        the input's type cannot hold is the master's refusal, MasterRefusal), an array set
        whole with its other elements as last set."""
        current = self._input_values
        ports, arrays = [], []
        for (p, k), v in zip(handles.elements, values):
            label = f"{self.name}.{p.columns[k]}"
            if not p.shape:
                try:
                    arrays.append(to_fmu(label, p, v))
                except ConfigurationError as exc:
                    raise MasterRefusal(self.name, str(exc)) from None
                ports.append(p)
                continue
            if p.name not in current:
                current[p.name] = self._access.reader([p])()
            current[p.name][k] = v
        for name in dict.fromkeys(p.name for p, _ in handles.elements if p.shape):
            p = next(p for p, _ in handles.elements if p.name == name)
            try:
                arrays.append(to_fmu(f"{self.name}.{name}", p, current[name]))
            except ConfigurationError as exc:
                raise MasterRefusal(self.name, str(exc)) from None
            ports.append(p)
        self._access.set(ports, arrays)

    def set_inputs(self, handles, values) -> None:
        if self._stopped:
            return  # after a terminating step only getters are allowed
        if isinstance(handles, _Inputs):
            self._set_any(handles, values)
            return
        vrs, n, buf = handles
        buf[:] = values
        status = self._raw_set_real(self._c_component, vrs, n, buf)
        if status > 1:
            raise self._fail("fmi2SetReal", status)

    def get_outputs(self) -> list[float]:
        out = []
        comp = self._c_component
        for getter, vrs, vals, n, is_real in self._groups:
            status = getter(comp, vrs, n, vals)
            if status > 1:
                raise self._fail("fmi2Get", status)
            out += vals[:] if is_real else map(float, vals)
        return out

    def do_step(self, t: float, h: float) -> float | None:
        status = self._raw_do_step(self._component, t, h, 1)
        if status > 1:
            # FMI 2.0's own stop: fmi2Discard with fmi2GetBooleanStatus(fmi2Terminated) true
            # and no error logged (any other discard, or an FMU that cannot say, is a failed
            # step; pythonfmu FMUs say Terminated after every refused step, with the error)
            if status == 2 and not any(s >= 3 for s, _ in self.messages) \
                    and self._status("Boolean", 3):
                self._stopped = True
                self.messages.clear()
                reached = self._status("Real", 2)  # fmi2LastSuccessfulTime
                return float(reached) if reached is not None else t + h
            raise self._fail(f"fmi2DoStep(t={t:g}, h={h:g})", status)
        return None

    def _status(self, kind: str, status_kind: int):
        """fmi2Get<kind>Status(status_kind): its value, or None when the FMU does not say."""

        value = (fmi2Boolean if kind == "Boolean" else fmi2Real)()
        f = getattr(self._fmu.dll, f"fmi2Get{kind}Status", None)
        if f is None:
            return None
        f.restype = c_int
        if f(self._c_component, c_int(status_kind), byref(value)) != 0:
            return None
        return value.value if kind == "Real" else bool(value.value)

    def reset(self) -> None:
        if self._initialized:
            try:
                self._fmu.reset()
            except Exception as exc:
                raise self._fail(f"{self.api}Reset", exc) from None
            self.messages.clear()
            self._initialized = False
            self._stopped = False

    def close(self) -> None:
        fmu, self._fmu = getattr(self, "_fmu", None), None
        if fmu is not None:
            try:
                if self._initialized:
                    try:
                        fmu.terminate()
                    except Exception:  # noqa: BLE001 - an instance in the error state
                        pass  # refuses Terminate (FMI 2.0/3.0 allow only Reset or Free there)
            finally:
                fmu.freeInstance()
                _LOG_SINKS.pop(getattr(self, "_log_id", None), None)
                if self._owns_unzip_dir:
                    shutil.rmtree(self._unzip_dir, ignore_errors=True)


class _Inputs:
    """Handles of inputs of any type: (port, element index) per input, in order."""

    __slots__ = ("elements",)

    def __init__(self, elements):
        self.elements = list(elements)


def _hot_functions(fmu) -> dict:
    """fmi2Get*/fmi2SetReal/fmi2DoStep of the FMU's library, called without releasing the
    GIL (ctypes.PyDLL): a pythonfmu FMU takes the GIL straight back on every call, and in a
    process with other threads (a Dask worker's event loop) handing it over seven times a
    step costs more than the call. Same signatures as fmpy's own bindings."""

    lib = ctypes.PyDLL(fmu.dll._name, handle=fmu.dll._handle)
    # recent fmpy keeps its bound functions in _functions; older ones (0.3.20) set the
    # signatures on the library's own function objects.
    bound = getattr(fmu, "_functions", None)
    out = {}
    for name in ("fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean", "fmi2SetReal",
                 "fmi2DoStep"):
        src = bound[name] if bound is not None else getattr(fmu.dll, name)
        f = getattr(lib, name)
        if name == "fmi2DoStep":  # takes Python floats: typed
            f.argtypes = src.argtypes
        f.restype = src.restype  # get/set: untyped, called with ctypes objects only
        out[name] = f
    return out


def _check_value(label: str, var, value) -> list[str]:
    vtype = kind(var.type)
    if vtype == "Real":
        try:
            x = float(value)
        except (TypeError, ValueError):
            return [f"{label} = {value!r}: not a number"]
        if math.isnan(x):
            return [f"{label} = nan: not a number"]
        lo = float(var.min) if var.min is not None else -math.inf
        hi = float(var.max) if var.max is not None else math.inf
        if not lo <= x <= hi:
            return [f"{label} = {x:g}: outside [{lo:g}, {hi:g}]"]
    elif vtype == "Integer":
        if isinstance(value, float) and not value.is_integer():
            return [f"{label} = {value!r}: not an integer"]
        try:
            int(value)
        except (TypeError, ValueError):
            return [f"{label} = {value!r}: not an integer"]
    elif vtype == "Boolean" and not (isinstance(value, (bool, int))
                                        or (isinstance(value, float) and value in (0.0, 1.0))):
        return [f"{label} = {value!r}: not a Boolean (true/false or 1/0)"]
    return []


__all__ = ["Component", "FmuComponent"]
