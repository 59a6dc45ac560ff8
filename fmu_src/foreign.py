"""FMUs that look like other tools' exports, to swap in for ours (tests, README walk).

* SupplierPlant.fmu (native C, fmu_src/foreign/supplier_plant.c): bank input sigma_deg [deg];
  outputs h [km], r, V, gamma [deg], lon, lat, psi [deg], drag, lift, Ddot, s_down [km] and a
  Boolean `done` (true once V has fallen to V_stop, the state frozen at the crossing);
  parameters k_rho, k_cd, k_cl, k_m, V_stop. No state time, crossrange, density or gravity.
* SupplierGuidance.fmu (native C, fmu_src/foreign/supplier_guidance.c): inputs v_nav_kms
  [km/s] and alt_nav_km [km], output bank_cmd_deg [deg] (direct feedthrough), an Integer
  step counter `steps`; a velocity-scheduled bank angle with altitude feedback.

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
           glue: str = "fmi2_glue.h") -> Path:
    with tempfile.TemporaryDirectory(prefix=f"stage_{model_id}_") as tmp:
        lib = Path(tmp) / f"{model_id}.so"
        cmd = [compiler(), "-O2", "-std=c99", "-Wall", "-Werror", "-shared", "-fPIC",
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


if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else "build/fmu"
    for p in (*build_foreign(out), build_plant3(out)):
        print(p)
