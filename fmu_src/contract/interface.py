"""The variable tables of the two FMUs: one table per FMU defines its interface.

Each table drives the slave's variable registration, the units and descriptions written into
modelDescription.xml by the build, the contract in docs/interface.md and the default wiring
of the closed loop. Pure data: no imports from the project, pythonfmu or fmpy, so this file
is shipped unchanged inside each FMU.

Start values must equal the defaults of plant.PlantParameters and controller.GuidanceGains
(a test checks this); the guidance's inputs start at the plant's state at the entry interface
(ENTRY_INTERFACE), so that another master's first reading of the guidance is a flight's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

DEG = math.pi / 180.0

# The lateral logic's parameters, as controller/lateral.py PARAMETERS and LateralSettings
# (name, unit, low, high, description, default; a test checks they agree but for the
# descriptions): the guidance's parameters lateral_<name>.
LATERAL_PARAMETERS = (
    ("corridor_low", "m", 0.0, 1.0e5, "corridor half-width at V <= corridor_velocity_low",
     250.0),
    ("corridor_high", "m", 0.0, 1.0e6, "corridor half-width at V >= corridor_velocity_high",
     7000.0),
    ("corridor_velocity_low", "m/s", 0.0, 1.0e4, "velocity of the narrow end", 503.0),
    ("corridor_velocity_high", "m/s", 0.0, 1.0e4, "velocity of the wide end", 6750.0),
    ("corridor_exponent", "-", 0.1, 10.0, "shape p of the corridor in velocity (1: linear)",
     1.0),
    ("reversal_min_interval", "s", 0.0, 1.0e3, "least time between two reversals", 20.0),
    ("reversal_min_velocity", "m/s", 0.0, 1.0e4, "no reversal at or below this velocity", 0.0),
    ("reversal_max_swing", "rad", 0.0, math.pi,
     "a reversal needing a larger bank swing waits (unless the crossrange is critical)",
     30.0 * DEG),
    ("critical_corridor_factor", "-", 1.0, 100.0,
     "beyond this multiple of the corridor a reversal no longer waits for a cheap swing", 2.0),
    ("bank_margin", "rad", 0.0, 0.5 * math.pi, "bank magnitude kept in [m, pi - m]",
     10.0 * DEG),
)


@dataclass(frozen=True)
class Variable:
    """One FMU variable. causality: parameter | input | output; kind: Real | Integer |
    Boolean | String; unit: an SI unit string of UNITS (Real only)."""

    name: str
    causality: str
    kind: str
    unit: str
    description: str
    start: object = None
    min: float | None = None
    max: float | None = None
    optional: bool = False  # a replacement FMU may leave it out (sensor model, diagnostics)
    tier: str = ""  # what needs it: see TIERS; "" = the default for its causality (tier_of)


def _p(name, unit, description, start, **kw):
    return Variable(name, "parameter", "Real", unit, description, start, **kw)


def _o(name, unit, description, kind="Real"):
    return Variable(name, "output", kind, unit if kind == "Real" else "", description)


def _i(name, unit, description, start=0.0):
    return Variable(name, "input", "Real", unit, description, start)


PLANT_VARIABLES = (
    _i("bank_angle", "rad", "Bank angle sigma commanded by the guidance, held over the step"),
    _p("planet_radius", "m", "Reference radius r0 of Mars; altitude h = r - r0", 3397.0e3, min=0.0),
    _p("mu", "m3/s2", "Gravitational parameter of Mars, g = mu / r^2", 4.2828e13, min=0.0),
    _p("density_surface", "kg/m3", "Atmospheric density rho0 at r0", 0.0158, min=0.0),
    _p("scale_height", "m", "Scale height h_s of the exponential atmosphere", 9354.5, min=0.0),
    _p("mass", "kg", "Nominal vehicle mass", 992.0, min=0.0),
    _p("reference_area", "m2", "Aerodynamic reference area S", 16.0, min=0.0),
    _p("lift_to_drag", "1", "Nominal lift-to-drag ratio C_L / C_D", 0.18, min=0.0),
    _p("ballistic_coefficient", "kg/m2", "Nominal ballistic coefficient m / (C_D S)", 115.0,
       min=0.0),
    _p("mass_factor", "1", "Dispersion: flown mass = mass * mass_factor", 1.0, min=0.0),
    _p("density_factor", "1", "Dispersion: density = density_factor * rho0 exp(-h / h_s)", 1.0,
       min=0.0),
    _p("cl_factor", "1", "Dispersion: C_L = cl_factor * nominal C_L", 1.0, min=0.0),
    _p("cd_factor", "1", "Dispersion: C_D = cd_factor * nominal C_D", 1.0, min=0.0),
    _p("initial_altitude", "m", "Entry altitude h0", 126.1e3),
    _p("initial_velocity", "m/s", "Entry velocity V0", 6750.0, min=0.0),
    _p("initial_flight_path_angle", "rad", "Entry flight-path angle gamma0", -14.4 * DEG),
    _p("initial_longitude", "rad", "Entry longitude", 0.0),
    _p("initial_latitude", "rad", "Entry latitude", 0.0),
    _p("initial_heading", "rad", "Entry heading chi0, from north towards east (east = pi/2)",
       90.0 * DEG),
    _p("trigger_velocity", "m/s", "The flight ends when the velocity falls to this value", 503.0,
       min=0.0),
    _p("skip_out_altitude", "m", "The flight ends as a skip-out above this altitude", 150.0e3),
    _p("max_step", "s", "Largest internal RK4 step (each communication step is split into "
       "equal substeps no longer than this)", 0.1, min=0.0),
    _p("accel_noise_std", "m/s2", "Accelerometer white noise, standard deviation (one draw per "
       "sensor sample, held between samples)", 0.0, min=0.0, optional=True),
    _p("accel_bias", "m/s2", "Accelerometer bias", 0.0, optional=True),
    _p("accel_quantization", "m/s2", "Accelerometer quantization step (0: none)", 0.0, min=0.0,
       optional=True),
    _p("sensor_period", "s", "Accelerometer sample period (the noise sequence is indexed by "
       "sensor sample, so it does not depend on the communication step)", 0.01, min=0.0,
       optional=True),
    Variable("noise_seed", "parameter", "Integer", "", "Seed of the accelerometer noise", 0,
             min=0, optional=True),
    _p("accel_average_period", "s", "Integrating accelerometer: 0 gives the instantaneous "
       "drag and lift; P > 0 gives their mean over the last completed window "
       "[t0 + jP, t0 + (j+1)P] (velocity increments / P), held until the next completes", 0.0,
       min=0.0, optional=True),
    _p("bank_rate_limit", "rad/s", "Bank actuator: bound on the magnitude of the flown "
       "bank's rate (0: no limit; both limits 0: the flown bank is the command)", 0.0,
       min=0.0, optional=True),
    _p("bank_acceleration_limit", "rad/s2", "Bank actuator: bound on the magnitude of the "
       "flown bank's acceleration (0: no limit); the bank moves time-optimally to the held "
       "command, the shorter way round, starting at rest on the first command", 0.0,
       min=0.0, optional=True),
    _o("state_time", "s", "Time of the state the outputs describe: the communication time, or "
       "the event time once the flight has ended"),
    _o("altitude", "m", "Altitude h = r - r0"),
    _o("radius", "m", "Radial distance r from the centre of Mars"),
    _o("velocity", "m/s", "Speed V relative to the (non-rotating) planet"),
    _o("flight_path_angle", "rad", "Flight-path angle gamma"),
    _o("heading", "rad", "Heading angle chi, from north towards east"),
    _o("longitude", "rad", "Longitude phi"),
    _o("latitude", "rad", "Latitude theta"),
    _o("downrange", "m", "Arc length from the entry point along the entry great circle"),
    _o("crossrange", "m", "Arc length off the entry great circle, positive to the left"),
    _o("density", "kg/m3", "Atmospheric density rho"),
    _o("drag_accel", "m/s2", "Drag acceleration D as the accelerometers measure it"),
    _o("lift_accel", "m/s2", "Lift acceleration L as the accelerometers measure it"),
    Variable("drag_accel_true", "output", "Real", "m/s2", "True drag acceleration D",
             optional=True),
    Variable("lift_accel_true", "output", "Real", "m/s2", "True lift acceleration L",
             optional=True),
    _o("drag_rate", "m/s3", "True drag rate dD/dt (the 'measured' drag-rate source)"),
    _o("gravity", "m/s2", "Gravitational acceleration g = mu / r^2"),
    Variable("bank_angle_flown", "output", "Real", "rad", "Bank angle actually flown (the "
             "actuator's), in [-pi, pi): the bank input until the first step (the actuator "
             "starts at rest on the first command), then the actuator's bank; with both bank "
             "limits 0 the command held over the last step", optional=True),
    _o("termination", "", "0 in flight; once the flight has ended (at the event inside the "
       "step): 1 velocity trigger, 2 ground impact, 3 skip-out", kind="Integer"),
)

def _entry_interface() -> dict[str, float]:
    """The plant's outputs at the entry interface (the paper's Table 1: h0 = 126.1 km,
    V0 = 6.75 km/s, gamma0 = -14.4 deg, the nominal vehicle and atmosphere of the plant's
    start values), by Eqs. 1: the guidance inputs' start values, so that a master reading the
    guidance in Initialization Mode before it sets any input gets a flight state's command."""
    p = {v.name: v.start for v in PLANT_VARIABLES if v.causality == "parameter"}
    r = p["planet_radius"] + p["initial_altitude"]
    v, gamma = p["initial_velocity"], p["initial_flight_path_angle"]
    rho = p["density_surface"] * math.exp(-p["initial_altitude"] / p["scale_height"])
    drag = rho * v * v / (2.0 * p["ballistic_coefficient"])
    g = p["mu"] / (r * r)
    v_dot = -drag - g * math.sin(gamma)
    h_dot = v * math.sin(gamma)
    return {"drag_accel": drag, "lift_accel": p["lift_to_drag"] * drag, "velocity": v,
            "flight_path_angle": gamma, "radius": r,
            "drag_rate": drag * (-h_dot / p["scale_height"] + 2.0 * v_dot / v)}


