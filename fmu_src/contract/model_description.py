"""modelDescription.xml, FMI 2.0 or 3.0, from a table of variables: the one writer of the
native FMUs (fmu_src/native/build.py) and the supplier-style FMUs (examples/suppliers/build_suppliers.py).

A `Description` holds what the file says: the model's attributes, its interfaces
(ModelExchange, CoSimulation), units, type definitions, default experiment, the variables
(`Var`, in the order of ModelVariables) and the model structure (`Unknown`, naming variables
by name). `write` turns it into the XML of either standard: FMI 2.0 ScalarVariables and
1-based indices, FMI 3.0 typed variables (Float64, Int32, Boolean, String) and value
references.
"""

from __future__ import annotations

from dataclasses import dataclass
from xml.dom import minidom
from xml.etree import ElementTree as ET

# The DefaultExperiment of the project's own FMUs (pythonfmu and native)
DEFAULT_EXPERIMENT = {"startTime": "0.0", "stopTime": "1000.0", "stepSize": "0.1"}
FMI3_TYPE = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}
BASE_UNITS = ("kg", "m", "s", "rad")  # the SI base units the project's units use, in order


@dataclass(frozen=True)
class Var:
    """One model variable. kind: Real | Integer | Boolean | String (FMI 3.0: Float64, Int32,
    ...); attributes left None are not written. derivative: the name of the state whose
    derivative this is."""

    name: str
    vr: int
    kind: str
    causality: str
    variability: str | None = None
    initial: str | None = None
    description: str | None = None
    unit: str | None = None
    declared_type: str | None = None
    start: object = None
    min: object = None
    max: object = None
    nominal: float | None = None
    derivative: str | None = None


def time_variable(vr: int) -> Var:
    """FMI 3.0's independent variable, `time` in seconds."""
    return Var("time", vr, "Real", "independent", "continuous", description="Simulation time",
               unit="s")


@dataclass(frozen=True)
class Unknown:
    """An entry of ModelStructure: a variable by name and what it depends on (None: the
    dependencies attribute is left out, i.e. it may depend on every known)."""

    name: str
    dependencies: tuple | None = None


@dataclass(frozen=True)
class Description:
    fmi_version: str  # "2.0" | "3.0"
    model_name: str
    token: str  # the GUID (FMI 2.0) or instantiation token (FMI 3.0)
    description: str
    generation_tool: str
    interfaces: tuple  # (tag, {attribute: value}, source file names (FMI 2.0 SourceFiles))
    units: dict  # unit name -> base-unit exponents, "factor", "display": (name, factor)
    default_experiment: dict
    variables: tuple  # Var, in the order of ModelVariables
    outputs: tuple = ()  # Unknown
    derivatives: tuple = ()
    initial_unknowns: tuple = ()
    event_indicators: tuple = ()  # FMI 3.0 ModelStructure
    number_of_event_indicators: int = 0  # FMI 2.0 attribute
    naming: str = "flat"
    type_definitions: tuple = ()  # (tag, {attribute: value})
    dependencies_kind: bool = False  # write dependenciesKind="dependent ..." with them


def pretty(root: ET.Element) -> bytes:
    """The element as indented UTF-8 XML with its declaration."""
    text = ET.tostring(root, encoding="unicode")
    return minidom.parseString(text).toprettyxml(indent="  ", encoding="UTF-8")


def unit_definitions(units: dict) -> ET.Element:
    """<UnitDefinitions>: one Unit per name, sorted, with a BaseUnit of its exponents (and
    factor) unless it has none, and its DisplayUnit."""
    out = ET.Element("UnitDefinitions")
    for name in sorted(units):
        unit = ET.SubElement(out, "Unit", name=name)
        spec = dict(units[name])
        display = spec.pop("display", None)
        factor = spec.pop("factor", None)
        if spec:
            attrs = {k: str(spec[k]) for k in BASE_UNITS if k in spec}
            if factor is not None:
                attrs["factor"] = repr(factor)
            ET.SubElement(unit, "BaseUnit", attrs)
        if display is not None:
            ET.SubElement(unit, "DisplayUnit", name=display[0], factor=repr(display[1]))
    return out


def start_text(kind: str, value) -> str:
    return (repr(float(value)) if kind == "Real" else
            str(value).lower() if kind == "Boolean" else str(value))


def _bound(kind: str, value) -> str:
    return repr(float(value)) if kind == "Real" else str(int(value))


def _put(attrs: dict, key: str, value) -> None:
    if value is not None:
        attrs[key] = value


