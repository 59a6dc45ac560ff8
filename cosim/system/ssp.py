"""SSP 1.0 system files: write the closed loop as an .ssp archive and read one back (a run of
it: description.open_system or run_system).

What is supported (everything else in an SSD is refused with an error that names it):

* one ssd:System whose ssd:Elements are ssd:Component of type application/x-fmu-sharedlibrary
  (FMI 2.0 or 3.0; implementation CoSimulation, ModelExchange or any), their source inside
  the archive or beside the .ssd;
* ssd:Connection between component connectors, optionally with ssc:LinearTransformation
  (factor, offset): the input is set to factor * output + offset;
* ssd:ParameterBinding on a component, inline (ssd:ParameterValues) or from an .ssv file
  (source=...), with an optional prefix; Real, Integer (any size: read without loss),
  Boolean, String and Binary (hex) values, Enumeration by its value (written as
  one ssv:ParameterSet per component, all named PARAMETER_SET, so that libcosim's default
  and Ecos's named set both apply every component's values);
* ssd:DefaultExperiment (startTime, stopTime);
* our own annotation (type ANNOTATION_TYPE) in the system's ssd:Annotations, which names the
  stop signal or stop condition and aliases: contract names for the variables (outputs and
  parameters) a third-party FMU calls otherwise (contract = factor * variable + offset), so
  an entry summary can be made and parameters set by contract name. Other tools ignore it.

Every file written validates against the SSP 1.0 schemas (fmpy/ssp/schema/, tested);
read_ssp keeps a foreign file's schema errors, with line numbers, as the description's
warnings (cosim/system/ssp_schema.py; lxml is needed for it, and said when missing).
Geometry and foreign annotations are ignored, as SSP allows.

Not supported, and refused by name: sub-systems (ssd:System inside ssd:Elements), system-level
connectors and parameter bindings, signal dictionaries, ssd:ParameterMapping, the Boolean,
Integer and Enumeration mapping transformations, connections to system connectors, and
components that are not FMUs.

fmpy.ssp.read_ssd could parse the file, but its simulate_ssp ignores parameter bindings and
transformations; this module reads the XML itself so that each unsupported element is named.
"""

from __future__ import annotations

import math
import tempfile
import zipfile
from pathlib import Path
from xml.dom import minidom
from xml.etree import ElementTree as ET

from ..components import scratch
from ..components.component import kind
from .description import Alias, StopCondition, SystemDescription, Unfed
from ..errors import ConfigurationError
from ..master.algorithm import Connection
from .ssp_schema import schema_problems
from ..components.model_description import read as read_model_description

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
SSM = "http://ssp-standard.org/SSP1/SystemStructureParameterMapping"
SSB = "http://ssp-standard.org/SSP1/SystemStructureSignalDictionary"
EC = "urn:entry-cosim:ssp-annotation:1"
ANNOTATION_TYPE = "org.entry-cosim.system"
FMU_TYPE = "application/x-fmu-sharedlibrary"
SSD_NAME = "SystemStructure.ssd"
# Every component's parameter values go in a set of this one name: libcosim applies each
# component's first set by default and Ecos one named set chosen at init (`init(parameter_set=
# "default")`), so one name across the components is what both apply in full.
PARAMETER_SET = "default"
for _p, _u in (("ssd", SSD), ("ssc", SSC), ("ssv", SSV), ("ec", EC)):
    ET.register_namespace(_p, _u)


def _q(ns: str, tag: str) -> str:
    return f"{{{ns}}}{tag}"


_PREFIX = {SSD: "ssd", SSC: "ssc", SSV: "ssv", SSM: "ssm", SSB: "ssb", EC: "ec"}


def _label(el: ET.Element) -> str:
    """'ssd:Connection' for an element, whatever prefix the file used."""
    tag = el.tag
    if tag.startswith("{"):
        ns, local = tag[1:].split("}", 1)
        return f"{_PREFIX.get(ns, ns)}:{local}"
    return tag


# -- writing ---------------------------------------------------------------------------