ENTRY_INTERFACE = _entry_interface()

GUIDANCE_VARIABLES = (
    _i("drag_accel", "m/s2", "Measured drag acceleration D", ENTRY_INTERFACE["drag_accel"]),
    _i("lift_accel", "m/s2", "Measured lift acceleration L", ENTRY_INTERFACE["lift_accel"]),
    _i("velocity", "m/s", "Navigated speed V", ENTRY_INTERFACE["velocity"]),
    _i("flight_path_angle", "rad", "Navigated flight-path angle gamma",
       ENTRY_INTERFACE["flight_path_angle"]),
    _i("radius", "m", "Navigated radial distance r", ENTRY_INTERFACE["radius"]),
    _i("drag_rate", "m/s3", "Measured drag rate dD/dt; used only when drag_rate_source is "
       "'measured'", ENTRY_INTERFACE["drag_rate"]),
    Variable("downrange", "input", "Real", "m", "Navigated downrange S along the entry great "
             "circle; used only when range_update is on", 0.0, optional=True),
    Variable("longitude", "input", "Real", "rad", "Navigated longitude; used only when lateral "
             "is on", 0.0, optional=True),
    Variable("latitude", "input", "Real", "rad", "Navigated latitude; used only when lateral "
             "is on", 0.0, optional=True),
    Variable("heading", "input", "Real", "rad", "Navigated heading chi, from north towards "
             "east; used only when lateral is on", 90.0 * DEG, optional=True),
    _p("eps0", "s", "Guidance gain epsilon_0 (closed loop x1'' = -(a/eps0^2) x1 - (b/eps0) x1')",
       5.0, min=0.0),
    _p("a", "1", "Guidance gain a", 1.982, min=0.0),
    _p("b", "1", "Guidance gain b", 3.0, min=0.0),
    _p("l1", "1", "Observer gain l1", 2.0, min=0.0),
    _p("l2", "1", "Observer gain l2", 1.0, min=0.0),
    _p("eps", "s", "Observer gain epsilon (observer poles at the roots of "
       "s^2 + (l1/eps) s + l2/eps^2)", 0.481, min=0.0),
    _p("scale_height", "m", "Scale height h_s of the guidance's atmosphere model", 9354.5, min=0.0),
    _p("mu", "m3/s2", "Gravitational parameter of the guidance's gravity model", 4.2828e13,
       min=0.0),
    _p("drag_average_period", "s", "Window P of an integrating accelerometer, when the drag "
       "and lift inputs are their means over [t - P, t] (velocity increments / P): the "
       "guidance brings them forward to t with its own drag-rate estimate, "
       "D = mean + D' P/2 - D*'' P^2/6, before the law and the observer use them. "
       "0: the inputs are instantaneous", 0.0, min=0.0),
    Variable("drag_rate_source", "parameter", "String", "",
             "Drag rate fed to the guidance law: 'observer' (high-gain observer estimate) or "
             "'measured' (the drag_rate input: the paper's state-feedback case)", "observer"),
    Variable("observer_discretization", "parameter", "String", "",
             "Observer update over one sample period: 'exact' (zero-order-hold equivalent), "
             "'euler' or 'rk4'", "exact"),
    Variable("indexing", "parameter", "String", "",
             "Independent variable of the reference drag: 'time' (the paper's D*(t)) or "
             "'energy' (D*(E), E = V^2/2 - mu/r, with the law's error dynamics re-derived; "
             "see controller/modes.py)", "time"),
    Variable("range_update", "parameter", "Boolean", "",
             "Scale the reference drag in flight by the filtered ratio of the reference's "
             "range to go to the vehicle's (target_downrange - downrange input)", False),
    _p("range_update_time_constant", "s", "Time constant tau of the range-update filter",
       2.0, min=1.0e-3, max=1.0e4),
    _p("range_update_freeze_range", "m", "The range-update scale is held once the range to go "
       "falls below this", 3.0e3, min=0.0, max=1.0e6),
    _p("target_downrange", "m", "Downrange of the target (range update: range to go = "
       "target_downrange - downrange)", 3397.0e3 * 12.2 * DEG, min=0.0),
    Variable("lateral", "parameter", "Boolean", "",
             "Lateral logic: the bank's sign chosen by bank reversals that keep the target "
             "offset inside a velocity-scheduled corridor, the bank magnitude kept in "
             "[lateral_bank_margin, pi - lateral_bank_margin] (docs/lateral.md); off: the "
             "paper's law, bank magnitude only", False),
    *(_p("lateral_" + name, "1" if unit == "-" else unit, text[0].upper() + text[1:]
         + " (lateral logic)", start, min=low, max=high)
      for name, unit, low, high, text, start in LATERAL_PARAMETERS),
    _p("target_longitude", "rad", "Longitude of the target (lateral logic); the default is "
       "the range update's target, 12.2 deg downrange of the entry along the equator",
       12.2 * DEG, min=-2.0 * math.pi, max=2.0 * math.pi),
    _p("target_latitude", "rad", "Latitude of the target (lateral logic)", 0.0,
       min=-0.5 * math.pi, max=0.5 * math.pi),
    _p("planet_radius", "m", "Reference radius r0 of the guidance's target geometry: the "
       "target offset is r0 asin(t . n)", 3397.0e3, min=0.0),
    _p("bank_rate_limit", "rad/s", "The bank actuator's rate limit the guidance is told "
       "(its actuator model, controller/bank_model.py: the law on the drag error predicted "
       "over the actuator's lag, a reversal's way round by its lift cost, the observer told "
       "the saturation); both limits 0: an instantaneous bank, the paper's law", 0.0,
       min=0.0, optional=True),
    _p("bank_acceleration_limit", "rad/s2", "The bank actuator's acceleration limit the "
       "guidance is told (0: none; the prediction horizon is bank_rate_limit / this)", 0.0,
       min=0.0, optional=True),
    _p("bank_model_feed", "1", "Share of the actuator model's lift shortfall g0 (cos "
       "sigma_model - u) fed to the observer (0: the command; 1: the bank the model says is "
       "flown)", 0.0, min=0.0, max=1.0, optional=True),
    _o("bank_angle", "rad", "Commanded bank angle sigma = arccos(u), in [0, pi]; with lateral "
       "on, signed (+ turns right, towards east from north) by the lateral logic, in [-pi, pi]"),
    _o("bank_cos", "1", "Command u = cos(sigma), saturated to [-1, 1] (to [-cos m, cos m] "
       "with lateral on, m = lateral_bank_margin)"),
    _o("bank_cos_unsaturated", "1", "Guidance law output before saturation (the command is "
       "saturated when its magnitude exceeds 1)"),
    _o("drag_ref", "m/s2", "Reference drag D*(t)"),
    _o("drag_rate_ref", "m/s3", "Reference drag rate D*'(t)"),
    _o("drag_ddot_ref", "m/s4", "Reference drag second derivative D*''(t)"),
    _o("drag_error", "m/s2", "Drag tracking error x1 = D - D*"),
    _o("drag_rate_estimate", "m/s3", "Observer estimate of the drag rate, D*' + xh2"),
    _o("drag_error_estimate", "m/s2", "Observer state xh1 (estimate of x1)"),
    _o("drag_rate_error_estimate", "m/s3", "Observer state xh2 (estimate of x2 = D' - D*')"),
    _o("drag_rate_used", "m/s3", "Drag rate the law used: the estimate or the measurement"),
    _o("range_scale", "1", "Range-update scale k of the reference drag (1 without the update)"),
    _o("specific_energy", "m2/s2", "Specific energy E = V^2/2 - mu/r of the navigated state"),
    _o("target_offset", "m", "Lateral error delta = r0 asin(t . n): the target's distance from "
       "the velocity plane, positive to the left (from the longitude, latitude and heading "
       "inputs; about 0 when they are left at their start values)"),
    _o("lateral_corridor", "m", "Half-width d(V) of the lateral logic's corridor at this "
       "sample's velocity"),
    _o("bank_reversals", "", "Bank reversals of the lateral logic so far (0 with lateral off)",
       kind="Integer"),
)

