"""Our C plant EntryPlantC (FMI 2.0 and 3.0, Co-Simulation and Model Exchange in the same
FMU) flown through its Model Exchange interface by our master (plant_interface /
--plant-interface model-exchange: cosim/components/model_exchange.py integrates it), against its own
co-simulation flight and the paper's equations written again (tests/oracles/paper_reference.py);
the choice refused where the FMU lacks the interface; kept by the campaign's caches and the
SSP export."""

from __future__ import annotations

import csv
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest
from entry_cosim.entry import experiment as ex
from entry_cosim.entry.checks import check
from entry_cosim.entry import fly as flight
from entry_cosim.studies import worker_cache
from entry_cosim.cli.main import EXIT_OK, EXIT_USAGE, run_cli
from entry_cosim.components.factory import open_component
from entry_cosim.components.model_exchange import ModelExchange
from entry_cosim.errors import ConfigurationError, FmuLoadError
from entry_cosim.entry.system import describe
from entry_cosim.system.ssp import read_ssp, write_ssp

from ..oracles import paper_reference as pr

pytestmark = pytest.mark.fmu

DISPERSED = {"density_factor": 1.1, "cd_factor": 0.9}


@pytest.fixture(scope="module")
def native_pairs(native_plant_fmu, native_guidance_fmu, native_fmi3):
    """{"2.0": (EntryPlantC, DragGuidanceC), "3.0": the same, FMI 3.0}."""
    return {"2.0": (native_plant_fmu, native_guidance_fmu),
            "3.0": (native_fmi3["plant"], native_fmi3["controller"])}


def _exp(pair, h, interface, **kw):
    return ex.EntryExperiment(plant_fmu=pair[0], controller_fmu=pair[1], fmus="native",
                              comm_step=h, plant_parameters=DISPERSED,
                              plant_interface=interface, **kw)


@pytest.mark.parametrize("version", ["2.0", "3.0"])
@pytest.mark.parametrize("h", [0.1, 1.0])
def test_c_plant_flies_as_model_exchange_like_its_co_simulation_and_the_paper(
        native_pairs, version, h):
    """The dispersed case, observer, DragGuidanceC. Measured (RK45 at rtol 1e-8; FMI 2.0
    and 3.0 alike): ME 3.9e-8 m (h = 0.1 s) and 7.7e-5 m (h = 1 s) in downrange from the
    reference, CS (the FMU's RK4 substeps) 1.3e-6 m at both; the trigger at 503 m/s within
    3.2e-10 m/s, its time within 5.9e-8 s of the reference's."""
    pair = native_pairs[version]
    me_exp = _exp(pair, h, "model-exchange")
    master = flight.open_master(me_exp)
    try:
        plant = master.by_name["plant"]
        assert isinstance(plant.interface, ModelExchange) and plant.fmi3 == (version == "3.0")
        me = flight.run(me_exp, master=master).summary
        assert plant.interface.statistics["state_events"] == 1  # the trigger, as an event indicator
    finally:
        flight.close_master(master)
    cs = flight.run(_exp(pair, h, "co-simulation")).summary
    ref = pr.closed_loop(pr.Vehicle(**DISPERSED), h=h)
    for s in (me, cs):
        assert s["status"] == "ok" and s["termination"] == "velocity-trigger"
        assert s["communication_steps"] == ref.samples
    tol = {0.1: 1e-6, 1.0: 5e-4}[h]
    assert abs(me["final_downrange_km"] * 1e3 - ref.downrange) < tol
    assert abs(me["final_altitude_km"] * 1e3 - ref.altitude) < tol
    assert abs(cs["final_downrange_km"] * 1e3 - ref.downrange) < 1e-5
    assert abs(me["final_downrange_km"] - cs["final_downrange_km"]) * 1e3 < tol + 1e-5
    assert me["final_downrange_km"] != cs["final_downrange_km"]  # two integrators flew
    assert me["final_velocity_mps"] == pytest.approx(503.0, abs=1e-8)
    assert me["final_time_s"] == pytest.approx(ref.time, abs=3e-7)


