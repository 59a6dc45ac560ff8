"""A plant whose answer depends on the interface or the step says so (cosim/entry/
step_check.py): an FMU with both interfaces, its co-simulation against its own Model Exchange;
a co-simulation-only plant, the run's step against a finer one; over the first seconds of
the contract's open loop, `check --fly` and `run`.

Test FMUs: EulerCSPlant (SupplierMEPlant's exact Model Exchange beside a forward-Euler
co-simulation, tests/fixtures/euler_cs_plant.c) and EulerCSOnlyPlant (the same, co-simulation
only); our own pairs and the suppliers for no false alarm."""

from __future__ import annotations

from pathlib import Path

import pytest

from entry_cosim.entry import experiment as ex
from entry_cosim.entry import fly as flight
from entry_cosim.system.contract import resolve
from entry_cosim.cli.main import EXIT_OK, run_cli
from entry_cosim.entry.step_check import TOLERANCE, check_plant
from entry_cosim.system.mapping import load_mapping

from tests.oracles import paper_reference as pr
from tests.fixtures.odd_fmus import build_euler_cs_plant

pytestmark = pytest.mark.fmu

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
ME_MAP = EXAMPLES / "SupplierMEPlant.mapping.toml"


@pytest.fixture(scope="module")
def euler(tmp_path_factory):
    out = tmp_path_factory.mktemp("euler")
    return {"both": build_euler_cs_plant(out), "cs": build_euler_cs_plant(out, False)}


def _check(fmu, mapping_file, h):
    mapping = load_mapping(mapping_file, "plant") if mapping_file else None
    return check_plant(fmu, resolve(fmu, "plant", mapping)[0], h)


@pytest.mark.parametrize("h", [0.1, 1.0])
def test_an_euler_co_simulation_beside_an_exact_model_exchange_is_said(euler, h):
    """Measured: altitude 3.35 m / 33.5 m, downrange 0.87 m / 8.7 m, velocity 0.08 / 0.8 m/s
    apart after 60 s (h = 0.1 / 1 s): a warning naming both figures and the option."""
    c = _check(euler["both"], ME_MAP, h)
    assert c.kind == "interface" and c.depends
    assert c.differences["altitude"] > 30.0 * h  # (1 m: the tolerance)
    line = c.line()
    assert "--plant-interface model-exchange" in line and "altitude 3" in line


def test_the_warning_is_true_on_the_closed_loop(euler, fmu_dir):
    """The dispersed loop at h = 1 s: its co-simulation (run's default) lands hundreds of
    metres off the paper's equations (measured +573 m; +55.3 m at h = 0.1 s), its Model
    Exchange 8e-5 m."""
    ref = pr.closed_loop(pr.Vehicle(density_factor=1.1, cd_factor=0.9), h=1.0)
    ends = {}
    for interface in ("auto", "model-exchange"):
        s = flight.run(ex.EntryExperiment(
            fmu_dir=fmu_dir, fmus="native", comm_step=1.0, plant_fmu=euler["both"],
            plant_mapping=ME_MAP,
            plant_parameters={"density_factor": 1.1, "cd_factor": 0.9},
            plant_interface=interface)).summary
        ends[interface] = s["final_downrange_km"] * 1e3 - ref.downrange
    assert ends["auto"] > 300.0
    assert abs(ends["model-exchange"]) < 5e-4


@pytest.mark.parametrize("h", [0.1, 1.0])
def test_an_euler_co_simulation_only_moves_with_the_step(euler, h):
    """Co-simulation only: h against h / 10 (measured 3.0 m / 30 m in altitude)."""
    c = _check(euler["cs"], ME_MAP, h)
    assert c.kind == "step" and c.depends
    assert "--comm-step" in c.line() and f"h = {h / 10:g} s" in c.line()


@pytest.mark.parametrize("h", [0.1, 1.0])
def test_no_false_alarm_on_our_own_plants_and_the_suppliers(h, plant_fmu, native_plant_fmu,
                                                            native_fmi3, supplier, supplier3):
    """EntryPlantC (both interfaces, FMI 2.0 and 3.0) and the co-simulation-only plants stay
    far inside the tolerance (measured: below 2e-7 m and 2e-8 m/s)."""
    c_map = EXAMPLES / "EntryPlantC.mapping.toml"
    cases = [(native_plant_fmu, c_map), (native_fmi3["plant"], c_map), (plant_fmu, None),
             (supplier[0], EXAMPLES / "SupplierPlant.mapping.toml"),
             (supplier3, EXAMPLES / "SupplierPlant3.mapping.toml")]
    for fmu, mapping in cases:
        c = _check(fmu, mapping, h)
        assert not c.depends and c.problem is None, c.line()
        assert all(d < 1e-3 * TOLERANCE[q] for q, d in c.differences.items()), c.line()
        assert set(c.differences) == {"altitude", "downrange", "velocity"}


def test_check_fly_and_run_say_it_once(euler, supplier, fmu_dir, tmp_path, capsys):
    """check --fly: the warning counted with the others; run: one line on stderr, none for
    a plant that agrees; a Model Exchange only plant: a note, nothing to compare."""
    assert run_cli(["check", str(euler["both"]), "--role", "plant", "--mapping", str(ME_MAP),
                    "--fly", "--comm-step", "1"]) == EXIT_OK
    out = capsys.readouterr().out
    assert sum("depends on the interface" in line for line in out.splitlines()) == 1
    assert "1 warning(s)" in out
    assert run_cli(["run", "--plant", str(euler["both"]), "--plant-mapping", str(ME_MAP),
                    "--fmu-dir", str(fmu_dir), "--fmus", "native", "--comm-step", "1",
                    "--out", str(tmp_path / "r")]) == EXIT_OK
    err = capsys.readouterr().err.splitlines()
    assert sum("depends on the interface" in line for line in err) == 1
    assert run_cli(["run", "--plant", str(supplier[0]), "--plant-mapping",
                    str(EXAMPLES / "SupplierPlant.mapping.toml"), "--fmu-dir", str(fmu_dir),
                    "--fmus", "native", "--comm-step", "1", "--out",
                    str(tmp_path / "s")]) == EXIT_OK
    assert "open loop" not in capsys.readouterr().err
