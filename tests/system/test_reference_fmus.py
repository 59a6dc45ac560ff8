"""The FMI standard's own reference set (Modelica Association Reference-FMUs, FMI 2.0 and 3.0)
flown through `entry-cosim run --ssp`, each wrapped in a one-component SSP 1.0.

Independent references: each model's reference result (results/<Model>_out.csv, the FMU's
own fixed-step co-simulation), fmpy's simulate_fmu (Model Exchange), and for StateSpace the
closed form of its linear system. Co-simulation has to give the reference result to the
digits it prints; Model Exchange agrees with fmpy's CVODE (relative tolerance 1e-10) to the
tolerances measured here (ours: RK45 at its default rtol 1e-8).

The set is found at $ENTRY_COSIM_REFERENCE_FMUS (default: ../shared/reference-fmus beside the
repository); where it is absent the module skips, saying so in one line.
"""

from __future__ import annotations

import csv
import json
import math
import os
import re
from decimal import Decimal
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
REF = Path(os.environ.get("ENTRY_COSIM_REFERENCE_FMUS", ROOT.parent / "shared" /
                          "reference-fmus"))
if not (REF / "fmi3").is_dir():
    pytest.skip(f"the FMI Reference-FMUs are not at {REF} (set ENTRY_COSIM_REFERENCE_FMUS)",
                allow_module_level=True)

from entry_cosim.cli.main import run_cli  # noqa: E402
from entry_cosim.master.algorithm import Connection  # noqa: E402
from entry_cosim.system.description import SystemDescription  # noqa: E402
from entry_cosim.system.ssp import write_ssp  # noqa: E402

pytestmark = pytest.mark.fmu

# (output interval, stop time) of each model's reference result (the set's README)
GRID = {"BouncingBall": (0.01, 3.0), "Dahlquist": (0.1, 10.0), "Feedthrough": (0.1, 2.0),
        "Resource": (1.0, 1.0), "Stair": (0.2, 10.0), "VanDerPol": (0.01, 20.0),
        "StateSpace": (1.0, 10.0)}
FMI2 = ("BouncingBall", "Dahlquist", "Feedthrough", "Resource", "Stair", "VanDerPol")
FMI3 = FMI2 + ("StateSpace",)
# Model Exchange against fmpy's CVODE at rtol 1e-10: the largest difference measured, in any
# output at any communication point, relative to 1 + |fmpy's value|, was BouncingBall 7.0e-8,
# Dahlquist 7.4e-10, VanDerPol 6.6e-8, StateSpace 8.6e-10 (the others: 0), the same in FMI 2.0
# and 3.0; the bounds are about three times that.
ME_TOL = {"BouncingBall": 2e-7, "Dahlquist": 2.5e-9, "VanDerPol": 2e-7, "StateSpace": 3e-9,
          "Feedthrough": 0.0, "Resource": 0.0, "Stair": 0.0}


def fmu(version: str, model: str) -> Path:
    return REF / version / f"{model}.fmu"


def one_ssp(tmp_path, path: Path, name: str, interface: str = "auto", parameters=None,
            stop_time=None, label="") -> Path:
    """A one-component SSP 1.0 of the FMU, as cosim/system/ssp.py writes them."""
    system = SystemDescription(name=name, components=[(name, path)], connections=[],
                               parameters={name: dict(parameters)} if parameters else {},
                               stop_time=stop_time,
                               interfaces={name: interface} if interface != "auto" else {})
    return write_ssp(system, tmp_path / f"{name}{label}_{interface}.ssp")


def fly(capsys, ssp: Path, out: Path, *options) -> tuple[int, str]:
    """`entry-cosim run --ssp SSP --out OUT OPTIONS...` in this process: (exit code, its
    stderr less the warning lines of the SSP's schema check)."""
    capsys.readouterr()
    rc = run_cli(["run", "--ssp", str(ssp), "--out", str(out), *map(str, options)])
    err = capsys.readouterr().err
    return rc, "".join(line for line in err.splitlines(keepends=True)
                       if not line.startswith("warning: SystemStructure"))


