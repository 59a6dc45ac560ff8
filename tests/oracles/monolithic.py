"""Independent monolithic simulations of the guided entry, with no FMI in the loop.

These exist to check the co-simulation and to time it against a single ODE solve:

* `sampled_data_loop`: the same sampled-data loop the master realizes (command computed at
  t_k from the plant's outputs at t_k, held over [t_k, t_k + h]), but with the plant and the
  observer integrated together by scipy's DOP853 at a tight tolerance over each period
  (observer fed the held sample x1(t_k)), instead of the plant's RK4 and the observer's
  discretization matrices.
* `continuous_loop`: the continuous-time closed loop (plant + observer + guidance law as one
  ODE), solved by solve_ivp; this is what the paper's figures approximate.

Both share only the physics (plant.dynamics) and the guidance law's formulas with the FMUs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from entry_cosim.controller import GuidanceGains, GuidanceModel, ReferenceProfile, drag_dynamics, guidance_law
from entry_cosim.plant import Coefficients, EntryFrame, PlantParameters, aerodynamics, derivatives, drag_rate


@dataclass
class MonolithicResult:
    time: np.ndarray  # [s] communication instants (last entry: the trigger time)
    states: np.ndarray  # (n, 6) plant states at those instants
    bank_angle: np.ndarray  # [rad] command held from each instant
    final_time: float
    downrange: float  # [m] at the end
    crossrange: float
    altitude: float
    velocity: float
    ended_by: str


def _observer_rhs(z1, z2, x1, g: GuidanceGains):
    return (z2 + g.l1 / g.eps * (x1 - z1),
            -g.a / g.eps0**2 * x1 - g.b / g.eps0 * z2 + g.l2 / g.eps**2 * (x1 - z1))


def _command(t, x, z2, p_model, ref, gains, c, measured):
    r, _lon, _lat, v, gamma, _chi = x
    _rho, drag, lift, _g = aerodynamics(r, v, c)
    d_ref, dd_ref, ddd_ref = ref.drag(t)
    x1 = drag - d_ref
    x2 = drag_rate(x, c) - dd_ref if measured else z2
    f, g0 = drag_dynamics(drag, lift, v, gamma, r, p_model)
    return guidance_law(f, g0, ddd_ref, x1, x2, gains), x1


def sampled_data_loop(
    p: PlantParameters = PlantParameters(),
    gains: GuidanceGains = GuidanceGains(),
    comm_step: float = 0.1,
    measured_drag_rate: bool = False,
    reference: ReferenceProfile | None = None,
    rtol: float = 1e-11,
    stop_time: float = 1000.0,
    measurement_delay: bool = False,
    command_delay: bool = False,
) -> MonolithicResult:
    """The zero-delay sampled-data loop, integrated monolithically with solve_ivp.

    measurement_delay=True models the master's Jacobi scheme instead: the command held over
    [t_k, t_k + h] is computed at t_k (reference and observer state at t_k) from the plant
    measurements of t_(k-1) (of t_0 for k = 0), while the observer is fed x1(t_k).

    command_delay=True models a latency of one full period (the master's latency L = h
    under Gauss-Seidel): the command computed at t_k from the sample, observer state and
    reference at t_k is applied over [t_(k+1), t_(k+2)]; over [t_0, t_1] the command of t_0.
    """
    ref = reference or ReferenceProfile.load()
    c = Coefficients(p)
    model = GuidanceModel()
    frame = EntryFrame(p.initial_longitude, p.initial_latitude, p.initial_heading, p.planet_radius)
    x = np.array([p.planet_radius + p.initial_altitude, p.initial_longitude, p.initial_latitude,
                  p.initial_velocity, p.initial_flight_path_angle, p.initial_heading, 0.0, 0.0])

    def events(level_idx, level, direction):
        def ev(t, y):
            return y[level_idx] - level
        ev.terminal, ev.direction = True, direction
        return ev

    evs = (events(3, p.trigger_velocity, -1), events(0, p.planet_radius, -1),
           events(0, p.planet_radius + p.skip_out_altitude, 1))
    names = ("velocity-trigger", "ground-impact", "skip-out")
    times, states, banks = [], [], []
    k, ended_by, t = 0, "stop-time", 0.0
    x_seen = x[:6].copy()  # the plant state the command is computed from
    delayed = None  # command_delay: the command computed at the step before
    while t < stop_time:
        t = k * comm_step
        if not measurement_delay:
            x_seen = x[:6]
        cmd, _ = _command(t, x_seen, x[7], model, ref, gains, c, measured_drag_rate)
        x1 = aerodynamics(x[0], x[3], c)[1] - ref.drag(t)[0]
        x_seen = x[:6].copy()
        sigma = cmd.bank_angle
        if command_delay:
            sigma, delayed = (delayed if k else sigma), sigma
        times.append(t)
        states.append(x[:6].copy())
        banks.append(sigma)

        def rhs(tt, y, sigma=sigma, x1=x1):
            return (*derivatives(tt, y[:6], sigma, c), *_observer_rhs(y[6], y[7], x1, gains))

        sol = solve_ivp(rhs, (t, t + comm_step), x, method="DOP853", rtol=rtol,
                        atol=1e-10, events=evs)
        x = sol.y[:, -1]
        if sol.status == 1:
            ended_by = next(n for n, te in zip(names, sol.t_events) if len(te))
            t = float(sol.t[-1])
            break
        k += 1
    times.append(t)
    states.append(x[:6].copy())
    banks.append(banks[-1])
    downrange, crossrange = frame.ranges(x[1], x[2])
    return MonolithicResult(np.array(times), np.array(states), np.array(banks), t, downrange,
                            crossrange, x[0] - p.planet_radius, x[3], ended_by)


def continuous_loop(
    p: PlantParameters = PlantParameters(),
    gains: GuidanceGains = GuidanceGains(),
    measured_drag_rate: bool = False,
    reference: ReferenceProfile | None = None,
    rtol: float = 1e-6,
    atol: float = 1e-6,
    method: str = "RK45",
) -> MonolithicResult:
    """The continuous-time closed loop as one ODE (plant, observer, guidance law).

    rtol and atol default to scipy's own defaults for solve_ivp except rtol (1e-6).
    """
    ref = reference or ReferenceProfile.load()
    c = Coefficients(p)
    model = GuidanceModel()
    frame = EntryFrame(p.initial_longitude, p.initial_latitude, p.initial_heading, p.planet_radius)
    x0 = [p.planet_radius + p.initial_altitude, p.initial_longitude, p.initial_latitude,
          p.initial_velocity, p.initial_flight_path_angle, p.initial_heading, 0.0, 0.0]

    def rhs(t, y):
        x = y[:6]
        cmd, x1 = _command(t, x, y[7], model, ref, gains, c, measured_drag_rate)
        return (*derivatives(t, x, cmd.bank_angle, c), *_observer_rhs(y[6], y[7], x1, gains))

    def trigger(t, y):
        return y[3] - p.trigger_velocity

    trigger.terminal, trigger.direction = True, -1
    sol = solve_ivp(rhs, (0.0, 1000.0), x0, method=method, rtol=rtol, atol=atol,
                    events=(trigger,))
    x = sol.y[:, -1]
    downrange, crossrange = frame.ranges(x[1], x[2])
    banks = np.array([_command(t, y[:6], y[7], model, ref, gains, c, measured_drag_rate)[0]
                      .bank_angle for t, y in zip(sol.t, sol.y.T)])
    return MonolithicResult(sol.t, sol.y[:6].T, banks, float(sol.t[-1]), downrange, crossrange,
                            x[0] - p.planet_radius, x[3],
                            "velocity-trigger" if sol.status == 1 else "stop-time")


__all__ = ["MonolithicResult", "continuous_loop", "sampled_data_loop"]
