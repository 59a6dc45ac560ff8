"""The figures say what they show: the error curves' end values and the summary's end
errors both in the titles (they are measured against different things), the modes that are
on, the corridor only when the lateral logic steers by it, axis labels with units; and a
run owns its figures in its output folder (a previous run's stale ones removed, said)."""

from __future__ import annotations

import copy
import io
from dataclasses import replace

import numpy as np
import pytest

from entry_cosim.entry import plots
from entry_cosim.studies.sweep import plots as sweep_plots
from entry_cosim.entry.experiment import EntryExperiment
from entry_cosim.entry.fly import run
from entry_cosim.fmu_src import progress

pytestmark = pytest.mark.fmu


@pytest.fixture(scope="module")
def native_run(native_plant_fmu, native_guidance_fmu, fmu_dir):
    return run(EntryExperiment(fmus="native", fmu_dir=fmu_dir, comm_step=0.5))


@pytest.fixture
def drawn(monkeypatch):
    """{file name: the matplotlib figure} of every figure saved while the test runs."""
    figs = {}
    real = plots.save

    def keep(fig, path, dpi=110):
        figs[path.name] = fig
        return real(fig, path, dpi)

    monkeypatch.setattr(plots, "save", keep)
    monkeypatch.setattr(sweep_plots, "save", keep)
    return figs


def _titles(fig) -> str:
    parts = [fig._suptitle.get_text() if fig._suptitle else ""]
    parts += [ax.get_title() for ax in fig.axes]
    return " ".join(" ".join(parts).split())


def test_error_titles_give_the_curve_end_and_the_summary_end(native_run, tmp_path, drawn):
    plots.make_figures(native_run, tmp_path)
    data, s = plots.figure_data(native_run), native_run.summary
    down = _titles(drawn["downrange.png"])
    curve_end = data["downrange.png"]["downrange_error"][-1]
    assert f"end {curve_end:.3f} m" in down, down
    assert f"{s['downrange_error_km'] * 1e3:.3f} m" in down, down
    assert abs(curve_end - s["downrange_error_km"] * 1e3) > 0.1  # two different numbers
    alt = _titles(drawn["altitude.png"])
    assert f"end {data['altitude.png']['altitude_error'][-1]:.3f} m" in alt, alt
    assert f"{s['altitude_error_km'] * 1e3:.3f} m" in alt, alt
    assert "lateral logic" not in down  # the default flight: nothing on to name


def test_corridor_only_with_the_lateral_logic_and_the_modes_named(native_run, tmp_path,
                                                                   drawn):
    assert "controller.lateral_corridor" in native_run.result.columns  # output even when off
    off = plots.figure_data(native_run)
    assert "corridor_km" not in off["ground_track.png"] and "corridor_km" not in off[
        "lateral.png"]
    plots.make_figures(native_run, tmp_path / "off")
    assert "lateral logic is off" in _titles(drawn["ground_track.png"])
    lateral = copy.copy(native_run)
    lateral.experiment = replace(native_run.experiment,
                                 controller_parameters={"lateral": True, "indexing": "energy"},
                                 plant_parameters={"bank_rate_limit": 0.2})
    on = plots.figure_data(lateral)
    corridor = on["ground_track.png"]["corridor_km"]
    np.testing.assert_allclose(corridor, native_run.result["controller.lateral_corridor"][
        :len(corridor)] / 1e3, rtol=1e-15)
    plots.make_figures(lateral, tmp_path / "on")
    for name in ("drag.png", "downrange.png", "ground_track.png"):
        text = _titles(drawn[name])
        assert "lateral logic on, bank actuator on, energy indexing" in text, (name, text)
    ylabel = drawn["lateral.png"].axes[0].get_ylabel()
    assert "crossrange" in ylabel and "offset" in ylabel and "[km]" in ylabel


def test_a_run_removes_the_figures_a_previous_one_left(native_run, tmp_path):
    """A previous run drew drag_rate.png; this one cannot (no estimate column): the old file
    goes, and the command line is told; a file of the user's own stays."""
    (tmp_path / "drag_rate.png").write_bytes(b"old")
    (tmp_path / "mine.png").write_bytes(b"user's")
    partial = copy.copy(native_run)
    partial.result = copy.copy(native_run.result)
    partial.result.columns = {k: v for k, v in native_run.result.columns.items()
                              if k != "controller.drag_rate_estimate"}
    out = io.StringIO()
    with progress.reporting(out, "entry-cosim run"):
        paths = plots.make_figures(partial, tmp_path)
    assert "drag_rate.png" not in {p.name for p in paths}
    assert not (tmp_path / "drag_rate.png").exists() and (tmp_path / "mine.png").exists()
    assert out.getvalue().startswith("entry-cosim run: removed drag_rate.png from ")
    assert len(out.getvalue().splitlines()) == 1


def test_floor_legend_names_the_indexing():
    assert plots.indexing_label("time") == "time indexing"
    assert plots.indexing_label("energy + range update") == "energy indexing + range update"
    assert plots.indexing_label("mine") == "mine"


def test_sweep_axes_have_units_and_plain_ticks(tmp_path, drawn):
    from entry_cosim.studies.sweep.runner import parse_axis

    axes = [parse_axis("controller_period", "0.5,1,2,5,10,20,60")]
    rows = [{"controller_period": t, "status": "ok", "downrange_error_km": 1e-3 * t,
             "drag_rate_estimate_error_rms": 1e-5 * t} for t in (0.5, 1, 2, 5, 10, 20, 60)]
    sweep_plots.sweep_figures(rows, axes, tmp_path)
    fig = drawn["sweep_errors.png"]
    fig.canvas.draw()
    for ax in fig.axes:
        assert ax.get_xlabel() == "controller period T_c [s]"
        labels = [t.get_text() for t in ax.get_xticklabels()]
        assert labels == ["0.5", "1", "2", "5", "10", "20", "60"], labels
    assert sweep_plots.axis_label("plant.density_factor").startswith("plant.density_factor")
