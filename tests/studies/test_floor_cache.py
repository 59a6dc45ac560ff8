"""The floor flights a process keeps open between runs give each draw the floor of that
draw: the same columns as with nothing cached, whatever the process flew before (another
draw of the campaign, or another campaign with other mappings, parameters or stop time).

Flown as a worker flies them (campaign.fly, in this process), with the C plants and the C
guidance: a run takes milliseconds."""

from __future__ import annotations

from pathlib import Path

import pytest

from entry_cosim.studies.campaign import runner as mc
from entry_cosim.studies.campaign.config import CampaignConfig
from entry_cosim.studies.campaign.dispersions import Dispersion, TABLE_2
from entry_cosim.entry import experiment as ex
from entry_cosim.studies.floor import FLOOR_COLUMNS
from entry_cosim.system.mapping import load_mapping, parse_mapping
from entry_cosim.studies.worker_cache import close_all

pytestmark = pytest.mark.fmu

ROOT = Path(__file__).resolve().parents[2]
PLANT_MAP = ROOT / "examples" / "SupplierPlant.mapping.toml"
TRIGGER = Dispersion("plant.trigger_velocity", "uniform", 470.0, 540.0)


def fresh() -> None:
    """Close and forget everything this process holds open for campaign runs."""
    close_all()


def floor_of(row: dict) -> dict:
    return {k: row[k] for k in FLOOR_COLUMNS}


def stop_when_mapping():
    """The supplier plant ended by the master at 503 m/s instead of by its own `done`."""
    m = load_mapping(PLANT_MAP)
    return parse_mapping({"role": "plant", "stop_when": "velocity <= 503",
                          "variables": {k: v.name for k, v in m.variables.items()
                                        if k != "termination"}}, "cond")


def test_each_draw_gets_its_own_floor_through_a_boolean_stop(supplier, fmu_dir):
    """The supplier plant ends with a Boolean `done`: the floor flights tell a trigger end
    from the draw's own trigger velocity (here dispersed). Each draw's floor agrees with our
    plant's floor of the same draw (an Integer termination code, nothing read from the
    experiment: measured 1e-9 km), flown after the other draws or alone."""
    base = dict(fmu_dir=fmu_dir, fmus="native", comm_step=1.0)
    disp = TABLE_2 + (TRIGGER,)
    theirs = CampaignConfig(runs=4, seed=2, dispersions=disp, base=ex.EntryExperiment(
        **base, plant_fmu=supplier[0], plant_mapping=PLANT_MAP))
    ours = CampaignConfig(runs=4, seed=2, dispersions=disp, base=ex.EntryExperiment(**base))
    triggers = [theirs.draw(i)["plant.trigger_velocity"] for i in range(4)]
    assert max(triggers[1:]) > triggers[0]  # a later draw ends at a higher velocity
    fresh()
    in_turn = [mc.fly(theirs, i) for i in range(4)]
    alone = []
    for i in range(4):
        fresh()
        alone.append(mc.fly(theirs, i))
    reference = [mc.fly(ours, i) for i in range(4)]
    for i, (a, b, r) in enumerate(zip(in_turn, alone, reference)):
        assert floor_of(a) == floor_of(b), i
        assert r["floor_km"] != "" and a["floor_km"] != "", i
        for key in ("floor_km", "full_up_error_km", "full_down_error_km", "altitude_floor_km"):
            if r[key] in ("", "ground", "skip-out", "stop-time"):
                assert a[key] == r[key], (i, key)
            else:
                assert abs(float(a[key]) - float(r[key])) < 1e-6, (i, key)
    fresh()


@pytest.mark.parametrize("differs", ["plant mapping", "plant parameter", "stop time"])
def test_a_campaign_after_another_gets_its_own_floor(supplier, fmu_dir, differs):
    """Campaign B flown in a process that flew campaign A first (the same FMUs) has the
    floor columns of B flown alone; A's differ from them, so the case tells."""
    base = dict(fmu_dir=fmu_dir, fmus="native", comm_step=1.0)
    if differs == "plant mapping":  # the same plant FMU, ended by its `done` or at 503 m/s
        a = dict(plant_fmu=supplier[0], plant_mapping=PLANT_MAP,
                 plant_parameters={"trigger_velocity": 300.0})
        b = dict(a, plant_mapping=stop_when_mapping())
    elif differs == "plant parameter":  # set in A, the plant's own start value in B
        a = dict(plant_parameters={"trigger_velocity": 450.0})
        b = {}
    else:  # B stops before full lift up reaches the trigger
        a = {}
        b = dict(stop_time=300.0)
    config_a, config_b = (CampaignConfig(runs=2, seed=7, base=ex.EntryExperiment(**base, **x))
                          for x in (a, b))
    fresh()
    alone = [floor_of(mc.fly(config_b, i)) for i in range(2)]
    fresh()
    first = [floor_of(mc.fly(config_a, i)) for i in range(2)]
    after = [floor_of(mc.fly(config_b, i)) for i in range(2)]
    fresh()
    assert first != alone
    assert after == alone
