"""Flight-computer timing in the master: latency on a component's outputs and jitter of its
sample instants (mock components, no FMU)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from entry_cosim.errors import ConfigurationError
from entry_cosim.master.algorithm import Settings
from entry_cosim.master.schedules import jitter_draw, jitter_offset
from tests.master.test_master import input_before_each_step, loop


def fly(scheme="gauss-seidel", n=1, d=0, K=0.8, h=0.1, stop=6.0, jitter=0.0, seed=0):
    plant, ctrl, master = loop(K=K)
    res = master.run(Settings(comm_step=h, scheme=scheme, stop_time=stop,
                              rates={"controller": n} if n != 1 else {},
                              latency={"controller": d} if d else {},
                              jitter={"controller": jitter} if jitter else {},
                              jitter_seed=seed))
    return plant, ctrl, res


def delayed_reference(n, d, K, h, steps, scheme="gauss-seidel"):
    """x' = u, exact Euler-free steps x += h u. The controller samples y at k = j n; the
    command from sample j is applied over [j n + d, (j + 1) n + d); the first one also from
    k = 0. Under Jacobi, the command read at sample j was computed from sample j - 1."""
    x = [1.0]
    for k in range(steps):
        j = max((k - d) // n, 0)  # the latest sample whose command has arrived
        if scheme == "jacobi":
            j = max(j - 1, 0)
        x.append(x[-1] + h * (-K * x[n * j]))
    return np.array(x)


@pytest.mark.parametrize("n,d", [(1, 1), (4, 1), (4, 3), (4, 4), (5, 5), (3, 2)])
def test_latency_applies_each_command_d_steps_after_its_sample(n, d):
    K, h = 0.8, 0.1
    plant, _, res = fly(n=n, d=d, K=K, h=h)
    ref = delayed_reference(n, d, K, h, len(res.time) - 1)
    np.testing.assert_allclose(res["plant.y"], ref, rtol=1e-13, atol=1e-15)
    applied = input_before_each_step(plant, "u")
    # the command changes only at k = j n + d (j >= 1)
    changes = [k for k in range(1, len(applied)) if applied[k] != applied[k - 1]]
    assert changes and all((k - d) % n == 0 and k >= n + d for k in changes)


def test_latency_of_a_full_period_is_a_one_period_command_delay():
    """L = T_c under Gauss-Seidel: the command computed at t_j is applied over
    [t_j + T_c, t_j + 2 T_c]; it is not Jacobi, whose command over [t_j, t_j + T_c] is
    computed from the sample of t_(j-1)."""
    n, K, h = 5, 0.8, 0.1
    _, _, gs = fly(n=n, d=n, K=K, h=h)
    _, _, jac = fly("jacobi", n=n, K=K, h=h)
    steps = len(gs.time) - 1
    np.testing.assert_allclose(gs["plant.y"], delayed_reference(n, n, K, h, steps), rtol=1e-13)
    np.testing.assert_allclose(jac["plant.y"], delayed_reference(n, 0, K, h, steps, "jacobi"),
                               rtol=1e-13)
    # for this linear plant, whose only state is measured, both are the same loop:
    np.testing.assert_allclose(gs["plant.y"], jac["plant.y"], rtol=1e-13)


def test_zero_latency_is_exactly_the_master_without_it():
    _, _, a = fly(n=3)
    plant, ctrl, master = loop(K=0.8)
    b = master.run(Settings(comm_step=0.1, stop_time=6.0, rates={"controller": 3},
                            latency={"controller": 0}))
    for key in a.columns:
        assert np.array_equal(a[key], b[key]), key


def test_latency_under_jacobi_adds_to_its_own_delay():
    n, d, K, h = 4, 2, 0.8, 0.1
    _, _, res = fly("jacobi", n=n, d=d, K=K, h=h)
    ref = delayed_reference(n, d, K, h, len(res.time) - 1, "jacobi")
    np.testing.assert_allclose(res["plant.y"], ref, rtol=1e-13)


def test_controller_records_what_it_computed_at_its_samples():
    """The controller's own column is its output at its sample (not the delayed copy)."""
    n, d, K = 4, 3, 0.8
    _, _, res = fly(n=n, d=d, K=K)
    y, u = res["plant.y"], res["controller.u"]
    for k in range(0, len(y) - 1, n):
        assert u[k] == pytest.approx(-K * y[k], rel=1e-15)


# -- jitter ------------------------------------------------------------------------------


def sample_steps(ctrl):
    return [(t, hh) for kind, t, hh in ctrl.calls("step")]


