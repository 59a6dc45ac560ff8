"""The entry loop as a system description: a plant and a guidance, each through its mapping.

describe(experiment) is the one place where a run's system is made: the SSP it names, or the
loop of its two FMUs (the project's own, built when missing or stale, or swapped ones with
their mappings). entry_loop_system() wires the loop from what the guidance actually has:

* every Real input of the guidance is fed by the plant signal its controller mapping names
  (or the plant output of the same contract name), through both sides' transformations:
  contract x = (y - o_p) / g_p from the plant's output, g_c x + o_c into the guidance;
* the guidance's bank_angle drives the plant's bank_angle the same way;
* the stop is the plant's termination (any type) and/or its mapping's stop_when
  (both given: the flight ends where either first holds, and check warns);
* aliases record the contract name of every mapped output and parameter, so that studies set
  parameters and the summary reads outputs by contract names.

Both FMUs are checked against docs/interface.md first (cosim/system/contract.py); a guidance that needs
a signal the plant does not provide is refused naming both, before anything runs.
"""

from __future__ import annotations

import zipfile
from pathlib import Path

from ..fmu_src.contract import interface

from ..system.contract import errors, refusal, resolve
from ..components.component import kind
from ..system.description import Alias, StopCondition, SystemDescription, Unfed, translate_parameters
from ..errors import ConfigurationError, FmuLoadError
from ..master.comparisons import FLIP
from ..system.mapping import ROLES, Mapping, load_mapping, parse_mapping
from ..master.algorithm import Connection
from ..fmu_src.python_fmus.build import bundle_name
from ..fmu_src.python_fmus.build import SPECS, build_all
from ..system.native_pair import ensure_native_fmus
from ..system.contract import read_md
from ..system.ssp import read_ssp
from ..system.native_pair import plant_mapping_for

DEFAULT_FMU_DIR = Path("build") / "fmu"
PLANT_FMU_NAME = "EntryPlant.fmu"
CONTROLLER_FMU_NAME = "DragGuidance.fmu"
COMPONENTS = ROLES  # the entry loop's two components are the two roles of a mapping

__all__ = ["describe", "ensure_fmus", "entry_loop_system", "fmu_is_current",
           "ground_limit", "mapping_of", "mapping_to_dict"]


def fmu_is_current(path: Path, spec) -> bool:
    """Was the FMU at path built from the current sources? (its bundle name is a hash)"""

    try:
        with zipfile.ZipFile(path) as z:
            module = z.read("resources/slavemodule.txt").decode().strip()
    except (OSError, KeyError, zipfile.BadZipFile):
        return False
    return module == f"{bundle_name(spec)}_slave"


def ensure_fmus(fmu_dir: Path = DEFAULT_FMU_DIR, force: bool = False,
                fmus: str = "python") -> list[Path]:
    """Build the project's FMUs (the pair `fmus`: python, or native C) into fmu_dir unless
    they are there and current; returns [plant, controller]."""

    if fmus == "native":

        return ensure_native_fmus(fmu_dir, force)

    paths = [Path(fmu_dir) / f"{s.name}.fmu" for s in SPECS]
    if force or not all(fmu_is_current(p, s) for p, s in zip(paths, SPECS)):
        build_all(fmu_dir)
    return paths


def mapping_of(value, role: str) -> Mapping | None:
    """A mapping given as a file path, a dict (mapping_to_dict) or a Mapping; None stays."""
    if value is None or isinstance(value, Mapping):
        if isinstance(value, Mapping) and value.role != role:
            raise ConfigurationError(f"mapping {value.source}: is for the {value.role}, given "
                                     f"for the {role}")
        return value
    if isinstance(value, dict):
        d = dict(value)
        source = d.pop("source", "mapping")
        m = parse_mapping(d, source)
        if m.role != role:
            raise ConfigurationError(f"mapping {source}: is for the {m.role}, given for the {role}")
        return m
    return load_mapping(value, role)


