"""runs.csv by columns, a chunk of rows at a time, and the streaming accumulators that a
campaign's summary and figures are made of: the client's memory stays flat in the number of
runs (issue 27; the rows it used to keep cost ~3.1 kB each).

- read_chunks(path, names): the cells of the named columns, CHUNK_ROWS rows at a time (a
  column the file does not have reads as blank cells); rows_in(path): how many rows it holds.
- numbers(cells): a column's cells as (float64 values, present) with a blank cell absent.
- Moments: count, mean, sum of squared deviations, min, max, min |x|, max |x| of a stream of
  chunks. Each chunk's moments are numpy's own (x.mean(), sum((x - mean)²)); chunks combine by
  the pairwise update of Chan, Golub and LeVeque (1979). One chunk gives numpy's x.mean() and
  x.std(ddof=1) bit for bit; several agree with them to rounding (the summation order differs:
  a relative difference of ~1e-16 measured, tests/studies/test_streamed_summary.py).
- Largest: the m largest values seen, for a high percentile: percentile(n, q) is numpy's
  default ('linear') np.percentile of all n values, exactly, when the m kept hold the order
  statistics it interpolates (m = largest_needed(n_max, q), 1 % of the runs + 2 for p99).
- Sample: a fixed-size sample of rows, those with the k smallest priorities, a hash of
  (seed, run): deterministic in the seed and the same whatever order the rows arrive in
  (Dask finishes runs in any order); every row while there are at most k.
- Histogram: counts over fixed bin edges, added chunk by chunk (the same counts as
  np.histogram of all the values over those edges).
"""

from __future__ import annotations

import csv
import math
from operator import itemgetter
from pathlib import Path
from typing import Iterable, Iterator, Sequence

import numpy as np

CHUNK_ROWS = 4096  # rows per chunk: ~3 MB of cells for a dozen columns


def read_chunks(path: str | Path, names: Sequence[str],
                chunk_rows: int = CHUNK_ROWS) -> Iterator[dict[str, list[str]]]:
    """{name: cells} of chunk_rows rows at a time (the last chunk shorter), in file order."""
    if chunk_rows < 1:
        raise ValueError(f"chunk_rows = {chunk_rows}: must be at least 1")
    with open(path, newline="", encoding="utf-8") as fh:
        reader = csv.reader(fh)
        header = next(reader, None)
        if header is None:
            return
        have = [n for n in names if n in header]
        get = itemgetter(*[header.index(n) for n in have]) if have else None
        buf: list = []
        for fields in reader:
            buf.append(get(fields) if get is not None else ())
            if len(buf) == chunk_rows:
                yield _columns(buf, names, have)
                buf = []
        if buf:
            yield _columns(buf, names, have)


def _columns(buf: list, names: Sequence[str], have: list[str]) -> dict[str, list[str]]:
    if len(have) == 1:
        buf = [(v,) for v in buf]  # itemgetter of one index gives the cell, not a tuple
    cols = dict(zip(have, (list(c) for c in zip(*buf)))) if have else {}
    return {n: cols[n] if n in cols else [""] * len(buf) for n in names}


def rows_in(path: str | Path) -> int:
    """The rows of a runs.csv (its lines after the header), counted without parsing."""
    lines = 0
    with open(path, "rb") as fh:
        while block := fh.read(1 << 20):
            lines += block.count(b"\n")
    return max(0, lines - 1)


def numbers(cells: Iterable) -> tuple[np.ndarray, np.ndarray]:
    """(values, present): float(cell), and False (value nan) where a cell is blank or None."""
    cells = list(cells)
    present = np.fromiter((c is not None and c != "" for c in cells), bool, len(cells))
    values = np.fromiter((float(c) if p else math.nan for c, p in zip(cells, present)),
                         float, len(cells))
    return values, present


class Moments:
    """count, mean, standard deviation (ddof 1), min, max, min |x|, max |x| of all values
    added (see the module docstring for how chunks combine)."""

    def __init__(self):
        self.count = 0
        self.mean = 0.0
        self.m2 = 0.0
        self.minimum = math.inf
        self.maximum = -math.inf
        self.min_abs = math.inf
        self.max_abs = -math.inf

    def add(self, x) -> None:
        x = np.asarray(x, dtype=float)
        nb = len(x)
        if nb == 0:
            return
        mb = float(x.mean())
        m2b = float(np.sum((x - mb) ** 2))
        a = np.abs(x)
        self.minimum = min(self.minimum, float(x.min()))
        self.maximum = max(self.maximum, float(x.max()))
        self.min_abs = min(self.min_abs, float(a.min()))
        self.max_abs = max(self.max_abs, float(a.max()))
        if self.count == 0:
            self.mean, self.m2, self.count = mb, m2b, nb
            return
        n = self.count + nb
        delta = mb - self.mean
        self.mean += delta * nb / n
        self.m2 += m2b + delta * delta * self.count * nb / n
        self.count = n

    def std(self) -> float:
        """Standard deviation with ddof 1; 0.0 for fewer than two values (as the summary
        has always said it)."""
        return math.sqrt(self.m2 / (self.count - 1)) if self.count > 1 else 0.0


