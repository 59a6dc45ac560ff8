"""The data behind the figures: each figure is drawn from arrays that plots.py exposes,
checked here against answers computed another way."""

from __future__ import annotations

import copy
import csv
import math
from dataclasses import replace

import numpy as np
import pytest

from entry_cosim.entry import experiment as ex
from entry_cosim.entry import fly as flight
from entry_cosim.entry import plots
from entry_cosim.studies.sweep import plots as sweep_plots
from entry_cosim.controller import discretize, observer_matrices, stability_limit

from ..oracles import paper_reference as pr


@pytest.fixture(scope="module")
def observer_run(loop, fmu_dir):
    return flight.run(ex.EntryExperiment(fmu_dir=fmu_dir, comm_step=0.5), master=loop)


@pytest.mark.fmu
def test_run_figures_plot_the_flight_against_the_shipped_reference(observer_run, tmp_path):
    run = observer_run
    data = plots.figure_data(run)
    col = run.result.columns
    t = col["plant.state_time"]
    table = pr.QuinticReference().table  # the shipped CSV, read without the project's code
    # downrange.png: downrange minus the reference's downrange (linear in the table)
    dr = data["downrange.png"]
    np.testing.assert_array_equal(dr["time"], t)
    expected = col["plant.downrange"] - np.interp(t, table[:, 0], table[:, 7])
    np.testing.assert_allclose(dr["downrange_error"], expected, rtol=0, atol=1e-9)
    # its end value: the summary's downrange error plus (target - reference end downrange)
    end = (run.summary["downrange_error_km"] * 1e3
           + pr.TARGET_DOWNRANGE_M - np.interp(t[-1], table[:, 0], table[:, 7]))
    assert dr["downrange_error"][-1] == pytest.approx(end, abs=1e-6)
    # drag.png: D* is the quintic Hermite of the table (written again in the test)
    quintic = pr.QuinticReference()
    d = data["drag.png"]
    np.testing.assert_allclose(d["drag_ref"], [quintic(x)[0] for x in t], rtol=1e-12)
    np.testing.assert_allclose(d["drag_error"], col["plant.drag_accel"] - d["drag_ref"],
                               rtol=0, atol=1e-15)
    # the tracking error at t = 0 is zero: the flight starts on the reference
    assert abs(d["drag_error"][0]) < 1e-15
    # drag_rate.png and the bank: one point per controller sample, the trigger row left out
    e = data["drag_rate.png"]
    assert len(e["time"]) == len(t) - 1 == run.summary["communication_steps"]
    np.testing.assert_array_equal(e["time"], np.arange(len(e["time"])) * 0.5)
    np.testing.assert_allclose(e["estimate_error"], e["estimate"] - e["drag_rate"], atol=0)
    assert np.sqrt(np.mean(e["estimate_error"] ** 2)) == pytest.approx(
        run.summary["drag_rate_estimate_error_rms"], rel=1e-12)
    b = data["bank_fpa.png"]
    # at t = 0 on the reference (x1 = 0, observer at 0) the law is u = (D*'' - f) / g0
    veh = pr.Vehicle()
    lift, drag = veh.lift_drag(*veh.x0[[0, 3]])
    f, g0 = pr.paper_f_g0(drag, lift, veh.velocity, veh.flight_path_angle, veh.x0[0])
    sigma0 = math.degrees(math.acos((quintic(0.0)[2] - f) / g0))
    # measured 1e-10 relative: f is a difference of nearly equal terms, and the paper's
    # expanded form (here) and the project's factored form round differently
    assert b["bank_deg"][0] == pytest.approx(sigma0, rel=1e-9)
    assert sigma0 == pytest.approx(math.degrees(table[0, 9]), abs=1e-8)  # the design's sigma0
    np.testing.assert_allclose(b["fpa_deg"], np.degrees(col["plant.flight_path_angle"]))
    paths = plots.make_figures(run, tmp_path)
    assert sorted(p.name for p in paths) == sorted(data)


def test_monte_carlo_figure_points_are_the_rows_errors(tmp_path):
    """Fig. 11's points are runs.csv's errors of the runs that reached the trigger."""
    rows = [{"run": str(i), "status": "ok", "termination": "velocity-trigger",
             "downrange_error_km": repr(0.5 * i - 3), "altitude_error_km": repr(-0.01 * i)}
            for i in range(12)]
    rows[4].update(status="failed", termination="", downrange_error_km="",
                   altitude_error_km="")
    rows[7].update(termination="skip-out")
    path = tmp_path / "runs.csv"
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    with open(path) as fh:
        on_disk = list(csv.DictReader(fh))
    data = plots.campaign_figure_data(on_disk)
    kept = [i for i in range(12) if i not in (4, 7)]
    np.testing.assert_array_equal(data["run"], kept)
    np.testing.assert_array_equal(data["downrange_error_km"], [0.5 * i - 3 for i in kept])
    np.testing.assert_array_equal(data["altitude_error_km"], [-0.01 * i for i in kept])
    assert int(data["others"]) == 2
    assert [p.name for p in plots.campaign_figures(on_disk, tmp_path)] == [
        "fig11_errors.png", "histograms.png"]
    assert plots.campaign_figure_data(on_disk[4:5]) is None