def _value_element(parent: ET.Element, ns: str, value) -> None:
    if isinstance(value, bool):
        ET.SubElement(parent, _q(ns, "Boolean"), value="true" if value else "false")
    elif isinstance(value, int):
        ET.SubElement(parent, _q(ns, "Integer"), value=str(value))
    elif isinstance(value, float):
        ET.SubElement(parent, _q(ns, "Real"), value=repr(value))
    elif isinstance(value, (bytes, bytearray)):
        ET.SubElement(parent, _q(ns, "Binary"), value=bytes(value).hex())
    else:
        ET.SubElement(parent, _q(ns, "String"), value=str(value))


def _parameter_set(name: str, values: dict) -> ET.Element:
    ps = ET.Element(_q(SSV, "ParameterSet"), version="1.0", name=name)
    params = ET.SubElement(ps, _q(SSV, "Parameters"))
    for key, value in values.items():
        p = ET.SubElement(params, _q(SSV, "Parameter"), name=key)
        _value_element(p, SSV, value)
    return ps


def _pretty(root: ET.Element) -> bytes:
    return minidom.parseString(ET.tostring(root, encoding="unicode")).toprettyxml(
        indent="  ", encoding="UTF-8")


def write_ssp(system: SystemDescription, out: str | Path, parameters_in_ssv: bool = False) -> Path:
    """Write system as an SSP archive at out: SystemStructure.ssd plus resources/<fmu> and,
    with parameters_in_ssv, one resources/<component>.ssv per component with parameters."""

    out = Path(out)
    root = ET.Element(_q(SSD, "SystemStructureDescription"), version="1.0", name=system.name)
    sys_el = ET.SubElement(root, _q(SSD, "System"), name=system.name)
    elements = ET.SubElement(sys_el, _q(SSD, "Elements"))
    files: dict[str, bytes | Path] = {}
    for name, fmu in system.components:
        arc = f"resources/{name}_{Path(fmu).name}"
        files[arc] = Path(fmu)
        md = read_model_description(fmu)
        # a Model Exchange plant (only ME, or ME chosen): the importing master integrates it
        impl = ("CoSimulation" if md.coSimulation is not None
                and system.interfaces.get(name) != "model-exchange" else "ModelExchange")
        comp = ET.SubElement(elements, _q(SSD, "Component"), name=name, type=FMU_TYPE,
                             source=arc, implementation=impl)
        conns = ET.SubElement(comp, _q(SSD, "Connectors"))
        for v in md.modelVariables:
            if v.causality in ("input", "output", "parameter") and kind(v.type) in (
                    "Real", "Integer", "Boolean", "String", "Enumeration", "Binary"):
                c = ET.SubElement(conns, _q(SSD, "Connector"), name=v.name, kind=v.causality)
                t = ET.SubElement(c, _q(SSC, kind(v.type)))
                if v.type == "Enumeration" and getattr(v, "declaredType", None) is not None:
                    t.set("name", v.declaredType.name)
        values = system.parameters.get(name) or {}
        if values:
            bindings = ET.SubElement(comp, _q(SSD, "ParameterBindings"))
            if parameters_in_ssv:
                ssv = f"resources/{name}.ssv"
                ET.SubElement(bindings, _q(SSD, "ParameterBinding"), source=ssv)
                files[ssv] = _pretty(_parameter_set(PARAMETER_SET, values))
            else:
                binding = ET.SubElement(bindings, _q(SSD, "ParameterBinding"))
                pv = ET.SubElement(binding, _q(SSD, "ParameterValues"))
                pv.append(_parameter_set(PARAMETER_SET, values))
    connections = (ET.SubElement(sys_el, _q(SSD, "Connections")) if system.connections
                   else None)  # (the schema wants at least one in it)
    for c in system.connections:
        attrs = dict(startElement=c.source, startConnector=c.output, endElement=c.destination,
                     endConnector=c.input)
        if not c.is_identity:
            # The transformation says it all: no implicit unit conversion on top of it.
            attrs["suppressUnitConversion"] = "true"
        el = ET.SubElement(connections, _q(SSD, "Connection"), attrs)
        if not c.is_identity:
            ET.SubElement(el, _q(SSC, "LinearTransformation"), factor=repr(float(c.gain)),
                          offset=repr(float(c.offset)))
    if system.stop_signal or system.aliases or system.stop_condition or system.unfed:
        anns = ET.SubElement(sys_el, _q(SSD, "Annotations"))  # of type ssc:TAnnotations
        # ssc:Annotation holds one element (xs:any, maxOccurs 1): ours wraps the rest
        ann = ET.SubElement(ET.SubElement(anns, _q(SSC, "Annotation"), type=ANNOTATION_TYPE),
                            _q(EC, "System"))
        if system.stop_signal:
            ET.SubElement(ann, _q(EC, "StopSignal"), component=system.stop_signal[0],
                          variable=system.stop_signal[1])
        sc = system.stop_condition
        if sc is not None:
            attrs = dict(component=sc.component, variable=sc.variable, op=sc.op,
                         threshold=repr(float(sc.threshold)), label=sc.label)
            if sc.parameter is not None:  # threshold = factor * parameter + offset, each run
                attrs.update(parameter=sc.parameter, factor=repr(float(sc.scale[0])),
                             offset=repr(float(sc.scale[1])))
            ET.SubElement(ann, _q(EC, "StopCondition"), attrs)
        for (comp, inp), u in system.unfed.items():
            value = ("true" if u.value else "false") if isinstance(u.value, bool) else str(u.value)
            ET.SubElement(ann, _q(EC, "Unfed"), component=comp, variable=inp,
                          parameter=u.parameter, value=value, reason=u.reason)
        for a in system.aliases:
            ET.SubElement(ann, _q(EC, "Alias"), component=a.component, name=a.name,
                          variable=a.variable, factor=repr(float(a.factor)),
                          offset=repr(float(a.offset)))
    exp = {"startTime": repr(float(system.start_time))}
    if system.stop_time is not None:
        exp["stopTime"] = repr(float(system.stop_time))
    ET.SubElement(root, _q(SSD, "DefaultExperiment"), exp)
    if out.is_dir():
        raise ConfigurationError(f"{out}: is a folder; give the SSP file to write")
    tmp = out.with_name(out.name + ".tmp")
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr(SSD_NAME, _pretty(root))
            for arc, data in files.items():
                if isinstance(data, Path):
                    z.write(data, arc)
                else:
                    z.writestr(arc, data)
        tmp.replace(out)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise ConfigurationError(f"{out}: cannot be written ({exc.strerror})") from None
    return out


