"""FMUs that look like other tools' exports, to swap in for ours (tests, README walk).

* SupplierPlant.fmu (native C, fmu_src/foreign/supplier_plant.c): bank input sigma_deg [deg];
  outputs h [km], r, V, gamma [deg], lon, lat, psi [deg], drag, lift, Ddot, s_down [km] and a
  Boolean `done` (true once V has fallen to V_stop, the state frozen at the crossing);
  parameters k_rho, k_cd, k_cl, k_m, V_stop. No state time, crossrange, density or gravity.
* SupplierGuidance.fmu (native C, fmu_src/foreign/supplier_guidance.c): inputs v_nav_kms
  [km/s] and alt_nav_km [km], output bank_cmd_deg [deg] (direct feedthrough), an Integer
  step counter `steps`; a velocity-scheduled bank angle with altitude feedback.

* SupplierMEPlant.fmu / SupplierMEPlant3.fmu (native C, fmu_src/foreign/supplier_me_model.h
  with supplier_me_plant.c / supplier_me_plant3.c): the same entry vehicle exported as Model
  Exchange only, FMI 2.0 and FMI 3.0 (build_me_plant, build_me_plant3): six states in rad and
  m, a trigger and a ground event indicator, an Integer `phase` stop code and
  terminateSimulation at the trigger, a beacon counter on time events; the importer
  integrates it.

Their modelDescription.xml files are written here by hand, as a supplier ships them (unit
definitions with BaseUnit factors, ModelStructure with the feedthrough declared). Neither
knows the project's contract: they connect through mappings (`entry-cosim check
--suggest-mapping` drafts them).

* SupplierPlant3.fmu (native C, FMI 3.0, fmu_src/foreign/supplier_plant3.c): the same
  vehicle as a Modelica tool exports it: structured names (bank.phi [deg], pos.h [km],
  vel.gamma [deg], range.down [km], accel.drag, disp.Cd, event.v_stop, ...), longitude,
  latitude and heading in rad through declaredType="Modelica.Units.SI.Angle" only, value
  references out of list order, calculated outputs, no stop output (fmi3DoStep's
  terminateSimulation instead), DefaultExperiment step 0.05 s.

    python -m entry_cosim.fmu_src.foreign build/fmu     # writes the three FMUs there
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

from .native import compiler, fmi_headers

HERE = Path(__file__).resolve().parent / "foreign"
PLANT_ID, GUIDANCE_ID = "SupplierEntryPlant", "SupplierGuidance"
PLANT_FMU, GUIDANCE_FMU = "SupplierPlant.fmu", "SupplierGuidance.fmu"

_UNITS = {
    "m": '<BaseUnit m="1"/>', "km": '<BaseUnit m="1" factor="1000.0"/>',
    "m/s": '<BaseUnit m="1" s="-1"/>', "km/s": '<BaseUnit m="1" s="-1" factor="1000.0"/>',
    "m/s2": '<BaseUnit m="1" s="-2"/>', "m/s3": '<BaseUnit m="1" s="-3"/>',
    "deg": '<BaseUnit rad="1" factor="0.017453292519943295"/>',
    "deg/km": '<BaseUnit rad="1" m="-1" factor="1.7453292519943296e-05"/>',
    "1": "",
}


def _md(model_id, guid, description, reals, others, outputs_dep) -> str:
    """reals: (name, causality, unit, start, description); others: (type, name, causality,
    description); outputs_dep: {output name: dependency names}."""
    units = sorted({u for _, _, u, _, _ in reals if u})
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             f'<fmiModelDescription fmiVersion="2.0" modelName="{model_id}" guid="{guid}"',
             f'  description="{description}" generationTool="Supplier hand-written C"',
             '  variableNamingConvention="flat" numberOfEventIndicators="0">',
             f'  <CoSimulation modelIdentifier="{model_id}" '
             'canHandleVariableCommunicationStepSize="true" '
             'canNotUseMemoryManagementFunctions="true"/>', "  <UnitDefinitions>"]
    for u in units:
        lines.append(f'    <Unit name="{u}">{_UNITS[u]}</Unit>' if _UNITS[u]
                     else f'    <Unit name="{u}"/>')
    lines += ["  </UnitDefinitions>",
              '  <DefaultExperiment startTime="0.0" stopTime="600.0" stepSize="0.1"/>',
              "  <ModelVariables>"]
    index, k = {}, 0
    for vr, (name, caus, unit, start, desc) in enumerate(reals):
        k += 1
        index[name] = k
        var = {"parameter": 'variability="fixed" initial="exact"', "input": "",
               "output": 'initial="calculated"'}[caus]
        attrs = [f'unit="{unit}"'] if unit else []
        if start is not None:
            attrs.append(f'start="{start!r}"')
        lines.append(f'    <ScalarVariable name="{name}" valueReference="{vr}" '
                     f'causality="{caus}" {var} description="{desc}">'.replace("  ", " ")
                     + f'<Real {" ".join(attrs)}/></ScalarVariable>')
    for vr, (kind, name, caus, desc) in enumerate(others):
        k += 1
        index[name] = k
        lines.append(f'    <ScalarVariable name="{name}" valueReference="{vr}" causality="{caus}" '
                     f'variability="discrete" initial="calculated" description="{desc}">'
                     f'<{kind}/></ScalarVariable>')
    lines += ["  </ModelVariables>", "  <ModelStructure>", "    <Outputs>"]
    for name, deps in outputs_dep.items():
        d = " ".join(str(index[x]) for x in deps)
        lines.append(f'      <Unknown index="{index[name]}" dependencies="{d}"/>')
    lines += ["    </Outputs>", "    <InitialUnknowns>"]
    for name, deps in outputs_dep.items():
        lines.append(f'      <Unknown index="{index[name]}"/>')
    lines += ["    </InitialUnknowns>", "  </ModelStructure>", "</fmiModelDescription>", ""]
    return "\n".join(lines)


def _guid(source: Path) -> str:
    text = source.read_text()
    return text.split('#define MODEL_GUID "', 1)[1].split('"', 1)[0]


PLANT_REALS = (
    ("k_rho", "parameter", "1", 1.0, "Atmospheric density factor"),
    ("k_cd", "parameter", "1", 1.0, "Drag coefficient factor"),
    ("k_cl", "parameter", "1", 1.0, "Lift coefficient factor"),
    ("k_m", "parameter", "1", 1.0, "Vehicle mass factor"),
    ("V_stop", "parameter", "m/s", 503.0, "Speed at which the flight ends"),
    ("sigma_deg", "input", "deg", 0.0, "Bank angle command"),
    ("h", "output", "km", None, "Altitude above the reference sphere"),
    ("r", "output", "m", None, "Radius from the planet centre"),
    ("V", "output", "m/s", None, "Planet-relative speed"),
    ("gamma", "output", "deg", None, "Flight path angle"),
    ("lon", "output", "deg", None, "Longitude"),
    ("lat", "output", "deg", None, "Latitude"),
    ("psi", "output", "deg", None, "Heading angle from north"),
    ("drag", "output", "m/s2", None, "Drag acceleration"),
    ("lift", "output", "m/s2", None, "Lift acceleration"),
    ("Ddot", "output", "m/s3", None, "Time derivative of the drag acceleration"),
    ("s_down", "output", "km", None, "Downrange distance from the entry point"),
)
GUIDANCE_REALS = (
    ("sigma0_deg", "parameter", "deg", 54.045, "Bank angle at entry speed"),
    ("sigmaf_deg", "parameter", "deg", 47.72, "Bank angle at final speed"),
    ("v0_kms", "parameter", "km/s", 6.75, "Entry speed of the schedule"),
    ("vf_kms", "parameter", "km/s", 0.503, "Final speed of the schedule"),
    ("alt0_km", "parameter", "km", 126.1, "Reference altitude at entry speed"),
    ("altf_km", "parameter", "km", 10.0, "Reference altitude at final speed"),
    ("k_alt", "parameter", "deg/km", 0.0, "Bank correction per km above the reference"),
    ("v_nav_kms", "input", "km/s", 6.75, "Navigated speed"),
    ("alt_nav_km", "input", "km", 126.1, "Navigated altitude"),
    ("bank_cmd_deg", "output", "deg", None, "Bank angle command"),
)


def plant_model_description() -> str:
    outs = {name: [] for name, caus, *_ in PLANT_REALS if caus == "output"}
    outs["done"] = []
    return _md(PLANT_ID, _guid(HERE / "supplier_plant.c"),
               "Mars entry vehicle, point mass, RK4; stops at V_stop", PLANT_REALS,
               (("Boolean", "done", "output", "True once the speed has fallen to V_stop"),),
               outs)


def guidance_model_description() -> str:
    return _md(GUIDANCE_ID, _guid(HERE / "supplier_guidance.c"),
               "Velocity-scheduled bank angle with altitude feedback", GUIDANCE_REALS,
               (("Integer", "steps", "output", "Number of guidance steps taken"),),
               {"bank_cmd_deg": ["v_nav_kms", "alt_nav_km"], "steps": []})


def _build(source: str, model_id: str, md: str, target: Path, platform: str = "linux64",
           glue: str = "fmi2_glue.h", defines=()) -> Path:
    with tempfile.TemporaryDirectory(prefix=f"stage_{model_id}_") as tmp:
        lib = Path(tmp) / f"{model_id}.so"
        cmd = [compiler(), *(f"-D{d}" for d in defines), "-O2", "-std=c99", "-Wall", "-Werror",
               "-shared", "-fPIC",
               f"-I{fmi_headers()}", f"-I{HERE}", str(HERE / source), "-o", str(lib), "-lm"]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(f"compiling {source} failed:\n{' '.join(cmd)}\n{proc.stderr}")
        target.parent.mkdir(parents=True, exist_ok=True)
        part = target.with_suffix(".part")
        with zipfile.ZipFile(part, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("modelDescription.xml", md)
            z.write(lib, f"binaries/{platform}/{model_id}.so")
            z.write(HERE / source, f"sources/{source}")
            z.write(HERE / glue, f"sources/{glue}")
        part.replace(target)
    return target


# SupplierPlant3.fmu: (name, value reference, causality, unit, declaredType, start,
# description), in the order of its ModelVariables (the value references are not)
PLANT3_ID, PLANT3_FMU = "SupplierEntryPlant3", "SupplierPlant3.fmu"
ANGLE = "Modelica.Units.SI.Angle"
PLANT3_VARIABLES = (
    ("disp.rho", 21, "parameter", "1", None, 1.0, "Scale factor of the atmospheric density"),
    ("disp.Cd", 22, "parameter", "1", None, 1.0, "Scale factor of the drag coefficient"),
    ("disp.Cl", 23, "parameter", "1", None, 1.0, "Scale factor of the lift coefficient"),
    ("disp.mass", 24, "parameter", "1", None, 1.0, "Scale factor of the vehicle mass"),
    ("event.v_stop", 25, "parameter", "m/s", None, 503.0,
     "Velocity at which the simulation terminates"),
    ("bank.phi", 1, "input", "deg", None, 0.0, "Bank angle command"),
    ("pos.h", 12, "output", "km", None, None, "Altitude above the reference sphere"),
    ("pos.r", 11, "output", "m", None, None, "Radius from the planet centre"),
    ("vel.V", 14, "output", "m/s", None, None, "Planet-relative speed"),
    ("vel.gamma", 15, "output", "deg", None, None, "Flight path angle"),
    ("pos.lon", 16, "output", None, ANGLE, None, "Longitude"),
    ("pos.lat", 17, "output", None, ANGLE, None, "Latitude"),
    ("heading", 18, "output", None, ANGLE, None, "Heading angle from north"),
    ("range.down", 19, "output", "km", None, None, "Downrange distance from the entry point"),
    ("accel.drag", 5, "output", "m/s2", None, None, "Drag acceleration"),
    ("accel.lift", 6, "output", "m/s2", None, None, "Lift acceleration"),
    ("accel.dragRate", 7, "output", "m/s3", None, None,
     "Time derivative of the drag acceleration"),
    ("atm.rho", 8, "output", "kg/m3", None, None, "Atmospheric density"),
)
_UNITS3 = {"rad": '<BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.29577951308232"/>',
           "kg/m3": '<BaseUnit kg="1" m="-3"/>'}


def plant3_model_description() -> str:
    """SupplierPlant3.fmu's modelDescription, as a Modelica tool writes an FMI 3.0 one."""
    guid = _guid(HERE / "supplier_plant3.c")
    units = sorted({u for _, _, _, u, _, _, _ in PLANT3_VARIABLES if u} | {"rad", "s"})
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             f'<fmiModelDescription fmiVersion="3.0" modelName="EntryVehicle.Plant" '
             f'instantiationToken="{guid}"',
             '  description="Mars entry vehicle, point mass; terminates at event.v_stop"',
             '  generationTool="Supplier Modelica tool (hand-written C)" '
             'variableNamingConvention="structured">',
             f'  <CoSimulation modelIdentifier="{PLANT3_ID}" '
             'canHandleVariableCommunicationStepSize="true" hasEventMode="false"/>',
             "  <UnitDefinitions>"]
    for u in units:
        body = _UNITS3.get(u) or _UNITS.get(u) or {"s": '<BaseUnit s="1"/>'}.get(u, "")
        lines.append(f'    <Unit name="{u}">{body}</Unit>' if body else f'    <Unit name="{u}"/>')
    lines += ["  </UnitDefinitions>", "  <TypeDefinitions>",
              f'    <Float64Type name="{ANGLE}" quantity="Angle" unit="rad" displayUnit="deg"/>',
              "  </TypeDefinitions>",
              '  <DefaultExperiment startTime="0.0" stopTime="600.0" stepSize="0.05"/>',
              "  <ModelVariables>",
              '    <Float64 name="time" valueReference="0" causality="independent" '
              'variability="continuous" unit="s" description="Simulation time"/>']
    for name, vr, caus, unit, declared, start, desc in PLANT3_VARIABLES:
        attrs = [f'name="{name}"', f'valueReference="{vr}"', f'causality="{caus}"',
                 {"parameter": 'variability="fixed"', "input": 'variability="continuous"',
                  "output": 'variability="continuous" initial="calculated"'}[caus]]
        if declared:
            attrs.append(f'declaredType="{declared}"')
        if unit and unit != "1":
            attrs.append(f'unit="{unit}"')
        if start is not None:
            attrs.append(f'start="{start!r}"')
        attrs.append(f'description="{desc}"')
        lines.append(f'    <Float64 {" ".join(attrs)}/>')
    lines += ["  </ModelVariables>", "  <ModelStructure>"]
    outs = [vr for _, vr, caus, *_ in PLANT3_VARIABLES if caus == "output"]
    lines += [f'    <Output valueReference="{vr}"/>' for vr in outs]
    lines += [f'    <InitialUnknown valueReference="{vr}"/>' for vr in outs]
    lines += ["  </ModelStructure>", "</fmiModelDescription>", ""]
    return "\n".join(lines)


