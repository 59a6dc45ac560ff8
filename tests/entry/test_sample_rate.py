"""Sample-rate studies through the real FMUs: multi-rate loop, observer discretization,
accelerometer noise."""

from __future__ import annotations

import numpy as np
import pytest

from entry_cosim.controller import GuidanceGains, discretize, observer_matrices, stability_limit
from entry_cosim.entry import experiment as ex
from entry_cosim.entry.checks import check
from entry_cosim.entry import fly as flight
from entry_cosim.errors import ConfigurationError, CosimulationError
from entry_cosim.plant.sensors import standard_normal

from ..oracles import paper_reference as pr

pytestmark = pytest.mark.fmu

DISPERSED = {"density_factor": 1.1, "cd_factor": 0.9}
G = GuidanceGains()


def fly(loop, fmu_dir, **kw):
    plant = kw.pop("plant", {})
    ctrl = kw.pop("controller", {})
    return flight.run(ex.EntryExperiment(fmu_dir=fmu_dir, plant_parameters=plant,
                                     controller_parameters=ctrl, **kw), master=loop)


def test_controller_period_equal_to_the_step_is_the_single_rate_loop(loop, fmu_dir):
    a = fly(loop, fmu_dir, comm_step=0.5)
    b = fly(loop, fmu_dir, comm_step=0.5, controller_period=0.5)
    for key in a.result.columns:
        assert np.array_equal(a.result[key], b.result[key]), key


def test_multi_rate_dispersed_case_matches_monolithic_held_command(loop, fmu_dir):
    """h_p = 0.05 s, T_c = 1 s against the loop written from the paper's equations with the
    command held over each T_c (tests/oracles/paper_reference.py, DOP853 at rtol 1e-12). Measured:
    0.08 um downrange, 3 nm altitude (the plant's RK4 at 0.05 s); tolerances ~10x that."""
    run = fly(loop, fmu_dir, plant=DISPERSED, comm_step=0.05, controller_period=1.0)
    ref = pr.closed_loop(pr.Vehicle(**DISPERSED), h=1.0)
    assert run.summary["controller_period_s"] == 1.0
    assert abs(run.summary["final_downrange_km"] * 1e3 - ref.downrange) < 1e-6
    assert abs(run.summary["final_altitude_km"] * 1e3 - ref.altitude) < 5e-8
    assert abs(run.summary["final_time_s"] - ref.time) < 1e-9
    # the command really is held: the bank angle changes only at controller samples
    sigma = run.result["controller.bank_angle"][:-1]
    changes = np.flatnonzero(np.diff(sigma)) + 1
    assert np.all(changes % 20 == 0)


def test_controller_period_must_be_a_whole_multiple(fmu_dir):
    with pytest.raises(ConfigurationError, match="whole multiple"):
        check(ex.EntryExperiment(fmu_dir=fmu_dir, comm_step=0.1, controller_period=0.25))


def test_euler_stability_limit_is_where_the_spectral_radius_crosses_one():
    m, n = observer_matrices(G.a, G.b, G.eps0, G.l1, G.l2, G.eps)
    alpha = G.l1 / G.eps + G.b / G.eps0
    beta = G.l1 * G.b / (G.eps * G.eps0) + G.l2 / G.eps**2
    assert alpha**2 < 4 * beta  # complex roots for the paper's gains: the limit is alpha/beta
    t_max = stability_limit("euler", m)
    assert t_max == pytest.approx(alpha / beta, rel=1e-12)
    for method in ("euler", "rk4"):
        limit = stability_limit(method, m)
        for factor, stable in ((0.99, True), (1.01, False)):
            phi, _ = discretize(m, n, factor * limit, method)
            assert (max(abs(np.linalg.eigvals(phi))) < 1.0) == stable, (method, factor)
    phi, _ = discretize(m, n, 5 * t_max, "exact")
    assert max(abs(np.linalg.eigvals(phi))) < 1.0


def test_euler_observer_goes_unstable_in_flight_past_its_limit(loop, fmu_dir):
    """Paper gains: T_euler = 0.698 s. T_c = 0.6 s stays stable, 0.8 s diverges; exact is
    stable at 0.8 s."""
    m, _ = observer_matrices(G.a, G.b, G.eps0, G.l1, G.l2, G.eps)
    t_max = stability_limit("euler", m)
    assert t_max == pytest.approx(0.698, abs=5e-4)  # alpha / beta (docs/studies.md)
    below = fly(loop, fmu_dir, comm_step=0.1, controller_period=0.6,
                controller={"observer_discretization": "euler"})
    assert below.summary["observer_stable"] and below.summary["termination"] == "velocity-trigger"
    exact = fly(loop, fmu_dir, comm_step=0.1, controller_period=0.8)
    assert exact.summary["observer_stable"]
    assert abs(exact.summary["downrange_error_km"]) < 1.0
    with pytest.raises(CosimulationError, match="observer diverged") as info:
        fly(loop, fmu_dir, comm_step=0.1, controller_period=0.8,
            controller={"observer_discretization": "euler"})
    # the result so far travels with the error: every point up to the failed step
    # (measured: the observer diverges at the 250th sample, t = 199.2 s)
    partial = info.value.partial
    assert partial.time[-1] == pytest.approx(199.2, abs=1e-9)
    np.testing.assert_allclose(partial.time, np.arange(len(partial.time)) * 0.1, atol=1e-9)


