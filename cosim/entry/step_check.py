"""Does a plant's answer depend on its interface or on the communication step?

docs/interface.md asks of a plant that its results not depend on the communication step h
beyond its integrator's accuracy. Nothing in a co-simulation FMU says how it integrates (a
Modelica compiler's co-simulation target may step forward Euler inside), so the master
measures it on the contract's open loop (the plant alone, its bank input held at
OPEN_LOOP_BANK from the entry state, nominal parameters unless given) over the first
WINDOW seconds:

* an FMU with both interfaces: its co-simulation at the run's h against its own Model
  Exchange, which the master integrates (rtol 1e-8, to 1e-4 m on the whole flight,
  docs/own-fmu.md) at the same h;
* a co-simulation-only plant: the run's h against h / REFINE.

Compared at the run's communication points, in the contract's units through the mapping:
the altitude (or radius), the downrange (or the ground arc from longitude and latitude) and
the velocity. A largest difference beyond TOLERANCE is a warning with both figures and the
option that avoids it. A Model Exchange only plant has nothing to compare (its integration
is the master's own). Pure plumbing on the master: components, constant source, settings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..components.constant import ConstantSource
from ..components.factory import open_component
from ..components.model_description import version_and_interfaces
from ..errors import EntryCosimError
from ..master.algorithm import Connection, Master, Settings
from ..system.contract import resolve
from .system import mapping_of

WINDOW = 60.0  # [s] the first seconds of the open loop (through the drag's rise)
OPEN_LOOP_BANK = math.radians(50.0)  # [rad] held (the reference's bank: 54.0 to 47.7 deg)
REFINE = 10  # a co-simulation-only plant's finer step: h / REFINE
# [m] for altitude and downrange, [m/s] for velocity: the largest difference at the
# communication points of the window. Our own pairs stay below 1e-3 of these (measured).
TOLERANCE = {"altitude": 1.0, "downrange": 1.0, "velocity": 0.01}
UNITS = {"altitude": "m", "downrange": "m", "velocity": "m/s"}

__all__ = ["OPEN_LOOP_BANK", "REFINE", "TOLERANCE", "WINDOW", "StepCheck", "check_plant",
           "run_warning"]


@dataclass
class StepCheck:
    """What was compared (a against b) and how far apart they came."""

    fmu: str
    kind: str  # "interface" (co-simulation vs Model Exchange) or "step" (h vs h / REFINE)
    a: str  # e.g. "co-simulation at h = 0.1 s"
    b: str
    differences: dict[str, float] = field(default_factory=dict)  # quantity -> largest |a - b|
    window: float = WINDOW
    problem: str | None = None  # why it could not be compared

    @property
    def worst(self) -> tuple[str, float] | None:
        """(quantity, difference / tolerance) of the largest relative difference."""
        if not self.differences:
            return None
        q = max(self.differences, key=lambda k: self.differences[k] / TOLERANCE[k])
        return q, self.differences[q] / TOLERANCE[q]

    @property
    def depends(self) -> bool:
        w = self.worst
        return w is not None and w[1] > 1.0

    def _figures(self) -> str:
        return ", ".join(f"{q} {d:.3g} {UNITS[q]} (tolerance {TOLERANCE[q]:g})"
                         for q, d in self.differences.items())

    def line(self) -> str:
        """One line: the warning when it depends, else what agreed."""
        head = (f"plant FMU {self.fmu}: over the first {self.window:g} s of the contract's "
                f"open loop (bank {math.degrees(OPEN_LOOP_BANK):g} deg), {self.a} against "
                f"{self.b}")
        if self.problem:
            return f"{head}: not compared ({self.problem})"
        if not self.depends:
            return f"{head} agree: {self._figures()}"
        fix = ("fly its Model Exchange interface, not the co-simulation `run` takes by "
               "default (--plant-interface model-exchange: the master integrates it)"
               if self.kind == "interface" else
               "fly a smaller --comm-step (its answer moves with h: its own integrator is "
               "coarser than the contract asks)")
        return f"{head} differ by {self._figures()}: its answer depends on the " + (
            "interface" if self.kind == "interface" else "communication step") + f"; {fix}"


def _fly(path, interface, h, mapping, parameters, solver):
    """The open loop of one interface at step h: {quantity: values}, time."""
    bank = mapping.variables["bank_angle"]
    comp = open_component("plant", path, solver=solver, interface=interface)
    master = Master([ConstantSource("command", {"bank": bank.gain * OPEN_LOOP_BANK
                                                + bank.offset}), comp],
                    [Connection("command", "bank", "plant", bank.name)],
                    {"plant": dict(parameters)})
    with master:
        r = master.run(Settings(comm_step=h, stop_time=WINDOW))
    return r.time, _quantities(r, mapping)


def _contract(r, mapping, key):
    m = mapping.variables.get(key)
    col = f"plant.{m.name}" if m is not None else None
    if col is None or col not in r.columns:
        return None
    return (np.asarray(r.columns[col], dtype=float) - m.offset) / m.gain


def _quantities(r, mapping) -> dict[str, np.ndarray]:
    out = {}
    alt = _contract(r, mapping, "altitude")
    if alt is None:
        alt = _contract(r, mapping, "radius")  # (the same differences as the altitude)
    if alt is not None:
        out["altitude"] = alt
    down = _contract(r, mapping, "downrange")
    if down is None:
        lon, lat = _contract(r, mapping, "longitude"), _contract(r, mapping, "latitude")
        if lon is not None and lat is not None:
            # the ground arc from the first point, on the reference sphere (Mars, r0)
            down = 3397.0e3 * np.arccos(np.clip(
                np.sin(lat[0]) * np.sin(lat) + np.cos(lat[0]) * np.cos(lat)
                * np.cos(lon - lon[0]), -1.0, 1.0))
    if down is not None:
        out["downrange"] = down
    v = _contract(r, mapping, "velocity")
    if v is not None:
        out["velocity"] = v
    return out


def check_plant(path, mapping, comm_step: float, parameters=None, solver=None) -> StepCheck | None:
    """The interface check (an FMU with both interfaces) or the step check (co-simulation
    only) of the plant at path through its resolved mapping (contract.resolve), at the run's
    communication step; None for a Model Exchange only plant. parameters: the plant's, by the
    FMU's names."""
    name = Path(path).name
    has = version_and_interfaces(path)[1]
    if "CoSimulation" not in has:
        return None
    h = float(comm_step)
    if "ModelExchange" in has:
        check = StepCheck(name, "interface", f"its co-simulation at h = {h:g} s",
                          f"its Model Exchange (integrated by the master) at h = {h:g} s")
        runs = (("co-simulation", h), ("model-exchange", h))
    else:
        check = StepCheck(name, "step", f"its co-simulation at h = {h:g} s",
                          f"its co-simulation at h = {h / REFINE:g} s")
        runs = (("co-simulation", h), ("co-simulation", h / REFINE))
    try:
        (ta, qa), (tb, qb) = (_fly(path, i, step, mapping, parameters or {}, solver)
                              for i, step in runs)
    except EntryCosimError as exc:
        check.problem = str(exc).splitlines()[0]
        return check
    n = min(ta[-1], tb[-1])
    keep = ta <= n + 1e-9
    for q in qa:
        if q in qb:
            b = np.interp(ta[keep], tb, qb[q])
            check.differences[q] = float(np.max(np.abs(qa[q][keep] - b), initial=0.0))
    if not check.differences:
        check.problem = "the plant gives none of altitude, radius, downrange, velocity"
    return check


def run_warning(exp) -> str | None:
    """For `run`: the one-line warning when the experiment's plant depends on its interface
    or on the step (or could not be compared), else None. Not for the project's own plants
    (tested against the paper's equations at every step, tests/), an SSP, or a plant whose
    Model Exchange interface was chosen."""
    if exp.ssp is not None or exp.own_fmu("plant") or exp.plant_interface == "model-exchange":
        return None
    path = exp.fmu_path("plant")
    mapping, _ = resolve(path, "plant", mapping_of(exp.plant_mapping, "plant"))
    if "bank_angle" not in mapping.variables:
        return None
    check = check_plant(path, mapping, exp.comm_step, solver=exp.solver())
    if check is None or not (check.depends or check.problem):
        return None
    return check.line()
