"""The native C FMUs: EntryPlantC (the plant) and DragGuidanceC (the guidance), FMI 2.0 and
FMI 3.0 co-simulation (and, for the plant, Model Exchange in the same FMU), compiled with
the system C compiler against the FMI headers fmpy ships.

Laid out like modelica/Reference-FMUs (fmu_src/csrc/):

  glue.h, instance.c        what the glue and a model share (instance, logging)
  fmi2_glue.c, fmi3_glue.c  the FMI 2.0 / 3.0 functions (each call checked against the
                            modes the standard's state machine allows it in), shared by
                            every model
  entry_plant/model.[ch]    the plant's physics (Eqs. 1a-1f, RK4, located events)
  drag_guidance/model.[ch]  the law, the observer (expm3.c: exp of the 3x3 augmented
                            matrix for the exact discretization), the reference profile

For each model and FMI version the build generates model_vars.h (value references, names,
kinds, start values, the GUID) and modelDescription.xml (written by model_description.py)
from one variable table, compiles this machine's binary (linux64 / x86_64-linux) with the
system C compiler and, with platforms="all" (`entry-cosim build`), every other platform of
binaries.PLATFORMS with zig's C compiler (binaries.py), and packs the sources (and for FMI 3.0 a sources/buildDescription.xml; for FMI 2.0 the
<SourceFiles> list) so a tool elsewhere can compile them.

EntryPlantC stands in for a third-party plant: its bank input is in degrees and named
`bank_cmd_deg`, and several outputs carry other names (CPLANT_RENAMED), so it connects to
the guidance only through a mapping (native_mapping in cosim/native_pair.py). DragGuidanceC has the contract's
own names (interface.GUIDANCE_VARIABLES): it replaces DragGuidance.fmu as it is.
"""

from __future__ import annotations

import hashlib
import math
import shutil
import tempfile
import zipfile
from dataclasses import dataclass, replace
from pathlib import Path
from xml.etree import ElementTree as ET

from . import interface
from . import model_description as md
from . import binaries
from .binaries import PLATFORMS, compile_sources, local_platform, shared_library_suffix
from .interface import UNITS

HERE = Path(__file__).resolve().parent
CSRC = HERE / "csrc"
REFERENCE_CSV = HERE.parent / "controller" / "data" / "reference_trajectory.csv"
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


def _source_names(spec: NativeSpec, fmi_version: str) -> list[str]:
    return [f.name for f in source_files(spec, fmi_version)] + ["model_vars.h"]


def _var(spec: NativeSpec, vr: int, v: interface.Variable, fmi_version: str) -> md.Var:
    """A table variable as the native FMUs declare it: parameters fixed (FMI 2.0: initial
    exact), Real inputs and outputs continuous, others discrete (FMI 2.0: outputs and locals
    initial calculated)."""
    v2 = fmi_version == "2.0"
    variability = ("fixed" if v.causality == "parameter" else
                   "continuous" if v.kind == "Real" else "discrete")
    initial = (("exact" if v.causality == "parameter" else
                None if v.causality == "input" else "calculated") if v2 else None)
    state = spec.derivative_of(vr)
    return md.Var(v.name, vr, v.kind, v.causality, variability, initial, v.description,
                  v.unit if v.kind == "Real" and v.unit else None, None, v.start, v.min, v.max,
                  derivative=None if state is None else spec.variables[state].name)


