"""Interface check: does an FMU meet the contract of docs/interface.md for a role?

Against the role's variable table (fmu_src/interface.py), each contract variable is looked
up in the modelDescription under its contract name, or under the name a mapping gives it.
Reported:

* error   missing input or output; wrong causality; wrong type; a unit whose dimension
          differs from the contract's, or whose scale the mapping's gain/offset does not
          convert exactly (FMU value = gain * contract value + offset); not FMI 2.0
          co-simulation;
* warning missing parameter (only --set can miss it); a Real with no declared unit
          (taken as the contract's).

The master runs this check before any run with a swapped FMU and refuses on any error.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from .fmu_src.interface import UNITS

from .component3 import kind
from .errors import ConfigurationError, FmuLoadError
from .mapping import TABLES, Mapping, identity

_BASE = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


@dataclass(frozen=True)
class Finding:
    severity: str  # "error" | "warning"
    variable: str  # the contract name
    message: str

    def __str__(self) -> str:
        return f"{self.severity}: {self.variable}: {self.message}"


def _contract_unit(unit: str):
    """(exponents, factor, offset) of one of our SI unit names."""
    exps = {k: v for k, v in UNITS.get(unit, {}).items()}
    return exps, 1.0, 0.0


def _fmu_unit(md, name: str):
    for u in md.unitDefinitions:
        if u.name == name:
            b = u.baseUnit
            if b is None:  # no BaseUnit: dimensionless, scale 1
                return {}, 1.0, 0.0
            exps = {k: getattr(b, k) for k in _BASE if getattr(b, k, 0)}
            return exps, float(b.factor or 1.0), float(b.offset or 0.0)
    return UNITS.get(name) and _contract_unit(name)


def check_fmu(path: str | Path, role: str, mapping: Mapping | None = None) -> list[Finding]:
    """Every difference between the FMU at path and the role's contract, as Findings."""
    from fmpy import read_model_description  # noqa: PLC0415

    if role not in TABLES:
        raise ConfigurationError(f"role {role!r}: must be plant or controller")
    path = Path(path)
    if not path.is_file():
        raise FmuLoadError(f"{path}: no such FMU")
    try:
        md = read_model_description(str(path), validate=False)
    except Exception as exc:
        raise FmuLoadError(f"{path}: not a readable FMU: {exc}") from None
    mapping = mapping or identity(role)
    out: list[Finding] = []
    if md.fmiVersion not in ("2.0", "3.0") or md.coSimulation is None:
        out.append(Finding("error", "(model)", f"FMI {md.fmiVersion}"
                           f"{'' if md.coSimulation else ' without co-simulation'}; the "
                           "contract is FMI 2.0 or 3.0 co-simulation"))
    variables = {v.name: v for v in md.modelVariables}
    for var in TABLES[role]:
        m = mapping.get(var.name)
        shown = var.name if m.name == var.name else f"{var.name} (as {m.name})"
        v = variables.get(m.name)
        if v is None:
            sev = "warning" if var.causality == "parameter" or var.optional else "error"
            out.append(Finding(sev, shown, f"missing {var.causality} ({var.kind}"
                               f"{', ' + var.unit if var.unit else ''})"))
            continue
        if v.causality != var.causality:
            out.append(Finding("error", shown, f"causality is {v.causality}, must be "
                               f"{var.causality}"))
        if kind(v.type) != var.kind:
            out.append(Finding("error", shown, f"type is {v.type}, must be {var.kind}"))
            continue
        if var.kind != "Real" or not var.unit:
            continue
        if not v.unit:
            if not m.is_identity:
                out.append(Finding("error", shown, "declares no unit, so the mapping's gain "
                                   f"{m.gain:g} cannot be checked against {var.unit}"))
            else:
                out.append(Finding("warning", shown, f"declares no unit (taken as {var.unit})"))
            continue
        fu = _fmu_unit(md, v.unit)
        if fu is None:
            out.append(Finding("error", shown, f"unit {v.unit!r} has no definition"))
            continue
        exps, factor, offset = fu
        want, _, _ = _contract_unit(var.unit)
        if exps != want:
            out.append(Finding("error", shown, f"unit {v.unit} is not {var.unit} (another "
                               "dimension)"))
            continue
        # SI = factor * fmu + offset  =>  fmu = SI / factor - offset / factor
        gain, off = 1.0 / factor, -offset / factor
        if not (math.isclose(m.gain, gain, rel_tol=1e-9)
                and math.isclose(m.offset, off, rel_tol=1e-9, abs_tol=1e-12)):
            if m.is_identity:
                out.append(Finding("error", shown, f"unit {v.unit}, the contract's is "
                                   f"{var.unit}: needs a mapping with gain {gain!r}"
                                   + (f", offset {off!r}" if off else "")))
            else:
                out.append(Finding("error", shown, f"unit {v.unit}: the mapping's gain "
                                   f"{m.gain!r}, offset {m.offset!r} do not convert "
                                   f"{var.unit} to it (needs gain {gain!r}, offset {off!r})"))
    return out


def errors(findings: list[Finding]) -> list[Finding]:
    return [f for f in findings if f.severity == "error"]


def require_contract(path: str | Path, role: str, mapping: Mapping | None = None) -> list[Finding]:
    """check_fmu, raising ConfigurationError with the whole list when anything is an error;
    returns the warnings otherwise."""
    found = check_fmu(path, role, mapping)
    bad = errors(found)
    if bad:
        hint = ("" if mapping and mapping.variables else
                f"; connect it through a mapping (--{role}-mapping FILE) that covers each "
                "difference")
        raise ConfigurationError(
            f"{role} FMU {Path(path).name} does not meet the interface contract "
            f"(docs/interface.md){hint}:\n" + "\n".join(f"  {f}" for f in bad))
    return found


__all__ = ["Finding", "check_fmu", "errors", "require_contract"]
