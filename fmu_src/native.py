"""The native C FMUs: EntryPlantC (the plant) and DragGuidanceC (the guidance), FMI 2.0 and
FMI 3.0 co-simulation (and, for the plant, Model Exchange in the same FMU), compiled with
the system C compiler against the FMI headers fmpy ships.

Laid out like modelica/Reference-FMUs (fmu_src/csrc/):

  glue.h, instance.c        what the glue and a model share (instance, logging)
  fmi2_glue.c, fmi3_glue.c  the FMI 2.0 / 3.0 functions (the standard's state machine on
                            every call), shared by every model
  entry_plant/model.[ch]    the plant's physics (Eqs. 1a-1f, RK4, located events)
  drag_guidance/model.[ch]  the law, the observer (expm3.c: exp of the 3x3 augmented
                            matrix for the exact discretization), the reference profile

For each model and FMI version the build generates model_vars.h (value references, names,
kinds, start values, the GUID) and modelDescription.xml from one variable table, compiles
this machine's binary (linux64 / x86_64-linux) with the system C compiler and, with
platforms="all" (`entry-cosim build`), every other platform of PLATFORMS with zig's C
compiler (the `ziglang` package: one compiler for Windows, macOS and Linux arm64, no SDK),
and packs the sources (and for FMI 3.0 a sources/buildDescription.xml; for FMI 2.0 the
<SourceFiles> list) so a tool elsewhere can compile them.

EntryPlantC stands in for a third-party plant: its bank input is in degrees and named
`bank_cmd_deg`, and several outputs carry other names (CPLANT_RENAMED), so it connects to
the guidance only through a mapping (cosim/mapping.py). DragGuidanceC has the contract's
own names (interface.GUIDANCE_VARIABLES): it replaces DragGuidance.fmu as it is.
"""

from __future__ import annotations

import hashlib
import math
import shutil
import subprocess
import sys
import tempfile
import zipfile
from dataclasses import dataclass, replace
from pathlib import Path
from xml.dom import minidom
from xml.etree import ElementTree as ET

from . import interface
from .interface import UNITS

HERE = Path(__file__).resolve().parent
CSRC = HERE / "csrc"
REFERENCE_CSV = HERE.parent / "controller" / "data" / "reference_trajectory.csv"
DEFAULT_EXPERIMENT = {"startTime": "0.0", "stopTime": "1000.0", "stepSize": "0.1"}
FMI_VERSIONS = ("2.0", "3.0")

# contract name -> the C plant's name (every other plant variable keeps its contract name)
CPLANT_RENAMED = {
    "bank_angle": "bank_cmd_deg",
    "state_time": "t_state",
    "radius": "r",
    "velocity": "speed",
    "flight_path_angle": "gamma",
    "heading": "chi",
    "drag_accel": "drag_acc",
    "lift_accel": "lift_acc",
    "drag_rate": "drag_acc_rate",
    "termination": "flight_end",
}
DEG_PER_RAD = 180.0 / math.pi
# the contract's optional variables the C plant has: an integrating accelerometer
CPLANT_OPTIONAL = ("accel_average_period",)


def _native_plant_table() -> tuple[interface.Variable, ...]:
    out = []
    for v in interface.PLANT_VARIABLES:
        if v.optional and v.name not in CPLANT_OPTIONAL:  # like many third-party plants,
            continue  # it has no noise model
        name = CPLANT_RENAMED.get(v.name, v.name)
        if v.name == "bank_angle":
            out.append(replace(v, name=name, unit="deg", start=0.0, description=(
                "Commanded bank angle sigma in degrees, held over the step")))
            continue
        out.append(replace(v, name=name))
    # value references: parameters, then the input, then Real outputs, then the Integer
    params = [v for v in out if v.causality == "parameter"]
    inputs = [v for v in out if v.causality == "input"]
    reals = [v for v in out if v.causality == "output" and v.kind == "Real"]
    ints = [v for v in out if v.causality == "output" and v.kind == "Integer"]
    return tuple(params + inputs + reals + ints)


