"""The example scripts of examples/ run as a user runs them, and say what they say they do."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

pytestmark = pytest.mark.fmu


def test_python_api_example_flies_and_prints_only_its_own_lines(tmp_path):
    """examples/python_api.py with the native pair, built into an empty folder: the build
    and the flight are silent (library calls), the problems of a bad experiment are listed
    (two of them, each naming its thing), and the Result's views agree with each other and
    with the summary."""
    proc = subprocess.run([sys.executable, str(ROOT / "examples" / "python_api.py"),
                           "--fmu-dir", str(tmp_path / "fmu")], capture_output=True,
                          text=True, timeout=300, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert proc.stderr == ""
    out = proc.stdout
    found = re.findall(r"^problem: (.*)$", out, re.M)
    assert len(found) == 2, out
    assert any("comm_step" in p for p in found) and any("density_factr" in p for p in found)
    rows = int(re.search(r"^rows: (\d+), ended by (\S+)", out, re.M).group(1))
    table = re.search(r"^array view: (\d+) x (\d+)$", out, re.M)
    assert int(table.group(1)) == rows > 2000
    # the dispersed case (density x1.1, C_D x0.9): 2294 communication steps to the trigger,
    # as tests/test_c_importer.py's C master flies it
    assert rows == 2295
    assert re.search(r"^columns: time, ", out, re.M)
    assert re.search(r"^downrange error: -?\d+\.\d{4} km$", out, re.M)
    assert (tmp_path / "fmu" / "EntryPlantC.fmu").is_file()
    assert not any(p.suffix == ".png" for p in tmp_path.rglob("*"))  # nothing else written
