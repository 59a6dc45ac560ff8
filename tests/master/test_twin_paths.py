"""Features tested on one path, checked again on their twin path and on the branches no
other test enters: a connection's gain and offset in the timed exchange (multi-rate,
latency, jitter) as in the plain one, under both schemes, negative gains and a gain of 1
with an offset; a run started at t0 != 0 (mock components and each plant FMU); the C and
Python plants at a communication step that is not a whole number of internal steps; the
FMI 3.0 pair under Jacobi and the timed exchange; a plant mapping with negative gains.
Each against a hand computation or an independent flight."""

from __future__ import annotations

import math

import numpy as np
import pytest
from entry_cosim.components.factory import open_component
from entry_cosim.entry.experiment import EntryExperiment
from entry_cosim.entry.fly import run
from entry_cosim.fmu_src.native.models import CPLANT_RENAMED, DEG_PER_RAD
from entry_cosim.system.mapping import Mapped, Mapping
from entry_cosim.master.algorithm import Connection, Master, Settings
from entry_cosim.system.native_pair import native_mapping

from tests.master.test_master import FunctionComponent, clock

SCHEMES = ("gauss-seidel", "jacobi")
# (gain, offset): negative gain, gain 1 with an offset (the identity test must not skip
# it), both at once
TRANSFORMS = ((-2.5, 0.0), (1.0, 0.75), (-0.5, 4.0))
# which component samples how: the plain exchange, then each path of the timed one
TIMINGS = {
    "plain": {},
    "dst-rate": {"rates": {"dst": 3}},
    "src-rate": {"rates": {"src": 2}},
    "latency": {"rates": {"src": 3}, "latency": {"src": 2}},
    "jitter": {"rates": {"dst": 4}, "jitter": {"dst": 0.1}, "jitter_seed": 7},
}


def _source(c):
    """Output y = c for ever: whatever the timing, a consumer sees exactly c."""
    return FunctionComponent("src", ["y"], ["back"], init=lambda t0, p: None,
                             outputs=lambda t, s, i: [c], step=lambda t, h, s, i: s)


def _echo():
    """Feedthrough: outputs its inputs as they are set (what the master sent)."""
    return FunctionComponent("dst", ["u", "w"], ["u", "w"], init=lambda t0, p: None,
                             outputs=lambda t, s, i: [i["u"], i["w"]],
                             step=lambda t, h, s, i: s)


@pytest.mark.parametrize("timing", TIMINGS)
@pytest.mark.parametrize("scheme", SCHEMES)
@pytest.mark.parametrize("gain,offset", TRANSFORMS)
@pytest.mark.parametrize("src_first", [True, False])
def test_every_exchange_path_applies_gain_and_offset(timing, scheme, gain, offset, src_first):
    """dst.u = gain * y + offset (y = 3) on every path: forward and backward connections
    (source before or after the destination), plain or timed exchange, either scheme.
    dst.w is fed by an identity connection of the same destination: it must stay y.
    Once the first samples are through (the second half of the rows), exact."""
    src, dst = _source(3.0), _echo()
    comps = [src, dst] if src_first else [dst, src]
    conns = [Connection("src", "y", "dst", "u", gain, offset),
             Connection("src", "y", "dst", "w"),
             Connection("dst", "u", "src", "back", gain, offset)]
    r = Master(comps, conns).run(Settings(comm_step=0.1, stop_time=3.0, scheme=scheme,
                                          **TIMINGS[timing]))
    half = len(r.time) // 2
    assert len(r.time) == 31
    assert np.all(r["dst.u"][half:] == gain * 3.0 + offset)
    assert np.all(r["dst.w"][half:] == 3.0)
    sent = [e[2]["back"] for e in src.log if e[0] == "set" and "back" in e[2]]
    # what src was sent back: gain * (its own echo) + offset, once the echo holds
    assert sent[-1] == gain * (gain * 3.0 + offset) + offset


@pytest.mark.parametrize("scheme", SCHEMES)
def test_negative_gain_and_offset_follow_a_changing_output_at_the_right_row(scheme):
    """y = t (a clock): Gauss-Seidel with the source first gives u_k = g t_k + o at row k,
    Jacobi gives g t_(k-1) + o (one exchange late), row 0 from the Gauss-Seidel start."""
    g, o = -1.5, 2.0
    dst = _echo()
    r = Master([clock("src"), dst], [Connection("src", "n", "dst", "u", g, o)]).run(
        Settings(comm_step=0.5, stop_time=5.0, scheme=scheme))
    n = np.arange(len(r.time), dtype=float)  # the clock's step count at row k
    want = g * (n if scheme == "gauss-seidel" else np.maximum(n - 1, 0.0)) + o
    assert np.array_equal(r["dst.u"], want)


