"""A plant from CasADi: written in DaeBuilder from the paper's equations and exported by
CasADi's own FMU export (tests/fixtures/casadi_plant.py; the casadi_plant fixture of
tests/conftest.py), flown as a user would: the draft mapping of `check --suggest-mapping` as
it comes, our guidance, the master's integrator.

References: the paper's equations written again (tests/oracles/paper_reference.py, DOP853 at
rtol 1e-12, nothing of entry_cosim), for the open loop and the dispersed closed loop."""

from __future__ import annotations

import tomllib
import zipfile

import numpy as np
import pytest
from fmpy.validation import validate_fmu
from scipy.integrate import solve_ivp

from entry_cosim.entry import experiment as ex
from entry_cosim.entry import fly as flight
from entry_cosim.cli.main import EXIT_OK, run_cli
from entry_cosim.system.contract import check_fmu, errors
from entry_cosim.components.factory import open_component
from entry_cosim.components.constant import ConstantSource
from entry_cosim.master import compiled
from entry_cosim.master.algorithm import Connection, Master, Settings
from entry_cosim.system.mapping import load_mapping
from entry_cosim.system.suggest import write_suggestion

from tests.oracles import paper_reference as pr

pytestmark = pytest.mark.fmu

DISPERSED = {"density_factor": 1.1, "cd_factor": 0.9}
# What each contract variable is in the CasADi plant (the paper's symbols; phi longitude,
# theta latitude as the paper and the FMU's descriptions say)
RIGHT = {"bank_angle": "sigma", "planet_radius": "r0", "mu": "mu", "density_surface": "rho0",
         "scale_height": "hs", "mass": "m", "reference_area": "S", "mass_factor": "k_m",
         "density_factor": "k_rho", "cl_factor": "k_CL", "cd_factor": "k_CD",
         "trigger_velocity": "v_f", "altitude": "h", "radius": "r", "velocity": "v",
         "flight_path_angle": "gamma", "heading": "chi", "longitude": "phi",
         "latitude": "theta", "density": "rho", "drag_accel": "D", "lift_accel": "L",
         "gravity": "g", "termination": "stop"}


@pytest.fixture(scope="session")
def casadi_draft(casadi_plant, tmp_path_factory):
    """The draft plant mapping `check --suggest-mapping` writes for it, as it comes."""
    out, _ = write_suggestion(casadi_plant, "plant",
                              tmp_path_factory.mktemp("draft") / "casadi.toml")
    return out


def test_the_export_is_what_casadi_writes(casadi_plant):
    """FMI 3.0, Model Exchange only, one event indicator; units without definitions (fmpy's
    validation says so for each), states without start values in the XML."""
    with zipfile.ZipFile(casadi_plant) as z:
        text = z.read("modelDescription.xml").decode()
    assert 'fmiVersion="3.0"' in text and "<ModelExchange" in text
    assert "<CoSimulation" not in text and "<UnitDefinitions" not in text
    problems = validate_fmu(str(casadi_plant))
    assert sum("not defined" in p for p in problems) >= 10
    comp = open_component("plant", casadi_plant)
    try:
        assert comp.interface.nx == 7 and comp.interface.nz == 1 and comp.input_names == ("sigma",)
        assert all(comp.variables[n].start is None for n in ("r", "v", "gamma", "stop"))
    finally:
        comp.close()


