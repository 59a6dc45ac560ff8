"""Either FMU swapped for one that another tool could have exported (native C, their own names
and units, not our contract): a plant with a Boolean stop and no diagnostics, a guidance with
two inputs in km/s and km and a command in degrees. Through check, run, mc, sweep, export-ssp
and libcosim, each against an independent reference."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from entry_cosim.studies.campaign import runner as mc
from entry_cosim.studies.campaign.config import CampaignConfig
from entry_cosim.studies.campaign.dispersions import Dispersion
from entry_cosim.entry import experiment as ex
from entry_cosim.entry.checks import check_dispersed_names
from entry_cosim.entry import fly as flight
from entry_cosim.studies.sweep import runner as sw
from entry_cosim.system.contract import check_fmu, errors
from entry_cosim.cli.main import EXIT_OK, EXIT_USAGE, run_cli
from entry_cosim.errors import ConfigurationError
from entry_cosim.system.mapping import load_mapping, parse_mapping

pytestmark = pytest.mark.fmu

ROOT = Path(__file__).resolve().parents[2]
PLANT_MAP = ROOT / "examples" / "SupplierPlant.mapping.toml"
GUIDANCE_MAP = ROOT / "examples" / "SupplierGuidance.mapping.toml"
DISPERSED = {"density_factor": 1.1, "cd_factor": 0.9}


def guidance_law(v_mps, alt_m, k_alt=0.0, alt0=126.1, altf=10.0):
    """SupplierGuidance's law written again from its documentation (deg)."""
    s = (6.75 - v_mps / 1e3) / (6.75 - 0.503)
    bank = 54.045 + (47.72 - 54.045) * s + k_alt * (alt_m / 1e3 - (alt0 + (altf - alt0) * s))
    return min(180.0, max(0.0, bank))


def reference_flight(h, k_alt=0.0, **plant):
    """Our plant's numerics (plant/flight.py, no FMI) flown by the guidance law above,
    sampled every h with the command held: (downrange, altitude, velocity) at the trigger."""
    from entry_cosim.plant import PlantParameters
    from entry_cosim.plant.flight import EntryFlight

    fl = EntryFlight(PlantParameters(**plant))
    k = 0
    while not fl.ended:
        o = fl.outputs()
        fl.advance((k + 1) * h, math.radians(guidance_law(o["velocity"], o["altitude"], k_alt)))
        k += 1
    o = fl.outputs()
    return o["downrange"], o["altitude"], o["velocity"]


def test_supplier_fmus_validate_and_are_not_our_contract(supplier):
    plant, guidance = supplier
    assert validate_fmu(str(plant)) == [] and validate_fmu(str(guidance)) == []
    found = check_fmu(plant, "plant")
    bad = {f.variable for f in errors(found)}
    assert {"bank_angle", "velocity"} <= bad
    # its `done` unmapped: no stop signal, a warning (it could stop through terminateSimulation)
    assert [f.severity for f in found if f.variable == "termination"] == ["warning"]
    (g,) = [f for f in errors(check_fmu(guidance, "controller")) if f.variable == "v_nav_kms"]
    assert "no plant signal feeds" in g.message


def test_check_through_the_mappings_has_only_notes(supplier, capsys):
    plant, guidance = supplier
    found = check_fmu(plant, "plant", load_mapping(PLANT_MAP))
    assert errors(found) == []
    notes = {f.variable for f in found if f.severity == "note"}
    # the diagnostics it lacks are notes, never errors
    assert {"state_time", "crossrange", "density", "gravity"} <= notes
    assert errors(check_fmu(guidance, "controller", load_mapping(GUIDANCE_MAP))) == []
    assert run_cli(["check", str(plant), "--role", "plant", "--plant-mapping",
                    str(PLANT_MAP)]) == EXIT_OK
    assert run_cli(["check", str(guidance), "--role", "controller", "--controller-mapping",
                    str(GUIDANCE_MAP)]) == EXIT_OK
    assert "meets the controller contract" in capsys.readouterr().out


def _as_dict(m):
    return {k: (v.name, v.is_explicit) for k, v in m.variables.items()}


