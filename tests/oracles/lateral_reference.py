"""An independent reference of the lateral dynamics: the 3-D point mass over a
non-rotating spherical Mars, written again in inertial Cartesian coordinates.

Nothing here imports entry_cosim. The paper's Eqs. 1a-1f are the spherical-coordinate form
of the same point-mass motion; here the state is the position R and velocity V (m, m/s) in
a planet-centred frame and

  R' = V
  V' = -mu R / |R|^3 - D V_hat + L (cos(sigma) u_hat + sin(sigma) (V_hat x u_hat))

with u_hat the unit of the component of R_hat normal to V_hat (lift "up" in the vertical
plane), V_hat x u_hat the lift's side direction for a positive bank (to the right of the
velocity: a positive bank turns right, the heading from north grows), D = rho |V|^2 S C_D /
(2 m), L = (C_L / C_D) D, rho = rho0 exp(-(|R| - r0) / h_s). Latitude, longitude and heading
are read off R and V at the end (heading from north towards east). scipy's solve_ivp
(DOP853, rtol 1e-12) integrates each segment of a piecewise-constant bank schedule.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp

R0, MU, RHO0, HS = 3397.0e3, 4.2828e13, 0.0158, 9354.5
MASS, AREA, LD, BETA = 992.0, 16.0, 0.18, 115.0


def _rhs(_t, y, sigma, k_drag, k_lift, rho0):
    r, v = y[:3], y[3:]
    rn, vn = np.linalg.norm(r), np.linalg.norm(v)
    rho = rho0 * math.exp(-(rn - R0) / HS)
    vh = v / vn
    up = r / rn - np.dot(r / rn, vh) * vh
    up /= np.linalg.norm(up)
    side = np.cross(vh, up)
    drag, lift = k_drag * rho * vn * vn, k_lift * rho * vn * vn
    acc = (-MU * r / rn**3 - drag * vh
           + lift * (math.cos(sigma) * up + math.sin(sigma) * side))
    return np.concatenate([v, acc])


def initial_state(altitude, velocity, gamma, longitude, latitude, heading):
    cp, sp, ct, st = math.cos(longitude), math.sin(longitude), math.cos(latitude), math.sin(latitude)
    up = np.array([ct * cp, ct * sp, st])
    east = np.array([-sp, cp, 0.0])
    north = np.array([-st * cp, -st * sp, ct])
    horiz = math.cos(heading) * north + math.sin(heading) * east
    v = velocity * (math.sin(gamma) * up + math.cos(gamma) * horiz)
    return np.concatenate([(R0 + altitude) * up, v])


def spherical(y):
    """(r, longitude, latitude, v, gamma, heading) of a Cartesian state."""
    r, v = y[:3], y[3:]
    rn, vn = np.linalg.norm(r), np.linalg.norm(v)
    lat, lon = math.asin(r[2] / rn), math.atan2(r[1], r[0])
    up = r / rn
    east = np.array([-math.sin(lon), math.cos(lon), 0.0])
    north = np.cross(up, east)
    gamma = math.asin(np.dot(v, up) / vn)
    heading = math.atan2(np.dot(v, east), np.dot(v, north))
    return rn, lon, lat, vn, gamma, heading


def fly(schedule, y0, factors=(1.0, 1.0, 1.0, 1.0)):
    """Fly schedule = [(t_end, sigma), ...] (each sigma held until its t_end) from y0;
    factors = (mass, density, C_L, C_D). Returns the spherical state at each t_end."""
    mass_f, dens_f, cl_f, cd_f = factors
    cd0 = MASS / (BETA * AREA)
    k_drag = AREA * cd0 * cd_f / (2 * MASS * mass_f)
    k_lift = AREA * LD * cd0 * cl_f / (2 * MASS * mass_f)
    t, y, out = 0.0, np.asarray(y0, float), []
    for t_end, sigma in schedule:
        sol = solve_ivp(_rhs, (t, t_end), y, method="DOP853", rtol=1e-12, atol=1e-6,
                        args=(sigma, k_drag, k_lift, RHO0 * dens_f))
        y, t = sol.y[:, -1], t_end
        out.append(spherical(y))
    return out
