"""The long builds say what they build as they go, one line per FMU and platform with its
time, when asked (the command line asks); a library call prints nothing."""

from __future__ import annotations

import io
import re

import pytest

from entry_cosim.fmu_src import progress
from entry_cosim.fmu_src.python_fmus.build import build_all
from entry_cosim.fmu_src.native.models import GUIDANCE, PLANT
from entry_cosim.fmu_src.native.build import build_native

pytestmark = pytest.mark.fmu
LINE = r"{prefix}: building {what} \.\.\. \d+\.\d s \(\d+ s in all\)"


def test_a_step_line_is_begun_before_and_ended_after_its_work():
    out = io.StringIO()
    with progress.reporting(out, "p"):
        with progress.step("x"):
            assert out.getvalue() == "p: building x ... "  # seen while it works
        with pytest.raises(RuntimeError), progress.step("y"):
            raise RuntimeError("boom")
    lines = out.getvalue().splitlines()
    assert re.fullmatch(LINE.format(prefix="p", what="x"), lines[0])
    assert re.fullmatch(r"p: building y \.\.\. failed after \d+\.\d s", lines[1])
    assert not progress.active()


def test_native_build_says_one_line_per_binary_only_when_asked(tmp_path, capsys):
    build_native(PLANT, tmp_path / "quiet", "2.0")
    assert capsys.readouterr() == ("", "")  # a library call: silent
    out = io.StringIO()
    with progress.reporting(out, "entry-cosim build"):
        build_native(GUIDANCE, tmp_path / "loud", "3.0")
    lines = out.getvalue().splitlines()
    assert len(lines) == 1, lines
    assert re.fullmatch(LINE.format(prefix="entry-cosim build",
                                    what=r"DragGuidanceC\.fmu \(C, FMI 3\.0\) for x86_64-linux"),
                        lines[0]), lines


def test_pythonfmu_build_says_one_line_per_fmu(tmp_path):
    out = io.StringIO()
    with progress.reporting(out, "entry-cosim run"):
        paths = build_all(tmp_path)
    lines = out.getvalue().splitlines()
    assert [p.name for p in paths] == ["EntryPlant.fmu", "DragGuidance.fmu"]
    assert len(lines) == 2, lines
    for line, name in zip(lines, ("EntryPlant", "DragGuidance")):
        assert re.fullmatch(LINE.format(prefix="entry-cosim run",
                                        what=rf"{name}\.fmu \(pythonfmu, FMI 2\.0\)"), line)


def test_run_says_it_is_building_its_pair(tmp_path, capfd):
    """`run` with an empty --fmu-dir builds the native pair first and says so on stderr;
    its stdout is the flight's report as ever (the flight's child process writes to the
    same file descriptors: capfd)."""
    from entry_cosim.cli.main import run_cli

    assert run_cli(["run", "--fmus", "native", "--fmu-dir", str(tmp_path / "fmu"), "--out",
                    str(tmp_path / "run")]) == 0
    out, err = capfd.readouterr()
    building = [x for x in err.splitlines() if x.startswith("entry-cosim run: building ")]
    assert len(building) == 4, err  # EntryPlantC, DragGuidanceC, FMI 2.0 and 3.0
    assert any("EntryPlantC.fmu (C, FMI 2.0) for linux64" in x for x in building)
    assert "entry-cosim run: finished" in out and "entry-cosim run: building" not in out
    capfd.readouterr()
    assert run_cli(["run", "--fmus", "native", "--fmu-dir", str(tmp_path / "fmu"), "--out",
                    str(tmp_path / "run2")]) == 0
    assert "entry-cosim run: building" not in capfd.readouterr().err  # built already: nothing to say
