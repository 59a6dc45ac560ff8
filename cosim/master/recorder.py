"""The master's observer: what a run records, one row per communication point.

The master hands the recorder the outputs after each exchange (record) and asks it for the
record at the end, or at a failure (record_so_far); the recorder steps nothing and decides nothing.
A row is [t_k, every output of every component in the system's order]; column(component,
output) is an output's place in it, which the master's stop checks read. A column is a float
array, except an Int64/UInt64 output's (int64/uint64: no value is rounded through a double)
and a String/Binary output's (an object array of str; Binary as hex), as each component's
output_kinds says (absent: floats).
"""

from __future__ import annotations

import numpy as np

from . import live_rows


class Recorder:
    """Rows of floats, kept as Python lists while running (appending a list is cheaper than
    writing a numpy row) and turned into one array at the end."""

    def __init__(self, components):
        self.names = [f"{c.name}.{n}" for c in components for n in c.output_names]
        self._first = {}
        col = 1
        for c in components:
            self._first[c.name] = col
            col += len(c.output_names)
        self._index = {c.name: c for c in components}
        self.width = len(self.names) + 1
        self.kinds = [k for c in components
                      for k in (getattr(c, "output_kinds", None) or ("float",) * len(
                          c.output_names))]
        self._plain = all(k == "float" for k in self.kinds)
        self.data: list[list[float]] = []
        self._live = self._header = None  # shared: the rows (or None), the header (stream)

    def stream(self, components, n_rows: int, t0: float, h: float) -> None:
        """Copy each row (or its time) also into a shared file, when this process keeps
        one (live_rows.py: entry-cosim run's flight, a campaign's workers)."""
        self._live, self._header = live_rows.array(components, n_rows, self.width, t0, h)

    @property
    def live_header(self):
        """The shared header (live_rows), or None: where the schedule says whom it steps."""
        return self._header

    def column(self, component: str, output: str) -> int:
        """The row position of component.output."""
        c = self._index[component]
        return self._first[component] + c.output_names.index(output)

    def record(self, t: float, outputs) -> list[float]:
        """Add the row of time t from every component's outputs (lists, in order)."""
        row = [t]
        for o in outputs:
            row += o
        self.data.append(row)
        if self._header is not None:
            if self._live is not None:
                self._live[len(self.data) - 1] = row
            self._header[live_rows.WHERE + 1] = t
        return row

    def record_so_far(self, sampled=None):
        """(time, {"component.output": values}, samples) of the rows so far, as arrays;
        sampled: {component: base steps at which it sampled}, of which those inside the
        record are kept."""
        if self._plain:
            rows = np.array(self.data, dtype=float).reshape(len(self.data), self.width)
            columns = {n: rows[:, i + 1] for i, n in enumerate(self.names)}
        else:
            rows = np.array([r[0] for r in self.data], dtype=float).reshape(-1, 1)
            dtypes = {"Int64": np.int64, "UInt64": np.uint64, "text": object}
            columns = {n: np.array([r[i + 1] for r in self.data],
                                   dtype=dtypes.get(k, float))
                       for i, (n, k) in enumerate(zip(self.names, self.kinds))}
        samples = {c: np.array([i for i in ks if i < len(rows)], dtype=int)
                   for c, ks in (sampled or {}).items()}
        return rows[:, 0], columns, samples


__all__ = ["Recorder"]
