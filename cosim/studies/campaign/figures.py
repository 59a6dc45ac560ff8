"""A campaign's figures from runs.csv in chunks, in memory that does not grow with its runs.

Fig. 11 and the floor figure are scatter plots of the runs that reached the velocity trigger:
up to FIGURE_SAMPLE of them are drawn, every one in a campaign that small, else a sample
(columns.Sample: the runs with the smallest hash of (seed, run), the same whatever order
they finished in; the title says how many are shown). The histograms count every run: their
40 bins are np.histogram's over the values' min and max, found while sampling, and the
counts are added chunk by chunk in a second pass over the file (the same counts as
np.histogram of all the values). Drawing is entry/plots.py's, from the record its
campaign_figure_data builds for rows in memory.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .columns import CHUNK_ROWS, Histogram, Moments, Sample, histogram_edges, numbers
from .stats import reached_trigger, scan
from ...entry.plots import (HISTOGRAM_BINS, HISTOGRAMS, FloorPoints, draw_campaign_figures,
                            floor_figure)

FIGURE_SAMPLE = 10_000  # runs drawn in a scatter plot: ~0.6 MB of samples
SAMPLED = ("downrange_error_km", "altitude_error_km", "crossrange_km", "miss_km", "floor_km",
           "altitude_floor_km", "lift_drag")
_READ = SAMPLED[:-1] + ("plant.cl_factor", "plant.cd_factor")


class FigureSample:
    """The first pass (beside the summary's): the sample of the runs at the trigger, their
    count and the others', each histogram's range, and the floor figure's std."""

    names = ("run", "status", "termination") + _READ

    def __init__(self, seed: int, k: int = FIGURE_SAMPLE):
        self.sample = Sample(k, seed, SAMPLED)
        self.total = self.count = 0
        self.ranges = {h: Moments() for h in HISTOGRAMS}  # of the finite values
        self.floor_count, self.floor_error = 0, Moments()

    def add(self, chunk: dict) -> None:
        mask = reached_trigger(chunk)
        self.total += len(mask)
        self.count += int(mask.sum())
        x = {n: numbers(chunk[n])[0][mask] for n in _READ}
        x["lift_drag"] = x["plant.cl_factor"] / x["plant.cd_factor"]
        for h in HISTOGRAMS:
            self.ranges[h].add(x[h][np.isfinite(x[h])])
        f = np.isfinite(x["floor_km"])
        self.floor_count += int(f.sum())
        self.floor_error.add(x["downrange_error_km"][f])
        run = np.array([int(r) for r, m in zip(chunk["run"], mask) if m], dtype=np.int64)
        self.sample.add(run, {n: x[n] for n in SAMPLED})

    def floor_points(self) -> FloorPoints | None:
        if self.floor_count == 0:
            return None
        s = self.sample.in_run_order()
        f = np.isfinite(s["floor_km"])
        m = self.floor_error
        return FloorPoints(s["lift_drag"][f], s["downrange_error_km"][f], s["floor_km"][f],
                           s["altitude_error_km"][f], s["altitude_floor_km"][f],
                           m.std() if m.count > 1 else float("nan"), self.floor_count)


class FigureHistograms:
    """The second pass: each histogram's counts over the edges of its range."""

    names = ("status", "termination") + HISTOGRAMS

    def __init__(self, ranges: dict[str, Moments], bins: int = HISTOGRAM_BINS):
        self.hist = {h: Histogram(histogram_edges(m.minimum, m.maximum, bins)) if m.count
                     else None for h, m in ranges.items()}

    def add(self, chunk: dict) -> None:
        mask = reached_trigger(chunk)
        for h, hist in self.hist.items():
            if hist is not None:
                x = numbers(chunk[h])[0][mask]
                hist.add(x[np.isfinite(x)])

    def result(self) -> dict:
        return {h: None if v is None else (v.counts, v.edges) for h, v in self.hist.items()}


def figure_data(runs_csv: str | Path, first: FigureSample,
                chunk_rows: int = CHUNK_ROWS) -> dict | None:
    """campaign_figure_data's record of the campaign in runs_csv, from its first pass and a
    second over the file for the histograms; None when no run reached the trigger."""
    if first.count == 0:
        return None
    hist = FigureHistograms(first.ranges)
    scan(runs_csv, [hist], chunk_rows)
    s = first.sample.in_run_order()
    return {"run": s["run"], **{k: s[k] for k in HISTOGRAMS},
            "others": np.array(first.total - first.count), "count": first.count,
            "histograms": hist.result()}


def campaign_plots(runs_csv: str | Path, out: Path, first: FigureSample,
                   floor_label: str | None, chunk_rows: int = CHUNK_ROWS) -> list[Path]:
    """Fig. 11, the histograms and (floor_label: the mode's label, the floor on) the floor
    figure of the campaign in runs_csv; the paths written."""
    files = draw_campaign_figures(figure_data(runs_csv, first, chunk_rows), out)
    if floor_label is not None:
        points = first.floor_points()
        fig = floor_figure({floor_label: points}, out / "floor_errors.png") if points else None
        files += [fig] if fig is not None else []
    return files


__all__ = ["FIGURE_SAMPLE", "FigureHistograms", "FigureSample", "campaign_plots",
           "figure_data"]