NATIVE_VARIABLES = _native_plant_table()
# Units of the C FMUs: the project's SI set plus degrees (and rad/s, of state derivatives).
NATIVE_UNITS = {**UNITS, "deg": {"rad": 1, "factor": math.pi / 180.0},
                "rad/s": {"rad": 1, "s": -1}}
_PER_SECOND = {"m": "m/s", "m/s": "m/s2", "rad": "rad/s"}
# Outputs that may be infinite (never NaN): the law's cosine before saturation is -inf or
# +inf when the law has no control authority (no drag and lift measured, e.g. a quantized
# accelerometer before the atmosphere), the command itself then saturated and finite.
MAY_BE_INFINITE = ("bank_cos_unsaturated",)


@dataclass(frozen=True)
class NativeSpec:
    identifier: str  # model identifier, FMU file stem
    folder: str  # model folder under csrc/
    table: tuple  # its variables; value reference = position
    description: str
    feedthrough: bool  # do the outputs depend directly on the inputs?
    extra_sources: tuple = ()  # more .c/.h files of the model folder
    resources: tuple = ()  # (file, name in resources/)
    # Model Exchange (beside co-simulation): the continuous states, as (the output that is
    # the state, its nominal value), in the order of the state vector; the event indicators
    # as (name, description). Each state's derivative is a local variable der(<name>).
    states: tuple = ()
    indicators: tuple = ()

    @property
    def fmu_name(self) -> str:
        return f"{self.identifier}.fmu"

    @property
    def model_exchange(self) -> bool:
        return bool(self.states)

    @property
    def variables(self) -> tuple:
        """The table, then the locals of Model Exchange: the state derivatives, the event
        indicators (value reference = position)."""
        units = {v.name: v.unit for v in self.table}
        ders = tuple(interface.Variable(
            f"der({name})", "local", "Real", _PER_SECOND[units[name]],
            f"Time derivative of the continuous state {name}") for name, _ in self.states)
        zs = tuple(interface.Variable(name, "local", "Real", "", text)
                   for name, text in self.indicators)
        return self.table + ders + zs

    def derivative_of(self, vr: int) -> int | None:
        """The value reference of the state whose derivative has value reference vr."""
        n = len(self.table)
        if n <= vr < n + len(self.states):
            return self.vr(self.states[vr - n][0])
        return None

    def vr(self, name: str) -> int:
        return next(i for i, v in enumerate(self.variables) if v.name == name)


PLANT = NativeSpec(
    "EntryPlantC", "entry_plant", NATIVE_VARIABLES,
    "Point-mass Mars entry vehicle (native C): exponential atmosphere, multiplicative "
    "dispersions, RK4 with located events; bank input in degrees. Co-simulation and Model "
    "Exchange", False,
    states=(("r", 3.4e6), ("longitude", 1.0), ("latitude", 1.0), ("speed", 1.0e3),
            ("gamma", 1.0), ("chi", 1.0)),
    indicators=(
        ("trigger_indicator",
         "speed - trigger_velocity [m/s]: the velocity trigger when it falls through 0"),
        ("impact_indicator", "r - planet_radius [m]: ground impact when it falls through 0"),
        ("skip_out_indicator",
         "planet_radius + skip_out_altitude - r [m]: skip-out when it falls through 0")))
GUIDANCE = NativeSpec(
    "DragGuidanceC", "drag_guidance", interface.GUIDANCE_VARIABLES,
    "ISS drag-tracking entry guidance (bank-angle magnitude) with a high-gain observer of the "
    "drag rate (native C)", True, ("expm3.c", "expm3.h"),
    ((REFERENCE_CSV, "reference_trajectory.csv"),))
LINEAR = NativeSpec(
    "LinearTransformation", "linear_transformation", (
        interface.Variable("u", "input", "Real", "", "Input u", 0.0),
        interface.Variable("factor", "parameter", "Real", "", "y = factor * u + offset", 1.0),
        interface.Variable("offset", "parameter", "Real", "", "y = factor * u + offset", 0.0),
        interface.Variable("y", "output", "Real", "", "Output y = factor * u + offset")),
    "A connection's linear transformation y = factor * u + offset as a component (native C)",
    True)
