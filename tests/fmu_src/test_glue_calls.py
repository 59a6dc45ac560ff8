"""The C glue's calls that the masters never make in the other tests, made through fmpy on
the C plant (FMI 2.0 and 3.0): fmi2GetRealStatus(fmi2LastSuccessfulTime) and the FMI 3.0
`time` variable after steps from a start time other than 0; a parameter set in
initialization mode; reset() back to every start value; an FMU state restored after
further steps, read without another step."""

from __future__ import annotations

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2LastSuccessfulTime
from fmpy.fmi3 import FMU3Slave

pytestmark = pytest.mark.fmu


class _Plant:
    """One instance of a C plant FMU through fmpy, with value references by name."""

    def __init__(self, fmu, tmp):
        self.md = md = read_model_description(str(fmu))
        self.version = md.fmiVersion
        kw = dict(guid=md.guid, unzipDirectory=extract(str(fmu), str(tmp)),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="gap")
        self.s = FMU2Slave(**kw) if self.version == "2.0" else FMU3Slave(**kw)
        self.s.instantiate()
        self.vr = {v.name: v.valueReference for v in md.modelVariables}

    def start(self, t0, params=None, in_init=None):
        s = self.s
        if self.version == "2.0":
            s.setupExperiment(startTime=t0)
        self.set(params or {})
        if self.version == "2.0":
            s.enterInitializationMode()
        else:
            s.enterInitializationMode(startTime=t0)
        self.set(in_init or {})
        s.exitInitializationMode()

    def set(self, values):
        if values:
            vrs, xs = [self.vr[k] for k in values], list(values.values())
            (self.s.setReal if self.version == "2.0" else self.s.setFloat64)(vrs, xs)

    def get(self, *names):
        vrs = [self.vr[n] for n in names]
        return (self.s.getReal if self.version == "2.0" else self.s.getFloat64)(vrs)

    def step(self, t, h):
        self.s.doStep(t, h)

    def close(self):
        self.s.terminate()
        self.s.freeInstance()


@pytest.fixture(params=["2.0", "3.0"])
def plant(request, native_plant_fmu, native_fmi3, tmp_path):
    fmu = native_plant_fmu if request.param == "2.0" else native_fmi3["plant"]
    p = _Plant(fmu, tmp_path)
    yield p
    p.close()


def test_the_time_the_glue_reports_after_steps_from_t0(plant):
    """From t0 = 5 s, steps of 0.5 and 0.25 s: FMI 2.0's last successful time and FMI 3.0's
    `time` variable are 5.5 s then 5.75 s, as is the plant's own state time."""
    plant.start(5.0)
    for t, h in ((5.0, 0.5), (5.5, 0.25)):
        plant.step(t, h)
        if plant.version == "2.0":
            assert plant.s.getRealStatus(fmi2LastSuccessfulTime) == t + h
        else:
            assert plant.get("time") == [t + h]
        assert plant.get("t_state") == [t + h]


def test_a_parameter_set_in_initialization_mode_is_taken(plant):
    """FMI allows parameters to be set in initialization mode too: initial_altitude 120 km
    set there flies the flight of 120 km set before it (same state after 5 s, to the bit),
    not the nominal 126.1 km one."""
    def flight(**kw):
        plant.s.reset()
        plant.start(0.0, **kw)
        for k in range(5):
            plant.step(float(k), 1.0)
        return plant.get("altitude", "t_state")

    in_init = flight(in_init={"initial_altitude": 120e3, "bank_cmd_deg": 60.0})
    assert flight(params={"initial_altitude": 120e3, "bank_cmd_deg": 60.0}) == in_init
    assert abs(flight(params={"bank_cmd_deg": 60.0})[0] - in_init[0]) > 5e3


def test_reset_returns_every_variable_to_its_start_value(plant):
    """After a flight with parameters set, reset(): the next run without setting them is the
    nominal one (each parameter at the start value its modelDescription declares)."""
    names = ("mass_factor", "density_factor", "initial_altitude")
    starts = {v.name: float(v.start) for v in plant.md.modelVariables if v.name in names}
    plant.start(0.0, params={"mass_factor": 1.3, "density_factor": 0.8,
                             "initial_altitude": 120e3})
    plant.step(0.0, 1.0)
    plant.s.reset()
    plant.start(0.0)
    assert dict(zip(names, plant.get(*names))) == {n: starts[n] for n in names}
    plant.step(0.0, 1.0)
    assert plant.get("altitude")[0] > 122e3  # from the nominal 126.1 km, not 120 km


def test_a_restored_state_reads_its_own_outputs(plant):
    """FMU state taken right after a step (outputs not read yet), two more steps, state
    restored: the outputs read then are those at the state's time, not the last ones read
    before the restore nor those of t0."""
    get_state, set_state = plant.s.getFMUState, plant.s.setFMUState
    plant.start(0.0, params={"bank_cmd_deg": 45.0})
    plant.step(0.0, 1.0)
    at_1 = plant.get("altitude", "t_state")
    plant.s.reset()
    plant.start(0.0, params={"bank_cmd_deg": 45.0})
    at_0 = plant.get("altitude", "t_state")
    plant.step(0.0, 1.0)
    state = get_state()
    plant.step(1.0, 1.0)
    plant.step(2.0, 1.0)
    assert plant.get("t_state") == [3.0]
    set_state(state)
    assert plant.get("altitude", "t_state") == at_1
    assert at_1 != at_0
    plant.s.freeFMUState(state)


def test_a_state_restored_before_its_outputs_were_read_recomputes_them(native_guidance_fmu,
                                                                       tmp_path):
    """The C guidance (outputs are functions of the inputs): inputs set, state taken before
    the outputs are read, other inputs set and read, state restored: the outputs read then
    are those of the first inputs (computed here by a second instance given them alone)."""
    md = read_model_description(str(native_guidance_fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    unzip = extract(str(native_guidance_fmu), str(tmp_path))

    def instance():
        s = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="g")
        s.instantiate()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        return s

    ins = [vr["drag_accel"], vr["lift_accel"]]
    outs = [vr["bank_cos_unsaturated"], vr["drag_error"]]
    first, second = [3.0, 0.54], [9.0, 1.62]
    a, b = instance(), instance()
    try:
        b.setReal(ins, first)
        want = b.getReal(outs)
        a.setReal(ins, first)
        state = a.getFMUState()
        a.setReal(ins, second)
        other = a.getReal(outs)
        assert other != want
        a.setFMUState(state)
        assert a.getReal(outs) == want
        a.freeFMUState(state)
    finally:
        for s in (a, b):
            s.terminate()
            s.freeInstance()
