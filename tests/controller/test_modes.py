"""Tests of the guidance modes' numerics (controller/modes.py) and of the regression
analysis (cosim/studies/campaign/analysis.py): energy-indexed error dynamics against finite differences of
the plant along tightly integrated trajectories, the energy-indexed reference against the
time-indexed one, the range update against its closed form, and the regression against
synthetic data with a known answer."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from entry_cosim.studies.campaign.analysis import regress
from entry_cosim.controller import GuidanceModel, ReferenceProfile, drag_dynamics, parameters
from entry_cosim.controller.modes import (K_MAX, K_MIN, EnergyReference, RangeUpdate,
                                          RangeUpdateSettings, energy_reference_terms,
                                          raw_scale, specific_energy, time_range_to_go)
from entry_cosim.plant import (DEG, Coefficients, EntryFlight, PlantParameters, aerodynamics,
                               derivatives, drag_rate)

DISPERSED = PlantParameters(density_factor=1.15, cd_factor=0.8, mass_factor=1.03, cl_factor=1.2)


def analytic_reference(energy):
    """A smooth D*(E) with known derivatives: D* = A exp(-E / E0) (E0 = 4e6 m^2/s^2)."""
    a, e0 = 2.0, 4.0e6
    d = a * math.exp(-energy / e0)
    return d, -d / e0, d / (e0 * e0)


def x1_along(x0, sigma, span, c, mu):
    """x1 = D - D*(E) at t = span from x0 with sigma held (DOP853, rtol 1e-13)."""
    if span == 0.0:
        x = x0
    else:
        sol = solve_ivp(lambda t, x: derivatives(t, x, sigma, c), (0.0, span), x0,
                        method="DOP853", rtol=1e-13, atol=1e-12)
        assert sol.success
        x = sol.y[:, -1]
    drag = aerodynamics(x[0], x[3], c)[1]
    return drag - analytic_reference(specific_energy(x[3], x[0], mu))[0]


@pytest.fixture(scope="module")
def dispersed_states():
    flight = EntryFlight(DISPERSED)
    out = []
    for t in (70.0, 110.0, 150.0):
        flight.advance(t, 55.0 * DEG)
        out.append(np.array(flight.x))
    return out


def test_energy_indexed_error_dynamics_match_finite_differences(dispersed_states):
    """x1' = D' - D*_eff' and x1'' = f + g0 u - D*_eff'' (modes.py, E2-E5) for a dispersed
    vehicle, against Richardson-extrapolated central differences of x1 along the plant's
    own flight (the guidance's model knows nothing of the dispersion)."""
    p = DISPERSED
    c = Coefficients(p)
    model = GuidanceModel(scale_height=p.scale_height, mu=p.mu)
    for x in dispersed_states:
        r, _lon, _lat, v, gamma, _chi = x
        _rho, drag, lift, _g = aerodynamics(r, v, c)
        d_dot = drag_rate(x, c)
        f, g0 = drag_dynamics(drag, lift, v, gamma, r, model)
        d_e = analytic_reference(specific_energy(v, r, p.mu))
        _d, eff1, eff2 = energy_reference_terms(d_e, drag, d_dot, v, gamma, r, p.mu)
        for sigma in (0.0, 60.0 * DEG, 150.0 * DEG):
            def fd2(h):
                return (x1_along(x, sigma, -h, c, p.mu) - 2.0 * x1_along(x, sigma, 0.0, c, p.mu)
                        + x1_along(x, sigma, h, c, p.mu)) / (h * h)

            def fd1(h):
                return (x1_along(x, sigma, h, c, p.mu) - x1_along(x, sigma, -h, c, p.mu)) / (2 * h)

            second = (4.0 * fd2(0.1) - fd2(0.2)) / 3.0
            first = (4.0 * fd1(0.1) - fd1(0.2)) / 3.0
            model_second = f + g0 * math.cos(sigma) - eff2
            # measured agreement: <= 2e-9 relative (first), <= 3e-8 (second); the energy
            # terms D*_eff'' are 5-50 % of x1'' at these states, so leaving one out fails
            assert first == pytest.approx(d_dot - eff1, rel=1e-7, abs=1e-10)
            assert model_second == pytest.approx(second, rel=1e-6, abs=1e-9), (sigma, r)


@pytest.fixture(scope="module")
def profiles():
    ref = ReferenceProfile.load()
    return ref, EnergyReference(ref)


def test_energy_reference_agrees_with_time_reference_along_the_reference(profiles):
    """Evaluated at the reference's own energy E(t) between nodes, D*(E) equals D*(t) (both
    are quintic interpolants of the same flight) and D*_E E' equals D*'(t)."""
    ref, energy_ref = profiles
    p = PlantParameters()
    t = ref.table[:, 0]
    mid = 0.5 * (t[:-1] + t[1:])[200:-5:97]  # mid-interval times, away from the first nodes
    for tm in mid:
        v = ref.state("velocity", tm)
        r = p.planet_radius + ref.state("altitude", tm)
        e = specific_energy(float(v), float(r), p.mu)
        d_t, dd_t, _ = ref.drag(tm)
        d_e, slope, _ = energy_ref.drag(e)
        # linear interpolation of V and h between nodes limits the agreement: ~1e-6 relative
        assert d_e == pytest.approx(d_t, rel=1e-4)
        assert -slope * d_t * float(v) == pytest.approx(dd_t, rel=2e-3, abs=1e-4)
    # at nodes the table's values come back exactly (polynomial end conditions)
    for i in (10, 500, 1500, 2200):
        e = ref.column("energy")[i]
        assert energy_ref.drag(e)[0] == pytest.approx(ref.column("drag")[i], rel=1e-12)
    # ends: before the first node the first values, after the last D* held, slopes 0
    assert energy_ref.drag(ref.column("energy")[0] + 1.0)[0] == ref.column("drag")[0]
    assert energy_ref.drag(ref.column("energy")[-1] - 1e5) == (ref.column("drag")[-1], 0.0, 0.0)


def test_energy_reference_slopes_match_finite_differences(profiles):
    _ref, energy_ref = profiles
    for e in (9.0e6, 5.0e6, 0.0, -8.0e6, -12.0e6):  # E0 ~ 1.06e7, Ef ~ -1.24e7 m2/s2
        h = 50.0
        fd1 = (energy_ref.drag(e + h)[0] - energy_ref.drag(e - h)[0]) / (2 * h)
        fd2 = (energy_ref.drag(e + h)[1] - energy_ref.drag(e - h)[1]) / (2 * h)
        assert energy_ref.drag(e)[1] == pytest.approx(fd1, rel=1e-5)
        assert energy_ref.drag(e)[2] == pytest.approx(fd2, rel=1e-4)


def test_reference_range_to_go_in_energy_and_time(profiles):
    ref, energy_ref = profiles
    s = ref.column("downrange")
    i = 1000
    assert energy_ref.range_to_go(ref.column("energy")[i]) == pytest.approx(s[-1] - s[i], abs=1e-6)
    assert time_range_to_go(ref, ref.table[i, 0]) == pytest.approx(s[-1] - s[i], abs=1e-6)
    assert energy_ref.range_to_go(ref.column("energy")[-1] - 1.0) == 0.0


def test_range_update_filter_has_its_closed_form():
    """R*/R held at 0.8: k(n) = 0.8 + 0.2 exp(-n T / tau) exactly (exact discretization)."""
    tau, period = 7.0, 0.1
    upd = RangeUpdate(RangeUpdateSettings(time_constant=tau, freeze_range=1e3))
    for n in range(1, 301):
        upd.step(0.8 * 400e3, 400e3, period)
        if n in (1, 70, 300):
            assert upd.scale == pytest.approx(0.8 + 0.2 * math.exp(-n * period / tau), rel=1e-12)
    assert not upd.frozen


def test_range_update_freezes_and_clips():
    upd = RangeUpdate(RangeUpdateSettings(time_constant=1.0, freeze_range=20e3))
    for _ in range(100):
        upd.step(100e3, 50e3, 0.1)  # ratio 2 (at the upper clip)
    held = upd.scale
    assert held == pytest.approx(K_MAX - (K_MAX - 1.0) * math.exp(-10.0), rel=1e-12)
    upd.step(10e3, 19e3, 0.1)  # below the freeze range: held from now on
    assert upd.frozen and upd.scale == held
    upd.step(100e3, 100e3, 0.1)
    assert upd.scale == held
    assert raw_scale(1e3, 1e6) == K_MIN and raw_scale(5e5, 1e3) == K_MAX
    assert raw_scale(1e3, -5.0) == K_MAX and raw_scale(3e5, 4e5) == 0.75
    assert parameters.problems({"range_update_time_constant": 0.0})
    assert parameters.problems({"range_update_freeze_range": -1.0})


# -- the regression ---------------------------------------------------------------------

def test_regression_recovers_known_coefficients_and_shares():
    """y = 1 + 3 a - 0.5 b + noise, a, b independent: the coefficients come back, a explains
    most of the variance (its R^2 alone is 9 var(a) / var(y)), b's partial R^2 is its share
    of what a leaves, and a pure-noise term explains nothing."""
    rng = np.random.default_rng(11)
    n = 20000
    a, b, z = rng.normal(size=n), rng.normal(size=n), rng.normal(size=n)
    noise = 0.3 * rng.normal(size=n)
    y = 1.0 + 3.0 * a - 0.5 * b + noise
    out = regress(y, {"a": a, "b": b, "z": z})
    assert out["intercept"] == pytest.approx(1.0, abs=0.01)
    assert out["terms"]["a"]["coef"] == pytest.approx(3.0, abs=0.01)
    assert out["terms"]["b"]["coef"] == pytest.approx(-0.5, abs=0.01)
    var_y = 9.0 + 0.25 + 0.09
    assert out["terms"]["a"]["r2_alone"] == pytest.approx(9.0 / var_y, abs=0.01)
    assert out["terms"]["b"]["r2_partial"] == pytest.approx(0.25 / 0.34, abs=0.02)
    assert out["terms"]["z"]["r2_partial"] < 1e-3
    assert out["r2"] == pytest.approx(1 - 0.09 / var_y, abs=0.003)


def test_range_to_trigger_corrects_for_the_height_offset(profiles):
    """On the reference (r = r*(E)) the range to the trigger is R*(E); a vehicle dr higher
    reaches V_f at an energy g_f dr above E_f and has g_f dr / D*_f less to fly."""
    ref, energy_ref = profiles
    p = PlantParameters()
    i = 1200
    e = ref.column("energy")[i]
    r_ref = p.planet_radius + ref.column("altitude")[i]
    assert energy_ref.reference_radius(e, p.mu) == pytest.approx(r_ref, abs=1e-3)
    assert energy_ref.range_to_trigger(e, r_ref, p.mu) == pytest.approx(
        energy_ref.range_to_go(e), abs=1e-3)
    r_f = p.planet_radius + ref.column("altitude")[-1]
    g_f = p.mu / r_f**2
    dr = 2000.0
    expected = energy_ref.range_to_go(e) - g_f * dr / ref.column("drag")[-1]
    assert energy_ref.range_to_trigger(e, r_ref + dr, p.mu) == pytest.approx(expected, abs=1e-3)


def test_analysis_command_line(tmp_path, capsys):
    """python -m entry_cosim.studies.campaign.analysis RUNS.csv: the regression as JSON; a missing file or a
    file without the dispersion columns is a one-line error with exit code 2."""
    import csv
    import json

    from entry_cosim.studies.campaign.analysis import main

    rng = np.random.default_rng(5)
    path = tmp_path / "runs.csv"
    names = ["plant.mass_factor", "plant.density_factor", "plant.cl_factor", "plant.cd_factor"]
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["run"] + names + ["downrange_error_km", "altitude_error_km",
                                      "saturated_fraction", "termination", "status"])
        for i in range(50):
            m, d, cl, cd = rng.uniform(0.8, 1.2, 4)
            lb = math.log(d * cd / m)
            w.writerow([i, m, d, cl, cd, -100.0 * lb, 9.35 * lb, rng.uniform(), "velocity-trigger",
                        "ok"])
    assert main([str(path)]) == 0
    out = json.loads(capsys.readouterr().out)
    fit = out["downrange_error_km"]["terms"]["ln_ballistic"]
    assert fit["coef"] == pytest.approx(-100.0, rel=1e-9) and fit["r2_alone"] == pytest.approx(1.0)
    assert main([str(tmp_path / "none.csv")]) == 2
    assert "none.csv" in capsys.readouterr().err
