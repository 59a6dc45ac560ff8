"""Branches no other test enters, each against a hand computation: a mapping entry with an
offset and no gain (gain 1: explicit, it overrides the units), read from its dict form and
flown; an SSP whose DefaultExperiment starts at t0 != 0 and whose LinearTransformation gives
a factor and no offset (the standard's default 0)."""

from __future__ import annotations

import math
import zipfile
from xml.etree import ElementTree as ET

import numpy as np
import pytest
from entry_cosim.system.description import SystemDescription, run_system
from entry_cosim.entry.experiment import EntryExperiment
from entry_cosim.entry.fly import run
from entry_cosim.fmu_src.native.models import CPLANT_RENAMED, DEG_PER_RAD
from entry_cosim.system.mapping import parse_mapping
from entry_cosim.system.ssp import SSC, SSD, SSD_NAME, read_ssp, write_ssp
from entry_cosim.entry.system import entry_loop_system

pytestmark = pytest.mark.fmu


def _c_plant_mapping(**extra):
    variables = {k: ({"name": v, "gain": DEG_PER_RAD} if k == "bank_angle" else v)
                 for k, v in CPLANT_RENAMED.items()}
    return {"role": "plant", "variables": {**variables, **extra}}


def test_an_offset_without_a_gain_is_explicit():
    m = parse_mapping(_c_plant_mapping(altitude={"name": "altitude", "offset": -1000.0}))
    a = m.get("altitude")
    assert (a.gain, a.offset, a.is_explicit) == (1.0, -1000.0, True)
    assert not parse_mapping(_c_plant_mapping()).get("velocity").is_explicit


def test_a_plant_altitude_above_a_datum_through_an_offset_only_mapping(fmu_dir,
                                                                       native_plant_fmu):
    """EntryPlantC's altitude declared as 1 km below the contract's (FMU = contract - 1000 m,
    gain 1): read back through the mapping the contract's altitude is the FMU's + 1000 m, so
    the altitude error is 1 km more and nothing else changes (the guidance does not read the
    altitude; measured: the downrange equal to the bit, the altitude error 1 km more within
    1e-12 km)."""
    kw = {"fmu_dir": fmu_dir, "plant_fmu": native_plant_fmu, "comm_step": 0.2}
    a = run(EntryExperiment(plant_mapping=_c_plant_mapping(), **kw))
    b = run(EntryExperiment(plant_mapping=_c_plant_mapping(
        altitude={"name": "altitude", "offset": -1000.0}), **kw))
    assert b.summary["termination"] == "velocity-trigger"
    assert b.summary["downrange_error_km"] == a.summary["downrange_error_km"]
    assert abs(b.summary["altitude_error_km"] - (a.summary["altitude_error_km"] + 1.0)) < 1e-12
    assert np.allclose(b.result["plant.altitude"], a.result["plant.altitude"] + 1000.0,
                       rtol=0, atol=1e-9)


def _export(system, tmp_path, edit=None):
    path = tmp_path / f"{system.name}.ssp"
    write_ssp(system, path)
    folder = tmp_path / system.name
    with zipfile.ZipFile(path) as z:
        z.extractall(folder)
    if edit is not None:
        tree = ET.parse(folder / SSD_NAME)
        edit(tree.getroot())
        tree.write(folder / SSD_NAME)
    return read_ssp(folder)


def test_an_ssp_that_starts_at_100_s_flies_the_same_flight_later(tmp_path, plant_fmu):
    """The plant alone, bank held at 60 deg: the SSP's startTime = 100 s is read and flown
    from; the flight is the one from 0 with the times 100 s later (measured: equal to the
    bit but for the time)."""
    params = {"plant": {"bank_angle": math.radians(60.0), "max_step": 1.0}}
    systems = [SystemDescription(name=f"alone{int(t0)}", components=[("plant", plant_fmu)],
                                 connections=[], parameters=params,
                                 stop_signal=("plant", "termination"), start_time=t0,
                                 stop_time=t0 + 1000.0) for t0 in (0.0, 100.0)]
    a, b = (_export(s, tmp_path) for s in systems)
    assert (a.start_time, b.start_time) == (0.0, 100.0)
    ra, rb = run_system(a, comm_step=2.5), run_system(b, comm_step=2.5)
    assert ra.ended_by == rb.ended_by == "stop-signal"
    assert np.array_equal(rb.time, ra.time + 100.0)
    assert np.allclose(rb["plant.state_time"], ra["plant.state_time"] + 100.0, rtol=0,
                       atol=1e-9)
    assert rb.final("plant.downrange") == ra.final("plant.downrange")


def test_a_linear_transformation_without_an_offset_has_offset_0(tmp_path, plant_fmu,
                                                                controller_fmu):
    """Our exported loop (identity connections) with a LinearTransformation written by hand
    into its first connection, factor="2" and no offset attribute: read as gain 2, offset 0."""
    def edit(root):
        conn = next(root.iter(f"{{{SSD}}}Connection"))
        ET.SubElement(conn, f"{{{SSC}}}LinearTransformation", factor="2")
    system = _export(entry_loop_system(plant_fmu, controller_fmu), tmp_path, edit)
    transformed = [c for c in system.connections if not c.is_identity]
    assert len(transformed) == 1
    assert (transformed[0].gain, transformed[0].offset) == (2.0, 0.0)