def test_suggested_mappings_are_the_shipped_ones(supplier, native_plant_fmu, tmp_path):
    """The draft names exactly the pairs the examples use (and the C plant's)."""
    from entry_cosim.system.native_pair import native_mapping
    from entry_cosim.system.suggest import render

    for fmu, role, shipped in ((supplier[0], "plant", load_mapping(PLANT_MAP)),
                               (supplier[1], "controller", load_mapping(GUIDANCE_MAP))):
        text, guesses = render(fmu, role)
        draft = parse_mapping(__import__("tomllib").loads(text))
        assert _as_dict(draft) == _as_dict(shipped)
        assert guesses == len(shipped.variables)  # no name is the contract's: all guesses
    text, _ = render(native_plant_fmu, "plant")
    draft = parse_mapping(__import__("tomllib").loads(text))
    renamed = {k: v.name for k, v in draft.variables.items() if v.name != k}
    assert renamed == {k: v.name for k, v in native_mapping().variables.items()}
    out = tmp_path / "draft.toml"
    assert run_cli(["check", str(supplier[0]), "--role", "plant", "--suggest-mapping",
                    str(out)]) == EXIT_OK
    assert "# guess:" in out.read_text()


@pytest.mark.parametrize("h", [0.1, 1.0])
def test_supplier_plant_flies_our_guidance_like_our_plant(supplier, fmu_dir, loop, h):
    """Same equations, its own RK4 and trigger location: the downrange at the trigger agrees
    with our plant's within 1 m (measured: 8e-7 m at 0.1 s, 5e-7 m at 1 s). Its Boolean `done` ends
    the flight, the plant located the end, and units come from its definitions (km, deg)."""
    ours = flight.run(ex.EntryExperiment(fmu_dir=fmu_dir, comm_step=h,
                                     plant_parameters=DISPERSED), master=loop).summary
    exp = ex.EntryExperiment(fmu_dir=fmu_dir, comm_step=h, plant_fmu=supplier[0],
                             plant_mapping=PLANT_MAP, plant_parameters=DISPERSED)
    r = flight.run(exp)
    s = r.summary
    assert s["termination"] == "velocity-trigger" and s["end_located_by"] == "plant"
    assert s["stop"] == "plant.done"
    assert abs(s["downrange_error_km"] - ours["downrange_error_km"]) * 1e3 < 1.0
    assert abs(s["altitude_error_km"] - ours["altitude_error_km"]) * 1e3 < 1.0
    assert s["final_velocity_mps"] == pytest.approx(503.0, abs=1e-6)
    # the plant's km and degrees, converted: contract columns next to its own
    assert r.result.final("plant.altitude") == pytest.approx(r.result.final("plant.h") * 1e3,
                                                             rel=1e-12)
    assert r.result.final("plant.flight_path_angle") == pytest.approx(
        math.radians(r.result.final("plant.gamma")), rel=1e-12)
    assert "plant.state_time" in s["derived"] and "plant.crossrange" in s["derived"]
    assert s["crossrange_km"] == pytest.approx(ours["crossrange_km"], abs=1e-3)


@pytest.mark.parametrize("k_alt", [0.0, 0.2])
def test_supplier_guidance_matches_its_law_on_our_plant_numerics(supplier, fmu_dir, k_alt):
    """Our plant FMU flown by SupplierGuidance (v in km/s, altitude in km, bank in deg, all
    converted from its unit definitions) against the law flown on plant/flight.py directly:
    the same downrange within 1e-3 m (measured: 2e-9 m, 9e-9 m with k_alt = 0.2)."""
    exp = ex.EntryExperiment(fmu_dir=fmu_dir, controller_fmu=supplier[1],
                             controller_mapping=GUIDANCE_MAP,
                             controller_parameters={"k_alt": k_alt} if k_alt else {})
    s = flight.run(exp).summary
    down, alt, v = reference_flight(0.1, k_alt)
    assert s["termination"] == "velocity-trigger"
    assert abs(s["final_downrange_km"] * 1e3 - down) < 1e-3
    assert abs(s["final_altitude_km"] * 1e3 - alt) < 1e-3
    # what this guidance does not give is left out, and said
    assert "controller.drag_rate_estimate" in s["not_given"]
    assert s["drag_rate_estimate_error_rms"] is None and "observer_stable" not in s