def fmi3_components(system: SystemDescription) -> list[str]:
    """The components whose FMU is FMI 3.0: libcosim (libcosimpy 0.0.6) cannot load an SSP
    that holds one ("Unable to create execution from path"); Ecos and our master can."""
    out = []
    for name, fmu in system.components:
        try:
            with zipfile.ZipFile(fmu) as z:
                root = ET.fromstring(z.read("modelDescription.xml"))
        except (OSError, KeyError, zipfile.BadZipFile, ET.ParseError):
            continue
        if root.get("fmiVersion", "").startswith("3."):
            out.append(name)
    return out


LIBCOSIM_FMI3 = ("libcosim cannot load FMI 3.0 FMUs (it stops with 'Unable to create execution "
                 "from path'); this master and Ecos fly it")


# -- reading ---------------------------------------------------------------------------

_IGNORED = {_q(SSD, t) for t in ("SystemGeometry", "ElementGeometry", "ConnectionGeometry",
                                 "GraphicalElements", "Units", "Enumerations")}


def _unsupported(where: str, el: ET.Element, why: str = "") -> ConfigurationError:
    return ConfigurationError(f"{where}: {_label(el)} is not supported by this master"
                              + (f" ({why})" if why else ""))


def _number(where: str, el: ET.Element, attr: str, default: float | None = None) -> float:
    raw = el.get(attr)
    if raw is None:
        if default is None:
            raise ConfigurationError(f"{where}: {_label(el)} has no {attr} attribute")
        return default
    try:
        x = float(raw)
    except ValueError:
        raise ConfigurationError(f"{where}: {_label(el)} {attr}={raw!r} is not a number") from None
    if not math.isfinite(x):
        raise ConfigurationError(f"{where}: {_label(el)} {attr}={raw!r} is not finite")
    return x


