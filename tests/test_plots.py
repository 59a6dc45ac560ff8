"""The data behind the figures: each figure is drawn from arrays that plots.py exposes,
checked here against answers computed another way."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from entry_cosim import experiment as ex
from entry_cosim import flight
from entry_cosim import plots
from entry_cosim.controller import discretize, observer_matrices, stability_limit

from . import paper_reference as pr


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
    eps, lim = plots.stability_boundary("euler", g, [0.3, 0.6])
    np.testing.assert_allclose(eps, np.linspace(0.24, 0.72, 200))
    alpha = g["l1"] / eps + g["b"] / g["eps0"]
    beta = g["l1"] * g["b"] / (eps * g["eps0"]) + g["l2"] / eps**2
    assert np.all(alpha**2 < 4 * beta)
    np.testing.assert_allclose(lim, alpha / beta, rtol=1e-12)
    eps, lim = plots.stability_boundary("rk4", g, [0.481])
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
