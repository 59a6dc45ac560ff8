"""Interface check: does an FMU meet the contract of docs/interface.md for a role?

Against the role's variable table (fmu_src/contract/interface.py), each contract variable is looked
up in the modelDescription under its contract name, or under the name a mapping gives it,
and what is missing is judged by its tier (interface.tier_of):

* error   a variable the loop needs is missing (the bank command on both sides; for a plant
          the signals the guidance reads, by default DragGuidance's six inputs, and a stop
          signal of type Integer, Boolean or Real unless the mapping names `stop_when`; for
          a guidance, an input that no plant signal feeds); wrong causality or type of a
          variable the loop or the summary needs; a unit of another dimension, or a unit the
          FMU does not declare for a variable mapped by name only (see mapping.resolve_entry);
          not FMI 2.0 or 3.0 co-simulation (or, for a plant, model exchange);
* warning a summary output that is missing and cannot be derived; an explicit gain/offset
          that overrides the units' conversion;
* note    a missing diagnostic or parameter; a summary output that will be derived; a Real
          the mapping does not list whose FMU variable declares no unit (taken as the
          contract's).

Types compare by kind (component.kind: FMI 3.0 Float64/Float32 are Real, IntN/UIntN Integer);
messages name the FMU's own types. Units: mapping.unit_of (the variable's, else its
declaredType's). Refused in one line before any finding (ConfigurationError/FmuLoadError,
by check and run alike): an FMU with no co-simulation or model-exchange binary for this
machine's platform, or one built for another processor (platforms.require_platform), one
whose binary lacks a function its FMI version and interfaces require (loaded and looked up:
components/validity.require_functions), and a mapping whose role does not match the FMU
(require_role). The modelDescription's validation problems (fmpy's) and start values that
are not numbers are warnings.

resolve() also returns the mapping with every gain and offset in numbers (the units'
conversions filled in): what the system description is built from. Every run with a swapped
FMU runs this check first and refuses on any error.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ..fmu_src.contract import interface
from ..fmu_src.contract.interface import tier_of

from ..components.component import kind
from ..errors import ConfigurationError
from ..components.platforms import loadable_interfaces, require_platform
from ..components.validity import (non_numeric_starts, require_functions, summarize_problems,
                                   validation_problems)
from .mapping import (SYNONYMS, TABLES, Mapped, Mapping, contract_variable, did_you_mean,
                      identity, resolve_entry, type_name, units_read_by_name, words)
from ..components import model_description

# What DragGuidance reads; its drag_rate input only with drag_rate_source = 'measured' (the
# paper's state-feedback case): a plant without a drag rate flies it with the observer.
GUIDANCE_READS = tuple(v.name for v in interface.GUIDANCE_VARIABLES
                       if v.causality == "input" and v.name != "drag_rate")


@dataclass(frozen=True)
class Finding:
    severity: str  # "error" | "warning" | "note"
    variable: str  # the contract name (and the FMU's, when mapped)
    message: str

    def __str__(self) -> str:
        return f"{self.severity}: {self.variable}: {self.message}"


def read_md(path: str | Path):
    """The FMU's model description (components/model_description.py: one reader, one
    error text)."""
    return model_description.read(path)


def _validity(path, md) -> list[Finding]:
    """Warnings: fmpy's validation problems of the modelDescription (their count and kinds),
    and the start values that are not numbers, by name."""
    out = []
    problems = validation_problems(path)
    if problems:
        out.append(Finding("warning", "(model)", "fmpy's validation of its modelDescription.xml "
                           f"finds {summarize_problems(problems)} (an importer that validates, "
                           "as fmpy.simulate_fmu does, refuses it; all of them: fmpy validate "
                           f"{Path(path).name})"))
    bad = non_numeric_starts(md)
    if bad:
        out.append(Finding("warning", "(model)", f"{len(bad)} start value(s) are not numbers: "
                           + ", ".join(f"{n} = {s!r}" for n, s in bad)
                           + " (an expression is the exporting tool's, not FMI's: the FMU "
                           "computes its own; set them to fly other values)"))
    return out


def _derivable(name: str, present) -> str | None:
    if name == "altitude" and "radius" in present:
        return interface.DERIVATIONS["altitude"]
    if name in ("downrange", "crossrange") and {"longitude", "latitude"} <= present:
        return interface.DERIVATIONS[name]
    if name == "state_time":
        return interface.DERIVATIONS["state_time"]
    return None


def resolve(path: str | Path, role: str, mapping: Mapping | None = None,
            reads=None) -> tuple[Mapping, list[Finding]]:
    """(the mapping with numeric gains for every contract variable the FMU has, findings).

    reads (plant role): the contract names of the plant signals the connected guidance
    reads (default: DragGuidance's inputs)."""
    if role not in TABLES:
        raise ConfigurationError(f"role {role!r}: must be plant or controller")
    md = read_md(path)
    mapping = mapping or identity(role)
    reads = set(GUIDANCE_READS if reads is None else reads)
    out: list[Finding] = []
    if md.fmiVersion not in ("2.0", "3.0") or (md.coSimulation is None and (
            role != "plant" or md.modelExchange is None)):
        out.append(Finding("error", "(model)", f"FMI {md.fmiVersion}"
                           f"{'' if md.coSimulation else ' without co-simulation'}; the "
                           "contract is FMI 2.0 or 3.0 co-simulation (or, for a plant, "
                           "model exchange)"))
    else:
        require_platform(path, md)
        require_functions(path, md)
        out += _validity(path, md)
        if md.coSimulation is None:
            out.append(Finding("note", "(model)", "model exchange only: the master integrates it "
                               "between communication points (--me-rtol, --me-method)"))
    variables = {v.name: v for v in md.modelVariables}
    require_role(path, md, role, mapping)
    resolved: dict[str, Mapped] = {}
    present = set()
    for var in TABLES[role]:
        if mapping.get(var.name).name in variables:
            present.add(var.name)
    for var in TABLES[role]:
        m = mapping.get(var.name)
        shown = var.name if m.name == var.name else f"{var.name} (as {m.name})"
        tier = tier_of(var, role)
        v = variables.get(m.name)
        if v is None:
            f = _missing(role, var, shown, tier, mapping, reads, present, md)
            if var.name in mapping.variables:  # the mapping names it: say the FMU lacks it
                hint = did_you_mean(m.name, [x.name for x in md.modelVariables
                                             if x.causality == var.causality])
                f = Finding(f.severity, f.variable, f"the FMU has no {m.name!r}{hint}; "
                            + f.message)
            out.append(f)
            continue
        hard = tier in ("loop", "summary")
        if v.causality != var.causality:
            out.append(Finding("error" if hard else "warning", shown,
                               f"causality is {v.causality}, must be {var.causality}"
                               + ("" if hard else " (left out)")))
            continue
        if getattr(v, "dimensions", None):  # an FMI 3.0 array: no contract variable is one
            out.append(Finding("error" if hard else "warning", shown,
                               f"is an array ({v.type} with {len(v.dimensions)} "
                               "dimension(s)); the contract's variable is a scalar"
                               + ("" if hard else " (left out)")))
            continue
        if var.name == "termination" and role == "plant":
            if kind(v.type) not in ("Integer", "Boolean", "Real"):
                allowed = ", ".join(type_name(k, md) for k in ("Integer", "Boolean"))
                out.append(Finding("error", shown, f"type is {v.type}; a stop signal must be "
                                   f"{allowed} or {type_name('Real', md)}"))
                continue
        elif kind(v.type) != var.kind:
            want = type_name(var.kind, md)
            want += f" (the contract's {var.kind})" if want != var.kind else ""
            out.append(Finding("error" if hard else "warning", shown,
                               f"type is {v.type}, must be {want}"
                               + ("" if hard else " (left out)")))
            continue
        r, problem, note = resolve_entry(role, var.name, m, md, v,
                                         listed=var.name in mapping.variables)
        if problem:
            out.append(Finding("error", shown, problem))
            continue
        if note:
            out.append(Finding("warning" if r.explicit and "override" in note else "note",
                               shown, note))
        resolved[var.name] = r
    if role == "controller":
        out += _guidance_inputs(md, mapping, resolved, variables)
    if mapping.stop_when is not None and role == "plant":
        sw = mapping.stop_when
        outputs = [x.name for x in md.modelVariables if x.causality == "output"]
        for key, what in ((sw.variable, "output"), (sw.parameter, "parameter")):
            if key is None or key in resolved:
                continue
            name = mapping.fmu_name(key)
            names = outputs if what == "output" else [
                x.name for x in md.modelVariables if x.causality == "parameter"]
            out.append(Finding("error", f"stop_when ({sw})", f"the FMU has no {what} "
                               f"{name!r} for {key}{did_you_mean(name, names)}"))
        if "termination" in resolved:
            out.append(Finding("warning", f"stop_when ({sw})", "the mapping also names a stop "
                               f"signal (termination = {resolved['termination'].name!r}): "
                               "both stop the flight, whichever holds first"))
    by_name = units_read_by_name(md, [variables[r.name] for r in resolved.values()
                                      if r.name in variables])
    if by_name:
        out.append(Finding("note", "(units)", "no UnitDefinitions for " + ", ".join(by_name)
                           + ": read by name, as the SI units of docs/interface.md"))
    return Mapping(role, resolved, mapping.source, mapping.stop_when), out


def _missing(role, var, shown, tier, mapping, reads, present, md=None) -> Finding:
    what = (f"missing {var.causality} ({type_name(var.kind, md)}"
            f"{', ' + var.unit if var.unit else ''})")
    if var.causality == "parameter":
        return Finding("note", shown, f"{what}: only a study that sets it needs it")
    if role == "plant":
        if var.name == "termination":
            if mapping.stop_when is not None:
                return Finding("note", shown, f"no stop signal: the master ends the flight at "
                               f"the first communication point where {mapping.stop_when}, the "
                               "end state interpolated to the crossing")
            return Finding("warning", shown, f"{what}: no stop signal (an "
                           f"{type_name('Integer', md)}, Boolean or {type_name('Real', md)} "
                           "output) and no stop_when = \"...\" in the mapping: the flight "
                           "ends only where the FMU asks to through the standard's "
                           "terminateSimulation, else at the stop time")
        if var.name == "bank_angle":
            return Finding("error", shown, f"{what}: the bank command")
        if tier == "loop" and var.name in reads:
            return Finding("error", shown, f"{what}: the guidance reads it")
        if var.name == "drag_rate":
            return Finding("note", shown, f"{what}: DragGuidance reads it only with "
                           "drag_rate_source = 'measured'; with its observer it needs none")
        if tier in ("loop", "summary") or var.name in ("state_time", "crossrange"):
            how = _derivable(var.name, present)
            if how:
                return Finding("note", shown, f"{what}: the summary derives it ({how})")
            if tier == "summary":
                return Finding("warning", shown, f"{what}: the summary cannot derive it and "
                               "leaves it out")
    if role == "controller":
        if var.name == "bank_angle":
            return Finding("error", shown, f"{what}: the bank command")
        if var.causality == "input":
            return Finding("note", shown, f"{what}: this guidance does not read it")
    return Finding("note", shown, f"{what}: a diagnostic; the summary, CSV and figures leave "
                   "it out")


def _guidance_inputs(md, mapping, resolved, variables) -> list[Finding]:
    """Every Real input of a guidance must be fed by one plant signal of the contract."""
    out = []
    fed = {m.name: key for key, m in mapping.variables.items()}
    for v in md.modelVariables:
        if v.causality != "input":
            continue
        key = fed.get(v.name) or (v.name if v.name in interface.PLANT_SIGNALS else None)
        if key is None:
            out.append(Finding("error", v.name, "input of the guidance that no plant signal "
                               f"feeds: map a plant output to it (e.g. {_guess(v)} = "
                               f"\"{v.name}\" in the controller mapping)"))
            continue
        if kind(v.type) != "Real":
            out.append(Finding("error", f"{key} (as {v.name})", f"type is {v.type}; a guidance "
                               f"input fed by a plant signal must be {type_name('Real', md)}"))
            continue
        if key in resolved:
            continue
        cv = contract_variable("controller", key)
        if cv is not None and cv.causality == "output" and key not in {
                x.name for x in TABLES["controller"]}:
            r, problem, note = resolve_entry("controller", key, mapping.get(key), md, v)
            shown = f"{key} (as {v.name})"
            if problem:
                out.append(Finding("error", shown, problem))
                continue
            if note:
                out.append(Finding("warning" if "override" in note else "note", shown, note))
            resolved[key] = r
    inputs = [x.name for x in md.modelVariables if x.causality == "input"]
    for key, m in mapping.variables.items():
        if m.name not in variables:
            if key not in {x.name for x in TABLES["controller"]}:
                out.append(Finding("error", f"{key} (as {m.name})", "the mapping names an input "
                                   f"the FMU does not have{did_you_mean(m.name, inputs)}"))
    return out


_OTHER = {"plant": "controller", "controller": "plant"}
_ROLE_WORD = {"plant": "plant", "controller": "guidance (controller)"}


def require_role(path: str | Path, md, role: str, mapping: Mapping) -> None:
    """ConfigurationError in one line when the FMU is the other role's: most of the inputs
    and outputs the role's mapping (or the contract's own names) points at have the other
    causality there (a plant mapping given for a guidance FMU, or the other way round)."""
    variables = {v.name: v for v in md.modelVariables}
    wrong, right, example = 0, 0, None
    keys = [v.name for v in TABLES[role]]
    if role == "controller":
        keys += [k for k in mapping.variables if k not in keys]
    for key in keys:
        cv = contract_variable(role, key)
        v = variables.get(mapping.fmu_name(key))
        if cv is None or v is None or v.causality not in ("input", "output"):
            continue
        want = cv.causality
        if role == "controller" and key not in {x.name for x in TABLES[role]}:
            want = "input"  # a plant signal that feeds the guidance
        if want not in ("input", "output"):
            continue
        if v.causality == want:
            right += 1
        else:
            wrong += 1
            if example is None or key == "bank_angle":
                example = (key, v.name, v.causality)
    listed = [m.name for m in mapping.variables.values()]
    if listed and not any(n in variables for n in listed):
        raise ConfigurationError(
            f"{role} FMU {Path(path).name}: has none of the {len(listed)} variables the "
            f"{role} mapping ({mapping.source}) names (e.g. {listed[0]!r}): is the mapping for "
            "another FMU, or the FMU another role's?")
    if wrong and wrong > right:
        key, name, caus = example
        source = (f"the {role} mapping ({mapping.source})" if mapping.variables
                  else f"the {role} contract")
        other = _OTHER[role]
        raise ConfigurationError(
            f"{role} FMU {Path(path).name} looks like a {_ROLE_WORD[other]}, not a "
            f"{_ROLE_WORD[role]}: {wrong} of the {wrong + right} inputs and outputs named by "
            f"{source} have the other causality ({key} = {name!r} is its {caus}); give it as "
            f"the {other} (--{other}, --role {other}) or give the {role}'s FMU")


def _guess(var) -> str:
    """The plant signal whose usual names best match an FMU input's name (for a hint)."""
    best, score = "velocity", 0
    for key in interface.PLANT_SIGNALS:
        keys = set(words(key)) | set(SYNONYMS.get(key, ()))
        n = sum(w in keys for w in words(var.name))
        if n > score:
            best, score = key, n
    return best


def check_fmu(path: str | Path, role: str, mapping: Mapping | None = None,
              reads=None) -> list[Finding]:
    """Every difference between the FMU at path and the role's contract, as Findings."""
    return resolve(path, role, mapping, reads)[1]


def errors(findings: list[Finding]) -> list[Finding]:
    return [f for f in findings if f.severity == "error"]


def refusal(path, role: str, mapping: Mapping | None, bad) -> ConfigurationError:
    hint = ("" if mapping and mapping.variables else
            f"; connect it through a mapping (--{role}-mapping FILE) that covers each "
            "difference")
    return ConfigurationError(
        f"{role} FMU {Path(path).name} does not meet the interface contract "
        f"(docs/interface.md){hint}:\n" + "\n".join(f"  {f}" for f in bad))


def require_contract(path: str | Path, role: str, mapping: Mapping | None = None,
                     reads=None) -> list[Finding]:
    """check_fmu, raising ConfigurationError with the whole list when anything is an error;
    returns the warnings and notes otherwise."""
    found = check_fmu(path, role, mapping, reads)
    bad = errors(found)
    if bad:
        raise refusal(path, role, mapping, bad)
    return found


__all__ = ["Finding", "check_fmu", "errors", "loadable_interfaces", "read_md",
           "require_contract", "require_platform",
           "require_role", "resolve"]
