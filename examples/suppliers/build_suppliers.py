"""FMUs that look like other tools' exports, to swap in for ours (tests, the walk in docs/own-fmu.md).

* SupplierPlant.fmu (native C, examples/suppliers/supplier_plant.c): bank input sigma_deg [deg];
  outputs h [km], r, V, gamma [deg], lon, lat, psi [deg], drag, lift, Ddot, s_down [km] and a
  Boolean `done` (true once V has fallen to V_stop, the state frozen at the crossing);
  parameters k_rho, k_cd, k_cl, k_m, V_stop. No state time, crossrange, density or gravity.
* SupplierGuidance.fmu (native C, examples/suppliers/supplier_guidance.c): inputs v_nav_kms
  [km/s] and alt_nav_km [km], output bank_cmd_deg [deg] (direct feedthrough), an Integer
  step counter `steps`; a velocity-scheduled bank angle with altitude feedback.

* SupplierMEPlant.fmu / SupplierMEPlant3.fmu (native C, examples/suppliers/supplier_me_model.h
  with supplier_me_plant.c / supplier_me_plant3.c): the same entry vehicle exported as Model
  Exchange only, FMI 2.0 and FMI 3.0 (build_me_plant, build_me_plant3): six states in rad and
  m, a trigger and a ground event indicator, an Integer `phase` stop code and
  terminateSimulation at the trigger, a beacon counter on time events; the importer
  integrates it.

Their modelDescription.xml files are generated from the variable tables below by the
project's writer (fmu_src/contract/model_description.py), with what a supplier's tool puts in them:
its own names and units (unit definitions with BaseUnit factors), ModelStructure with the
feedthrough declared. None knows the project's contract: they connect through mappings
(`entry-cosim check --suggest-mapping` drafts them).

* SupplierPlant3.fmu (native C, FMI 3.0, examples/suppliers/supplier_plant3.c): the same
  vehicle as a Modelica tool exports it: structured names (bank.phi [deg], pos.h [km],
  vel.gamma [deg], range.down [km], accel.drag, disp.Cd, event.v_stop, ...), longitude,
  latitude and heading in rad through declaredType="Modelica.Units.SI.Angle" only, value
  references out of list order, calculated outputs, no stop output (fmi3DoStep's
  terminateSimulation instead), DefaultExperiment step 0.05 s.

    python examples/suppliers/build_suppliers.py build/fmu    # writes all five FMUs there

(with the project installed: it imports entry_cosim's modelDescription writer and compilers).
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

from entry_cosim.fmu_src.contract import model_description as md
from entry_cosim.fmu_src.native.binaries import compiler, fmi_headers

HERE = Path(__file__).resolve().parent
PLANT_ID, GUIDANCE_ID = "SupplierEntryPlant", "SupplierGuidance"
PLANT_FMU, GUIDANCE_FMU = "SupplierPlant.fmu", "SupplierGuidance.fmu"

# the units of their unit definitions: base-unit exponents and factor
_UNITS = {
    "1": {}, "s": {"s": 1}, "m": {"m": 1}, "km": {"m": 1, "factor": 1000.0},
    "m/s": {"m": 1, "s": -1}, "km/s": {"m": 1, "s": -1, "factor": 1000.0},
    "m/s2": {"m": 1, "s": -2}, "m/s3": {"m": 1, "s": -3}, "kg/m3": {"kg": 1, "m": -3},
    "rad": {"rad": 1}, "rad/s": {"rad": 1, "s": -1},
    "deg": {"rad": 1, "factor": 0.017453292519943295},
    "deg/km": {"rad": 1, "m": -1, "factor": 1.7453292519943296e-05},
}


def _md(model_id, guid, description, reals, others, outputs_dep) -> str:
    """reals: (name, causality, unit, start, description); others: (type, name, causality,
    description); outputs_dep: {output name: dependency names}."""
    variables = []
    for vr, (name, caus, unit, start, desc) in enumerate(reals):
        variability, initial = {"parameter": ("fixed", "exact"), "input": (None, None),
                                "output": (None, "calculated")}[caus]
        variables.append(md.Var(name, vr, "Real", caus, variability, initial, desc,
                                unit or None, start=start))
    for vr, (kind, name, caus, desc) in enumerate(others):
        variables.append(md.Var(name, vr, kind, caus, "discrete", "calculated", desc))
    return _text(md.Description(
        "2.0", model_id, guid, description, "Supplier hand-written C",
        (("CoSimulation", {"modelIdentifier": model_id,
                           "canHandleVariableCommunicationStepSize": "true",
                           "canNotUseMemoryManagementFunctions": "true"}, ()),),
        {u: _UNITS[u] for _, _, u, _, _ in reals if u},
        {"startTime": "0.0", "stopTime": "600.0", "stepSize": "0.1"}, tuple(variables),
        outputs=tuple(md.Unknown(n, tuple(d)) for n, d in outputs_dep.items()),
        initial_unknowns=tuple(md.Unknown(n) for n in outputs_dep)))


def _text(d: md.Description) -> str:
    return md.write(d).decode()


def _guid(source: Path, macro: str = "MODEL_GUID") -> str:
    """The GUID a C source defines (#define <macro> "...")."""
    text = source.read_text()
    return text.split(f'#define {macro} "', 1)[1].split('"', 1)[0]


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
_RAD_SHOWN_IN_DEG = {"rad": 1, "display": ("deg", 57.29577951308232)}


def plant3_model_description() -> str:
    """SupplierPlant3.fmu's modelDescription, as a Modelica tool writes an FMI 3.0 one."""
    units = {u for _, _, _, u, _, _, _ in PLANT3_VARIABLES if u} | {"rad", "s"}
    variables = [md.time_variable(0)]
    for name, vr, caus, unit, declared, start, desc in PLANT3_VARIABLES:
        variability = "fixed" if caus == "parameter" else "continuous"
        variables.append(md.Var(name, vr, "Real", caus, variability,
                                "calculated" if caus == "output" else None, desc,
                                unit if unit and unit != "1" else None, declared, start))
    outs = tuple(md.Unknown(name) for name, _, caus, *_ in PLANT3_VARIABLES if caus == "output")
    return _text(md.Description(
        "3.0", "EntryVehicle.Plant", _guid(HERE / "supplier_plant3.c"),
        "Mars entry vehicle, point mass; terminates at event.v_stop",
        "Supplier Modelica tool (hand-written C)",
        (("CoSimulation", {"modelIdentifier": PLANT3_ID,
                           "canHandleVariableCommunicationStepSize": "true",
                           "hasEventMode": "false"}, ()),),
        {**{u: _UNITS[u] for u in units}, "rad": _RAD_SHOWN_IN_DEG},
        {"startTime": "0.0", "stopTime": "600.0", "stepSize": "0.05"}, tuple(variables),
        outputs=outs, initial_unknowns=outs, naming="structured",
        type_definitions=(("Float64Type", {"name": ANGLE, "quantity": "Angle", "unit": "rad",
                                           "displayUnit": "deg"}),)))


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


# -- SupplierMEPlant, SupplierMEPlant3: Model Exchange only (FMI 2.0, FMI 3.0) --------------

ME_PLANT_ID, ME_PLANT_FMU = "SupplierMEPlant", "SupplierMEPlant.fmu"
# its parameters: (name, value reference, unit, start, description)
_ME_PARAMS = (
    ("rhoScale", 0, "1", 1.0, "Atmospheric density scale"),
    ("cdScale", 1, "1", 1.0, "Drag coefficient scale"),
    ("clScale", 2, "1", 1.0, "Lift coefficient scale"),
    ("massScale", 3, "1", 1.0, "Mass scale"),
    ("vTrigger", 4, "m/s", 503.0, "Speed at which the parachute is triggered"),
    ("beaconPeriod", 5, "s", 2.5, "Period of the telemetry beacon"),
)
# states (value reference 7 + i) with their derivatives (13 + i): name, unit, start, nominal,
# description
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
_ME_UNITS = ("1", "m", "km", "s", "rad", "rad/s", "m/s", "m/s2", "m/s3")  # all defined


def _me_description(fmi_version: str) -> md.Description:
    """SupplierMEPlant (FMI 2.0) or SupplierMEPlant3 (FMI 3.0): Model Exchange only, six
    states with nominals, the event indicators, an Integer discrete state `phase`."""
    v2 = fmi_version == "2.0"
    token = _guid(HERE / "supplier_me_model.h", "GUID")
    params = tuple(md.Var(name, vr, "Real", "parameter", "fixed", "exact" if v2 else None,
                          desc, unit, start=start) for name, vr, unit, start, desc in _ME_PARAMS)
    bank = md.Var("bankCmd", 6, "Real", "input", description="Bank angle", unit="rad",
                  start=0.0)
    states = tuple(md.Var(name, 7 + i, "Real", "output", "continuous", "exact", desc, unit,
                          start=start, nominal=nominal)
                   for i, (name, unit, start, nominal, desc) in enumerate(_ME_STATES))
    ders = tuple(md.Var(f"der({s.name})", 13 + i, "Real", "local", "continuous", "calculated",
                        unit=_ME_DERIVATIVE_UNITS[i], derivative=s.name)
                 for i, s in enumerate(states))
    outputs = tuple(md.Var(name, vr, "Real", "output", "continuous", "calculated", desc, unit)
                    for name, vr, unit, desc in _ME_OUTPUTS)
    indicators = () if v2 else tuple(
        md.Var(name, 24 + i, "Real", "local", "continuous", "calculated", desc)
        for i, (name, desc) in enumerate((("zTrigger", "speed - vTrigger"),
                                          ("zGround", "radius - planet radius"))))
    discrete = (
        md.Var("phase", 0 if v2 else 100, "Integer", "output", "discrete", "exact",
               "0 in flight, 1 parachute trigger (speed), 2 ground", start=0),
        md.Var("beacon", 1 if v2 else 101, "Integer", "output", "discrete", "exact",
               "Telemetry beacons sent (one every beaconPeriod)", start=0))
    time = () if v2 else (md.time_variable(999),)
    x = tuple(s.name for s in states)
    me = ({"modelIdentifier": ME_PLANT_ID, "completedIntegratorStepNotNeeded": "true",
           "canNotUseMemoryManagementFunctions": "true"} if v2 else
          {"modelIdentifier": ME_PLANT3_ID, "needsCompletedIntegratorStep": "false"})
    return md.Description(
        fmi_version, ME_PLANT_ID if v2 else ME_PLANT3_ID, token,
        "Mars entry vehicle, point mass; the importer integrates it",
        "Supplier hand-written C (Model Exchange)", (("ModelExchange", me, ()),),
        {u: _UNITS[u] for u in _ME_UNITS},
        {"startTime": "0.0", "stopTime": "600.0", "tolerance": "1e-08"},
        time + params + (bank,) + states + ders + outputs + indicators + discrete,
        outputs=(tuple(md.Unknown(n, ()) for n in x)  # states: their own values
                 + tuple(md.Unknown(v.name, x) for v in outputs)  # functions of the states
                 + tuple(md.Unknown(v.name, ()) for v in discrete)),
        derivatives=tuple(md.Unknown(v.name, x + ("bankCmd",)) for v in ders),
        initial_unknowns=tuple(md.Unknown(v.name) for v in ders + outputs),
        event_indicators=tuple(md.Unknown(v.name) for v in indicators),
        number_of_event_indicators=2)


def me_plant_model_description() -> str:
    """SupplierMEPlant's modelDescription.xml: FMI 2.0, Model Exchange only, six states with
    nominals, two event indicators, an Integer discrete state `phase` (1 trigger, 2 ground)."""
    return _text(_me_description("2.0"))


def build_me_plant(out_dir: str | Path) -> Path:
    """Compile and package SupplierMEPlant.fmu (FMI 2.0 Model Exchange only) into out_dir."""
    return _build("supplier_me_plant.c", ME_PLANT_ID, me_plant_model_description(),
                  Path(out_dir) / ME_PLANT_FMU, glue="supplier_me_model.h")


ME_PLANT3_ID, ME_PLANT3_FMU = "SupplierMEPlant3", "SupplierMEPlant3.fmu"


def me_plant3_model_description() -> str:
    """SupplierMEPlant3's modelDescription.xml: the same model as FMI 3.0 Model Exchange only
    (Float64 / Int32, derivatives by value reference, event indicators in ModelStructure)."""
    return _text(_me_description("3.0"))


def build_me_plant3(out_dir: str | Path) -> Path:
    """Compile and package SupplierMEPlant3.fmu (FMI 3.0 Model Exchange only) into out_dir."""
    return _build("supplier_me_plant3.c", ME_PLANT3_ID, me_plant3_model_description(),
                  Path(out_dir) / ME_PLANT3_FMU, platform="x86_64-linux",
                  glue="supplier_me_model.h")


def build_all(out_dir: str | Path) -> list[Path]:
    """Every supplier FMU into out_dir: the co-simulation plant and guidance (FMI 2.0), the
    FMI 3.0 plant, and the Model Exchange plants (FMI 2.0 and 3.0)."""
    return [*build_foreign(out_dir), build_plant3(out_dir), build_me_plant(out_dir),
            build_me_plant3(out_dir)]


if __name__ == "__main__":
    for path in build_all(sys.argv[1] if len(sys.argv) > 1 else "build/fmu"):
        print(path)