def _read_value(where: str, el: ET.Element):
    kinds = [c for c in el if c.tag.startswith(f"{{{SSV}}}")]
    if len(kinds) != 1:
        raise ConfigurationError(f"{where}: expected one value element, found {len(kinds)}")
    v = kinds[0]
    kind = v.tag.split("}", 1)[1]
    raw = v.get("value")
    if raw is None:
        raise ConfigurationError(f"{where}: ssv:{kind} has no value attribute")
    if kind == "Real":
        return _number(where, v, "value")
    if kind == "Integer":
        try:
            return int(raw)
        except ValueError:
            raise ConfigurationError(f"{where}: ssv:Integer value={raw!r} is not an integer") \
                from None
    if kind == "Boolean":
        if raw not in ("true", "false", "1", "0"):
            raise ConfigurationError(f"{where}: ssv:Boolean value={raw!r} is not true/false")
        return raw in ("true", "1")
    if kind == "String":
        return raw
    if kind == "Binary":
        try:
            return bytes.fromhex(raw)
        except ValueError:
            raise ConfigurationError(f"{where}: ssv:Binary value={raw!r} is not hexadecimal "
                                     "bytes") from None
    if kind == "Enumeration":  # an item's name (or value): the variable's items turn it into one
        return raw
    raise _unsupported(where, v)


def _read_parameter_set(where: str, ps: ET.Element, prefix: str) -> dict:
    if ps.tag != _q(SSV, "ParameterSet"):
        raise ConfigurationError(f"{where}: expected ssv:ParameterSet, found {_label(ps)}")
    out = {}
    params = ps.find(_q(SSV, "Parameters"))
    for p in (params if params is not None else []):
        name = p.get("name")
        if p.tag != _q(SSV, "Parameter") or not name:
            raise ConfigurationError(f"{where}: {_label(p)} is not an ssv:Parameter with a name")
        out[prefix + name] = _read_value(f"{where}, parameter {name!r}", p)
    return out


def _read_bindings(where: str, bindings: ET.Element, base: Path) -> dict:
    values = {}
    for b in bindings:
        if b.tag != _q(SSD, "ParameterBinding"):
            raise _unsupported(where, b)
        prefix = b.get("prefix", "")
        for child in b:
            if child.tag == _q(SSD, "ParameterMapping"):
                raise _unsupported(where, child, "give the values under their connector names")
        src = b.get("source")
        if src:
            if b.get("sourceBase", "SSD") != "SSD":
                raise _unsupported(where, b, f"sourceBase={b.get('sourceBase')!r}")
            path = base / src
            if not path.is_file():
                raise ConfigurationError(f"{where}: parameter file {src!r} not found in the SSP")
            try:
                ps = ET.parse(path).getroot()
            except ET.ParseError as exc:
                raise ConfigurationError(f"{where}: {src}: not valid XML: {exc}") from None
            values.update(_read_parameter_set(f"{where}, {src}", ps, prefix))
        else:
            pv = b.find(_q(SSD, "ParameterValues"))
            if pv is None or len(pv) != 1:
                raise ConfigurationError(f"{where}: ssd:ParameterBinding has neither a source nor "
                                         "one inline ssd:ParameterValues/ssv:ParameterSet")
            values.update(_read_parameter_set(where, pv[0], prefix))
    return values


def _read_annotation(system: SystemDescription, ann: ET.Element) -> None:
    children = []
    for el in ann:  # inside our ec:System wrapper (older files: directly)
        children += list(el) if el.tag == _q(EC, "System") else [el]
    for el in children:
        where = f"annotation {ANNOTATION_TYPE}"
        if el.tag == _q(EC, "StopSignal"):
            system.stop_signal = (el.get("component", ""), el.get("variable", ""))
        elif el.tag == _q(EC, "StopCondition"):
            op = el.get("op", "")
            if op not in ("<=", "<", ">=", ">"):
                raise ConfigurationError(f"{where}: ec:StopCondition op={op!r} is not one of "
                                         "<=, <, >=, >")
            parameter = el.get("parameter") or None  # the threshold follows it in each run
            system.stop_condition = StopCondition(
                el.get("component", ""), el.get("variable", ""), op,
                _number(where, el, "threshold"), el.get("label", ""), parameter,
                (_number(where, el, "factor", 1.0), _number(where, el, "offset", 0.0)))
        elif el.tag == _q(EC, "Unfed"):
            # (an SSP written before the attribute parameter: only drag_rate could be unfed)
            value = el.get("value", "measured")
            system.unfed[(el.get("component", ""), el.get("variable", ""))] = Unfed(
                el.get("parameter", "drag_rate_source"),
                {"true": True, "false": False}.get(value, value), el.get("reason", ""))
        elif el.tag == _q(EC, "Alias"):
            system.aliases.append(Alias(el.get("component", ""), el.get("name", ""),
                                        el.get("variable", ""), _number(where, el, "factor", 1.0),
                                        _number(where, el, "offset", 0.0)))