def test_auto_is_co_simulation_and_bad_choices_are_refused(native_pairs, plant_fmu, fmu_dir,
                                                           tmp_path, capsys):
    c_plant = native_pairs["2.0"][0]
    auto = open_component("plant", c_plant)
    try:
        assert not isinstance(auto.interface, ModelExchange)  # both interfaces: co-simulation
    finally:
        auto.close()
    with pytest.raises(ConfigurationError, match="plant_interface = 'me'"):
        check(ex.EntryExperiment(plant_interface="me"))
    with pytest.raises(ConfigurationError, match="interface 'me'"):
        open_component("plant", c_plant, interface="me")
    # the pythonfmu plant is co-simulation only
    with pytest.raises(FmuLoadError, match=r"EntryPlant\.fmu has no model exchange interface"):
        open_component("plant", plant_fmu, interface="model-exchange")
    # the CLI: one line naming the FMU, exit 2, nothing written
    capsys.readouterr()
    out = tmp_path / "run"
    assert run_cli(["run", "--fmu-dir", str(fmu_dir), "--plant-interface", "model-exchange",
                    "--out", str(out)]) == EXIT_USAGE
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "EntryPlant.fmu has no model exchange interface" in err[0]
    assert not (out / "summary.json").exists()
    assert run_cli(["run", "--fmu-dir", str(fmu_dir), "--plant-interface", "ME",
                    "--out", str(out)]) == EXIT_USAGE
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--plant-interface" in err[0]


def test_co_simulation_refused_of_a_model_exchange_only_fmu(fmu_dir):
    from build_suppliers import build_me_plant

    me_only = build_me_plant(fmu_dir / "me")
    with pytest.raises(FmuLoadError, match=r"SupplierMEPlant\.fmu has no co-simulation "
                                           r"interface \(it has model exchange\)"):
        open_component("plant", me_only, interface="co-simulation")


def test_mc_keeps_the_interface_per_master_and_floor(native_pairs, tmp_path):
    """2 runs of Table 2's dispersions at h = 1 s, CS then ME in one process (workers 0,
    the per-process master and floor caches): the ME campaign flew ME, its floor flights
    too (the rows differ from CS's by the integrators' difference: measured 8e-8 km in
    downrange, 5e-8 km in the full-lift-up floor flight's), which a cache keyed without
    the interface would not."""
    pair = native_pairs["2.0"]
    common = ["--runs", "2", "--seed", "3", "--comm-step", "1", "--workers", "0",
              "--no-plot", "--no-progress", "--fmus", "native", "--plant", str(pair[0]),
              "--controller", str(pair[1])]
    rows = {}
    for interface in ("co-simulation", "model-exchange"):
        out = tmp_path / interface
        assert run_cli(["mc", *common, "--plant-interface", interface,
                        "--out", str(out)]) == EXIT_OK
        with open(out / "runs.csv") as fh:
            rows[interface] = sorted(csv.DictReader(fh), key=lambda r: int(r["run"]))
    cs, me = rows["co-simulation"], rows["model-exchange"]
    assert len(me) == 2 and all(r["status"] == "ok" for r in cs + me)
    for a, b in zip(cs, me):
        assert a["downrange_error_km"] != b["downrange_error_km"]
        assert abs(float(a["downrange_error_km"]) - float(b["downrange_error_km"])) < 1e-6
        assert a["full_up_error_km"] != b["full_up_error_km"]  # the floor flyer's ME
        for col in ("full_up_error_km", "floor_km"):
            assert abs(float(a[col]) - float(b[col])) < 1e-6, col
    assert worker_cache._MASTERS and len({k[-1] for k in worker_cache._MASTERS}) >= 2


