"""Downrange and crossrange relative to the entry great circle.

The entry great circle passes through the entry point E (longitude phi0, latitude theta0)
in the initial heading chi0. With unit vectors e1 = E, e2 = the initial heading direction
(tangent to the sphere at E) and n = e1 x e2, a point P on the sphere has

  downrange  = R0 * atan2(P . e2, P . e1)   (arc from E along the great circle)
  crossrange = R0 * asin(P . n)             (arc from the great circle, positive to the left)

For the paper's entry (0, 0, heading due east) the great circle is the equator, so
downrange = R0 * longitude exactly and crossrange = R0 * latitude.
"""

from __future__ import annotations

import math


class EntryFrame:
    """The entry great circle's basis (e1, e2, n), built once per flight."""

    __slots__ = ("e1", "e2", "n", "radius", "_basis")

    def __init__(self, longitude0: float, latitude0: float, heading0: float, radius: float):
        cp, sp = math.cos(longitude0), math.sin(longitude0)
        ct, st = math.cos(latitude0), math.sin(latitude0)
        self.e1 = (ct * cp, ct * sp, st)
        east = (-sp, cp, 0.0)
        north = (-st * cp, -st * sp, ct)
        ch, sh = math.cos(heading0), math.sin(heading0)
        self.e2 = tuple(ch * nv + sh * ev for nv, ev in zip(north, east))
        a, b = self.e1, self.e2
        self.n = (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
        self.radius = radius
        self._basis = (*self.e1, *self.e2, *self.n)

    def ranges(self, longitude: float, latitude: float) -> tuple[float, float]:
        """(downrange, crossrange) [m] of the point at (longitude, latitude) [rad]."""
        ct = math.cos(latitude)
        px, py, pz = ct * math.cos(longitude), ct * math.sin(longitude), math.sin(latitude)
        a0, a1, a2, b0, b1, b2, n0, n1, n2 = self._basis
        dn = px * n0 + py * n1 + pz * n2
        return (self.radius * math.atan2(px * b0 + py * b1 + pz * b2, px * a0 + py * a1 + pz * a2),
                self.radius * math.asin(-1.0 if dn < -1.0 else 1.0 if dn > 1.0 else dn))