def build_plant3(out_dir: str | Path) -> Path:
    """Compile and package SupplierPlant3.fmu (FMI 3.0) into out_dir."""
    return _build("supplier_plant3.c", PLANT3_ID, plant3_model_description(),
                  Path(out_dir) / PLANT3_FMU, platform="x86_64-linux", glue="fmi3_glue.h")


def build_foreign(out_dir: str | Path) -> tuple[Path, Path]:
    """Compile and package SupplierPlant.fmu and SupplierGuidance.fmu into out_dir."""
    out = Path(out_dir)
    return (_build("supplier_plant.c", PLANT_ID, plant_model_description(), out / PLANT_FMU),
            _build("supplier_guidance.c", GUIDANCE_ID, guidance_model_description(),
                   out / GUIDANCE_FMU))


def build_terminating_plant(out_dir: str | Path) -> Path:
    """SupplierPlantT.fmu: SupplierPlant compiled to end the simulation at V_stop through
    FMI 2.0's own channel (fmi2Discard + fmi2Terminated), for tests of that stop."""
    md = plant_model_description().replace(f'modelIdentifier="{PLANT_ID}"',
                                           f'modelIdentifier="{PLANT_ID}T"')
    return _build("supplier_plant.c", f"{PLANT_ID}T", md, Path(out_dir) / "SupplierPlantT.fmu",
                  defines=("STOP_BY_TERMINATE",))