def test_stability_map_boundary_is_the_predicted_limit():
    """Euler, complex observer roots: the limit is alpha / beta in closed form (docs/studies.md),
    alpha = l1/eps + b/eps0, beta = l1 b / (eps eps0) + l2 / eps^2; RK4: where the spectral
    radius of one RK4 step crosses 1."""
    g = pr.PAPER_GAINS
    eps, lim = sweep_plots.stability_boundary("euler", g, [0.3, 0.6])
    np.testing.assert_allclose(eps, np.linspace(0.24, 0.72, 200))
    alpha = g["l1"] / eps + g["b"] / g["eps0"]
    beta = g["l1"] * g["b"] / (eps * g["eps0"]) + g["l2"] / eps**2
    assert np.all(alpha**2 < 4 * beta)
    np.testing.assert_allclose(lim, alpha / beta, rtol=1e-12)
    eps, lim = sweep_plots.stability_boundary("rk4", g, [0.481])
    for e, t_max in zip(eps[::50], lim[::50]):
        m, n = observer_matrices(g["a"], g["b"], g["eps0"], g["l1"], g["l2"], e)
        assert t_max == stability_limit("rk4", m)
        for factor, stable in ((0.999, True), (1.001, False)):
            phi, _ = discretize(m, n, factor * t_max, "rk4")
            assert (max(abs(np.linalg.eigvals(phi))) < 1.0) == stable
    # the paper's gains: Euler 0.698 s, RK4 1.093 s (docs/studies.md)
    m = observer_matrices(g["a"], g["b"], g["eps0"], g["l1"], g["l2"], g["eps"])[0]
    assert stability_limit("euler", m) == pytest.approx(0.698, abs=5e-4)
    assert stability_limit("rk4", m) == pytest.approx(1.093, abs=5e-4)


# -- the lateral figures ----------------------------------------------------------------------

R0 = 3397.0e3


def test_reversals_are_the_sign_changes_of_the_bank():
    sigma = np.array([0.5, 0.4, -0.3, -0.2, 0.0, -0.1, 0.2, 0.0, 0.0, 0.3, -1.0])
    # a zero bank (full lift up) carries the sign before it: 2 (+ -> -), 6 (- -> +), 10
    np.testing.assert_array_equal(plots.reversal_indices(sigma), [2, 6, 10])
    assert len(plots.reversal_indices(np.abs(sigma))) == 0  # a magnitude-only law: none
    assert len(plots.reversal_indices([0.0, 0.0])) == 0


def _offset(lon, lat, heading, target_lon):
    """delta = R0 asin(t . (r x v)), written again here (the target on the equator)."""
    r = np.stack([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)])
    north = np.stack([-np.sin(lat) * np.cos(lon), -np.sin(lat) * np.sin(lon), np.cos(lat)])
    east = np.stack([-np.sin(lon), np.cos(lon), np.zeros_like(lon)])
    v = np.cos(heading) * north + np.sin(heading) * east
    n = np.cross(r.T, v.T).T
    return R0 * np.arcsin(n[0] * math.cos(target_lon) + n[1] * math.sin(target_lon))


