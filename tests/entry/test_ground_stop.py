"""Every flight ends at the ground: the master's ground stop (entry/system.ground_limit,
Settings.limit) for a plant without a ground event of its own, SupplierPlant (its Boolean
`done` is only the velocity trigger). Reference: the C plant EntryPlantC, the same equations
with the ground located by its own event inside the step."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from entry_cosim.entry import fly as flight
from entry_cosim.components.factory import open_component
from entry_cosim.entry.experiment import EntryExperiment
from entry_cosim.entry.system import describe, ground_limit
from entry_cosim.master import compiled as fl
from entry_cosim.master.result import GROUND
from entry_cosim.studies.floor import SystemFloorFlyer, floor_row

pytestmark = pytest.mark.fmu

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
DISPERSED = {"density_factor": 0.8, "cd_factor": 0.7, "cl_factor": 1.3}


def _supplier(supplier, fmu_dir, **kw):
    return EntryExperiment(fmu_dir=fmu_dir, plant_fmu=supplier[0],
                           plant_mapping=EXAMPLES / "SupplierPlant.mapping.toml", **kw)


def test_the_ground_stop_is_added_only_where_the_plant_does_not_report_the_ground(
        supplier, supplier3, fmu_dir):
    cases = {"SupplierPlant": _supplier(supplier, fmu_dir),
             "SupplierPlant3": EntryExperiment(
                 fmu_dir=fmu_dir, plant_fmu=supplier3,
                 plant_mapping=EXAMPLES / "SupplierPlant3.mapping.toml"),
             "native": EntryExperiment(fmu_dir=fmu_dir, fmus="native")}
    got = {}
    for name, exp in cases.items():
        system = describe(exp)
        plant = open_component("plant", system.fmu("plant"))
        try:
            got[name] = ground_limit(system, plant.variables)
        finally:
            plant.close()
            system.cleanup()
    # h [km] <= 0; pos.h [km] <= 0 (it terminates at the ground but cannot say why)
    assert got["SupplierPlant"] == ("plant", "h", "<=", 0.0)
    assert got["SupplierPlant3"] == ("plant", "pos.h", "<=", 0.0)
    assert got["native"] is None  # EntryPlantC's Integer flight_end: 2 is ground impact


@pytest.mark.parametrize("h, allowed", [(0.1, 0.1), (1.0, 10.0)])
def test_floor_flights_of_a_plant_without_ground_event_end_at_the_ground(
        supplier, fmu_dir, h, allowed):
    """Full lift down: SupplierPlant used to fly through the surface to 503 m/s (-4.4 km);
    now it ends at the ground, on the compiled loop as on the Python loop, with the C plant's
    own located ground event within `allowed` metres of downrange (measured: 0.034 / 0.050 m
    at h = 0.1 s, 2.5 / 5.8 m at h = 1 s, nominal / dispersed: the linear interpolation over
    the last step)."""
    ends = {}
    for name, exp in (("supplier", _supplier(supplier, fmu_dir)),
                      ("native", EntryExperiment(fmu_dir=fmu_dir, fmus="native"))):
        flyer = SystemFloorFlyer(describe(exp), exp, comm_step=h)
        try:
            for params in ({}, DISPERSED):
                ends[name, len(params)] = flyer.fly(math.pi, params)
                if name == "supplier":
                    assert isinstance(fl.prepared(flyer.master), fl._Prepared)
                    flyer.master.loop = "python"
                    assert flyer.fly(math.pi, params) == ends[name, len(params)]
                    flyer.master.loop = "auto"
        finally:
            flyer.close()
    for n in (0, len(DISPERSED)):
        s, c = ends["supplier", n], ends["native", n]
        assert s.termination == c.termination == 2
        assert s.altitude == pytest.approx(0.0, abs=1e-9)
        assert abs(s.downrange - c.downrange) < allowed
        assert s.velocity > 900.0  # at the ground, long before the 503 m/s trigger


def test_floor_row_says_ground_for_the_full_lift_down_flight(supplier, fmu_dir):
    exp = _supplier(supplier, fmu_dir)
    flyer = SystemFloorFlyer(describe(exp), exp)
    try:
        row = floor_row(flyer, {}, 723.32e3, 10.0e3, 1.0, 9354.5)
    finally:
        flyer.close()
    assert row["full_down_error_km"] == "ground"
    assert isinstance(row["full_up_error_km"], float)


def test_a_closed_loop_flight_that_reaches_the_ground_says_so(supplier, fmu_dir):
    """Our guidance with SupplierPlant, the trigger set below what the vehicle reaches before
    the ground (trigger_velocity = 100 m/s): ended_by 'ground', the end state at altitude 0
    interpolated, the summary's termination ground-impact."""
    run = flight.run(_supplier(supplier, fmu_dir, plant_parameters={"trigger_velocity": 100.0}))
    s = run.summary
    assert run.result.ended_by == GROUND
    assert s["termination"] == "ground-impact" and s["status"] == "ok"
    assert s["end_located_by"] == "communication-point"
    assert s["final_altitude_km"] == pytest.approx(0.0, abs=1e-9)
    assert s["stop"] == "plant.h <= 0 (the master's ground stop)"
    assert s["final_velocity_mps"] > 100.0