def largest_needed(n_max: int, q: float) -> int:
    """How many of the largest values percentile(n, q) needs for any n <= n_max."""
    if n_max < 1:
        return 1
    return n_max - math.floor((n_max - 1) * (q / 100)) + 2


class Largest:
    """The m largest values added (exact: every one that can be among them is kept)."""

    def __init__(self, m: int):
        self.m = max(1, int(m))
        self.kept = np.empty(0)

    def add(self, x) -> None:
        both = np.concatenate([self.kept, np.asarray(x, dtype=float)])
        if len(both) > self.m:
            both = np.partition(both, len(both) - self.m)[len(both) - self.m:]
        self.kept = both

    def percentile(self, n: int, q: float) -> float:
        """np.percentile(all n values, q) (method 'linear'), from the largest kept: the
        virtual index (n - 1) q / 100, its two neighbouring order statistics and numpy's
        _lerp, in the same float64 operations."""
        top = np.sort(self.kept)
        quantile = q / 100
        virtual = (n - 1) * quantile
        if virtual >= n - 1:
            return float(top[-1])
        lo = math.floor(virtual)
        start = n - len(top)  # the rank of top[0] among the n
        if lo < start:
            raise ValueError(f"percentile {q} of {n} values needs {n - lo} of the largest; "
                             f"{len(top)} kept")
        a, b = float(top[lo - start]), float(top[lo + 1 - start])
        gamma = virtual - lo
        diff = b - a
        return b - diff * (1 - gamma) if gamma >= 0.5 else a + diff * gamma


_MASK = np.uint64(0xFFFFFFFFFFFFFFFF)


def priority(seed: int, runs) -> np.ndarray:
    """A 64-bit hash of each (seed, run): splitmix64's finalizer (a bijection, so distinct
    runs never tie) of run + seed * 2^64/phi."""
    z = np.asarray(runs, dtype=np.uint64)
    with np.errstate(over="ignore"):
        z = z + np.uint64((int(seed) * 0x9E3779B97F4A7C15) & 0xFFFFFFFFFFFFFFFF)
        z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
        z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
        z = z ^ (z >> np.uint64(31))
    return z & _MASK


class Sample:
    """A fixed-size sample of rows: the (at most) k with the smallest priority(seed, run);
    columns: the names of the float columns each sampled row keeps."""

    def __init__(self, k: int, seed: int, columns: Sequence[str]):
        self.k, self.seed, self.columns = int(k), int(seed), tuple(columns)
        self.run = np.empty(0, dtype=np.int64)
        self.prio = np.empty(0, dtype=np.uint64)
        self.values = {c: np.empty(0) for c in self.columns}
        self.seen = 0

    def add(self, run, values: dict[str, np.ndarray]) -> None:
        run = np.asarray(run, dtype=np.int64)
        self.seen += len(run)
        self.run = np.concatenate([self.run, run])
        self.prio = np.concatenate([self.prio, priority(self.seed, run)])
        for c in self.columns:
            self.values[c] = np.concatenate([self.values[c], np.asarray(values[c], float)])
        if len(self.run) > self.k:
            keep = np.argpartition(self.prio, self.k - 1)[:self.k]
            self._take(keep)

    def _take(self, idx) -> None:
        self.run, self.prio = self.run[idx], self.prio[idx]
        self.values = {c: v[idx] for c, v in self.values.items()}

    def in_run_order(self) -> dict[str, np.ndarray]:
        """{"run": ..., column: ...} of the sample, sorted by run."""
        order = np.argsort(self.run, kind="stable")
        return {"run": self.run[order], **{c: v[order] for c, v in self.values.items()}}


class Histogram:
    """Counts over fixed edges (those np.histogram(x, bins) draws for bins=int over the
    values' min and max: histogram_edges)."""

    def __init__(self, edges: np.ndarray):
        self.edges = np.asarray(edges, dtype=float)
        self.counts = np.zeros(len(self.edges) - 1, dtype=np.int64)

    def add(self, x) -> None:
        x = np.asarray(x, dtype=float)
        if len(x):
            self.counts += np.histogram(x, bins=self.edges)[0]


def histogram_edges(minimum: float, maximum: float, bins: int) -> np.ndarray:
    """The edges np.histogram(x, bins) uses for values x of this min and max."""
    return np.histogram_bin_edges(np.array([minimum, maximum]), bins=bins)


__all__ = ["CHUNK_ROWS", "Histogram", "Largest", "Moments", "Sample", "histogram_edges",
           "largest_needed", "numbers", "priority", "read_chunks", "rows_in"]