SPECS = (PLANT, GUIDANCE)

_KIND = {"Real": "K_REAL", "Integer": "K_INTEGER", "Boolean": "K_BOOLEAN", "String": "K_STRING"}
_CAUSALITY = {"parameter": "C_PARAMETER", "input": "C_INPUT", "output": "C_OUTPUT",
              "local": "C_LOCAL"}
_FMI3_TYPE = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}


def source_files(spec: NativeSpec, fmi_version: str) -> list[Path]:
    """The C sources of one model and FMI version (without the generated model_vars.h)."""
    glue = "fmi2_glue.c" if fmi_version == "2.0" else "fmi3_glue.c"
    model = CSRC / spec.folder
    return ([CSRC / "glue.h", CSRC / "instance.c", CSRC / glue, model / "model.h",
             model / "model.c"] + [model / f for f in spec.extra_sources])


def guid(spec: NativeSpec = PLANT) -> str:
    """A hash of the C sources, the resources and the variable table: a rebuilt FMU with
    other code has another GUID (instantiationToken in FMI 3.0), so `native_is_current`
    can tell."""
    h = hashlib.sha256()
    for f in sorted({*source_files(spec, "2.0"), *source_files(spec, "3.0")}):
        h.update(f.name.encode())
        h.update(f.read_bytes())
    for f, name in spec.resources:
        h.update(name.encode())
        h.update(Path(f).read_bytes())
    h.update(repr(spec.variables).encode())
    h.update(repr(spec.states).encode())
    d = h.hexdigest()
    return "{" + f"{d[:8]}-{d[8:12]}-{d[12:16]}-{d[16:20]}-{d[20:32]}" + "}"


