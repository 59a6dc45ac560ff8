"""Plumbing shared by the slaves: registration from a variable table, error reporting.

Shipped inside each FMU (under that FMU's own package name); imports pythonfmu.
"""

from __future__ import annotations

import math
import traceback
from operator import attrgetter

from pythonfmu.enums import Fmi2Causality, Fmi2Initial, Fmi2Status, Fmi2Variability
from pythonfmu.variables import Boolean, Integer, Real, String

_KINDS = {"Real": Real, "Integer": Integer, "Boolean": Boolean, "String": String}
_ZERO = {"Real": 0.0, "Integer": 0, "Boolean": False, "String": ""}


def register_table(slave, table) -> None:
    """Create one attribute per variable (its start value) and register it with pythonfmu.

    Parameters are fixed (set before initialization); outputs are calculated; Integer and
    Boolean outputs are discrete so that `fmpy validate` accepts them.
    """
    for var in table:
        cls = _KINDS[var.kind]
        if var.causality == "parameter":
            setattr(slave, var.name, var.start)
            kw = dict(causality=Fmi2Causality.parameter, variability=Fmi2Variability.fixed)
        elif var.causality == "input":
            setattr(slave, var.name, var.start)
            variability = Fmi2Variability.continuous if var.kind == "Real" else Fmi2Variability.discrete
            kw = dict(causality=Fmi2Causality.input, variability=variability)
        else:
            setattr(slave, var.name, _ZERO[var.kind])
            variability = Fmi2Variability.continuous if var.kind == "Real" else Fmi2Variability.discrete
            kw = dict(causality=Fmi2Causality.output, variability=variability,
                      initial=Fmi2Initial.calculated)
        slave.register_variable(cls(var.name, description=var.description, **kw))


def fast_access(slave, kind: str):
    """(getter, setter) for the slave's variables of one kind, reading and writing the
    attributes by name: pythonfmu's own check each variable's type and call a lambda per
    value, which costs more than the physics. The name lists are cached per request (the
    importer asks for the same value references every step). A value reference of another
    kind raises TypeError as pythonfmu does."""
    cls, cast = {"Real": (Real, float), "Integer": (Integer, int), "Boolean": (Boolean, bool)}[kind]
    names = {vr: v.name for vr, v in slave.vars.items() if isinstance(v, cls)}
    getters, setters = {}, {}

    def resolve(vrs):
        try:
            return [names[vr] for vr in vrs]
        except KeyError as exc:
            raise TypeError(f"Variable with valueReference={exc.args[0]} is not of type "
                            f"{kind}!") from None

    def get(vrs):
        key = tuple(vrs)
        g = getters.get(key)
        if g is None:
            wanted = resolve(key)
            if kind == "Real" and len(wanted) > 1:
                g = getters[key] = attrgetter(*wanted)  # Reals are stored as floats
            else:
                g = getters[key] = lambda obj, w=wanted: [cast(getattr(obj, n)) for n in w]
        return list(g(slave))

    def set_(vrs, values):
        key = tuple(vrs)
        wanted = setters.get(key)
        if wanted is None:
            wanted = setters[key] = resolve(key)
        for name, value in zip(wanted, values):
            setattr(slave, name, value)

    return get, set_


def install_fast_access(slave) -> None:
    """Replace the slave's get_/set_ real, integer and boolean by fast_access ones."""
    for kind in ("Real", "Integer", "Boolean"):
        get, set_ = fast_access(slave, kind)
        setattr(slave, f"get_{kind.lower()}", get)
        setattr(slave, f"set_{kind.lower()}", set_)


def report(slave, message: str, status=Fmi2Status.error) -> None:
    """Send a message to the importer's logger with the given status."""
    slave.log(f"[{slave.instance_name}] {message}", status)


def report_exception(slave, where: str) -> None:
    report(slave, f"{where} failed:\n{traceback.format_exc()}")


def non_finite(slave, names) -> list[str]:
    """Names (with values) of the attributes in names that are NaN or infinite."""
    if math.isfinite(sum(getattr(slave, n) for n in names)):
        return []  # the common case, in one pass (a NaN or inf anywhere makes the sum so)
    out = []
    for name in names:
        value = getattr(slave, name)
        if not math.isfinite(value):
            out.append(f"{name} = {value}")
    return out
