"""The plausibility check of a mapped plant (cosim/entry/plausibility.py): the kinematics the
contract ties together, recomputed over the first 20 s of a flight, name the mapping fault
(longitude and latitude swapped, a unit slip) and stay silent on every correct plant."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

from entry_cosim.entry import fly as flight
from entry_cosim.entry import plausibility
from entry_cosim.entry.experiment import EntryExperiment
from entry_cosim.entry.summary import contract_parameter

pytestmark = pytest.mark.fmu

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SHORT = 25.0  # [s] of flight: the check reads the first 20


def _swapped(mapping_file: Path) -> dict:
    d = tomllib.loads(mapping_file.read_text())
    v = d["variables"]
    v["longitude"], v["latitude"] = v["latitude"], v["longitude"]
    d["source"] = f"{mapping_file.name} with longitude and latitude swapped"
    return d


def _plausibility_lines(run) -> list[str]:
    return [w for w in run.warnings if w.startswith("plant plausibility:")]


def test_swapped_longitude_and_latitude_of_a_supplier_plant_are_named(supplier, fmu_dir):
    """SupplierPlant through its mapping with lon and lat exchanged: one warning naming both
    variables with the FMU's names and the fault; the shipped mapping: none."""
    for h in (0.1, 1.0):
        good = flight.run(EntryExperiment(fmu_dir=fmu_dir, comm_step=h, stop_time=SHORT,
                                          plant_fmu=supplier[0],
                                          plant_mapping=EXAMPLES / "SupplierPlant.mapping.toml"))
        assert _plausibility_lines(good) == []
        bad = flight.run(EntryExperiment(fmu_dir=fmu_dir, comm_step=h, stop_time=SHORT,
                                         plant_fmu=supplier[0],
                                         plant_mapping=_swapped(
                                             EXAMPLES / "SupplierPlant.mapping.toml")))
        lines = _plausibility_lines(bad)
        assert len(lines) == 1, lines
        assert "longitude ('lat') and latitude ('lon') look swapped" in lines[0]
        # the evidence: the track heads north, the heading says east (90 deg)
        assert "heading ('psi') says 90 deg" in lines[0]


@pytest.fixture(scope="module")
def native_run(fmu_dir):
    exp = EntryExperiment(fmu_dir=fmu_dir, fmus="native", comm_step=0.1, stop_time=SHORT)
    run = flight.run(exp)
    return run


def _check(run, columns):
    res = run.result
    kw = {k: contract_parameter(run.experiment, None, k) for k in
          ("planet_radius", "mu", "initial_longitude", "initial_latitude", "initial_heading")}
    return plausibility.check(res.time, columns, **kw)


@pytest.mark.parametrize("fault, change, expect", [
    ("swap", lambda c: c.update({"plant.longitude": c["plant.latitude"],
                                 "plant.latitude": c["plant.longitude"]}), "look swapped"),
    ("altitude in km", lambda c: c.update({"plant.altitude": c["plant.altitude"] / 1e3}),
     "but radius - planet_radius"),
    ("drag and lift exchanged", lambda c: c.update({"plant.drag_accel": c["plant.lift_accel"],
                                                    "plant.lift_accel": c["plant.drag_accel"]}),
     "drag_accel and lift_accel exchanged"),
    ("heading in degrees", lambda c: c.update({"plant.heading": np.degrees(c["plant.heading"])}),
     "heading in degrees, not radians"),
    ("velocity in km/s", lambda c: c.update({"plant.velocity": c["plant.velocity"] / 1e3}),
     "velocity changes by"),
    ("downrange in km", lambda c: c.update({"plant.downrange": c["plant.downrange"] / 1e3}),
     "off by a factor 1000"),
    ("angles in degrees", lambda c: c.update({"plant.longitude": np.degrees(c["plant.longitude"]),
                                              "plant.latitude": np.degrees(c["plant.latitude"])}),
     "180/pi"),
])
def test_each_mapping_fault_is_named(native_run, fault, change, expect):
    """The native pair's first 25 s, one column changed as a wrong mapping would: the
    warning names the fault; unchanged, every check agrees."""
    clean = _check(native_run, dict(native_run.result.columns))
    assert clean.warnings() == [] and len(clean.checked) == 8
    cols = {k: np.array(v, dtype=float) for k, v in native_run.result.columns.items()
            if np.asarray(v).dtype.kind == "f"}
    change(cols)
    found = _check(native_run, cols).warnings()
    assert found and any(expect in w for w in found), (fault, found)


