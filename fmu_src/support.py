"""Plumbing shared by the slaves: registration from a variable table, error reporting.

Shipped inside each FMU (under that FMU's own package name); imports pythonfmu.
"""

from __future__ import annotations

import math
import traceback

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


def report(slave, message: str, status=Fmi2Status.error) -> None:
    """Send a message to the importer's logger with the given status."""
    slave.log(f"[{slave.instance_name}] {message}", status)


def report_exception(slave, where: str) -> None:
    report(slave, f"{where} failed:\n{traceback.format_exc()}")


def non_finite(slave, names) -> list[str]:
    """Names (with values) of the attributes in names that are NaN or infinite."""
    out = []
    for name in names:
        value = getattr(slave, name)
        if not math.isfinite(value):
            out.append(f"{name} = {value}")
    return out