# -- SupplierMEPlant: Model Exchange only (FMI 2.0) -------------------------------------------

ME_PLANT_ID, ME_PLANT_FMU = "SupplierMEPlant", "SupplierMEPlant.fmu"
# (name, value reference, causality, variability, initial, unit, start, description)
_ME_PARAMS = (
    ("rhoScale", 0, "1", 1.0, "Atmospheric density scale"),
    ("cdScale", 1, "1", 1.0, "Drag coefficient scale"),
    ("clScale", 2, "1", 1.0, "Lift coefficient scale"),
    ("massScale", 3, "1", 1.0, "Mass scale"),
    ("vTrigger", 4, "m/s", 503.0, "Speed at which the parachute is triggered"),
    ("beaconPeriod", 5, "s", 2.5, "Period of the telemetry beacon"),
)
# states (value reference 7 + i) with their derivatives (13 + i): name, unit, start, nominal
_ME_STATES = (
    ("posRadius", "m", 3397.0e3 + 126.1e3, 3.4e6, "Distance from the planet centre"),
    ("posLongitude", "rad", 0.0, 0.1, "Longitude"),
    ("posLatitude", "rad", 0.0, 0.1, "Latitude"),
    ("speed", "m/s", 6750.0, 1000.0, "Planet-relative speed"),
    ("gammaFPA", "rad", -0.25132741228718347, 0.1, "Flight path angle"),
    ("headingAngle", "rad", 1.5707963267948966, 1.0, "Heading from north"),
)
_ME_DERIVATIVE_UNITS = ("m/s", "rad/s", "rad/s", "m/s2", "rad/s", "rad/s")
_ME_OUTPUTS = (
    ("altitudeKm", 19, "km", "Altitude above the reference sphere"),
    ("dragAcc", 20, "m/s2", "Drag acceleration"),
    ("liftAcc", 21, "m/s2", "Lift acceleration"),
    ("dragDot", 22, "m/s3", "Time derivative of the drag acceleration"),
    ("rangeKm", 23, "km", "Distance flown along the entry great circle"),
)
_ME_UNITS = {
    "1": "", "m": '<BaseUnit m="1"/>', "km": '<BaseUnit m="1" factor="1000.0"/>',
    "s": '<BaseUnit s="1"/>', "rad": '<BaseUnit rad="1"/>', "rad/s": '<BaseUnit rad="1" s="-1"/>',
    "m/s": '<BaseUnit m="1" s="-1"/>', "m/s2": '<BaseUnit m="1" s="-2"/>',
    "m/s3": '<BaseUnit m="1" s="-3"/>',
}