@pytest.mark.fmu
def test_lateral_figures_draw_the_guidance_outputs(observer_run, tmp_path):
    """With the lateral outputs given (here written into the run's columns as a guidance
    with lateral logic gives them), the ground track carries the corridor and the
    velocity figure the target offset and the reversals at the bank's sign changes."""
    run = copy.copy(observer_run)
    run.experiment = replace(observer_run.experiment, controller_parameters={
        **observer_run.experiment.controller_parameters, "lateral": True})
    run.result = copy.copy(observer_run.result)
    col = run.result.columns = dict(observer_run.result.columns)
    t = col["plant.state_time"]
    v = col["plant.velocity"]
    delta = _offset(col["plant.longitude"], col["plant.latitude"], col["plant.heading"],
                    pr.TARGET_DOWNRANGE_M / R0)
    col["controller.target_offset"] = delta
    col["controller.lateral_corridor"] = np.interp(v, [503.0, 6750.0], [250.0, 7000.0])
    col["controller.bank_angle"] = observer_run.result.columns["controller.bank_angle"] * \
        np.where((t >= 50.0) & (t < 120.0), -1.0, 1.0)
    data = plots.figure_data(run)
    g, lat = data["ground_track.png"], data["lateral.png"]
    np.testing.assert_array_equal(g["crossrange_km"], col["plant.crossrange"] / 1e3)
    np.testing.assert_array_equal(g["downrange_km"], col["plant.downrange"] / 1e3)
    assert float(g["target_downrange_km"]) == pytest.approx(pr.TARGET_DOWNRANGE_M / 1e3)
    synced = slice(0, len(t) - 1)  # every row but the trigger's (one sample per 0.5 s step)
    np.testing.assert_allclose(g["corridor_km"], col["controller.lateral_corridor"][synced]
                               / 1e3)
    np.testing.assert_allclose(lat["target_offset_km"], delta[synced] / 1e3)
    # the bank never crosses 0 (it stays within (0, pi)): the reversals are the two flips
    assert np.all(observer_run.result.columns["controller.bank_angle"][synced] > 0)
    np.testing.assert_array_equal(lat["reversal_time"], [50.0, 120.0])
    np.testing.assert_allclose(lat["reversal_velocity"], v[[100, 240]])
    # near the target the offset tends to minus the crossrange (a vehicle right of the
    # target's great circle has the target on its left); measured 39.7 against 42.5 km at
    # the trigger, the velocity plane still turning
    assert delta[-1] == pytest.approx(-col["plant.crossrange"][-1], rel=0.1)
    assert plots.not_drawn(run) == {}
    paths = {p.name: p for p in plots.make_figures(run, tmp_path)}
    for name in ("ground_track.png", "lateral.png"):
        assert paths[name].stat().st_size > 10_000, name
        assert paths[name].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.fmu
def test_lateral_figures_without_the_lateral_outputs(observer_run, tmp_path):
    """A guidance without lateral logic: both figures drawn without the corridor and the
    offset (not_drawn names them); a plant without crossrange: both left out."""
    col = observer_run.result.columns
    data = plots.figure_data(observer_run)
    missing = [c for c in ("controller.target_offset", "controller.lateral_corridor")
               if c not in col]
    if missing:  # the guidance of this tree gives no lateral outputs
        assert plots.not_drawn(observer_run)["lateral.png"] == missing
        assert "corridor_km" not in data["ground_track.png"]
        assert "target_offset_km" not in data["lateral.png"]
    assert len(data["lateral.png"]["reversal_time"]) == 0  # magnitude only: no reversal
    run = copy.copy(observer_run)
    run.result = copy.copy(observer_run.result)
    run.result.columns = {k: x for k, x in col.items() if k != "plant.crossrange"}
    out = plots.left_out(run)
    assert out["ground_track.png"] == ["plant.crossrange"] == out["lateral.png"]
    assert "ground_track.png" not in plots.not_drawn(run)
    names = {p.name for p in plots.make_figures(run, tmp_path)}
    assert "drag.png" in names and not names & {"ground_track.png", "lateral.png"}


@pytest.mark.fmu
def test_summary_miss_distance_and_reversals(observer_run):
    """miss_km against the spherical Pythagoras of the flight's downrange error and
    crossrange (the target on the entry great circle); bank_reversals is the guidance's
    final output, None when it has none."""
    s = observer_run.summary
    m, dx, c = (s[k] * 1e3 / R0 for k in ("miss_km", "downrange_error_km", "crossrange_km"))
    assert abs(c) > 0.01  # the magnitude-only law turns to one side (~40 km)
    assert math.cos(m) == pytest.approx(math.cos(dx) * math.cos(c), rel=1e-14)
    assert s["miss_km"] >= abs(s["crossrange_km"])
    col = observer_run.result.columns
    if "controller.bank_reversals" in col:  # a guidance with the output, lateral logic off
        assert s["bank_reversals"] == 0 == int(col["controller.bank_reversals"][-2])
    else:
        assert s["bank_reversals"] is None


def test_campaign_lateral_histograms_when_the_rows_have_them(tmp_path):
    rows = [{"run": str(i), "status": "ok", "termination": "velocity-trigger",
             "downrange_error_km": "0.1", "altitude_error_km": "0.2",
             "crossrange_km": repr(0.1 * i - 0.5), "miss_km": repr(0.2 * i)} for i in range(10)]
    data = plots.campaign_figure_data(rows)
    np.testing.assert_array_equal(data["crossrange_km"], [0.1 * i - 0.5 for i in range(10)])
    np.testing.assert_array_equal(data["miss_km"], [0.2 * i for i in range(10)])
    paths = plots.campaign_figures(rows, tmp_path)
    assert [p.name for p in paths] == ["fig11_errors.png", "histograms.png",
                                       "lateral_histograms.png"]
    assert paths[2].stat().st_size > 10_000
    for r in rows:
        r["crossrange_km"] = r["miss_km"] = ""  # a plant without crossrange
    assert len(plots.campaign_figures(rows, tmp_path / "..")) == 2
