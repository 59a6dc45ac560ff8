"""Our guidance FMUs answer any master's initialization (pythonfmu DragGuidance, C
DragGuidanceC, FMI 2.0 and 3.0): their inputs start at the entry interface of Table 1, their
outputs in Initialization Mode are computed from those start values, a sequential
initialization works in both orders, and fmpy's own SSP runner flies an exported SSP."""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest
from fmpy import extract
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

from entry_cosim.components import model_description
from entry_cosim.controller import computer
from entry_cosim.entry import fly as flight
from entry_cosim.entry.experiment import EntryExperiment
from entry_cosim.entry.system import describe
from entry_cosim.fmu_src.contract import interface

pytestmark = pytest.mark.fmu


class Slave:
    """One FMU through fmpy's FMI 2.0 or 3.0 co-simulation class, Real values by name."""

    def __init__(self, name, path):
        self.md = model_description.read(path)
        self.dir = extract(str(path))
        self.v3 = self.md.fmiVersion.startswith("3")
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        cls = FMU3Slave if self.v3 else FMU2Slave
        self.fmu = cls(guid=self.md.guid, unzipDirectory=self.dir, instanceName=name,
                       modelIdentifier=self.md.coSimulation.modelIdentifier)
        self.fmu.instantiate()
        if not self.v3:
            self.fmu.setupExperiment(startTime=0.0)

    def enter(self):
        self.fmu.enterInitializationMode()

    def get(self, name):
        vr = [self.vr[name]]
        return (self.fmu.getFloat64(vr) if self.v3 else self.fmu.getReal(vr))[0]

    def set(self, name, value):
        vr = [self.vr[name]]
        (self.fmu.setFloat64 if self.v3 else self.fmu.setReal)(vr, [float(value)])

    def step(self, t, h):
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def _pairs(fmu_dir, native_fmi3):
    from entry_cosim.system.native_pair import plant_mapping_for

    return {"python": EntryExperiment(fmu_dir=fmu_dir),
            "C 2.0": EntryExperiment(fmu_dir=fmu_dir, fmus="native"),
            "C 3.0": EntryExperiment(fmu_dir=fmu_dir, plant_fmu=native_fmi3["plant"],
                                     controller_fmu=native_fmi3["controller"],
                                     plant_mapping=plant_mapping_for(native_fmi3["plant"]))}


def _sequential(system, order, steps=30, h=0.1):
    """A container tool's initialization: each component in `order` enters Initialization
    Mode, gets the inputs the ones before it can feed, and has its outputs read; then every
    input is set once more in that order, all exit, and Jacobi steps follow. Returns the
    guidance's outputs read in Initialization Mode and the plant's downrange row by row."""
    comps = {name: Slave(name, path) for name, path in system.components}
    try:
        first = {}
        done = []
        for name in order:
            comps[name].enter()
            for c in system.connections:
                if c.destination == name and c.source in done:
                    comps[name].set(c.input, c.gain * comps[c.source].get(c.output) + c.offset)
            if name == "controller":
                first = {n: comps[name].get(n) for n in ("bank_angle", "bank_cos_unsaturated",
                                                         "drag_ref")}
            done.append(name)
        for name in order:
            for c in system.connections:
                if c.destination == name:
                    comps[name].set(c.input, c.gain * comps[c.source].get(c.output) + c.offset)
        for name in order:
            comps[name].fmu.exitInitializationMode()
        rows = []
        for k in range(steps):
            values = [(c, comps[c.source].get(c.output)) for c in system.connections]
            for c, y in values:
                comps[c.destination].set(c.input, c.gain * y + c.offset)
            for comp in comps.values():
                comp.step(k * h, h)
            rows.append(comps["plant"].get(_plant_name(system, "downrange")))
        return first, np.array(rows)
    finally:
        for comp in comps.values():
            comp.close()


def _plant_name(system, contract):
    a = system.alias("plant", contract)
    return a.variable if a is not None else contract


@pytest.mark.parametrize("pair", ["python", "C 2.0", "C 3.0"])
def test_sequential_initialization_works_in_both_orders(pair, fmu_dir, native_fmi3):
    """Guidance first (what a container tool did, and failed on), plant first: the guidance's
    outputs in Initialization Mode are finite, its command is the specification's from the
    start values, and the flight that follows is the same in both orders."""
    exp = _pairs(fmu_dir, native_fmi3)[pair]
    system = describe(exp)
    try:
        g_first, rows_g = _sequential(system, ("controller", "plant"))
        p_first, rows_p = _sequential(system, ("plant", "controller"))
    finally:
        system.cleanup()
    assert all(math.isfinite(x) for x in g_first.values()), g_first
    assert all(math.isfinite(x) for x in p_first.values())
    # guidance first: read before any input was set, so the specification's sample at t0
    # from the start values (controller/computer.py, the Python numerics)
    spec = _specification_sample()
    for name, value in g_first.items():
        assert value == pytest.approx(getattr(spec, name), rel=1e-12, abs=1e-15), name
    np.testing.assert_array_equal(rows_g, rows_p)