def me_plant_model_description() -> str:
    """SupplierMEPlant's modelDescription.xml: FMI 2.0, Model Exchange only, six states with
    nominals, two event indicators, an Integer discrete state `phase` (1 trigger, 2 ground)."""
    guid = (HERE / "supplier_me_model.h").read_text().split('#define GUID "', 1)[1]
    guid = guid.split('"', 1)[0]
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             f'<fmiModelDescription fmiVersion="2.0" modelName="{ME_PLANT_ID}" guid="{guid}"',
             '  description="Mars entry vehicle, point mass; the importer integrates it"',
             '  generationTool="Supplier hand-written C (Model Exchange)"',
             '  variableNamingConvention="flat" numberOfEventIndicators="2">',
             f'  <ModelExchange modelIdentifier="{ME_PLANT_ID}" '
             'completedIntegratorStepNotNeeded="true" canNotUseMemoryManagementFunctions="true"/>',
             "  <UnitDefinitions>"]
    for u, base in sorted(_ME_UNITS.items()):
        lines.append(f'    <Unit name="{u}">{base}</Unit>' if base else f'    <Unit name="{u}"/>')
    lines += ["  </UnitDefinitions>",
              '  <DefaultExperiment startTime="0.0" stopTime="600.0" tolerance="1e-08"/>',
              "  <ModelVariables>"]
    index = {}

    def var(name, vr, attrs, real):
        index[name] = len(index) + 1
        lines.append(f'    <ScalarVariable name="{name}" valueReference="{vr}" {attrs}>'
                     f"{real}</ScalarVariable>")

    for name, vr, unit, start, desc in _ME_PARAMS:
        var(name, vr, f'causality="parameter" variability="fixed" initial="exact" '
            f'description="{desc}"', f'<Real unit="{unit}" start="{start!r}"/>')
    var("bankCmd", 6, 'causality="input" description="Bank angle"',
        '<Real unit="rad" start="0.0"/>')
    for i, (name, unit, start, nominal, desc) in enumerate(_ME_STATES):
        var(name, 7 + i, f'causality="output" variability="continuous" initial="exact" '
            f'description="{desc}"', f'<Real unit="{unit}" start="{start!r}" '
            f'nominal="{nominal!r}"/>')
    for i, (name, *_rest) in enumerate(_ME_STATES):
        var(f"der({name})", 13 + i, 'causality="local" variability="continuous" '
            'initial="calculated"', f'<Real unit="{_ME_DERIVATIVE_UNITS[i]}" '
            f'derivative="{index[name]}"/>')
    for name, vr, unit, desc in _ME_OUTPUTS:
        var(name, vr, f'causality="output" variability="continuous" initial="calculated" '
            f'description="{desc}"', f'<Real unit="{unit}"/>')
    var("phase", 0, 'causality="output" variability="discrete" initial="exact" '
        'description="0 in flight, 1 parachute trigger (speed), 2 ground"',
        '<Integer start="0"/>')
    var("beacon", 1, 'causality="output" variability="discrete" initial="exact" '
        'description="Telemetry beacons sent (one every beaconPeriod)"', '<Integer start="0"/>')
    states = [index[n] for n, *_ in _ME_STATES]
    lines += ["  </ModelVariables>", "  <ModelStructure>", "    <Outputs>"]
    for name in [n for n, *_ in _ME_STATES]:  # states: their own values
        lines.append(f'      <Unknown index="{index[name]}" dependencies=""/>')
    for name in [n for n, *_ in _ME_OUTPUTS]:  # functions of the states alone
        lines.append(f'      <Unknown index="{index[name]}" dependencies="'
                     f'{" ".join(map(str, states))}"/>')
    for name in ("phase", "beacon"):
        lines.append(f'      <Unknown index="{index[name]}" dependencies=""/>')
    lines += ["    </Outputs>", "    <Derivatives>"]
    for name, *_ in _ME_STATES:
        lines.append(f'      <Unknown index="{index["der(" + name + ")"]}" dependencies="'
                     f'{" ".join(map(str, states + [index["bankCmd"]]))}"/>')
    lines += ["    </Derivatives>", "    <InitialUnknowns>"]
    for name in [f"der({n})" for n, *_ in _ME_STATES] + [n for n, *_ in _ME_OUTPUTS]:
        lines.append(f'      <Unknown index="{index[name]}"/>')
    lines += ["    </InitialUnknowns>", "  </ModelStructure>", "</fmiModelDescription>", ""]
    return "\n".join(lines)