def mapping_to_dict(m: Mapping) -> dict:
    """A JSON-able form of a mapping that mapping_of() reads back (travels to workers)."""
    variables = {}
    for k, v in m.variables.items():
        variables[k] = ({"name": v.name, "gain": v.gain, "offset": v.offset} if v.is_explicit
                        else v.name)
    d = {"role": m.role, "variables": variables, "source": m.source}
    if m.stop_when is not None:
        d["stop_when"] = str(m.stop_when)
    return d


def _feeds(path, mapping: Mapping, resolved: Mapping):
    """(contract plant signal, guidance input, resolved Mapped) for every Real input."""

    fed = {m.name: key for key, m in mapping.variables.items()}
    out = []
    for v in read_md(path).modelVariables:
        if v.causality == "input" and kind(v.type) == "Real":  # (Float64 in FMI 3.0)
            key = fed.get(v.name) or v.name
            if key in resolved.variables:
                out.append((key, v.name, resolved.variables[key]))
    return out


def entry_loop_system(plant_fmu: Path, controller_fmu: Path,
                      plant_mapping: Mapping | None = None,
                      controller_mapping: Mapping | None = None,
                      parameters=None, name: str = "EntryLoop") -> SystemDescription:
    """The closed loop of docs/interface.md between these two FMUs (ConfigurationError with
    every problem of both, and of the pair, when they cannot make one)."""
    pm = mapping_of(plant_mapping, "plant") or Mapping("plant", {}, "identity")
    cm = mapping_of(controller_mapping, "controller") or Mapping("controller", {}, "identity")
    cres, cfind = resolve(controller_fmu, "controller", cm)
    feeds = _feeds(controller_fmu, cm, cres)
    pres, pfind = resolve(plant_fmu, "plant", pm, reads=())
    problems = []
    if errors(cfind):
        problems.append(str(refusal(controller_fmu, "controller", cm, errors(cfind))))
    if errors(pfind):
        problems.append(str(refusal(plant_fmu, "plant", pm, errors(pfind))))
    missing = [(key, inp) for key, inp, _ in feeds if key not in pres.variables]
    unfed = {}
    given = dict((parameters or {}).get("controller", {}))
    for key, inp in list(missing):
        # DragGuidance reads some inputs only in one mode (interface.READ_WHEN: drag_rate
        # with drag_rate_source = 'measured', downrange with range_update, longitude,
        # latitude and heading with lateral): without the signal it flies with the mode off
        param, value = interface.READ_WHEN.get(key, (None, None))
        if param not in cres.variables:
            continue
        missing.remove((key, inp))
        feeds = [f for f in feeds if f[0] != key]
        said = ("true" if value else "false") if isinstance(value, bool) else repr(value)
        other = "the observer" if param == "drag_rate_source" else f"{param} = false"
        fmu_param = cres.variables[param].name
        u = unfed[("controller", inp)] = Unfed(
            fmu_param, value,
            f"{param} = {said} needs the plant's {key}, which plant FMU {Path(plant_fmu).name} "
            f"does not provide (no output {pm.fmu_name(key)!r}); fly it with {other}")
        if given.get(param, given.get(fmu_param)) == value:
            problems.append(u.reason)
    for key, inp in missing:
        problems.append(f"controller FMU {Path(controller_fmu).name}: its input {inp!r} needs the "
                        f"plant's {key}, which plant FMU {Path(plant_fmu).name} does not provide "
                        f"(no output {pm.fmu_name(key)!r}; map it with {key} = \"...\" in the "
                        "plant mapping)")
    if problems:
        raise ConfigurationError("\n".join(problems))
    conns = []
    for key, inp, mi in feeds:
        po = pres.variables[key]
        conns.append(Connection("plant", po.name, "controller", inp, mi.gain / po.gain,
                                mi.offset - mi.gain * po.offset / po.gain))
    co, pi = cres.variables["bank_angle"], pres.variables["bank_angle"]
    conns.append(Connection("controller", co.name, "plant", pi.name, pi.gain / co.gain,
                            pi.offset - pi.gain * co.offset / co.gain))
    aliases = []
    for role, res in (("plant", pres), ("controller", cres)):
        table = {v.name: v for v in (interface.PLANT_VARIABLES if role == "plant"
                                     else interface.GUIDANCE_VARIABLES)}
        for contract, m in res.variables.items():
            var = table.get(contract)
            if var is None or var.causality == "input":
                continue
            if m.name != contract or not m.is_identity:
                aliases.append(Alias(role, contract, m.name, 1.0 / m.gain, -m.offset / m.gain))
    stop_signal = stop_condition = None
    warnings = []
    # Both a stop signal and a stop_when: both stop the flight, whichever holds first
    # (check warns: Finding on stop_when)
    if "termination" in pres.variables:
        stop_signal = ("plant", pres.variables["termination"].name)
    if pm.stop_when is not None:
        stop_condition, warning = _stop_condition(plant_fmu, pm.stop_when, pres, parameters)
        warnings += [warning] if warning else []
    system = SystemDescription(
        name=name, components=[("plant", Path(plant_fmu)), ("controller", Path(controller_fmu))],
        connections=conns, aliases=aliases, stop_signal=stop_signal,
        stop_condition=stop_condition, stop_time=1000.0, unfed=unfed, warnings=warnings,
        notes=[f"plant: {f}" for f in pfind if f.severity != "error"]
        + [f"controller: {f}" for f in cfind if f.severity != "error"])
    system.parameters = {k: v for k, v in translate_parameters(
        system, {k: dict(v) for k, v in (parameters or {}).items() if v},
        _variables(system), optional={"controller": {"drag_rate_source"}}).items() if v}
    return system


