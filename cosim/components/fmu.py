"""FmuComponent: an FMU as a master component, one class for every FMU.

It holds what every FMU shares: the modelDescription read and checked, the archive extracted,
the instance made and freed, its log kept, its ports sized, parameters checked and set, inputs
and outputs exchanged through the fast path, and the failure said. It is given two parts:

* the FMI version (cosim/components/fmi2.py's Fmi2, fmi3.py's Fmi3), chosen by the
  modelDescription: how an instance of that version is made, configured, initialized and
  called;
* the interface (cosim/components/co_simulation.py's CoSimulation, the default, or
  model_exchange.py's ModelExchange, which integrates the FMU's states): what do_step does.

open_component (cosim/components/factory.py) gives the interface. The FMU is extracted once;
reset() reuses the same instance for the next run. Messages the FMU logs are kept (status,
text); errors carry those at warning level and above. The compiled exchange loop
(cosim/master/compiled.py) reaches an FMU through its hook only (native_handle, closed,
is_pythonfmu, fmi_status, mark_stopped, failure).
"""

from __future__ import annotations

import math
import shutil
from ctypes import c_size_t, c_void_p
from pathlib import Path
from typing import Mapping, NamedTuple, Sequence

from fmpy import extract

from ..errors import ComponentError, ConfigurationError, FmuLoadError
from . import messages, model_description, scratch
from .co_simulation import CoSimulation
from .component import Component, kind
from .fmi2 import Fmi2
from .fmi3 import Fmi3
from .platforms import require_platform
from .variables import (Access, MasterRefusal, Port, function_of, items_of, ports_of,
                        record_kind, shape_of, to_fmu)

VERSIONS = {"2.0": Fmi2, "3.0": Fmi3}


class NativeHandle(NamedTuple):
    """What the compiled exchange loop calls an FMU through."""

    dll: object  # fmpy's ctypes library of the FMU's binary
    instance: int  # the fmi2Component / fmi3Instance pointer


class Inputs:
    """Handles of inputs of any type: (port, element index) per input, in order."""

    __slots__ = ("elements",)

    def __init__(self, elements):
        self.elements = list(elements)