def build_me_plant(out_dir: str | Path) -> Path:
    """Compile and package SupplierMEPlant.fmu (FMI 2.0 Model Exchange only) into out_dir."""
    return _build("supplier_me_plant.c", ME_PLANT_ID, me_plant_model_description(),
                  Path(out_dir) / ME_PLANT_FMU, glue="supplier_me_model.h")



ME_PLANT3_ID, ME_PLANT3_FMU = "SupplierMEPlant3", "SupplierMEPlant3.fmu"


def me_plant3_model_description() -> str:
    """SupplierMEPlant3's modelDescription.xml: the same model as FMI 3.0 Model Exchange only
    (Float64 / Int32, derivatives by value reference, event indicators in ModelStructure)."""
    token = (HERE / "supplier_me_model.h").read_text().split('#define GUID "', 1)[1]
    token = token.split('"', 1)[0]
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             f'<fmiModelDescription fmiVersion="3.0" modelName="{ME_PLANT3_ID}" '
             f'instantiationToken="{token}"',
             '  description="Mars entry vehicle, point mass; the importer integrates it"',
             '  generationTool="Supplier hand-written C (Model Exchange)"',
             '  variableNamingConvention="flat">',
             f'  <ModelExchange modelIdentifier="{ME_PLANT3_ID}" '
             'needsCompletedIntegratorStep="false"/>', "  <UnitDefinitions>"]
    for u, base in sorted(_ME_UNITS.items()):
        lines.append(f'    <Unit name="{u}">{base}</Unit>' if base else f'    <Unit name="{u}"/>')
    lines += ["  </UnitDefinitions>",
              '  <DefaultExperiment startTime="0.0" stopTime="600.0" tolerance="1e-08"/>',
              "  <ModelVariables>",
              '    <Float64 name="time" valueReference="999" causality="independent" '
              'variability="continuous" unit="s" description="Simulation time"/>']
    for name, vr, unit, start, desc in _ME_PARAMS:
        lines.append(f'    <Float64 name="{name}" valueReference="{vr}" causality="parameter" '
                     f'variability="fixed" unit="{unit}" start="{start!r}" description="{desc}"/>')
    lines.append('    <Float64 name="bankCmd" valueReference="6" causality="input" unit="rad" '
                 'start="0.0" description="Bank angle"/>')
    for i, (name, unit, start, nominal, desc) in enumerate(_ME_STATES):
        lines.append(f'    <Float64 name="{name}" valueReference="{7 + i}" causality="output" '
                     f'variability="continuous" initial="exact" unit="{unit}" start="{start!r}" '
                     f'nominal="{nominal!r}" description="{desc}"/>')
    for i, (name, *_rest) in enumerate(_ME_STATES):
        lines.append(f'    <Float64 name="der({name})" valueReference="{13 + i}" '
                     f'causality="local" variability="continuous" initial="calculated" '
                     f'unit="{_ME_DERIVATIVE_UNITS[i]}" derivative="{7 + i}"/>')
    for name, vr, unit, desc in _ME_OUTPUTS:
        lines.append(f'    <Float64 name="{name}" valueReference="{vr}" causality="output" '
                     f'variability="continuous" initial="calculated" unit="{unit}" '
                     f'description="{desc}"/>')
    for vr, (name, desc) in enumerate((("zTrigger", "speed - vTrigger"),
                                       ("zGround", "radius - planet radius"))):
        lines.append(f'    <Float64 name="{name}" valueReference="{24 + vr}" causality="local" '
                     f'variability="continuous" initial="calculated" description="{desc}"/>')
    lines.append('    <Int32 name="phase" valueReference="100" causality="output" '
                 'variability="discrete" initial="exact" start="0" '
                 'description="0 in flight, 1 parachute trigger (speed), 2 ground"/>')
    lines.append('    <Int32 name="beacon" valueReference="101" causality="output" '
                 'variability="discrete" initial="exact" start="0" '
                 'description="Telemetry beacons sent (one every beaconPeriod)"/>')
    lines += ["  </ModelVariables>", "  <ModelStructure>"]
    states = " ".join(str(7 + i) for i in range(len(_ME_STATES)))
    for i in range(len(_ME_STATES)):
        lines.append(f'    <Output valueReference="{7 + i}" dependencies=""/>')
    for _name, vr, *_ in _ME_OUTPUTS:
        lines.append(f'    <Output valueReference="{vr}" dependencies="{states}"/>')
    lines += ['    <Output valueReference="100" dependencies=""/>',
              '    <Output valueReference="101" dependencies=""/>']
    for i in range(len(_ME_STATES)):
        lines.append(f'    <ContinuousStateDerivative valueReference="{13 + i}" '
                     f'dependencies="{states} 6"/>')
    for vr in [13 + i for i in range(len(_ME_STATES))] + [vr for _, vr, *_ in _ME_OUTPUTS]:
        lines.append(f'    <InitialUnknown valueReference="{vr}"/>')
    lines += ['    <EventIndicator valueReference="24"/>',
              '    <EventIndicator valueReference="25"/>',
              "  </ModelStructure>", "</fmiModelDescription>", ""]
    return "\n".join(lines)


def build_me_plant3(out_dir: str | Path) -> Path:
    """Compile and package SupplierMEPlant3.fmu (FMI 3.0 Model Exchange only) into out_dir."""
    return _build("supplier_me_plant3.c", ME_PLANT3_ID, me_plant3_model_description(),
                  Path(out_dir) / ME_PLANT3_FMU, platform="x86_64-linux",
                  glue="supplier_me_model.h")


if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else "build/fmu"
    for p in (*build_foreign(out), build_plant3(out)):
        print(p)