def _specification_sample():
    from entry_cosim.controller import DATA_FILE, GuidanceComputer, GuidanceSettings
    from entry_cosim.controller import ReferenceProfile
    from entry_cosim.controller.modes import EnergyReference

    table = {v.name: v.start for v in interface.GUIDANCE_VARIABLES}
    params = {v.name: v.start for v in interface.GUIDANCE_VARIABLES if v.causality == "parameter"}
    profile = ReferenceProfile.load(DATA_FILE)
    comp = GuidanceComputer(GuidanceSettings.from_parameters(params), profile,
                            EnergyReference(profile))
    return comp.sample(0.0, computer.GuidanceInputs._make(
        table[n] for n in computer.GuidanceInputs._fields))


def test_start_values_are_the_entry_interface():
    """Eqs. 1 at Table 1's entry state, by hand: D = rho V^2 / (2 beta), L = (L/D) D,
    dD/dt = D (-V sin(gamma) / h_s + 2 V' / V), V' = -D - g sin(gamma)."""
    s = {v.name: v.start for v in interface.GUIDANCE_VARIABLES if v.causality == "input"}
    rho = 0.0158 * math.exp(-126.1e3 / 9354.5)
    d = rho * 6750.0 ** 2 / (2 * 115.0)
    g = 4.2828e13 / 3523.1e3 ** 2
    gam = math.radians(-14.4)
    vdot = -d - g * math.sin(gam)
    assert s["drag_accel"] == pytest.approx(d, rel=1e-14)
    assert s["lift_accel"] == pytest.approx(0.18 * d, rel=1e-14)
    assert s["drag_rate"] == pytest.approx(d * (-6750.0 * math.sin(gam) / 9354.5
                                                + 2 * vdot / 6750.0), rel=1e-12)
    assert (s["velocity"], s["radius"], s["heading"]) == (6750.0, 3523.1e3, math.pi / 2)


@pytest.mark.parametrize("pair", ["python", "C 2.0", "C 3.0"])
def test_invalid_inputs_after_initialization_are_refused_as_before(pair, fmu_dir, native_fmi3):
    """velocity 0 at the first step is refused (only every input 0.0 at once, a master that
    set none, takes the start values); every input 0.0 at a later step is refused too."""
    from fmpy.fmi1 import FMICallException

    exp = _pairs(fmu_dir, native_fmi3)[pair]
    path = dict(describe(exp).components)["controller"]
    for later in (False, True):
        g = Slave("controller", path)
        try:
            g.enter()
            g.fmu.exitInitializationMode()
            if later:
                g.step(0.0, 0.1)
            names = computer.GuidanceInputs._fields
            for n in names:
                g.set(n, 0.0)
            if not later:
                g.set("radius", 3523.1e3)  # all but velocity set: not a master that set none
            with pytest.raises(FMICallException):
                g.step(0.1 if later else 0.0, 0.1)
        finally:
            g.close()


def test_fmpy_simulate_ssp_flies_our_native_ssp(fmu_dir, tmp_path):
    """fmpy's own SSP runner starts every connector at 0.0: the guidance's first step takes
    its start values (a warning in the log) and the flight goes on without an error. fmpy
    ignores the SSP's LinearTransformation (rad -> deg into EntryPlantC's bank_cmd_deg), so
    its flight is not ours (docs/interop.md gives both)."""
    from fmpy.ssp.simulation import simulate_ssp

    from entry_cosim.cli.main import EXIT_OK, run_cli

    ssp = tmp_path / "native.ssp"
    assert run_cli(["export-ssp", str(ssp), "--fmus", "native", "--fmu-dir",
                    str(fmu_dir)]) == EXIT_OK
    r = simulate_ssp(str(ssp), stop_time=30.0, step_size=0.1)
    assert len(r) == 300 and np.isfinite(r["plant.downrange"]).all()
    assert (r["controller.bank_angle"][1:] > 0).all()


def test_fmpy_simulate_ssp_matches_our_jacobi_run_on_the_python_pair(fmu_dir, tmp_path):
    """Without transformations to ignore (the pythonfmu pair), fmpy's runner flies our Jacobi
    flight: the plant holds its end state after the trigger, 4.5 mm from ours in downrange
    (measured; its first step has the bank at 0.0, ours the command at t0)."""
    from fmpy.ssp.simulation import simulate_ssp

    from entry_cosim.cli.main import EXIT_OK, run_cli

    ssp = tmp_path / "python.ssp"
    assert run_cli(["export-ssp", str(ssp), "--fmu-dir", str(fmu_dir)]) == EXIT_OK
    ours = flight.run(EntryExperiment(ssp=ssp, scheme="jacobi")).summary
    r = simulate_ssp(str(ssp), stop_time=240.0, step_size=0.1)
    assert r["plant.termination"][-1] == 1
    assert abs(r["plant.downrange"][-1] - ours["final_downrange_km"] * 1e3) < 0.02
    assert abs(r["plant.altitude"][-1] - ours["final_altitude_km"] * 1e3) < 1e-3
