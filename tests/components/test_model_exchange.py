"""A Model Exchange only plant (SupplierMEPlant, FMI 2.0 ME, C, written apart from our plant)
wherever a co-simulation plant goes: the master integrates it between communication points
(cosim/components/model_exchange.py). Open loop against the paper's equations, the trigger event's
location, time events, the closed loop of the dispersed case against the paper's equations
and the co-simulation supplier plant, a campaign (with its floor flights), check, suggest,
SSP, and the solver options."""

from __future__ import annotations

import math
import tomllib
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from entry_cosim.studies.campaign import runner as mc
from entry_cosim.studies.campaign.config import CampaignConfig
from entry_cosim.entry import experiment as ex
from entry_cosim.entry import checks as experiment_check
from entry_cosim.entry import fly as flight
from entry_cosim.system.contract import check_fmu, errors
from entry_cosim.cli.main import EXIT_OK, EXIT_USAGE, run_cli
from entry_cosim.components.factory import open_component
from entry_cosim.components.model_exchange import ModelExchange, SolverOptions
from entry_cosim.errors import ConfigurationError
from entry_cosim.components.constant import ConstantSource
from entry_cosim.system.mapping import load_mapping, parse_mapping
from entry_cosim.master.algorithm import Connection, Master, Settings

from ..oracles import paper_reference as pr

pytestmark = pytest.mark.fmu

ROOT = Path(__file__).resolve().parents[2]
ME_MAP = ROOT / "examples" / "SupplierMEPlant.mapping.toml"
CS_MAP = ROOT / "examples" / "SupplierPlant.mapping.toml"
DISPERSED = {"density_factor": 1.1, "cd_factor": 0.9}


@pytest.fixture(scope="module")
def me_plant(fmu_dir):
    from build_suppliers import build_me_plant

    return build_me_plant(fmu_dir / "me")


@pytest.fixture(scope="module")
def me_plants(me_plant, fmu_dir):
    """{"2.0": SupplierMEPlant.fmu, "3.0": SupplierMEPlant3.fmu}: the same model, both ME."""
    from build_suppliers import build_me_plant3

    return {"2.0": me_plant, "3.0": build_me_plant3(fmu_dir / "me")}


def _open_loop(me_plant, bank, h):
    comp = open_component("plant", me_plant)
    master = Master([ConstantSource("command", {"bank_angle": bank}), comp],
                    [Connection("command", "bank_angle", "plant", "bankCmd")])
    return master, comp


@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_it_validates_and_comes_out_of_the_factory_as_model_exchange(me_plants, version):
    fmu = me_plants[version]
    assert validate_fmu(str(fmu)) == []
    with zipfile.ZipFile(fmu) as z:
        md = z.read("modelDescription.xml").decode()
    assert "<ModelExchange" in md and "<CoSimulation" not in md
    assert f'fmiVersion="{version}"' in md
    comp = open_component("plant", fmu)
    try:
        assert isinstance(comp.interface, ModelExchange) and comp.interface.nx == 6
        assert comp.interface.nz == 2
        assert comp.input_names == ("bankCmd",) and comp.fmi3 == (version == "3.0")
    finally:
        comp.close()
    assert errors(check_fmu(fmu, "plant", load_mapping(ME_MAP))) == []