def trajectory(out: Path) -> tuple[list[str], list[list[str]]]:
    """trajectory.csv: (column names without units, rows of text as written)."""
    with open(out / "trajectory.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    return [re.sub(r" \[.*\]$", "", h) for h in rows[0]], rows[1:]


def columns(out: Path) -> dict[str, list[str]]:
    head, rows = trajectory(out)
    return {h: [r[i] for r in rows] for i, h in enumerate(head)}


def reference(model: str) -> tuple[list[str], list[list[str]]]:
    with open(REF / "results" / f"{model}_out.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    return rows[0], rows[1:]


def printed_bound(text: str) -> float:
    """Half a unit of the last digit the reference prints (0 for an integer)."""
    d = Decimal(text)
    exp = d.as_tuple().exponent
    return 0.0 if exp >= 0 else 0.5 * 10.0 ** exp


def as_number(text: str) -> float:
    return {"true": 1.0, "false": 0.0}[text] if text in ("true", "false") else float(text)


def interfaces(version: str, model: str) -> list[str]:
    from fmpy import read_model_description

    md = read_model_description(str(fmu(version, model)), validate=False)
    return [i for i, x in (("co-simulation", md.coSimulation),
                           ("model-exchange", md.modelExchange)) if x is not None]


CASES = [(v, m) for v, ms in (("fmi2", FMI2), ("fmi3", FMI3)) for m in ms]


@pytest.mark.parametrize("version,model", CASES, ids=[f"{v}-{m}" for v, m in CASES])
def test_co_simulation_gives_the_reference_result_to_its_printed_digits(tmp_path, capsys,
                                                                       version, model):
    h, stop = GRID[model]
    ssp = one_ssp(tmp_path, fmu(version, model), model, "co-simulation")
    rc, err = fly(capsys, ssp, tmp_path / "out", "--comm-step", h, "--stop-time", stop)
    assert rc == 0, err
    ours = columns(tmp_path / "out")
    head, rows = reference(model)
    times = [float(t) for t in ours["time"]]
    assert times == pytest.approx([float(r[0]) for r in rows], abs=1e-9)  # Stair: ends at 9
    from fmpy import read_model_description

    have = {v.name for v in read_model_description(str(fmu(version, model)),
                                                   validate=False).modelVariables}
    for j, name in enumerate(head[1:], 1):
        if name not in have:  # FMI 2.0's Feedthrough: no Float32, 8/16/64-bit, Binary
            assert version == "fmi2" and model == "Feedthrough", name
            continue
        for r, row in enumerate(rows):
            # StateSpace's y: its elements, separated by spaces
            want = [row[j]] if name.startswith(("String", "Binary")) else row[j].split(" ")
            for k, w in enumerate(want):
                col = f"{model}.{name}" if len(want) == 1 else f"{model}.{name}[{k + 1}]"
                got = ours[col][r]
                if name.startswith(("String", "Binary")):
                    assert got == w, (col, row[0])
                    continue
                assert abs(as_number(got) - as_number(w)) <= printed_bound(
                    w if w not in ("true", "false") else "0"), (col, row[0], got, w)


def _fmpy_at(result, times):
    """fmpy's rows at these communication points, the last of each (fmpy also writes a row
    at every event, and an event's left and right values at one instant)."""
    t = result["time"]
    rows = []
    for x in times:
        hits = np.flatnonzero(np.abs(t - x) <= 1e-9 * max(1.0, abs(x)))
        rows.append(hits[-1] if len(hits) else -1)
    assert min(rows) >= 0, "fmpy has no row at a communication point"
    return result[rows]


ME_CASES = [(v, m) for v, m in CASES if "model-exchange" in interfaces(v, m)]


@pytest.mark.parametrize("version,model", ME_CASES, ids=[f"{v}-{m}" for v, m in ME_CASES])
def test_model_exchange_agrees_with_fmpy(tmp_path, capsys, version, model):
    from fmpy import simulate_fmu

    h, stop = GRID[model]
    ssp = one_ssp(tmp_path, fmu(version, model), model, "model-exchange")
    rc, err = fly(capsys, ssp, tmp_path / "out", "--comm-step", h, "--stop-time", stop)
    assert rc == 0, err
    ours = columns(tmp_path / "out")
    t_ours = np.array([float(t) for t in ours["time"]])
    theirs = _fmpy_at(simulate_fmu(
        str(fmu(version, model)), fmi_type="ModelExchange", output_interval=h,
        stop_time=stop, relative_tolerance=1e-10), t_ours)
    n = len(t_ours)
    if model == "Stair":
        # Stair asks to terminate at t = 9 in an event: fmpy stops before writing that
        # event's right value (counter 10); our last row has it, as the reference result
        assert ours["Stair.counter"][-1] == "10.0" and reference("Stair")[1][-1][1] == "10"
        n -= 1
    np.testing.assert_allclose(t_ours[:n], theirs["time"][:n], atol=1e-9)
    worst = 0.0
    for name in theirs.dtype.names[1:]:
        want = theirs[name][:n]
        if want.dtype.kind in "SUO":
            continue
        if want.ndim > 1:
            for k in range(want.shape[1]):
                got = np.array([float(x) for x in ours[f"{model}.{name}[{k + 1}]"][:n]])
                worst = max(worst, float(np.max(np.abs(got - want[:, k]) /
                                                (1 + np.abs(want[:, k])))))
            continue
        got = np.array([float(x) for x in ours[f"{model}.{name}"][:n]])
        want = want.astype(float)
        worst = max(worst, float(np.max(np.abs(got - want) / (1 + np.abs(want)))))
    assert worst <= ME_TOL[model], worst


# -- Feedthrough: every type set, read back and connected --------------------------------

INPUTS_FMI3 = ("Float32_continuous", "Float32_discrete", "Float64_continuous",
               "Float64_discrete", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32",
               "Int64", "UInt64", "Boolean", "String", "Binary", "Enumeration")
INPUTS_FMI2 = ("Float64_continuous", "Float64_discrete", "Int32", "Boolean", "String",
               "Enumeration")


def extremes() -> list[dict[str, str]]:
    """Feedthrough_in.csv's rows (the least and the greatest value of every integer type),
    with values of the other types chosen to be exact in their own (Float32: 2**-24 + 1 is
    not, 3.5 and -1e38 are)."""
    with open(REF / "results" / "Feedthrough_in.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    rows[0].update(Float32_continuous_input="-1e+38", Float32_discrete_input="3.5",
                   Float64_continuous_input="-1.7976931348623157e+308",
                   Float64_discrete_input="5e-324", Boolean_input="false",
                   String_input="", Binary_input="00", Enumeration_input="1")
    rows[1].update(Float32_continuous_input="3.4028234663852886e+38",
                   Float32_discrete_input="-0.25", Float64_continuous_input="0.1",
                   Float64_discrete_input="1.7976931348623157e+308", Boolean_input="true",
                   String_input="a string, with ünïcode", Binary_input="deadbeef00ff",
                   Enumeration_input="2")
    for r in rows:
        r.pop("time")
    return rows


def expected(value: str, name: str) -> str:
    """What trajectory.csv holds for an input value of the given input's type."""
    if name.startswith(("String", "Binary")):
        return value
    if name.startswith("Boolean"):
        return "1.0" if value == "true" else "0.0"
    if name.startswith(("Int64", "UInt64")):
        return value  # as written: no float between (an Enumeration: a float, as Int32)
    return repr(float(np.float32(value)) if name.startswith("Float32") else float(value))


@pytest.mark.parametrize("interface", ["co-simulation", "model-exchange"])
@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
@pytest.mark.parametrize("row", [0, 1], ids=["least", "greatest"])
def test_feedthrough_every_input_type_set_as_a_start_value_comes_back(tmp_path, capsys,
                                                                      version, row,
                                                                      interface):
    names = INPUTS_FMI3 if version == "fmi3" else INPUTS_FMI2
    values = {f"{n}_input": extremes()[row][f"{n}_input"] for n in names}
    ssp = one_ssp(tmp_path, fmu(version, "Feedthrough"), "ft", interface)
    sets = [x for k, v in values.items() for x in ("--set", f"ft.{k}={v}")]
    rc, err = fly(capsys, ssp, tmp_path / "out", "--comm-step", 0.5, "--stop-time", 1, *sets)
    assert rc == 0, err
    ours = columns(tmp_path / "out")
    for n in names:
        col = ours[f"ft.{n}_output"]
        assert col == [expected(values[f"{n}_input"], n)] * 3, n


def _two_feedthroughs(tmp_path, version, values, pairs, label="", interface="auto"):
    """a (inputs set to values) -> b, output to input by the pairs given."""
    path = fmu(version, "Feedthrough")
    conns = [Connection("a", f"{o}_output", "b", f"{i}_input") for o, i in pairs]
    system = SystemDescription(name="ft2", components=[("a", path), ("b", path)],
                               connections=conns, parameters={"a": values},
                               interfaces={} if interface == "auto" else {"a": interface,
                                                                          "b": interface})
    return write_ssp(system, tmp_path / f"ft2{label}.ssp")


@pytest.mark.parametrize("interface", ["co-simulation", "model-exchange"])
@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_feedthrough_every_type_passes_through_a_connection_from_t0(tmp_path, capsys,
                                                                    version, interface):
    from entry_cosim.components.variables import parse_value

    names = INPUTS_FMI3 if version == "fmi3" else INPUTS_FMI2
    row = extremes()[1]
    values = {f"{n}_input": parse_value(row[f"{n}_input"]) if not n.startswith(
        ("String", "Binary")) else row[f"{n}_input"] for n in names}
    ssp = _two_feedthroughs(tmp_path, version, values, [(n, n) for n in names],
                            interface=interface)
    rc, err = fly(capsys, ssp, tmp_path / "out", "--comm-step", 0.5, "--stop-time", 1)
    assert rc == 0, err
    ours = columns(tmp_path / "out")
    for n in names:
        assert ours[f"b.{n}_output"] == ours[f"a.{n}_output"] == [
            expected(row[f"{n}_input"], n)] * 3, n


@pytest.mark.parametrize("pair", [("String", "Float64_continuous"), ("Float64_continuous",
                                                                      "Int32"),
                                  ("Int64", "Int8"), ("Binary", "String")])
def test_a_connection_of_types_that_do_not_fit_is_refused_naming_both(tmp_path, capsys,
                                                                      pair):
    ssp = _two_feedthroughs(tmp_path, "fmi3", {}, [pair], label=pair[0])
    rc, err = fly(capsys, ssp, tmp_path / "out", "--stop-time", 1)
    types = {"String": "String", "Float64_continuous": "Float64", "Int32": "Int32",
             "Int64": "Int64", "Int8": "Int8", "Binary": "Binary"}
    assert rc == 2, err
    line = err.strip().splitlines()[-1]
    assert types[pair[0]] in line and types[pair[1]] in line and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_a_float32_input_refuses_a_value_outside_its_range_at_t0_as_a_failed_run(tmp_path,
                                                                              capsys):
    """The master's refusal at t = 0 (an exchange): exit 1, the run's folder with a summary
    that says it failed, the master's words (variable, type, why), not an FMU status."""
    ssp = _two_feedthroughs(tmp_path, "fmi3", {"Float64_continuous_input": 1e300},
                            [("Float64_continuous", "Float32_continuous")])
    rc, err = fly(capsys, ssp, tmp_path / "out", "--stop-time", 1)
    assert rc == 1, err
    assert "b.Float32_continuous_input" in err and "Float32" in err and "range" in err
    assert "returned" not in err and "internal error" not in err
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["status"] == "failed" and summary["communication_steps"] == 0
    assert trajectory(tmp_path / "out")[1] == []  # no rows: it failed before the first


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_an_enumeration_is_set_by_its_item_name_or_value(tmp_path, capsys, version):
    ssp = one_ssp(tmp_path, fmu(version, "Feedthrough"), "ft")
    for label, value in (("name", "Option 2"), ("value", "2")):
        rc, err = fly(capsys, ssp, tmp_path / label, "--comm-step", 1, "--stop-time", 1,
                      "--set", f"ft.Enumeration_input={value}")
        assert rc == 0, err
        assert columns(tmp_path / label)["ft.Enumeration_output"] == ["2.0", "2.0"]
    rc, err = fly(capsys, ssp, tmp_path / "bad", "--set", "ft.Enumeration_input=Option 3")
    assert rc == 2 and "ft.Enumeration_input" in err and "Enumeration" in err


def test_the_compiled_loop_leaves_other_types_to_the_python_loop_saying_so_once(
        tmp_path, capsys, caplog):
    """The C loop exchanges Real/Float64, Integer/Int32 and Boolean scalars only."""
    import logging

    from entry_cosim.master import compiled

    compiled._SAID.clear()
    ssp = _two_feedthroughs(tmp_path, "fmi3", {}, [("Float32_continuous",
                                                   "Float32_continuous")])
    with caplog.at_level(logging.INFO, logger="entry_cosim.master.compiled"):
        for out in ("one", "two"):
            rc, err = fly(capsys, ssp, tmp_path / out, "--stop-time", 1)
            assert rc == 0, err
    said = [r.getMessage() for r in caplog.records if "Python exchange loop" in r.getMessage()]
    assert len(said) == 1 and "Float32" in said[0] and "a:" in said[0], said


def test_an_ssp_binary_parameter_binding_reaches_the_fmu(tmp_path, capsys):
    ssp = one_ssp(tmp_path, fmu("fmi3", "Feedthrough"), "ft",
                  parameters={"Binary_input": b"\x01\x02", "UInt64_input": 2**64 - 1})
    rc, err = fly(capsys, ssp, tmp_path / "out", "--comm-step", 1, "--stop-time", 1)
    assert rc == 0, err
    ours = columns(tmp_path / "out")
    assert ours["ft.Binary_output"] == ["0102"] * 2
    assert ours["ft.UInt64_output"] == [str(2**64 - 1)] * 2


# -- StateSpace: arrays sized by structural parameters -------------------------------------

def test_statespace_y_is_three_columns_equal_to_the_closed_form_in_model_exchange(tmp_path,
                                                                                 capsys):
    """A = B = C = D = I, x0 = 0, u = (1, 2, 3): y = exp(t) u."""
    ssp = one_ssp(tmp_path, fmu("fmi3", "StateSpace"), "ss", "model-exchange")
    rc, err = fly(capsys, ssp, tmp_path / "out", "--comm-step", 1, "--stop-time", 10)
    assert rc == 0, err
    ours = columns(tmp_path / "out")
    t = np.array([float(x) for x in ours["time"]])
    for k, u in enumerate((1.0, 2.0, 3.0), 1):
        y = np.array([float(x) for x in ours[f"ss.y[{k}]"]])
        np.testing.assert_allclose(y, u * np.exp(t), rtol=1e-7)


@pytest.mark.parametrize("interface", ["co-simulation", "model-exchange"])
def test_statespace_with_its_structural_parameters_changed(tmp_path, capsys, interface):
    """m = n = r = 2 with 2x2 matrices: the master sizes every array by them and sets them in
    Configuration Mode; this build of StateSpace refuses fmi3SetUInt64 of any structural
    parameter (its setUInt64 counts the value before checking nValues: "Expected nValues >=
    2 but was 1"), and so does it under fmpy. So the run fails at t = 0, as a failure: exit
    1, the FMU's own words, the folder with the summary and the header sized 2."""
    from fmpy import simulate_fmu

    ssp = one_ssp(tmp_path, fmu("fmi3", "StateSpace"), "ss", interface, label="2x2")
    sets = {"m": 2, "n": 2, "r": 2, "A": "-1 0 0 -2", "B": "1 0 0 1", "C": "1 0 0 1",
            "D": "0 0 0 0", "x0": "0 0", "u": "1 1"}
    rc, err = fly(capsys, ssp, tmp_path / "out", "--comm-step", 0.5, "--stop-time", 3,
                  *[x for k, v in sets.items() for x in ("--set", f"ss.{k}={v}")])
    assert rc == 1, err
    assert "fmi3SetUInt64 (m)" in err and "Expected nValues >= 2 but was 1" in err
    assert "internal error" not in err
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["status"] == "failed" and summary["communication_steps"] == 0
    head, rows = trajectory(tmp_path / "out")
    assert head == ["time", "ss.y[1]", "ss.y[2]"] and rows == []
    with pytest.raises(Exception, match="fmi3SetUInt64 failed with status 3"):
        simulate_fmu(str(fmu("fmi3", "StateSpace")), stop_time=1,
                     start_values={"m": 2, "n": 2, "r": 2})


def test_statespace_arrays_are_checked_against_the_sizes_given(tmp_path, capsys):
    ssp = one_ssp(tmp_path, fmu("fmi3", "StateSpace"), "ss")
    rc, err = fly(capsys, ssp, tmp_path / "out", "--set", "ss.n=2", "--set",
                  "ss.A=1 0 0 0 1 0 0 0 1", "--stop-time", 1)
    assert rc == 2 and "ss.A: 9 value(s) given; it is an array of 2x2 = 4 Float64" in err
    assert len(err.strip().splitlines()) == 1 and not (tmp_path / "out").exists()


def test_statespace_array_given_the_wrong_size_is_refused_in_one_line(tmp_path, capsys):
    ssp = one_ssp(tmp_path, fmu("fmi3", "StateSpace"), "ss")
    rc, err = fly(capsys, ssp, tmp_path / "out", "--set", "ss.u=1 2", "--stop-time", 1)
    assert rc == 2 and "ss.u" in err and "3" in err and len(err.strip().splitlines()) == 1


# -- Clocks: Scheduled Execution only ----------------------------------------------------

def test_clocks_scheduled_execution_only_is_refused_naming_the_interfaces(tmp_path, capsys):
    ssp = tmp_path / "clocks.ssp"
    # write_ssp reads the FMU's interfaces; this one has none it knows, so the SSD by hand
    import zipfile

    from entry_cosim.system.ssp import SSD_NAME
    with zipfile.ZipFile(ssp, "w") as z:
        z.write(fmu("fmi3", "Clocks"), "resources/Clocks.fmu")
        z.writestr(SSD_NAME, (
            '<?xml version="1.0" encoding="UTF-8"?>\n<ssd:SystemStructureDescription '
            'xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
            'version="1.0" name="clocks"><ssd:System name="clocks"><ssd:Elements>'
            '<ssd:Component name="clocks" type="application/x-fmu-sharedlibrary" '
            'source="resources/Clocks.fmu"/></ssd:Elements></ssd:System>'
            '</ssd:SystemStructureDescription>'))
    rc, err = fly(capsys, ssp, tmp_path / "out", "--stop-time", 1)
    assert rc == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert "scheduled execution" in lines[0] and "co-simulation" in lines[0] \
        and "model exchange" in lines[0] and "no co-simulation or model-exchange binary" \
        not in lines[0]


# -- options of a generic SSP: honoured or refused -----------------------------------------

def _vdp(tmp_path, interface="auto", stop_time=None):
    return one_ssp(tmp_path, fmu("fmi3", "VanDerPol"), "vdp", interface, stop_time=stop_time)


def _final(out: Path, col: str) -> float:
    return float(columns(out)[col][-1])


def test_model_exchange_tolerance_and_method_change_the_result(tmp_path, capsys):
    ssp = _vdp(tmp_path, "model-exchange")
    runs = {}
    for label, opts in (("default", ()), ("rtol", ("--me-rtol", "1e-3")),
                        ("dop853", ("--me-rtol", "1e-3", "--me-method", "DOP853"))):
        rc, err = fly(capsys, ssp, tmp_path / label, "--comm-step", 0.1, "--stop-time", 5,
                      *opts)
        assert rc == 0, err
        runs[label] = _final(tmp_path / label, "vdp.x0")
    assert runs["rtol"] != runs["default"] and runs["dop853"] != runs["rtol"]
    assert abs(runs["rtol"] - runs["default"]) < 1e-2  # still the same solution


def test_an_invalid_model_exchange_tolerance_is_exit_2(tmp_path, capsys):
    rc, err = fly(capsys, _vdp(tmp_path, "model-exchange"), tmp_path / "out", "--me-rtol", -5)
    assert rc == 2 and "me_rtol" in err.replace("-", "_") and len(err.strip().splitlines()) == 1


def test_interface_per_component_flies_model_exchange(tmp_path, capsys):
    ssp = _vdp(tmp_path)
    fly(capsys, ssp, tmp_path / "cs", "--comm-step", 0.1, "--stop-time", 5)
    rc, err = fly(capsys, ssp, tmp_path / "me", "--comm-step", 0.1, "--stop-time", 5,
                  "--interface", "vdp=model-exchange")
    assert rc == 0, err
    rc, err = fly(capsys, _vdp(tmp_path, "model-exchange"), tmp_path / "me_ssd",
                  "--comm-step", 0.1, "--stop-time", 5)
    assert columns(tmp_path / "me") == columns(tmp_path / "me_ssd")
    assert columns(tmp_path / "me") != columns(tmp_path / "cs")
    rc, err = fly(capsys, ssp, tmp_path / "bad", "--interface", "nobody=model-exchange")
    assert rc == 2 and "nobody" in err


@pytest.mark.parametrize("option", [("--latency", "0.05"), ("--jitter", "0.02"),
                                    ("--controller-period", "0.2"),
                                    ("--plant-interface", "model-exchange"),
                                    ("--drag-rate", "measured")])
def test_entry_only_options_are_refused_in_one_line(tmp_path, capsys, option):
    rc, err = fly(capsys, _vdp(tmp_path), tmp_path / "out", *option)
    assert rc == 2 and option[0] in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "out").exists()


def test_stop_time_from_the_ssd_then_the_fmu_then_the_command_line(tmp_path, capsys):
    bb = fmu("fmi3", "BouncingBall")  # its DefaultExperiment: stopTime 3, stepSize 0.01
    with_ssd = one_ssp(tmp_path, bb, "bb", stop_time=1.5, label="ssd")
    without = one_ssp(tmp_path, bb, "bb", label="none")
    fly(capsys, with_ssd, tmp_path / "ssd")
    fly(capsys, without, tmp_path / "fmu")
    fly(capsys, with_ssd, tmp_path / "cli", "--stop-time", 0.5, "--comm-step", 0.1)
    assert _final(tmp_path / "ssd", "time") == pytest.approx(1.5)
    assert _final(tmp_path / "fmu", "time") == pytest.approx(3.0)
    assert len(columns(tmp_path / "fmu")["time"]) == 301  # the FMU's step, 0.01 s
    assert columns(tmp_path / "cli")["time"][-1] == "0.5"


def test_set_reaches_any_component_and_changes_the_result(tmp_path, capsys):
    from fmpy import simulate_fmu

    bb = fmu("fmi3", "BouncingBall")
    ssp = one_ssp(tmp_path, bb, "BouncingBall")
    rc, err = fly(capsys, ssp, tmp_path / "out", "--comm-step", 0.01, "--stop-time", 3,
                  "--set", "BouncingBall.e=0.5")
    assert rc == 0, err
    want = simulate_fmu(str(bb), output_interval=0.01, stop_time=3, start_values={"e": 0.5})
    got = np.array([float(x) for x in columns(tmp_path / "out")["BouncingBall.h"]])
    np.testing.assert_allclose(got, want["h"], atol=1e-12)
    rc, err = fly(capsys, ssp, tmp_path / "bad", "--set", "Nobody.e=0.5")
    assert rc == 2 and "Nobody" in err


def test_a_generic_summary_speaks_of_the_system_flown(tmp_path, capsys):
    ssp = one_ssp(tmp_path, fmu("fmi2", "Stair"), "stair")
    rc, _ = fly(capsys, ssp, tmp_path / "out", "--comm-step", 0.2, "--stop-time", 10)
    out = capsys.readouterr()
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert rc == 0
    assert summary["status"] == "ok" and summary["termination"] == "terminate-simulation"
    assert summary["final_time_s"] == pytest.approx(9.0)
    assert summary["components"] == {"stair": {"fmu": "stair_Stair.fmu", "fmi_version": "2.0",
                                               "interface": "co-simulation"}}
    assert not any(k in summary for k in ("downrange_error_km", "drag_rate_source",
                                          "miss_km", "controller_period_s"))
    assert "not given" not in out.out and math.isfinite(summary["final_time_s"])


def test_an_array_mapped_to_a_scalar_contract_variable_is_refused(tmp_path, capsys):
    """StateSpace's y (three elements) as the plant's altitude: one line that says so."""
    mapping = tmp_path / "ss.mapping.toml"
    mapping.write_text('role = "plant"\n\n[variables]\naltitude = "y"\nbank_angle = "u"\n')
    capsys.readouterr()
    rc = run_cli(["check", str(fmu("fmi3", "StateSpace")), "--role", "plant", "--mapping",
                  str(mapping)])
    out = capsys.readouterr().out
    lines = [line for line in out.splitlines() if "is an array" in line]
    assert rc == 1 and len(lines) == 2, out
    assert any("altitude (as y)" in line and "Float64" in line for line in lines)


@pytest.mark.parametrize("scheme", ["gauss-seidel", "jacobi"])
def test_the_scheme_is_the_masters_for_any_system(tmp_path, capsys, scheme):
    """Dahlquist's x into a Feedthrough: Gauss-Seidel hands it over at the same
    communication point, Jacobi one step later (cosim/master: what each scheme means)."""
    d, f = fmu("fmi3", "Dahlquist"), fmu("fmi3", "Feedthrough")
    system = SystemDescription(name="df", components=[("d", d), ("f", f)], connections=[
        Connection("d", "x", "f", "Float64_continuous_input")])
    ssp = write_ssp(system, tmp_path / "df.ssp")
    rc, err = fly(capsys, ssp, tmp_path / "out", "--comm-step", 0.1, "--stop-time", 1,
                  "--scheme", scheme)
    assert rc == 0, err
    ours = columns(tmp_path / "out")
    x = [float(v) for v in ours["d.x"]]
    y = [float(v) for v in ours["f.Float64_continuous_output"]]
    if scheme == "gauss-seidel":
        assert y == x
    else:
        assert y[0] == x[0] and y[1:] == x[:-1] and x[1] != x[0]
