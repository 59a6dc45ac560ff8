"""Multi-rate co-simulation: a controller sampling every N plant steps (mock components)."""

from __future__ import annotations

import numpy as np
import pytest

from entry_cosim.errors import ConfigurationError
from entry_cosim.master.algorithm import Settings
from tests.master.test_master import input_before_each_step, loop


def run(scheme, n, K=0.8, h=0.1, stop=6.0):
    plant, ctrl, master = loop(K=K)
    rates = {"controller": n} if n else {}
    res = master.run(Settings(comm_step=h, scheme=scheme, stop_time=stop, rates=rates))
    return plant, ctrl, res


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_rate_one_is_exactly_the_single_rate_master(scheme):
    _, _, a = run(scheme, None)
    _, _, b = run(scheme, 1)
    assert np.array_equal(a.time, b.time)
    for key in a.columns:
        assert np.array_equal(a[key], b[key]), key


@pytest.mark.parametrize("n", [2, 4, 7])
def test_gauss_seidel_holds_the_command_over_the_controller_period(n):
    """x' = u with u = -K x sampled every n steps (zero delay): x_{k+1} = x_k + h u_k,
    u_k = -K x_{n floor(k/n)}."""
    K, h = 0.8, 0.1
    plant, ctrl, res = run("gauss-seidel", n, K, h)
    x = [1.0]
    for k in range(len(res.time) - 1):
        u = -K * x[n * (k // n)]
        x.append(x[-1] + h * u)
    np.testing.assert_allclose(res["plant.y"], x, rtol=1e-13, atol=1e-15)
    steps = [e for e in ctrl.log if e[0] == "step"]
    assert all(abs(hh - n * h) < 1e-12 for _, _, hh in steps)
    assert all(abs(t / (n * h) - round(t / (n * h))) < 1e-9 for _, t, _ in steps)
    assert len([e for e in plant.log if e[0] == "step"]) == len(res.time) - 1


@pytest.mark.parametrize("n", [2, 5])
def test_jacobi_delays_by_one_controller_period(n):
    """Jacobi: the command held over sample j is computed from the measurement of sample
    j - 1 (of sample 0 for j = 0)."""
    K, h = 0.8, 0.1
    plant, _, res = run("jacobi", n, K, h)
    x = [1.0]
    for k in range(len(res.time) - 1):
        j = k // n
        u = -K * x[n * max(j - 1, 0)]
        x.append(x[-1] + h * u)
    np.testing.assert_allclose(res["plant.y"], x, rtol=1e-13, atol=1e-15)
    applied = input_before_each_step(plant, "u")
    assert len(set(applied[:n])) == 1  # held over the first controller period


def test_stop_signal_and_time_still_work_multi_rate():
    _, _, res = run("gauss-seidel", 3, stop=1.0)
    assert res.ended_by == "stop-time"
    assert len(res.time) == 11


@pytest.mark.parametrize("rates,needle", [({"controller": 0}, "rates['controller'] = 0"),
                                          ({"controller": 1.5}, "whole number"),
                                          ({"rover": 2}, "unknown component 'rover'")])
def test_bad_rates_are_refused(rates, needle):
    _, _, master = loop()
    with pytest.raises(ConfigurationError, match=needle.replace("[", r"\[").replace("]", r"\]")):
        master.run(Settings(comm_step=0.1, rates=rates))
