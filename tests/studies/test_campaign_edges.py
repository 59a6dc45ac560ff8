"""Campaign results and branches the other campaign tests leave unchecked: the floor
summary's maximum |error| over reachable draws when the largest is negative; a runs.csv
holding the run just past --runs; every part of the per-process cache key; the floor's
altitude with the guidance's own scale height."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from entry_cosim.studies.campaign import store
from entry_cosim.entry import experiment as ex
from entry_cosim.studies.campaign.config import CampaignConfig
from entry_cosim.studies.campaign.resume import plan_resume
from entry_cosim.studies.campaign.stats import floor_summary
from entry_cosim.errors import ConfigurationError
from entry_cosim.studies.worker_cache import close_all, floor_of, system_key

from entry_cosim.entry.summary import reference
from entry_cosim.studies.floor import FULL_UP

from tests.studies.test_floor_modes import SHORT, constant_bank_end


def _row(run, err, floor):
    return {"run": str(run), "downrange_error_km": str(err), "floor_km": str(floor),
            "altitude_error_km": "0.0", "altitude_floor_km": "", "status": "ok",
            "termination": "velocity-trigger"}


def test_reachable_maximum_is_of_the_absolute_errors():
    """Reachable draws (floor 0) with errors 1.0 and -2.5 km: the largest |error| is 2.5,
    not the largest error 1.0 (the other tests' reachable errors were all positive)."""
    s = floor_summary([_row(0, 1.0, 0.0), _row(1, -2.5, 0.0), _row(2, 4.0, 3.0)])
    assert s["reachable_count"] == 2
    assert s["reachable_downrange_max_abs_km"] == 2.5
    assert s["excess_over_floor_rms_km"] == pytest.approx(
        math.sqrt((1.0 + 6.25 + 1.0) / 3.0), rel=1e-15)


def test_resume_refuses_a_row_of_the_run_just_past_runs(tmp_path):
    """--runs 3 resumed over rows of runs 0-3: run 3 is one past the last (runs are
    0-based), so it must be refused, naming the --runs that would keep it."""
    cfg = CampaignConfig(runs=3, floor=False)
    cols = cfg.columns()
    path = tmp_path / "runs.csv"
    rows = []
    for i in range(4):
        row = dict.fromkeys(cols, "1")
        row.update(run=str(i), status="ok", termination="velocity-trigger", error="")
        rows.append(row)
    path.write_bytes((store.header(cols) + "".join(store.format_row(r, cols, "k")
                                                   for r in rows)).encode())
    with pytest.raises(ConfigurationError, match=r"holds run 3; give --runs 4"):
        plan_resume(tmp_path, path, cfg, "k", False)
    # runs 0-2 only: accepted, nothing left to fly
    path.write_bytes((store.header(cols) + "".join(store.format_row(r, cols, "k")
                                                   for r in rows[:3])).encode())
    plan = plan_resume(tmp_path, path, cfg, "k", False)
    assert (plan.kept, plan.todo, plan.keep_positions) == (3, [], None)


BASE = ex.EntryExperiment()
# each part of what makes two systems differ, changed alone
VARIANTS = {
    "plant FMU": {"plant_fmu": Path("Other.fmu")},
    "controller FMU": {"controller_fmu": Path("Other.fmu")},
    "plant mapping": {"plant_mapping": Path("plant.mapping.toml")},
    "controller mapping": {"controller_mapping": Path("controller.mapping.toml")},
    "solver": {"me_rtol": 1e-9},
    "plant interface": {"plant_interface": "model-exchange"},
}


@pytest.mark.parametrize("what", list(VARIANTS))
def test_every_part_of_the_system_changes_the_cache_key(what):
    """A master or floor flyer cached for one system must not be handed to an experiment
    whose system differs in any one part."""
    other = ex.EntryExperiment(**VARIANTS[what])
    assert system_key(other) != system_key(BASE)
    # parameters are set at each run: they are not part of the key
    same = ex.EntryExperiment(plant_parameters={"mass_factor": 1.01},
                              controller_parameters={"eps0": 4.0})
    assert system_key(same) == system_key(BASE)


def test_the_floor_altitude_uses_the_guidance_scale_height(fmu_dir, native_plant_fmu,
                                                           native_guidance_fmu):
    """The same draw's floor with the guidance's scale height at 8000 m instead of its
    default 9354.5 m: the same constant-bank flights, so with altitude_floor = h_end +
    h_s ln(D_end / D*_f) - target the altitude floor moves by (8000 - 9354.5) ln(D_end /
    D*_f), D_end that of the full-lift-up flight at the trigger, solved here independently
    (constant_bank_end: DOP853). Measured: 0.394 m, agreement 1e-6 m."""
    base = dict(fmu_dir=fmu_dir, fmus="native", comm_step=1.0, plant_parameters=SHORT)
    close_all()
    try:
        nominal = floor_of(ex.EntryExperiment(**base))
        low = floor_of(ex.EntryExperiment(**base, controller_parameters={"scale_height": 8000.0}))
    finally:
        close_all()
    assert nominal["floor_km"] == low["floor_km"]  # the downrange floor: the same flights
    code, _downrange, _altitude, drag = constant_bank_end(SHORT, FULL_UP)
    assert code == 1  # the premise: full lift up reaches the trigger (its end is used)
    want = (8000.0 - 9354.5) * math.log(drag / reference().final_drag)
    moved = (low["altitude_floor_km"] - nominal["altitude_floor_km"]) * 1e3
    assert abs(want) > 0.1  # big enough to tell
    assert moved == pytest.approx(want, abs=1e-3)