def test_both_swapped_through_the_cli(supplier, fmu_dir, tmp_path, capsys):
    """Both supplier FMUs in one loop: CSV, summary and figures leave out what is not given."""
    out = tmp_path / "both"
    args = ["--plant", str(supplier[0]), "--plant-mapping", str(PLANT_MAP),
            "--controller", str(supplier[1]), "--controller-mapping", str(GUIDANCE_MAP),
            "--fmu-dir", str(fmu_dir)]
    assert run_cli(["run", *args, "--out", str(out), "--plot"]) == EXIT_OK
    text = capsys.readouterr().out
    assert "not given by the FMUs (left out)" in text
    assert "figure drag_rate.png left out: the FMUs do not give controller.drag_rate_estimate" \
        in text
    s = json.loads((out / "summary.json").read_text())
    header = (out / "trajectory.csv").read_text().splitlines()[0]
    assert "controller.drag_rate_estimate" not in header and "plant.density" not in header
    assert "plant.altitude [m]" in header and "plant.h [km]" in header
    assert (out / "drag.png").exists() and not (out / "drag_rate.png").exists()
    down, alt, _ = reference_flight(0.1)
    # the supplier plant's own trigger location against ours: within 1 m
    assert abs(s["final_downrange_km"] * 1e3 - down) < 1.0
    with open(out / "trajectory.csv") as fh:
        rows = list(csv.reader(fh))
    assert all(math.isfinite(float(x)) for x in rows[-1])  # no column of zeros or blanks


def test_guidance_needing_a_signal_the_plant_lacks_is_refused_naming_both(
        supplier, tmp_path, fmu_dir):
    m = tmp_path / "g.toml"
    m.write_text('role = "controller"\n[variables]\nvelocity = "v_nav_kms"\n'
                 'crossrange = "alt_nav_km"\nbank_angle = "bank_cmd_deg"\n')
    out = tmp_path / "never"
    exp = ex.EntryExperiment(fmu_dir=fmu_dir, plant_fmu=supplier[0], plant_mapping=PLANT_MAP,
                             controller_fmu=supplier[1], controller_mapping=m)
    with pytest.raises(ConfigurationError) as info:
        flight.run(exp)
    assert ("controller FMU SupplierGuidance.fmu: its input 'alt_nav_km' needs the plant's "
            "crossrange, which plant FMU SupplierPlant.fmu does not provide") in str(info.value)
    code = run_cli(["run", "--plant", str(supplier[0]), "--plant-mapping", str(PLANT_MAP),
                    "--controller", str(supplier[1]), "--controller-mapping", str(m),
                    "--fmu-dir", str(fmu_dir), "--out", str(out)])
    assert code == EXIT_USAGE and not out.exists()
    # another dimension: both variables and both units named
    m.write_text('role = "controller"\n[variables]\nvelocity = "v_nav_kms"\n'
                 'density = "alt_nav_km"\nbank_angle = "bank_cmd_deg"\n')
    (f,) = errors(check_fmu(supplier[1], "controller", load_mapping(m)))
    assert "contract density [kg/m3] and alt_nav_km [km]: another dimension" in f.message