# What needs each variable (docs/interface.md says it for every one). A replacement FMU must
# have the "loop" variables the connected FMUs use; a missing "summary" variable is derived
# when it can be (see DERIVATIONS); a missing "diagnostic" is a note, never an error.
TIERS = {
    "loop": "the loop",
    "summary": "the summary",
    "diagnostic": "diagnostics",
    "parameter": "a study that sets it",
}
_PLANT_TIERS = {
    "bank_angle": "loop", "termination": "loop",
    "drag_accel": "loop", "lift_accel": "loop", "velocity": "loop",
    "flight_path_angle": "loop", "radius": "loop", "drag_rate": "loop",
    "altitude": "summary", "downrange": "summary",
}
_GUIDANCE_TIERS = {"bank_angle": "loop", "drag_accel": "loop", "lift_accel": "loop",
                   "velocity": "loop", "flight_path_angle": "loop", "radius": "loop",
                   "drag_rate": "loop"}
# How the summary gets a plant output the FMU does not give (from other plant outputs and
# parameters, in contract names and units).
DERIVATIONS = {
    "altitude": "radius - planet_radius",
    "downrange": "from longitude and latitude along the entry great circle through "
                 "(initial_longitude, initial_latitude) with initial_heading, radius planet_radius",
    "crossrange": "from longitude and latitude, as downrange",
    "state_time": "the communication time",
}


