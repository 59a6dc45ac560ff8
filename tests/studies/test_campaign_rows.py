"""A campaign's rows are those of its runs flown one by one the long way (issue 27).

The campaign flies each run through a leaner per-run path than `entry-cosim run` (the
summary's row fields only, no plausibility check, what a master needs each run worked out
at its first, a draw's floor parameters translated once): each runs.csv line must be,
byte for byte, the line of the same run flown alone through the full path: a fresh
master, flight.run's whole summary, a fresh floor flyer. Flown with the C pair (ok runs,
runs that end at the stop time, runs whose draw the checks refuse), in this process and on
a Dask worker."""

from __future__ import annotations

import pytest

from entry_cosim.entry import experiment as ex
from entry_cosim.entry import fly as flight
from entry_cosim.entry.outputs import jsonable
from entry_cosim.entry.summary import TARGET_ALTITUDE, TARGET_DOWNRANGE, reference
from entry_cosim.errors import CosimulationError, EntryCosimError
from entry_cosim.studies import worker_cache
from entry_cosim.studies.campaign import runner as mc
from entry_cosim.studies.campaign import store
from entry_cosim.studies.campaign.config import RESULT_COLUMNS, CampaignConfig
from entry_cosim.studies.campaign.dispersions import TABLE_2, Dispersion
from entry_cosim.studies.floor import FLOOR_COLUMNS, floor_row

pytestmark = pytest.mark.fmu

# a normal mass factor wide enough that some draws are refused by the plant's checks
WIDE_MASS = Dispersion("plant.mass_factor", "normal", mean=1.0, std=0.8)


def full_row(config: CampaignConfig, i: int) -> dict:
    """Run i's row as the campaign wrote it before issue 27: flight.run on a master of its
    own (full summary, plausibility), a new floor flyer for its floor flights."""
    values = config.draw(i)
    row = {"run": i, **values}
    exp = config.run_experiment(values)
    try:
        s = flight.run(exp).summary
        status, error = ("ok", "") if s["status"] == "ok" else (
            "failed", f"no termination before {exp.stop_time:g} s")
    except CosimulationError as err:
        run_ = getattr(err, "partial_run", None)
        s = run_.summary if run_ is not None else {}
        status, error = "failed", store.one_line(str(err))
    except EntryCosimError as err:
        s, status, error = {}, "failed", store.one_line(str(err))
    for key in RESULT_COLUMNS[:-2]:
        row[key] = s.get(key, "")
    row["status"], row["error"] = status, error
    if config.floor:
        row.update(full_floor(exp))
    return row


def full_floor(exp) -> dict:
    """The floor columns from a floor flyer opened for this run alone (as floor_of)."""
    try:
        flyer = worker_cache._open_floor_flyer(exp)
        try:
            ctrl = exp.parameters()["controller"]
            return floor_row(flyer, exp.plant_parameters, TARGET_DOWNRANGE, TARGET_ALTITUDE,
                             reference().final_drag,
                             float(ctrl.get("scale_height", worker_cache.DEFAULT_SCALE_HEIGHT)))
        finally:
            flyer.close()
    except EntryCosimError as err:
        return {k: "" for k in FLOOR_COLUMNS} | {
            "floor_reachable": store.one_line(f"failed: {err}")[:200]}


def lines(config: CampaignConfig, rows) -> list[str]:
    key = store.campaign_key(jsonable(config.describe()))
    return [store.format_row(r, config.columns(), key) for r in rows]


def runs_csv(out) -> list[str]:
    text = (out / "runs.csv").read_bytes().decode()
    return [line + "\r\n" for line in text.split("\r\n")[1:] if line]


@pytest.mark.parametrize("case", ["table2", "stop-time", "refused"])
def test_each_row_is_the_run_flown_alone_the_long_way(fmu_dir, tmp_path, case):
    base = dict(fmu_dir=fmu_dir, fmus="native")
    dispersions = TABLE_2
    if case == "stop-time":  # every run fails, its summary read from the partial flight
        base["stop_time"] = 120.0
    if case == "refused":
        dispersions = (WIDE_MASS,) + TABLE_2[1:]
    config = CampaignConfig(runs=6, seed=3, dispersions=dispersions,
                            base=ex.EntryExperiment(**base))
    worker_cache.close_all()
    res = mc.run_campaign(config, tmp_path / "c", workers=0, plots=False)
    expected = lines(config, [full_row(config, i) for i in range(config.runs)])
    assert runs_csv(tmp_path / "c") == expected
    statuses = {r["status"] for r in res.rows}
    assert statuses == ({"ok"} if case == "table2" else {"failed"} if case == "stop-time"
                        else {"ok", "failed"})


def test_a_workers_rows_are_the_same(fmu_dir, tmp_path):
    """On a Dask worker (a batch of runs per task, the worker's guard and live rows on) the
    lines are the same as in this process."""
    config = CampaignConfig(runs=12, seed=5, base=ex.EntryExperiment(fmu_dir=fmu_dir,
                                                                      fmus="native"))
    worker_cache.close_all()
    mc.run_campaign(config, tmp_path / "here", workers=0, plots=False)
    mc.run_campaign(config, tmp_path / "dask", workers=1, plots=False)
    assert sorted(runs_csv(tmp_path / "dask")) == sorted(runs_csv(tmp_path / "here"))
    expected = lines(config, [full_row(config, i) for i in range(config.runs)])
    assert sorted(runs_csv(tmp_path / "dask")) == sorted(expected)
