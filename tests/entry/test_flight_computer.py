"""A flight computer's timing through the real FMUs: latency against the predicted stability
limit, jitter, and the integrating accelerometer."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

from entry_cosim.entry import experiment as ex
from entry_cosim.entry.checks import check
from entry_cosim.entry import fly as flight
from entry_cosim.controller.timing import spectral_radius
from entry_cosim.errors import ConfigurationError
from entry_cosim.plant import Coefficients, EntryFlight, PlantParameters, aerodynamics, derivatives

from tests.entry.test_sample_rate import G, fly  # one flight helper for both


@pytest.mark.fmu
@pytest.mark.parametrize("T,L", [(1.0, 1.0), (1.5, 0.375), (2.0, 0.0)])
def test_predicted_stable_points_fly_without_saturating(loop, fmu_dir, T, L):
    assert spectral_radius(G, T, L) < 0.99
    s = fly(loop, fmu_dir, comm_step=T / 4, controller_period=T, latency=L).summary
    assert s["termination"] == "velocity-trigger"
    assert s["saturated_fraction"] == 0.0
    assert s["drag_error_rms"] < 5e-3  # [m/s^2] measured 1.2e-3 to 3.6e-3


@pytest.mark.fmu
@pytest.mark.parametrize("T,L", [(2.0, 1.0), (3.0, 1.5), (4.0, 0.0)])
def test_predicted_unstable_points_reach_the_bank_limit_in_flight(loop, fmu_dir, T, L):
    """rho > 1.04: the unstable mode (a ~25 s oscillation of the drag error) grows by more
    than 80 times over the flight and drives the bank into a limit cycle at its limits."""
    rho = spectral_radius(G, T, L)
    assert rho > 1.04
    s = fly(loop, fmu_dir, comm_step=T / 4, controller_period=T, latency=L).summary
    assert s["saturated_fraction"] > 0.03  # measured 0.034 to 0.21
    stable = fly(loop, fmu_dir, comm_step=T / 4, controller_period=T).summary
    assert s["drag_error_rms"] > 1.5 * stable["drag_error_rms"] or L == 0.0


@pytest.mark.fmu
def test_latency_must_be_a_multiple_of_the_step_within_the_period(fmu_dir):
    for kw, needle in ((dict(latency=0.15), "whole multiple"),
                       (dict(latency=0.3, controller_period=0.2), "T_c = 0.2 s"),
                       (dict(latency=-0.1), "0 <= L")):
        with pytest.raises(ConfigurationError, match=needle):
            check(ex.EntryExperiment(fmu_dir=fmu_dir, **kw))
    with pytest.raises(ConfigurationError, match="half its sample period"):
        check(ex.EntryExperiment(fmu_dir=fmu_dir, controller_period=0.5, jitter=0.3))


@pytest.mark.fmu
def test_jitter_is_the_same_whatever_the_plant_step(loop, fmu_dir):
    """The drawn sample offsets depend on (seed, sample) only: with the plant's step 0.1 s
    and 0.05 s the actual sample times differ by at most 0.05 s."""
    a = fly(loop, fmu_dir, comm_step=0.1, controller_period=1.0, jitter=0.3, jitter_seed=8)
    b = fly(loop, fmu_dir, comm_step=0.05, controller_period=1.0, jitter=0.3, jitter_seed=8)
    ta = a.result.time[a.result.samples["controller"]]
    tb = b.result.time[b.result.samples["controller"]]
    m = min(len(ta), len(tb))
    assert m > 200
    assert np.max(np.abs(ta[:m] - tb[:m])) <= 0.05 + 1e-9
    assert len(set(np.round(np.diff(ta), 9))) >= 5  # jittered
    assert a.summary["jitter_s"] == 0.3 and a.summary["jitter_seed"] == 8


# -- integrating accelerometer -----------------------------------------------------------


@pytest.mark.parametrize("period,step", [(1.0, 0.1), (0.5, 0.3), (0.25, 1.0)])
def test_average_accelerometer_is_the_window_mean_of_the_true_drag(period, step):
    """Against quad over a dense solve_ivp of the same constant-bank flight (DOP853,
    rtol 1e-12): the output at t is the mean drag of the last completed window
    [(j-1) P, j P], j = floor(t / P). Windows end inside substeps (step 0.3, P = 0.5) and
    several end inside one step (step 1, P = 0.25). Measured: 1.2e-10 relative."""
    sigma = 1.0
    p = PlantParameters(accel_average_period=period)
    averaged, plain = EntryFlight(p), EntryFlight(PlantParameters())
    c = Coefficients(p)
    sol = solve_ivp(lambda t, x: derivatives(t, x, sigma, c), (0, 150), list(averaged.x),
                    method="DOP853", rtol=1e-12, atol=1e-9, dense_output=True)

    def drag(t):
        x = sol.sol(t)
        return aerodynamics(x[0], x[3], c)[1]

    worst = 0.0
    for k in range(1, int(140 / step)):
        t = k * step
        averaged.advance(t, sigma)
        plain.advance(t, sigma)
        assert averaged.x == plain.x  # the averaging does not touch the integration
        out = averaged.outputs()
        j = math.floor(t / period + 1e-9)
        if j == 0:
            assert out["drag_accel"] == pytest.approx(drag(0.0), rel=1e-12)
            continue
        ref = quad(drag, (j - 1) * period, j * period, epsabs=1e-14, epsrel=1e-12)[0] / period
        worst = max(worst, abs(out["drag_accel"] - ref) / ref)
        assert out["lift_accel"] == pytest.approx(out["drag_accel"] * 0.18, rel=1e-12)
        assert out["drag_accel_true"] == pytest.approx(drag(t), rel=1e-8)
    assert worst < 1e-8


def test_average_period_is_checked():
    assert any("accel_average_period" in s for s in PlantParameters(
        accel_average_period=-1.0).problems())


@pytest.mark.fmu
def test_average_accelerometer_through_the_fmus(loop, fmu_dir):
    """With P = T_c the guidance sees at each sample the mean drag over the period before:
    compared with a Hermite quadrature of the recorded true drag and drag rate."""
    T = 1.0
    run = fly(loop, fmu_dir, comm_step=0.1, controller_period=T,
              plant={"accel_average_period": T})
    col, time = run.result.columns, run.result.time
    d, dd = col["plant.drag_accel_true"], col["plant.drag_rate"]
    h = 0.1
    cell = h / 2 * (d[:-1] + d[1:]) + h * h / 12 * (dd[:-1] - dd[1:])  # per step, 4th order
    rows = run.result.samples["controller"]
    for k in rows[1:-1]:
        if time[k] > run.summary["final_time_s"] - 1e-9:
            break
        mean = cell[k - 10:k].sum() / T
        assert col["plant.drag_accel"][k] == pytest.approx(mean, rel=2e-7)
    inst = fly(loop, fmu_dir, comm_step=0.1, controller_period=T).summary
    # the lag is real: it moves the end point
    assert abs(run.summary["downrange_error_km"] - inst["downrange_error_km"]) > 1e-3


@pytest.mark.fmu
def test_telling_the_guidance_about_the_averaging_removes_the_lag(loop, fmu_dir):
    """An integrating accelerometer with P = T_c = 1 s lags the drag by P/2: uncompensated
    it costs kilometres (measured 3.87 km vs 23 m instantaneous); with
    controller.drag_average_period = P the guidance brings the mean forward with its own
    rate estimate and lands within 10 m of the instantaneous case (measured 1.3 m apart)."""
    T = 1.0
    inst = fly(loop, fmu_dir, controller_period=T).summary
    lag = fly(loop, fmu_dir, controller_period=T, plant={"accel_average_period": T}).summary
    told = fly(loop, fmu_dir, controller_period=T, plant={"accel_average_period": T},
               controller={"drag_average_period": T}).summary
    assert abs(lag["downrange_error_km"]) > 1.0
    assert abs(told["downrange_error_km"] - inst["downrange_error_km"]) < 0.010
    assert told["drag_rate_estimate_error_rms"] < 3 * inst["drag_rate_estimate_error_rms"]
    assert lag["drag_rate_estimate_error_rms"] > 100 * inst["drag_rate_estimate_error_rms"]


@pytest.mark.fmu
def test_campaign_flies_with_latency_and_jitter(fmu_dir, tmp_path):
    """mc takes the timing options as run does: every draw flown with the delayed command
    (and jittered samples) ends where a single run of the same draw ends."""
    from entry_cosim.studies.campaign import runner as mc
    from entry_cosim.studies.campaign.config import CampaignConfig

    base = ex.EntryExperiment(fmu_dir=fmu_dir, comm_step=0.5, controller_period=1.0,
                              latency=0.5, jitter=0.2, jitter_seed=3)
    cfg = CampaignConfig(runs=2, seed=5, base=base, floor=False)
    res = mc.run_campaign(cfg, tmp_path / "mc", workers=0, progress=False, plots=False)
    plain = mc.run_campaign(CampaignConfig(runs=2, seed=5, floor=False, base=ex.EntryExperiment(
        fmu_dir=fmu_dir, comm_step=0.5, controller_period=1.0)), tmp_path / "plain", workers=0,
        progress=False, plots=False)
    for row, other in zip(sorted(res.rows, key=lambda r: int(r["run"])),
                          sorted(plain.rows, key=lambda r: int(r["run"]))):
        assert row["status"] == "ok"
        single = flight.run(cfg.run_experiment(cfg.draw(int(row["run"])))).summary
        assert float(row["downrange_error_km"]) == pytest.approx(single["downrange_error_km"],
                                                                 abs=1e-9)
        assert float(row["downrange_error_km"]) != float(other["downrange_error_km"])
