"""Shared fixtures: the project's FMUs, built once per test session into a temporary folder.

The session ends with os._exit(status) after pytest has printed its summary: a process that
loaded a pythonfmu FMU can abort during interpreter shutdown after correct results (exit
code 134), which would otherwise replace pytest's true exit status. Set
ENTRY_COSIM_NO_HARD_EXIT=1 to turn this off (e.g. to let other plugins run at exit).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

# The supplier FMUs (FMUs as other tools export them) are examples, not part of the package:
# their build script is imported from examples/suppliers/ as `build_suppliers`.
sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "examples" / "suppliers"))


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory):
    """Folder holding freshly built EntryPlant.fmu and DragGuidance.fmu."""
    from entry_cosim.fmu_src.python_fmus.build import build_all

    out = tmp_path_factory.mktemp("fmu")
    build_all(out)
    return out


@pytest.fixture(scope="session")
def plant_fmu(fmu_dir):
    return fmu_dir / "EntryPlant.fmu"


@pytest.fixture(scope="session")
def controller_fmu(fmu_dir):
    return fmu_dir / "DragGuidance.fmu"


@pytest.fixture(scope="session")
def native_plant_fmu(fmu_dir):
    """EntryPlantC.fmu, the C plant, compiled into the same folder."""
    from entry_cosim.fmu_src.native.build import build_native_plant

    return build_native_plant(fmu_dir)


@pytest.fixture(scope="session")
def supplier(fmu_dir):
    """(SupplierPlant.fmu, SupplierGuidance.fmu): FMUs as another tool exports them (C)."""
    from build_suppliers import build_foreign

    return build_foreign(fmu_dir)


@pytest.fixture(scope="session")
def supplier3(fmu_dir):
    """SupplierPlant3.fmu: an FMI 3.0 plant as a Modelica tool exports it (C)."""
    from build_suppliers import build_plant3

    return build_plant3(fmu_dir)


@pytest.fixture(scope="session")
def casadi_plant(tmp_path_factory):
    """MarsEntryCasadi.fmu: a plant written in CasADi's DaeBuilder and exported by CasADi's
    own export (tests/fixtures/casadi_plant.py), FMI 3.0 Model Exchange."""
    from tests.fixtures.casadi_plant import build_casadi_plant

    return build_casadi_plant(tmp_path_factory.mktemp("casadi"))


@pytest.fixture(scope="session")
def native_guidance_fmu(fmu_dir):
    """DragGuidanceC.fmu, the C guidance (FMI 2.0), compiled into the same folder."""
    from entry_cosim.fmu_src.native.build import build_native_guidance

    return build_native_guidance(fmu_dir)


@pytest.fixture(scope="session")
def native_fmi3(fmu_dir):
    """{"plant": EntryPlantC.fmu, "controller": DragGuidanceC.fmu}, FMI 3.0, in fmu_dir/fmi3."""
    from entry_cosim.fmu_src.native.models import GUIDANCE, PLANT
    from entry_cosim.fmu_src.native.build import build_native

    return {"plant": build_native(PLANT, fmu_dir / "fmi3", "3.0"),
            "controller": build_native(GUIDANCE, fmu_dir / "fmi3", "3.0")}


@pytest.fixture(scope="session")
def loop(fmu_dir):
    """One Master over the closed loop, reused (with reset) by every test that needs it."""
    from entry_cosim.entry.experiment import EntryExperiment
    from entry_cosim.entry.fly import open_master

    master = open_master(EntryExperiment(fmu_dir=fmu_dir))
    yield master
    master.close()


def pytest_sessionfinish(session, exitstatus):
    session.config._entry_cosim_exit_status = int(exitstatus)


@pytest.hookimpl(trylast=True)
def pytest_unconfigure(config):
    status = getattr(config, "_entry_cosim_exit_status", None)
    if status is None or os.environ.get("ENTRY_COSIM_NO_HARD_EXIT") == "1":
        return
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(status)
