"""Mapping files: how a third-party FMU's variables meet our interface contract.

A mapping is a small TOML file, for one role (plant or controller):

    role = "plant"
    [variables]
    bank_angle = { name = "bank_cmd_deg", gain = 57.29577951308232 }
    velocity = "speed"

Each key is a contract name (docs/interface.md); the value is the FMU's name for it, and,
when the FMU uses other units, the linear relation  FMU value = gain * contract value + offset
(both directions: for an input the master sends gain * x + offset; for an output it reads
(y - offset) / gain). Contract variables not listed keep their names, unscaled.

`entry-cosim run --plant X.fmu --plant-mapping M.toml` turns the mapping into an SSP system
(connections with LinearTransformations) and runs that.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from .fmu_src import interface

from .errors import ConfigurationError

ROLES = ("plant", "controller")
TABLES = {"plant": interface.PLANT_VARIABLES, "controller": interface.GUIDANCE_VARIABLES}


@dataclass(frozen=True)
class Mapped:
    """The FMU's name for a contract variable, and FMU value = gain * contract + offset."""

    name: str
    gain: float = 1.0
    offset: float = 0.0

    @property
    def is_identity(self) -> bool:
        return self.gain == 1.0 and self.offset == 0.0


@dataclass(frozen=True)
class Mapping:
    role: str
    variables: dict[str, Mapped] = field(default_factory=dict)
    source: str = ""

    def fmu_name(self, contract: str) -> str:
        m = self.variables.get(contract)
        return m.name if m else contract

    def get(self, contract: str) -> Mapped:
        return self.variables.get(contract) or Mapped(contract)


def identity(role: str) -> Mapping:
    return Mapping(role, {}, "identity")


def parse_mapping(data: dict, source: str = "mapping") -> Mapping:
    """A Mapping from the TOML's content; every problem is reported at once."""
    problems = []
    role = data.get("role")
    if role not in ROLES:
        raise ConfigurationError(f"{source}: role = {role!r}: must be one of {', '.join(ROLES)}")
    contract = {v.name for v in TABLES[role]}
    unknown_keys = set(data) - {"role", "variables", "description"}
    if unknown_keys:
        problems.append(f"unknown key(s) {', '.join(sorted(unknown_keys))} (have role, "
                        "variables, description)")
    variables = {}
    raw = data.get("variables", {})
    if not isinstance(raw, dict):
        raise ConfigurationError(f"{source}: [variables] must be a table")
    for key, value in raw.items():
        label = f"variables.{key}"
        if key not in contract:
            problems.append(f"{label}: {key!r} is not a {role} variable of the contract "
                            "(docs/interface.md)")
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
        variables[key] = Mapped(value["name"], nums["gain"], nums["offset"])
    names = [m.name for m in variables.values()]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        problems.append(f"FMU variable(s) {', '.join(dup)} mapped from more than one contract "
                        "name")
    if problems:
        raise ConfigurationError(f"{source}: " + "; ".join(problems))
    return Mapping(role, variables, source)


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
    lines += [f'role = "{m.role}"', "", "[variables]"]
    for key, v in m.variables.items():
        if v.is_identity:
            lines.append(f'{key} = "{v.name}"')
        else:
            extra = f", gain = {v.gain!r}" + (f", offset = {v.offset!r}" if v.offset else "")
            lines.append(f'{key} = {{ name = "{v.name}"{extra} }}')
    return "\n".join(lines) + "\n"


__all__ = ["Mapped", "Mapping", "dump_mapping", "identity", "load_mapping", "parse_mapping"]
