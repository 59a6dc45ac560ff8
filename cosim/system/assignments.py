"""Values typed by a user: --set COMPONENT.VARIABLE=VALUE, and the values of a sweep axis
(true/false, numbers, words; 1/0 for a Boolean parameter of the contract)."""

from __future__ import annotations

from ..errors import ConfigurationError
from .mapping import ROLES as COMPONENTS, TABLES


def parse_assignment(text: str) -> tuple[str, str, object]:
    """'COMPONENT.VARIABLE=VALUE' -> (component, variable, value); numbers become floats."""
    name, sep, raw = text.partition("=")
    comp, dot, var = name.strip().partition(".")
    if not sep or not dot or not var or not raw.strip():
        raise ConfigurationError(f"--set {text!r}: expected COMPONENT.VARIABLE=VALUE, "
                                 "e.g. plant.density_factor=1.1")
    if comp not in COMPONENTS:
        raise ConfigurationError(f"--set {text!r}: unknown component {comp!r}; "
                                 f"use one of {', '.join(COMPONENTS)}")
    return comp, var, coerce_value(comp, var, parse_value(raw))


def parse_assignments(texts) -> dict[str, dict[str, object]]:
    """Every --set: {component: {variable: value}}; a variable set twice is refused (which
    of two values was meant cannot be guessed)."""
    params: dict[str, dict[str, object]] = {c: {} for c in COMPONENTS}
    given: dict[tuple[str, str], str] = {}
    for text in texts:
        comp, var, value = parse_assignment(text)
        if (comp, var) in given:
            raise ConfigurationError(f"--set {comp}.{var}: given twice ({given[comp, var]!r} "
                                     f"and {text!r}); give it once")
        given[comp, var] = text
        params[comp][var] = value
    return params


def parse_value(raw: str) -> object:
    """A value typed by a user: true/false (any case) -> bool, a number -> float, else the
    word itself."""
    raw = raw.strip()
    if raw.lower() in ("true", "false"):
        return raw.lower() == "true"
    try:
        return float(raw)
    except ValueError:
        return raw


def coerce_value(comp: str, var: str, value: object) -> object:
    """1/0 given for a Boolean parameter of the contract (e.g. controller.range_update=1)
    -> True/False; anything else unchanged (check() reports what is still wrong)."""
    spec = next((v for v in TABLES.get(comp, ()) if v.name == var), None)
    if (spec is not None and spec.kind == "Boolean" and not isinstance(value, bool)
            and isinstance(value, (int, float)) and value in (0, 1)):
        return bool(value)
    return value



__all__ = ["coerce_value", "parse_assignment", "parse_assignments", "parse_value"]
