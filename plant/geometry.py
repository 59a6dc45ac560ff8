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

    __slots__ = ("e1", "e2", "n", "radius")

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

    def ranges(self, longitude: float, latitude: float) -> tuple[float, float]:
        """(downrange, crossrange) [m] of the point at (longitude, latitude) [rad]."""
        ct = math.cos(latitude)
        p = (ct * math.cos(longitude), ct * math.sin(longitude), math.sin(latitude))
        d1 = p[0] * self.e1[0] + p[1] * self.e1[1] + p[2] * self.e1[2]
        d2 = p[0] * self.e2[0] + p[1] * self.e2[1] + p[2] * self.e2[2]
        dn = p[0] * self.n[0] + p[1] * self.n[1] + p[2] * self.n[2]
        return self.radius * math.atan2(d2, d1), self.radius * math.asin(max(-1.0, min(1.0, dn)))