@pytest.mark.parametrize("version,h", [("2.0", 0.5), ("2.0", 1.0), ("3.0", 1.0)])
def test_open_loop_flight_matches_the_papers_equations(me_plants, version, h):
    """Bank 0.9 rad held: the trigger crossing (its time, the state there) against
    tests/oracles/paper_reference.py's open loop (the paper's Eqs. 1-4 written again, DOP853 at rtol
    1e-12 with its own event). Measured: 6e-11 s and 0.25 um downrange at h = 0.5 s,
    2.8e-9 s and 10 um at h = 1 s (RK45 at rtol 1e-8); the trigger speed within 7e-11 m/s
    of 503 (event_tol 1e-10 s). Time events: one beacon every
    2.5 s, between communication points (h = 1 s) or on them (h = 0.5 s). FMI 2.0 and 3.0
    exports of the same model alike."""
    master, comp = _open_loop(me_plants[version], 0.9, h)
    with master:
        r = master.run(Settings(comm_step=h))
    ref = pr.open_loop(pr.Vehicle(), 0.9, h=h)
    assert r.ended_by == "terminate-simulation"
    te = r.metadata["terminated"]["plant"]
    assert te == pytest.approx(ref.time, abs=1e-8)
    assert r.time[-1] == pytest.approx(math.ceil(ref.time / h) * h, abs=1e-9)
    x_end = [r.final(f"plant.{n}") for n in ("posRadius", "posLongitude", "posLatitude",
                                              "speed", "gammaFPA", "headingAngle")]
    assert abs(x_end[3] - 503.0) < 1e-7  # the event located on the trigger
    assert abs(pr.R0 * x_end[1] - ref.downrange) < 1e-4
    assert np.allclose(x_end, ref.state, rtol=1e-9, atol=1e-9)
    assert r.final("plant.phase") == 1.0
    # beacons: floor(t / 2.5) at every recorded point (the last: at the event)
    t = np.array(r.time)
    t[-1] = te
    assert np.array_equal(r["plant.beacon"], np.floor(t / 2.5 + 1e-9))
    assert comp.interface.statistics["time_events"] == int(te // 2.5)


@pytest.mark.parametrize("version,h", [("2.0", 0.1), ("2.0", 1.0), ("3.0", 1.0)])
def test_dispersed_closed_loop_matches_the_papers_equations_and_the_cs_plant(me_plants, supplier,
                                                                            fmu_dir, version, h):
    """Our guidance flying the ME plant: density x1.1, C_D x0.9, observer, against
    tests/oracles/paper_reference.py's closed loop (DOP853 at rtol 1e-12) and against SupplierPlant
    (co-simulation, RK4). Measured (RK45, rtol 1e-8): 4e-8 m at h = 0.1 s and 6.2e-5 m at
    h = 1 s in downrange from the reference, far below the communication step's own error
    (3.2 m and 33.5 m against h = 0.01 s); 2 um from SupplierPlant (its RK4)."""
    me = flight.run(ex.EntryExperiment(fmu_dir=fmu_dir, comm_step=h, plant_fmu=me_plants[version],
                                   plant_mapping=ME_MAP, plant_parameters=DISPERSED)).summary
    cs = flight.run(ex.EntryExperiment(fmu_dir=fmu_dir, comm_step=h, plant_fmu=supplier[0],
                                   plant_mapping=CS_MAP, plant_parameters=DISPERSED)).summary
    ref = pr.closed_loop(pr.Vehicle(**DISPERSED), h=h)
    assert me["termination"] == "velocity-trigger" and me["status"] == "ok"
    assert me["communication_steps"] == ref.samples == cs["communication_steps"]
    tol = {0.1: 1e-6, 1.0: 5e-4}[h]
    assert abs(me["final_downrange_km"] * 1e3 - ref.downrange) < tol
    assert abs(me["final_altitude_km"] * 1e3 - ref.altitude) < tol
    assert abs(me["downrange_error_km"] - cs["downrange_error_km"]) * 1e3 < tol + 1e-5
    # the end state is the event's: the trigger speed, at the event time
    assert me["final_velocity_mps"] == pytest.approx(503.0, abs=1e-6)
    assert me["final_time_s"] == pytest.approx(ref.time, abs=3e-7)


def test_campaign_with_floor_flights_resets_and_agrees_with_the_cs_plant(me_plant, supplier,
                                                                        fmu_dir, tmp_path):
    """mc, 3 runs of Table 2's dispersions, through the contract names of the ME plant's
    mapping; the master reused with reset between runs, the floor flights (full lift up and
    down) flown by the ME plant too. Every run and its floor agree with SupplierPlant's
    (measured: about 2 um in the runs' downrange at h = 1 s, 0.3 mm in the full-lift-up
    downrange, which SupplierPlant's RK4 integrates at its own 0.1 s)."""
    base = dict(fmu_dir=fmu_dir, comm_step=1.0)
    a = mc.run_campaign(CampaignConfig(runs=3, seed=4, base=ex.EntryExperiment(
        **base, plant_fmu=supplier[0], plant_mapping=CS_MAP)), tmp_path / "cs", workers=0,
        progress=False, plots=False)
    b = mc.run_campaign(CampaignConfig(runs=3, seed=4, base=ex.EntryExperiment(
        **base, plant_fmu=me_plant, plant_mapping=ME_MAP)), tmp_path / "me", workers=0,
        progress=False, plots=False)
    rows_a = sorted(a.rows, key=lambda r: r["run"])
    rows_b = sorted(b.rows, key=lambda r: r["run"])
    assert len(rows_b) == 3
    for ra, rb in zip(rows_a, rows_b):
        assert rb["status"] == "ok" and rb["termination"] == "velocity-trigger"
        assert abs(float(ra["downrange_error_km"]) - float(rb["downrange_error_km"])) < 1e-6
        for col in ("floor_km", "full_up_error_km", "full_down_error_km", "altitude_floor_km",
                    "floor_reachable"):
            assert rb[col] not in ("", None), (col, rb.get("floor_reachable"))
            if isinstance(ra[col], str):  # e.g. 'ground': full lift down hits the ground
                assert rb[col] == ra[col], col
            else:
                assert abs(float(ra[col]) - float(rb[col])) < 1e-5, col
    assert len({rb["downrange_error_km"] for rb in rows_b}) == 3  # the draws differ


def test_check_suggest_ssp_and_solver_options(me_plant, fmu_dir, tmp_path, capsys):
    # check: through its mapping only notes; an ME FMU is not a guidance
    found = check_fmu(me_plant, "plant", load_mapping(ME_MAP))
    assert errors(found) == []
    assert any(f.variable == "(model)" and "model exchange" in f.message for f in found)
    assert any("model exchange" in f.message for f in errors(check_fmu(me_plant, "controller")))
    assert run_cli(["check", str(me_plant), "--role", "plant", "--mapping", str(ME_MAP)]) == EXIT_OK
    # suggest: the draft maps every variable of the shipped mapping the same way
    out = tmp_path / "draft.toml"
    assert run_cli(["check", str(me_plant), "--role", "plant", "--suggest-mapping",
                    str(out)]) == EXIT_OK
    draft = parse_mapping(tomllib.loads(out.read_text()))
    shipped = load_mapping(ME_MAP)
    assert {k: draft.variables[k].name for k in shipped.variables} == {
        k: v.name for k, v in shipped.variables.items()}
    # export-ssp says ModelExchange, warns, and our master flies the SSP like the loop
    ssp = tmp_path / "me.ssp"
    capsys.readouterr()
    assert run_cli(["export-ssp", str(ssp), "--plant", str(me_plant), "--plant-mapping",
                    str(ME_MAP), "--fmu-dir", str(fmu_dir)]) == EXIT_OK
    assert "Model Exchange only" in capsys.readouterr().err
    with zipfile.ZipFile(ssp) as z:
        ssd = z.read("SystemStructure.ssd").decode()
    assert 'implementation="ModelExchange"' in ssd
    via_ssp = flight.run(ex.EntryExperiment(ssp=ssp, comm_step=1.0)).summary
    direct = flight.run(ex.EntryExperiment(fmu_dir=fmu_dir, comm_step=1.0, plant_fmu=me_plant,
                                       plant_mapping=ME_MAP)).summary
    assert via_ssp["downrange_error_km"] == pytest.approx(direct["downrange_error_km"],
                                                          abs=1e-12)
    # solver options: the Python API and the CLI; bad values refused in one line
    dop = flight.run(ex.EntryExperiment(fmu_dir=fmu_dir, comm_step=1.0, plant_fmu=me_plant,
                                    plant_mapping=ME_MAP, me_method="DOP853",
                                    me_rtol=1e-10)).summary
    assert dop["downrange_error_km"] == pytest.approx(direct["downrange_error_km"], abs=1e-6)
    assert dop["downrange_error_km"] != direct["downrange_error_km"]  # it was used
    with pytest.raises(ConfigurationError, match="me_rtol = 0.5"):
        experiment_check.check(ex.EntryExperiment(me_rtol=0.5))
    with pytest.raises(ConfigurationError, match="me_method"):
        open_component("plant", me_plant, solver=SolverOptions(method="Euler"))
    run_out = tmp_path / "run"
    assert run_cli(["run", "--plant", str(me_plant), "--plant-mapping", str(ME_MAP),
                    "--fmu-dir", str(fmu_dir), "--comm-step", "1", "--me-rtol", "1e-6",
                    "--out", str(run_out)]) == EXIT_OK
    assert (run_out / "summary.json").is_file()
    capsys.readouterr()
    assert run_cli(["run", "--plant", str(me_plant), "--plant-mapping", str(ME_MAP),
                    "--fmu-dir", str(fmu_dir), "--me-rtol", "1", "--out",
                    str(tmp_path / "bad")]) == EXIT_USAGE
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "me_rtol" in err[0] and not (tmp_path / "bad").exists()


def test_sweep_of_the_me_plant_by_contract_names(me_plant, fmu_dir, tmp_path):
    """sweep over plant.density_factor (-> rhoScale through the mapping) and the comm step,
    with the integrator's options from the CLI: each point equals the same flight run alone
    (measured: identical; DOP853 differs from RK45 by 6e-5 m here, so the option reached it)."""
    assert run_cli(["sweep", "--plant", str(me_plant), "--plant-mapping", str(ME_MAP),
                    "--fmu-dir", str(fmu_dir), "--set", "plant.density_factor=1.0,1.1",
                    "--comm-step", "1", "--me-method", "DOP853", "--workers", "0",
                    "--no-progress", "--no-plot", "--out", str(tmp_path / "sw")]) == EXIT_OK
    rows = list(__import__("csv").DictReader(open(tmp_path / "sw" / "sweep.csv")))
    assert len(rows) == 2
    for row in rows:
        k = float(row["plant.density_factor"])
        alone = flight.run(ex.EntryExperiment(fmu_dir=fmu_dir, comm_step=1.0, plant_fmu=me_plant,
                                          plant_mapping=ME_MAP, me_method="DOP853",
                                          plant_parameters={"density_factor": k})).summary
        assert float(row["downrange_error_km"]) == pytest.approx(alone["downrange_error_km"],
                                                                 abs=1e-12)
    assert rows[0]["downrange_error_km"] != rows[1]["downrange_error_km"]


# Scaled by each column's largest magnitude. Measured (dispersed case, our guidance): at
# h = 1 s the worst is the controller's drag_error (4.3e-8 of its range) and
# drag_rate_error_estimate (3.8e-8); the plant's outputs that are not states (altitude,
# downrange, crossrange, drag_accel, lift_accel, drag_rate) within 2e-10; at h = 0.1 s
# everything within 6.5e-9.
TWIN_TOL = {0.1: 2e-8, 1.0: 2e-7}


@pytest.mark.parametrize("version,h", [("2.0", 0.1), ("2.0", 1.0), ("3.0", 1.0)])
def test_every_contract_column_of_the_me_plant_is_its_cs_twins(me_plants, supplier, fmu_dir,
                                                               version, h):
    """SupplierMEPlant (ME, its equations in C) and SupplierPlant (co-simulation, RK4) are
    one vehicle: every column the loop records in contract names, not only the states,
    agrees, the outputs the plant computes from its state (drag, lift, drag rate, altitude,
    downrange) and those the summary derives (crossrange) included. plant.state_time is
    left out: SupplierPlant gives none, so its last row is the communication time, not the
    crossing's (summary.derive says so)."""
    me = flight.run(ex.EntryExperiment(fmu_dir=fmu_dir, comm_step=h, plant_fmu=me_plants[version],
                                       plant_mapping=ME_MAP, plant_parameters=DISPERSED)).result
    cs = flight.run(ex.EntryExperiment(fmu_dir=fmu_dir, comm_step=h, plant_fmu=supplier[0],
                                       plant_mapping=CS_MAP, plant_parameters=DISPERSED)).result
    contract = {k for k in me.columns if k.startswith("controller.")} | {
        f"plant.{v}" for v in ("altitude", "radius", "velocity", "flight_path_angle",
                               "heading", "longitude", "latitude", "downrange", "crossrange",
                               "drag_accel", "lift_accel", "drag_rate", "termination")}
    assert contract <= set(me.columns) & set(cs.columns)
    assert len(me.time) == len(cs.time)
    for key in sorted(contract):
        a, b = np.asarray(me[key], dtype=float), np.asarray(cs[key], dtype=float)
        if key in ("plant.termination", "controller.bank_reversals"):
            assert np.array_equal(a, b), key
            continue
        scale = max(float(np.max(np.abs(b))), 1e-300)
        assert float(np.max(np.abs(a - b))) <= TWIN_TOL[h] * scale, key
