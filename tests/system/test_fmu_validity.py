"""An FMU that cannot work is refused by `check`, not found out by `run`; a modelDescription
that fails fmpy's validation, or has start values that are not numbers, is said in warnings
with their count (cosim/components/validity.py, through the contract check).

Test FMUs (tests/fixtures/odd_fmus.py): an FMI 3.0 binary linked without three functions the
standard requires, start values written as expressions, and the CasADi export."""

from __future__ import annotations

from pathlib import Path

import fmpy
import pytest
from entry_cosim.components.model_description import read as read_model_description
from fmpy.validation import validate_fmu

from entry_cosim.system.contract import check_fmu
from entry_cosim.cli.main import EXIT_OK, EXIT_USAGE, run_cli
from entry_cosim.components.validity import FMI3_FUNCTIONS, binary_problems
from entry_cosim.errors import FmuLoadError
from entry_cosim.components.factory import open_component

from tests.fixtures.odd_fmus import (EXPRESSION_STARTS, MISSING_FMI3,
                                     build_expression_start_plant, build_partial_fmi3_plant)

pytestmark = pytest.mark.fmu

ROOT = Path(__file__).resolve().parents[2]
ME_MAP = ROOT / "examples" / "SupplierMEPlant.mapping.toml"
CS_MAP = ROOT / "examples" / "SupplierPlant.mapping.toml"


@pytest.fixture(scope="module")
def odd(tmp_path_factory, casadi_plant):
    out = tmp_path_factory.mktemp("odd")
    return {"partial": build_partial_fmi3_plant(out), "expr": build_expression_start_plant(out),
            "casadi": casadi_plant}


def test_a_binary_without_required_functions_is_refused_by_check_and_run(odd, fmu_dir,
                                                                        tmp_path, capsys):
    """One line naming the three missing functions, exit 2, from check and from run (before
    anything is written); the master's loader says the same."""
    fmu = odd["partial"]
    assert run_cli(["check", str(fmu), "--role", "plant"]) == EXIT_USAGE
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "lacks 3 function(s) FMI 3.0 requires" in err[0]
    assert all(name in err[0] for name in MISSING_FMI3)
    out = tmp_path / "run"
    assert run_cli(["run", "--plant", str(fmu), "--plant-mapping", str(ME_MAP), "--fmu-dir",
                    str(fmu_dir), "--fmus", "native", "--out", str(out)]) == EXIT_USAGE
    run_err = capsys.readouterr().err.strip().splitlines()
    assert run_err == [err[0].replace("entry-cosim check", "entry-cosim run")]
    assert not out.exists()
    with pytest.raises(FmuLoadError, match="fmi3GetInt8, fmi3EnterStepMode"):
        open_component("plant", fmu)


def test_every_fmi3_function_of_the_header_is_required():
    """The list is fmi3Functions.h's (fmpy's copy of the standard's header)."""
    header = (Path(fmpy.__file__).parent / "c-code" / "fmi3Functions.h").read_text()
    declared = {line.split()[1] for line in header.splitlines()
                if line.startswith("#define fmi3") and "fmi3FullName" in line}
    assert set(FMI3_FUNCTIONS) == declared - {"fmi3Version"}


def test_start_values_that_are_expressions_are_named(odd, capsys):
    """fmpy's validation finds the two schema errors (as fmpy validate does), the start
    values are named; the FMU still meets the contract and check exits 0."""
    fmu = odd["expr"]
    assert len(validate_fmu(str(fmu))) == 2
    assert run_cli(["check", str(fmu), "--role", "plant", "--mapping", str(CS_MAP)]) == EXIT_OK
    out = capsys.readouterr().out
    warns = [line for line in out.splitlines() if line.startswith("  warning: (model)")]
    assert len(warns) == 2
    assert "finds 2 problem(s)" in warns[0]
    assert all(f"{n} = {e!r}" in warns[1] for n, e in EXPRESSION_STARTS.items())
    assert "; 2 warning(s)" in out


def test_the_casadi_exports_validation_problems_are_counted(odd):
    """33 problems: 26 units without definitions, 7 helper names illegal as structured."""
    found = [f for f in check_fmu(odd["casadi"], "plant") if f.variable == "(model)"
             and f.severity == "warning"]
    assert len(found) == 1
    assert "finds 33 problem(s): 26 x The unit" in found[0].message
    assert "7 x \"__assign__der(" in found[0].message
    assert len(validate_fmu(str(odd["casadi"]))) == 33


def test_no_false_alarm_on_our_own_fmus(plant_fmu, controller_fmu, native_plant_fmu,
                                         native_guidance_fmu, native_fmi3, supplier, supplier3):
    """Every FMU the project builds exports what its FMI version requires and validates."""
    fmus = [plant_fmu, controller_fmu, native_plant_fmu, native_guidance_fmu,
            *native_fmi3.values(), *supplier, supplier3]
    for fmu in fmus:
        md = read_model_description(fmu)
        assert binary_problems(fmu, md) == [], fmu
        role = "controller" if "Guidance" in Path(fmu).name else "plant"
        assert not [f for f in check_fmu(fmu, role) if f.variable == "(model)"
                    and f.severity != "note"], fmu
