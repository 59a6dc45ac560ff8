"""A benchmark writes its committed results_*.json only with --update-docs (the numbers the
pages cite; tests/project check the pages against them), a scratch copy otherwise."""

from __future__ import annotations

import ast
import importlib.util
import json
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[2] / "benchmarks"


def _module():
    spec = importlib.util.spec_from_file_location("results_files", BENCH / "results_files.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_results_go_to_a_scratch_file_unless_update_docs(tmp_path, monkeypatch, capsys):
    rf = _module()
    monkeypatch.setattr(rf, "SCRATCH", tmp_path / "scratch")
    monkeypatch.setattr(rf, "HERE", tmp_path / "benchmarks")
    path = rf.write_results("x", {"a": 1}, update_docs=False)
    assert path == tmp_path / "scratch" / "results_x.json"
    assert json.loads(path.read_text()) == {"a": 1}
    assert not (tmp_path / "benchmarks").exists()
    assert "scratch copy" in capsys.readouterr().out
    (tmp_path / "benchmarks").mkdir()
    assert rf.write_results("x", {"a": 2}, update_docs=True) == (
        tmp_path / "benchmarks" / "results_x.json")


def _results_literals(tree) -> list[int]:
    """Lines of the string literals that are a 'results_*.json' file name (docstrings
    aside: they may say what a script writes)."""
    docs = {id(n.value) for n in ast.walk(tree) if isinstance(n, ast.Expr)
            and isinstance(n.value, ast.Constant) and isinstance(n.value.value, str)}
    return [n.lineno for n in ast.walk(tree) if isinstance(n, ast.Constant)
            and id(n) not in docs and isinstance(n.value, str)
            and n.value.startswith("results_") and n.value.endswith(".json")]


@pytest.mark.parametrize("script", sorted(p.name for p in BENCH.glob("*.py")))
def test_no_benchmark_names_a_committed_results_file_itself(script):
    """Only results_files.py (where) and readme_block.py (reading them into the pages) name
    a results_*.json; the others ask results_files for the path."""
    if script in ("results_files.py", "readme_block.py"):
        return
    hits = _results_literals(ast.parse((BENCH / script).read_text()))
    assert not hits, f"{script}: names a results_*.json at lines {hits}"
