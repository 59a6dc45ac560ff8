"""The native pair (EntryPlantC + DragGuidanceC) in FMI 2.0 and 3.0: our master flies FMI 3.0
and mixed loops with the same results, the interface check, SSP export, campaigns and sweeps
take them, and `--fmus native` gives the Python pair's results."""

from __future__ import annotations

import csv
import zipfile

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from entry_cosim.studies.campaign import runner as mc
from entry_cosim.studies.campaign.config import CampaignConfig
from entry_cosim.studies.campaign.dispersions import TABLE_2
from entry_cosim.system.contract import check_fmu, errors
from entry_cosim.cli.main import EXIT_OK, run_cli
from entry_cosim.components.fmu import FmuComponent
from entry_cosim.components.factory import open_component
from entry_cosim.entry.experiment import EntryExperiment
from entry_cosim.entry.fly import run
from entry_cosim.system.native_pair import native_mapping
from entry_cosim.studies.sweep.runner import parse_axis, run_sweep

pytestmark = pytest.mark.fmu

DISPERSED = {"density_factor": 1.1, "cd_factor": 0.9}


def test_fmi3_fmus_validate_and_declare_the_fmi3_essentials(native_fmi3):
    from fmpy import read_model_description

    for role, fmu in native_fmi3.items():
        assert validate_fmu(str(fmu)) == []
        md = read_model_description(str(fmu))
        assert md.fmiVersion == "3.0" and md.coSimulation is not None
        time_var = next(v for v in md.modelVariables if v.causality == "independent")
        assert time_var.name == "time" and time_var.unit == "s"
        assert md.defaultExperiment is not None and md.unitDefinitions
        # the outputs and, with Model Exchange (the plant), the state derivatives
        assert len(md.initialUnknowns) == len(md.outputs) + len(md.derivatives) > 0
        with zipfile.ZipFile(fmu) as z:
            names = z.namelist()
        assert f"binaries/x86_64-linux/{md.coSimulation.modelIdentifier}.so" in names
        assert "sources/buildDescription.xml" in names
    found = check_fmu(native_fmi3["controller"], "controller")
    assert errors(found) == []
    assert errors(check_fmu(native_fmi3["plant"], "plant", native_mapping())) == []
    assert errors(check_fmu(native_fmi3["plant"], "plant"))  # its own names: refused bare


def _fly(plant, controller, **kw):
    return run(EntryExperiment(plant_fmu=plant, controller_fmu=controller, fmus="native", **kw))


@pytest.mark.parametrize("versions", ["3.0/3.0", "2.0/3.0", "3.0/2.0"])
def test_master_flies_fmi3_and_mixed_loops_with_the_same_results(
        versions, native_plant_fmu, native_guidance_fmu, native_fmi3):
    """Same C code behind either FMI version: the trajectories are bit-identical (measured)."""
    pick = {"2.0": {"plant": native_plant_fmu, "controller": native_guidance_fmu},
            "3.0": native_fmi3}
    pv, cv = versions.split("/")
    ref = _fly(native_plant_fmu, native_guidance_fmu, plant_parameters=DISPERSED)
    got = _fly(pick[pv]["plant"], pick[cv]["controller"], plant_parameters=DISPERSED)
    assert got.summary["termination"] == "velocity-trigger"
    assert ref.summary["downrange_error_km"] == pytest.approx(-1.607, abs=1e-3)
    for name, x in ref.result.columns.items():
        assert np.array_equal(x, got.result.columns[name]), name
    # one class for every FMU, given its version part by the modelDescription and its
    # interface part by the factory
    three = open_component("c", native_fmi3["controller"])
    direct = FmuComponent("c", native_fmi3["controller"])
    try:
        for c in (three, direct):
            assert type(c) is FmuComponent and c.fmi.version == "3.0" and c.api == "fmi3"
            assert c.interface.name == "co-simulation"
    finally:
        three.close()
        direct.close()