def _stop_condition(plant_fmu, sw, pres: Mapping, parameters):
    """(StopCondition in the FMU's variables and units, a warning or None) for the plant
    mapping's stop_when. With a parameter threshold, the condition follows that parameter
    in every run (scale: its FMU value to the variable's FMU units); a fixed number that
    contradicts a trigger_velocity set for the plant gets a warning."""

    m = pres.variables[sw.variable]
    op = sw.op if m.gain > 0 else FLIP[sw.op]
    given = dict((parameters or {}).get("plant", {}))
    label = f"plant.{sw}"
    if sw.parameter is None:
        warning = None
        t = pres.variables.get("trigger_velocity")
        value = given.get("trigger_velocity")
        if value is None and t is not None and t.name in given:
            value = (float(given[t.name]) - t.offset) / t.gain
        if (sw.variable == "velocity" and isinstance(value, (int, float))
                and not isinstance(value, bool) and float(value) != sw.threshold):
            warning = (f"plant: stop_when = \"{sw}\" holds a fixed {sw.threshold:g} m/s but "
                       f"plant.trigger_velocity is set to {float(value):g}: the master ends the "
                       f"flight at {sw.threshold:g}; write stop_when = \"velocity {sw.op} "
                       "trigger_velocity\" in the mapping to follow the parameter")
        return StopCondition("plant", m.name, op, m.gain * sw.threshold + m.offset,
                             label=label), warning
    p = pres.variables[sw.parameter]
    a, b = m.gain / p.gain, m.offset - m.gain * p.offset / p.gain
    if sw.parameter in given:  # contract units
        fmu_value = p.gain * float(given[sw.parameter]) + p.offset
    elif p.name in given:
        fmu_value = float(given[p.name])
    else:
        var = next(v for v in read_md(plant_fmu).modelVariables if v.name == p.name)
        fmu_value = float(var.start)
    return StopCondition("plant", m.name, op, a * fmu_value + b, label=label,
                         parameter=p.name, scale=(a, b)), None


