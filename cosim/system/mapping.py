"""Mapping files: how a third-party FMU's variables meet our interface contract.

A mapping is a small TOML file, for one role (plant or controller):

    role = "plant"
    [variables]
    bank_angle = { name = "bank_cmd_deg", gain = 57.29577951308232 }
    velocity = "speed"

Each key is a contract name (docs/interface.md); the value is the FMU's name for it, and
the linear relation  FMU value = gain * contract value + offset  (both directions: for an
input the master sends gain * x + offset; for an output it reads (y - offset) / gain).

* A name alone (`velocity = "v_nav_kms"`) converts through the units both sides declare: the
  contract's SI unit and the FMU's unit definition (BaseUnit factor and offset), e.g. km/s,
  deg, km or degC. A dimension mismatch, or an FMU unit that is not declared when the
  contract's is not dimensionless, is refused by resolve_entry() naming both.
* An explicit gain and/or offset overrides the units.
* A controller mapping's keys are the guidance's contract names or any plant output of the
  contract: `altitude = { name = "alt_nav_km" }` feeds the plant's altitude into the
  guidance's input alt_nav_km.
* A plant mapping may name a stop condition for a plant without a stop signal,
  `stop_when = "velocity <= 503"` (a plant output in contract units), which the master
  evaluates at communication points. The threshold may be a plant parameter instead of a
  number, `stop_when = "velocity <= trigger_velocity"` (its contract name, or the FMU's name
  this mapping gives it): the master compares with the value that parameter has in each run.
* Units: a variable's own `unit`, else the unit of its declaredType (FMI 3.0 Float64Type,
  FMI 2.0 SimpleType), see unit_of(). Types are compared by kind (FMI 3.0 Float64/Float32 are
  the contract's Real, IntN/UIntN its Integer); messages use the FMU's own type names.

Contract variables not listed keep their names, in the contract's units.
"""

from __future__ import annotations

import difflib
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from ..fmu_src.contract import interface

from ..components.component import kind
from ..errors import ConfigurationError

ROLES = ("plant", "controller")
TABLES = {"plant": interface.PLANT_VARIABLES, "controller": interface.GUIDANCE_VARIABLES}
_PLANT = {v.name: v for v in interface.PLANT_VARIABLES}
_BASE = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


@dataclass(frozen=True)
class Mapped:
    """The FMU's name for a contract variable, and FMU value = gain * contract + offset.

    explicit: the gain/offset were given (they override the units); None means "explicit
    when not the identity", so Mapped("x") converts by units and Mapped("x", 2.0) does not.
    """

    name: str
    gain: float = 1.0
    offset: float = 0.0
    explicit: bool | None = None

    @property
    def is_identity(self) -> bool:
        return self.gain == 1.0 and self.offset == 0.0

    @property
    def is_explicit(self) -> bool:
        return (not self.is_identity) if self.explicit is None else self.explicit


@dataclass(frozen=True)
class StopWhen:
    """The flight ends at the first communication point where `variable op threshold`
    (a plant output, in the contract's units); threshold is a number, or the contract name
    of a plant parameter (`parameter`), whose value in each run is the threshold."""

    variable: str
    op: str
    threshold: float | None
    parameter: str | None = None

    def __str__(self) -> str:
        rhs = self.parameter if self.parameter is not None else f"{self.threshold:g}"
        return f"{self.variable} {self.op} {rhs}"


def close_names(name: str, names, n: int = 3) -> list[str]:
    """The names most like `name` (difflib), for a 'did you mean'."""
    names = [x for x in names if x]
    found = difflib.get_close_matches(name, names, n=n, cutoff=0.6)
    low = {x.lower(): x for x in names}
    if name.lower() in low and low[name.lower()] not in found:
        found.insert(0, low[name.lower()])
    return found


def did_you_mean(name: str, names, n: int = 3) -> str:
    """' (did you mean 'speed'?)' or ''."""
    found = close_names(name, names, n)
    if not found:
        return ""
    return " (did you mean " + " or ".join(repr(x) for x in found) + "?)"


_PLANT_OUTPUTS = [v.name for v in interface.PLANT_VARIABLES
                  if v.causality == "output" and v.kind == "Real"]
_PLANT_REAL_PARAMETERS = [v.name for v in interface.PLANT_VARIABLES
                          if v.causality == "parameter" and v.kind == "Real"]