def test_stop_condition_evaluated_by_the_master(supplier, fmu_dir):
    """A plant without a usable stop signal: `stop_when = "velocity <= 503"` ends the flight
    at the first communication point past it, the end state interpolated linearly between
    the last two points (checked by hand on the recorded rows), and said so."""
    m = load_mapping(PLANT_MAP)
    variables = {k: v for k, v in m.variables.items() if k != "termination"}
    data = {"role": "plant", "stop_when": "velocity <= 503",
            "variables": {k: v.name for k, v in variables.items()}}
    cond = parse_mapping(data, "cond")
    # V_stop lowered, so the plant flies on past 503 m/s and the master must find it
    exp = ex.EntryExperiment(fmu_dir=fmu_dir, plant_fmu=supplier[0], plant_mapping=cond,
                             plant_parameters={"trigger_velocity": 300.0})
    r = flight.run(exp)
    s = r.summary
    assert s["end_located_by"] == "communication-point"
    assert s["stop"] == "plant.velocity <= 503" and s["termination"] == "velocity-trigger"
    assert s["final_velocity_mps"] == pytest.approx(503.0, abs=1e-9)
    # by hand: the raw rows at the last two points (a second, uninterpolated run)
    raw = flight.run(ex.EntryExperiment(fmu_dir=fmu_dir, plant_fmu=supplier[0],
                                    plant_mapping=PLANT_MAP,
                                    plant_parameters={"trigger_velocity": 300.0},
                                    stop_time=r.result.time[-1]))
    k = len(r.result.time) - 1
    v0, v1 = raw.result["plant.V"][k - 1], raw.result["plant.V"][k]
    f = (503.0 - v0) / (v1 - v0)
    for col in ("plant.s_down", "plant.h"):
        want = raw.result[col][k - 1] + f * (raw.result[col][k] - raw.result[col][k - 1])
        assert r.result[col][-1] == pytest.approx(want, rel=1e-12)
    assert s["final_time_s"] == pytest.approx(r.result.time[k - 1] + f * 0.1, abs=1e-12)
    # the condition travels in an SSP, and our master evaluates it there too
    from entry_cosim.entry.system import entry_loop_system
    from entry_cosim.system.ssp import read_ssp, write_ssp
    from entry_cosim.system.description import run_system

    ssp = write_ssp(entry_loop_system(supplier[0], fmu_dir / "DragGuidance.fmu", cond,
                                      parameters={"plant": {"trigger_velocity": 300.0}}),
                    fmu_dir.parent / "cond_ssp" / "cond.ssp")
    sysd = read_ssp(ssp)
    try:
        assert sysd.stop_condition is not None and sysd.stop_signal is None
        res = run_system(sysd, comm_step=0.1)
    finally:
        sysd.cleanup()
    assert res.ended_by == "stop-condition"
    assert res.final("plant.s_down") == pytest.approx(r.result.final("plant.s_down"), rel=1e-12)
    # and close to where the plant itself locates 503 m/s (linear over one 0.1 s step:
    # measured 0.17 mm downrange, 0.27 mm altitude)
    located = flight.run(ex.EntryExperiment(fmu_dir=fmu_dir, plant_fmu=supplier[0],
                                        plant_mapping=PLANT_MAP)).summary
    assert abs(s["downrange_error_km"] - located["downrange_error_km"]) * 1e3 < 0.5


def test_campaign_of_the_supplier_plant_disperses_by_contract_names(supplier, fmu_dir,
                                                                    tmp_path):
    """mc with the supplier plant: Table 2's plant.density_factor etc. reach k_rho, k_cd,
    k_cl, k_m through the mapping: every run agrees with our plant's within 1 m."""
    base = dict(fmu_dir=fmu_dir, comm_step=1.0)
    ours = CampaignConfig(runs=3, seed=4, base=ex.EntryExperiment(**base))
    theirs = CampaignConfig(runs=3, seed=4, base=ex.EntryExperiment(
        **base, plant_fmu=supplier[0], plant_mapping=PLANT_MAP))
    a = mc.run_campaign(ours, tmp_path / "a", workers=0, progress=False, plots=False)
    b = mc.run_campaign(theirs, tmp_path / "b", workers=0, progress=False, plots=False)
    for ra, rb in zip(sorted(a.rows, key=lambda r: r["run"]), sorted(b.rows,
                                                                     key=lambda r: r["run"])):
        assert rb["status"] == "ok" and rb["termination"] == "velocity-trigger"
        assert abs(float(ra["downrange_error_km"]) - float(rb["downrange_error_km"])) < 1e-3
        # the floor flights go through the mapping too (sigma_deg, Boolean done, h in km):
        # the same reachable range as with our plant
        for key in ("floor_km", "full_up_error_km", "full_down_error_km", "altitude_floor_km"):
            if ra[key] in ("", "ground", "skip-out", "stop-time"):
                assert rb[key] == ra[key], key
            else:
                assert abs(float(ra[key]) - float(rb[key])) < 1e-6, key  # measured 1e-9 km
    spread = [float(r["downrange_error_km"]) for r in b.rows]
    assert max(spread) - min(spread) > 1.0  # the dispersions act
    assert b.summary["campaign"]["plant_mapping"] == str(PLANT_MAP)


