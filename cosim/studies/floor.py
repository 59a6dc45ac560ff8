"""The physical floor of a dispersed entry: what no bank-magnitude guidance can beat.

For one set of plant parameters (one Monte Carlo draw) the plant FMU alone is flown to its
end with a constant bank command, full lift up (sigma = 0) and full lift down
(sigma = pi), through the master with a constant source feeding the plant's bank_angle
input. Nothing here knows how the plant is built: any FMU with the plant contract of
docs/interface.md works (ours, the native C plant, a third party's).

With the downrange at the trigger D_up (sigma = 0) and D_down (sigma = pi), the reachable
downrange is taken as the interval [D_down, D_up] (range grows monotonically with the
vertical lift), and the floor of the downrange error is the signed distance of the target
to it:

  floor = D_up - target    if target > D_up   (the vehicle cannot fly far enough: short)
          D_down - target  if target < D_down (it cannot stop short enough: long)
          0                otherwise.

A full-lift-down flight that ends at the ground before the trigger has no D_down: the
target is then never "too long" for it (the vehicle can always come down earlier), and that
end of the interval is open ("ground" in runs.csv). Likewise a full-lift-up flight that
skips out, or is still gliding at the stop time (a high-L/D draw: thousands of km), has no
D_up: the vehicle can fly as far as it likes ("skip-out", "stop-time").

Altitude floor under drag tracking: a guidance that meets the reference drag D*_f at the
trigger velocity V_f ends at the altitude where this vehicle's drag at V_f is D*_f. For an
exponential atmosphere with scale height h_s (the guidance's model) and D proportional
to rho at fixed velocity, from the trigger state of the full-lift-up flight
(altitude h_up, drag D_up at V_f):

  h_floor = h_up + h_s ln(D_up / D*_f),   altitude floor = h_floor - target altitude.

(For our plant this is h_s ln(density_factor cd_factor / mass_factor) off the nominal
end; the two constant-bank flights give the same value to the trigger location's accuracy.)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

from ..components.constant import ConstantSource
from ..errors import ConfigurationError, CosimulationError
from ..components.factory import open_component
from ..master.algorithm import Connection, Master, Settings
from ..system.description import SystemDescription
from ..system.description import settings_for
from ..entry import fly as flight
from ..entry.summary import derive, termination_label
from ..entry.system import ground_limit
from ..system.description import translate_parameters
import numpy as np
from dataclasses import replace

FULL_UP = 0.0
FULL_DOWN = math.pi
# The floor flights need no guidance computer: the plant's own integrator (max_step) sets
# their accuracy, so a long communication step only saves FMI calls. Our plant agrees with
# a tight solve_ivp to ~1e-6 m for communication steps from 0.01 s to 10 s.
FLOOR_COMM_STEP = 1.0  # [s]
FLOOR_COLUMNS = ("floor_km", "floor_reachable", "full_up_error_km", "full_down_error_km",
                 "altitude_floor_km")


@dataclass(frozen=True)
class ConstantBankEnd:
    """End of one constant-bank flight: termination code (1 trigger, 2 ground, 3 skip-out,
    0 none), downrange [m], altitude [m], drag [m/s^2], velocity [m/s]."""

    termination: int
    downrange: float
    altitude: float
    drag: float
    velocity: float


class FloorFlyer:
    """The plant FMU with a constant bank source, opened once and reused for every draw."""

    def __init__(self, plant_fmu: str | Path, comm_step: float = FLOOR_COMM_STEP,
                 stop_time: float = 1000.0):
        self.plant = open_component("plant", plant_fmu)
        self.source = ConstantSource("command", {"bank_angle": 0.0})
        self.master = Master([self.source, self.plant],
                             [Connection("command", "bank_angle", "plant", "bank_angle")])
        self.settings = Settings(comm_step=comm_step, stop_time=stop_time,
                                 stop_signal=("plant", "termination"))

    def fly(self, bank_angle: float, plant_parameters: Mapping[str, object]) -> ConstantBankEnd:
        """Fly the plant with sigma = bank_angle [rad] held from entry to its end."""
        params = {"command": {"bank_angle": bank_angle}, "plant": dict(plant_parameters)}
        result = self.master.run(self.settings, params)
        code = int(result.final("plant.termination"))
        drag_key = ("plant.drag_accel_true" if "plant.drag_accel_true" in result.columns
                    else "plant.drag_accel")
        return ConstantBankEnd(code, result.final("plant.downrange"),
                               result.final("plant.altitude"), result.final(drag_key),
                               result.final("plant.velocity"))

    def close(self) -> None:
        self.master.close()


class SystemFloorFlyer(FloorFlyer):
    """The floor flights of a system's plant, whatever its names, units and stop signal: the
    constant command enters where the guidance's does (the system's own connection, with
    its transformation), the plant's outputs are read through the system's aliases and
    derivations (docs/interface.md), and the end is what the system's stop signal or
    condition says. Our own loop is the identity case."""

    def __init__(self, system, exp, comm_step: float = FLOOR_COMM_STEP):


        bank = [c for c in system.connections
                if c.destination == "plant" and c.source == "controller"]
        if len(bank) != 1:
            raise ConfigurationError(
                f"the floor flights need the one command the guidance sends the plant; this "
                f"system has {len(bank)} connections from controller to plant")
        conn = bank[0]
        alias = system.alias("controller", "bank_angle")
        self._to_command = alias.to_fmu if alias is not None else float
        self._command = conn.output
        self.exp = exp
        self.bindings = dict(system.parameters.get("plant", {}))
        stop = system.stop_condition
        self.system = SystemDescription(
            name=f"{system.name}-floor", components=[("plant", system.fmu("plant"))],
            connections=[], aliases=[a for a in system.aliases if a.component == "plant"],
            stop_signal=system.stop_signal if (system.stop_signal or ("",))[0] == "plant"
            else None,
            stop_condition=stop if stop is not None and stop.component == "plant" else None)
        self.plant = open_component("plant", system.fmu("plant"),
                                    solver=exp.solver() if hasattr(exp, "solver") else None,
                                    interface=system.interfaces.get("plant", "auto"))
        self.source = ConstantSource("controller", {conn.output: 0.0})
        self.master = Master([self.source, self.plant], [replace(conn)], system=self.system)
        self.comm_step = comm_step
        self._have = {"plant": set(self.plant.variables)}
        self._given = None  # (the last draw's plant parameters, their FMU names and units)
        self.use(exp)

    def use(self, exp) -> "SystemFloorFlyer":
        """Fly the next draws as this experiment says: its stop time, and the parameters the
        end's derivation and termination read (e.g. the draw's trigger velocity)."""

        self.exp = exp
        # a plant without a ground event of its own ends at the ground all the same
        self.settings = replace(settings_for(self.system, self.comm_step,
                                             stop_time=exp.stop_time),
                                limit=ground_limit(self.system, self.plant.variables))
        return self

    def fly(self, bank_angle: float, plant_parameters: Mapping[str, object]) -> ConstantBankEnd:

        # a draw's two flights (floor_row) translate its parameters once
        values = dict(plant_parameters)
        if self._given is None or self._given[0] != values:
            self._given = (values, translate_parameters(self.system, {"plant": values},
                                                        self._have))
        given = self._given[1]
        params = {"controller": {self._command: self._to_command(bank_angle)},
                  "plant": {**self.bindings, **given.get("plant", {})}}
        result = flight.finish(self.master.run(self.settings, params), self.master)
        derive(result, self.exp, self.master)
        label = termination_label(result, self.exp, self.master,
                                     result.metadata.get("stop", {}))
        code = {"velocity-trigger": 1, "ground-impact": 2, "skip-out": 3}.get(label, 0)
        col = result.columns
        drag_key = "plant.drag_accel_true" if "plant.drag_accel_true" in col else "plant.drag_accel"
        return ConstantBankEnd(code, result.final("plant.downrange"),
                               result.final("plant.altitude"), result.final(drag_key),
                               result.final("plant.velocity"))


def downrange_floor(target: float, up: float | None, down: float | None) -> float:
    """Signed distance [m] of target to the reachable interval [down, up] (0 inside);
    down None: no lower end (the full-lift-down flight ends before the trigger); up None:
    no upper end (the full-lift-up flight skips out)."""
    if up is not None and target > up:
        return up - target
    if down is not None and target < down:
        return down - target
    return 0.0


def altitude_floor(end: ConstantBankEnd, reference_final_drag: float, scale_height: float,
                   target_altitude: float) -> float:
    """Altitude error [m] of a perfect drag tracker: h_end + h_s ln(D_end / D*_f) - target."""
    return end.altitude + scale_height * math.log(end.drag / reference_final_drag) - target_altitude


def floor_row(flyer: FloorFlyer, plant_parameters: Mapping[str, object], target_downrange: float,
              target_altitude: float, reference_final_drag: float,
              scale_height: float) -> dict:
    """The floor columns (FLOOR_COLUMNS) for one draw, in km; blank strings for what the
    flights cannot give (e.g. no trigger on full lift up)."""
    try:
        up = flyer.fly(FULL_UP, plant_parameters)
        down = flyer.fly(FULL_DOWN, plant_parameters)
    except CosimulationError as err:
        return {k: "" for k in FLOOR_COLUMNS} | {"floor_reachable": f"failed: {err}"[:200]}
    row = {k: "" for k in FLOOR_COLUMNS}
    ends = {"up": up, "down": down}
    at_trigger = {k: e.downrange if e.termination == 1 else None for k, e in ends.items()}
    if up.termination not in (0, 1, 3) or down.termination not in (1, 2):
        return row  # neither the trigger nor the open end expected on that side
    fl = downrange_floor(target_downrange, at_trigger["up"], at_trigger["down"])
    row["floor_km"] = fl / 1e3
    row["floor_reachable"] = int(fl == 0.0)
    labels = {0: "stop-time", 2: "ground", 3: "skip-out"}
    for k, e in ends.items():
        row[f"full_{k}_error_km"] = ((e.downrange - target_downrange) / 1e3
                                     if e.termination == 1 else labels[e.termination])
    end = up if up.termination == 1 else down
    if end.termination == 1:
        row["altitude_floor_km"] = altitude_floor(end, reference_final_drag, scale_height,
                                                  target_altitude) / 1e3
    return row


def floor_statistics(rows: Sequence[Mapping[str, object]]) -> dict:
    """The campaign's floor: std and max |.| of the downrange floor [km], how many draws
    cannot reach the target, and the altitude floor's std / max |.| [km]."""

    fl = np.array([float(r["floor_km"]) for r in rows if r.get("floor_km", "") != ""])
    alt = np.array([float(r["altitude_floor_km"]) for r in rows
                    if r.get("altitude_floor_km", "") != ""])
    if len(fl) == 0:
        return {"count": 0}
    return {
        "count": int(len(fl)),
        "downrange_floor_std_km": float(fl.std(ddof=1)) if len(fl) > 1 else 0.0,
        "downrange_floor_rms_km": float(np.sqrt(np.mean(fl * fl))),
        "downrange_floor_max_abs_km": float(np.abs(fl).max()),
        "unreachable": int(np.sum(fl != 0.0)),
        "unreachable_short": int(np.sum(fl < 0.0)),
        "unreachable_long": int(np.sum(fl > 0.0)),
        "altitude_floor_std_km": float(alt.std(ddof=1)) if len(alt) > 1 else 0.0,
        "altitude_floor_max_abs_km": float(np.abs(alt).max()) if len(alt) else None,
    }


__all__ = ["ConstantBankEnd", "ConstantSource", "FLOOR_COLUMNS", "FloorFlyer", "SystemFloorFlyer",
           "altitude_floor",
           "downrange_floor", "floor_row", "floor_statistics"]