class FmuComponent(Component):
    """An FMU (FMI 2.0 or 3.0) through fmpy, run through its interface part: co-simulation
    (the default) or Model Exchange (model_exchange.ModelExchange, which the master
    integrates)."""

    # the causalities a run may set
    SETTABLE = ("parameter", "input", "structuralParameter")

    def __init__(self, name: str, path: str | Path, unzip_dir: str | Path | None = None,
                 interface=None):
        self.name = name
        self.path = Path(path)
        self.interface = interface = interface or CoSimulation()
        md = model_description.read(self.path, name)
        version = VERSIONS.get(md.fmiVersion)
        if version is None:
            raise FmuLoadError(f"{name}: {self.path} is FMI {md.fmiVersion}; this master "
                               "flies FMI 2.0 and 3.0")
        self.fmi = version()
        self.fmi3, self.api = md.fmiVersion == "3.0", self.fmi.api
        require_platform(self.path, md)  # one line, not fmpy's "Cannot find shared library"
        if (md.modelExchange if interface.model_exchange else md.coSimulation) is None:
            raise FmuLoadError(f"{name}: {self.path} has no "
                               f"{'model exchange' if interface.model_exchange else 'co-simulation'}"
                               " interface")
        self.model_description = md
        self.variables = {v.name: v for v in md.modelVariables}
        self.messages: list[tuple[int, str]] = []
        self._owns_unzip_dir = unzip_dir is None
        if unzip_dir is None:  # under this process's scratch folder, gone at its exit
            unzip_dir = extract(str(self.path), scratch.extraction_folder(self.path.stem))
        self.unzip_dir = str(unzip_dir)
        self._by_vr = {v.valueReference: v for v in md.modelVariables}
        self._structural: dict[str, object] = {}  # the values the ports were sized with
        self._scalar_ports: dict[str, Port] = {}  # _port's, of the scalar variables
        self._input_values: dict[str, list] = {}  # arrays' elements as last set (set_any_inputs)
        self._initialized = False
        self.stopped = False  # it asked to end the simulation (no more inputs or steps)
        self._instantiate()
        self.access = Access(self.fmu, self.fmi3, name, self.failure)
        self._bind_hot_path()
        interface.attach(self)
        self.do_step = interface.do_step  # (the master calls it every step: no indirection)
        self._make_ports()
        self._wire_outputs()

    # -- the instance --------------------------------------------------------------------

    def _instantiate(self) -> None:
        self._log_id = messages.open_sink(self.messages)
        try:
            self.fmu = self.fmi.instantiate(self.name, self.model_description, self.unzip_dir,
                                            self._log_id, self.interface.model_exchange)
        except Exception as exc:
            messages.close_sink(self._log_id)
            self.fmu = None
            what = " for model exchange" if self.interface.model_exchange else ""
            raise FmuLoadError(f"{self.name}: could not instantiate {self.path}{what}: {exc}"
                               + self._message_tail()) from None
        self._component = self.fmu.component  # the instance pointer, for the hot path
        self._c_component = c_void_p(self._component)

    def _bind_hot_path(self) -> None:
        """The C getters and the Real setter, called directly (fmpy's checked wrappers cost
        ~6 us a call, more than the call itself); the returned status is checked here."""
        fmi = self.fmi
        raw = fmi.hot_functions(self.fmu, (*fmi.BASIC, "set_real"))
        self._raw_get = {k: fmi.array_call(raw[k], self._c_component) for k in fmi.BASIC}
        self._raw_set_real = fmi.array_call(raw["set_real"], self._c_component)

    def _message_tail(self) -> str:
        msgs = [m for s, m in self.messages if s >= 1]
        return ("\n" + "\n".join(f"  {m}" for m in msgs)) if msgs else ""

    # -- ports ---------------------------------------------------------------------------

    def _make_ports(self) -> None:
        """Ports, output_names, input_names, output_kinds from the modelDescription, arrays
        sized by the structural parameters' values in self._structural (else their start)."""
        md = self.model_description
        basic = self.fmi.BASIC
        self.ports, self.skipped_outputs = ports_of(md.modelVariables, self.fmi3,
                                                    self._structural)
        self.output_names = tuple(c for p in self.ports for c in p.columns)
        self.output_kinds = tuple(record_kind(p) for p in self.ports for _ in p.columns)
        ins, _ = ports_of(md.modelVariables, self.fmi3, self._structural, "input")
        self.input_names = tuple(c for p in ins for c in p.columns)
        # input column -> (port, element index)
        self.input_elements = {c: (p, k) for p in ins for k, c in enumerate(p.columns)}
        self.basic_outputs = all(p.type in basic and not p.shape for p in self.ports)
        odd = sorted({p.type + ("[]" if p.shape else "") for p in self.ports
                      if p.type not in basic or p.shape})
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

    def _port(self, var, structural=None):
        """A Port of any variable (a parameter's too), sized as the run's (structural: values
        of structural parameters over those the ports were sized with). A scalar's is made
        once (no size of it depends on the structural parameters): every run's parameters
        are checked and set through it."""
        if getattr(var, "dimensions", None):
            return self._new_port(var, structural)
        port = self._scalar_ports.get(var.name)
        if port is None:
            port = self._scalar_ports[var.name] = self._new_port(var, None)
        return port

    def _new_port(self, var, structural):
        f = function_of(var.type, self.fmi3)
        if f is None:
            raise ConfigurationError(f"{self.name}.{var.name}: type {var.type} is not set by "
                                     "this master")
        return Port(var.name, var.type, f, var.valueReference,
                    shape_of(var, self._by_vr, {**self._structural, **(structural or {})}),
                    items_of(var))

    def _wire_outputs(self) -> None:
        """get_outputs for the current ports: the fast path where the outputs are all scalars
        of the version's basic kinds, else the general reader."""
        self.__dict__.pop("get_outputs", None)
        self._groups = []  # (C getter, vr array, value array, count, is_real)
        if not self.basic_outputs:
            self.get_outputs = self.access.reader(self.ports)
            return
        fmi = self.fmi
        real = fmi.BASIC[0]
        for k in fmi.BASIC:
            vrs = [p.vr for p in self.ports if p.type == k]
            if vrs:
                self._groups.append((self._raw_get[k], (fmi.vr_type * len(vrs))(*vrs),
                                     (fmi.CTYPES[k] * len(vrs))(), c_size_t(len(vrs)),
                                     k == real))
        self.get_outputs = self._fast_get_outputs()

    def _fast_get_outputs(self):
        """get_outputs as a closure over the ctypes objects of the common layouts (Reals only;
        Reals then one Integer): the master calls it every communication step."""
        groups, fail, api = self._groups, self.failure, self.api
        if len(groups) == 1 and groups[0][4]:
            (g, vrs, vals, n, _), = groups

            def reals():
                status = g(vrs, n, vals)
                if status > 1:
                    raise fail(f"{api}Get", status)
                return vals[:]
            return reals
        if len(groups) == 2 and groups[0][4] and not groups[1][4] and groups[1][3].value == 1:
            (g, vrs, vals, n, _), (gi, ivrs, ivals, ni, _) = groups

            def reals_and_one_integer():
                status = g(vrs, n, vals)
                status2 = gi(ivrs, ni, ivals)
                if status > 1 or status2 > 1:
                    raise fail(f"{api}Get", max(status, status2))
                out = vals[:]
                out.append(float(ivals[0]))
                return out
            return reals_and_one_integer
        return type(self).get_outputs.__get__(self)

    # -- The compiled exchange loop's hook (cosim/master/compiled.py) --------------------
    # What it needs to call this FMU's functions itself and to leave the component as its
    # own do_step would: nothing else of the component is its business.

    def native_handle(self) -> NativeHandle:
        """The loaded binary (fmpy's ctypes library) and the FMU instance."""
        return NativeHandle(self.fmu.dll, self._component)

    @property
    def closed(self) -> bool:
        return self.fmu is None

    def is_pythonfmu(self) -> bool:
        """Is it a pythonfmu FMU (whose time is spent in Python inside the FMU)?"""
        tool = (getattr(self.model_description, "generationTool", None) or "").lower()
        return tool.startswith("pythonfmu") or (
            Path(self.unzip_dir) / "resources" / "slavemodule.txt").exists()

    def fmi_status(self, kind: str, status_kind: int):
        """fmi2Get<kind>Status(status_kind) (FMI 2.0 co-simulation): its value, or None."""
        return self.fmi.status(self.fmu, self._c_component, kind, status_kind)

    def mark_stopped(self) -> None:
        """The FMU asked to end the simulation (no more inputs or steps)."""
        self.stopped = True

    def failure(self, function: str, status: int | Exception) -> ComponentError:
        """The ComponentError of a failed call (its status, or fmpy's exception carrying
        one), with the FMU's logged messages (taken: the log is empty after)."""
        status = status if isinstance(status, int) else getattr(status, "status", 4)
        msgs = [m for s, m in self.messages if s >= 1]
        self.messages.clear()
        return ComponentError(self.name, function, status, msgs)

    @property
    def stopped_by(self) -> str | None:
        """How the interface ended the flight: "terminate", "watch" (Model Exchange), None."""
        return self.interface.stopped_by

    # -- parameters ----------------------------------------------------------------------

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

    def _set_value(self, var, value) -> None:
        """Set a variable of any type (an array whole) through its own function."""
        port = self._port(var)
        self.access.set([port], [to_fmu(f"{self.name}.{var.name}", port, value)])

    def _set_parameters(self, parameters: Mapping[str, object]) -> None:
        """Set a run's (checked) parameters: the Real (Float64) scalars in one call of the
        fast path's setter, every other through its own function."""
        fast = self.fmi.FAST_INPUT
        vrs, values, names = [], [], []
        for key, value in parameters.items():
            var = self.variables[key]
            port = self._port(var)
            if port.type == fast and not port.shape:
                vrs.append(port.vr)
                values += to_fmu(f"{self.name}.{key}", port, value)
                names.append(key)
            else:
                self._set_value(var, value)
        if vrs:
            n = len(vrs)
            status = self._raw_set_real((self.fmi.vr_type * n)(*vrs), c_size_t(n),
                                        (self.fmi.real_type * n)(*values))
            if status > 1:
                raise self.failure(f"{self.api}Set{fast} ({', '.join(names)})", status)

    def _calls(self, calls) -> None:
        """Make these (FMI function, call) in turn; a failure is the component's, named."""
        for step, call in calls:
            try:
                call()
            except ComponentError:
                raise
            except Exception as exc:
                raise self.failure(step, exc) from None

    # -- Component interface ------------------------------------------------------------

    def initialize(self, start_time: float, parameters: Mapping[str, object]) -> None:
        self.check_parameters(parameters)
        structural, parameters = self._split_structural(parameters)
        fmu, fmi = self.fmu, self.fmi
        if structural:
            calls = fmi.configuration(
                fmu, structural, lambda k, v: self._set_value(self.variables[k], v))
            if calls is None:
                raise ConfigurationError(f"{self.name}: structural parameters are FMI 3.0's")
            self._calls(calls)
            self.interface.instance_sized()
        exit_call = f"{fmi.api}ExitInitializationMode"
        self._calls(fmi.initialization(fmu, start_time, self.interface.tolerance) + [
            (exit_call, lambda: self._set_parameters(parameters)),
            (exit_call, fmu.exitInitializationMode)])
        errors = [m for s, m in self.messages if s >= 3]
        if errors:  # pythonfmu cannot fail exitInitializationMode; it logs instead
            raise ComponentError(self.name, exit_call, 3, errors)
        self.messages.clear()
        self._initialized = True
        self.stopped = False
        self._input_values = {}
        self.interface.initialized(start_time)

    def watch(self, stops) -> None:
        self.interface.watch(stops)

    def input_handles(self, names: Sequence[str]):
        """Handles of these inputs (column names: an array's elements are name[i]): the fast
        path's ctypes arrays where every one is a Real (Float64) scalar, else Inputs (and
        the interface's own where it sets some inputs otherwise: Model Exchange's discrete
        ones)."""
        elements = []
        for n in names:
            e = self.input_elements.get(n)
            if e is None:
                var = self.variables.get(n)
                why = ("an array: connect its elements, " + ", ".join(self._port(var).columns[:2])
                       + ", ..." if var is not None and var.causality == "input"
                       and getattr(var, "dimensions", None) else "not an input")
                raise ConfigurationError(f"{self.name}.{n}: {why} of {self.path.name}")
            elements.append(e)
        fast = self.fmi.FAST_INPUT
        if all(p.type == fast and not p.shape for p, _ in elements):
            n = len(elements)
            handles = ((self.fmi.vr_type * n)(*(p.vr for p, _ in elements)), c_size_t(n),
                       (self.fmi.real_type * n)())
        else:
            odd = sorted({p.type + ("[]" if p.shape else "") for p, _ in elements
                          if p.type != fast or p.shape})
            self.compiled_problem = self.compiled_problem or (
                f"it has inputs of type {', '.join(odd)} connected")
            handles = Inputs(elements)
        return self.interface.input_handles(handles, elements)

    def set_any_inputs(self, handles: Inputs, values) -> None:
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
                current[p.name] = self.access.reader([p])()
            current[p.name][k] = v
        for name in dict.fromkeys(p.name for p, _ in handles.elements if p.shape):
            p = next(p for p, _ in handles.elements if p.name == name)
            try:
                arrays.append(to_fmu(f"{self.name}.{name}", p, current[name]))
            except ConfigurationError as exc:
                raise MasterRefusal(self.name, str(exc)) from None
            ports.append(p)
        self.access.set(ports, arrays)

    def set_inputs(self, handles, values) -> None:
        if self.stopped:
            return  # after a terminating step only getters are allowed
        if isinstance(handles, Inputs):
            self.interface.set_inputs(self, handles, values)
            return
        vrs, n, buf = handles
        buf[:] = values
        status = self._raw_set_real(vrs, n, buf)
        if status > 1:
            raise self.failure(f"{self.api}Set{self.fmi.FAST_INPUT}", status)

    def get_outputs(self) -> list[float]:
        out = []
        for getter, vrs, vals, n, is_real in self._groups:
            status = getter(vrs, n, vals)
            if status > 1:
                raise self.failure(f"{self.api}Get", status)
            out += vals[:] if is_real else map(float, vals)
        return out

    def do_step(self, t: float, h: float) -> float | None:  # (the interface's, bound at init)
        return self.interface.do_step(t, h)

    def reset(self) -> None:
        if self._initialized:
            try:
                self.fmu.reset()
            except Exception as exc:
                raise self.failure(f"{self.api}Reset", exc) from None
            self.messages.clear()
            self._initialized = False
            self.stopped = False

    def close(self) -> None:
        fmu, self.fmu = getattr(self, "fmu", None), None
        if fmu is not None:
            try:
                if self._initialized:
                    try:
                        fmu.terminate()
                    except Exception:  # noqa: BLE001 - an instance in the error state
                        pass  # refuses Terminate (FMI 2.0/3.0 allow only Reset or Free there)
            finally:
                fmu.freeInstance()
                messages.close_sink(getattr(self, "_log_id", None))
                if self._owns_unzip_dir:
                    shutil.rmtree(self.unzip_dir, ignore_errors=True)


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


__all__ = ["FmuComponent", "Inputs", "NativeHandle", "VERSIONS"]
