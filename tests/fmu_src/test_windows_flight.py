"""The Windows binaries flown: the C masters of examples/c_importer (fly_loop.c for FMI 2.0,
fly_loop3.c for FMI 3.0), cross-built for Windows with zig (x86_64-windows-gnu), run under
wine and fly the dispersed loop (h = 0.1 s, density x1.1, C_D x0.9) on the native pair's
win64 / x86_64-windows DLLs, cross-built from the FMUs' own sources as `entry-cosim build`
builds them; the end state is the one the same masters, built for Linux, fly on the Linux
binaries. The Windows folders hold no Linux binary, so a flight can only be the DLLs'.

Measured (wine 8.0, zig 0.17.1's MinGW runtime against glibc): downrange 1.2e-10 m apart,
flight-path angle 1.2e-13 rad, the same step count and trigger. A first cross build compiles
zig's MinGW C runtime (about 2 minutes, cached afterwards), a first wine start makes its
prefix (about 10 s): slow.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import zipfile
from pathlib import Path

import pytest

from entry_cosim.fmu_src.native.binaries import PLATFORMS, compile_sources, compiler, cross_compiler
from entry_cosim.fmu_src.native.binaries import fmi_headers

ROOT = Path(__file__).resolve().parents[2]
C_IMPORTER = ROOT / "examples" / "c_importer"
WINE = shutil.which("wine") or shutil.which("wine64")
DISPERSED = ["0.1", "1.1", "0.9"]  # h, density factor, C_D factor

pytestmark = [
    pytest.mark.fmu, pytest.mark.slow,
    pytest.mark.skipif(WINE is None, reason="no wine (apt-get install wine64): the Windows "
                                            "binaries are not flown here"),
    pytest.mark.skipif(cross_compiler() is None, reason="needs the ziglang package (pip "
                                                        "install 'entry-cosim[platforms]')"),
]

CASES = {  # FMI version -> (the master's source, the Windows binaries folder)
    "2.0": ("fly_loop.c", "win64"),
    "3.0": ("fly_loop3.c", "x86_64-windows"),
}


def _unpack(fmu: Path, folder: Path) -> Path:
    with zipfile.ZipFile(fmu) as z:
        z.extractall(folder)
    return folder


def _windows_copy(fmu: Path, folder: Path, version: str) -> Path:
    """The FMU unpacked with its Windows DLL, cross-built from its own sources, in place of
    its Linux binary."""
    _unpack(fmu, folder)
    shutil.rmtree(folder / "binaries")
    plat = CASES[version][1]
    lib = folder / "binaries" / plat / f"{fmu.stem}.dll"
    lib.parent.mkdir(parents=True)
    sources = folder / "sources"
    compile_sources(sources, sorted(p.name for p in sources.glob("*.c")), lib,
                    target=PLATFORMS[version][plat])
    return folder


def _end_state(stdout: str) -> dict[str, float]:
    pairs = (line.split() for line in stdout.splitlines())
    return {k: float(v) for k, v in pairs if k != "platform"}


@pytest.fixture(scope="module")
def wine_env(tmp_path_factory):
    """wine with a prefix of its own (no user's ~/.wine touched), quiet."""
    return {**os.environ, "WINEPREFIX": str(tmp_path_factory.mktemp("wineprefix")),
            "WINEDEBUG": "-all"}


@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_windows_dlls_fly_the_dispersed_loop_as_the_linux_binaries(
        version, tmp_path, wine_env, native_plant_fmu, native_guidance_fmu, native_fmi3):
    plant, guidance = ((native_plant_fmu, native_guidance_fmu) if version == "2.0"
                       else (native_fmi3["plant"], native_fmi3["controller"]))
    source = C_IMPORTER / CASES[version][0]
    flags = ["-O2", "-std=c99", "-Wall", "-Werror", f"-I{fmi_headers()}", str(source)]

    linux_exe = tmp_path / "fly_linux"
    subprocess.run([compiler(), *flags, "-D_POSIX_C_SOURCE=200809L", "-o", str(linux_exe),
                    "-ldl", "-lm"], check=True, capture_output=True, text=True)
    linux = subprocess.run([str(linux_exe), str(_unpack(plant, tmp_path / "lp")),
                            str(_unpack(guidance, tmp_path / "lg")), *DISPERSED],
                           capture_output=True, text=True, timeout=120, check=True)

    win_exe = tmp_path / "fly_windows.exe"
    subprocess.run([*cross_compiler(), "-target", "x86_64-windows-gnu", *flags, "-o",
                    str(win_exe)], check=True, capture_output=True, text=True)
    wp = _windows_copy(plant, tmp_path / "wp", version)
    wg = _windows_copy(guidance, tmp_path / "wg", version)
    windows = subprocess.run([WINE, str(win_exe), str(wp), str(wg), *DISPERSED],
                             capture_output=True, text=True, timeout=600, env=wine_env)
    assert windows.returncode == 0, windows.stderr[-2000:]
    if version == "3.0":  # the master says which binaries folder it loaded
        assert "platform x86_64-windows" in windows.stdout
        assert "platform x86_64-linux" in linux.stdout

    a, b = _end_state(linux.stdout), _end_state(windows.stdout)
    assert a["flight_end"] == b["flight_end"] == 1 and a["steps"] == b["steps"] > 2000
    # two C runtimes' libm (glibc, MinGW/UCRT): measured 1.2e-10 m apart; allowed 1 um
    for key in ("downrange", "altitude", "crossrange", "speed", "t_state"):
        assert abs(a[key] - b[key]) <= 1e-6, (key, a[key], b[key])
    assert abs(a["gamma"] - b["gamma"]) <= 1e-12