def read_ssp(path: str | Path) -> SystemDescription:
    """Read an .ssp archive, an unpacked SSP folder or a bare .ssd file. FMUs of an archive
    are unpacked into a temporary folder that lives as long as the description (cleanup())."""
    path = Path(path)
    tmp = None
    if path.is_dir():
        ssd_path = path / SSD_NAME
    elif path.suffix.lower() == ".ssd":
        ssd_path = path
    elif path.is_file():
        if not zipfile.is_zipfile(path):
            raise ConfigurationError(f"{path}: not an SSP archive (not a zip file)")
        # under the scratch folder: gone at exit, or at the next start if this process dies
        tmp = tempfile.TemporaryDirectory(prefix="ssp_", dir=scratch.process_folder())
        with zipfile.ZipFile(path) as z:
            z.extractall(tmp.name)
        ssd_path = Path(tmp.name) / SSD_NAME
    else:
        raise ConfigurationError(f"{path}: no such SSP file or folder")
    try:
        system = _read_ssd(ssd_path, path, tmp)
        system.warnings += schema_problems(ssd_path)
        for ssv in sorted(ssd_path.parent.rglob("*.ssv")):
            system.warnings += schema_problems(ssv)
        return system
    except Exception:
        if tmp is not None:
            tmp.cleanup()
        raise


def _read_ssd(ssd_path: Path, source: Path, tmp) -> SystemDescription:
    if not ssd_path.is_file():
        raise ConfigurationError(f"{source}: has no {SSD_NAME}")
    try:
        root = ET.parse(ssd_path).getroot()
    except ET.ParseError as exc:
        raise ConfigurationError(f"{source}: {SSD_NAME} is not valid XML: {exc}") from None
    if root.tag != _q(SSD, "SystemStructureDescription"):
        raise ConfigurationError(f"{source}: root element {_label(root)} is not an SSP 1.0 "
                                 "ssd:SystemStructureDescription")
    if root.get("version") != "1.0":
        raise ConfigurationError(f"{source}: SSD version {root.get('version')!r}; this master "
                                 "reads SSP 1.0")
    base = ssd_path.parent
    sys_el = None
    system = SystemDescription(name=root.get("name", "system"), components=[], connections=[],
                               source=source, _tmp=tmp)
    for el in root:
        if el.tag == _q(SSD, "System"):
            sys_el = el
        elif el.tag == _q(SSD, "DefaultExperiment"):
            system.start_time = _number("ssd:DefaultExperiment", el, "startTime", 0.0)
            if el.get("startTime") is not None:
                system.experiment["startTime"] = system.start_time
            if el.get("stopTime") is not None:
                system.stop_time = _number("ssd:DefaultExperiment", el, "stopTime")
                system.experiment["stopTime"] = system.stop_time
        elif el.tag in _IGNORED or el.tag in (_q(SSC, "Annotations"), _q(SSD, "Annotations")):
            continue
        else:
            raise _unsupported("ssd:SystemStructureDescription", el)
    if sys_el is None:
        raise ConfigurationError(f"{source}: {SSD_NAME} has no ssd:System")
    sname = f"system {sys_el.get('name', '')!r}"
    for el in sys_el:
        tag = el.tag
        if tag == _q(SSD, "Elements"):
            for comp in el:
                _read_component(system, comp, base, sname)
        elif tag == _q(SSD, "Connections"):
            for conn in el:
                system.connections.append(_read_connection(conn, sname))
        elif tag == _q(SSD, "Connectors") and len(el) == 0:
            continue
        elif tag == _q(SSD, "Connectors"):
            raise _unsupported(sname, el, "system-level connectors: connect components directly")
        elif tag == _q(SSD, "ParameterBindings"):
            raise _unsupported(sname, el, "system-level parameter bindings: bind parameters on "
                                          "the components")
        elif tag in (_q(SSD, "Annotations"), _q(SSC, "Annotations")):
            for ann in el:
                if ann.get("type") == ANNOTATION_TYPE:
                    _read_annotation(system, ann)
        elif tag in _IGNORED:
            continue
        else:
            raise _unsupported(sname, el)
    if not system.components:
        raise ConfigurationError(f"{source}: {sname} has no components")
    names = [n for n, _ in system.components]
    for a in system.aliases:
        if a.component not in names:
            raise ConfigurationError(f"annotation alias {a.component}.{a.name}: no component "
                                     f"{a.component!r}")
    return system