def test_noise_seen_by_the_controller_does_not_depend_on_the_plant_step(loop, fmu_dir):
    noise = {"accel_noise_std": 0.05, "noise_seed": 11}
    seen = {}
    for h in (0.01, 0.1):
        run = fly(loop, fmu_dir, plant=noise, comm_step=h, controller_period=0.1)
        col = run.result.columns
        n = round(0.1 / h)
        k = slice(0, -1, n)  # controller samples, less the event row
        seen[h] = (col["plant.drag_accel"] - col["plant.drag_accel_true"])[k]
        t = run.result.time[k]
    m = min(len(seen[0.01]), len(seen[0.1]))
    assert m > 2000
    np.testing.assert_allclose(seen[0.01][:m], seen[0.1][:m], rtol=0, atol=1e-12)
    # and it is the documented sequence: std * n(seed, channel 0, floor(t / sensor_period))
    expected = [0.05 * standard_normal(11, 0, int(round(x / 0.01))) for x in t[:m]]
    np.testing.assert_allclose(seen[0.1][:m], expected, rtol=0, atol=1e-12)
    # std 0.05 over m > 2000 samples: within 5 % (4.5 standard errors of a std estimate)
    assert np.std(seen[0.1]) == pytest.approx(0.05, rel=0.05)


def test_bias_and_quantization_of_the_accelerometers(loop, fmu_dir):
    run = fly(loop, fmu_dir, plant={"accel_bias": 0.01, "accel_quantization": 0.05},
              comm_step=1.0)
    col = run.result.columns
    meas, true = col["plant.drag_accel"], col["plant.drag_accel_true"]
    np.testing.assert_allclose(meas / 0.05, np.round(meas / 0.05), atol=1e-9)
    assert np.all(np.abs(meas - (true + 0.01)) <= 0.025 + 1e-12)


@pytest.mark.parametrize("tc,h,n", [(0.3, 0.1, 3), (0.7, 0.1, 7), (0.1 * 3, 0.1, 3),
                                    (0.9, 0.3, 3), (0.6, 0.2, 3), (0.1, 0.1, 1)])
def test_a_period_that_is_an_exact_multiple_is_taken_whatever_its_quotient_rounds_to(tc, h, n):
    """T_c = N h in decimal is not N h in binary: 0.3 / 0.1 = 2.9999999999999996, 0.7 / 0.1
    = 7.000000000000001. Each is the multiple it says (a floor or a test of equality would
    refuse 0.3 or take 2), and a latency of a whole T_c is allowed, L = T_c exactly."""
    e = ex.EntryExperiment(comm_step=h, controller_period=tc)
    assert e.controller_rate() == n
    assert ex.EntryExperiment(comm_step=h, controller_period=tc, latency=tc).latency_steps() == n
    assert ex.EntryExperiment(comm_step=h, controller_period=tc, latency=h).latency_steps() == 1


@pytest.mark.parametrize("tc", [0.3 * (1 + 2e-9), 0.35, 0.05])
def test_a_period_off_the_multiple_is_refused(tc):
    """Beyond 1e-9 of the nearest multiple, between two, or below h: refused, naming T_c."""
    with pytest.raises(ConfigurationError, match="controller period T_c"):
        ex.EntryExperiment(comm_step=0.1, controller_period=tc).controller_rate()
    with pytest.raises(ConfigurationError, match="latency L"):
        ex.EntryExperiment(comm_step=0.1, controller_period=0.3, latency=0.3 + 0.1).latency_steps()


def test_the_controller_samples_every_nth_row_at_an_exact_multiple(loop, fmu_dir):
    """h = 0.1 s, T_c = 0.3 s: the guidance samples at rows 0, 3, 6, ... (not every 2nd or
    4th), held between: its outputs change only at those rows."""
    run = fly(loop, fmu_dir, comm_step=0.1, controller_period=0.3, stop_time=30.0)
    # the period as flown, N h (0.30000000000000004 in binary), not the 0.3 given
    assert run.summary["controller_period_s"] == pytest.approx(0.3, rel=1e-15)
    bank = run.result["controller.bank_angle"]
    rows = np.arange(len(bank))
    held = rows % 3 != 0
    assert np.array_equal(bank[held], bank[rows[held] - rows[held] % 3])
    assert len(np.unique(bank[::3])) > len(bank[::3]) // 2  # and it does change at samples