def _c_string(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def c_header(spec: NativeSpec = PLANT) -> str:
    """model_vars.h: value references, the variable table, start values, the GUID, and the
    continuous states and event indicators of Model Exchange."""
    table = spec.variables
    n = len(table)
    n_par = sum(v.causality == "parameter" for v in table)
    lines = ["/* Generated by fmu_src/native.py from the model's variable table: do not edit. */",
             "#ifndef MODEL_VARS_H", "#define MODEL_VARS_H", "",
             "#ifdef __GNUC__", "#define MAYBE_UNUSED __attribute__((unused))", "#else",
             "#define MAYBE_UNUSED", "#endif", "",
             f'#define MODEL_IDENTIFIER "{spec.identifier}"',
             f'#define MODEL_GUID "{guid(spec)}"',
             f"#define N_VARS {n}", f"#define N_PARAMETERS {n_par}",
             f"#define VR_TIME {n} /* FMI 3.0: the independent variable */", ""]
    for vr, v in enumerate(table):
        if v.causality != "local":
            lines.append(f"#define VR_{v.name.upper()} {vr}")
    lines += [f"#define N_STATES {len(spec.states)}",
              f"#define N_EVENT_INDICATORS {len(spec.indicators)}"]
    if spec.states:
        n_tab = len(spec.table)
        lines += [
            "static const unsigned STATE_VRS[N_STATES] MAYBE_UNUSED = {"
            + ", ".join(str(spec.vr(name)) for name, _ in spec.states) + "};",
            "static const unsigned DERIVATIVE_VRS[N_STATES] MAYBE_UNUSED = {"
            + ", ".join(str(n_tab + i) for i in range(len(spec.states))) + "};",
            "static const double STATE_NOMINALS[N_STATES] MAYBE_UNUSED = {"
            + ", ".join(repr(float(x)) for _, x in spec.states) + "};",
            "static const unsigned INDICATOR_VRS[N_EVENT_INDICATORS] MAYBE_UNUSED = {"
            + ", ".join(str(n_tab + len(spec.states) + i) for i in range(len(spec.indicators)))
            + "};"]

    def arr(ctype, name, items):
        lines.append(f"static const {ctype} {name}[N_VARS] MAYBE_UNUSED = {{"
                     + ", ".join(items) + "};")

    arr("char *const", "VAR_NAMES", [_c_string(v.name) for v in table])
    arr("unsigned char", "VAR_KIND", [_KIND[v.kind] for v in table])
    arr("unsigned char", "VAR_CAUSALITY", [_CAUSALITY[v.causality] for v in table])
    arr("double", "REAL_STARTS", [repr(float(v.start)) if v.kind == "Real" and v.start is not None
                                  else "0.0" for v in table])
    arr("int", "INTEGER_STARTS", [str(int(v.start)) if v.kind == "Integer" and v.start is not None
                                  else "0" for v in table])
    arr("int", "BOOLEAN_STARTS", [("1" if v.start else "0") if v.kind == "Boolean" else "0"
                                  for v in table])
    arr("unsigned char", "VAR_INF_OK", ["1" if v.name in MAY_BE_INFINITE else "0"
                                        for v in table])
    arr("char *const", "STRING_STARTS", [_c_string(v.start) if v.kind == "String" else "0"
                                         for v in table])
    lines += ["", "#endif", ""]
    return "\n".join(lines)


def _pretty(root) -> bytes:
    text = ET.tostring(root, encoding="unicode")
    return minidom.parseString(text).toprettyxml(indent="  ", encoding="UTF-8")


def _unit_definitions(root, table) -> None:
    used = sorted({v.unit for v in table if v.kind == "Real" and v.unit})
    if not used:
        return
    units = ET.SubElement(root, "UnitDefinitions")
    for u in used:
        unit = ET.SubElement(units, "Unit", name=u)
        exps = dict(NATIVE_UNITS[u])
        if exps:
            factor = exps.pop("factor", None)
            attrs = {k: str(exps[k]) for k in ("kg", "m", "s", "rad") if k in exps}
            if factor is not None:
                attrs["factor"] = repr(factor)
            ET.SubElement(unit, "BaseUnit", attrs)


def _source_names(spec: NativeSpec, fmi_version: str) -> list[str]:
    return [f.name for f in source_files(spec, fmi_version)] + ["model_vars.h"]


def _start_text(v) -> str:
    return (repr(float(v.start)) if v.kind == "Real" else
            str(v.start).lower() if v.kind == "Boolean" else str(v.start))


def _state_vrs(spec: NativeSpec) -> list[int]:
    return [spec.vr(name) for name, _ in spec.states]


def model_description(spec: NativeSpec = PLANT, fmi_version: str = "2.0") -> bytes:
    if fmi_version == "3.0":
        return _model_description3(spec)
    table = spec.variables
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "2.0", "modelName": spec.identifier, "guid": guid(spec),
        "description": spec.description,
        "generationTool": "entry-cosim native build (C, FMI 2.0 headers)",
        "variableNamingConvention": "flat",
        "numberOfEventIndicators": str(len(spec.indicators))})
    if spec.model_exchange:
        me = ET.SubElement(root, "ModelExchange", {
            "modelIdentifier": spec.identifier, "needsExecutionTool": "false",
            "completedIntegratorStepNotNeeded": "true",
            "canBeInstantiatedOnlyOncePerProcess": "false",
            "canNotUseMemoryManagementFunctions": "true",
            "canGetAndSetFMUstate": "true", "canSerializeFMUstate": "false",
            "providesDirectionalDerivative": "false"})
        _source_files2(me, spec)
    cs = ET.SubElement(root, "CoSimulation", {
        "modelIdentifier": spec.identifier, "needsExecutionTool": "false",
        "canHandleVariableCommunicationStepSize": "true",
        "canInterpolateInputs": "false", "maxOutputDerivativeOrder": "0",
        "canRunAsynchronuously": "false",
        "canBeInstantiatedOnlyOncePerProcess": "false",
        "canNotUseMemoryManagementFunctions": "true",
        "canGetAndSetFMUstate": "true", "canSerializeFMUstate": "false",
        "providesDirectionalDerivative": "false"})
    _source_files2(cs, spec)
    _unit_definitions(root, table)
    ET.SubElement(root, "DefaultExperiment", DEFAULT_EXPERIMENT)
    mv = ET.SubElement(root, "ModelVariables")
    outputs, inputs, derivatives = [], [], []
    index = {}  # value reference -> 1-based index in ModelVariables
    for vr, v in enumerate(table):
        attrs = {"name": v.name, "valueReference": str(vr), "description": v.description,
                 "causality": v.causality}
        if v.causality == "parameter":
            attrs.update(variability="fixed", initial="exact")
        elif v.causality == "input":
            attrs["variability"] = "continuous" if v.kind == "Real" else "discrete"
        else:
            attrs.update(variability="continuous" if v.kind == "Real" else "discrete",
                         initial="calculated")
        sv = ET.SubElement(mv, "ScalarVariable", attrs)
        index[vr] = len(mv)
        if v.causality == "output":
            outputs.append(len(mv))
        elif v.causality == "input":
            inputs.append(len(mv))
        t = {}
        state = spec.derivative_of(vr)
        if state is not None:
            t["derivative"] = str(index[state])
            derivatives.append(len(mv))
        if v.kind == "Real" and v.unit:
            t["unit"] = v.unit
        if v.start is not None:
            t["start"] = _start_text(v)
        if v.min is not None:
            t["min"] = repr(float(v.min)) if v.kind == "Real" else str(int(v.min))
        if v.max is not None:
            t["max"] = repr(float(v.max)) if v.kind == "Real" else str(int(v.max))
        ET.SubElement(sv, v.kind, t)
    ms = ET.SubElement(root, "ModelStructure")
    outs = ET.SubElement(ms, "Outputs")
    states = [index[vr] for vr in _state_vrs(spec)]
    deps = (inputs if spec.feedthrough else []) + states
    for i in outputs:
        _unknown2(outs, i, deps)
    if derivatives:
        ders = ET.SubElement(ms, "Derivatives")
        for i in derivatives:
            _unknown2(ders, i, inputs + states)
    init = ET.SubElement(ms, "InitialUnknowns")
    for i in sorted(outputs + derivatives):
        ET.SubElement(init, "Unknown", index=str(i))
    return _pretty(root)