def parse_stop_when(text: str, source: str = "stop_when", variables=None) -> StopWhen:
    """variables: the mapping's {contract name: Mapped}, to tell an FMU name from a contract
    name (the variable must be the contract's; a parameter may be either)."""
    m = re.fullmatch(r"\s*([A-Za-z_]\w*)\s*(<=|>=|<|>)\s*(\S+)\s*", str(text))
    if not m:
        raise ConfigurationError(f"{source} = {text!r}: expected 'VARIABLE OP NUMBER' or "
                                 "'VARIABLE OP PARAMETER' with OP one of <=, <, >=, >, e.g. "
                                 "'velocity <= 503' or 'velocity <= trigger_velocity'")
    name, op, raw = m.groups()
    by_fmu = {v.name: k for k, v in (variables or {}).items()}
    var = _PLANT.get(name)
    if var is None or var.causality != "output" or var.kind != "Real":
        if by_fmu.get(name) in _PLANT_OUTPUTS:
            hint = (f"; {name!r} is the FMU's name, the contract's is {by_fmu[name]!r}: write "
                    f"stop_when = \"{by_fmu[name]} {op} {raw}\"")
        else:
            hint = did_you_mean(name, _PLANT_OUTPUTS)
        raise ConfigurationError(f"{source} = {text!r}: {name!r} is not a Real plant output of "
                                 f"the contract (docs/interface.md){hint}")
    try:
        x = float(raw)
    except ValueError:
        x = None
    if x is None and re.fullmatch(r"[A-Za-z_][\w.]*", raw):
        key = raw if raw in _PLANT_REAL_PARAMETERS else by_fmu.get(raw)
        if key not in _PLANT_REAL_PARAMETERS:
            raise ConfigurationError(
                f"{source} = {text!r}: {raw!r} is neither a number nor a Real plant parameter "
                f"of the contract (docs/interface.md) or the FMU's name for one in this "
                f"mapping{did_you_mean(raw, _PLANT_REAL_PARAMETERS + list(by_fmu))}")
        return StopWhen(name, op, None, key)
    if x is None or not math.isfinite(x):
        raise ConfigurationError(f"{source} = {text!r}: {raw!r} is not a finite number")
    return StopWhen(name, op, x)


@dataclass(frozen=True)
class Mapping:
    role: str
    variables: dict[str, Mapped] = field(default_factory=dict)
    source: str = ""
    stop_when: StopWhen | None = None

    def fmu_name(self, contract: str) -> str:
        m = self.variables.get(contract)
        return m.name if m else contract

    def get(self, contract: str) -> Mapped:
        return self.variables.get(contract) or Mapped(contract)


def identity(role: str) -> Mapping:
    return Mapping(role, {}, "identity")


def contract_variable(role: str, key: str):
    """The contract Variable a mapping key of this role names (for a controller: its own
    variable, or the plant output that feeds one of its inputs), or None."""
    own = {v.name: v for v in TABLES[role]}.get(key)
    if own is not None:
        return own
    if role == "controller" and key in interface.PLANT_SIGNALS:
        return _PLANT[key]
    return None


def parse_mapping(data: dict, source: str = "mapping") -> Mapping:
    """A Mapping from the TOML's content; every problem is reported at once."""
    problems = []
    role = data.get("role")
    if role not in ROLES:
        raise ConfigurationError(f"{source}: role = {role!r}: must be one of {', '.join(ROLES)}")
    contract = {v.name for v in TABLES[role]}
    if role == "controller":
        contract |= set(interface.PLANT_SIGNALS)
    allowed = {"role", "variables", "description"} | ({"stop_when"} if role == "plant" else set())
    unknown_keys = set(data) - allowed
    if unknown_keys:
        problems.append(f"unknown key(s) {', '.join(sorted(unknown_keys))} (have "
                        f"{', '.join(sorted(allowed))})")
    variables = {}
    raw = data.get("variables", {})
    if not isinstance(raw, dict):
        raise ConfigurationError(f"{source}: [variables] must be a table")
    for key, value in raw.items():
        label = f"variables.{key}"
        if key not in contract:
            what = ("a controller variable or plant output" if role == "controller"
                    else "a plant variable")
            problems.append(f"{label}: {key!r} is not {what} of the contract "
                            f"(docs/interface.md){did_you_mean(key, sorted(contract))}")
            continue
        if isinstance(value, str):
            variables[key] = Mapped(value)
            continue
        if not isinstance(value, dict) or not isinstance(value.get("name"), str):
            problems.append(f"{label}: give the FMU's name, or {{ name = ..., gain = ..., "
                            "offset = ... }}")
            continue
        extra = set(value) - {"name", "gain", "offset"}
        if extra:
            problems.append(f"{label}: unknown key(s) {', '.join(sorted(extra))}")
        nums = {}
        for k, default in (("gain", 1.0), ("offset", 0.0)):
            x = value.get(k, default)
            if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
                problems.append(f"{label}.{k} = {x!r}: must be a finite number")
                x = default
            nums[k] = float(x)
        if nums["gain"] == 0.0:
            problems.append(f"{label}.gain = 0: must not be zero")
        variables[key] = Mapped(value["name"], nums["gain"], nums["offset"],
                                explicit="gain" in value or "offset" in value)
    stop_when = None
    if "stop_when" in data and role == "plant":
        try:
            stop_when = parse_stop_when(data["stop_when"], variables=variables)
        except ConfigurationError as exc:
            problems.append(str(exc))
    names = [m.name for m in variables.values()]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        problems.append(f"FMU variable(s) {', '.join(dup)} mapped from more than one contract "
                        "name")
    if problems:
        raise ConfigurationError(f"{source}: " + "; ".join(problems))
    return Mapping(role, variables, source, stop_when)


