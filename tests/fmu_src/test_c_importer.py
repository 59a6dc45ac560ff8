"""No Python needed: a small C master (examples/c_importer/fly_loop.c) loads EntryPlantC and
DragGuidanceC with dlopen, flies the dispersed loop (Gauss-Seidel, h = 0.1 s, density x1.1,
C_D x0.9) with an empty environment, and ends where our master ends with the same pair; and
the same program, with both FMUs rebuilt from their sources, is clean under AddressSanitizer
(with LeakSanitizer) and UBSan."""

from __future__ import annotations

import subprocess
import zipfile
from pathlib import Path

import numpy as np
import pytest

from entry_cosim.entry.experiment import EntryExperiment
from entry_cosim.entry.fly import run
from entry_cosim.fmu_src.native.binaries import compile_sources, compiler, fmi_headers

pytestmark = pytest.mark.fmu

PROGRAM = Path(__file__).resolve().parents[2] / "examples" / "c_importer" / "fly_loop.c"
SANITIZE = ("-fsanitize=address,undefined", "-fno-sanitize-recover=undefined",
            "-fno-omit-frame-pointer", "-g")


def build_program(out: Path, extra=(), program: Path = PROGRAM) -> Path:
    cmd = [compiler(), "-O2", "-std=c99", "-D_POSIX_C_SOURCE=200809L", "-Wall", "-Werror",
           *extra, f"-I{fmi_headers()}", str(program), "-o", str(out), "-ldl", "-lm"]
    subprocess.run(cmd, check=True, capture_output=True, text=True)
    return out


def unpack(fmu: Path, folder: Path) -> Path:
    with zipfile.ZipFile(fmu) as z:
        z.extractall(folder)
    return folder


def end_state(stdout: str) -> dict[str, float]:
    return {k: float(v) for k, v in (line.split() for line in stdout.splitlines())}


@pytest.fixture(scope="module")
def master_end(native_plant_fmu, native_guidance_fmu):
    r = run(EntryExperiment(plant_fmu=native_plant_fmu, controller_fmu=native_guidance_fmu,
                            fmus="native", plant_parameters={"density_factor": 1.1,
                                                             "cd_factor": 0.9}))
    f = r.result.final
    return {"t_state": f("plant.state_time"), "downrange": f("plant.downrange"),
            "altitude": f("plant.altitude"), "speed": f("plant.velocity"),
            "gamma": f("plant.flight_path_angle"), "crossrange": f("plant.crossrange"),
            "flight_end": f("plant.termination"), "steps": r.result.steps}


def _compare(got, want):
    """Same FMUs, same call sequence: measured identical to the last printed digit
    (%.17g); allowed 1e-9 relative."""
    assert got.keys() >= want.keys()
    for k, v in want.items():
        assert got[k] == pytest.approx(v, rel=1e-9, abs=1e-9), k