def test_native_pair_equals_the_python_pair(fmu_dir, native_plant_fmu, native_guidance_fmu):
    """`fmus="native"` flies EntryPlantC (through its mapping) and DragGuidanceC. Against the
    Python pair, dispersed case: every column within 1e-10 of its peak (measured 2e-13)."""
    py = run(EntryExperiment(fmu_dir=fmu_dir, plant_parameters=DISPERSED))
    c = run(EntryExperiment(fmu_dir=fmu_dir, fmus="native", plant_parameters=DISPERSED))
    assert c.summary["plant_fmu"].endswith("EntryPlantC.fmu")
    assert c.summary["controller_fmu"].endswith("DragGuidanceC.fmu")
    assert len(py.result.time) == len(c.result.time)
    # c also has EntryPlantC's own names; it has no true-acceleration outputs (optional)
    assert set(py.result.columns) - set(c.result.columns) == {"plant.drag_accel_true",
                                                              "plant.lift_accel_true"}
    for name, x in py.result.columns.items():
        if name not in c.result.columns:
            continue
        y = c.result.columns[name]
        assert np.nanmax(np.abs(x - y)) <= 1e-10 * max(1e-300, np.nanmax(np.abs(x))), name


@pytest.mark.parametrize("indexing", ["time", "energy"])
def test_native_pair_with_the_averaging_accelerometer_equals_the_python_pair(
        fmu_dir, native_plant_fmu, native_guidance_fmu, indexing):
    """Both C FMUs with their new parts at once: EntryPlantC's integrating accelerometer
    (accel_average_period = T_c = 1 s) told to DragGuidanceC (drag_average_period = 1 s),
    with the range update on a dispersed flight. Measured: every column within 6.4e-10 of
    its peak in time indexing (bank_angle; the plant's states within 2.4e-12: last-bit
    differences the saturating loop amplifies near the trigger, as in
    test_native_guidance), 5.3e-13 in energy indexing."""
    kw = dict(controller_period=1.0,
              plant_parameters={**DISPERSED, "accel_average_period": 1.0},
              controller_parameters={"drag_average_period": 1.0, "indexing": indexing,
                                     "range_update": True})
    py = run(EntryExperiment(fmu_dir=fmu_dir, **kw))
    c = run(EntryExperiment(fmu_dir=fmu_dir, fmus="native", **kw))
    assert py.summary["termination"] == c.summary["termination"] == "velocity-trigger"
    assert len(py.result.time) == len(c.result.time)
    worst = 0.0
    for name, x in py.result.columns.items():
        if name in c.result.columns:
            y = c.result.columns[name]
            worst = max(worst, np.nanmax(np.abs(x - y)) / max(1e-300, np.nanmax(np.abs(x))))
    assert worst <= 2e-9, worst
    assert c.summary["downrange_error_km"] == pytest.approx(py.summary["downrange_error_km"],
                                                            abs=1e-9)


def test_cli_runs_checks_and_exports_the_native_and_fmi3_fmus(tmp_path, fmu_dir, native_fmi3,
                                                              native_plant_fmu,
                                                              native_guidance_fmu, capsys):
    out = tmp_path / "run"
    assert run_cli(["run", "--fmus", "native", "--fmu-dir", str(fmu_dir), "--out", str(out),
                    "--set", "plant.density_factor=1.1", "--set", "plant.cd_factor=0.9"]) == 0
    assert "downrange_error_km            -1.60708" in capsys.readouterr().out
    assert run_cli(["run", "--controller", str(native_fmi3["controller"]), "--fmu-dir",
                    str(fmu_dir), "--out", str(tmp_path / "r3")]) == EXIT_OK
    capsys.readouterr()
    assert run_cli(["check", str(native_fmi3["controller"]), "--role", "controller"]) == 0
    assert "meets the controller contract" in capsys.readouterr().out
    for ssp, extra in ((tmp_path / "native.ssp", ["--fmus", "native"]),
                       (tmp_path / "fmi3.ssp", ["--plant", str(native_fmi3["plant"]),
                                                "--plant-mapping",
                                                "examples/EntryPlantC.mapping.toml",
                                                "--controller",
                                                str(native_fmi3["controller"])])):
        assert run_cli(["export-ssp", str(ssp), "--fmu-dir", str(fmu_dir),
                        "--set", "plant.density_factor=1.1", "--set", "plant.cd_factor=0.9"]
                       + extra) == 0
        capsys.readouterr()
        assert run_cli(["run", "--ssp", str(ssp), "--out", str(tmp_path / ssp.stem)]) == 0
        assert "downrange_error_km            -1.60708" in capsys.readouterr().out