def description(spec: NativeSpec = PLANT, fmi_version: str = "2.0") -> md.Description:
    """What the modelDescription of a native FMU says, FMI 2.0 or 3.0, from its table."""
    v2 = fmi_version == "2.0"
    table = spec.variables
    variables = tuple(_var(spec, vr, v, fmi_version) for vr, v in enumerate(table))
    names = lambda causality: tuple(v.name for v in table if v.causality == causality)  # noqa
    outputs, inputs = names("output"), names("input")
    derivatives = tuple(v.name for v in variables if v.derivative is not None)
    states = tuple(name for name, _ in spec.states)
    deps = (inputs if spec.feedthrough else ()) + states
    sources = tuple(n for n in _source_names(spec, "2.0") if n.endswith(".c")) if v2 else ()
    common = {"modelIdentifier": spec.identifier, "needsExecutionTool": "false"}
    if v2:
        me = {**common, "completedIntegratorStepNotNeeded": "true",
              "canBeInstantiatedOnlyOncePerProcess": "false",
              "canNotUseMemoryManagementFunctions": "true",
              "canGetAndSetFMUstate": "true", "canSerializeFMUstate": "false",
              "providesDirectionalDerivative": "false"}
        cs = {**common, "canHandleVariableCommunicationStepSize": "true",
              "canInterpolateInputs": "false", "maxOutputDerivativeOrder": "0",
              "canRunAsynchronuously": "false", "canBeInstantiatedOnlyOncePerProcess": "false",
              "canNotUseMemoryManagementFunctions": "true",
              "canGetAndSetFMUstate": "true", "canSerializeFMUstate": "false",
              "providesDirectionalDerivative": "false"}
    else:
        both = {**common, "canBeInstantiatedOnlyOncePerProcess": "false",
                "canGetAndSetFMUState": "true", "canSerializeFMUState": "false",
                "providesDirectionalDerivatives": "false",
                "providesAdjointDerivatives": "false"}
        me = {**both, "needsCompletedIntegratorStep": "false"}
        cs = {**both, "canHandleVariableCommunicationStepSize": "true",
              "canReturnEarlyAfterIntermediateUpdate": "false",
              "hasEventMode": "false", "providesIntermediateUpdate": "false"}
        variables = (md.Var("time", len(table), "Real", "independent", "continuous",
                            description="Simulation time", unit="s"),) + variables
    interfaces = ((("ModelExchange", me, sources),) if spec.model_exchange else ()) + (
        ("CoSimulation", cs, sources),)
    units = {v.unit: NATIVE_UNITS[v.unit] for v in table if v.kind == "Real" and v.unit}
    indicators = tuple(name for name, _ in spec.indicators)
    initial = [v.name for v in variables if v.name in outputs or v.derivative is not None]
    return md.Description(
        fmi_version, spec.identifier, guid(spec), spec.description,
        f"entry-cosim native build (C, FMI {fmi_version} headers)", interfaces, units,
        md.DEFAULT_EXPERIMENT, variables,
        outputs=tuple(md.Unknown(n, deps) for n in outputs),
        derivatives=tuple(md.Unknown(n, inputs + states) for n in derivatives),
        initial_unknowns=tuple(md.Unknown(n) for n in initial),
        event_indicators=() if v2 else tuple(md.Unknown(n, states) for n in indicators),
        number_of_event_indicators=len(indicators), dependencies_kind=True)


def model_description(spec: NativeSpec = PLANT, fmi_version: str = "2.0") -> bytes:
    return md.write(description(spec, fmi_version))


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
    return md.pretty(root)


def build_native(spec: NativeSpec, out_dir: str | Path, fmi_version: str = "2.0",
                 platforms: str = "local") -> Path:
    """Compile one native model for one FMI version and package out_dir/<identifier>.fmu.

    platforms: "local" (this machine's binary, by the system compiler) or "all" (also every
    other platform of PLATFORMS, by zig's compiler; only the local one when ziglang is not
    installed: `binaries.cross_compiler()` tells)."""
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
        libs = {}
        wanted = [local]
        if platforms == "all" and binaries.cross_compiler() is not None:
            wanted += [p for p in PLATFORMS[fmi_version] if p != local]
        for plat in wanted:
            lib = Path(tmp) / "bin" / plat / (spec.identifier + shared_library_suffix(plat))
            lib.parent.mkdir(parents=True)
            compile_sources(src, names, lib,
                            target=None if plat == local else PLATFORMS[fmi_version][plat])
            libs[plat] = lib
        tmp_fmu = target.with_name(target.name + ".tmp")
        with zipfile.ZipFile(tmp_fmu, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("modelDescription.xml", model_description(spec, fmi_version))
            for plat, lib in libs.items():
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
