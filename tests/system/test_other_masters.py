"""The SSP `entry-cosim export-ssp` writes, flown as written by two other masters through
their documented calls: libcosim (`CosimExecution.from_ssp_file`, which applies each
component's first parameter set) and Ecos (`EcosSimulation(ssp_path=...)`,
`init(parameter_set="default")`, which applies the one named set), each stepped until the
plant's termination output is set (our stop annotation is ours alone). Both must fly the
dispersed case, not the nominal one, and give our `--scheme jacobi` trajectory.

Ecos needs libtbb.so.12 on LD_LIBRARY_PATH: cosim/system/ecos.py runs it in a child process
with the tbb package's folder there.
"""

from __future__ import annotations

import importlib.util
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np
import pytest

from entry_cosim.cli.main import run_cli
from entry_cosim.system.ecos import run_ecos, tbb_library_dir
from entry_cosim.system.libcosim import LibcosimError, run_libcosim
from entry_cosim.system.ssp import PARAMETER_SET, SSV, read_ssp
from entry_cosim.system.description import run_system

pytestmark = pytest.mark.fmu
ROOT = Path(__file__).resolve().parents[2]
needs_ecos = pytest.mark.skipif(
    importlib.util.find_spec("ecospy") is None or tbb_library_dir() is None,
    reason="needs ecospy and tbb (pip install -e '.[test]')")
DISPERSED = ["--set", "plant.density_factor=1.1", "--set", "plant.cd_factor=0.9"]
PLANT_COLUMNS = ("plant.downrange", "plant.altitude", "plant.speed", "plant.gamma")
# measured 5.8e-9 m in downrange (Ecos and libcosim alike), 1.4e-9 m in altitude, 1.1e-10 m/s
ATOL = {"plant.downrange": 1e-7, "plant.altitude": 1e-7, "plant.speed": 1e-8,
        "plant.gamma": 1e-10}


def _ours(ssp: Path, **overrides):
    """Our master's Jacobi flight of the SSP (what `run --ssp ... --scheme jacobi` flies)."""
    system = read_ssp(ssp)
    try:
        return run_system(system, comm_step=0.1, scheme="jacobi", overrides=overrides or None)
    finally:
        system.cleanup()


@pytest.fixture(scope="module")
def exported(tmp_path_factory, fmu_dir, native_plant_fmu, native_guidance_fmu):
    """The native pair's dispersed SSP, written by the CLI."""
    out = tmp_path_factory.mktemp("masters") / "dispersed.ssp"
    assert run_cli(["export-ssp", str(out), "--fmus", "native", "--fmu-dir", str(fmu_dir),
                    *DISPERSED]) == 0
    return out


def test_every_parameter_set_has_the_one_name(exported):
    with zipfile.ZipFile(exported) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    sets = list(root.iter(f"{{{SSV}}}ParameterSet"))
    assert len(sets) == 2  # the plant's dispersions, the controller's drag-rate source
    assert {s.get("name") for s in sets} == {PARAMETER_SET}


def _check(theirs, ours, nominal):
    assert len(theirs.time) == len(ours.time)  # stopped at the same communication point
    assert np.allclose(theirs.time, ours.time, rtol=0, atol=1e-9)
    assert theirs["plant.flight_end"][-1] == 1 and theirs["plant.flight_end"][-2] == 0
    for col, atol in ATOL.items():
        assert np.max(np.abs(theirs[col] - ours[col])) < atol, col
    # the dispersions were applied: the nominal case ends 1.5 km further
    assert abs(theirs["plant.downrange"][-1] - nominal.final("plant.downrange")) > 100.0


def test_libcosim_flies_the_exported_dispersed_case(exported):
    ours = _ours(exported)
    nominal = _ours(exported, plant={"density_factor": 1.0, "cd_factor": 1.0})
    theirs = run_libcosim(exported, 0.1, 20000, [*PLANT_COLUMNS, "plant.flight_end"],
                          stop="plant.flight_end")
    _check(theirs, ours, nominal)


@needs_ecos
def test_ecos_flies_the_exported_dispersed_case(exported):
    ours = _ours(exported)
    nominal = _ours(exported, plant={"density_factor": 1.0, "cd_factor": 1.0})
    cols = [*PLANT_COLUMNS, "plant.flight_end"]
    theirs = run_ecos(exported, 0.1, 20000, cols, stop="plant.flight_end")
    _check(theirs, ours, nominal)
    # stepped on past the trigger, as `ecos simulate --stopTime` does (it cannot read our stop):
    # the plant holds its end state, so the last row is still the trigger's
    past = run_ecos(exported, 0.1, len(ours.time) + 200, cols)
    assert len(past.time) == len(ours.time) + 201
    for col in PLANT_COLUMNS:
        assert past[col][-1] == theirs[col][-1], col
    # Ecos's plain init() applies no parameter set: it flies the nominal case (so docs/interop.md
    # gives the set's name)
    plain = run_ecos(exported, 0.1, 20000, cols, stop="plant.flight_end", parameter_set=None)
    assert abs(plain["plant.downrange"][-1] - nominal.final("plant.downrange")) < 1e-6


@needs_ecos
def test_fmi3_ssp_warns_libcosim_fails_ecos_flies(tmp_path, fmu_dir, native_fmi3, capsys):
    out = tmp_path / "fmi3.ssp"
    assert run_cli(["export-ssp", str(out), "--plant", str(native_fmi3["plant"]),
                    "--plant-mapping", str(ROOT / "examples" / "EntryPlantC.mapping.toml"),
                    "--controller", str(native_fmi3["controller"]), *DISPERSED]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "warning" in err[0] and "plant, controller: FMI 3.0" in err[0]
    assert "libcosim cannot load" in err[0]
    with pytest.raises(LibcosimError, match="Unable to create execution"):
        run_libcosim(out, 0.1, 10, ["plant.downrange"])
    ours = _ours(out)
    theirs = run_ecos(out, 0.1, 20000, [*PLANT_COLUMNS, "plant.flight_end"],
                      stop="plant.flight_end")
    nominal = _ours(out, plant={"density_factor": 1.0, "cd_factor": 1.0})
    _check(theirs, ours, nominal)


def test_fmi2_ssp_exports_without_warning(tmp_path, fmu_dir, native_plant_fmu,
                                         native_guidance_fmu, capsys):
    assert run_cli(["export-ssp", str(tmp_path / "a.ssp"), "--fmus", "native", "--fmu-dir",
                    str(fmu_dir)]) == 0
    assert "warning" not in capsys.readouterr().err