def ground_limit(system: SystemDescription, variables) -> tuple | None:
    """The master's ground stop for the system's plant, Settings.limit: the contract's
    altitude <= 0 in the FMU's own output and units (its altitude, else radius <=
    planet_radius, the threshold following the plant's planet_radius parameter when it has
    one), ended_by GROUND. None when the plant reports the ground itself (its stop signal
    is an Integer termination: the contract's code 2 is ground impact) or gives neither.
    variables: the plant FMU's {name: model variable}."""
    if "plant" not in dict(system.components):
        return None
    sig = system.stop_signal
    if sig is not None and sig[0] == "plant" and sig[1] in variables \
            and kind(variables[sig[1]].type) == "Integer":
        return None

    def output(name):
        a = system.alias("plant", name)
        fmu, factor, offset = (a.variable, a.factor, a.offset) if a else (name, 1.0, 0.0)
        v = variables.get(fmu)
        ok = v is not None and v.causality == "output" and kind(v.type) == "Real" and factor
        return (fmu, factor, offset) if ok else None

    def below(fmu, factor, level):  # y at or past level, the side factor's sign says
        return ("plant", fmu, "<=" if factor > 0 else ">=", level)

    alt = output("altitude")
    if alt is not None:
        fmu, factor, offset = alt
        return below(fmu, factor, -offset / factor + 0.0)  # (+0.0: never -0)
    rad = output("radius")
    if rad is None:
        return None
    fmu, factor, offset = rad
    a = system.alias("plant", "planet_radius")
    p_name, p_factor, p_offset = (a.variable, a.factor, a.offset) if a else (
        "planet_radius", 1.0, 0.0)
    p = variables.get(p_name)
    if p is not None and p.causality == "parameter" and kind(p.type) == "Real":
        # r0 = p_factor * value + p_offset; y <= (r0 - offset) / factor
        return below(fmu, factor, (p_name, p_factor / factor, (p_offset - offset) / factor))
    r0 = next(v.start for v in interface.PLANT_VARIABLES if v.name == "planet_radius")
    return below(fmu, factor, (r0 - offset) / factor)


def _variables(system: SystemDescription) -> dict[str, set]:

    return {name: {v.name for v in read_md(path).modelVariables}
            for name, path in system.components}


def describe(exp) -> SystemDescription:
    """The system of an EntryExperiment: its SSP, or the loop of its two FMUs (the
    project's own built first when missing or stale), with its parameters bound and the
    plant's interface the experiment chose (plant_interface; auto keeps an SSP's)."""
    system = _describe(exp)
    chosen = getattr(exp, "plant_interface", "auto")
    if chosen != "auto":
        system.interfaces["plant"] = chosen
    return system


def _describe(exp) -> SystemDescription:
    if exp.ssp is not None:

        if not Path(exp.ssp).exists():
            raise FmuLoadError(f"--ssp {exp.ssp}: no such file")
        system = read_ssp(exp.ssp)
        names = {n for n, _ in system.components}
        if not set(COMPONENTS) <= names:
            system.cleanup()
            raise ConfigurationError(f"{exp.ssp}: its components are {sorted(names)}; an "
                                     "entry experiment needs 'plant' and 'controller'")
        return system
    fmus = getattr(exp, "fmus", "python")
    if exp.own_fmu("plant") or exp.own_fmu("controller"):
        ensure_fmus(exp.fmu_dir, fmus=fmus)
    for comp in COMPONENTS:
        if not exp.own_fmu(comp) and not exp.fmu_path(comp).is_file():
            raise FmuLoadError(f"--{comp} {exp.fmu_path(comp)}: no such file")
    plant_mapping = getattr(exp, "plant_mapping", None)
    if plant_mapping is None and fmus == "native":  # EntryPlantC: through its own mapping

        plant_mapping = plant_mapping_for(exp.fmu_path("plant"))
    return entry_loop_system(exp.fmu_path("plant"), exp.fmu_path("controller"),
                             plant_mapping, getattr(exp, "controller_mapping", None),
                             exp.parameters())
