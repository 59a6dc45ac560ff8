"""The FMI variable types as the master reads, sets, records and connects them.

Which functions a type goes through (what the standards say):

* FMI 2.0: Real through fmi2Get/SetReal; Integer and Enumeration through fmi2Get/SetInteger
  (FMI 2.0 has no Enumeration functions); Boolean; String.
* FMI 3.0: Float32, Float64, Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64,
  Boolean, String and Binary each through its own fmi3Get<T>/fmi3Set<T>; Enumeration through
  fmi3Get/SetInt64. Clocks are not exchanged (Scheduled Execution is refused by name,
  cosim/components/factory.py). A variable with <Dimension> elements is an array: read and
  set whole, with nValues its full size, its sizes from the Dimension's start or from the
  structural parameter it names (that parameter's value in the run, else its start).

A Port is one variable as the master exchanges it; its columns are the names of its recorded
values: the name itself for a scalar, name[1], name[2], ... for a 1-D array (name[i,j], row
major, for more dimensions).

The recorded form of a value (what Access.reader returns, one entry per column):
Float32, Float64, Real: float; Int8 ... UInt32, Integer, Enumeration: float (every value of
32 bits or less is exact in a double); Int64 and UInt64: int (a double would lose the low
bits of a value past 2**53: a UInt64 of 2**64 - 1 comes back as written); Boolean: 0.0 or
1.0; String: str; Binary: its bytes as lowercase hex (how the Reference-FMUs' results write it).

Connections: like to like for every type; besides, the conversions SSP 1.0 allows between
connectors of different types: any integer or Boolean output into a Real/Float input (the
value as a number), Float32 and Float64 into each other, and Integer with Enumeration in FMI 2.0
(the same functions); any other pair is refused in one line naming both types
(connection_problem). A linear transformation (gain, offset) only feeds a Real/Float input.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ComponentError, ConfigurationError

__all__ = ["Access", "MasterRefusal", "Port", "connection_problem", "function_of", "items_of",
           "parse_value", "ports_of", "record_kind", "shape_of", "to_fmu"]

FLOATS = ("Real", "Float64", "Float32")
# (lowest, highest) of each integer function's type
RANGES = {"Integer": (-2**31, 2**31 - 1), "Int8": (-2**7, 2**7 - 1), "UInt8": (0, 2**8 - 1),
          "Int16": (-2**15, 2**15 - 1), "UInt16": (0, 2**16 - 1),
          "Int32": (-2**31, 2**31 - 1), "UInt32": (0, 2**32 - 1),
          "Int64": (-2**63, 2**63 - 1), "UInt64": (0, 2**64 - 1)}
WIDE = ("Int64", "UInt64")  # recorded as int, not float
TEXT = ("String", "Binary")
_FMI2 = {"Real": "Real", "Integer": "Integer", "Enumeration": "Integer", "Boolean": "Boolean",
         "String": "String"}
_FMI3 = {t: t for t in (*FLOATS[1:], *list(RANGES)[1:], "Boolean", "String", "Binary")}
_FMI3["Enumeration"] = "Int64"


def function_of(var_type: str, fmi3: bool) -> str | None:
    """The suffix of the get/set functions of a variable type (None: not exchanged)."""
    return (_FMI3 if fmi3 else _FMI2).get(var_type)


def record_kind(port) -> str:
    """How a port's values are recorded: "float", "Int64" or "UInt64" (ints, no loss) or
    "text" (an Enumeration, though FMI 3.0 reads it through Int64: float, as FMI 2.0's)."""
    f = port.function
    if port.type == "Enumeration":
        return "float"
    return f if f in WIDE else "text" if f in TEXT else "float"


@dataclass(frozen=True)
class Port:
    """One variable as the master exchanges it: its name, type (as the modelDescription
    says), function suffix (Real, Integer, Float32, Int64, ...), value reference and shape
    (() for a scalar)."""

    name: str
    type: str
    function: str
    vr: int
    shape: tuple[int, ...] = ()
    items: tuple[tuple[str, int], ...] = ()  # an Enumeration's (item name, value)

    @property
    def size(self) -> int:
        return math.prod(self.shape) if self.shape else 1

    @property
    def columns(self) -> tuple[str, ...]:
        if not self.shape:
            return (self.name,)
        idx = [()]
        for n in self.shape:
            idx = [i + (k,) for i in idx for k in range(1, n + 1)]
        return tuple(f"{self.name}[{','.join(map(str, i))}]" for i in idx)


def shape_of(var, by_vr, values=None) -> tuple[int, ...]:
    """The shape of a variable: () for a scalar; each <Dimension>'s start, or the value of
    the structural parameter it names (values: {name: value} of the run, else its start)."""
    dims = getattr(var, "dimensions", None) or []
    shape = []
    for d in dims:
        if d.start not in (None, ""):
            shape.append(int(d.start))
            continue
        sp = by_vr.get(d.valueReference)
        if sp is None:
            raise ConfigurationError(f"{var.name}: its dimension names value reference "
                                     f"{d.valueReference}, which is no variable")
        raw = (values or {}).get(sp.name, sp.start)
        try:
            shape.append(int(raw))
        except (TypeError, ValueError):
            raise ConfigurationError(f"{var.name}: its size {sp.name} = {raw!r} is not a whole "
                                     "number") from None
    return tuple(shape)


def items_of(var) -> tuple[tuple[str, int], ...]:
    """An Enumeration's items as (name, value), from its declared type (else ())."""
    declared = getattr(var, "declaredType", None)
    if var.type != "Enumeration" or declared is None:
        return ()
    return tuple((i.name, int(i.value)) for i in getattr(declared, "items", ()) or ())


def ports_of(variables, fmi3: bool, values=None, causality="output"):
    """(ports, skipped) of the variables of this causality: ports in the master's order (the
    kinds the project always exchanged first, Real/Float64, then Integer/Int32, then Boolean,
    so an FMU of those keeps its column order; then every other type in modelDescription
    order); skipped: (name, type) of those no function exchanges (Clock)."""
    by_vr = {v.valueReference: v for v in variables}
    rank = {"Real": 0, "Float64": 0, "Integer": 1, "Int32": 1, "Boolean": 2}
    chosen, skipped = [], []
    for i, v in enumerate(variables):
        if v.causality != causality:
            continue
        f = function_of(v.type, fmi3)
        if f is None:
            skipped.append((v.name, v.type))
            continue
        chosen.append((rank.get(v.type, 3), i, Port(v.name, v.type, f, v.valueReference,
                                                     shape_of(v, by_vr, values), items_of(v))))
    return [p for _, _, p in sorted(chosen, key=lambda x: x[:2])], skipped


# -- values -------------------------------------------------------------------------------

def _one(label: str, port: Port, value):
    f = port.function
    if f in FLOATS:
        if isinstance(value, str):
            value = value.strip()
        try:
            x = float(value)
        except (TypeError, ValueError):
            raise ConfigurationError(f"{label} = {value!r}: not a number ({port.type})") from None
        if f == "Float32" and math.isfinite(x) and abs(x) > 3.4028234663852886e38:
            raise ConfigurationError(f"{label} = {value!r}: outside the range of Float32")
        return x
    if f in RANGES:
        if isinstance(value, bool):
            value = int(value)
        if port.items and isinstance(value, str) and value.strip() in dict(port.items):
            value = dict(port.items)[value.strip()]  # an item given by its name (SSP's way)
        if isinstance(value, float):
            if not value.is_integer():
                raise ConfigurationError(f"{label} = {value!r}: not an integer ({port.type})")
            value = int(value)
        if isinstance(value, str):
            try:
                value = int(value.strip())
            except ValueError:
                raise ConfigurationError(f"{label} = {value!r}: not an integer "
                                         f"({port.type})") from None
        if not isinstance(value, int):
            raise ConfigurationError(f"{label} = {value!r}: not an integer ({port.type})")
        lo, hi = RANGES[f]
        if port.type == "Enumeration":
            lo, hi = RANGES["Integer" if f == "Integer" else "Int64"]
        if not lo <= value <= hi:
            raise ConfigurationError(f"{label} = {value}: outside the range of {port.type} "
                                     f"[{lo}, {hi}]")
        return value
    if f == "Boolean":
        if isinstance(value, str) and value.strip().lower() in ("true", "false", "1", "0"):
            return value.strip().lower() in ("true", "1")
        if isinstance(value, (bool, int)) or (isinstance(value, float) and value in (0.0, 1.0)):
            return bool(value)
        raise ConfigurationError(f"{label} = {value!r}: not a Boolean (true/false or 1/0)")
    if f == "String":
        return str(value)
    if f == "Binary":
        if isinstance(value, (bytes, bytearray)):
            return bytes(value)
        try:
            return bytes.fromhex(str(value).strip())
        except ValueError:
            raise ConfigurationError(f"{label} = {value!r}: not hexadecimal bytes (Binary, "
                                     "e.g. 666f6f)") from None
    raise ConfigurationError(f"{label}: type {port.type} is not exchanged by this master")


def to_fmu(label: str, port: Port, value) -> list:
    """The value(s) to set a port to, checked and converted for its function: a list of
    port.size elements (an array takes a sequence, or a string of values separated by
    spaces as in a modelDescription's start); ConfigurationError in one line naming the
    variable, its type and why, never an FMU's status."""
    if port.shape:
        items = value.split() if isinstance(value, str) else value
        try:
            items = list(items)
        except TypeError:
            items = [value]
        if len(items) != port.size:
            raise ConfigurationError(f"{label}: {len(items)} value(s) given; it is an array of "
                                     f"{'x'.join(map(str, port.shape))} = {port.size} "
                                     f"{port.type}")
        return [_one(f"{label}[{i + 1}]", port, v) for i, v in enumerate(items)]
    return [_one(label, port, value)]


def parse_value(text: str):
    """A value written on a command line or in a file, without loss: int when it is one
    (any size), else float, else true/false as bool, else the text itself."""
    s = text.strip()
    try:
        return int(s)
    except ValueError:
        pass
    try:
        return float(s)
    except ValueError:
        pass
    return {"true": True, "false": False}.get(s.lower(), text)


def _recorded(port):
    function = port.function
    if function in FLOATS or port.type == "Enumeration":
        return float
    if function in WIDE:
        return int
    if function == "Boolean":
        return lambda v: 1.0 if v else 0.0
    if function == "String":
        return lambda v: v.decode("utf-8", "replace") if isinstance(v, bytes) else (v or "")
    if function == "Binary":
        return lambda v: (v or b"").hex()
    return float  # the integers of 32 bits and less, exact in a double


def connection_problem(src: Port, dst: Port, fmi3_src: bool, fmi3_dst: bool,
                       transformed: bool) -> str | None:
    """Why a connection from src's values to dst cannot be made (None: it can); the line
    names both types. Like to like, plus the conversions SSP 1.0 allows (module docstring)."""
    a, b = src.type, dst.type
    fa, fb = src.function, dst.function
    why = None
    if fb in FLOATS:
        if not (fa in FLOATS or fa in RANGES or fa == "Boolean"):
            why = f"a {a} output cannot feed a {b} input"
    elif transformed:
        why = f"a linear transformation (gain, offset) feeds only a Real/Float input, not {b}"
    elif a == b or (fa == fb and {a, b} <= {"Integer", "Enumeration"}):
        why = None
    elif fa in RANGES and fb in RANGES:
        lo_a, hi_a = RANGES[fa]
        lo_b, hi_b = RANGES[fb]
        if not (lo_b <= lo_a and hi_a <= hi_b):
            why = f"a {a} output does not fit a {b} input (range [{lo_a}, {hi_a}] into " \
                  f"[{lo_b}, {hi_b}])"
    else:
        why = f"a {a} output cannot feed a {b} input"
    return why


# -- the calls ---------------------------------------------------------------------------

class MasterRefusal(ComponentError):
    """A value the master will not set (an input's type cannot hold it), said as the
    master's, with the variable, its type and why; never an FMU's status. It ends a run as
    a component's failure does (exit 1, what was recorded kept)."""

    def __init__(self, component: str, why: str):
        super().__init__(component, "the master", 3, ())
        self.args = (f"{component}: refused by the master: {why}",)


class Access:
    """Gets and sets ports of one FMU instance through fmpy's checked functions (each raises
    on a status above warning); failures become the component's ComponentError naming the
    FMI function and the variables.

    fmu: an fmpy FMU2Slave/FMU2Model/FMU3Slave/FMU3Model; name: the component's; fail:
    component._fail (function, exception) -> ComponentError."""

    def __init__(self, fmu, fmi3: bool, name: str, fail):
        self.fmu, self.fmi3, self.name, self.fail = fmu, fmi3, name, fail
        self.api = "fmi3" if fmi3 else "fmi2"

    def _call_get(self, function: str, vrs, n: int):
        getter = getattr(self.fmu, f"get{function}")
        return getter(vrs, n) if self.fmi3 else getter(vrs)

    def reader(self, ports):
        """get() -> the recorded values of these ports' columns, in order: one call per
        function."""
        plan, pos = [], 0
        groups: dict[str, list] = {}
        for p in ports:
            groups.setdefault(p.function, []).append((p, pos))
            pos += p.size
        total = pos
        for f, members in groups.items():
            vrs = [p.vr for p, _ in members]
            slots = [(q + k, _recorded(p)) for p, q in members for k in range(p.size)]
            plan.append((f, vrs, len(slots), slots, ", ".join(p.name for p, _ in members)))

        def get():
            out = [None] * total
            for f, vrs, n, slots, names in plan:
                try:
                    values = self._call_get(f, vrs, n)
                except Exception as exc:  # fmpy's FMICallException, with its status
                    raise self.fail(f"{self.api}Get{f} ({names})", exc) from None
                for (q, conv), v in zip(slots, values):
                    out[q] = conv(v)
            return out
        return get

    def set(self, ports, values) -> None:
        """Set ports to values (one list per port, as to_fmu returns): one call per function."""
        groups: dict[str, tuple[list, list, list]] = {}
        for p, v in zip(ports, values):
            vrs, vals, names = groups.setdefault(p.function, ([], [], []))
            vrs.append(p.vr)
            vals += v
            names.append(p.name)
        for f, (vrs, vals, names) in groups.items():
            try:
                getattr(self.fmu, f"set{f}")(vrs, vals)  # (fmpy: nValues = len(vals))
            except Exception as exc:
                if isinstance(exc, ComponentError):
                    raise
                raise self.fail(f"{self.api}Set{f} ({', '.join(names)})", exc) from None