def test_open_loop_matches_the_papers_equations(casadi_plant):
    """Bank 0.9 rad held, h = 1 s, the stop flag as the stop signal: every communication point
    against a DOP853 solve of Eqs. 1-4 at rtol 1e-12, and the end at the flag's event against
    the reference's own trigger event (tests/oracles/paper_reference.py). Measured: the event
    3.6e-9 s and 13 um in downrange from the reference's."""
    comp = open_component("plant", casadi_plant)
    master = Master([ConstantSource("command", {"bank_angle": 0.9}), comp],
                    [Connection("command", "bank_angle", "plant", "sigma")])
    with master:
        r = master.run(Settings(comm_step=1.0, stop_signal=("plant", "stop")))
    veh = pr.Vehicle()
    ref = pr.open_loop(veh, 0.9, h=1.0)
    assert r.ended_by == "stop-signal"
    assert r.metadata["end_event"]["component"] == "plant"
    te = r.metadata["end_event"]["time"]
    assert te == pytest.approx(ref.time, abs=1e-8)
    names = ("r", "phi", "theta", "v", "gamma", "chi")
    states = np.array([r[f"plant.{n}"] for n in names])
    sol = solve_ivp(lambda _t, y: pr.eom(y, 0.9, veh), (0.0, r.time[-2]), veh.x0,
                    method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True)
    want = sol.sol(r.time[:-1])
    assert np.allclose(states[:, :-1], want, rtol=1e-8, atol=1e-9)
    assert np.allclose(states[:, -1], ref.state, rtol=1e-9, atol=1e-9)
    assert abs(r.final("plant.v") - 503.0) < 1e-6
    assert r.final("plant.stop") == 1.0
    assert np.all(r["plant.stop"][:-1] == 0.0)


def test_the_draft_mapping_is_right_line_by_line(casadi_plant, casadi_draft):
    """Every line the draft maps is the right variable (measured: 24 of 24), and it checks
    clean as it comes, its stop the Float64 flag."""
    drafted = tomllib.loads(casadi_draft.read_text())["variables"]
    right = {k: v for k, v in drafted.items() if RIGHT.get(k) == v}
    assert right == drafted and len(drafted) == len(RIGHT)
    assert errors(check_fmu(casadi_plant, "plant", _mapping(casadi_draft))) == []


def _mapping(path):
    return load_mapping(path, "plant")


def _with_stop_when(draft, tmp_path, keep_flag=False, condition="velocity <= trigger_velocity"):
    """The draft with stop_when (and without its termination line unless keep_flag)."""
    lines = [ln for ln in draft.read_text().splitlines()
             if keep_flag or not ln.startswith("termination =")]
    i = lines.index("[variables]")
    lines.insert(i, f'stop_when = "{condition}"')
    out = tmp_path / "casadi_stop_when.toml"
    out.write_text("\n".join(lines) + "\n")
    return out


@pytest.mark.parametrize("stop", ["flag", "stop_when"])
@pytest.mark.parametrize("h", [0.1, 1.0])
def test_dispersed_closed_loop_through_the_draft(casadi_plant, casadi_draft, fmu_dir, tmp_path,
                                                 h, stop):
    """Our guidance (C) flying the CasADi plant through the draft mapping as it comes (its
    stop: the flag the draft maps as termination) or with stop_when instead: density x1.1,
    C_D x0.9, observer, against the paper's equations (tests/oracles/paper_reference.py). Both
    end at the event, located by the master's integrator (end_located_by: state-event). Measured
    (RK45, rtol 1e-8): 4e-8 m (h = 0.1 s) and 7.7e-5 m (h = 1 s) in downrange, either stop."""
    mapping = casadi_draft if stop == "flag" else _with_stop_when(casadi_draft, tmp_path)
    run = flight.run(ex.EntryExperiment(fmu_dir=fmu_dir, fmus="native", comm_step=h,
                                        plant_fmu=casadi_plant, plant_mapping=mapping,
                                        plant_parameters=DISPERSED))
    s = run.summary
    ref = pr.closed_loop(pr.Vehicle(**DISPERSED), h=h)
    assert s["status"] == "ok" and s["termination"] == "velocity-trigger"
    assert s["end_located_by"] == "state-event"
    assert s["stop"] == ("plant.stop" if stop == "flag" else "plant.velocity <= trigger_velocity")
    assert s["communication_steps"] == ref.samples
    tol = {0.1: 1e-6, 1.0: 5e-4}[h]
    assert abs(s["final_downrange_km"] * 1e3 - ref.downrange) < tol
    assert abs(s["final_altitude_km"] * 1e3 - ref.altitude) < tol
    assert s["final_time_s"] == pytest.approx(ref.time, abs=1e-7)
    assert s["final_velocity_mps"] == pytest.approx(503.0, abs=1e-6)
    # what run says besides: the export's validation problems (test_fmu_validity.py)
    assert [w for w in run.warnings if "fmpy's validation" not in w] == []


