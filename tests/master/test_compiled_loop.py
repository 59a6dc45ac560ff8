"""The compiled exchange loop (cosim/master/compiled.py, cosim/master/compiled_loop.c) against the
Python loop of Master.run on the same master: every recorded row, the end, the steps and
the sample indices equal bit for bit (the same arithmetic in the same order), across
schemes and timing features, FMI 2.0 and 3.0, mapped FMUs with gains and offsets, the
stop signal and the stop condition, the floor flights and a failing FMU. pythonfmu FMUs
keep the Python loop."""

from __future__ import annotations

import logging
import weakref
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from entry_cosim.entry import experiment as ex
from entry_cosim.entry import fly as flight
from entry_cosim.entry.summary import TARGET_ALTITUDE, TARGET_DOWNRANGE, reference
from entry_cosim.master import compiled as fl
from entry_cosim.components.factory import open_component
from entry_cosim.errors import CosimulationError
from entry_cosim.components.constant import ConstantSource
from entry_cosim.studies.floor import SystemFloorFlyer, floor_row
from entry_cosim.master.algorithm import Connection, Master, Settings

pytestmark = pytest.mark.fmu

ROOT = Path(__file__).resolve().parents[2]
TIMINGS = {
    "gauss-seidel": {},
    "jacobi": {"scheme": "jacobi"},
    "multi-rate": {"rates": {"controller": 5}},
    "rate+latency+jitter": {"rates": {"controller": 5}, "latency": {"controller": 3},
                            "jitter": {"controller": 0.2}, "jitter_seed": 7},
    "jacobi+rate+latency+jitter": {"scheme": "jacobi", "rates": {"controller": 4},
                                   "latency": {"controller": 4},
                                   "jitter": {"controller": 0.1}},
}


def both_loops(master, settings, params):
    """(Python loop's result, compiled loop's result) of one run on the same master."""
    master.loop = "python"
    try:
        slow = master.run(settings, params)
    finally:
        master.loop = "auto"
    fast = master.run(settings, params)
    assert isinstance(fl.prepared(master), fl._Prepared)  # the compiled loop ran it
    return slow, fast


def assert_same(a, b):
    assert (a.ended_by, a.steps) == (b.ended_by, b.steps)
    assert a.time.tobytes() == b.time.tobytes()
    assert list(a.columns) == list(b.columns)
    for k in a.columns:
        assert a.columns[k].tobytes() == b.columns[k].tobytes(), k
    assert {k: v.tolist() for k, v in a.samples.items()} == \
        {k: v.tolist() for k, v in b.samples.items()}


@pytest.fixture(scope="module")
def native_masters(fmu_dir, native_plant_fmu, native_guidance_fmu, native_fmi3):
    out = {}
    for version, fmus in (("2.0", {"plant": native_plant_fmu, "controller": native_guidance_fmu}),
                          ("3.0", native_fmi3)):
        exp = ex.EntryExperiment(plant_fmu=fmus["plant"], controller_fmu=fmus["controller"],
                                 fmus="native", plant_parameters={"density_factor": 1.1,
                                                                  "cd_factor": 0.9})
        master = flight.open_master(exp)
        out[version] = (exp, master)
    yield out
    for _exp, master in out.values():
        master.close()


@pytest.mark.parametrize("timing", list(TIMINGS))
@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_native_pair_same_bits_as_the_python_loop(native_masters, version, timing):
    """The native pair through EntryPlantC's mapping (bank in degrees: gain 180/pi)."""
    exp, master = native_masters[version]
    assert {c.model_description.fmiVersion for c in master.components} == {version}
    settings = replace(flight.run_settings(exp, master.system), **TIMINGS[timing])
    slow, fast = both_loops(master, settings, flight.run_parameters(exp, master))
    assert_same(slow, fast)
    assert fast.ended_by == "stop-signal" and fast.steps > 2000
    if "rates" in TIMINGS[timing]:
        assert len(fast.samples["controller"]) < fast.steps / 3


