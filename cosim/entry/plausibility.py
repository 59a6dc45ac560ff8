"""Does a mapped plant say what the contract means? A check of the first seconds of a flight.

The contract (docs/interface.md) ties the plant's outputs together by kinematics the master
can recompute without knowing how the plant is built. Over the first WINDOW seconds of a
flight (at least three communication points), from the contract-named columns:

* altitude against radius - planet_radius (both given by the plant);
* radius's change against the integral of velocity sin(flight_path_angle) (Eq. 1a);
* velocity's change against the integral of -drag - g sin(flight_path_angle), g = mu / r^2
  (Eq. 1d, a non-rotating planet: a rotating one adds well under the tolerance here);
* lift / drag against the bounds of an entry vehicle, 0 <= L/D <= LD_MAX;
* the ground track of longitude and latitude: its length against the integral of
  velocity cos(flight_path_angle) r0 / r, its direction at the start against the heading
  (from north towards east), and the changes of the plant's downrange and crossrange against
  those the entry frame gives from it (the frame at the plant's first point and heading, or
  at initial_longitude, initial_latitude, initial_heading when it gives no heading).

A quantity that disagrees beyond its tolerance (TOLERANCES, stated in each message) is a
warning naming both variables (contract name and the FMU's) and the likely mapping fault:
longitude and latitude swapped (the track, exchanged, fits), a unit off by 1000 or 180/pi,
drag and lift exchanged. Columns the summary derived (result.metadata['derived']) are not
compared with what they were derived from. Pure numerics on the recorded rows: no FMU call.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Mapping

import numpy as np

from ..plant.geometry import EntryFrame
from .summary import contract_parameter

WINDOW = 20.0  # [s] from the first communication point
LD_MAX = 1.0  # an entry capsule's lift-to-drag ratio stays well below (ours: 0.18 x 1.3/0.7)
TOLERANCES = {
    "altitude": 2.0e3,  # [m] |h - (r - r0)|: covers a plant whose own r0 differs by 0.8 km
    "radius_rate": (0.05, 50.0),  # (relative, absolute [m]) on the change of r
    "velocity_rate": (0.10, 0.5),  # (relative to the integral of |D| + |g sin gamma|, [m/s])
    "track_length": (0.05, 1.0e3),  # (relative, absolute [m]) on the ground track's length
    "track_heading": 2.0,  # [deg], plus the heading's own change over the window
    "ranges": (0.02, 1.0e3),  # (relative to the track's length, absolute [m])
}
_DEG = 180.0 / math.pi


@dataclass(frozen=True)
class Finding:
    """One disagreement: the contract variables involved, the fault it points to, the text."""

    variables: tuple[str, ...]
    fault: str
    message: str


@dataclass
class Plausibility:
    """What the check compared (names of the checks done) and what disagreed."""

    checked: list[str] = field(default_factory=list)
    findings: list[Finding] = field(default_factory=list)
    window: tuple[float, float] = (0.0, 0.0)
    # check -> |disagreement| / tolerance (above 1: a finding), to measure the margin
    margins: dict[str, float] = field(default_factory=dict)

    def done(self, name: str, diff: float, tol: float) -> bool:
        """Record a comparison; True when it disagrees beyond its tolerance."""
        self.checked.append(name)
        self.margins[name] = abs(diff) / tol if tol > 0 else math.inf
        return abs(diff) > tol

    def warnings(self) -> list[str]:
        """One line per fault, the first finding of each (a swap seen by two checks is one;
        a swap explains what the angles' other checks found)."""
        seen, out = set(), []
        if any(f.fault == "swap" for f in self.findings):
            seen = {"downrange-frame", "crossrange-frame", "track-heading", "track-length"}
        for f in self.findings:
            if f.fault not in seen:
                seen.add(f.fault)
                out.append(f.message)
        return out

    def note(self) -> str:
        t0, t1 = self.window
        if not self.checked:
            return ("plausibility: nothing to compare (the plant's outputs give no quantity "
                    "twice)")
        head = (f"plausibility over t = {t0:g} to {t1:g} s: {len(self.checked)} check(s) "
                f"({', '.join(self.checked)})")
        n = len(self.warnings())
        return head + (f", {n} disagree" if n else ", all agree")


def _trapz(y: np.ndarray, t: np.ndarray) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


def _bearing(lon0, lat0, lon1, lat1) -> float:
    """Initial bearing [rad, from north towards east] of the great circle from 0 to 1."""
    dl = lon1 - lon0
    y = math.sin(dl) * math.cos(lat1)
    x = math.cos(lat0) * math.sin(lat1) - math.sin(lat0) * math.cos(lat1) * math.cos(dl)
    return math.atan2(y, x)


def _arc(lon0, lat0, lon1, lat1) -> float:
    """Central angle [rad] between two points (haversine)."""
    a = (math.sin(0.5 * (lat1 - lat0)) ** 2
         + math.cos(lat0) * math.cos(lat1) * math.sin(0.5 * (lon1 - lon0)) ** 2)
    return 2.0 * math.asin(min(1.0, math.sqrt(a)))


def _angle_diff(a: float, b: float) -> float:
    """|a - b| wrapped to [0, pi]."""
    return abs((a - b + math.pi) % (2.0 * math.pi) - math.pi)


def _ratio_fault(measured: float, expected: float) -> str:
    """A unit slip that a ratio points to, or ''."""
    if expected == 0.0 or measured == 0.0 or not math.isfinite(measured / expected):
        return ""
    q = abs(measured / expected)
    for factor, text in ((1.0e3, "1000 (km for m, or m for km)"),
                         (_DEG, "180/pi (degrees for radians, or radians for degrees)"),
                         (3.6, "3.6 (km/h for m/s)")):
        for f in (factor, 1.0 / factor):
            if abs(q / f - 1.0) < 0.05:
                return f" (off by a factor {text}: a unit or gain in the mapping)"
    if abs(q - 1.0) < 0.05 and measured * expected < 0:
        return " (the opposite sign: a gain of -1, or a sign convention of its own)"
    return ""


def check(time, columns: Mapping[str, np.ndarray], *, planet_radius: float, mu: float,
          initial_longitude: float = 0.0, initial_latitude: float = 0.0,
          initial_heading: float = 0.5 * math.pi, derived=(), names: Mapping[str, str] = (),
          window: float = WINDOW) -> Plausibility:
    """The plausibility of the plant columns ('plant.<contract name>', SI units) over the
    first `window` seconds. names: contract name -> the FMU's variable name (for the text);
    derived: columns the summary derived (not compared with their sources)."""
    t = np.asarray(time, dtype=float)
    names = dict(names)
    derived = set(derived)
    n = len(t)
    if n < 3:
        return Plausibility()
    k = int(np.searchsorted(t, t[0] + window, side="right"))
    k = min(n, max(k, 3))
    col = {}
    for key, y in columns.items():
        if key.startswith("plant.") and key not in derived:
            y = np.asarray(y, dtype=float)
            if len(y) == n and y.dtype.kind == "f":
                col[key[len("plant."):]] = y
    if "state_time" in col:  # only rows whose state is at the communication time
        st = col["state_time"]
        ok = np.abs(st[:k] - t[:k]) <= 1e-9 * np.maximum(1.0, np.abs(t[:k]))
        k = int(np.argmin(ok)) if not ok.all() else k
        if k < 3:
            return Plausibility()
    tw = t[:k]
    c = {name: y[:k] for name, y in col.items() if np.all(np.isfinite(y[:k]))}
    out = Plausibility(window=(float(tw[0]), float(tw[-1])))

    def said(name: str) -> str:
        fmu = names.get(name)
        return f"{name} ({fmu!r})" if fmu and fmu != name else name

    def find(variables, fault, text):
        out.findings.append(Finding(tuple(variables), fault, "plant plausibility: " + text))

    r0 = float(planet_radius)
    r = c.get("radius")
    if r is None and "altitude" in c:
        r = c["altitude"] + r0
    if "altitude" in c and "radius" in c:
        d = c["altitude"] - (c["radius"] - r0)
        i = int(np.argmax(np.abs(d)))
        tol = TOLERANCES["altitude"]
        if out.done("altitude vs radius", d[i], tol):
            h, hr = c["altitude"][i], c["radius"][i] - r0
            find(("altitude", "radius"), "altitude-radius",
                 f"{said('altitude')} = {h / 1e3:.6g} km but {said('radius')} - planet_radius "
                 f"= {hr / 1e3:.6g} km at t = {tw[i]:g} s (tolerance {tol / 1e3:g} km)"
                 + (_ratio_fault(h, hr) or ": a gain or offset of one of them, or an FMU "
                    f"whose planet radius is not planet_radius = {r0:g} m"))
    if r is not None and {"velocity", "flight_path_angle"} <= set(c):
        v, g = c["velocity"], c["flight_path_angle"]
        rel, ab = TOLERANCES["radius_rate"]
        dr, dr_exp = float(r[-1] - r[0]), _trapz(v * np.sin(g), tw)
        if out.done("radius vs velocity sin(flight_path_angle)", dr - dr_exp,
                    rel * abs(dr_exp) + ab):
            src = "radius" if "radius" in c else "altitude"
            find((src, "flight_path_angle"), "radius-rate",
                 f"{said(src)} changes by {dr / 1e3:.6g} km over t = {tw[0]:g} to {tw[-1]:g} s, "
                 f"{said('velocity')} sin({said('flight_path_angle')}) integrates to "
                 f"{dr_exp / 1e3:.6g} km (tolerance {rel:.0%} + {ab:g} m)"
                 + (_ratio_fault(dr, dr_exp) or ": flight_path_angle's unit or sign, or "
                    f"{src}'s unit"))
        drag = c.get("drag_accel_true", c.get("drag_accel"))
        if drag is not None:
            grav = c["gravity"] if "gravity" in c else mu / (r * r)
            rate = -drag - grav * np.sin(g)
            dv, dv_exp = float(v[-1] - v[0]), _trapz(rate, tw)
            rel, ab = TOLERANCES["velocity_rate"]
            tol = rel * _trapz(np.abs(drag) + np.abs(grav * np.sin(g)), tw) + ab
            if out.done("velocity vs -drag - g sin(flight_path_angle)", dv - dv_exp, tol):
                dname = "drag_accel_true" if "drag_accel_true" in c else "drag_accel"
                find(("velocity", dname), "velocity-rate",
                     f"{said('velocity')} changes by {dv:+.6g} m/s over t = {tw[0]:g} to "
                     f"{tw[-1]:g} s, -{said(dname)} - g sin({said('flight_path_angle')}) "
                     f"integrates to {dv_exp:+.6g} m/s (tolerance {tol:.3g} m/s)"
                     + (_ratio_fault(dv, dv_exp) or ": velocity's unit, the drag's unit, or "
                        "flight_path_angle's sign"))
    if "drag_accel" in c and "lift_accel" in c:
        d, lift = c["drag_accel"], c["lift_accel"]
        use = np.abs(d) > 0.0
        if use.any():
            ld = float(np.median(lift[use] / d[use]))
            # margin: distance from the middle of [0, LD_MAX] over half its width
            if out.done("lift/drag bounds", ld - 0.5 * LD_MAX, 0.5 * LD_MAX):
                fault = (": drag_accel and lift_accel exchanged in the mapping?" if ld > LD_MAX
                         else ": a sign of its own on one of them (gain -1)?")
                find(("drag_accel", "lift_accel"), "lift-drag",
                     f"{said('lift_accel')} / {said('drag_accel')} = {ld:.4g} over t = "
                     f"{tw[0]:g} to {tw[-1]:g} s, outside an entry vehicle's 0 to {LD_MAX:g}"
                     + fault)
    if {"longitude", "latitude"} <= set(c):
        _track(c, tw, r0, r, initial_longitude, initial_latitude, initial_heading, out,
               said, find)
    return out


def _track(c, tw, r0, r, lon_init, lat_init, chi_init, out, said, find):
    lon, lat = c["longitude"], c["latitude"]
    sigma = _arc(lon[0], lat[0], lon[-1], lat[-1])
    if not sigma > 0.0:
        return
    both = f"{said('longitude')} and {said('latitude')}"
    swapped_fault = (f"{both} look swapped in the mapping (exchange their FMU names; "
                     "check the FMU's descriptions)")
    length = r0 * sigma
    if {"velocity", "flight_path_angle"} <= set(c) and r is not None:
        exp = _trapz(c["velocity"] * np.cos(c["flight_path_angle"]) * r0 / r, tw)
        rel, ab = TOLERANCES["track_length"]
        if out.done("track length vs velocity cos(flight_path_angle)", length - exp,
                    rel * abs(exp) + ab):
            find(("longitude", "latitude", "velocity"), "track-length",
                 f"{both} give a ground track of {length / 1e3:.6g} km over t = {tw[0]:g} to "
                 f"{tw[-1]:g} s, {said('velocity')} cos({said('flight_path_angle')}) "
                 f"{exp / 1e3:.6g} km (tolerance {rel:.0%} + {ab / 1e3:g} km)"
                 + (_ratio_fault(length, exp) or ": the angles' unit, or velocity's"))
    if "heading" in c:
        chi = c["heading"]
        track = _bearing(lon[0], lat[0], lon[-1], lat[-1])
        turn = float(np.max(chi) - np.min(chi))
        tol = math.radians(TOLERANCES["track_heading"]) + turn
        if out.done("track direction vs heading", _angle_diff(track, chi[0]), tol):
            exchanged = _bearing(lat[0], lon[0], lat[-1], lon[-1])
            text = (f"the ground track of {both} heads {track * _DEG:.4g} deg from north "
                    f"over t = {tw[0]:g} to {tw[-1]:g} s, {said('heading')} says "
                    f"{chi[0] * _DEG:.4g} deg (tolerance {tol * _DEG:.3g} deg)")
            if _angle_diff(exchanged, chi[0]) <= tol:
                find(("longitude", "latitude"), "swap",
                     f"{swapped_fault}: {text}; exchanged, they head {exchanged * _DEG:.4g} deg")
            elif _angle_diff(track, chi[0] / _DEG) <= tol:
                find(("heading",), "heading-unit",
                     f"{text}: heading in degrees, not radians (a gain of 180/pi)?")
            else:
                find(("heading", "longitude", "latitude"), "track-heading",
                     f"{text}: heading not measured from north towards east, or longitude/"
                     "latitude mapped to other angles")
    given = [name for name in ("downrange", "crossrange") if name in c]
    if given:
        # the entry frame at the plant's own first point and heading where it gives one (a
        # plant may fly its own fixed entry), else at the run's initial_* parameters
        frame = (EntryFrame(lon[0], lat[0], c["heading"][0], r0) if "heading" in c
                 else EntryFrame(lon_init, lat_init, chi_init, r0))
        mine = np.array([frame.ranges(a, b) for a, b in zip(lon, lat)])
        rel, ab = TOLERANCES["ranges"]
        tol = rel * length + ab
        for j, name in enumerate(("downrange", "crossrange")):
            if name not in c:
                continue
            y = c[name] - c[name][0]  # from the first point: an offset of its own aside
            mine[:, j] -= mine[0, j]
            i = int(np.argmax(np.abs(y - mine[:, j])))
            if not out.done(f"{name} vs the entry frame", y[i] - mine[i, j], tol):
                continue
            text = (f"{said(name)} = {y[i] / 1e3:.6g} km at t = {tw[i]:g} s, {both} with the "
                    f"entry frame give "
                    f"{mine[i, j] / 1e3:.6g} km (tolerance {tol / 1e3:.3g} km)")
            other = np.array([frame.ranges(b, a) for a, b in zip(lon, lat)])
            other[:, j] -= other[0, j]
            # a swap only where the exchanged angles move that way and fit (not a column
            # near 0 that anything near 0 fits)
            if np.max(np.abs(y - other[:, j])) <= tol < np.max(np.abs(other[:, j])):
                find(("longitude", "latitude"), "swap",
                     f"{swapped_fault}: {text}; exchanged, they give {other[i, j] / 1e3:.6g} km")
            else:
                find((name, "longitude", "latitude"), f"{name}-frame",
                     f"{text}" + (_ratio_fault(y[i], mine[i, j]) or
                                  f": {name}'s unit, or not measured along the entry great "
                                  "circle"))


PARAMETERS = ("planet_radius", "mu", "initial_longitude", "initial_latitude", "initial_heading")


def of_run(result, exp, master=None) -> Plausibility:
    """The check of a finished flight (fly.finish and summary.derive done): its contract
    columns, this run's contract parameters, the FMU's names from the system's aliases."""
    system = getattr(master, "system", None)
    names = {a.name: a.variable for a in getattr(system, "aliases", ()) if a.component == "plant"}
    kw = {name: contract_parameter(exp, master, name) for name in PARAMETERS}
    return check(result.time, result.columns, derived=result.metadata.get("derived", {}),
                 names=names, **kw)


__all__ = ["Finding", "LD_MAX", "PARAMETERS", "Plausibility", "TOLERANCES", "WINDOW", "check",
           "of_run"]