def _source_files2(parent, spec: NativeSpec) -> None:
    files = ET.SubElement(parent, "SourceFiles")
    for name in _source_names(spec, "2.0"):
        if name.endswith(".c"):
            ET.SubElement(files, "File", name=name)


def _unknown2(parent, i: int, deps: list[int]) -> None:
    attrs = {"index": str(i), "dependencies": " ".join(map(str, deps))}
    if deps:
        attrs["dependenciesKind"] = " ".join("dependent" for _ in deps)
    ET.SubElement(parent, "Unknown", attrs)


def _model_description3(spec: NativeSpec) -> bytes:
    table = spec.variables
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "3.0", "modelName": spec.identifier, "instantiationToken": guid(spec),
        "description": spec.description,
        "generationTool": "entry-cosim native build (C, FMI 3.0 headers)",
        "variableNamingConvention": "flat"})
    if spec.model_exchange:
        ET.SubElement(root, "ModelExchange", {
            "modelIdentifier": spec.identifier, "needsExecutionTool": "false",
            "canBeInstantiatedOnlyOncePerProcess": "false",
            "canGetAndSetFMUState": "true", "canSerializeFMUState": "false",
            "providesDirectionalDerivatives": "false", "providesAdjointDerivatives": "false",
            "needsCompletedIntegratorStep": "false"})
    ET.SubElement(root, "CoSimulation", {
        "modelIdentifier": spec.identifier, "needsExecutionTool": "false",
        "canBeInstantiatedOnlyOncePerProcess": "false",
        "canGetAndSetFMUState": "true", "canSerializeFMUState": "false",
        "providesDirectionalDerivatives": "false", "providesAdjointDerivatives": "false",
        "canHandleVariableCommunicationStepSize": "true",
        "canReturnEarlyAfterIntermediateUpdate": "false",
        "hasEventMode": "false", "providesIntermediateUpdate": "false"})
    _unit_definitions(root, table)
    ET.SubElement(root, "DefaultExperiment", DEFAULT_EXPERIMENT)
    mv = ET.SubElement(root, "ModelVariables")
    ET.SubElement(mv, "Float64", {"name": "time", "valueReference": str(len(table)),
                                  "causality": "independent", "variability": "continuous",
                                  "description": "Simulation time", "unit": "s"})
    outputs, inputs, derivatives, indicators = [], [], [], []
    for vr, v in enumerate(table):
        attrs = {"name": v.name, "valueReference": str(vr), "description": v.description,
                 "causality": v.causality}
        if v.causality == "parameter":
            attrs.update(variability="fixed")
        elif v.causality == "input":
            attrs["variability"] = "continuous" if v.kind == "Real" else "discrete"
            inputs.append(vr)
        else:
            attrs["variability"] = "continuous" if v.kind == "Real" else "discrete"
            if v.causality == "output":
                outputs.append(vr)
        state = spec.derivative_of(vr)
        if state is not None:
            attrs["derivative"] = str(state)
            derivatives.append(vr)
        elif v.causality == "local":
            indicators.append(vr)
        if v.kind == "Real" and v.unit:
            attrs["unit"] = v.unit
        if v.min is not None:
            attrs["min"] = repr(float(v.min)) if v.kind == "Real" else str(int(v.min))
        if v.max is not None:
            attrs["max"] = repr(float(v.max)) if v.kind == "Real" else str(int(v.max))
        if v.start is not None and v.kind != "String":
            attrs["start"] = _start_text(v)
        sv = ET.SubElement(mv, _FMI3_TYPE[v.kind], attrs)
        if v.kind == "String" and v.start is not None:
            ET.SubElement(sv, "Start", value=str(v.start))
    ms = ET.SubElement(root, "ModelStructure")
    states = _state_vrs(spec)
    deps = (inputs if spec.feedthrough else []) + states
    for vr in outputs:
        _unknown3(ms, "Output", vr, deps)
    for vr in derivatives:
        _unknown3(ms, "ContinuousStateDerivative", vr, inputs + states)
    for vr in sorted(outputs + derivatives):
        ET.SubElement(ms, "InitialUnknown", valueReference=str(vr))
    for vr in indicators:
        _unknown3(ms, "EventIndicator", vr, states)
    return _pretty(root)