def test_campaign_and_sweep_take_fmi3_fmus(tmp_path, fmu_dir, native_fmi3, plant_fmu):
    base = EntryExperiment(plant_fmu=plant_fmu, controller_fmu=native_fmi3["controller"])
    res = mc.run_campaign(CampaignConfig(runs=3, seed=0, dispersions=TABLE_2, base=base),
                          tmp_path / "mc", workers=0, progress=False, plots=False)
    assert [r["status"] for r in res.rows] == ["ok"] * 3
    sw = run_sweep(base, [parse_axis("controller.observer_discretization", "exact,rk4")],
                   tmp_path / "sweep", workers=0, progress=False, plots=False)
    assert [r["status"] for r in sw.rows] == ["ok", "ok"]


@pytest.mark.slow
def test_campaign_of_the_native_pair_gives_the_python_pairs_rows(tmp_path, fmu_dir,
                                                                   native_plant_fmu,
                                                                   native_guidance_fmu):
    """50 dispersed runs (Table 2, MC gains) of each pair: the same rows, every number within
    1e-9 (km, s, m/s; measured: 2.8e-12 s, 2.0e-12 km), the same terminations and statuses."""
    rows = {}
    for fmus in ("python", "native"):
        cfg = CampaignConfig(runs=50, seed=0, dispersions=TABLE_2,
                                base=EntryExperiment(fmu_dir=fmu_dir, fmus=fmus))
        mc.run_campaign(cfg, tmp_path / fmus, workers=0, progress=False, plots=False)
        with open(tmp_path / fmus / "runs.csv") as fh:
            rows[fmus] = sorted(csv.DictReader(fh), key=lambda r: int(r["run"]))
    assert len(rows["python"]) == len(rows["native"]) == 50
    for a, b in zip(rows["python"], rows["native"]):
        assert a.keys() == b.keys()
        for k in a:
            if k == "row_crc32":  # of each campaign's own configuration (the pair differs)
                continue
            try:
                x, y = float(a[k]), float(b[k])
            except ValueError:
                assert a[k] == b[k], k
                continue
            assert abs(x - y) <= 1e-9, (a["run"], k, x, y)
    assert {r["status"] for r in rows["native"]} == {"ok"}


def _rows(path):
    with open(path) as fh:
        return {r["run"]: r for r in csv.DictReader(fh)}


@pytest.mark.slow
def test_native_campaign_in_batches_equals_serial_and_a_killer_run_takes_no_other(
        tmp_path, fmu_dir, native_plant_fmu, native_guidance_fmu, monkeypatch):
    """The native pair flies mc.NATIVE_BATCH runs per Dask task. On 2 workers the rows are
    the serial rows; a run that kills its worker (in a batch of others) is recorded failed,
    named by its worker's note, and every other run of its batch is flown again and is
    right."""
    def config():
        return CampaignConfig(runs=12, seed=0, dispersions=TABLE_2,
                                 base=EntryExperiment(fmu_dir=fmu_dir, fmus="native"))

    mc.run_campaign(config(), tmp_path / "serial", workers=0, progress=False, plots=False)
    ref = _rows(tmp_path / "serial" / "runs.csv")
    mc.run_campaign(config(), tmp_path / "two", workers=2, progress=False, plots=False)
    assert _rows(tmp_path / "two" / "runs.csv") == ref
    monkeypatch.setenv(mc.FAULT_KILL_RUN, "3")  # in the first batch (runs 0-7)
    res = mc.run_campaign(config(), tmp_path / "kill", workers=2, progress=False, plots=False)
    rows = _rows(tmp_path / "kill" / "runs.csv")
    assert sorted(rows, key=int) == [str(i) for i in range(12)]
    assert rows["3"]["status"] == "failed" and rows["3"]["error"] == "its worker died with exit code 70"
    for i in set(ref) - {"3"}:
        assert rows[i] == ref[i], i
    assert res.summary["failed"] == 1

