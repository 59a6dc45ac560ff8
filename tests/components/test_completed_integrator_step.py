"""fmi2CompletedIntegratorStep after every accepted step of the master's integrator (a Model
Exchange FMU, cosim/components/model_exchange.py), on a supplier-style FMU whose `when` sees
its relation only as that call last updated it (tests/fixtures/relations_me_plant.c).

References: fmpy's own ME driver (simulate_fmu, which calls it after every step) and the
paper's equations written again (tests/oracles/paper_reference.py)."""

from __future__ import annotations

from pathlib import Path

import fmpy
import numpy as np
import pytest

from entry_cosim.entry import experiment as ex
from entry_cosim.entry import fly as flight
from entry_cosim.components.factory import open_component
from entry_cosim.components.constant import ConstantSource
from entry_cosim.master.algorithm import Connection, Master, Settings

from tests.oracles import paper_reference as pr
from tests.fixtures.odd_fmus import _suppliers, build_relations_plant

pytestmark = pytest.mark.fmu

ROOT = Path(__file__).resolve().parents[2]
ME_MAP = ROOT / "examples" / "SupplierMEPlant.mapping.toml"


@pytest.fixture(scope="module")
def relations_plant(tmp_path_factory):
    return build_relations_plant(tmp_path_factory.mktemp("relations"))


def _open_loop(fmu):
    comp = open_component("plant", fmu)
    return Master([ConstantSource("command", {"bank_angle": 0.9}), comp],
                  [Connection("command", "bank_angle", "plant", "bankCmd")]), comp


def test_fmpys_own_driver_sees_the_stop(relations_plant):
    """The FMU is what it says: fmpy's ME driver (CVODE, CompletedIntegratorStep after every
    step) ends the open loop at the trigger (bank 0.9 rad), where the reference does."""
    inp = np.array([(0.0, 0.9), (1000.0, 0.9)], dtype=[("time", float), ("bankCmd", float)])
    r = fmpy.simulate_fmu(str(relations_plant), stop_time=400.0, input=inp, solver="CVode",
                          output_interval=1.0, relative_tolerance=1e-8, output=["speed"])
    ref = pr.open_loop(pr.Vehicle(), 0.9, h=1.0)
    assert r["time"][-1] == pytest.approx(ref.time, abs=0.01)
    assert r["speed"][-1] == pytest.approx(503.0, abs=0.01)


def test_called_after_every_accepted_step_and_the_when_fires(relations_plant):
    """Our master calls it after each of its integrator's accepted steps (the count equals
    the steps), the `when` fires at the trigger's state event, the FMU asks to terminate
    there: the end at the reference's trigger (measured 3e-9 s), with or without `phase` as
    the stop signal; the end located where the integrator found it."""
    master, comp = _open_loop(relations_plant)
    ref = pr.open_loop(pr.Vehicle(), 0.9, h=1.0)
    with master:
        for stop_signal in (None, ("plant", "phase")):
            r = master.run(Settings(comm_step=1.0, stop_time=400.0, stop_signal=stop_signal))
            stats = comp.interface.statistics
            assert stats["completed_steps"] == stats["steps"] > 100
            assert r.ended_by == ("terminate-simulation" if stop_signal is None
                                  else "stop-signal")
            assert r.metadata["terminated"]["plant"] == pytest.approx(ref.time, abs=1e-8)
            assert r.final("plant.phase") == 1.0
            assert r.final("plant.speed") == pytest.approx(503.0, abs=1e-6)
            names = ("posRadius", "posLongitude", "posLatitude", "speed", "gammaFPA",
                     "headingAngle")
            assert np.allclose([r.final(f"plant.{n}") for n in names], ref.state, rtol=1e-9,
                               atol=1e-9)


def test_not_called_when_the_fmu_says_it_is_not_needed(fmu_dir):
    """SupplierMEPlant declares completedIntegratorStepNotNeeded: never called."""
    fmu = _suppliers().build_me_plant(fmu_dir / "me_cis")
    master, comp = _open_loop(fmu)
    with master:
        master.run(Settings(comm_step=1.0, stop_time=20.0))
        assert comp.interface.statistics["completed_steps"] == 0 and comp.interface.statistics["steps"] > 5


def test_dispersed_closed_loop_ends_at_the_trigger(relations_plant, fmu_dir):
    """Through SupplierMEPlant's mapping (the same variables; `phase` its stop signal), our
    guidance, density x1.1, C_D x0.9, h = 1 s: the paper's equations' end (measured 6e-5 m)."""
    run = flight.run(ex.EntryExperiment(fmu_dir=fmu_dir, fmus="native", comm_step=1.0,
                                        plant_fmu=relations_plant, plant_mapping=ME_MAP,
                                        plant_parameters={"density_factor": 1.1,
                                                          "cd_factor": 0.9}))
    ref = pr.closed_loop(pr.Vehicle(density_factor=1.1, cd_factor=0.9), h=1.0)
    s = run.summary
    assert s["termination"] == "velocity-trigger" and s["end_located_by"] == "state-event"
    assert abs(s["final_downrange_km"] * 1e3 - ref.downrange) < 5e-4
    assert s["final_time_s"] == pytest.approx(ref.time, abs=1e-7)