def _unknown3(parent, tag: str, vr: int, deps: list[int]) -> None:
    attrs = {"valueReference": str(vr), "dependencies": " ".join(map(str, deps))}
    if deps:
        attrs["dependenciesKind"] = " ".join("dependent" for _ in deps)
    ET.SubElement(parent, tag, attrs)


def build_description(spec: NativeSpec) -> bytes:
    """sources/buildDescription.xml of the FMI 3.0 source FMU (FMI 3.0 section 2.4.8, as
    modelica/Reference-FMUs ship it): every .c file, the definitions the build uses, the
    folder of model_vars.h, libm."""
    root = ET.Element("fmiBuildDescription", fmiVersion="3.0")
    cfg = ET.SubElement(root, "BuildConfiguration", modelIdentifier=spec.identifier,
                        description="Compile every source file below with the FMI 3.0 "
                                    "headers on the include path; link with libm")
    files = ET.SubElement(cfg, "SourceFileSet", language="C99")
    for name in _source_names(spec, "3.0"):
        if name.endswith(".c"):
            ET.SubElement(files, "SourceFile", name=name)
    ET.SubElement(files, "PreprocessorDefinition", name="_POSIX_C_SOURCE", value="200809L")
    ET.SubElement(files, "IncludeDirectory", name=".")
    ET.SubElement(cfg, "Library", name="m")
    return _pretty(root)


def fmi_headers() -> Path:
    import fmpy  # noqa: PLC0415

    return Path(fmpy.__file__).parent / "c-code"


def compiler() -> str:
    for cc in ("cc", "gcc", "clang"):
        if shutil.which(cc):
            return cc
    raise RuntimeError("no C compiler (cc, gcc or clang) on PATH: the native FMUs need one "
                       "(e.g. apt-get install gcc)")


COMPILE_FLAGS = ("-O2", "-std=c99", "-D_POSIX_C_SOURCE=200809L", "-ffp-contract=off", "-Wall",
                 "-Werror", "-shared", "-fPIC", "-fvisibility=hidden")