def test_both_a_stop_flag_and_stop_when_whichever_holds_first(casadi_plant, casadi_draft,
                                                              fmu_dir, tmp_path):
    """The documented rule: both stop the flight, the first to hold ends it; check and run
    say so in one line. stop_when at 600 m/s comes before the flag's 503 m/s."""
    mapping = _with_stop_when(casadi_draft, tmp_path, keep_flag=True,
                              condition="velocity <= 600")
    found = check_fmu(casadi_plant, "plant", _mapping(mapping))
    both = [f for f in found if "whichever holds first" in f.message]
    assert len(both) == 1 and both[0].severity == "warning"
    run = flight.run(ex.EntryExperiment(fmu_dir=fmu_dir, fmus="native", comm_step=1.0,
                                        plant_fmu=casadi_plant, plant_mapping=mapping,
                                        plant_parameters=DISPERSED))
    assert run.result.ended_by == "stop-condition"
    assert run.summary["end_located_by"] == "state-event"
    assert run.summary["final_velocity_mps"] == pytest.approx(600.0, abs=1e-6)
    assert sum("whichever holds first" in w for w in run.warnings) == 1


def test_the_compiled_and_the_python_loop_end_it_alike(casadi_plant, casadi_draft, fmu_dir,
                                                       monkeypatch):
    """The stop flag's event located by the compiled loop's integrator (master/
    me_integrator.c) as by the Python path's (components/model_exchange.py): the same end,
    h = 1 s (measured: equal to the last bit here)."""
    ends = []
    exp = ex.EntryExperiment(fmu_dir=fmu_dir, fmus="native", comm_step=1.0,
                             plant_fmu=casadi_plant, plant_mapping=casadi_draft,
                             plant_parameters=DISPERSED)
    for loop in ("auto", "python"):
        monkeypatch.setenv("ENTRY_COSIM_LOOP", loop)
        master = flight.open_master(exp)
        try:
            s = flight.run(exp, master).summary
            assert bool(compiled.prepared(master)) == (loop == "auto")  # which loop flew it
        finally:
            flight.close_master(master)
        assert s["end_located_by"] == "state-event"
        ends.append((s["final_time_s"], s["final_downrange_km"], s["final_altitude_km"]))
    assert ends[0] == pytest.approx(ends[1], rel=1e-12, abs=1e-12)


def test_check_fly_on_the_draft_and_on_longitude_and_latitude_swapped(casadi_plant,
                                                                      casadi_draft, fmu_dir,
                                                                      tmp_path, capsys):
    """check --fly: the draft as it comes, plausible (no plausibility warning; a Model
    Exchange plant has no interface or step to compare); phi and theta exchanged in it, one
    warning naming both and the swap."""
    swapped = tmp_path / "swapped.toml"
    text = casadi_draft.read_text()
    swapped.write_text(text.replace('longitude = "phi"', 'longitude = "@@"')
                       .replace('latitude = "theta"', 'latitude = "phi"')
                       .replace('longitude = "@@"', 'longitude = "theta"'))
    said = {}
    for label, mapping in (("draft", casadi_draft), ("swapped", swapped)):
        assert run_cli(["check", str(casadi_plant), "--role", "plant", "--mapping",
                        str(mapping), "--fly", "--fmus", "native", "--fmu-dir",
                        str(fmu_dir)]) == EXIT_OK
        said[label] = [line for line in capsys.readouterr().out.splitlines()
                       if "(plausibility)" in line or "--fly" in line]
    assert not [line for line in said["draft"] if "warning" in line]
    assert any("Model Exchange only" in line for line in said["draft"])
    warned = [line for line in said["swapped"] if line.startswith("  warning")]
    assert len(warned) == 1 and "look swapped" in warned[0] and "'theta'" in warned[0]
