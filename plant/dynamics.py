"""Point-mass entry dynamics over a non-rotating planet (the paper's Eqs. 1a-1f).

State x = (r, phi, theta, v, gamma, chi):
  r [m] radius, phi [rad] longitude, theta [rad] latitude, v [m/s] speed,
  gamma [rad] flight-path angle, chi [rad] heading (from north, positive towards east).
Control u = sigma [rad], the bank angle.

  r'     = v sin(gamma)
  phi'   = v cos(gamma) sin(chi) / (r cos(theta))
  theta' = v cos(gamma) cos(chi) / r
  v'     = -D - g sin(gamma)
  gamma' = L cos(sigma) / v - (g / v - v / r) cos(gamma)
  chi'   = L sin(sigma) / (v cos(gamma)) + v cos(gamma) sin(chi) tan(theta) / r

with g = mu / r^2, rho = density_factor * rho0 exp(-(r - r0) / h_s),
D = rho v^2 S C_D / (2 m), L = rho v^2 S C_L / (2 m) (Eqs. 2a-2b, 3, 4).
The dispersions enter as constant factors on rho, C_D, C_L and m.

Everything here is plain-float math (no numpy): these functions are called thousands of
times per flight and small-array numpy would cost more than the arithmetic.
"""

from __future__ import annotations

import math

from .parameters import PlantParameters


class Coefficients:
    """Constants of the right-hand side, precomputed once from PlantParameters.

    k_drag = S C_D / (2 m) and k_lift = S C_L / (2 m) [m^2/kg], so D = k_drag rho v^2.
    """

    __slots__ = ("r0", "mu", "rho0", "hs", "k_drag", "k_lift")

    def __init__(self, p: PlantParameters):
        self.r0 = p.planet_radius
        self.mu = p.mu
        self.rho0 = p.density_surface * p.density_factor
        self.hs = p.scale_height
        self.k_drag = p.reference_area * p.drag_coefficient / (2.0 * p.flown_mass)
        self.k_lift = p.reference_area * p.lift_coefficient / (2.0 * p.flown_mass)


def aerodynamics(r: float, v: float, c: Coefficients) -> tuple[float, float, float, float]:
    """Density [kg/m^3], drag and lift accelerations [m/s^2] and gravity [m/s^2] at (r, v)."""
    rho = c.rho0 * math.exp(-(r - c.r0) / c.hs)
    q = rho * v * v
    return rho, c.k_drag * q, c.k_lift * q, c.mu / (r * r)


def derivatives(t: float, x, sigma: float, c: Coefficients) -> tuple:
    """Right-hand side f(t, x, u, p) of Eqs. 1a-1f; returns the 6 state derivatives."""
    r, _phi, theta, v, gamma, chi = x
    rho = c.rho0 * math.exp(-(r - c.r0) / c.hs)
    q = rho * v * v
    drag = c.k_drag * q
    lift = c.k_lift * q
    g = c.mu / (r * r)
    sg, cg = math.sin(gamma), math.cos(gamma)
    sc, cc = math.sin(chi), math.cos(chi)
    vcg_r = v * cg / r
    return (
        v * sg,
        vcg_r * sc / math.cos(theta),
        vcg_r * cc,
        -drag - g * sg,
        lift * math.cos(sigma) / v - (g / v - v / r) * cg,
        lift * math.sin(sigma) / (v * cg) + vcg_r * sc * math.tan(theta),
    )


def drag_rate(x, c: Coefficients) -> float:
    """True time derivative of the drag acceleration, dD/dt [m/s^3].

    D = k_drag rho v^2 with constant k_drag, so D'/D = rho'/rho + 2 v'/v, and for the
    exponential atmosphere with a constant density factor rho'/rho = -r'/h_s (Eq. 8).
    """
    r, _phi, _theta, v, gamma, _chi = x
    _rho, drag, _lift, g = aerodynamics(r, v, c)
    return drag_rate_at(drag, g, v, gamma, c.hs)


def drag_rate_at(drag: float, g: float, v: float, gamma: float, hs: float) -> float:
    """drag_rate() from the drag [m/s^2] and gravity [m/s^2] already computed at the state."""
    sg = math.sin(gamma)
    return drag * (-v * sg / hs + 2.0 * (-drag - g * sg) / v)