@pytest.mark.slow
def test_campaign_of_both_supplier_fmus_on_dask(supplier, fmu_dir, tmp_path):
    """Both swapped, on two Dask workers: the mappings travel with the experiment; the rows
    equal the serial ones."""
    cfg = CampaignConfig(runs=4, seed=1, base=ex.EntryExperiment(
        fmu_dir=fmu_dir, comm_step=1.0, plant_fmu=supplier[0], plant_mapping=PLANT_MAP,
        controller_fmu=supplier[1], controller_mapping=GUIDANCE_MAP))
    s = mc.run_campaign(cfg, tmp_path / "s", workers=0, progress=False, plots=False)
    d = mc.run_campaign(cfg, tmp_path / "d", workers=2, progress=False, plots=False)
    def key(r):
        return int(r["run"])

    assert sorted(s.rows, key=key) == sorted(d.rows, key=key)
    assert all(r["status"] == "ok" for r in d.rows)


def test_sweep_of_both_supplier_fmus(supplier, fmu_dir, tmp_path):
    """A sweep over a contract-named plant parameter and a guidance parameter of the
    supplier's own: each point equals the single run of the same values."""
    base = ex.EntryExperiment(fmu_dir=fmu_dir, comm_step=0.5, plant_fmu=supplier[0],
                              plant_mapping=PLANT_MAP, controller_fmu=supplier[1],
                              controller_mapping=GUIDANCE_MAP)
    axes = [sw.parse_axis("plant.density_factor", "0.9,1.1"),
            sw.parse_axis("controller.k_alt", "0,0.2")]
    res = sw.run_sweep(base, axes, tmp_path / "sw", workers=0, progress=False, plots=False)
    assert [r["status"] for r in res.rows] == ["ok"] * 4
    one = flight.run(sw.point_experiment(base, {"plant.density_factor": 1.1,
                                            "controller.k_alt": 0.2})).summary
    (row,) = [r for r in res.rows if r["plant.density_factor"] == 1.1
              and r["controller.k_alt"] == 0.2]
    assert row["downrange_error_km"] == one["downrange_error_km"]
    assert len({r["downrange_error_km"] for r in res.rows}) == 4


def test_export_ssp_of_both_runs_the_same_in_libcosim(supplier, fmu_dir, tmp_path):
    """export-ssp of the swapped loop: schema-valid; our master runs it like the mapped
    run; libcosim (Jacobi) gives our Jacobi trajectories within 1e-6 m (measured: 1.3e-8 m
    downrange, 1e-9 m altitude, 1.1e-10 m/s, 1.2e-13 deg)."""
    from entry_cosim.system.libcosim import run_libcosim
    from entry_cosim.system.ssp import read_ssp
    from entry_cosim.system.description import run_system

    ssp = tmp_path / "supplier.ssp"
    args = ["--plant", str(supplier[0]), "--plant-mapping", str(PLANT_MAP),
            "--controller", str(supplier[1]), "--controller-mapping", str(GUIDANCE_MAP),
            "--fmu-dir", str(fmu_dir)]
    assert run_cli(["export-ssp", str(ssp), *args, "--set", "plant.density_factor=1.1",
                    "--ssv"]) == EXIT_OK
    sysd = read_ssp(ssp)
    try:
        assert sysd.warnings == []  # valid against the SSP 1.0 schemas
        assert sysd.parameters["plant"] == {"k_rho": 1.1}
        assert sysd.stop_signal == ("plant", "done")
        ours = run_system(sysd, comm_step=0.1, scheme="jacobi")
    finally:
        sysd.cleanup()
    direct = flight.run(ex.EntryExperiment(
        fmu_dir=fmu_dir, scheme="jacobi", plant_fmu=supplier[0], plant_mapping=PLANT_MAP,
        controller_fmu=supplier[1], controller_mapping=GUIDANCE_MAP,
        plant_parameters={"density_factor": 1.1}))
    assert ours.final("plant.s_down") == direct.result.final("plant.s_down")
    via = flight.run(ex.EntryExperiment(ssp=ssp, scheme="jacobi"))
    assert via.summary["downrange_error_km"] == direct.summary["downrange_error_km"]
    lc = run_libcosim(ssp, 0.1, ours.steps, ["plant.s_down", "plant.h", "plant.V",
                                             "controller.bank_cmd_deg"])
    for col, atol in (("plant.s_down", 1e-9), ("plant.h", 1e-9), ("plant.V", 1e-7),
                      ("controller.bank_cmd_deg", 1e-7)):
        assert np.max(np.abs(lc[col] - ours[col])) < atol, col