def test_c_master_flies_the_native_pair_with_an_empty_environment(
        tmp_path, native_plant_fmu, native_guidance_fmu, master_end):
    exe = build_program(tmp_path / "fly_loop")
    plant = unpack(native_plant_fmu, tmp_path / "plant")
    guidance = unpack(native_guidance_fmu, tmp_path / "guidance")
    proc = subprocess.run(["env", "-i", str(exe), str(plant), str(guidance), "0.1", "1.1",
                           "0.9"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    got = end_state(proc.stdout)
    assert got["flight_end"] == 1 and got["speed"] == 503.0
    assert (got["downrange"] - 723323.783221) / 1e3 == pytest.approx(-1.607, abs=1e-3)
    _compare(got, master_end)


def test_c_master_and_both_fmus_are_clean_under_asan_and_ubsan(
        tmp_path, native_plant_fmu, native_guidance_fmu, master_end):
    """Both FMU binaries rebuilt from their own sources with -fsanitize=address,undefined;
    three flights with fmi2Reset between them, then free: no invalid access, no undefined
    behaviour, no leak (LeakSanitizer runs at exit), and the same end state."""
    exe = build_program(tmp_path / "fly_loop_asan", SANITIZE)
    dirs = []
    for fmu, name in ((native_plant_fmu, "EntryPlantC"), (native_guidance_fmu, "DragGuidanceC")):
        folder = unpack(fmu, tmp_path / name)
        sources = folder / "sources"
        so = folder / "binaries" / "linux64" / f"{name}.so"
        compile_sources(sources, sorted(p.name for p in sources.glob("*.c")), so, SANITIZE)
        symbols = subprocess.run(["nm", "-D", "--undefined-only", str(so)],
                                 capture_output=True, text=True).stdout
        assert "__asan_" in symbols and "__ubsan_" in symbols  # really instrumented
        dirs.append(folder)
    env = {"ASAN_OPTIONS": "detect_leaks=1:halt_on_error=1:abort_on_error=0",
           "UBSAN_OPTIONS": "halt_on_error=1:print_stacktrace=1"}
    proc = subprocess.run(["env", "-i", *[f"{k}={v}" for k, v in env.items()], str(exe),
                           *map(str, dirs), "0.1", "1.1", "0.9", "3"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-4000:]
    for needle in ("AddressSanitizer", "LeakSanitizer", "runtime error"):
        assert needle not in proc.stderr
    got = end_state(proc.stdout)
    _compare(got, master_end)


def test_the_new_modes_are_clean_under_asan_and_ubsan_and_fly_as_our_master(
        tmp_path, native_plant_fmu, native_guidance_fmu):
    """The code paths of the guidance modes and of the integrating accelerometer under the
    sanitizers: both FMUs rebuilt instrumented with other start values compiled in (the
    plant's accel_average_period = 1 s; the guidance in energy indexing with the range
    update and drag_average_period = 1 s; fly_loop.c sets only the dispersions), flown by
    the C master; clean, and the end state is our master's with those parameters (measured:
    identical in every printed %.17g digit)."""
    from dataclasses import replace

    from entry_cosim.fmu_src.native import models as native, build as native_build

    starts = {"EntryPlantC": {"accel_average_period": 1.0},
              "DragGuidanceC": {"indexing": "energy", "range_update": True,
                                "drag_average_period": 1.0}}
    exe = build_program(tmp_path / "fly_loop_asan", SANITIZE)
    dirs = []
    for fmu, spec in ((native_plant_fmu, native.PLANT), (native_guidance_fmu, native.GUIDANCE)):
        folder = unpack(fmu, tmp_path / spec.identifier)
        sources = folder / "sources"
        table = tuple(replace(v, start=starts[spec.identifier].get(v.name, v.start))
                      for v in spec.table)
        header = native_build.c_header(replace(spec, table=table))
        lines = [ln if not ln.startswith("#define MODEL_GUID") else
                 f'#define MODEL_GUID "{native.guid(spec)}"' for ln in header.splitlines()]
        (sources / "model_vars.h").write_text("\n".join(lines) + "\n")
        so = folder / "binaries" / "linux64" / f"{spec.identifier}.so"
        compile_sources(sources, sorted(p.name for p in sources.glob("*.c")), so, SANITIZE)
        dirs.append(folder)
    env = {"ASAN_OPTIONS": "detect_leaks=1:halt_on_error=1:abort_on_error=0",
           "UBSAN_OPTIONS": "halt_on_error=1:print_stacktrace=1"}
    proc = subprocess.run(["env", "-i", *[f"{k}={v}" for k, v in env.items()], str(exe),
                           *map(str, dirs), "0.1", "1.1", "0.9", "1"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-4000:]
    for needle in ("AddressSanitizer", "LeakSanitizer", "runtime error"):
        assert needle not in proc.stderr
    got = end_state(proc.stdout)
    r = run(EntryExperiment(plant_fmu=native_plant_fmu, controller_fmu=native_guidance_fmu,
                            fmus="native",
                            plant_parameters={"density_factor": 1.1, "cd_factor": 0.9,
                                              **starts["EntryPlantC"]},
                            controller_parameters=starts["DragGuidanceC"]))
    f = r.result.final
    want = {"t_state": f("plant.state_time"), "downrange": f("plant.downrange"),
            "altitude": f("plant.altitude"), "speed": f("plant.velocity"),
            "gamma": f("plant.flight_path_angle"), "crossrange": f("plant.crossrange"),
            "flight_end": f("plant.termination"), "steps": r.result.steps}
    _compare(got, want)
    # the modes changed the flight: not the default loop's end
    assert abs(got["downrange"] - 723323.783221 - (-1607.08)) > 1.0


def test_a_c_model_exchange_importer_finds_the_trigger_of_co_simulation(tmp_path,
                                                                        native_plant_fmu):
    """examples/c_importer/fly_me.c: EntryPlantC's FMI 2.0 Model Exchange interface run by a
    C program with its own integrator (RK4, h = 0.01 s, the event bisected to 1e-12 s), the
    plant rebuilt from its sources under AddressSanitizer and UBSan. The trigger against the
    FMU's co-simulation interface over the same flight (50 deg, 1 s steps of 0.01 s RK4
    substeps, the event located by Newton): measured 1.1e-13 s apart, r equal to the last
    digit, the speed 503 m/s to 4.5e-13."""
    from fmpy import simulate_fmu

    exe = build_program(tmp_path / "fly_me", SANITIZE, PROGRAM.with_name("fly_me.c"))
    folder = unpack(native_plant_fmu, tmp_path / "EntryPlantC")
    sources = folder / "sources"
    compile_sources(sources, sorted(p.name for p in sources.glob("*.c")),
                    folder / "binaries" / "linux64" / "EntryPlantC.so", SANITIZE)
    env = {"ASAN_OPTIONS": "detect_leaks=1:halt_on_error=1:abort_on_error=0",
           "UBSAN_OPTIONS": "halt_on_error=1:print_stacktrace=1"}
    proc = subprocess.run(["env", "-i", *[f"{k}={v}" for k, v in env.items()], str(exe),
                           str(folder), "50", "0.01"], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr[-4000:]
    for needle in ("AddressSanitizer", "LeakSanitizer", "runtime error"):
        assert needle not in proc.stderr
    got = end_state(proc.stdout)
    assert got["flight_end"] == 1 and got["terminate"] == 1
    cs = simulate_fmu(str(native_plant_fmu), stop_time=1000.0, output_interval=1.0,
                      input=np.array([(0.0, 50.0), (1000.0, 50.0)],
                                     dtype=[("time", float), ("bank_cmd_deg", float)]),
                      start_values={"max_step": 0.01},
                      output=["t_state", "r", "speed", "gamma", "flight_end"])
    assert cs["flight_end"][-1] == 1
    assert got["t_event"] == pytest.approx(cs["t_state"][-1], abs=1e-11)
    assert got["r"] == pytest.approx(cs["r"][-1], abs=1e-6)
    assert got["speed"] == pytest.approx(503.0, abs=1e-9)