def test_ssp_export_records_the_choice_and_flies_it(native_pairs, tmp_path, capsys):
    """export with plant_interface model-exchange: implementation="ModelExchange" for the
    plant; read back, our master integrates it (the same flight as the loop's, to 1e-12 km).
    The CLI's export-ssp takes the option and warns that it was chosen."""
    capsys.readouterr()
    cli_ssp = tmp_path / "cli.ssp"
    assert run_cli(["export-ssp", str(cli_ssp), "--plant", str(native_pairs["2.0"][0]),
                    "--controller", str(native_pairs["2.0"][1]), "--fmus", "native",
                    "--plant-interface", "model-exchange"]) == EXIT_OK
    assert "its Model Exchange interface chosen" in capsys.readouterr().err
    cli_back = read_ssp(cli_ssp)
    try:
        assert cli_back.interfaces == {"plant": "model-exchange"}
    finally:
        cli_back.cleanup()
    pair = native_pairs["2.0"]
    exp = _exp(pair, 1.0, "model-exchange")
    system = describe(exp)
    try:
        ssp = write_ssp(system, tmp_path / "me.ssp")
    finally:
        system.cleanup()
    with zipfile.ZipFile(ssp) as z:
        ssd = ET.fromstring(z.read("SystemStructure.ssd"))
    impl = {c.get("name"): c.get("implementation") for c in ssd.iter()
            if c.tag.endswith("}Component")}
    assert impl == {"plant": "ModelExchange", "controller": "CoSimulation"}
    back = read_ssp(ssp)
    try:
        assert back.interfaces == {"plant": "model-exchange"}
    finally:
        back.cleanup()
    via_ssp = flight.run(ex.EntryExperiment(ssp=ssp, comm_step=1.0)).summary
    direct = flight.run(exp).summary
    assert via_ssp["final_downrange_km"] == pytest.approx(direct["final_downrange_km"],
                                                          abs=1e-12)
    cs = flight.run(_exp(pair, 1.0, "co-simulation")).summary
    assert via_ssp["final_downrange_km"] != cs["final_downrange_km"]


# Every recorded column of the ME flight against the CS flight's, scaled by the column's
# largest magnitude. Measured (the dispersed case, DragGuidanceC, FMI 2.0 and 3.0 alike):
# at h = 1 s the worst column is the controller's drag_error (5.5e-8 of its range), then
# drag_rate_error_estimate (4.7e-8); the plant's outputs that are not states (altitude,
# downrange, crossrange, density, drag_acc, lift_acc, drag_acc_rate, gravity,
# bank_angle_flown, t_state) within 5e-9; at h = 0.1 s everything within 6.5e-9. Integer
# and Boolean columns (flight_end, termination, bank_reversals) are equal.
EVERY_COLUMN_TOL = {0.1: 2e-8, 1.0: 2e-7}
DISCRETE = ("plant.flight_end", "plant.termination", "controller.bank_reversals")


@pytest.mark.parametrize("version", ["2.0", "3.0"])
@pytest.mark.parametrize("h", [0.1, 1.0])
def test_every_output_column_of_the_me_flight_is_the_cs_flights(native_pairs, version, h):
    """Not only the states: a Model Exchange path that computes an output that is not a
    state wrongly (the bank flown, the drag rate, the ranges) would pass the state tests."""
    pair = native_pairs[version]
    me = flight.run(_exp(pair, h, "model-exchange"))
    cs = flight.run(_exp(pair, h, "co-simulation"))
    assert set(me.result.columns) == set(cs.result.columns)
    plant_outputs = {k for k in me.result.columns if k.startswith("plant.")}
    for name in ("altitude", "downrange", "crossrange", "density", "drag_acc", "lift_acc",
                 "drag_acc_rate", "gravity", "bank_angle_flown", "t_state", "flight_end"):
        assert f"plant.{name}" in plant_outputs
    assert len(me.result.time) == len(cs.result.time)
    for key in sorted(me.result.columns):
        a = np.asarray(me.result[key], dtype=float)
        b = np.asarray(cs.result[key], dtype=float)
        if key in DISCRETE:
            assert np.array_equal(a, b), key
            continue
        scale = max(float(np.max(np.abs(b))), 1e-300)
        assert float(np.max(np.abs(a - b))) <= EVERY_COLUMN_TOL[h] * scale, key
    # and the summary: every number within the same scaled tolerance, the rest equal
    for key, b in cs.summary.items():
        a = me.summary[key]
        if isinstance(b, float):
            assert a == pytest.approx(b, rel=EVERY_COLUMN_TOL[h], abs=1e-12), key
        elif key not in ("plant_interface", "end_located_by"):
            assert a == b, key
    # the same end found two ways: the co-simulation plant locates its own trigger inside
    # its step; under Model Exchange the master's integrator locates it as a state event
    assert (cs.summary["end_located_by"], me.summary["end_located_by"]) == ("plant",
                                                                           "state-event")
