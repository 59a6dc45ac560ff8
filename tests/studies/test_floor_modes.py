"""The physical floor (cosim/studies/floor.py) and the guidance modes (indexing, range_update)
through the real FMUs: the floor against an independent solve_ivp of the constant-bank
flight, the modes on a dispersed case against its floor, a small campaign's floor columns,
and Boolean parameters typed as true/false/1/0."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from entry_cosim.entry import experiment as ex
from entry_cosim.system.assignments import parse_assignment
from entry_cosim.entry.checks import check
from entry_cosim.entry import fly as flight
from entry_cosim.entry.summary import TARGET_ALTITUDE, TARGET_DOWNRANGE, reference
from entry_cosim.studies.campaign.runner import run_campaign
from entry_cosim.studies.campaign.config import PAPER_MC_GAINS, CampaignConfig
from entry_cosim.errors import ConfigurationError
from entry_cosim.studies.floor import (FLOOR_COLUMNS, FULL_DOWN, FULL_UP, FloorFlyer, downrange_floor,
                               floor_row)
from entry_cosim.plant import Coefficients, PlantParameters, derivatives

pytestmark = pytest.mark.fmu

# A heavy-drag, low-L/D draw inside Table 2 (rho C_D / m = 1.49, L/D = 0.118): full lift up
# ends short of the target, so its floor is negative.
SHORT = {"density_factor": 1.1, "cd_factor": 1.3, "mass_factor": 0.96, "cl_factor": 0.85}
REACHABLE = {"density_factor": 0.88, "cd_factor": 0.85, "mass_factor": 1.02, "cl_factor": 1.05}


def constant_bank_end(params: dict, sigma: float):
    """(termination, downrange [m], altitude [m], drag [m/s^2]) of the plant ODE with sigma
    held, DOP853 rtol 1e-12, to the trigger or the ground."""
    p = PlantParameters(**params)
    c = Coefficients(p)

    def trigger(t, x):
        return x[3] - p.trigger_velocity

    def ground(t, x):
        return x[0] - p.planet_radius

    trigger.terminal = ground.terminal = True
    trigger.direction = ground.direction = -1
    x0 = [p.planet_radius + p.initial_altitude, 0.0, 0.0, p.initial_velocity,
          p.initial_flight_path_angle, p.initial_heading]
    sol = solve_ivp(lambda t, x: derivatives(t, x, sigma, c), (0, 2000), x0, method="DOP853",
                    rtol=1e-12, atol=1e-9, events=(trigger, ground))
    if len(sol.t_events[0]):
        xf = sol.y_events[0][0]
        from entry_cosim.plant import aerodynamics

        return 1, p.planet_radius * xf[1], xf[0] - p.planet_radius, aerodynamics(xf[0], xf[3], c)[1]
    return 2, math.nan, math.nan, math.nan


@pytest.fixture(scope="module")
def flyer(plant_fmu):
    f = FloorFlyer(plant_fmu)
    yield f
    f.close()


def test_floor_flights_match_an_independent_constant_bank_solve(flyer):
    """Downrange and altitude at the trigger through the plant FMU (h = 1 s) against
    solve_ivp of the same constant-bank flight: within 1 m (measured ~1e-6 m)."""
    for params in (SHORT, REACHABLE):
        for sigma in (FULL_UP, FULL_DOWN):
            end = flyer.fly(sigma, params)
            code, downrange, altitude, _drag = constant_bank_end(params, sigma)
            assert end.termination == code
            if code == 1:
                assert abs(end.downrange - downrange) < 1.0
                assert abs(end.altitude - altitude) < 1.0


def test_floor_row_of_a_draw_that_cannot_reach_the_target(flyer):
    ref = reference()
    row = floor_row(flyer, SHORT, TARGET_DOWNRANGE, TARGET_ALTITUDE, ref.final_drag, 9354.5)
    _, up, _, _ = constant_bank_end(SHORT, FULL_UP)
    assert up < TARGET_DOWNRANGE  # the premise: full lift up falls short
    assert row["floor_km"] == pytest.approx((up - TARGET_DOWNRANGE) / 1e3, abs=1e-3)
    assert row["floor_reachable"] == 0
    # altitude floor: for an exponential atmosphere, h_s ln(rho C_D / m ratio) off the
    # reference's end (10 km, within the design's 1 mm); within 1 m
    beta = SHORT["density_factor"] * SHORT["cd_factor"] / SHORT["mass_factor"]
    assert row["altitude_floor_km"] * 1e3 == pytest.approx(9354.5 * math.log(beta), abs=1.0)
    assert set(row) == set(FLOOR_COLUMNS)


def test_a_draw_that_glides_on_at_full_lift_up_can_reach_the_target(flyer):
    """Run 149 of seed 0 (L/D 0.33): at full lift up it is still gliding at the stop time,
    thousands of km downrange; the upper end is open and the floor is 0."""
    draw = {"mass_factor": 0.9552347536447684, "density_factor": 1.089625937073721,
            "cl_factor": 1.290592349574832, "cd_factor": 0.7062879888658639}
    row = floor_row(flyer, draw, TARGET_DOWNRANGE, TARGET_ALTITUDE,
                    reference().final_drag, 9354.5)
    assert row["full_up_error_km"] == "stop-time" and row["full_down_error_km"] == "ground"
    assert row["floor_km"] == 0.0 and row["floor_reachable"] == 1
    assert row["altitude_floor_km"] == ""  # neither flight reached the trigger


def test_downrange_floor_is_the_distance_to_the_reachable_interval():
    assert downrange_floor(100.0, up=90.0, down=50.0) == -10.0
    assert downrange_floor(40.0, up=90.0, down=50.0) == 10.0
    assert downrange_floor(60.0, up=90.0, down=50.0) == 0.0
    assert downrange_floor(10.0, up=90.0, down=None) == 0.0  # full down hits the ground
    assert downrange_floor(1e9, up=None, down=50.0) == 0.0  # full up skips out
    assert downrange_floor(10.0, up=None, down=50.0) == 40.0


def _fly(loop, fmu_dir, plant, **ctrl):
    exp = ex.EntryExperiment(fmu_dir=fmu_dir, plant_parameters=plant,
                             controller_parameters={**PAPER_MC_GAINS, **ctrl})
    return flight.run(exp, master=loop)


def test_energy_indexing_and_range_update_reach_the_floor_where_time_indexing_does_not(
        loop, fmu_dir, flyer):
    """A reachable draw (floor 0, checked independently above), lighter and thinner than
    nominal (rho C_D / m ratio 0.733): the paper's time-indexed law ends 23 km long, energy
    indexing 12.7 km long (the vehicle flies 2.9 km low, so it reaches the trigger velocity
    at a lower energy than the reference's end and keeps flying), and with the range update,
    whose range to go is taken to this vehicle's trigger, on target (measured: +23.17,
    +12.74, -0.12 km). The altitude error of a drag tracker is set by the vehicle: its floor is
    h_s ln(0.733) = -2.90 km."""
    ref = reference()
    row = floor_row(flyer, REACHABLE, TARGET_DOWNRANGE, TARGET_ALTITUDE, ref.final_drag,
                    9354.5)
    assert row["floor_km"] == 0.0
    time_ = _fly(loop, fmu_dir, REACHABLE).summary
    energy = _fly(loop, fmu_dir, REACHABLE, indexing="energy").summary
    run_both = _fly(loop, fmu_dir, REACHABLE, indexing="energy", range_update=True)
    both = run_both.summary
    assert abs(time_["downrange_error_km"]) > 10.0
    assert abs(energy["downrange_error_km"]) < 0.7 * abs(time_["downrange_error_km"])
    assert abs(both["downrange_error_km"]) < 0.3
    # energy indexing tracks D*: it ends at the floor (measured 0.11 km above it)
    assert energy["altitude_error_km"] == pytest.approx(row["altitude_floor_km"], abs=0.25)
    # the range update flies k D*: h_s ln(1/k) higher (k < 1 here)
    k = run_both.result.final("controller.range_scale")
    assert k < 0.97
    expected = row["altitude_floor_km"] - 9.3545 * math.log(k)
    # k = 0.911 here; measured 0.13 km from the prediction (k varies in flight)
    assert both["altitude_error_km"] == pytest.approx(expected, abs=0.25)


def test_modes_keep_the_nominal_flight_on_target(loop, fmu_dir):
    """Nominal vehicle, paper's gains: every mode ends within 10 m of the target
    (measured: time -2.3 m, energy -1 m, energy + range update -1 m)."""
    for ctrl in ({}, {"indexing": "energy"}, {"indexing": "energy", "range_update": True},
                 {"range_update": True}):
        s = flight.run(ex.EntryExperiment(fmu_dir=fmu_dir, controller_parameters=ctrl),
                   master=loop).summary
        assert abs(s["downrange_error_km"]) < 0.010, ctrl
        assert abs(s["altitude_error_km"]) < 0.010, ctrl


def test_booleans_and_words_typed_on_the_command_line():
    assert parse_assignment("controller.range_update=true")[2] is True
    assert parse_assignment("controller.range_update=FALSE")[2] is False
    assert parse_assignment("controller.range_update=1")[2] is True
    assert parse_assignment("controller.range_update=0")[2] is False
    assert parse_assignment("controller.indexing=energy")[2] == "energy"
    assert parse_assignment("plant.cd_factor=1")[2] == 1.0  # a Real stays a number
    from entry_cosim.studies.sweep.runner import parse_axis

    assert parse_axis("controller.range_update", "true,false").values == (True, False)
    assert parse_axis("controller.range_update", "1,0").values == (True, False)
    bad = ex.EntryExperiment(controller_parameters={"range_update": 2.0, "indexing": "mass"})
    with pytest.raises(ConfigurationError) as err:
        check(bad)
    assert "controller.range_update = 2.0: must be true or false" in str(err.value)
    assert "controller.indexing = 'mass': must be one of time, energy" in str(err.value)
    with pytest.raises(ConfigurationError, match="range_update_time_constant = 0: outside"):
        check(ex.EntryExperiment(controller_parameters={"range_update_time_constant": 0.0}))


def test_cli_rejects_a_bad_boolean_with_exit_code_2(tmp_path, capsys):
    from entry_cosim.cli.main import run_cli

    code = run_cli(["run", "--set", "controller.range_update=maybe", "--out", str(tmp_path)])
    assert code == 2
    assert "controller.range_update = 'maybe': must be true or false" in capsys.readouterr().err


def test_small_campaign_has_floor_columns_and_statistics(fmu_dir, tmp_path):
    config = CampaignConfig(runs=8, seed=3, base=ex.EntryExperiment(
        fmu_dir=fmu_dir, controller_parameters={"indexing": "energy", "range_update": True}))
    result = run_campaign(config, tmp_path / "mc", workers=0, progress=False, plots=True)
    with open(tmp_path / "mc" / "runs.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 8 and set(FLOOR_COLUMNS) <= set(rows[0])
    for r in rows:
        fl = float(r["floor_km"])
        up, down = r["full_up_error_km"], r["full_down_error_km"]
        short = 0.0 if up in ("skip-out", "stop-time") else min(float(up), 0.0)
        long_ = 0.0 if down == "ground" else max(float(down), 0.0)
        assert fl == short + long_
        assert int(r["floor_reachable"]) == (fl == 0.0)
        assert 0.0 <= float(r["saturated_fraction"]) <= 1.0
    summary = json.loads((tmp_path / "mc" / "summary.json").read_text())
    floor = summary["floor"]
    fls = np.array([float(r["floor_km"]) for r in rows])
    assert floor["count"] == 8
    assert floor["unreachable"] == int(np.sum(fls != 0.0))
    assert floor["downrange_floor_max_abs_km"] == pytest.approx(np.abs(fls).max(), rel=1e-12)
    assert (tmp_path / "mc" / "floor_errors.png").exists()
    assert result.summary["floor"] == floor


def test_modes_travel_through_an_ssp(fmu_dir, tmp_path):
    """indexing and range_update bound in an SSP (String and Boolean bindings) give the
    flight of the same parameters set directly (the same FMUs: within 1 mm)."""
    from entry_cosim.system.ssp import write_ssp
    from entry_cosim.entry.system import entry_loop_system

    modes = {"indexing": "energy", "range_update": True, "range_update_time_constant": 4.0}
    system = entry_loop_system(fmu_dir / "EntryPlant.fmu", fmu_dir / "DragGuidance.fmu",
                               parameters={"controller": {**PAPER_MC_GAINS, **modes}})
    ssp = write_ssp(system, tmp_path / "modes.ssp")
    via_ssp = flight.run(ex.EntryExperiment(ssp=ssp, plant_parameters=REACHABLE)).summary
    direct = flight.run(ex.EntryExperiment(fmu_dir=fmu_dir, plant_parameters=REACHABLE,
                                       controller_parameters={**PAPER_MC_GAINS, **modes})).summary
    assert via_ssp["downrange_error_km"] == pytest.approx(direct["downrange_error_km"], abs=1e-6)
    assert abs(direct["downrange_error_km"]) < 0.5