def load_mapping(path: str | Path, role: str | None = None) -> Mapping:
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text())
    except OSError as exc:
        raise ConfigurationError(f"mapping file {path}: cannot be read: {exc.strerror}") from None
    except tomllib.TOMLDecodeError as exc:
        raise ConfigurationError(f"mapping file {path}: not valid TOML: {exc}") from None
    m = parse_mapping(data, f"mapping file {path}")
    if role is not None and m.role != role:
        raise ConfigurationError(f"mapping file {path}: is for the {m.role}, given for the {role}")
    return m


def dump_mapping(m: Mapping, description: str = "") -> str:
    """TOML text of a mapping (the inverse of load_mapping)."""
    lines = []
    if description:
        lines += [f"# {line}" if line else "#" for line in description.splitlines()]
    lines += [f'role = "{m.role}"']
    if m.stop_when is not None:
        lines.append(f'stop_when = "{m.stop_when}"')
    lines += ["", "[variables]"]
    for key, v in m.variables.items():
        if not v.is_explicit:
            lines.append(f'{key} = "{v.name}"')
        else:
            extra = f", gain = {v.gain!r}" + (f", offset = {v.offset!r}" if v.offset else "")
            lines.append(f'{key} = {{ name = "{v.name}"{extra} }}')
    return "\n".join(lines) + "\n"


# -- names -----------------------------------------------------------------------------

# Usual short names of contract variables in other tools' FMUs (for drafts and hints).
SYNONYMS = {
    "bank_angle": ["sigma", "bank", "roll"],
    "state_time": ["t", "time"],
    "altitude": ["h", "alt", "height"],
    "radius": ["r", "rad_dist", "rmag"],
    "velocity": ["v", "vel", "speed"],
    "flight_path_angle": ["gamma", "fpa", "path"],
    "heading": ["psi", "chi", "azimuth", "azi", "head"],
    "longitude": ["lon", "long", "phi"],
    "latitude": ["lat", "theta"],
    "downrange": ["down", "s", "range"],
    "crossrange": ["cross", "xrange"],
    "density": ["rho"],
    "drag_accel": ["drag", "d", "dacc"],
    "lift_accel": ["lift", "l", "lacc"],
    "drag_rate": ["ddot", "ddrag", "dot"],
    "gravity": ["g", "grav"],
    "termination": ["done", "stop", "end", "ended", "finished", "flag", "terminated"],
    "density_factor": ["k", "rho", "krho"],
    "cd_factor": ["k", "cd", "kcd"],
    "cl_factor": ["k", "cl", "kcl"],
    "mass_factor": ["k", "m", "km"],
    "trigger_velocity": ["stop", "vstop", "v", "trigger"],
    "planet_radius": ["r0", "rp", "planet"],
    "initial_altitude": ["h0", "alt0"],
    "initial_velocity": ["v0"],
    "initial_flight_path_angle": ["gamma0", "fpa0"],
    "initial_heading": ["psi0", "chi0"],
}

def words(text: str) -> list[str]:
    """'bank_cmd_deg' -> ['bank', 'cmd', 'deg']; 'vNavKms' -> ['v', 'nav', 'kms']."""
    text = re.sub(r"([a-z0-9])([A-Z])", r"\1 \2", text or "")
    return [w.lower() for w in re.split(r"[^A-Za-z0-9]+", text) if w]


# -- units ----------------------------------------------------------------------------


def contract_unit(unit: str) -> dict:
    """Exponents of the SI base units of one of the contract's unit names."""
    return dict(interface.UNITS.get(unit, {}))