def _read_component(system: SystemDescription, comp: ET.Element, base: Path, where: str) -> None:
    if comp.tag == _q(SSD, "System"):
        raise _unsupported(where, comp, f"sub-system {comp.get('name')!r}: flatten it")
    if comp.tag != _q(SSD, "Component"):
        raise _unsupported(where, comp)
    name = comp.get("name")
    if not name:
        raise ConfigurationError(f"{where}: an ssd:Component has no name")
    cwhere = f"component {name!r}"
    kind = comp.get("type", FMU_TYPE)
    if kind != FMU_TYPE:
        raise _unsupported(cwhere, comp, f"type {kind!r}; only FMUs ({FMU_TYPE})")
    impl = comp.get("implementation", "any")
    if impl not in ("any", "CoSimulation", "ModelExchange"):
        raise _unsupported(cwhere, comp, f"implementation={impl!r}; co-simulation or model "
                           "exchange only")
    src = comp.get("source", "")
    if "://" in src or src.startswith("file:"):
        raise _unsupported(cwhere, comp, f"source {src!r}: give a path relative to the SSD")
    fmu = base / src
    if not src or not fmu.is_file():
        raise ConfigurationError(f"{cwhere}: FMU {src!r} not found in the SSP")
    if name in (n for n, _ in system.components):
        raise ConfigurationError(f"{cwhere}: two components have this name")
    system.components.append((name, fmu))
    if impl == "ModelExchange":  # an FMU with both interfaces is then integrated
        system.interfaces[name] = "model-exchange"
    for child in comp:
        if child.tag == _q(SSD, "ParameterBindings"):
            system.parameters.setdefault(name, {}).update(_read_bindings(cwhere, child, base))
        elif child.tag in (_q(SSD, "Connectors"), _q(SSC, "Annotations"),
                           _q(SSD, "Annotations")) or child.tag in _IGNORED:
            continue
        else:
            raise _unsupported(cwhere, child)


def _read_connection(conn: ET.Element, where: str) -> Connection:
    if conn.tag != _q(SSD, "Connection"):
        raise _unsupported(where, conn)
    a = conn.attrib
    label = (f"connection {a.get('startElement', '')}.{a.get('startConnector', '')} -> "
             f"{a.get('endElement', '')}.{a.get('endConnector', '')}")
    if not a.get("startConnector") or not a.get("endConnector"):
        raise ConfigurationError(f"{label}: needs startConnector and endConnector")
    if not a.get("startElement") or not a.get("endElement"):
        raise _unsupported(label, conn, "a connection to a system connector")
    gain, offset = 1.0, 0.0
    for child in conn:
        if child.tag == _q(SSC, "LinearTransformation"):
            gain = _number(label, child, "factor", 1.0)
            offset = _number(label, child, "offset", 0.0)
        elif child.tag in (_q(SSD, "ConnectionGeometry"), _q(SSC, "Annotations"),
                           _q(SSD, "Annotations")):
            continue
        else:
            raise _unsupported(label, child)
    return Connection(a["startElement"], a["startConnector"], a["endElement"], a["endConnector"],
                      gain, offset)


__all__ = ["ANNOTATION_TYPE", "LIBCOSIM_FMI3", "PARAMETER_SET", "Alias", "StopCondition",
           "SystemDescription", "fmi3_components", "read_ssp", "write_ssp"]