def test_our_pairs_and_the_suppliers_raise_no_false_alarm(fmu_dir, supplier, supplier3):
    """Every plant we have, at h = 0.1 and 1 s: all checks agree, by a margin (the
    disagreement over its tolerance; measured at most 1e-3 but for the L/D bound)."""
    from build_suppliers import build_me_plant, build_me_plant3

    cases = [dict(fmus="python"), dict(fmus="native"),
             dict(plant_fmu=supplier[0], plant_mapping=EXAMPLES / "SupplierPlant.mapping.toml"),
             dict(plant_fmu=supplier3, plant_mapping=EXAMPLES / "SupplierPlant3.mapping.toml"),
             dict(plant_fmu=build_me_plant(fmu_dir),
                  plant_mapping=EXAMPLES / "SupplierMEPlant.mapping.toml"),
             dict(plant_fmu=build_me_plant3(fmu_dir),
                  plant_mapping=EXAMPLES / "SupplierMEPlant.mapping.toml")]
    for kw in cases:
        for h in (0.1, 1.0):
            run = flight.run(EntryExperiment(fmu_dir=fmu_dir, comm_step=h, stop_time=SHORT,
                                             **kw))
            assert _plausibility_lines(run) == [], (kw, h)
            rep = plausibility.of_run(run.result, run.experiment, None)
            assert len(rep.checked) >= 7, (kw, rep.checked)
            margins = {k: v for k, v in rep.margins.items() if k != "lift/drag bounds"}
            assert max(margins.values()) < 1e-2, (kw, h, margins)


def test_no_false_alarm_on_the_1000_dispersed_draws(fmu_dir):
    """The campaign's 1000 draws (Table 2, seed 0) on the native pair, first 20 s each: no
    warning (measured: the largest disagreement 1.2e-3 of its tolerance at h = 1 s)."""
    from entry_cosim.studies.campaign.config import CampaignConfig

    cfg = CampaignConfig(runs=1000, base=EntryExperiment(fmu_dir=fmu_dir, fmus="native",
                                                         comm_step=1.0, stop_time=20.0))
    master = flight.open_master(cfg.run_experiment(cfg.draw(0)))
    worst = 0.0
    try:
        for i in range(cfg.runs):
            run = flight.run(cfg.run_experiment(cfg.draw(i)), master)
            assert _plausibility_lines(run) == [], (i, run.warnings)
            rep = plausibility.of_run(run.result, run.experiment, master)
            worst = max([worst] + [v for k, v in rep.margins.items()
                                   if k != "lift/drag bounds"])
    finally:
        flight.close_master(master)
    assert worst < 1e-2


def test_the_window_and_what_cannot_be_compared():
    """Fewer than three points: nothing checked; a plant with only velocity: no check."""
    t = np.array([0.0, 1.0])
    assert plausibility.check(t, {"plant.velocity": np.ones(2)}, planet_radius=3397e3,
                              mu=4.2828e13).checked == []
    t = np.arange(5.0)
    rep = plausibility.check(t, {"plant.velocity": np.ones(5)}, planet_radius=3397e3,
                             mu=4.2828e13)
    assert rep.checked == [] and "nothing to compare" in rep.note()
    assert math.isclose(plausibility.WINDOW, 20.0)


def test_plausibility_flight_for_check_fly(supplier, fmu_dir):
    """What `check --fly` prints of it: the note with the checks done, and the warnings."""
    good_run, good = flight.plausibility_flight(
        supplier[0], EXAMPLES / "SupplierPlant.mapping.toml", fmu_dir=fmu_dir)
    assert good.warnings() == [] and good.note().endswith("all agree")
    assert good.note().startswith("plausibility over t = 0 to 20 s: 7 check(s)")
    _, bad = flight.plausibility_flight(
        supplier[0], _swapped(EXAMPLES / "SupplierPlant.mapping.toml"), fmu_dir=fmu_dir,
        comm_step=1.0)
    assert len(bad.warnings()) == 1 and "look swapped" in bad.warnings()[0]
    assert bad.note().endswith("1 disagree")