@pytest.mark.parametrize("timing", ["plain", "dst-rate", "jitter"])
def test_a_run_from_a_non_zero_start_time(timing):
    """t0 = 5 s, h = 0.25 s, stop 7.5 s: rows at t0 + k h (k = 0..10, computed here), every
    component initialized at t0, each step's time t0 + k h at its sample instants, the clock's
    last step given the time of the last sample before the stop."""
    t0, h = 5.0, 0.25
    ck = clock("ck")
    dst = _echo()
    r = Master([ck, dst], [Connection("ck", "t", "dst", "u")]).run(
        Settings(comm_step=h, start_time=t0, stop_time=7.5, **TIMINGS[timing]))
    want = np.array([t0 + k * h for k in range(11)])
    assert np.array_equal(r.time, want)
    assert r.steps == 10 and r.ended_by == "stop-time"
    assert ck.log[0] == ("init", t0, {}) and dst.log[0] == ("init", t0, {})
    steps = [e[1] for e in ck.log if e[0] == "step"]
    assert steps[0] == t0
    assert set(steps) <= set(want[:-1])
    if timing == "plain":
        assert steps == list(want[:-1])
    # the clock's output t is the time given to its last step: never before t0
    assert np.all(r["ck.t"] >= t0) and r["ck.t"][-1] == steps[-1]


# -- the plant FMUs: start time and substeps -----------------------------------------------

def _open_loop(fmu, bank_input, bank, stop, h, t0=0.0, **params):
    comp = open_component("plant", fmu)
    try:
        return Master([comp], [], {"plant": {bank_input: bank, **params}}).run(
            Settings(comm_step=h, start_time=t0, stop_time=t0 + 1000.0,
                     stop_signal=("plant", stop)))
    finally:
        comp.close()


@pytest.fixture(params=["python", "c-fmi2", "c-fmi3"])
def plant_case(request, plant_fmu, native_plant_fmu, native_fmi3):
    if request.param == "python":
        return plant_fmu, "bank_angle", math.radians(60.0), "termination", "state_time"
    fmu = native_plant_fmu if request.param == "c-fmi2" else native_fmi3["plant"]
    return fmu, "bank_cmd_deg", 60.0, "flight_end", "t_state"


def test_plant_substeps_are_rounded_up_and_a_start_time_only_shifts_time(plant_case):
    """max_step = 1 s, h = 2.5 s: ceil(2.5 / 1) = 3 substeps of 0.8333 s, the same RK4 steps
    as h = 2.5/3 with one substep each, so the end states agree (measured: downrange 5.2e-9 m,
    time 3.4e-12 s); two substeps of 1.25 s (a count truncated, substeps beyond max_step)
    move the downrange by 1.0e-3 m. From t0 = 100 s the flight is the same (the dynamics do
    not depend on time; measured: equal to the bit) with its state time 100 s later."""
    fmu, bank_input, bank, stop, tname = plant_case
    a = _open_loop(fmu, bank_input, bank, stop, 2.5, max_step=1.0)
    b = _open_loop(fmu, bank_input, bank, stop, 2.5 / 3, max_step=1.0)
    s = _open_loop(fmu, bank_input, bank, stop, 2.5, t0=100.0, max_step=1.0)
    assert a.final(f"plant.{stop}") == 1  # the velocity trigger
    assert abs(a.final("plant.downrange") - b.final("plant.downrange")) < 1e-7
    assert abs(a.final("plant.crossrange") - b.final("plant.crossrange")) < 1e-7
    assert abs(a.final("plant.altitude") - b.final("plant.altitude")) < 1e-7
    assert abs(a.final(f"plant.{tname}") - b.final(f"plant.{tname}")) < 1e-9
    assert np.array_equal(s.time, a.time + 100.0)
    assert np.allclose(s[f"plant.{tname}"], a[f"plant.{tname}"] + 100.0, rtol=0, atol=1e-9)
    for name, x in a.columns.items():
        if name != f"plant.{tname}":
            assert np.array_equal(x, s[name]), name


def test_c_and_python_plants_agree_off_the_internal_step_grid(plant_fmu, native_plant_fmu):
    """h = 0.25 s with max_step = 0.1 s (3 substeps of 0.0833 s), bank held at 60 deg: the
    same end state (measured: equal to the bit; tolerances as in test_c_plant)."""
    py = _open_loop(plant_fmu, "bank_angle", math.radians(60.0), "termination", 0.25,
                    max_step=0.1)
    c = _open_loop(native_plant_fmu, "bank_cmd_deg", 60.0, "flight_end", 0.25, max_step=0.1)
    for p, q, tol in (("downrange", "downrange", 1e-6), ("crossrange", "crossrange", 1e-6),
                      ("altitude", "altitude", 1e-6), ("state_time", "t_state", 1e-9)):
        assert abs(py.final("plant." + p) - c.final("plant." + q)) <= tol, p


