"""The distribution installs beside PyPI's unrelated `plant`, `controller` and `cosim`.

A fresh virtualenv gets this project installed non-editable (from a copy of the source
tree, so the checkout stays clean) together with those three packages; the README's main
job (`entry-cosim run`) then runs in a scratch folder, and a script that runs the same job
through entry_cosim.cli.main.run_cli lists every imported module: none may come from them.
Needs PyPI (pip's cache is reused); marked slow.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
THEIRS = ("plant", "controller", "cosim")  # PyPI packages whose names our folders carry

pytestmark = pytest.mark.slow

PROBE = r"""
import json, os, sys
import entry_cosim
from entry_cosim.cli.main import run_cli
code = run_cli(["run", "--out", "probe"])
theirs = sorted(n for n in sys.modules if n.split(".")[0] in THEIRS)
files = {n: getattr(sys.modules[n], "__file__", None) for n in sys.modules
         if n == "entry_cosim" or n.startswith("entry_cosim.")}
print(json.dumps({"code": code, "theirs": theirs, "entry_cosim": entry_cosim.__file__,
                  "files": files}))
sys.stdout.flush()
os._exit(0)  # a process that loaded a pythonfmu FMU can abort in interpreter shutdown
"""


def _source_copy(dst: Path) -> Path:
    """The tracked files of the project, without build/, results/ or egg-info."""
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True)
    if files.returncode == 0 and files.stdout.strip():
        for name in files.stdout.splitlines():
            src = ROOT / name
            if src.is_file():
                (dst / name).parent.mkdir(parents=True, exist_ok=True)
                shutil.copy2(src, dst / name)
    else:  # not a git checkout: copy what a source distribution would hold
        shutil.copytree(ROOT, dst, dirs_exist_ok=True, ignore=shutil.ignore_patterns(
            ".git", "build", "results", "*.egg-info", "__pycache__", ".pytest_cache"))
    return dst


def test_installs_beside_pypi_plant_controller_and_cosim(tmp_path):
    env_dir = tmp_path / "venv"
    venv.create(env_dir, with_pip=True)
    py = env_dir / "bin" / "python"
    src = _source_copy(tmp_path / "src")
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME")}
    env["PATH"] = f"{env_dir / 'bin'}{os.pathsep}{env['PATH']}"
    env["MPLBACKEND"] = "Agg"
    pip = subprocess.run([str(py), "-m", "pip", "install", "--quiet", str(src), *THEIRS],
                         capture_output=True, text=True, env=env, cwd=tmp_path, timeout=1500)
    assert pip.returncode == 0, pip.stderr[-3000:]

    # their packages really are there, under the names our folders carry
    where = subprocess.run(
        [str(py), "-c", "import importlib.util as u, json; print(json.dumps("
         f"{{n: u.find_spec(n).origin for n in {THEIRS!r}}}))"],
        capture_output=True, text=True, env=env, cwd=tmp_path, timeout=120)
    assert where.returncode == 0, where.stderr
    for name, origin in json.loads(where.stdout).items():
        assert "site-packages" in origin and f"{os.sep}{name}{os.sep}" in origin, origin

    # the README's main job, as a user types it, in a scratch folder
    scratch = tmp_path / "scratch"
    scratch.mkdir()
    job = subprocess.run([str(env_dir / "bin" / "entry-cosim"), "run"], capture_output=True,
                         text=True, env=env, cwd=scratch, timeout=900)
    assert job.returncode == 0, job.stderr[-3000:]
    summary = json.loads((scratch / "results" / "run" / "summary.json").read_text())
    assert summary["termination"] == "velocity-trigger"
    assert (scratch / "build" / "fmu" / "EntryPlant.fmu").is_file()

    # the same job through run_cli, then every module it imported
    probe = subprocess.run([str(py), "-c", f"THEIRS = {THEIRS!r}\n" + PROBE],
                           capture_output=True, text=True, env=env, cwd=scratch, timeout=900)
    assert probe.returncode == 0, probe.stderr[-3000:]
    seen = json.loads(probe.stdout.strip().splitlines()[-1])
    assert seen["code"] == 0
    assert seen["theirs"] == [], f"imported PyPI's packages: {seen['theirs']}"
    site = str(env_dir)
    assert seen["entry_cosim"].startswith(site) and str(ROOT) not in seen["entry_cosim"]
    assert all(f is None or f.startswith(site) for f in seen["files"].values()), seen["files"]
    assert {"entry_cosim.plant", "entry_cosim.controller"} <= set(seen["files"])
    assert (scratch / "probe" / "summary.json").is_file()