def test_native_pair_summary_through_the_experiment(native_masters, monkeypatch):
    """flight.run (aliases, derived columns, summary) equal whichever loop flew it."""
    exp, master = native_masters["2.0"]
    fast = flight.run(exp, master=master).summary
    monkeypatch.setenv("ENTRY_COSIM_LOOP", "python")
    slow = flight.run(exp, master=master).summary
    assert slow == fast


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_supplier_pair_gains_offsets_and_stop_condition(supplier, fmu_dir, scheme):
    """Both supplier FMUs through their mappings (km/s, km, degrees: gains on every
    connection), first with their Boolean stop signal, then with a stop condition the master
    evaluates and an end the experiment interpolates to the crossing."""
    from entry_cosim.system.mapping import load_mapping, parse_mapping

    plant_map = ROOT / "examples" / "SupplierPlant.mapping.toml"
    m = load_mapping(plant_map)
    cond = parse_mapping({"role": "plant", "stop_when": "velocity <= 503",
                          "variables": {k: v.name for k, v in m.variables.items()
                                        if k != "termination"}}, "cond")
    for mapping, params in ((plant_map, {}), (cond, {"trigger_velocity": 300.0})):
        exp = ex.EntryExperiment(fmu_dir=fmu_dir, plant_fmu=supplier[0], plant_mapping=mapping,
                                 controller_fmu=supplier[1], scheme=scheme,
                                 controller_mapping=ROOT / "examples"
                                 / "SupplierGuidance.mapping.toml", plant_parameters=params)
        master = flight.open_master(exp)
        try:
            assert any(not c.is_identity for c in master.connections)
            settings = flight.run_settings(exp, master.system)
            slow, fast = both_loops(master, settings, flight.run_parameters(exp, master))
            assert_same(slow, fast)
            want = "stop-condition" if mapping is cond else "stop-signal"
            assert fast.ended_by == want
            summary = flight.run(exp, master=master).summary
            master.loop = "python"
            assert flight.run(exp, master=master).summary == summary
            if mapping is cond:
                assert summary["end_located_by"] == "communication-point"
                assert summary["final_velocity_mps"] == pytest.approx(503.0, abs=1e-9)
        finally:
            master.close()


def test_floor_flights_same_row(fmu_dir, native_plant_fmu):
    """The floor flights (a constant source and the plant, 1 s steps) on the compiled loop."""
    from entry_cosim.entry.system import describe

    exp = ex.EntryExperiment(fmu_dir=fmu_dir, fmus="native")
    system = describe(exp)
    flyer = SystemFloorFlyer(system, exp)
    try:
        draw = {"density_factor": 0.85, "cd_factor": 1.2, "mass_factor": 1.03}
        args = (draw, TARGET_DOWNRANGE, TARGET_ALTITUDE, reference().final_drag,
                9354.5)
        fast = floor_row(flyer, *args)
        assert isinstance(fl.prepared(flyer.master), fl._Prepared)
        flyer.master.loop = "python"
        slow = floor_row(flyer, *args)
        assert fast == slow and isinstance(fast["floor_km"], float)
    finally:
        flyer.close()
        system.cleanup()


def test_failing_fmu_same_error_and_partial_result(native_plant_fmu):
    """A bank command that the gain makes infinite: the plant's doStep fails; both loops
    raise the same error (the FMU's message) with the same partial record."""
    plant = open_component("plant", native_plant_fmu)
    master = Master([ConstantSource("command", {"bank": 1e308}), plant],
                    [Connection("command", "bank", "plant", "bank_cmd_deg", gain=10.0)])
    try:
        errs = []
        for loop in ("python", "auto"):
            master.loop = loop
            with pytest.raises(CosimulationError) as info:
                master.run(Settings(comm_step=0.5, stop_time=100.0))
            errs.append(info.value)
        assert isinstance(fl.prepared(master), fl._Prepared)
        slow, fast = errs
        assert str(slow) == str(fast) and "non-finite input" in str(fast)
        assert_same(slow.partial, fast.partial)
        assert fast.partial.ended_by == "error" and len(fast.partial.time) == 1
    finally:
        master.close()