# Every platform the native FMUs carry a binary for: the folder under binaries/ (FMI 2.0 and
# FMI 3.0 names) -> the target of zig's C compiler. The local platform's binary is compiled
# by the system compiler (compiler()); the others by `python -m ziglang cc -target T`.
# The macOS targets name their oldest macOS (11.0: the first on Apple silicon; 10.15 for
# Intel), else zig would mark the libraries for the newest one.
PLATFORMS = {
    "2.0": {"linux64": "x86_64-linux-gnu", "win64": "x86_64-windows-gnu",
            "darwin64": "x86_64-macos.10.15"},
    "3.0": {"x86_64-linux": "x86_64-linux-gnu", "aarch64-linux": "aarch64-linux-gnu",
            "x86_64-windows": "x86_64-windows-gnu", "x86_64-darwin": "x86_64-macos.10.15",
            "aarch64-darwin": "aarch64-macos.11.0"},
}
CROSS_FLAGS = ("-g0", "-s")  # no debug information or local symbols in the libraries


def shared_library_suffix(platform: str) -> str:
    """.dll, .dylib or .so for a binaries/ folder name (FMI 2.0 or 3.0)."""
    if platform.startswith("win") or platform.endswith("windows"):
        return ".dll"
    return ".dylib" if "darwin" in platform else ".so"


def local_platform(fmi_version: str) -> str:
    """This machine's binaries/ folder for the FMI version (fmpy's names for it)."""
    import fmpy  # noqa: PLC0415

    return fmpy.platform if fmi_version == "2.0" else fmpy.platform_tuple


def cross_compiler() -> list[str] | None:
    """The command of zig's C compiler from the ziglang package, None if not installed."""
    import importlib.util  # noqa: PLC0415

    if importlib.util.find_spec("ziglang") is None:
        return None
    return [sys.executable, "-m", "ziglang", "cc"]


NO_CROSS_COMPILER = ("no cross compiler (pip install 'entry-cosim[platforms]' for ziglang): "
                     "the native FMUs carry this platform's binary only")


def _run_compiler(cmd: list[str], out: Path) -> None:
    proc = subprocess.run(cmd, check=False, capture_output=True, text=True, cwd=out.parent)
    if proc.returncode != 0:
        raise RuntimeError(f"compiling {out.name} failed:\n{' '.join(cmd)}\n"
                           f"{proc.stdout}{proc.stderr}")


def compile_sources(sources_dir: Path, sources: list[str], out: Path, extra_flags=(),
                    target: str | None = None) -> None:
    """Compile the named .c files of sources_dir into the shared library out: with the system
    compiler, or with zig's for another platform (target, e.g. x86_64-windows-gnu)."""
    if target is None:
        head = [compiler()]
    else:
        zig = cross_compiler()
        if zig is None:
            raise RuntimeError(f"{out.name} for {target}: {NO_CROSS_COMPILER}")
        head = [*zig, "-target", target, *CROSS_FLAGS]
        if "macos" in target:  # the library's own name, not the path it was built at
            head.append(f"-Wl,-install_name,@rpath/{out.name}")
    cmd = [*head, *COMPILE_FLAGS, *extra_flags, f"-I{fmi_headers()}", f"-I{sources_dir}",
           *[str(sources_dir / s) for s in sources if s.endswith(".c")], "-o", str(out), "-lm"]
    _run_compiler(cmd, out)