@pytest.mark.parametrize("n,jitter,h", [(10, 0.3, 0.1), (10, 0.45, 0.1), (20, 0.3, 0.05)])
def test_jitter_moves_samples_by_whole_steps_within_bounds(n, jitter, h):
    _, ctrl, res = fly(n=n, jitter=jitter, h=h, stop=60.0, seed=3)
    steps = sample_steps(ctrl)
    m_max = round(jitter / h)
    offsets = []
    for j, (t, hh) in enumerate(steps):
        k = round(t / h)
        assert abs(t - k * h) < 1e-9  # on the plant's grid
        m = k - j * n
        offsets.append(m)
        assert abs(m) <= m_max
        assert m == jitter_offset(3, "controller", j, jitter, h)
        if j + 1 < len(steps):  # the step given is the actual elapsed time to the next sample
            assert hh == pytest.approx(steps[j + 1][0] - t, abs=1e-9)
    assert offsets[0] == 0
    assert set(offsets) == set(range(-m_max, m_max + 1))  # every offset occurs
    assert abs(np.mean(offsets)) < 0.35 * m_max  # roughly centred (seeded, so this is fixed)


def test_jitter_is_reproducible_and_keyed_by_seed():
    _, c1, _ = fly(n=10, jitter=0.3, stop=30.0, seed=11)
    _, c2, _ = fly(n=10, jitter=0.3, stop=30.0, seed=11)
    _, c3, _ = fly(n=10, jitter=0.3, stop=30.0, seed=12)
    assert sample_steps(c1) == sample_steps(c2)
    assert sample_steps(c1) != sample_steps(c3)


def test_jitter_draws_do_not_depend_on_the_plant_step():
    """The drawn u_j depends on (seed, component, j) only; on two plant grids the sample
    instants then differ by at most half the coarser step."""
    jitter, n1, h1, n2, h2 = 0.3, 10, 0.1, 40, 0.025
    _, c1, _ = fly(n=n1, h=h1, jitter=jitter, stop=80.0, seed=5)
    _, c2, _ = fly(n=n2, h=h2, jitter=jitter, stop=80.0, seed=5)
    t1 = np.array([t for t, _ in sample_steps(c1)])
    t2 = np.array([t for t, _ in sample_steps(c2)])
    m = min(len(t1), len(t2)) - 1
    assert m > 50
    nominal = np.arange(m) * n1 * h1
    exact = nominal + np.array([jitter_draw(5, "controller", j) * jitter if j else 0.0
                                for j in range(m)])
    assert np.max(np.abs(t1[:m] - exact)) <= h1 / 2 + 1e-9
    assert np.max(np.abs(t2[:m] - exact)) <= h2 / 2 + 1e-9


def test_jitter_draw_is_uniform_on_minus_one_one():
    u = np.array([jitter_draw(0, "controller", j) for j in range(20000)])
    assert u.min() >= -1.0 and u.max() <= 1.0
    # uniform: mean 0 and variance 1/3, with 20000 draws the standard errors are 0.004, 0.002
    assert abs(u.mean()) < 0.02 and abs(u.var() - 1.0 / 3.0) < 0.01
    assert np.histogram(u, bins=10, range=(-1, 1))[0].min() > 1800


def test_jitter_with_a_sampled_linear_loop_matches_an_independent_recursion():
    n, K, h, jitter, seed = 10, 0.3, 0.1, 0.4, 9
    _, ctrl, res = fly(n=n, K=K, h=h, jitter=jitter, seed=seed, stop=40.0)
    samples = [round(t / h) for t, _ in sample_steps(ctrl)]
    x = [1.0]
    for k in range(len(res.time) - 1):
        s = max(s for s in samples if s <= k)
        x.append(x[-1] + h * (-K * x[s]))
    np.testing.assert_allclose(res["plant.y"], x, rtol=1e-13)


@pytest.mark.parametrize("settings,needle", [
    (dict(rates={"controller": 4}, latency={"controller": 5}), "latency['controller'] = 5"),
    (dict(latency={"controller": -1}), "from 0 to its sample period"),
    (dict(latency={"controller": 0.5}), "whole number"),
    (dict(rates={"controller": 10}, jitter={"controller": 0.5}), "below half its sample period"),
    (dict(jitter={"controller": -0.1}), ">= 0"),
    (dict(jitter={"controller": math.nan}), ">= 0"),
    (dict(jitter_seed=-1), "jitter_seed"),
])
def test_bad_timing_settings_are_refused(settings, needle):
    _, _, master = loop()
    with pytest.raises(ConfigurationError, match=needle.replace("[", r"\[").replace("]", r"\]")):
        master.run(Settings(comm_step=0.1, **settings))


def test_result_lists_each_sampling_components_samples():
    n, h = 10, 0.1
    _, ctrl, res = fly(n=n, jitter=0.3, stop=20.0, seed=2)
    expected = [round(t / h) for t, _ in sample_steps(ctrl)]
    assert list(res.samples["controller"]) == expected
    assert "plant" not in res.samples  # it samples every row
    _, _, plain = fly(n=n, stop=20.0)
    assert list(plain.samples["controller"]) == list(range(0, len(plain.time), n))