def test_pythonfmu_pair_keeps_the_python_loop_and_says_so_once(loop, caplog, monkeypatch):
    monkeypatch.setattr(fl, "_SAID", set())
    fl.forget(loop)
    settings = Settings(comm_step=0.5, stop_time=2.0)
    with caplog.at_level(logging.INFO, logger="entry_cosim.master.compiled"):
        loop.run(settings)
        fl.forget(loop)
        loop.run(settings)
    said = [r.getMessage() for r in caplog.records if r.name == "entry_cosim.master.compiled"]
    assert len(said) == 1 and "pythonfmu" in said[0]
    assert fl.prepared(loop) is False


def test_without_a_compiler_the_python_loop_flies_and_says_so_once(native_masters, tmp_path,
                                                                   monkeypatch, caplog):
    """A machine with no C compiler: the native pair falls back to the Python loop (the same
    summary), and the log says once, in one line, what is missing."""
    from entry_cosim.fmu_src.native import binaries

    exp, master = native_masters["2.0"]
    fast = flight.run(exp, master=master).summary
    monkeypatch.setenv("ENTRY_COSIM_CACHE", str(tmp_path))  # no library built there yet
    monkeypatch.setattr(binaries, "compiler", lambda: str(tmp_path / "no-such-cc"))
    monkeypatch.setattr(fl, "_LIB", [])
    monkeypatch.setattr(fl, "_SAID", set())
    monkeypatch.setattr(fl, "_PREPARED", weakref.WeakKeyDictionary())
    with caplog.at_level(logging.INFO, logger="entry_cosim.master.compiled"):
        runs = [flight.run(exp, master=master).summary for _ in range(2)]
    assert runs == [fast, fast]
    said = [r.getMessage() for r in caplog.records if r.name == "entry_cosim.master.compiled"]
    assert len(said) == 1 and "\n" not in said[0], said
    assert "needs a C compiler" in said[0]
    assert fl.prepared(master) is None  # nothing prepared for the C loop
    assert not list(tmp_path.glob("*.so"))


def test_library_is_cached_by_its_source(tmp_path, monkeypatch):
    monkeypatch.setenv("ENTRY_COSIM_CACHE", str(tmp_path))
    path = fl.build_library()
    assert path.parent == tmp_path and path.stat().st_size > 0
    mtime = path.stat().st_mtime_ns
    assert fl.build_library() == path and path.stat().st_mtime_ns == mtime
    assert np.all([p.suffix == ".so" for p in tmp_path.iterdir()])


def _fake_fmu(version: int, terminated: bool):
    """An FMU of ctypes callbacks for the C loop alone (the master's logic in isolation):
    one Real output y = the time reached; its step to t >= 1 s asks to end the simulation
    (FMI 3.0: terminateSimulation; FMI 2.0: discard, then fmi2Terminated = `terminated`)."""
    import ctypes
    from types import SimpleNamespace

    c_int, c_double, p = ctypes.c_int, ctypes.c_double, ctypes.c_void_p
    state = {"t": 0.0}
    b = ctypes.POINTER(ctypes.c_bool)

    def get(inst, vrs, n, vals, *rest):
        ctypes.cast(vals, ctypes.POINTER(c_double))[0] = state["t"]
        return 0

    def step2(inst, t, h, flag):
        state["t"] = t + h
        return 2 if t + h >= 1.0 - 1e-9 else 0

    def step3(inst, t, h, flag, event, term, early, last):
        state["t"] = t + h
        term[0] = t + h >= 1.0 - 1e-9
        last[0] = t + h
        return 0

    getter = (ctypes.CFUNCTYPE(c_int, p, p, ctypes.c_size_t, p) if version == 2 else
              ctypes.CFUNCTYPE(c_int, p, p, ctypes.c_size_t, p, ctypes.c_size_t))(get)
    stepper = (ctypes.CFUNCTYPE(c_int, p, c_double, c_double, c_int)(step2) if version == 2
               else ctypes.CFUNCTYPE(c_int, p, c_double, c_double, ctypes.c_bool, b, b, b,
                                     ctypes.POINTER(c_double))(step3))
    array = (fl._Comp * 1)()
    vr = (ctypes.c_uint32 * 1)(0)
    s = array[0]
    s.kind, s.n_real, s.n_out, s.instance = version, 1, 1, 1
    s.vr_real = ctypes.addressof(vr)
    s.get_real = ctypes.cast(getter, p).value
    s.do_step = ctypes.cast(stepper, p).value
    # fmi2GetBooleanStatus(fmi2Terminated = 3) says `terminated`; no fmi2LastSuccessfulTime
    comp = SimpleNamespace(name="fake", output_names=("y",), messages=[], stopped=False,
                           failure=lambda f, st: RuntimeError(f"fake {f} {st}"),
                           fmi_status=lambda kind, which: (terminated and which == 3
                                                           if kind == "Boolean" else None))
    comp.mark_stopped = lambda: setattr(comp, "stopped", True)
    on_stop = fl._stop_callback([comp], [version])
    s.on_stop = ctypes.cast(on_stop, p).value
    prep = SimpleNamespace(array=array, offsets=[0, 1], n_cols=1, names=["fake.y"],
                           constants=[], keep=[vr, getter, stepper, on_stop])
    return SimpleNamespace(components=[comp]), prep


