"""Sweeps over FMU parameters and master settings."""

from __future__ import annotations

import csv
import math

import pytest

from entry_cosim.controller import GuidanceGains, observer_matrices, stability_limit
from entry_cosim.entry import experiment as ex
from entry_cosim.studies.sweep import runner as sw
from entry_cosim.cli.main import EXIT_USAGE, run_cli
from entry_cosim.errors import ConfigurationError

from ..oracles import paper_reference as pr


def test_axes_and_grid():
    a = sw.parse_axis("controller_period", "0.1, 0.5,1")
    b = sw.parse_axis("controller.observer_discretization", "exact,euler")
    assert a.values == (0.1, 0.5, 1.0) and b.values == ("exact", "euler")
    points = sw.grid([a, b])
    assert len(points) == 6 and points[1] == {"controller_period": 0.1,
                                              "controller.observer_discretization": "euler"}
    exp = sw.point_experiment(ex.EntryExperiment(), {"controller_period": 0.5,
                                                     "plant.accel_noise_std": 0.01,
                                                     "controller.eps": 0.2})
    assert exp.controller_period == 0.5
    assert exp.plant_parameters == {"accel_noise_std": 0.01}
    assert exp.controller_parameters == {"eps": 0.2}
    for bad, needle in (("controller_period", "x,1"), ("comm_step", "0.1,,0.2"),
                        ("scheme", "jacobi,jacobi")):
        with pytest.raises(ConfigurationError, match=bad):
            sw.parse_axis(bad, needle)


def test_invalid_points_are_refused_before_anything_runs(tmp_path, capsys):
    code = run_cli(["sweep", "--controller-period", "0.1,0.25", "--comm-step", "0.1",
                    "--workers", "0", "--fmu-dir", str(tmp_path / "f"), "--out",
                    str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == EXIT_USAGE and "point 1" in err and "whole multiple" in err
    assert not (tmp_path / "o").exists() and not (tmp_path / "f").exists()


@pytest.fixture(scope="module")
def small_sweep(fmu_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep")
    axes = [sw.parse_axis("controller_period", "0.5,0.8"),
            sw.parse_axis("controller.observer_discretization", "exact,euler")]
    res = sw.run_sweep(ex.EntryExperiment(fmu_dir=fmu_dir), axes, out, workers=0,
                       progress=False)
    return res, out


@pytest.mark.fmu
def test_sweep_rows_match_the_stability_prediction(small_sweep):
    res, out = small_sweep
    rows = {(r["controller_period"], r["controller.observer_discretization"]): r
            for r in res.rows}
    assert len(rows) == 4
    g = GuidanceGains()
    limit = stability_limit("euler", observer_matrices(g.a, g.b, g.eps0, g.l1, g.l2, g.eps)[0])
    for (tc, disc), r in rows.items():
        predicted = disc == "exact" or tc < limit
        assert r["observer_stable"] == predicted, (tc, disc)
        assert (r["status"] == "ok") == predicted
    # The stable points against the same loop written from the paper's equations
    # (tests/oracles/paper_reference.py, controller period T_c, observer exact over each sample).
    # Measured: peak bank rate 3e-8 relative, RMS estimate error 3e-7 relative, downrange
    # 1.3 um (the plant's RK4 truncation error).
    for tc in (0.5, 0.8):
        got, ref = rows[(tc, "exact")], pr.closed_loop(pr.Vehicle(), h=tc)
        assert got["peak_bank_rate_degps"] == pytest.approx(math.degrees(ref.peak_bank_rate),
                                                            rel=1e-6)
        assert got["saturated_fraction"] == ref.saturated_fraction == 0.0
        assert got["drag_rate_estimate_error_rms"] == pytest.approx(
            ref.rate_estimate_error_rms, rel=3e-6)
        expected_m = ref.downrange - pr.TARGET_DOWNRANGE_M
        assert abs(got["downrange_error_km"] * 1e3 - expected_m) < 1e-5
    with open(out / "sweep.csv") as fh:
        disk = list(csv.DictReader(fh))
    assert [int(r["point"]) for r in disk] == [0, 1, 2, 3]
    for name in ("sweep_errors.png",):
        assert (out / name).stat().st_size > 10_000


@pytest.mark.fmu
@pytest.mark.slow
def test_sweep_on_dask_equals_serial(small_sweep, fmu_dir, tmp_path):
    res, out = small_sweep
    axes = [sw.parse_axis("controller_period", "0.5,0.8"),
            sw.parse_axis("controller.observer_discretization", "exact,euler")]
    dask_res = sw.run_sweep(ex.EntryExperiment(fmu_dir=fmu_dir), axes, tmp_path, workers=2,
                            progress=False, plots=False)
    assert [{k: v for k, v in r.items() if k != "error"} for r in dask_res.rows] == \
        [{k: v for k, v in r.items() if k != "error"} for r in res.rows]


def test_timing_axes_become_the_experiments_settings():
    base = ex.EntryExperiment(comm_step=0.125)
    exp = sw.point_experiment(base, {"controller_period": 2.0, "latency_fraction": 0.25,
                                     "jitter": 0.25, "jitter_seed": 3})
    assert (exp.latency, exp.jitter, exp.jitter_seed) == (0.5, 0.25, 3)
    assert exp.latency_steps() == 4
    assert sw.parse_axis("jitter_seed", "1,2").values == (1, 2)
    with pytest.raises(ConfigurationError, match="whole number"):
        sw.parse_axis("jitter_seed", "1.5")
    with pytest.raises(ConfigurationError, match="not both"):
        sw.point_experiment(base, {"latency": 0.1, "latency_fraction": 0.5})
    told = sw.point_experiment(base, {"controller_period": 0.5, "accelerometer": "average-told"})
    assert told.plant_parameters == {"accel_average_period": 0.5}
    assert told.controller_parameters == {"drag_average_period": 0.5}
    plain = sw.point_experiment(base, {"controller_period": 0.5, "accelerometer": "average"})
    assert plain.plant_parameters == {"accel_average_period": 0.5}
    assert plain.controller_parameters == {}
    with pytest.raises(ConfigurationError, match="accelerometer"):
        sw.point_experiment(base, {"accelerometer": "gyro"})


def test_predicted_radius_follows_the_points_timing():
    """The sweep's prediction is controller.timing's for the point's T_c, L, averaging."""
    from entry_cosim.controller.timing import spectral_radius

    g = GuidanceGains()
    base = ex.EntryExperiment(comm_step=0.125)
    for point, kw in (({"controller_period": 2.0, "latency_fraction": 0.5},
                       dict(period=2.0, latency=1.0)),
                      ({"controller_period": 1.0, "accelerometer": "average"},
                       dict(period=1.0, averaging=True)),
                      ({"controller_period": 1.5, "accelerometer": "average-told"},
                       dict(period=1.5, averaging=True, compensated=True))):
        exp = sw.point_experiment(base, point)
        assert sw.predicted_radius(exp) == spectral_radius(g, **kw)
    other = ex.EntryExperiment(controller_fmu="elsewhere/Guidance.fmu")
    assert sw.predicted_radius(other) == ""