def build_native(spec: NativeSpec, out_dir: str | Path, fmi_version: str = "2.0",
                 platforms: str = "local") -> Path:
    """Compile one native model for one FMI version and package out_dir/<identifier>.fmu.

    platforms: "local" (this machine's binary, by the system compiler) or "all" (also every
    other platform of PLATFORMS, by zig's compiler; only the local one when ziglang is not
    installed: `cross_compiler()` tells)."""
    if fmi_version not in FMI_VERSIONS:
        raise ValueError(f"FMI version {fmi_version!r}: must be one of {', '.join(FMI_VERSIONS)}")
    if platforms not in ("local", "all"):
        raise ValueError(f"platforms {platforms!r}: must be 'local' or 'all'")
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / spec.fmu_name
    with tempfile.TemporaryDirectory(prefix=f"stage_{spec.identifier}_") as tmp:
        src = Path(tmp) / "sources"
        src.mkdir()
        for f in source_files(spec, fmi_version):
            shutil.copy2(f, src / f.name)
        (src / "model_vars.h").write_text(c_header(spec))
        names = _source_names(spec, fmi_version)
        local = local_platform(fmi_version)
        binaries = {}
        wanted = [local]
        if platforms == "all" and cross_compiler() is not None:
            wanted += [p for p in PLATFORMS[fmi_version] if p != local]
        for plat in wanted:
            lib = Path(tmp) / "bin" / plat / (spec.identifier + shared_library_suffix(plat))
            lib.parent.mkdir(parents=True)
            compile_sources(src, names, lib,
                            target=None if plat == local else PLATFORMS[fmi_version][plat])
            binaries[plat] = lib
        tmp_fmu = target.with_name(target.name + ".tmp")
        with zipfile.ZipFile(tmp_fmu, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("modelDescription.xml", model_description(spec, fmi_version))
            for plat, lib in binaries.items():
                z.write(lib, f"binaries/{plat}/{lib.name}")
            for name in names:
                z.write(src / name, f"sources/{name}")
            if fmi_version == "3.0":
                z.writestr("sources/buildDescription.xml", build_description(spec))
            for f, name in spec.resources:
                z.write(f, f"resources/{name}")
        tmp_fmu.replace(target)
    return target


def build_native_plant(out_dir: str | Path) -> Path:
    """Compile the C plant and package it as out_dir/EntryPlantC.fmu (FMI 2.0, linux64)."""
    return build_native(PLANT, out_dir)


def build_native_guidance(out_dir: str | Path) -> Path:
    """Compile the C guidance and package it as out_dir/DragGuidanceC.fmu (FMI 2.0)."""
    return build_native(GUIDANCE, out_dir)


def binary_platforms(path: str | Path) -> list[str]:
    """The binaries/ folders of the FMU at path, sorted."""
    with zipfile.ZipFile(path) as z:
        return sorted({n.split("/")[1] for n in z.namelist()
                       if n.startswith("binaries/") and n.count("/") == 2 and not n.endswith("/")})


def native_is_current(path: str | Path, spec: NativeSpec | None = None,
                      fmi_version: str | None = None) -> bool:
    try:
        with zipfile.ZipFile(path) as z:
            root = ET.fromstring(z.read("modelDescription.xml"))
    except (OSError, KeyError, zipfile.BadZipFile, ET.ParseError):
        return False
    if spec is None:
        spec = next((s for s in SPECS if s.identifier == root.get("modelName")), None)
        if spec is None:
            return False
    if fmi_version is not None and root.get("fmiVersion") != fmi_version:
        return False
    return (root.get("guid") or root.get("instantiationToken")) == guid(spec)


def ensure_native(spec: NativeSpec, out_dir: str | Path, fmi_version: str = "2.0",
                  force: bool = False, platforms: str = "local") -> Path:
    path = Path(out_dir) / spec.fmu_name
    if force or not native_is_current(path, spec, fmi_version):
        build_native(spec, out_dir, fmi_version, platforms)
    return path


def ensure_native_plant(out_dir: str | Path, force: bool = False) -> Path:
    return ensure_native(PLANT, out_dir, "2.0", force)


def ensure_all_native(out_dir: str | Path, force: bool = False,
                      platforms: str = "local") -> list[Path]:
    """Both native FMUs, FMI 2.0 in out_dir and FMI 3.0 in out_dir/fmi3 (platforms: see
    build_native)."""
    out = []
    for spec in SPECS:
        out.append(ensure_native(spec, out_dir, "2.0", force, platforms))
    for spec in SPECS:
        out.append(ensure_native(spec, Path(out_dir) / "fmi3", "3.0", force, platforms))
    return out


__all__ = ["CPLANT_RENAMED", "GUIDANCE", "NATIVE_VARIABLES", "PLANT", "SPECS", "build_native",
           "build_native_guidance", "build_native_plant", "ensure_all_native", "ensure_native",
           "ensure_native_plant"]
