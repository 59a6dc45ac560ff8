"""Guidance paths and branches the other guidance tests do not enter: the Python computer
and the C guidance walked together where the walks of test_guidance_spec do not go (an
integrating accelerometer with the range update, the range update freezing mid-walk); the
observer over sample periods that change from sample to sample (a jittered computer); the
range update at exactly zero range to go."""

from __future__ import annotations

import numpy as np
import pytest
from entry_cosim.controller.modes import K_MAX, RangeUpdate, RangeUpdateSettings, raw_scale
from entry_cosim.controller.observer import HighGainObserver, discretize, observer_matrices

from tests.controller.test_computer_spec import INPUT_NAMES, OUTPUT_NAMES, PROFILE, _inputs, _walk_c, \
    _walk_python

pytestmark = pytest.mark.fmu

# the walk's downrange input is 0.97 S*(t): a target 3 km + 0.97 S*(120 s) away from the
# start puts the range to go under the 3 km freeze range at t = 120 s, inside the 200 s walk
FREEZE_AT = 120.0
TARGET = 0.97 * float(PROFILE.state("downrange", np.array([FREEZE_AT]))[0]) + 3.0e3

WALKS = {
    # the accelerometer's mean brought forward with the guidance's own D*' + xh2, both
    # scaled by k: only a moving k tells k D*' from D*'
    "time,window,update": ({"drag_average_period": 0.5, "range_update": True}, 0.5),
    "energy,window,update": ({"indexing": "energy", "drag_average_period": 0.5,
                              "range_update": True, "observer_discretization": "euler"}, 0.5),
    # the scale freezes at t = 120 s: held from that sample on, not updated once more
    "time,update,freeze": ({"range_update": True, "target_downrange": TARGET,
                            "range_update_time_constant": 5.0}, 0.1),
}


@pytest.mark.parametrize("case", list(WALKS))
def test_the_c_guidance_walks_as_the_python_computer_where_the_spec_walks_do_not(
        native_guidance_fmu, case):
    """As test_guidance_spec's walk (same tolerances: measured worst 5e-13 relative, the
    range-update scale bit for bit), on the cases it leaves out."""
    params, h = WALKS[case]
    u = _inputs(h, int(round(200.0 / h)))
    py = _walk_python(params, h, u)
    c = _walk_c(native_guidance_fmu, params, h, u)
    i_scale = OUTPUT_NAMES.index("range_scale")
    assert np.array_equal(py[:, i_scale], c[:, i_scale])
    rel = np.max(np.abs(py - c), axis=0) / np.maximum(np.max(np.abs(py), axis=0), 1e-300)
    assert max(rel) <= 1e-12, rel
    k = py[:, i_scale]
    assert np.max(np.abs(k - 1.0)) > 1e-3  # the scale moved
    if "freeze" in case:
        togo = TARGET - u[:, INPUT_NAMES.index("downrange")]
        first = int(np.argmax(togo < 3.0e3))  # the sample at which it freezes
        assert 0 < first < len(k) - 10
        # the scale of sample n + 1 is the one left by the step after sample n: frozen at
        # sample `first`, so every later sample has the scale of sample `first`
        assert k[first - 1] != k[first - 2]  # moving before
        assert np.all(k[first:] == k[first])


def test_the_observer_follows_a_period_that_changes_every_sample():
    """Periods 0.1, 0.13, 0.1, 0.07, ... (a jittered computer): each step uses its own
    (Phi, Gamma), computed here from discretize() for that period and applied by hand."""
    a, b, eps0, l1, l2, eps = 1.982, 3.0, 5.0, 2.0, 1.0, 0.481
    obs = HighGainObserver(a, b, eps0, l1, l2, eps, "exact")
    m, n = observer_matrices(a, b, eps0, l1, l2, eps)
    x = np.zeros(2)
    periods = [0.1, 0.13, 0.1, 0.07, 0.07, 0.13, 0.1] * 5
    for i, period in enumerate(periods):
        x1 = 0.3 * np.sin(0.4 * i) + 0.1
        phi, gam = discretize(m, n, period, "exact")
        x = phi @ x + gam * x1
        obs.step(x1, period)
        assert obs.x1_hat == pytest.approx(x[0], rel=1e-12, abs=1e-15)
        assert obs.x2_hat == pytest.approx(x[1], rel=1e-12, abs=1e-15)


def test_the_range_update_at_exactly_the_target():
    """R = 0 (at the target): k_raw = K_MAX as for R < 0, not a division by zero."""
    assert raw_scale(5e3, 0.0) == K_MAX
    upd = RangeUpdate(RangeUpdateSettings(time_constant=1.0, freeze_range=0.0))
    upd.step(5e3, 0.0, 0.1)  # R = 0 is not below a freeze range of 0
    assert not upd.frozen and upd.scale == pytest.approx(1.0 + (1 - np.exp(-0.1)) * (K_MAX - 1))