def tier_of(var: Variable, role: str) -> str:
    """loop | summary | diagnostic | parameter: what needs this variable of the role."""
    if var.tier:
        return var.tier
    if var.causality == "parameter":
        return "parameter"
    table = _PLANT_TIERS if role == "plant" else _GUIDANCE_TIERS
    return table.get(var.name, "diagnostic")


# The closed loop: (source component, output) -> (destination component, input).
LOOP_CONNECTIONS = (
    ("plant", "drag_accel", "controller", "drag_accel"),
    ("plant", "lift_accel", "controller", "lift_accel"),
    ("plant", "velocity", "controller", "velocity"),
    ("plant", "flight_path_angle", "controller", "flight_path_angle"),
    ("plant", "radius", "controller", "radius"),
    ("plant", "drag_rate", "controller", "drag_rate"),
    ("plant", "downrange", "controller", "downrange"),  # optional input (range_update)
    ("plant", "longitude", "controller", "longitude"),  # optional inputs (lateral)
    ("plant", "latitude", "controller", "latitude"),
    ("plant", "heading", "controller", "heading"),
    ("controller", "bank_angle", "plant", "bank_angle"),
)

# Guidance inputs DragGuidance reads only in a mode: input -> (its parameter, the value that
# turns the mode on). A plant that lacks one is refused only when the mode is on.
READ_WHEN = {
    "drag_rate": ("drag_rate_source", "measured"),
    "downrange": ("range_update", True),
    "longitude": ("lateral", True),
    "latitude": ("lateral", True),
    "heading": ("lateral", True),
}

# Plant outputs a guidance input may be fed by (any of them, through a controller mapping).
PLANT_SIGNALS = tuple(v.name for v in PLANT_VARIABLES if v.causality == "output")

# Unit name -> exponents of the SI base units (kg, m, s, rad) for modelDescription.xml.
UNITS = {
    "1": {},
    "s": {"s": 1},
    "m": {"m": 1},
    "m2": {"m": 2},
    "m/s": {"m": 1, "s": -1},
    "m/s2": {"m": 1, "s": -2},
    "m/s3": {"m": 1, "s": -3},
    "m/s4": {"m": 1, "s": -4},
    "kg": {"kg": 1},
    "kg/m2": {"kg": 1, "m": -2},
    "kg/m3": {"kg": 1, "m": -3},
    "m3/s2": {"m": 3, "s": -2},
    "m2/s2": {"m": 2, "s": -2},
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
    "rad/s2": {"rad": 1, "s": -2},
}

DRAG_RATE_SOURCES = ("observer", "measured")
INDEXINGS = ("time", "energy")