def fmu_unit(md, name: str):
    """(exponents, factor, offset) of a unit of the FMU's modelDescription: SI value =
    factor * value + offset (its BaseUnit); None when the FMU does not define it."""
    for u in getattr(md, "unitDefinitions", None) or []:
        if u.name == name:
            b = u.baseUnit
            if b is None:  # no BaseUnit: dimensionless, scale 1
                return {}, 1.0, 0.0
            exps = {k: getattr(b, k) for k in _BASE if getattr(b, k, 0)}
            return exps, float(b.factor or 1.0), float(b.offset or 0.0)
    if name in interface.UNITS:
        return contract_unit(name), 1.0, 0.0
    return None


def units_read_by_name(md, variables) -> list[str]:
    """The units of these FMU variables that the FMU does not define (no UnitDefinitions
    entry) and that are taken by name as the contract's SI units (fmu_unit), sorted."""
    defined = {u.name for u in getattr(md, "unitDefinitions", None) or []}
    return sorted({u for u in (unit_of(v) for v in variables)
                   if u and u != "1" and u not in defined and u in interface.UNITS})


def unit_of(var) -> str:
    """The unit of an FMU variable: its own `unit` attribute, else its declaredType's (FMI 3.0
    Float64Type/Float32Type, FMI 2.0 SimpleType Real), else ''."""
    unit = getattr(var, "unit", None)
    if unit:
        return unit
    declared = getattr(var, "declaredType", None)
    return (getattr(declared, "unit", None) or "") if declared is not None else ""


def type_name(kind_: str, md) -> str:
    """The FMU's own name for a contract kind: Float64 / Int32 in FMI 3.0, else the kind."""
    if getattr(md, "fmiVersion", "2.0") == "3.0":
        return {"Real": "Float64", "Integer": "Int32"}.get(kind_, kind_)
    return kind_


def unit_conversion(contract: str, md, unit: str):
    """(gain, offset) with FMU value = gain * SI value + offset for an FMU variable in `unit`,
    or a problem string (another dimension, or not defined)."""
    fu = fmu_unit(md, unit)
    if fu is None:
        return f"unit {unit!r} has no definition in the FMU's UnitDefinitions"
    exps, factor, offset = fu
    if exps != contract_unit(contract):
        return "another dimension"
    return 1.0 / factor, -offset / factor


def resolve_entry(role: str, key: str, m: Mapped, md, var, where: str = "",
                  listed: bool = True):
    """The numeric Mapped for one contract key: explicit gain/offset as given, otherwise
    converted through both sides' units. Returns (Mapped, problem or None, note or None).
    var: the FMU's ScalarVariable (fmpy) the key maps to; listed: the key is an entry of the
    mapping (False: a contract name the mapping leaves alone, which keeps the contract's
    units when the FMU declares none)."""
    cv = contract_variable(role, key)
    if cv is None or cv.kind != "Real" or kind(var.type) != "Real":
        return Mapped(m.name, m.gain, m.offset, explicit=m.is_explicit), None, None
    cu, fu = cv.unit or "1", unit_of(var)
    shown = f"contract {key} [{cu}] and {where}{var.name} [{fu or 'no unit'}]"
    if m.is_explicit:
        note = None
        if fu:
            conv = unit_conversion(cu, md, fu)
            if not isinstance(conv, str) and not (
                    math.isclose(conv[0], m.gain, rel_tol=1e-9)
                    and math.isclose(conv[1], m.offset, rel_tol=1e-9, abs_tol=1e-12)):
                note = (f"{shown}: the explicit gain {m.gain!r}, offset {m.offset!r} override "
                        f"the units' conversion (gain {conv[0]!r}, offset {conv[1]!r})")
        return Mapped(m.name, m.gain, m.offset, explicit=True), None, note
    if not fu:
        if cu == "1":
            return Mapped(m.name, explicit=False), None, None
        if not listed:
            return Mapped(m.name, explicit=False), None, (
                f"{shown}: declares no unit (not in the mapping: taken as {cu})")
        return None, (f"{shown}: the FMU declares no unit, so the conversion is unknown; "
                      "give gain (and offset) explicitly"), None
    conv = unit_conversion(cu, md, fu)
    if isinstance(conv, str):
        if fu == cu:
            return Mapped(m.name, explicit=False), None, None
        return None, f"{shown}: {conv}; cannot convert", None
    return Mapped(m.name, conv[0], conv[1], explicit=False), None, None


__all__ = ["SYNONYMS", "Mapped", "Mapping", "StopWhen", "close_names",
           "contract_variable", "did_you_mean", "dump_mapping", "fmu_unit", "identity",
           "load_mapping", "parse_mapping", "parse_stop_when", "resolve_entry", "type_name",
           "unit_conversion", "unit_of", "units_read_by_name", "words"]
