"""The standard's own stop: an FMU that asks to end the simulation ends the flight at that
communication point, in each of its three channels (FMI 3.0 fmi3DoStep's
terminateSimulation; FMI 2.0 fmi2Discard with fmi2Terminated; Model Exchange
fmi2NewDiscreteStates), with no stop signal and no stop_when; a stop_when still wins where it
holds. Real FMUs: Stopper3 (tests/fixtures/stopper3.c), SupplierPlant compiled to stop the
FMI 2.0 way, SupplierMEPlant."""

from __future__ import annotations

import math
import subprocess
import zipfile
from pathlib import Path

import pytest

from entry_cosim.entry import experiment as ex
from entry_cosim.entry import fly as flight
from entry_cosim.components.factory import open_component
from entry_cosim.errors import ComponentError
from entry_cosim.system.mapping import load_mapping, parse_mapping
from entry_cosim.master.algorithm import Master, Settings

from ..oracles import paper_reference as pr

pytestmark = pytest.mark.fmu

ROOT = Path(__file__).resolve().parents[2]
PLANT_MAP = ROOT / "examples" / "SupplierPlant.mapping.toml"
ME_MAP = ROOT / "examples" / "SupplierMEPlant.mapping.toml"
DISPERSED = {"density_factor": 1.1, "cd_factor": 0.9}

STOPPER_MD = """<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="Stopper3"
    instantiationToken="{7c1d9e52-stopper3}">
  <CoSimulation modelIdentifier="Stopper3" canHandleVariableCommunicationStepSize="true"/>
  <ModelVariables>
    <Float64 name="t_stop" valueReference="1" causality="parameter" variability="fixed"
        start="1.0"/>
    <Float64 name="y" valueReference="2" causality="output" initial="exact" start="0.0"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2"/>
  </ModelStructure>
</fmiModelDescription>
"""


@pytest.fixture(scope="module")
def stopper3(tmp_path_factory):
    from entry_cosim.fmu_src.native.binaries import compiler, fmi_headers

    out = tmp_path_factory.mktemp("stopper3")
    lib = out / "Stopper3.so"
    subprocess.run([compiler(), "-O2", "-shared", "-fPIC", f"-I{fmi_headers()}",
                    str(Path(__file__).resolve().parents[1] / "fixtures" / "stopper3.c"), "-o", str(lib)],
                   check=True)
    fmu = out / "Stopper3.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.writestr("modelDescription.xml", STOPPER_MD)
        z.write(lib, "binaries/x86_64-linux/Stopper3.so")
    return fmu


@pytest.fixture(scope="module")
def terminating_plant(fmu_dir):
    from build_suppliers import build_terminating_plant

    return build_terminating_plant(fmu_dir / "terminating")


@pytest.fixture(scope="module")
def me_plant(fmu_dir):
    from build_suppliers import build_me_plant

    return build_me_plant(fmu_dir / "me")


def _without_stop(path, role="plant"):
    """The shipped mapping less its stop signal: the FMU's own request is all that is left."""
    m = load_mapping(path)
    return parse_mapping({"role": role, "variables": {k: v.name for k, v in m.variables.items()
                                                      if k != "termination"}}, "no-stop")


def test_fmi3_terminate_simulation_ends_the_run_at_that_point(stopper3):
    """t_stop = 1.6 s, h = 0.25 s: the step from 1.5 s asks to stop; the master records the
    point t = 1.75 s (y frozen at 1.6 s, where the FMU says it got) and ends. Reused after
    reset, with another t_stop: the same."""
    comp = open_component("s", stopper3)
    with Master([comp], []) as m:
        for t_stop, last in ((1.6, 1.75), (0.3, 0.5)):
            r = m.run(Settings(comm_step=0.25, stop_time=10.0), {"s": {"t_stop": t_stop}})
            assert r.ended_by == "terminate-simulation"
            assert r.time[-1] == pytest.approx(last, abs=1e-12)
            assert r.final("s.y") == pytest.approx(t_stop, abs=1e-12)
            assert r.metadata["terminated"] == {"s": pytest.approx(t_stop, abs=1e-12)}
        # a stop_when is still located first where it holds before the FMU's own stop
        r = m.run(Settings(comm_step=0.25, stop_time=10.0, stop_when=("s", "y", ">=", 1.0)),
                  {"s": {"t_stop": 1.6}})
        assert r.ended_by == "stop-condition" and r.time[-1] == pytest.approx(1.0)
        assert "terminated" not in r.metadata
        # ... and at the point where the FMU stops too, the condition is what is said
        r = m.run(Settings(comm_step=0.25, stop_time=10.0, stop_when=("s", "y", ">=", 1.6)),
                  {"s": {"t_stop": 1.6}})
        assert r.ended_by == "stop-condition" and r.time[-1] == pytest.approx(1.75)
        # without the request, the stop time
        r = m.run(Settings(comm_step=0.25, stop_time=2.0), {"s": {"t_stop": 5.0}})
        assert r.ended_by == "stop-time" and r.time[-1] == pytest.approx(2.0)


