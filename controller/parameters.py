"""The guidance computer's parameters and what each accepts: one table.

The table drives every check of these parameters:
  * the Python guidance FMU (fmu_src/python_fmus/drag_guidance.py), at exit of initialization:
    `problems(values)`;
  * the C guidance FMU: fmu_src/native/csrc/drag_guidance/model.h holds the C table `c_table()`
    writes from this one, and model.c's parameter_problems() walks it as `problems` does.
    It is written once and committed rather than generated at each build: the FMU's
    sources/ then compile anywhere as they are, and the build ships model.h with no step of
    its own; tests/controller/test_computer_spec.py fails when it is not current (and rewrites it with
    ENTRY_COSIM_REGENERATE=1);
  * an experiment's configuration (cosim/entry/experiment.py, check()): `problems(values,
    configuration=True)`, where a parameter's declared range (`limits`, the min/max of its
    variable in fmu_src/contract/interface.py; a test checks they agree) replaces its rule.
Only the values given are checked: a parameter left out keeps its start value, which passes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .lateral import PARAMETERS as LATERAL_PARAMETERS
from .lateral import LateralSettings
from .modes import INDEXINGS
from .observer import DISCRETIZATIONS

DRAG_RATE_SOURCES = ("observer", "measured")


@dataclass(frozen=True)
class Parameter:
    """kind: Real (a finite number above `lower`, or from it with `closed`, and at most
    `upper`) or String (one of `words`); unit: its SI unit, named in the message when
    `said_unit`; limits: the narrower range (min, max) a configuration is held to, or None."""

    name: str
    kind: str
    unit: str = ""
    lower: float = 0.0
    closed: bool = False
    words: tuple = ()
    said_unit: bool = False
    limits: tuple | None = None
    upper: float = math.inf

    @property
    def rule(self) -> str:
        """What the guidance computer accepts, as the messages say it."""
        if self.kind == "String":
            return "must be one of " + ", ".join(self.words)
        unit = f" {self.unit}" if self.said_unit else ""
        if self.upper < math.inf:
            return f"must be a finite number in [{self.lower:g}, {self.upper:g}]{unit}"
        return f"must be a finite number {'>=' if self.closed else '>'} {self.lower:g}{unit}"

    def accepts(self, value) -> bool:
        if self.kind == "String":
            return value in self.words
        if not math.isfinite(value) or value > self.upper:
            return False
        return value >= self.lower if self.closed else value > self.lower


def _positive(name, unit, **kw):
    return Parameter(name, "Real", unit, **kw)


def _ranged(name, unit, low, high):
    """A Real in [low, high] (a configuration held to the same range)."""
    return Parameter(name, "Real", unit, low, closed=True, said_unit=unit != "1",
                     limits=(low, high), upper=high)


PARAMETERS = (
    _positive("eps0", "s"),
    _positive("a", "1"),
    _positive("b", "1"),
    _positive("l1", "1"),
    _positive("l2", "1"),
    _positive("eps", "s"),
    _positive("scale_height", "m"),
    _positive("mu", "m3/s2"),
    _positive("drag_average_period", "s", closed=True),
    Parameter("drag_rate_source", "String", words=DRAG_RATE_SOURCES),
    Parameter("observer_discretization", "String", words=DISCRETIZATIONS),
    Parameter("indexing", "String", words=INDEXINGS),
    _positive("range_update_time_constant", "s", said_unit=True, limits=(1.0e-3, 1.0e4)),
    _positive("range_update_freeze_range", "m", closed=True, said_unit=True,
              limits=(0.0, 1.0e6)),
    *(_ranged("lateral_" + name, "1" if unit == "-" else unit, low, high)
      for name, unit, low, high, _ in LATERAL_PARAMETERS),
    _ranged("target_longitude", "rad", -2.0 * math.pi, 2.0 * math.pi),
    _ranged("target_latitude", "rad", -0.5 * math.pi, 0.5 * math.pi),
    _positive("planet_radius", "m"),
    _positive("bank_rate_limit", "rad/s", closed=True, said_unit=True),
    _positive("bank_acceleration_limit", "rad/s2", closed=True, said_unit=True),
    _ranged("bank_model_feed", "1", 0.0, 1.0),
)
NAMES = tuple(p.name for p in PARAMETERS)
# the one rule between two parameters: the corridor's wide end above its narrow end
CORRIDOR_LOW, CORRIDOR_HIGH = "lateral_corridor_velocity_low", "lateral_corridor_velocity_high"
_DEFAULTS = {CORRIDOR_LOW: LateralSettings.corridor_velocity_low,
             CORRIDOR_HIGH: LateralSettings.corridor_velocity_high}


def problems(values, configuration: bool = False) -> list[str]:
    """'name = value: why' for each value of the table's parameters in values (a mapping)
    that the guidance computer refuses, in the table's order; configuration: a parameter
    with limits is held to them instead ('name = value: outside [min, max] unit')."""
    out = []
    for p in PARAMETERS:
        if p.name not in values:
            continue
        x = values[p.name]
        if configuration and p.limits is not None:
            lo, hi = p.limits
            if not lo <= x <= hi:
                out.append(f"{p.name} = {x:g}: outside [{lo:g}, {hi:g}] {p.unit}")
        elif not p.accepts(x):
            out.append(f"{p.name} = {x!r}: {p.rule}" if p.kind == "String"
                       else f"{p.name} = {x}: {p.rule}")
    if (CORRIDOR_LOW in values or CORRIDOR_HIGH in values) and not any(
            n.startswith((CORRIDOR_LOW, CORRIDOR_HIGH)) for n in out):
        lo, hi = (values.get(n, _DEFAULTS[n]) for n in (CORRIDOR_LOW, CORRIDOR_HIGH))
        if not hi > lo:  # (a value left out keeps its start value, LateralSettings')
            out.append(f"{CORRIDOR_HIGH} = {hi}: must be above {CORRIDOR_LOW} = {lo}")
    return out


BEGIN_C = "/* BEGIN parameter table: written by controller/parameters.py c_table(), do not edit */"
END_C = "/* END parameter table */"


def c_table() -> str:
    """The table as C (for model.h, between BEGIN_C and END_C): one ParameterRule per
    parameter, in the table's order, with its rule text; the words of a String parameter
    end with NULL. The value references (VR_*) come from the build's model_vars.h."""
    lines = [BEGIN_C,
             "typedef struct {",
             "    int vr;             /* value reference (model_vars.h) */",
             "    int is_word;        /* a String parameter: one of words */",
             "    double lower;       /* a Real one: finite and > lower (>= with closed) */",
             "    int closed;",
             "    double upper;       /* and <= upper */",
             "    const char *const *words;",
             "    const char *rule;   /* what the messages say */",
             "} ParameterRule;", ""]
    for p in PARAMETERS:
        if p.kind == "String":
            lines.append(f"static const char *const WORDS_{p.name.upper()}[] MAYBE_UNUSED = {{"
                         + ", ".join(f'"{w}"' for w in p.words) + ", NULL};")
    lines.append(f"#define N_PARAMETER_RULES {len(PARAMETERS)}")
    lines.append("static const ParameterRule PARAMETER_RULES[N_PARAMETER_RULES] MAYBE_UNUSED "
                 "= {")
    for p in PARAMETERS:
        words = f"WORDS_{p.name.upper()}" if p.kind == "String" else "NULL"
        upper = "INFINITY" if p.upper == math.inf else repr(p.upper)
        lines.append(f"    {{VR_{p.name.upper()}, {int(p.kind == 'String')}, {p.lower!r}, "
                     f"{int(p.closed)}, {upper}, {words},\n     \"{p.rule}\"}},")
    lines += ["};", END_C]
    return "\n".join(lines)


__all__ = ["CORRIDOR_HIGH", "CORRIDOR_LOW", "DRAG_RATE_SOURCES", "NAMES", "PARAMETERS", "Parameter", "c_table", "problems"]
