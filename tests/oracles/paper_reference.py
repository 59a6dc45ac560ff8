"""An independent reference of the guided entry, written from the paper's equations.

Nothing here imports entry_cosim.plant or entry_cosim.controller: the equations of motion,
the drag dynamics f and g0, the guidance law, the observer, the reference-profile
interpolation and the range geometry are written again, in numpy/scipy, from the paper
(Yan & He, "Drag-Tracking Guidance for Entry Vehicles Without Drag Rate Measurement"):

  Eqs. 1a-1f  r' = v sin(g), phi' = v cos(g) sin(chi) / (r cos(theta)),
              theta' = v cos(g) cos(chi) / r, v' = -D - g sin(g),
              gamma' = L cos(sigma) / v - (g / v - v / r) cos(gamma),
              chi' = L sin(sigma) / (v cos(gamma)) + v cos(gamma) sin(chi) tan(theta) / r
  Eqs. 2a-2b  L, D = rho v^2 S C_{L,D} / (2 m)
  Eq. 3       rho = rho0 exp(-(r - r0) / h_s)         Eq. 4  g = mu / r^2
  Eq. 10      D'' = f + g0 u, u = cos(sigma), with f and g0 as printed after Eq. 10 (C = 0),
              except one documented sign: the term v^2 cos^2(gamma) / (r h_s) inside D(...)
              enters with a minus sign (the printed plus is 8-31 % off the finite-difference
              D''; test_paper_reference_f_and_g0_are_the_second_derivative_of_drag checks it)
  Eq. 14/15   u = g0^-1 (-f + D*'' - (a / eps0^2) x1 - (b / eps0) x2), saturated to [-1, 1]
  Eq. 16      xh1' = xh2 + (l1 / eps)(x1 - xh1),
              xh2' = -(a / eps0^2) x1 - (b / eps0) xh2 + (l2 / eps^2)(x1 - xh1),
              integrated exactly over each sample with the sample x1(t_k) held
              (matrix exponential of the augmented system).

The vehicle data are the paper's Section 4 (S = 16 m^2, m = 992 kg, L/D = 0.18,
ballistic coefficient 115 kg/m^2) and Table 1; the Mars constants (r0, mu, rho0, h_s) are
those of the paper's source (Wang & Guo 2014) that the project uses. The reference profile
is read from the shipped CSV and interpolated by a quintic Hermite written here in its
basis-function form (the project's code uses a power-basis form).

The sampled-data loop is the one a guidance computer with period h realizes: the command
held over [t_k, t_k + h] is computed at t_k; Gauss-Seidel uses the plant state at t_k,
Jacobi that of t_(k-1) (one step of measurement delay); the plant over each period is
integrated by scipy's DOP853 at rtol 1e-12, the flight ending at V = 503 m/s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.integrate import solve_ivp
from scipy.linalg import expm

DEG = math.pi / 180.0
REFERENCE_CSV = (Path(__file__).resolve().parents[2] / "controller" / "data"
                 / "reference_trajectory.csv")

# Mars (the paper's source, Wang & Guo 2014)
R0, MU, RHO0, HS = 3397.0e3, 4.2828e13, 0.0158, 9354.5
# Vehicle, the paper's Section 4
AREA, MASS, L_OVER_D, BALLISTIC = 16.0, 992.0, 0.18, 115.0
# Table 1: entry and final state
TABLE_1 = {"h0_m": 126.1e3, "v0_mps": 6750.0, "gamma0_deg": -14.4, "lon0_deg": 0.0,
           "lat0_deg": 0.0, "hf_m": 10.0e3, "vf_mps": 503.0, "lonf_deg": 12.2, "latf_deg": 0.0}
# Gains: Section 4 (nominal runs) and the Monte Carlo study (l1 = 2 l2 = 2 in both)
PAPER_GAINS = {"eps0": 5.0, "a": 1.982, "b": 3.0, "l1": 2.0, "l2": 1.0, "eps": 0.481}
PAPER_MC_GAINS = {"eps0": 20.0, "a": 20.0, "b": 5.0, "l1": 2.0, "l2": 1.0, "eps": 0.45}
# Table 2: uniform dispersions, [Delta-, Delta+] relative to nominal
TABLE_2 = {"mass": (-0.05, 0.05), "density": (-0.20, 0.20), "cl": (-0.30, 0.30),
           "cd": (-0.30, 0.30)}
# "the desired total downrange is 723.32 km": r0 times Table 1's final longitude, 12.2 deg
TARGET_DOWNRANGE_M = R0 * TABLE_1["lonf_deg"] * DEG


@dataclass(frozen=True)
class Vehicle:
    """Dispersion factors and entry state (heading from north, towards east)."""

    mass_factor: float = 1.0
    density_factor: float = 1.0
    cl_factor: float = 1.0
    cd_factor: float = 1.0
    altitude: float = TABLE_1["h0_m"]
    velocity: float = TABLE_1["v0_mps"]
    flight_path_angle: float = TABLE_1["gamma0_deg"] * DEG
    longitude: float = TABLE_1["lon0_deg"] * DEG
    latitude: float = TABLE_1["lat0_deg"] * DEG
    heading: float = 90.0 * DEG
    trigger_velocity: float = TABLE_1["vf_mps"]

    @property
    def x0(self):
        return np.array([R0 + self.altitude, self.longitude, self.latitude, self.velocity,
                         self.flight_path_angle, self.heading])

    def lift_drag(self, r, v):
        """(L, D) [m/s^2], Eqs. 2a-2b and 3, with C_D = m / (beta S), C_L = (L/D) C_D."""
        cd0 = MASS / (BALLISTIC * AREA)
        rho = RHO0 * self.density_factor * math.exp(-(r - R0) / HS)
        q = rho * v * v * AREA / (2.0 * MASS * self.mass_factor)
        return q * L_OVER_D * cd0 * self.cl_factor, q * cd0 * self.cd_factor


def eom(x, sigma, veh: Vehicle):
    """Eqs. 1a-1f."""
    r, _phi, theta, v, gam, chi = x
    lift, drag = veh.lift_drag(r, v)
    g = MU / r**2
    return np.array([
        v * math.sin(gam),
        v * math.cos(gam) * math.sin(chi) / (r * math.cos(theta)),
        v * math.cos(gam) * math.cos(chi) / r,
        -drag - g * math.sin(gam),
        lift * math.cos(sigma) / v - (g / v - v / r) * math.cos(gam),
        lift * math.sin(sigma) / (v * math.cos(gam))
        + v * math.cos(gam) * math.sin(chi) * math.tan(theta) / r,
    ])


def paper_f_g0(drag, lift, v, gam, r, hs=HS, mu=MU):
    """f and g0 of Eq. 10 as printed (C = C' = 0), with the documented sign correction."""
    g = mu / r**2
    s, c = math.sin(gam), math.cos(gam)
    f = ((-v * s / hs - 4 * drag / v - 2 * g * s / v)
         * (-v * s / hs * drag - 2 * drag**2 / v - 2 * g * s / v * drag)
         + drag * ((drag * s + g) / hs + (4 * g * s**2 - 2 * g * c**2) / r
                   - (2 * drag**2 + 4 * drag * g * s + 2 * g**2 * s**2 - 2 * g**2 * c**2) / v**2
                   - v**2 * c**2 / (r * hs)))
    g0 = -(v / hs + 2 * g / v) * lift * drag * c / v
    return f, g0


def true_drag_rate(x, veh: Vehicle):
    """D' along the flight: D'/D = rho'/rho + 2 v'/v, rho'/rho = -r'/h_s (Eqs. 6-8)."""
    r, _phi, _theta, v, gam, _chi = x
    _lift, drag = veh.lift_drag(r, v)
    g = MU / r**2
    return drag * (-v * math.sin(gam) / HS + 2 * (-drag - g * math.sin(gam)) / v)


class QuinticReference:
    """D*(t), D*'(t), D*''(t) from the shipped CSV: quintic Hermite in basis form."""

    def __init__(self, path=REFERENCE_CSV):
        data = np.loadtxt(path, delimiter=",", comments="#", skiprows=_header_rows(path),
                          ndmin=2)
        self.t, self.d, self.d1, self.d2 = data[:, 0], data[:, 1], data[:, 2], data[:, 3]
        self.table = data
        self.h = (self.t[-1] - self.t[0]) / (len(self.t) - 1)
        self.n = len(self.t) - 1

    def __call__(self, t):
        x = (t - self.t[0]) / self.h
        if x > self.n:
            return float(self.d[-1]), 0.0, 0.0
        if x < 0.0:
            return float(self.d[0]), float(self.d1[0]), float(self.d2[0])
        i = min(int(math.floor(x)), self.n - 1)
        s, h = x - i, self.h
        # basis functions H and their s-derivatives
        H = (1 - 10 * s**3 + 15 * s**4 - 6 * s**5,
             s - 6 * s**3 + 8 * s**4 - 3 * s**5,
             0.5 * s**2 - 1.5 * s**3 + 1.5 * s**4 - 0.5 * s**5,
             10 * s**3 - 15 * s**4 + 6 * s**5,
             -4 * s**3 + 7 * s**4 - 3 * s**5,
             0.5 * s**3 - s**4 + 0.5 * s**5)
        dH = (-30 * s**2 + 60 * s**3 - 30 * s**4,
              1 - 18 * s**2 + 32 * s**3 - 15 * s**4,
              s - 4.5 * s**2 + 6 * s**3 - 2.5 * s**4,
              30 * s**2 - 60 * s**3 + 30 * s**4,
              -12 * s**2 + 28 * s**3 - 15 * s**4,
              1.5 * s**2 - 4 * s**3 + 2.5 * s**4)
        ddH = (-60 * s + 180 * s**2 - 120 * s**3,
               -36 * s + 96 * s**2 - 60 * s**3,
               1 - 9 * s + 18 * s**2 - 10 * s**3,
               60 * s - 180 * s**2 + 120 * s**3,
               -24 * s + 84 * s**2 - 60 * s**3,
               3 * s - 12 * s**2 + 10 * s**3)
        w = (self.d[i], h * self.d1[i], h * h * self.d2[i],
             self.d[i + 1], h * self.d1[i + 1], h * h * self.d2[i + 1])
        y = sum(a * b for a, b in zip(H, w))
        dy = sum(a * b for a, b in zip(dH, w)) / h
        ddy = sum(a * b for a, b in zip(ddH, w)) / (h * h)
        return y, dy, ddy


def _header_rows(path):
    with open(path) as fh:
        n = 0
        for line in fh:
            n += 1
            if not line.startswith("#"):
                return n  # the comment lines and the column header
    return n


def observer_zoh(gains, h):
    """(Phi, Gamma): Eq. 16 integrated exactly over h with x1 held."""
    a, b, e0, l1, l2, e = (gains[k] for k in ("a", "b", "eps0", "l1", "l2", "eps"))
    aug = np.zeros((3, 3))
    aug[0, :] = [-l1 / e, 1.0, l1 / e]
    aug[1, :] = [-l2 / e**2, -b / e0, l2 / e**2 - a / e0**2]
    ex = expm(aug * h)
    return ex[:2, :2], ex[:2, 2]


def ranges(lon, lat, veh: Vehicle):
    """(downrange, crossrange) [m] along / off the entry great circle (positive left)."""
    def unit(lo, la):
        return np.array([math.cos(la) * math.cos(lo), math.cos(la) * math.sin(lo), math.sin(la)])

    e1 = unit(veh.longitude, veh.latitude)
    east = np.array([-math.sin(veh.longitude), math.cos(veh.longitude), 0.0])
    north = np.cross(e1, east)
    e2 = math.cos(veh.heading) * north + math.sin(veh.heading) * east
    n = np.cross(e1, e2)
    p = unit(lon, lat)
    return (R0 * math.atan2(p @ e2, p @ e1), R0 * math.asin(max(-1.0, min(1.0, p @ n))))


@dataclass
class Flight:
    time: float
    state: np.ndarray
    downrange: float
    crossrange: float
    samples: int
    h: float
    banks: list = field(default_factory=list)  # [rad] the command of each sample
    u_raw: list = field(default_factory=list)  # unsaturated cos(sigma) of each sample
    rate_estimate_errors: list = field(default_factory=list)  # D*' + xh2 - D' [m/s^3]

    @property
    def peak_bank_rate(self):
        """Largest |sigma(t_k+1) - sigma(t_k)| / h [rad/s]."""
        return float(np.max(np.abs(np.diff(self.banks)))) / self.h

    @property
    def saturated_fraction(self):
        return float(np.mean(np.abs(np.array(self.u_raw)) > 1.0))

    @property
    def rate_estimate_error_rms(self):
        return float(np.sqrt(np.mean(np.square(self.rate_estimate_errors))))

    @property
    def altitude(self):
        return self.state[0] - R0


def _segment(x, sigma, t, h, veh, rtol):
    def trigger(_t, y):
        return y[3] - veh.trigger_velocity

    trigger.terminal, trigger.direction = True, -1
    sol = solve_ivp(lambda _t, y: eom(y, sigma, veh), (t, t + h), x, method="DOP853",
                    rtol=rtol, atol=1e-12 * np.maximum(1.0, np.abs(x)), events=trigger)
    if sol.status == 1:
        return sol.y_events[0][0], float(sol.t_events[0][0]), True
    return sol.y[:, -1], t + h, False


def open_loop(veh: Vehicle, bank: float, h: float = 1.0, rtol: float = 1e-12,
              stop: float = 2000.0) -> Flight:
    """Constant bank angle [rad] until the velocity trigger."""
    x, k = veh.x0, 0
    while k * h < stop:
        x, t, ended = _segment(x, bank, k * h, h, veh, rtol)
        if ended:
            return Flight(t, x, *ranges(x[1], x[2], veh), k + 1, h)
        k += 1
    raise RuntimeError("no trigger before the stop time")


def closed_loop(veh: Vehicle, gains=PAPER_GAINS, h: float = 0.1, observer: bool = True,
                scheme: str = "gauss-seidel", rtol: float = 1e-12,
                stop: float = 1000.0) -> Flight:
    """The guided sampled-data loop (see the module docstring)."""
    ref = QuinticReference()
    phi, gam = observer_zoh(gains, h)
    a, b, e0 = gains["a"], gains["b"], gains["eps0"]
    x = veh.x0
    seen = x.copy()
    xh = np.zeros(2)  # the paper's observer starts at zero
    banks, u_raws, est_errors = [], [], []
    k = 0
    while k * h < stop:
        t = k * h
        if scheme == "gauss-seidel":
            seen = x
        r, _, _, v, gmm, _ = seen
        lift, drag = veh.lift_drag(r, v)
        d_ref, dd_ref, ddd_ref = ref(t)
        x1 = drag - d_ref
        x2 = xh[1] if observer else true_drag_rate(seen, veh) - dd_ref
        f, g0 = paper_f_g0(drag, lift, v, gmm, r)
        u = (-f + ddd_ref - a / e0**2 * x1 - b / e0 * x2) / g0
        sigma = math.acos(min(1.0, max(-1.0, u)))
        banks.append(sigma)
        u_raws.append(u)
        est_errors.append(dd_ref + xh[1] - true_drag_rate(x, veh))
        # the observer is fed the current sample x1(t_k) (Jacobi: still of t_k, the
        # controller's own sample when it steps)
        x1_now = veh.lift_drag(x[0], x[3])[1] - d_ref
        xh = phi @ xh + gam * x1_now
        seen = x.copy()
        x, t_end, ended = _segment(x, sigma, t, h, veh, rtol)
        if ended:
            return Flight(t_end, x, *ranges(x[1], x[2], veh), k + 1, h, banks, u_raws,
                          est_errors)
        k += 1
    raise RuntimeError("no trigger before the stop time")