def test_fmi2_discard_with_terminated_is_a_stop_and_without_it_an_error(supplier,
                                                                      terminating_plant,
                                                                      fmu_dir):
    """SupplierPlant built to stop the FMI 2.0 way, its `done` signal unmapped: the flight
    ends at the communication point after its crossing, the state frozen at V_stop and the
    end time its fmi2LastSuccessfulTime. The same flight as SupplierPlant's own stop signal
    (same numerics); its crossing time against the paper's equations (tests/oracles/paper_reference.py;
    measured 2.2e-9 s at h = 1 s: the flight ends at the point t = 230 s, the state and end
    time those of the crossing at 229.272 s)."""
    base = dict(fmu_dir=fmu_dir, plant_parameters=DISPERSED, comm_step=1.0)
    theirs = flight.run(ex.EntryExperiment(plant_fmu=supplier[0], plant_mapping=PLANT_MAP,
                                       **base)).summary
    r = flight.run(ex.EntryExperiment(plant_fmu=terminating_plant,
                                  plant_mapping=_without_stop(PLANT_MAP), **base))
    s = r.summary
    assert r.result.ended_by == "terminate-simulation"
    assert s["status"] == "ok" and s["end_located_by"] == "terminate-simulation"
    assert s["stop"] == "plant.terminateSimulation" and s["termination"] == "velocity-trigger"
    assert s["final_velocity_mps"] == pytest.approx(503.0, abs=1e-6)
    assert s["downrange_error_km"] == pytest.approx(theirs["downrange_error_km"], abs=1e-12)
    assert s["communication_steps"] == theirs["communication_steps"]
    ref = pr.closed_loop(pr.Vehicle(**DISPERSED), h=1.0)
    assert s["final_time_s"] == pytest.approx(ref.time, abs=1e-8)
    assert r.result.time[-1] > s["final_time_s"] > r.result.time[-2]
    # a discard the FMU does not call a termination is still a failure (NaN input)
    comp = open_component("plant", terminating_plant)
    try:
        comp.initialize(0.0, {})
        comp.set_inputs(comp.input_handles(["sigma_deg"]), [math.nan])
        with pytest.raises(ComponentError) as info:
            comp.do_step(0.0, 0.1)
        assert info.value.status == 2 and "sigma_deg = nan" in str(info.value)
    finally:
        comp.close()


def test_model_exchange_terminate_simulation_ends_the_flight(me_plant, fmu_dir):
    """SupplierMEPlant without its `phase` stop signal: fmi2NewDiscreteStates' terminate at
    the trigger event ends the flight at the next communication point; the end time is the
    event's (measured 4.8e-8 s from the paper's equations' crossing at h = 1 s: the RK45
    loop at rtol 1e-8, 0.06 mm of downrange)."""
    r = flight.run(ex.EntryExperiment(fmu_dir=fmu_dir, comm_step=1.0, plant_fmu=me_plant,
                                  plant_mapping=_without_stop(ME_MAP),
                                  plant_parameters=DISPERSED))
    s = r.summary
    assert r.result.ended_by == "terminate-simulation"
    assert s["end_located_by"] == "terminate-simulation"
    assert s["termination"] == "velocity-trigger"
    ref = pr.closed_loop(pr.Vehicle(**DISPERSED), h=1.0)
    assert s["final_time_s"] == pytest.approx(ref.time, abs=3e-7)
    assert s["final_velocity_mps"] == pytest.approx(503.0, abs=1e-6)
    assert r.result.time[-1] == pytest.approx(math.ceil(ref.time), abs=1e-9)


def test_compiled_loop_ends_as_the_python_loop_on_the_fmus_own_stop(stopper3,
                                                                  terminating_plant,
                                                                  supplier, fmu_dir):
    """The master's compiled loop (native FMUs) honours both co-simulation channels of the
    standard's stop exactly as the Python loop: the same rows to the bit, the same end
    (the communication point after the request) and the same time reached. FMI 3.0: Stopper3;
    FMI 2.0 (discard + fmi2Terminated): SupplierPlant built to stop so, with the supplier's C
    guidance, under both schemes, and a stop_when on a parameter that holds first."""
    from ..master.test_compiled_loop import assert_same, both_loops

    with Master([open_component("s", stopper3)], []) as m:
        for t_stop in (1.6, 0.3):
            slow, fast = both_loops(m, Settings(comm_step=0.25, stop_time=10.0),
                                    {"s": {"t_stop": t_stop}})
            assert_same(slow, fast)
            assert fast.ended_by == "terminate-simulation"
            assert fast.metadata["terminated"] == slow.metadata["terminated"] == {"s": t_stop}
    guidance = dict(controller_fmu=supplier[1],
                    controller_mapping=ROOT / "examples" / "SupplierGuidance.mapping.toml")
    for scheme in ("gauss-seidel", "jacobi"):
        exp = ex.EntryExperiment(fmu_dir=fmu_dir, plant_fmu=terminating_plant, scheme=scheme,
                                 plant_mapping=_without_stop(PLANT_MAP),
                                 plant_parameters=DISPERSED, comm_step=0.5, **guidance)
        master = flight.open_master(exp)
        try:
            slow, fast = both_loops(master, flight.run_settings(exp, master.system),
                                    flight.run_parameters(exp, master))
            assert_same(slow, fast)
            assert fast.ended_by == "terminate-simulation"
            assert fast.metadata["terminated"] == slow.metadata["terminated"]
            assert 229.0 < fast.metadata["terminated"]["plant"] < fast.time[-1]
        finally:
            master.close()