def test_cli_mc_and_sweep_of_the_supplier_loop_and_its_ssp(supplier, fmu_dir, tmp_path):
    """mc and sweep take --plant-mapping/--controller-mapping, and fly the exported SSP of
    the same loop to the same rows (the Monte Carlo gains, which this guidance does not
    have, are left out; Table 2's dispersions reach k_rho, k_cd, k_cl, k_m)."""
    swap = ["--plant", str(supplier[0]), "--plant-mapping", str(PLANT_MAP),
            "--controller", str(supplier[1]), "--controller-mapping", str(GUIDANCE_MAP),
            "--fmu-dir", str(fmu_dir)]
    common = ["--runs", "2", "--seed", "3", "--comm-step", "1", "--workers", "0",
              "--no-progress", "--no-plot"]
    assert run_cli(["mc", *swap, *common, "--out", str(tmp_path / "a")]) == EXIT_OK
    ssp = tmp_path / "loop.ssp"
    assert run_cli(["export-ssp", str(ssp), *swap]) == EXIT_OK
    assert run_cli(["mc", "--ssp", str(ssp), *common, "--out", str(tmp_path / "b")]) == EXIT_OK

    def rows(d):  # row_crc32 is of each campaign's own configuration: left out
        with open(d / "runs.csv") as fh:
            return [{k: v for k, v in r.items() if k != "row_crc32"}
                    for r in csv.DictReader(fh)]

    a, b = rows(tmp_path / "a"), rows(tmp_path / "b")
    assert [r["status"] for r in a] == ["ok", "ok"] and a == b
    assert run_cli(["sweep", *swap, "--set", "plant.density_factor=0.9,1.1", "--comm-step", "1",
                    "--workers", "0", "--no-progress", "--no-plot",
                    "--out", str(tmp_path / "sw")]) == EXIT_OK
    assert run_cli(["mc", "--ssp", str(ssp), "--plant-mapping", str(PLANT_MAP), *common,
                    "--out", str(tmp_path / "c")]) == EXIT_USAGE


def test_a_plant_without_drag_rate_flies_the_observer(supplier, fmu_dir, tmp_path):
    """The paper's premise: no drag-rate measurement. With `drag_rate` left out of the
    mapping, DragGuidance's drag_rate input stays unconnected and the observer flies the
    same flight bit for bit (it never reads that input); the measured mode is refused naming
    both, before anything runs, also from the loop's SSP."""
    m = load_mapping(PLANT_MAP)
    no_rate = parse_mapping({"role": "plant", "variables": {
        k: v.name for k, v in m.variables.items() if k != "drag_rate"}}, "no-rate")
    base = dict(fmu_dir=fmu_dir, comm_step=0.5, plant_fmu=supplier[0])
    a = flight.run(ex.EntryExperiment(**base, plant_mapping=PLANT_MAP)).summary
    b = flight.run(ex.EntryExperiment(**base, plant_mapping=no_rate)).summary
    assert b["downrange_error_km"] == a["downrange_error_km"]
    assert "plant.drag_rate" in b["not_given"] and b["drag_rate_estimate_error_rms"] is None
    with pytest.raises(ConfigurationError, match="drag_rate_source = 'measured' needs the "
                       "plant's drag_rate, which plant FMU SupplierPlant.fmu does not"):
        flight.run(ex.EntryExperiment(**base, plant_mapping=no_rate, drag_rate="measured"))
    from entry_cosim.entry.system import entry_loop_system
    from entry_cosim.system.ssp import write_ssp

    ssp = write_ssp(entry_loop_system(supplier[0], fmu_dir / "DragGuidance.fmu", no_rate),
                    tmp_path / "no_rate.ssp")
    with pytest.raises(ConfigurationError, match="needs the plant's drag_rate"):
        flight.run(ex.EntryExperiment(ssp=ssp, controller_parameters={
            "drag_rate_source": "measured"}))
    assert not errors(check_fmu(supplier[0], "plant", no_rate))


