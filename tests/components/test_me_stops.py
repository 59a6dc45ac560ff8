"""The master's stops on a Model Exchange plant, located by its integrator (cosim/components/
model_exchange.py, watch()): a stop condition where the FMU has no event of its own, located
as a state event to the event tolerance, not interpolated; the end's state the event's.

Reference: the paper's equations written again (tests/oracles/paper_reference.py), with their own
event at the same velocity."""

from __future__ import annotations

import numpy as np
import pytest

from entry_cosim.components.factory import open_component
from entry_cosim.components.constant import ConstantSource
from entry_cosim.master.algorithm import Connection, Master, Settings

from tests.oracles import paper_reference as pr
from tests.fixtures.odd_fmus import _suppliers

pytestmark = pytest.mark.fmu

NAMES = ("posRadius", "posLongitude", "posLatitude", "speed", "gammaFPA", "headingAngle")


@pytest.fixture(scope="module")
def me_plant(tmp_path_factory):
    return _suppliers().build_me_plant(tmp_path_factory.mktemp("me_stops"))


@pytest.mark.parametrize("h", [0.5, 1.0])
def test_a_stop_condition_is_located_as_a_state_event(me_plant, h):
    """stop_when speed <= 600 (the FMU's own trigger is at 503): the end at the reference's
    600 m/s event (measured 3e-9 s, 10 um), the speed there within 1e-6 m/s of 600, the end
    recorded at the next communication point with the event's state."""
    comp = open_component("plant", me_plant)
    master = Master([ConstantSource("command", {"bank_angle": 0.9}), comp],
                    [Connection("command", "bank_angle", "plant", "bankCmd")])
    with master:
        r = master.run(Settings(comm_step=h, stop_when=("plant", "speed", "<=", 600.0)))
    ref = pr.open_loop(pr.Vehicle(trigger_velocity=600.0), 0.9, h=h)
    assert r.ended_by == "stop-condition"
    event = r.metadata["end_event"]
    assert event["component"] == "plant"
    assert event["time"] == pytest.approx(ref.time, abs=1e-8)
    assert r.time[-1] == pytest.approx(np.ceil(ref.time / h) * h, abs=1e-9)
    assert r.final("plant.speed") == pytest.approx(600.0, abs=1e-6)
    assert np.allclose([r.final(f"plant.{n}") for n in NAMES], ref.state, rtol=1e-9, atol=1e-9)
    assert r.final("plant.phase") == 0.0  # the FMU's own trigger never came


def test_a_co_simulation_plant_keeps_the_communication_point_end(fmu_dir):
    """The same condition on a co-simulation plant (SupplierPlant): no end_event, the end at
    the first communication point where it holds (interpolated later by the system)."""
    plant, _ = _suppliers().build_foreign(fmu_dir / "cs_stops")
    comp = open_component("plant", plant)
    master = Master([ConstantSource("command", {"bank_angle": 51.57}), comp],
                    [Connection("command", "bank_angle", "plant", "sigma_deg")])
    with master:
        r = master.run(Settings(comm_step=1.0, stop_when=("plant", "V", "<=", 600.0)))
    assert r.ended_by == "stop-condition" and "end_event" not in r.metadata
    assert r.final("plant.V") < 600.0 - 1.0
