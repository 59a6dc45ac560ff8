"""High-gain observer of the drag-tracking error (the paper's Eq. 16) and its discretization.

Continuous form, x = (x1, x2) = (D - D*, D' - D*'), only x1 measured:

  xh1' = xh2 + (l1 / eps) (x1 - xh1)
  xh2' = -(a / eps0^2) x1 - (b / eps0) xh2 + (l2 / eps^2) (x1 - xh1)

i.e. xh' = M xh + N x1 with
  M = [[-l1/eps, 1], [-l2/eps^2, -b/eps0]],  N = [l1/eps, l2/eps^2 - a/eps0^2].

A guidance computer samples x1 every T seconds and holds it, so over one sample period the
observer is a linear system with a constant input and xh(k+1) = Phi xh(k) + Gamma x1(k):

  exact : Phi = exp(M T), Gamma = int_0^T exp(M s) ds N  (zero-order-hold equivalent; the
          default; stable for every T since M is Hurwitz)
  euler : Phi = I + M T, Gamma = T N  (one forward-Euler step per period)
  rk4   : one classical Runge-Kutta step per period with x1 held:
          Phi = sum_{k<=4} (M T)^k / k!, Gamma = T sum_{k<=3} (M T)^k / (k+1)! N
"""

from __future__ import annotations

import math

import numpy as np

DISCRETIZATIONS = ("exact", "euler", "rk4")

# |xh1| [m/s^2] or |xh2| [m/s^3] above this is divergence, not estimation: entry drag
# accelerations stay below ~1e3 m/s^2 and their rates below ~1e3 m/s^3.
DIVERGENCE_LIMIT = 1.0e6


def observer_matrices(a: float, b: float, eps0: float, l1: float, l2: float, eps: float):
    """(M, N) of the continuous observer as numpy arrays."""
    m = np.array([[-l1 / eps, 1.0], [-l2 / eps**2, -b / eps0]])
    n = np.array([l1 / eps, l2 / eps**2 - a / eps0**2])
    return m, n


def discretize(m: np.ndarray, n: np.ndarray, period: float, method: str):
    """(Phi, Gamma) of one sample period for the given method (see the module docstring)."""
    if method == "exact":
        aug = np.zeros((3, 3))
        aug[:2, :2] = m * period
        aug[:2, 2] = n * period
        from scipy.linalg import expm  # start-up: scipy.linalg, 0.5 s of a plain import

        e = expm(aug)
        return e[:2, :2], e[:2, 2]
    mt = m * period
    eye = np.eye(2)
    if method == "euler":
        return eye + mt, n * period
    if method == "rk4":
        mt2 = mt @ mt
        mt3 = mt2 @ mt
        phi = eye + mt + mt2 / 2.0 + mt3 / 6.0 + mt3 @ mt / 24.0
        gamma = period * (eye + mt / 2.0 + mt2 / 6.0 + mt3 / 24.0) @ n
        return phi, gamma
    raise ValueError(
        f"observer_discretization = {method!r}: must be one of {', '.join(DISCRETIZATIONS)}"
    )


def disturbance_gain(m: np.ndarray, period: float, method: str) -> np.ndarray:
    """Gamma_d [2]: the gain of a disturbance d held over the period on the x2 channel,
    xh' = M xh + N x1 + (0, 1) d, in the given discretization: exact (zero-order hold,
    as lateral.observer_mismatch_gain), euler T (0, 1), rk4 T sum_{k<=3} (M T)^k/(k+1)! (0, 1)."""
    e2 = np.array([0.0, 1.0])
    return discretize(m, e2, period, method)[1]


def stability_limit(method: str, m: np.ndarray) -> float:
    """Largest sample period T [s] for which the discretized observer is stable (spectral
    radius of Phi below 1); inf when it is stable for every T.

    The eigenvalues of M are the roots of
        s^2 + alpha s + beta,  alpha = l1/eps + b/eps0,  beta = l1 b/(eps eps0) + l2/eps^2.
      exact: |exp(lambda T)| < 1 for every T > 0 (M is Hurwitz): inf.
      euler: |1 + lambda T| < 1 for both roots, i.e. T < min(-2 Re(lambda) / |lambda|^2);
             for complex roots (alpha^2 < 4 beta) that is T < alpha / beta.
      rk4:   |1 + z + z^2/2 + z^3/6 + z^4/24| < 1 for z = lambda T (on the real axis,
             z > -2.785); found here by bisection on the spectral radius.
    """
    lam = np.linalg.eigvals(m)
    if method == "exact":
        return math.inf
    if method == "euler":
        return float(min(-2.0 * lam.real / np.abs(lam) ** 2))
    if method == "rk4":
        def radius(t):
            z = lam * t
            return float(np.max(np.abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24)))
        lo, hi = 0.0, 1.0 / float(np.max(np.abs(lam)))
        while radius(hi) < 1.0:
            lo, hi = hi, 2.0 * hi
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if radius(mid) < 1.0 else (lo, mid)
        return lo
    discretize(m, np.zeros(2), 1.0, method)  # raises the naming error
    return math.nan


class HighGainObserver:
    """The sampled observer; state starts at zero (the paper's choice)."""

    _CACHE = 64  # discretizations kept, one per distinct sample period

    def __init__(self, a, b, eps0, l1, l2, eps, method: str = "exact"):
        if method not in DISCRETIZATIONS:
            discretize(np.zeros((2, 2)), np.zeros(2), 1.0, method)  # raises with the message
        self.m, self.n = observer_matrices(a, b, eps0, l1, l2, eps)
        self.method = method
        self.x1_hat = 0.0
        self.x2_hat = 0.0
        self._period = None
        self._coef = None
        self._cache = {}
        self._dcache = {}

    def step(self, x1: float, period: float, disturbance: float | None = None) -> None:
        """Advance one sample period with the measurement x1 held. The period may change
        from sample to sample (a jittered flight computer): each discretization uses the
        actual one (its matrices are kept for the periods seen, up to _CACHE of them).
        disturbance: d [m/s^3] held over the period on the x2 channel (the part of x1'' the
        observer's model leaves out: the guidance's anti-windup); None: none (the paper's
        observer, operation for operation)."""
        if period != self._period:
            coef = self._cache.get(period)
            if coef is None:
                phi, gam = discretize(self.m, self.n, period, self.method)
                coef = (phi[0, 0], phi[0, 1], phi[1, 0], phi[1, 1], gam[0], gam[1])
                if len(self._cache) >= self._CACHE:
                    self._cache.clear()
                self._cache[period] = coef
            self._coef = coef
            self._period = period
        p00, p01, p10, p11, g0, g1 = self._coef
        z1, z2 = self.x1_hat, self.x2_hat
        self.x1_hat = p00 * z1 + p01 * z2 + g0 * x1
        self.x2_hat = p10 * z1 + p11 * z2 + g1 * x1
        if disturbance is not None:
            gd = self._dcache.get(period)
            if gd is None:
                gd = tuple(float(x) for x in disturbance_gain(self.m, period, self.method))
                if len(self._dcache) >= self._CACHE:
                    self._dcache.clear()
                self._dcache[period] = gd
            self.x1_hat += gd[0] * disturbance
            self.x2_hat += gd[1] * disturbance

    @property
    def diverged(self) -> bool:
        """True once the state is non-finite or beyond DIVERGENCE_LIMIT."""
        return not (abs(self.x1_hat) <= DIVERGENCE_LIMIT and abs(self.x2_hat) <= DIVERGENCE_LIMIT)
