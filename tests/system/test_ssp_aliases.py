"""SSP and system-description branches the other tests do not enter: an alias with both a
factor and an offset (and one with an offset only) turning contract values into the FMU's,
aliases written and read back, and an ec:Alias written by hand without an offset."""

from __future__ import annotations

import math

import pytest
from entry_cosim.system.description import (Alias, StopCondition, SystemDescription, run_system,
                                     translate_parameters)
from entry_cosim.system.ssp import EC

from tests.system.test_offsets_and_start_times import _export

pytestmark = pytest.mark.fmu


def test_contract_values_go_through_factor_and_offset_to_the_fmu():
    """contract = factor * fmu + offset, so fmu = (contract - offset) / factor: 11 with
    factor 2, offset 3 is 4; 10 with an offset of -5 alone is 15; 7 with neither stays 7."""
    system = SystemDescription(name="s", components=[], connections=[], aliases=[
        Alias("plant", "a", "a_fmu", 2.0, 3.0), Alias("plant", "b", "b_fmu", 1.0, -5.0),
        Alias("plant", "c", "c_fmu")])
    got = translate_parameters(system, {"plant": {"a": 11.0, "b": 10.0, "c": 7.0, "d": 1.5}})
    assert got == {"plant": {"a_fmu": 4.0, "b_fmu": 15.0, "c_fmu": 7.0, "d": 1.5}}
    assert Alias("p", "x", "y", 1000.0, 2.0).to_fmu(3002.0) == 3.0


def _altitude_km_system(plant_fmu, alias):
    return SystemDescription(name="km", components=[("plant", plant_fmu)], connections=[],
                             parameters={"plant": {"bank_angle": math.radians(60.0)}},
                             aliases=[alias], stop_signal=("plant", "termination"),
                             stop_time=400.0)


def test_aliases_are_written_and_read_back_and_give_their_columns(tmp_path, plant_fmu):
    """altitude_km = 1e-3 altitude - 10 (km above a 10 km datum), through an SSP: the alias
    read back is the one written, and its column is 1e-3 altitude - 10 row by row."""
    alias = Alias("plant", "altitude_km", "altitude", 1e-3, -10.0)
    system = _export(_altitude_km_system(plant_fmu, alias), tmp_path)
    assert system.aliases == [alias]
    r = run_system(system, comm_step=1.0)
    assert (r["plant.altitude_km"] == 1e-3 * r["plant.altitude"] - 10.0).all()


def test_an_alias_written_without_an_offset_has_offset_0(tmp_path, plant_fmu):
    """An ec:Alias edited by hand to factor="0.001" and no offset attribute: offset 0."""
    def edit(root):
        el = next(root.iter(f"{{{EC}}}Alias"))
        del el.attrib["offset"]
        el.set("factor", "0.001")

    alias = Alias("plant", "altitude_km", "altitude", 2.0, 5.0)
    system = _export(_altitude_km_system(plant_fmu, alias), tmp_path, edit)
    assert system.aliases == [Alias("plant", "altitude_km", "altitude", 0.001, 0.0)]


def test_a_stop_condition_end_is_interpolated_to_the_crossing(plant_fmu):
    """velocity <= 3000 m/s (bank held at 60 deg, the plant alone, h = 1 s): the last row is
    moved back to the crossing inside the last step, so the velocity there is 3000 m/s and
    the state time between the last two communication points; the crossing time agrees with
    a run at h = 0.05 s (measured: 4e-5 s, the linear interpolation's error over 1 s)."""
    def ended(h):
        system = SystemDescription(
            name="sc", components=[("plant", plant_fmu)], connections=[],
            parameters={"plant": {"bank_angle": math.radians(60.0)}},
            stop_condition=StopCondition("plant", "velocity", "<=", 3000.0), stop_time=600.0)
        return run_system(system, comm_step=h)

    r, fine = ended(1.0), ended(0.05)
    assert r.ended_by == fine.ended_by == "stop-condition"
    f = r.metadata["end_fraction"]
    assert 0.0 < f < 1.0
    assert r["plant.velocity"][-1] == pytest.approx(3000.0, abs=1e-9)
    t = r["plant.state_time"]
    assert r.time[-2] < t[-1] < r.time[-1]
    assert t[-1] == pytest.approx(fine["plant.state_time"][-1], abs=1e-3)
