"""The whole loop as one FMU (fmpy's container FMU): `entry-cosim export-fmu`. It validates,
flies in `fmpy simulate` and in our master as a single component, and ends where our master
ends flying the two FMUs.

The container copies its connections after each fixed step (plant -> guidance, then the
command -> plant), which is the zero-delay loop of our Gauss-Seidel master, except over the
first step: before any step nothing has been copied, so the plant flies [0, h] with its own
start command (bank 0) instead of the guidance's command at t0 (pi at entry). That first
0.1 s at 126 km moves the dispersed case's end by 14 mm in downrange (measured) where
a step of delay everywhere (Jacobi) moves it by 0.6-1 km."""

from __future__ import annotations

import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest

# fmpy's container FMU came with fmpy 0.3.28 (which needs numpy >= 2.1): on the oldest
# versions pyproject.toml allows, export-fmu says so instead (test_cli)
pytest.importorskip("fmpy.container_fmu", reason="export-fmu needs fmpy >= 0.3.28")

from fmpy import read_csv  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

from entry_cosim.cli.main import run_cli
from entry_cosim.components.factory import open_component
from entry_cosim.entry.experiment import EntryExperiment
from entry_cosim.entry.fly import run
from entry_cosim.master.algorithm import Master, Settings

pytestmark = pytest.mark.fmu

SETS = ["--set", "plant.density_factor=1.1", "--set", "plant.cd_factor=0.9"]


@pytest.fixture(scope="module")
def two_fmus(fmu_dir, native_plant_fmu, native_guidance_fmu):
    params = {"density_factor": 1.1, "cd_factor": 0.9}
    gs = run(EntryExperiment(fmu_dir=fmu_dir, fmus="native", plant_parameters=params))
    jacobi = run(EntryExperiment(fmu_dir=fmu_dir, fmus="native", plant_parameters=params,
                                 scheme="jacobi"))
    return gs, jacobi


def _end(downrange, altitude, termination):
    i = int(np.argmax(np.asarray(termination) != 0))
    return downrange[i], altitude[i], i


@pytest.mark.parametrize("fmus", ["native", "python"])
def test_loop_fmu_flies_like_our_master_with_the_two_fmus(fmus, tmp_path, fmu_dir, two_fmus,
                                                          native_plant_fmu, native_guidance_fmu):
    loop = tmp_path / f"loop_{fmus}.fmu"
    assert run_cli(["export-fmu", str(loop), "--fmus", fmus, "--fmu-dir", str(fmu_dir)]
                   + SETS) == 0
    assert validate_fmu(str(loop)) == []
    gs, jacobi = two_fmus
    want_dr, want_alt = gs.result.final("plant.downrange"), gs.result.final("plant.altitude")

    csv = tmp_path / "loop.csv"
    proc = subprocess.run([sys.executable, "-m", "fmpy", "simulate", str(loop), "--stop-time",
                           "240", "--output-interval", "0.1", "--output-file", str(csv)],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    r = read_csv(str(csv))
    dr, alt, i = _end(r["plant.downrange"], r["plant.altitude"], r["plant.termination"])
    assert i == gs.result.steps  # the trigger in the same communication step
    assert abs(dr - want_dr) < 0.05 and abs(alt - want_alt) < 0.01  # measured 14 mm, 0.6 mm
    assert abs(jacobi.result.final("plant.downrange") - want_dr) > 100  # what a delay costs

    comp = open_component("loop", loop)
    try:
        res = Master([comp], [], {}).run(Settings(comm_step=0.1,
                                                  stop_signal=("loop", "plant.termination")))
    finally:
        comp.close()
    assert res.final("loop.plant.downrange") == pytest.approx(dr, abs=1e-6)
    assert res.final("loop.plant.altitude") == pytest.approx(alt, abs=1e-6)


def test_export_fmu_refuses_unknown_parameters(tmp_path, fmu_dir, capsys):
    code = run_cli(["export-fmu", str(tmp_path / "x.fmu"), "--fmus", "native", "--fmu-dir",
                    str(fmu_dir), "--set", "plant.accel_noise_std=0.1"])
    assert code == 2
    assert "plant.accel_noise_std: not a parameter" in capsys.readouterr().err
    assert not (tmp_path / "x.fmu").exists()


@pytest.mark.parametrize("word", ["true", "1", "TRUE", "false", "0"])
def test_a_boolean_set_is_an_xs_boolean_start_in_the_loop_fmu(tmp_path, fmu_dir, word):
    """--set controller.range_update=WORD, in any form --set accepts for a Boolean (true,
    false in any case, 1, 0): the container's start is xs:boolean "true"/"false" (Python's
    "True" was written before, which fmpy refuses to load), and the value is the one set:
    the loop FMU flies as our master does with that setting."""
    out = tmp_path / "loop.fmu"
    assert run_cli(["export-fmu", str(out), "--fmus", "native", "--fmu-dir", str(fmu_dir),
                    "--comm-step", "1", "--set", f"controller.range_update={word}"]) == 0
    assert validate_fmu(str(out)) == []
    md = ET.fromstring(zipfile.ZipFile(out).read("modelDescription.xml"))
    sv = next(v for v in md.iter("ScalarVariable") if v.get("name") == "controller.range_update")
    on = word.lower() in ("true", "1")
    assert sv.find("Boolean").get("start") == ("true" if on else "false")
    comp = open_component("loop", out)
    try:
        with Master([comp], []) as m:
            r = m.run(Settings(comm_step=1.0, stop_time=150.0))
    finally:
        comp.close()
    ours = run(EntryExperiment(fmu_dir=fmu_dir, fmus="native", comm_step=1.0, stop_time=150.0,
                               controller_parameters={"range_update": on}))
    other = run(EntryExperiment(fmu_dir=fmu_dir, fmus="native", comm_step=1.0, stop_time=150.0,
                                controller_parameters={"range_update": not on}))
    d = r.final("loop.plant.downrange")
    assert abs(d - ours.result.final("plant.downrange")) < abs(
        d - other.result.final("plant.downrange"))
