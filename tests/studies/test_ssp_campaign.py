"""Campaigns and sweeps of a system given as an SSP (the closed loop exported, or the C plant
connected through its mapping), on the same engines."""

from __future__ import annotations

import csv

import pytest

from entry_cosim.studies.campaign import runner as mc
from entry_cosim.studies.campaign.config import CampaignConfig
from entry_cosim.entry import experiment as ex
from entry_cosim.studies.sweep import runner as sw
from entry_cosim.system.ssp import write_ssp
from entry_cosim.entry.system import entry_loop_system

pytestmark = pytest.mark.fmu


@pytest.fixture(scope="module")
def loop_ssp(fmu_dir, tmp_path_factory):
    system = entry_loop_system(fmu_dir / "EntryPlant.fmu", fmu_dir / "DragGuidance.fmu")
    return write_ssp(system, tmp_path_factory.mktemp("ssp") / "loop.ssp")


def rows_of(path):
    with open(path) as fh:
        # row_crc32 is of each campaign's own configuration: left out
        return {r["run"]: {k: v for k, v in r.items() if k != "row_crc32"}
                for r in csv.DictReader(fh)}


def test_campaign_of_an_ssp_equals_the_campaign_of_its_fmus(fmu_dir, loop_ssp, tmp_path):
    base = ex.EntryExperiment(fmu_dir=fmu_dir, comm_step=1.0)
    a = CampaignConfig(runs=3, seed=5, base=base)
    b = CampaignConfig(runs=3, seed=5, base=ex.EntryExperiment(ssp=loop_ssp, comm_step=1.0))
    mc.run_campaign(a, tmp_path / "a", workers=0, progress=False, plots=False)
    res = mc.run_campaign(b, tmp_path / "b", workers=0, progress=False, plots=False)
    assert rows_of(tmp_path / "a" / "runs.csv") == rows_of(tmp_path / "b" / "runs.csv")
    assert res.summary["ok"] == 3
    assert res.summary["campaign"]["ssp"] == str(loop_ssp)


@pytest.mark.slow
def test_ssp_campaign_on_dask_equals_serial(loop_ssp, tmp_path):
    cfg = CampaignConfig(runs=4, seed=5, base=ex.EntryExperiment(ssp=loop_ssp, comm_step=1.0))
    mc.run_campaign(cfg, tmp_path / "s", workers=0, progress=False, plots=False)
    mc.run_campaign(cfg, tmp_path / "d", workers=2, progress=False, plots=False)
    assert rows_of(tmp_path / "s" / "runs.csv") == rows_of(tmp_path / "d" / "runs.csv")


def test_sweep_of_an_ssp(fmu_dir, loop_ssp, tmp_path):
    axes = [sw.parse_axis("controller_period", "0.5,1")]
    a = sw.run_sweep(ex.EntryExperiment(fmu_dir=fmu_dir), axes, tmp_path / "a", workers=0,
                     progress=False, plots=False)
    b = sw.run_sweep(ex.EntryExperiment(ssp=loop_ssp), axes, tmp_path / "b", workers=0,
                     progress=False, plots=False)
    # the flown metrics are the same; the predicted spectral radius needs the gains, which
    # the sweep knows for our own guidance FMU only
    strip = [{k: v for k, v in r.items() if k != "spectral_radius"} for r in a.rows]
    assert strip == [{k: v for k, v in r.items() if k != "spectral_radius"} for r in b.rows]
    assert all(0.0 < r["spectral_radius"] < 1.0 for r in a.rows)
    assert all(r["spectral_radius"] == "" for r in b.rows)
    assert all(r["status"] == "ok" for r in b.rows)


def test_campaign_of_the_c_plant_through_its_mapping(fmu_dir, native_plant_fmu, tmp_path):
    """The native C plant, connected through its mapping (degrees, other names) in an SSP,
    flies the same campaign as the Python plant: same downrange within 1 um."""
    from entry_cosim.system.native_pair import native_mapping

    system = entry_loop_system(native_plant_fmu, fmu_dir / "DragGuidance.fmu", native_mapping())
    c_ssp = write_ssp(system, tmp_path / "cplant.ssp")
    py = CampaignConfig(runs=2, seed=9, base=ex.EntryExperiment(fmu_dir=fmu_dir,
                                                                    comm_step=1.0))
    c = CampaignConfig(runs=2, seed=9, base=ex.EntryExperiment(ssp=c_ssp, comm_step=1.0))
    mc.run_campaign(py, tmp_path / "py", workers=0, progress=False, plots=False)
    mc.run_campaign(c, tmp_path / "c", workers=0, progress=False, plots=False)
    a, b = rows_of(tmp_path / "py" / "runs.csv"), rows_of(tmp_path / "c" / "runs.csv")
    for i in a:
        assert b[i]["status"] == "ok"
        # the C plant repeats the Python plant's arithmetic (tests/fmu_src/test_c_plant.py): 1 um
        assert abs(float(a[i]["downrange_error_km"]) - float(b[i]["downrange_error_km"])) < 1e-9