# -- the FMI 3.0 pair on the other scheme and the timed exchange ---------------------------

FMI3_CASES = {
    "jacobi": {"scheme": "jacobi"},
    "multi-rate + latency": {"controller_period": 0.3, "latency": 0.1},
    "jacobi + jitter": {"scheme": "jacobi", "controller_period": 0.5, "jitter": 0.1,
                            "jitter_seed": 3},
}


@pytest.mark.parametrize("case", FMI3_CASES)
def test_fmi3_pair_equals_the_fmi2_pair_off_gauss_seidel(case, fmu_dir, native_plant_fmu,
                                                         native_guidance_fmu, native_fmi3):
    """Same C code behind either FMI version: bit-identical trajectories (measured) on
    Jacobi and on the timed exchange, not only on the plain Gauss-Seidel loop."""
    kw = dict(fmus="native", fmu_dir=fmu_dir, plant_parameters={"density_factor": 1.1},
              **FMI3_CASES[case])
    ref = run(EntryExperiment(plant_fmu=native_plant_fmu, controller_fmu=native_guidance_fmu,
                              **kw))
    got = run(EntryExperiment(plant_fmu=native_fmi3["plant"],
                              controller_fmu=native_fmi3["controller"], **kw))
    assert got.summary["termination"] == "velocity-trigger"
    assert got.summary["scheme"] == FMI3_CASES[case].get("scheme", "gauss-seidel")
    assert set(ref.result.columns) == set(got.result.columns)
    for name, x in ref.result.columns.items():
        assert np.array_equal(x, got.result.columns[name]), name


def test_fmi3_pair_under_jacobi_equals_the_python_pair(fmu_dir, native_fmi3):
    """Against the Python pair (another implementation) under Jacobi: every shared column
    within 1e-9 of its peak (measured: at most 1.3e-10, the bank command late in the flight;
    the downrange error within 1.2e-13 km)."""
    kw = {"fmu_dir": fmu_dir, "scheme": "jacobi", "comm_step": 0.2}
    py = run(EntryExperiment(**kw))
    c = run(EntryExperiment(plant_fmu=native_fmi3["plant"],
                            controller_fmu=native_fmi3["controller"], fmus="native", **kw))
    assert len(py.result.time) == len(c.result.time)
    shared = set(py.result.columns) & set(c.result.columns)
    assert len(shared) > 15
    for name in shared:
        x, y = py.result.columns[name], c.result.columns[name]
        assert np.nanmax(np.abs(x - y)) <= 1e-9 * max(1e-300, np.nanmax(np.abs(x))), name
    assert abs(py.summary["downrange_error_km"] - c.summary["downrange_error_km"]) < 1e-9


# -- a plant mapping with negative gains ---------------------------------------------------

def test_a_mirrored_plant_through_negative_gains_flies_the_same_flight(fmu_dir,
                                                                       native_plant_fmu):
    """EntryPlantC told through its mapping that its bank angle and its crossrange count
    the other way (gains -180/pi and -1): the FMU flies the mirror image (cos(-s) = cos s,
    sin(-s) = -sin s exactly), so its own crossrange is the negative of the unmirrored
    flight's, and read back through the gain -1 the contract's crossrange, the downrange
    and the errors are the same (measured: within 2.3e-13 km; the degrees' gain rounds
    differently with its sign)."""
    base = native_mapping()
    mirrored = Mapping("plant", {**base.variables,
                                 "bank_angle": Mapped(CPLANT_RENAMED["bank_angle"],
                                                      -DEG_PER_RAD),
                                 "crossrange": Mapped("crossrange", -1.0)}, "mirrored")
    kw = {"fmu_dir": fmu_dir, "plant_fmu": native_plant_fmu, "comm_step": 0.2}
    a = run(EntryExperiment(plant_mapping=base, **kw))
    b = run(EntryExperiment(plant_mapping=mirrored, **kw))
    assert b.summary["termination"] == "velocity-trigger"
    assert abs(a.summary["crossrange_km"]) > 40.0  # the law turns to one side
    for key in ("crossrange_km", "downrange_error_km", "altitude_error_km", "final_time_s"):
        assert abs(b.summary[key] - a.summary[key]) < 1e-9, key
    assert np.allclose(b.result["plant.latitude"], -a.result["plant.latitude"], rtol=0,
                       atol=1e-14)
    assert abs(a.result.final("plant.latitude")) > 1e-3
