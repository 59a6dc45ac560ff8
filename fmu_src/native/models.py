"""The native C FMUs, defined: EntryPlantC (the plant) and DragGuidanceC (the guidance), FMI
2.0 and FMI 3.0 co-simulation (and, for the plant, Model Exchange in the same FMU), and
LinearTransformation (a connection's y = factor * u + offset as a component). Each is a
NativeSpec: its model folder under fmu_src/native/csrc/, its variable table (value reference =
position), its sources and resources, and the GUID that hashes them. native/build.py builds
them.

The C sources are laid out like modelica/Reference-FMUs (fmu_src/native/csrc/):

  glue.h, instance.c        what the glue and a model share (instance, logging)
  fmi2_glue.c, fmi3_glue.c  the FMI 2.0 / 3.0 functions (each call checked against the
                            modes the standard's state machine allows it in), shared by
                            every model
  entry_plant/model.[ch]    the plant's physics (Eqs. 1a-1f, RK4, located events)
  drag_guidance/model.[ch]  the law, the observer (expm3.c: exp of the 3x3 augmented
                            matrix for the exact discretization), the reference profile

EntryPlantC stands in for a third-party plant: its bank input is in degrees and named
`bank_cmd_deg`, and several outputs carry other names (CPLANT_RENAMED), so it connects to
the guidance only through a mapping (native_mapping in cosim/system/native_pair.py). DragGuidanceC
has the contract's own names (interface.GUIDANCE_VARIABLES): it replaces DragGuidance.fmu
as it is.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, replace
from pathlib import Path

from ..contract import interface
from ..contract.interface import UNITS

HERE = Path(__file__).resolve().parent
CSRC = HERE / "csrc"
REFERENCE_CSV = HERE.parents[1] / "controller" / "data" / "reference_trajectory.csv"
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
# the contract's optional variables the C plant has: an integrating accelerometer, the bank
# actuator (co-simulation only: its Model Exchange refuses non-zero limits)
CPLANT_OPTIONAL = ("accel_average_period", "bank_rate_limit", "bank_acceleration_limit",
                   "bank_angle_flown")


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


def source_names(spec: NativeSpec, fmi_version: str) -> list[str]:
    """The names of the files under sources/ of one model and FMI version."""
    return [f.name for f in source_files(spec, fmi_version)] + ["model_vars.h"]


__all__ = ["CPLANT_RENAMED", "DEG_PER_RAD", "GUIDANCE", "LINEAR", "MAY_BE_INFINITE",
           "NATIVE_VARIABLES", "NativeSpec", "PLANT", "SPECS", "guid", "source_files",
           "source_names"]