def test_a_plant_without_heading_or_downrange_flies_with_lateral_and_range_update_off(
        supplier, fmu_dir, tmp_path):
    """DragGuidance reads longitude, latitude and heading only with lateral = true, downrange
    only with range_update = true: with the supplier plant's heading and downrange left out
    of the mapping, those inputs stay unconnected and the paper's flight is the same bit for
    bit; each mode is refused naming its signal, before anything runs (also from the loop's
    SSP and through the CLI: exit 2, nothing written); with the signals mapped, lateral flies
    and lands on the entry plane."""
    m = load_mapping(PLANT_MAP)
    lacking = parse_mapping({"role": "plant", "variables": {
        k: v.name for k, v in m.variables.items() if k not in ("heading", "downrange")}},
        "lacking")
    base = dict(fmu_dir=fmu_dir, comm_step=0.5, plant_fmu=supplier[0])
    a = flight.run(ex.EntryExperiment(**base, plant_mapping=PLANT_MAP)).summary
    b = flight.run(ex.EntryExperiment(**base, plant_mapping=lacking)).summary
    assert b["downrange_error_km"] == a["downrange_error_km"]
    assert b["crossrange_km"] == a["crossrange_km"] and abs(a["crossrange_km"]) > 40.0
    for param, signal in (("lateral", "heading"), ("range_update", "downrange")):
        with pytest.raises(ConfigurationError, match=f"{param} = true needs the plant's "
                           f"{signal}, which plant FMU SupplierPlant.fmu does not provide"):
            flight.run(ex.EntryExperiment(**base, plant_mapping=lacking,
                                          controller_parameters={param: True}))
    from entry_cosim.entry.system import entry_loop_system
    from entry_cosim.system.ssp import write_ssp

    ssp = write_ssp(entry_loop_system(supplier[0], fmu_dir / "DragGuidance.fmu", lacking),
                    tmp_path / "lacking.ssp")
    with pytest.raises(ConfigurationError, match="lateral = true needs the plant's heading"):
        flight.run(ex.EntryExperiment(ssp=ssp, controller_parameters={"lateral": True}))
    with pytest.raises(ConfigurationError, match="needs the plant's downrange"):
        flight.run(ex.EntryExperiment(ssp=ssp, controller_parameters={"range_update": True}))
    out = tmp_path / "never"
    lacking_file = tmp_path / "lacking.toml"
    lacking_file.write_text('role = "plant"\n[variables]\n' + "".join(
        f'{k} = "{v.name}"\n' for k, v in lacking.variables.items()))
    assert run_cli(["run", "--plant", str(supplier[0]), "--plant-mapping", str(lacking_file),
                    "--set", "controller.lateral=true", "--fmu-dir", str(fmu_dir),
                    "--out", str(out)]) == EXIT_USAGE and not out.exists()
    # the supplier plant's heading and position, in degrees, converted: lateral lands on
    # the entry plane (measured 0.026 km after 4 reversals, against 42.5 km without)
    on = flight.run(ex.EntryExperiment(**base, plant_mapping=PLANT_MAP,
                                       controller_parameters={"lateral": True})).summary
    assert abs(on["crossrange_km"]) < 0.2


def test_unknown_parameter_of_a_swapped_fmu_is_refused_before_flying(supplier, fmu_dir,
                                                                     tmp_path):
    base = ex.EntryExperiment(fmu_dir=fmu_dir, plant_fmu=supplier[0], plant_mapping=PLANT_MAP,
                              controller_fmu=supplier[1], controller_mapping=GUIDANCE_MAP)
    bad = (Dispersion("plant.density_factr", "uniform", 0.9, 1.1),)
    with pytest.raises(ConfigurationError, match="plant.density_factr: not a Real parameter "
                       "of the plant FMU SupplierPlant.fmu"):
        mc.run_campaign(CampaignConfig(runs=2, dispersions=bad, base=base), tmp_path / "mc",
                        workers=0, progress=False)
    with pytest.raises(ConfigurationError, match="controller.k_altt: not a parameter"):
        sw.run_sweep(base, [sw.parse_axis("controller.k_altt", "0,1")], tmp_path / "sw",
                     workers=0, progress=False)
    assert not (tmp_path / "mc" / "runs.csv").exists() and not (tmp_path / "sw").exists()
    # by contract name (through the mapping) and by the FMU's own name, both accepted
    check_dispersed_names(base, ["plant.density_factor", "plant.k_cd", "controller.k_alt"])