@pytest.mark.parametrize("version", [2, 3])
def test_an_fmu_asking_to_terminate_ends_the_run_after_that_step(version):
    master, prep = _fake_fmu(version, terminated=True)
    res = fl._run(master, prep, fl._library(), Settings(comm_step=0.1, stop_time=5.0),
                  None)
    assert res.ended_by == fl.TERMINATED == "terminate-simulation"
    assert res.metadata["terminated"] == {"fake": pytest.approx(1.0)}
    # the step from t_9 = 0.9 s asked: the run ends at the next communication point, t_10,
    # with its row (as Master.run's Python loop), and steps it no more
    assert res.steps == 10 and res.time.tolist() == [k * 0.1 for k in range(11)]
    assert res["fake.y"][-1] == pytest.approx(1.0)
    assert master.components[0].stopped  # left as its own do_step leaves it


def test_an_fmi2_discard_that_is_not_termination_stays_a_failure():
    master, prep = _fake_fmu(2, terminated=False)
    with pytest.raises(CosimulationError, match="fmi2DoStep") as info:
        fl._run(master, prep, fl._library(), Settings(comm_step=0.1, stop_time=5.0),
                None)
    assert len(info.value.partial.time) == 10 and info.value.time == pytest.approx(0.9)
    assert not master.components[0].stopped


# The largest jitter each rate takes (Settings.problems: 2 round(jitter / h) < N), as a
# multiple of h: below h / 2 at rates 1 and 2 (every draw rounds to 0 steps: the samples
# stay on the grid), 1.49 h at 3 and 4, 2.4 h at 5.
JITTER_AT_RATE = {1: 0.49, 2: 0.5, 3: 1.49, 4: 1.49, 5: 2.4}


@pytest.mark.parametrize("version", ["2.0", "3.0"])
@pytest.mark.parametrize("rate", sorted(JITTER_AT_RATE))
@pytest.mark.parametrize("who", ["controller", "both"])
def test_jitter_at_every_rate_same_bits_as_the_python_loop(native_masters, version, rate, who):
    """Jitter on the controller (and on the plant, at rate 1) at every rate, not only the
    multi-rate ones of TIMINGS: the compiled loop's sample clock (its own jitter_offset in
    C) and the Python loop's SampleClock give the same samples, rows and end."""
    exp, master = native_masters[version]
    h = exp.comm_step
    jitter = {"controller": JITTER_AT_RATE[rate] * h}
    if who == "both":
        jitter["plant"] = 0.49 * h
    settings = replace(flight.run_settings(exp, master.system), rates={"controller": rate},
                       jitter=jitter, jitter_seed=11)
    assert settings.problems() == []
    slow, fast = both_loops(master, settings, flight.run_parameters(exp, master))
    assert_same(slow, fast)
    assert fast.ended_by == "stop-signal" and fast.steps > 2000
    samples = fast.samples["controller"]
    on_grid = samples % rate == 0
    if rate <= 2:
        assert on_grid.all()  # the half-period bound leaves no whole step to move
    else:
        assert not on_grid.all()  # the jitter moved samples off the grid
    assert np.all(np.diff(samples) >= 1)  # never two samples at one step
    if who == "both":
        assert fast.samples["plant"].tolist() == list(range(len(fast.samples["plant"])))
