"""The reference drag profile D*(t) and the nominal reference states, read from a data file.

The file (`data/reference_trajectory.csv`, made by `entry-cosim reference`) samples the
reference flight on a uniform time grid with D*, D*' and D*'' at every node, and the
nominal states; its last three columns index the same nodes by specific energy (E, dD*/dE,
d2D*/dE2, used by controller/modes.py). Between nodes
D* is the quintic Hermite interpolant of (D*, D*', D*'') at the two ends, and D*', D*'' are
its exact derivatives, so the three signals the guidance uses are mutually consistent and
accurate to O(dt^6). Beyond the last node (the reference's own velocity trigger) the
reference holds its last value: D* constant, D*' = D*'' = 0 (at the last node itself the
table's derivatives still apply); before the first node it holds the first.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

DATA_FILE = Path(__file__).with_name("data") / "reference_trajectory.csv"

COLUMNS = (
    ("time", "s"),
    ("drag", "m/s2"),
    ("drag_rate", "m/s3"),
    ("drag_ddot", "m/s4"),
    ("altitude", "m"),
    ("velocity", "m/s"),
    ("flight_path_angle", "rad"),
    ("downrange", "m"),
    ("crossrange", "m"),
    ("bank_angle", "rad"),
    # the energy index (controller/modes.py): E = V^2/2 - mu/r, dD*/dE, d2D*/dE2
    ("energy", "m2/s2"),
    ("drag_energy_slope", "1/m"),
    ("drag_energy_curvature", "s2/m3"),
)


def quintic_coefficients(h: float, y0, d0, dd0, y1, d1, dd1):
    """Coefficients c0..c5 of p(s) = sum c_k s^k on s in [0, 1] (t = t0 + s h) that match
    value, first and second time derivative at both ends. Works on numpy arrays."""
    c0, c1, c2 = y0, h * d0, 0.5 * h * h * dd0
    a = y1 - (c0 + c1 + c2)
    b = h * d1 - (c1 + 2.0 * c2)
    c = h * h * dd1 - 2.0 * c2
    c3 = 10.0 * a - 4.0 * b + 0.5 * c
    c4 = -15.0 * a + 7.0 * b - c
    c5 = 6.0 * a - 3.0 * b + 0.5 * c
    return c0, c1, c2, c3, c4, c5


class ReferenceProfile:
    """D*(t), D*'(t), D*''(t) and the nominal states of the reference flight."""

    def __init__(self, table: np.ndarray, meta: dict | None = None):
        self.table = table
        self.meta = dict(meta or {})
        t = table[:, 0]
        steps = np.diff(t)
        if len(t) < 2 or np.any(steps <= 0.0) or np.ptp(steps) > 1e-9 * steps.mean() + 1e-12:
            raise ValueError("reference table: time must be a uniform increasing grid")
        self.t0 = float(t[0])
        self.t_final = float(t[-1])
        self.dt = float((t[-1] - t[0]) / (len(t) - 1))
        self.n = len(t) - 1
        d, dd, ddd = table[:-1, 1:4].T
        d1, dd1, ddd1 = table[1:, 1:4].T
        coef = np.column_stack(quintic_coefficients(self.dt, d, dd, ddd, d1, dd1, ddd1))
        self._coef = [tuple(row) for row in coef.tolist()]
        self._coef_array = coef
        self._coef_columns = [np.ascontiguousarray(coef[:, j]) for j in range(6)]
        self._last = float(table[-1, 1])
        self._first = (float(table[0, 1]), float(table[0, 2]), float(table[0, 3]))

    @classmethod
    def load(cls, path: str | Path = DATA_FILE) -> "ReferenceProfile":
        """Read a table written by write_table: '# key = value' lines, one header, rows."""
        meta, rows = {}, []
        with open(path, encoding="utf-8") as fh:
            lines = fh.read().splitlines()
        body = [ln for ln in lines if ln.strip() and not ln.startswith("#")]
        for ln in lines:
            if ln.startswith("#") and "=" in ln:
                key, _, value = ln[1:].partition("=")
                meta[key.strip()] = value.strip()
        if not body or len(body[0].split(",")) != len(COLUMNS):
            raise ValueError(f"{path}: expected a header of {len(COLUMNS)} columns")
        rows = np.loadtxt(body[1:], delimiter=",", ndmin=2)
        return cls(rows, meta)

    def drag(self, t: float) -> tuple[float, float, float]:
        """(D*, D*', D*'') at time t [s]."""
        x = (t - self.t0) / self.dt
        if x > self.n:
            return self._last, 0.0, 0.0
        if x < 0.0:
            return self._first
        i = min(int(x), self.n - 1)
        s = x - i
        c0, c1, c2, c3, c4, c5 = self._coef[i]
        h = self.dt
        y = c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))))
        dy = c1 + s * (2.0 * c2 + s * (3.0 * c3 + s * (4.0 * c4 + s * 5.0 * c5)))
        ddy = 2.0 * c2 + s * (6.0 * c3 + s * (12.0 * c4 + s * 20.0 * c5))
        return y, dy / h, ddy / (h * h)

    def drag_values(self, t) -> np.ndarray:
        """D*(t) for an array of times (vectorized drag(); same values)."""
        t = np.asarray(t, dtype=float)
        x = (t - self.t0) / self.dt
        i = np.clip(np.floor(x).astype(int), 0, self.n - 1)
        s = np.clip(x - i, 0.0, 1.0)
        c0, c1, c2, c3, c4, c5 = (col.take(i) for col in self._coef_columns)  # contiguous
        y = c0 + s * (c1 + s * (c2 + s * (c3 + s * (c4 + s * c5))))
        y = np.where(x > self.n, self._last, y)
        return np.where(x < 0.0, self._first[0], y)

    @property
    def final_drag(self) -> float:
        """D* at the reference's end (its velocity trigger) [m/s^2]."""
        return self._last

    def column(self, name: str) -> np.ndarray:
        return self.table[:, [c for c, _ in COLUMNS].index(name)]

    def state(self, name: str, t) -> np.ndarray:
        """A reference state (a column name) at times t, linearly interpolated and held
        at the ends."""
        return np.interp(t, self.table[:, 0], self.column(name))


def write_table(path: str | Path, table: np.ndarray, meta: dict) -> None:
    """Write a reference table with its metadata as '# key = value' comment lines."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    header = "".join(f"# {k} = {v}\n" for k, v in meta.items())
    names = ",".join(f"{c}_{u.replace('/', 'p')}" for c, u in COLUMNS)
    with open(path, "w") as fh:
        fh.write(header)
        fh.write(names + "\n")
        np.savetxt(fh, table, delimiter=",", fmt="%.17g")


__all__ = ["COLUMNS", "DATA_FILE", "ReferenceProfile", "quintic_coefficients", "write_table"]
