"""Design of the reference trajectory (offline; not shipped in the guidance FMU).

The reference is the nominal plant flown with a bank angle linear in velocity,

  sigma(V) = sigma0 + (sigmaf - sigma0) (V0 - V) / (V0 - Vf),   Vf = trigger velocity,

with (sigma0, sigmaf) solved so that at V = Vf the altitude is the target altitude and the
downrange the target downrange (Table 1: 10 km and 723.32 km = r0 * 12.2 deg). The flight is
integrated continuously (DOP853, rtol 1e-12) with a terminal event at V = Vf, then sampled on
a uniform grid of about `sample_step` seconds with D*, D*' (plant drag rate) and
D*'' = f + g0 cos(sigma) (the guidance's drag dynamics, exact for the nominal plant), and
the energy index of each node: E = V^2/2 - mu/r, dD*/dE = D*'/E' and
d2D*/dE2 = (D*'' E' - D*' E'')/E'^3 with E' = -D V (see controller/modes.py).

This module imports the plant; the guidance FMU ships only the table it writes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..plant import Coefficients, EntryFrame, PlantParameters, aerodynamics, derivatives, drag_rate

from .guidance import GuidanceModel, drag_dynamics
from .reference import DATA_FILE, ReferenceProfile, write_table

DEG = math.pi / 180.0


@dataclass(frozen=True)
class ReferenceTargets:
    """Where the reference must end: altitude [m] and downrange [m] at the velocity trigger."""

    altitude: float = 10.0e3
    downrange: float = 3397.0e3 * 12.2 * DEG


def linear_bank(v: float, sigma0: float, sigmaf: float, p: PlantParameters) -> float:
    """sigma(V) [rad], linear in velocity from sigma0 at V0 to sigmaf at the trigger."""
    frac = (p.initial_velocity - v) / (p.initial_velocity - p.trigger_velocity)
    return sigma0 + (sigmaf - sigma0) * frac


def fly_linear_bank(sigma0: float, sigmaf: float, p: PlantParameters, rtol: float = 1e-12):
    """Continuous flight with sigma(V); returns the solve_ivp solution (dense, event at Vf)."""
    c = Coefficients(p)
    x0 = [p.planet_radius + p.initial_altitude, p.initial_longitude, p.initial_latitude,
          p.initial_velocity, p.initial_flight_path_angle, p.initial_heading]

    def rhs(t, x):
        return derivatives(t, x, linear_bank(x[3], sigma0, sigmaf, p), c)

    def trigger(t, x):
        return x[3] - p.trigger_velocity

    def ground(t, x):
        return x[0] - p.planet_radius

    trigger.terminal = ground.terminal = True
    trigger.direction = ground.direction = -1
    from scipy.integrate import solve_ivp  # start-up: scipy.integrate is 0.4 s of the CLI's

    sol = solve_ivp(rhs, (0.0, 2000.0), x0, method="DOP853", rtol=rtol, atol=1e-9,
                    events=(trigger, ground), dense_output=True)
    if sol.status != 1 or len(sol.t_events[0]) != 1:
        raise RuntimeError(
            f"reference flight with sigma0={sigma0 / DEG:.3f} deg, sigmaf={sigmaf / DEG:.3f} deg"
            " did not reach the velocity trigger"
        )
    return sol


def end_errors(sigma0, sigmaf, p: PlantParameters, targets: ReferenceTargets):
    """(altitude error, downrange error) [m] at the trigger for the linear bank profile."""
    sol = fly_linear_bank(sigma0, sigmaf, p)
    xf = sol.y_events[0][0]
    frame = EntryFrame(p.initial_longitude, p.initial_latitude, p.initial_heading, p.planet_radius)
    downrange, _ = frame.ranges(xf[1], xf[2])
    return xf[0] - p.planet_radius - targets.altitude, downrange - targets.downrange


class ReferenceDesignError(RuntimeError):
    """The reference design found no bank profile that meets the targets."""


# Stopping rule of design(): both end errors (altitude and downrange at the trigger) below
# END_TOLERANCE. The end errors carry the integrator's noise (DOP853 at rtol 1e-12 with a
# located terminal event): about 1e-6 m, three orders below the tolerance, so whether the
# iteration stops does not depend on the last bits of one machine's arithmetic.
END_TOLERANCE = 1.0e-3  # [m]
MAX_ITERATIONS = 12
FD_STEP = 1.0e-6  # [rad] forward-difference step of the Jacobian (end errors ~1.5e5 m/rad)


def design(p: PlantParameters = PlantParameters(), targets: ReferenceTargets = ReferenceTargets(),
           guess_deg=(54.0, 47.7), tolerance: float = END_TOLERANCE,
           max_iterations: int = MAX_ITERATIONS):
    """Solve for (sigma0, sigmaf) [rad]; returns them and the continuous solution.

    Newton's method on the two end errors [m], with a forward-difference Jacobian at every
    iterate and the step halved while it does not reduce the larger error; it stops when
    both end errors are below `tolerance` [m] and raises ReferenceDesignError (naming the
    targets and the last end errors) if that has not happened within `max_iterations`.
    """
    s = np.array(guess_deg, dtype=float) * DEG
    err = np.array(end_errors(s[0], s[1], p, targets))
    for _ in range(max_iterations):
        if np.max(np.abs(err)) < tolerance:
            return float(s[0]), float(s[1]), fly_linear_bank(s[0], s[1], p)
        jac = np.empty((2, 2))
        for j in range(2):
            ds = np.zeros(2)
            ds[j] = FD_STEP
            jac[:, j] = (np.array(end_errors(*(s + ds), p, targets)) - err) / FD_STEP
        step = np.linalg.solve(jac, -err)
        for _halving in range(8):
            trial = s + step
            try:
                trial_err = np.array(end_errors(trial[0], trial[1], p, targets))
            except RuntimeError:  # that profile did not reach the trigger: a shorter step
                trial_err = None
            if trial_err is not None and np.max(np.abs(trial_err)) < np.max(np.abs(err)):
                break
            step = step / 2.0
        else:
            break
        s, err = trial, trial_err
    if np.max(np.abs(err)) < tolerance:
        return float(s[0]), float(s[1]), fly_linear_bank(s[0], s[1], p)
    raise ReferenceDesignError(
        f"reference design did not converge in {max_iterations} Newton iterations: targets "
        f"altitude {targets.altitude:.3f} m and downrange {targets.downrange:.3f} m at "
        f"V = {p.trigger_velocity:g} m/s; last end errors {err[0]:.4g} m (altitude), "
        f"{err[1]:.4g} m (downrange) at sigma0 = {s[0] / DEG:.6f} deg, "
        f"sigmaf = {s[1] / DEG:.6f} deg; tolerance {tolerance:g} m")


def sample(sigma0, sigmaf, sol, p: PlantParameters, sample_step: float = 0.1):
    """The reference table (columns of reference.COLUMNS) on a uniform grid ending at t_f."""
    t_final = float(sol.t_events[0][0])
    n = max(1, math.ceil(t_final / sample_step))
    times = np.linspace(0.0, t_final, n + 1)
    states = sol.sol(times)
    states[:, -1] = sol.y_events[0][0]
    c = Coefficients(p)
    model = GuidanceModel(scale_height=p.scale_height, mu=p.mu)
    frame = EntryFrame(p.initial_longitude, p.initial_latitude, p.initial_heading, p.planet_radius)
    rows = []
    for t, x in zip(times, states.T):
        r, lon, lat, v, gamma, _chi = x
        _rho, drag, lift, _g = aerodynamics(r, v, c)
        sigma = linear_bank(v, sigma0, sigmaf, p)
        f, g0 = drag_dynamics(drag, lift, v, gamma, r, model)
        downrange, crossrange = frame.ranges(lon, lat)
        d_dot, d_ddot = drag_rate(x, c), f + g0 * math.cos(sigma)
        # energy index: E' = -D V, E'' = -(D' V - D (D + g sin gamma)) (controller/modes.py)
        e_dot = -drag * v
        e_ddot = -(d_dot * v - drag * (drag + p.mu / (r * r) * math.sin(gamma)))
        rows.append((t, drag, d_dot, d_ddot, r - p.planet_radius, v, gamma, downrange,
                     crossrange, sigma, 0.5 * v * v - p.mu / r, d_dot / e_dot,
                     (d_ddot * e_dot - d_dot * e_ddot) / e_dot**3))
    return np.array(rows)


def make_reference(path=DATA_FILE, sample_step: float = 0.1) -> ReferenceProfile:
    """Design the reference, write it to path and return it."""
    p = PlantParameters()
    targets = ReferenceTargets()
    sigma0, sigmaf, sol = design(p, targets)
    table = sample(sigma0, sigmaf, sol, p, sample_step)
    alt_err, dr_err = end_errors(sigma0, sigmaf, p, targets)
    meta = {
        "description": "Reference trajectory for drag-tracking guidance (nominal Mars entry)",
        "made_by": "entry-cosim reference (controller/reference_design.py)",
        "bank_law": "sigma(V) = sigma0 + (sigmaf - sigma0) (V0 - V) / (V0 - Vf)",
        "sigma0_deg": f"{sigma0 / DEG:.10f}",
        "sigmaf_deg": f"{sigmaf / DEG:.10f}",
        "final_time_s": f"{table[-1, 0]:.10f}",
        "target_altitude_m": f"{targets.altitude:.6f}",
        "target_downrange_m": f"{targets.downrange:.6f}",
        "end_altitude_error_m": f"{alt_err:.3e}",
        "end_downrange_error_m": f"{dr_err:.3e}",
        "end_tolerance_m": f"{END_TOLERANCE:g}",
        "sample_step_s": f"{table[1, 0] - table[0, 0]:.10f}",
    }
    write_table(path, table, meta)
    return ReferenceProfile(table, meta)