def _var2(mv: ET.Element, v: Var, index: dict) -> None:
    attrs = {"name": v.name, "valueReference": str(v.vr)}
    _put(attrs, "description", v.description)
    attrs["causality"] = v.causality
    _put(attrs, "variability", v.variability)
    _put(attrs, "initial", v.initial)
    sv = ET.SubElement(mv, "ScalarVariable", attrs)
    t = {}
    _put(t, "derivative", None if v.derivative is None else str(index[v.derivative]))
    _put(t, "declaredType", v.declared_type)
    _put(t, "unit", v.unit)
    _put(t, "start", None if v.start is None else start_text(v.kind, v.start))
    _put(t, "min", None if v.min is None else _bound(v.kind, v.min))
    _put(t, "max", None if v.max is None else _bound(v.kind, v.max))
    _put(t, "nominal", None if v.nominal is None else repr(float(v.nominal)))
    ET.SubElement(sv, v.kind, t)


def _var3(mv: ET.Element, v: Var, by_name: dict) -> None:
    attrs = {"name": v.name, "valueReference": str(v.vr)}
    _put(attrs, "description", v.description)
    attrs["causality"] = v.causality
    _put(attrs, "variability", v.variability)
    _put(attrs, "initial", v.initial)
    _put(attrs, "derivative", None if v.derivative is None else str(by_name[v.derivative].vr))
    _put(attrs, "declaredType", v.declared_type)
    _put(attrs, "unit", v.unit)
    _put(attrs, "min", None if v.min is None else _bound(v.kind, v.min))
    _put(attrs, "max", None if v.max is None else _bound(v.kind, v.max))
    if v.start is not None and v.kind != "String":
        attrs["start"] = start_text(v.kind, v.start)
    _put(attrs, "nominal", None if v.nominal is None else repr(float(v.nominal)))
    sv = ET.SubElement(mv, FMI3_TYPE[v.kind], attrs)
    if v.kind == "String" and v.start is not None:
        ET.SubElement(sv, "Start", value=str(v.start))


def _unknown(parent: ET.Element, tag: str, key: str, u: Unknown, ref, kinds: bool) -> None:
    attrs = {key: str(ref(u.name))}
    if u.dependencies is not None:
        attrs["dependencies"] = " ".join(str(ref(n)) for n in u.dependencies)
        if kinds and u.dependencies:
            attrs["dependenciesKind"] = " ".join("dependent" for _ in u.dependencies)
    ET.SubElement(parent, tag, attrs)


def write(d: Description) -> bytes:
    """modelDescription.xml of d."""
    v2 = d.fmi_version == "2.0"
    attrs = {"fmiVersion": d.fmi_version, "modelName": d.model_name,
             ("guid" if v2 else "instantiationToken"): d.token,
             "description": d.description, "generationTool": d.generation_tool,
             "variableNamingConvention": d.naming}
    if v2:
        attrs["numberOfEventIndicators"] = str(d.number_of_event_indicators)
    root = ET.Element("fmiModelDescription", attrs)
    for tag, interface_attrs, sources in d.interfaces:
        element = ET.SubElement(root, tag, interface_attrs)
        if sources:
            files = ET.SubElement(element, "SourceFiles")
            for name in sources:
                ET.SubElement(files, "File", name=name)
    if d.units:
        root.append(unit_definitions(d.units))
    if d.type_definitions:
        types = ET.SubElement(root, "TypeDefinitions")
        for tag, type_attrs in d.type_definitions:
            ET.SubElement(types, tag, type_attrs)
    ET.SubElement(root, "DefaultExperiment", d.default_experiment)
    mv = ET.SubElement(root, "ModelVariables")
    by_name = {v.name: v for v in d.variables}
    index = {v.name: i for i, v in enumerate(d.variables, start=1)}
    for v in d.variables:
        (_var2(mv, v, index) if v2 else _var3(mv, v, by_name))
    ms = ET.SubElement(root, "ModelStructure")
    kinds = d.dependencies_kind
    if v2:
        for tag, unknowns in (("Outputs", d.outputs), ("Derivatives", d.derivatives),
                              ("InitialUnknowns", d.initial_unknowns)):
            if unknowns:
                group = ET.SubElement(ms, tag)
                for u in unknowns:
                    _unknown(group, "Unknown", "index", u, index.__getitem__, kinds)
    else:
        def vr(name):
            return by_name[name].vr

        for tag, unknowns in (("Output", d.outputs), ("ContinuousStateDerivative",
                                                      d.derivatives),
                              ("InitialUnknown", d.initial_unknowns),
                              ("EventIndicator", d.event_indicators)):
            for u in unknowns:
                _unknown(ms, tag, "valueReference", u, vr, kinds)
    return pretty(root)


__all__ = ["DEFAULT_EXPERIMENT", "Description", "Unknown", "Var", "pretty", "time_variable",
           "unit_definitions", "write"]
