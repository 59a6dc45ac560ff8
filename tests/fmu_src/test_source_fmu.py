"""Source FMUs: the native FMUs carry their C sources (FMI 3.0: sources/buildDescription.xml;
FMI 2.0: the <SourceFiles> list), and a binary rebuilt from them alone by another tool
(fmpy's CMake-based builder, which knows nothing of this project) flies the same loop."""

from __future__ import annotations

import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest

from entry_cosim.entry.experiment import EntryExperiment
from entry_cosim.entry.fly import run

pytestmark = [pytest.mark.fmu,
              pytest.mark.skipif(shutil.which("cmake") is None, reason="needs cmake")]
# fmpy's builder (fmpy.build) came with fmpy 0.3.26; the oldest versions allowed predate it
pytest.importorskip("fmpy.build", reason="rebuilding from sources needs fmpy >= 0.3.26")


def _rebuild(fmu: Path, out: Path) -> Path:
    """Unpack the FMU, delete its binaries, compile its sources with fmpy's builder, pack."""
    from fmpy.build import build_platform_binary

    unzip = out.with_suffix("")
    out.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(fmu) as z:
        z.extractall(unzip)
    shutil.rmtree(unzip / "binaries")
    build = out.parent / f"build_{out.stem}"
    build.mkdir(parents=True)
    build_platform_binary(unzip, build_dir=build)
    assert list((unzip / "binaries").rglob("*.so"))
    out.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
        for f in sorted(unzip.rglob("*")):
            if f.is_file():
                z.write(f, f.relative_to(unzip).as_posix())
    return out


@pytest.mark.slow
@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_binary_rebuilt_from_the_fmus_own_sources_flies_the_same_loop(
        version, tmp_path, native_plant_fmu, native_guidance_fmu, native_fmi3):
    fmus = ({"plant": native_plant_fmu, "controller": native_guidance_fmu} if version == "2.0"
            else native_fmi3)
    with zipfile.ZipFile(fmus["controller"]) as z:
        names = set(z.namelist())
    assert {"sources/model.c", "sources/model_vars.h", "sources/expm3.c",
            "sources/glue.h", "sources/instance.c"} <= names
    assert ("sources/buildDescription.xml" in names) == (version == "3.0")
    rebuilt = {role: _rebuild(path, tmp_path / role / path.name) for role, path in fmus.items()}
    kw = dict(fmus="native", plant_parameters={"density_factor": 1.1, "cd_factor": 0.9})
    ref = run(EntryExperiment(plant_fmu=fmus["plant"], controller_fmu=fmus["controller"], **kw))
    got = run(EntryExperiment(plant_fmu=rebuilt["plant"], controller_fmu=rebuilt["controller"],
                              **kw))
    assert got.summary["termination"] == "velocity-trigger"
    # Same sources, same compiler, another build system (-O2 vs CMake's Release -O3):
    # measured bit-identical; allowed 1e-12 of each column's peak.
    for name, x in ref.result.columns.items():
        y = got.result.columns[name]
        assert np.nanmax(np.abs(x - y)) <= 1e-12 * max(1e-300, np.nanmax(np.abs(x))), name
