"""Plant branches the other plant tests do not enter: the sensor's sample index at instants
t = k P computed in floating point (where t / P falls a few ulps below k), and the bank
angle's wrap exactly at the ends of its range [-pi, pi)."""

from __future__ import annotations

import math

import pytest
from entry_cosim.plant.actuator import wrap_angle
from entry_cosim.plant.sensors import DRAG, measure, sample_index, standard_normal


@pytest.mark.parametrize("period", [0.1, 0.05, 0.3, 0.7])
def test_the_sample_index_at_k_periods_is_k(period):
    """t = k P as a master computes it (k * P): for P = 0.1, 0.7 / 0.1 = 6.999999999999999,
    so an index taken by floor(t / P) alone would give 6 at t = 0.7 and the sensor would
    hold the previous sample's noise there. Counted by hand: several of the first 3000 k
    are such instants for each period here."""
    misses = sum(math.floor(k * period / period) != k for k in range(3000))
    assert misses > 0  # the case exists for this period (so the test checks something)
    assert all(sample_index(k * period, period) == k for k in range(3000))
    # and just before the instant the previous sample still holds
    assert all(sample_index(k * period - 1e-6, period) == k - 1 for k in range(1, 3000))


def test_the_noise_at_a_sample_instant_is_that_samples_draw():
    """measure() at t = 7 x 0.1 s is true + bias + std n_7 (n_7 computed here from the
    counter-based generator), not n_6."""
    seed, std, bias = 12, 0.3, 0.02
    got = measure(5.0, 7 * 0.1, DRAG, std, bias, 0.0, 0.1, seed)
    assert got == 5.0 + bias + std * standard_normal(seed, DRAG, 7)
    assert got != 5.0 + bias + std * standard_normal(seed, DRAG, 6)


@pytest.mark.parametrize("x,want", [
    (-math.pi, -math.pi),  # the closed end stays
    (math.pi, -math.pi),  # the open end wraps to the closed one
    (3.0 * math.pi, -math.pi),
    (-3.0 * math.pi, -math.pi),
    (0.0, 0.0),
    (2.0 * math.pi, 0.0),
    (-0.5, -0.5),
    (math.pi - 1e-12, math.pi - 1e-12),
])
def test_wrap_angle_is_in_minus_pi_to_pi_open_at_pi(x, want):
    assert wrap_angle(x) == pytest.approx(want, abs=1e-12)
    assert -math.pi <= wrap_angle(x) < math.pi


# -- the C plant and the Python plant where the other comparisons do not go ---------------

TABLE_2_CORNER = {"mass_factor": 0.96, "density_factor": 1.12, "cl_factor": 0.78,
                  "cd_factor": 1.21}


def test_c_and_python_plants_agree_with_every_table_2_factor_off_nominal(native_plant_fmu,
                                                                         plant_fmu):
    """All four dispersion factors at once (the other comparisons disperse density and C_D
    only): the same end state and lift trace (tolerances of test_c_plant; measured: equal
    to the bit). A factor one plant ignores moves the lift by its own ratio."""
    import numpy as np

    from tests.fmu_src.test_c_plant import INCLINED, assert_same_end, open_loop

    params = {**INCLINED, **TABLE_2_CORNER}
    py = open_loop(plant_fmu, "bank_angle", math.radians(60.0), params, 1.0, "termination")
    c = open_loop(native_plant_fmu, "bank_cmd_deg", 60.0, params, 1.0, "flight_end")
    assert py.final("plant.termination") == c.final("plant.flight_end") == 1
    assert_same_end(py, c)
    x, y = np.asarray(py["plant.lift_accel"]), np.asarray(c["plant.lift_acc"])
    assert len(x) == len(y) and np.max(np.abs(x - y)) <= 1e-12 * np.max(np.abs(x))
    # L / D = (L/D)_nominal * cl_factor / cd_factor at every row, in both
    ratio = y[1:] / np.asarray(c["plant.drag_acc"])[1:]
    nominal = 0.18  # the plant's lift_to_drag start value
    assert np.allclose(ratio, nominal * 0.78 / 1.21, rtol=1e-12)


def test_a_window_longer_than_the_step_reports_the_first_drag_until_it_completes(
        native_plant_fmu, plant_fmu):
    """accel_average_period 2.5 s with h = 1 s (the other comparisons have windows no longer
    than a step): at t = 0, 1, 2 s no window has completed, so both plants report the
    instantaneous drag at t0; at 3 s the mean over [0, 2.5] s (between the drags at 0 and
    2.5 s, as the drag rises monotonically), the same in both."""
    import numpy as np

    from tests.fmu_src.test_c_plant import INCLINED, open_loop

    params = {**INCLINED, "accel_average_period": 2.5}
    py = open_loop(plant_fmu, "bank_angle", math.radians(60.0), params, 1.0, "termination")
    c = open_loop(native_plant_fmu, "bank_cmd_deg", 60.0, params, 1.0, "flight_end")
    true = np.asarray(py["plant.drag_accel_true"])
    for res, name in ((py, "plant.drag_accel"), (c, "plant.drag_acc")):
        d = np.asarray(res[name])
        assert np.all(d[:3] == true[0]), name
        assert true[0] < d[3] < true[3], name
        assert d[3] != d[2]
    x, y = np.asarray(py["plant.drag_accel"]), np.asarray(c["plant.drag_acc"])
    assert np.max(np.abs(x - y)) <= 1e-12 * np.max(np.abs(x))


@pytest.mark.parametrize("params,bank_deg,code", [
    ({"initial_flight_path_angle": math.radians(-80.0)}, 180.0, 2),  # ground impact
    ({"initial_flight_path_angle": math.radians(-1.0), "lift_to_drag": 0.5}, 0.0, 3),  # skip-out
])
def test_c_plant_ends_at_the_ground_and_at_skip_out_as_the_python_plant(
        native_plant_fmu, plant_fmu, params, bank_deg, code):
    """The other two events (test_plant checks them on the Python plant against DOP853; the
    C plant is compared at the velocity trigger only): the same code, end time and state
    (tolerances of test_c_plant; measured: equal to the bit)."""
    from tests.fmu_src.test_c_plant import assert_same_end, open_loop

    py = open_loop(plant_fmu, "bank_angle", math.radians(bank_deg), params, 1.0, "termination")
    c = open_loop(native_plant_fmu, "bank_cmd_deg", bank_deg, params, 1.0, "flight_end")
    assert py.final("plant.termination") == c.final("plant.flight_end") == code
    assert_same_end(py, c)
    want = 0.0 if code == 2 else 150e3  # the ground, or the skip-out altitude (default)
    assert abs(c.final("plant.altitude") - want) < 1e-6
