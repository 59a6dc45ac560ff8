"""The native FMUs' binaries for every platform (fmu_src/native/binaries.py PLATFORMS): each one's
file format and architecture read back with lief, and the functions it exports against the
FMI headers fmpy ships (parsed here, not listed); the Linux arm64 pair flown under
qemu-aarch64 by a C importer cross-compiled for arm64, against the x86-64 pair.

Windows and macOS binaries cannot run here: for them the format, the architecture, the
exports and the libraries they import (only the operating system's) are what is checked.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from entry_cosim.fmu_src.native.binaries import (PLATFORMS, cross_compiler, fmi_headers,
                                          local_platform, shared_library_suffix)
from entry_cosim.fmu_src.native.models import GUIDANCE, PLANT
from entry_cosim.fmu_src.native.build import build_native

lief = pytest.importorskip("lief")
lief.logging.disable()
pytestmark = pytest.mark.fmu
ROOT = Path(__file__).resolve().parents[2]
AARCH64_SYSROOT = Path("/usr/aarch64-linux-gnu")  # Debian's libc6-arm64-cross


def fmi2_functions() -> dict[str, set[str]]:
    """fmi2Functions.h's functions by section: common, ModelExchange, CoSimulation."""
    text = (fmi_headers() / "fmi2Functions.h").read_text()
    out, section = {"common": set(), "ModelExchange": set(), "CoSimulation": set()}, "common"
    for line in text.splitlines():
        if "Common Functions" in line:  # each heading comes twice: #defines, declarations
            section = "common"
        elif "Functions for FMI2 for Model Exchange" in line:
            section = "ModelExchange"
        elif "Functions for FMI2 for Co-Simulation" in line:
            section = "CoSimulation"
        m = re.match(r"\s*FMI2_Export\s+fmi2\w+TYPE\s+(fmi2\w+)\s*;", line)
        if m:
            out[section].add(m.group(1))
    return out


def fmi3_functions() -> set[str]:
    """Every function fmi3Functions.h declares (an FMI 3.0 importer such as fmusim looks up
    all of them, whatever interfaces the FMU declares)."""
    text = (fmi_headers() / "fmi3Functions.h").read_text()
    return set(re.findall(r"^\s*FMI3_Export\s+fmi3\w+TYPE\s+(fmi3\w+)\s*;", text, re.MULTILINE))


def required_functions(fmu: Path) -> set[str]:
    with zipfile.ZipFile(fmu) as z:
        xml = z.read("modelDescription.xml").decode()
    if 'fmiVersion="3.0"' in xml:
        return fmi3_functions()
    sections = fmi2_functions()
    need = set(sections["common"])
    for interface in ("CoSimulation", "ModelExchange"):
        if f"<{interface}" in xml:
            need |= sections[interface]
    return need


def exports(binary) -> set[str]:
    if isinstance(binary, lief.PE.Binary):
        return {e.name for e in binary.get_export().entries}
    names = {s.name for s in binary.exported_symbols}
    if isinstance(binary, lief.MachO.Binary):  # C symbols carry a leading underscore
        names = {n.removeprefix("_") for n in names}
    return names


def check_binary(path: Path, platform: str):
    """Format, architecture, kind (shared library) and imports of one binary."""
    binary = lief.parse(str(path))
    arm = platform.startswith("aarch64")
    if platform in ("win64", "x86_64-windows"):
        assert isinstance(binary, lief.PE.Binary), path
        assert binary.header.machine == lief.PE.Header.MACHINE_TYPES.AMD64
        assert binary.header.has_characteristic(lief.PE.Header.CHARACTERISTICS.DLL)
        # the C runtime of Windows 10 and later (UCRT) and KERNEL32: no MinGW DLL to ship
        for lib in (i.name.lower() for i in binary.imports):
            assert lib == "kernel32.dll" or lib.startswith("api-ms-win-crt-"), (path, lib)
    elif "darwin" in platform:
        assert isinstance(binary, lief.MachO.Binary), path
        assert binary.header.cpu_type == (lief.MachO.Header.CPU_TYPE.ARM64 if arm else
                                          lief.MachO.Header.CPU_TYPE.X86_64)
        assert binary.header.file_type == lief.MachO.Header.FILE_TYPE.DYLIB
        libs = [lib.name for lib in binary.libraries]
        assert libs[0] == f"@rpath/{path.name}", libs  # its own id, not the build folder
        assert libs[1:] == ["/usr/lib/libSystem.B.dylib"], libs
        minos = [list(c.minos) for c in binary.commands if isinstance(c, lief.MachO.BuildVersion)]
        assert minos and minos[0] <= [11, 0, 0], minos  # not only the newest macOS
    else:
        assert isinstance(binary, lief.ELF.Binary), path
        arch = lief.ELF.ARCH.AARCH64 if arm else lief.ELF.ARCH.X86_64
        assert binary.header.machine_type == arch
        assert binary.header.file_type == lief.ELF.Header.FILE_TYPE.DYN
        assert set(binary.libraries) <= {"libc.so.6", "libm.so.6"}, binary.libraries
    return binary


def binaries_of(fmu: Path, out: Path) -> dict[str, Path]:
    """{platform folder: extracted binary} of an FMU."""
    found = {}
    with zipfile.ZipFile(fmu) as z:
        for name in z.namelist():
            parts = name.split("/")
            if parts[0] == "binaries" and len(parts) == 3 and parts[2]:
                found[parts[1]] = Path(z.extract(name, out))
    return found


def test_the_headers_are_parsed():
    """The parsers find the functions the loop needs in the right sections (a changed header
    layout must fail here, not pass the export checks with empty lists)."""
    f2 = fmi2_functions()
    assert {"fmi2Instantiate", "fmi2GetReal", "fmi2Reset"} <= f2["common"]
    assert {"fmi2DoStep", "fmi2GetBooleanStatus"} <= f2["CoSimulation"]
    assert {"fmi2GetDerivatives", "fmi2NewDiscreteStates"} <= f2["ModelExchange"]
    assert not (f2["common"] & f2["CoSimulation"]) and not (f2["common"] & f2["ModelExchange"])
    f3 = fmi3_functions()
    assert {"fmi3InstantiateCoSimulation", "fmi3InstantiateModelExchange", "fmi3DoStep",
            "fmi3ActivateModelPartition", "fmi3GetFloat64"} <= f3


def test_local_binaries_export_the_fmi_api(tmp_path, native_plant_fmu, native_guidance_fmu,
                                           native_fmi3):
    """The binaries the system compiler builds (the ones every test flies)."""
    for fmu in (native_plant_fmu, native_guidance_fmu, *native_fmi3.values()):
        version = "3.0" if fmu.parent.name == "fmi3" else "2.0"
        found = binaries_of(fmu, tmp_path / fmu.parent.name / fmu.stem)
        assert set(found) == {local_platform(version)}, fmu
        for platform, lib in found.items():
            missing = required_functions(fmu) - exports(check_binary(lib, platform))
            assert not missing, (fmu, platform, sorted(missing))


needs_zig = pytest.mark.skipif(cross_compiler() is None,
                               reason="needs the ziglang package (pip install "
                                      "'entry-cosim[platforms]')")


@pytest.fixture(scope="module")
def all_platforms(tmp_path_factory):
    """The four native FMUs as `entry-cosim build` makes them: every platform's binary.
    A first cross build on a machine compiles zig's MinGW C runtime once (minutes; cached
    in zig's cache folder from then on)."""
    out = tmp_path_factory.mktemp("platforms")
    return {(spec.identifier, version): build_native(spec, out / version, version, "all")
            for spec in (PLANT, GUIDANCE) for version in ("2.0", "3.0")}


@pytest.mark.slow
@needs_zig
@pytest.mark.parametrize("version", ["2.0", "3.0"])
@pytest.mark.parametrize("identifier", ["EntryPlantC", "DragGuidanceC"])
def test_every_platform_binary_is_its_format_and_exports_the_api(all_platforms, identifier,
                                                                  version, tmp_path):
    fmu = all_platforms[(identifier, version)]
    found = binaries_of(fmu, tmp_path)
    assert set(found) == set(PLATFORMS[version]), sorted(found)
    need = required_functions(fmu)
    for platform, lib in found.items():
        assert lib.name == identifier + shared_library_suffix(platform)
        missing = need - exports(check_binary(lib, platform))
        assert not missing, (platform, sorted(missing))
    # still a valid FMU, and still a source FMU
    proc = subprocess.run([sys.executable, "-m", "fmpy", "validate", str(fmu)], check=False,
                          capture_output=True, text=True)
    assert proc.returncode == 0 and "No problems found" in proc.stdout, proc.stdout + proc.stderr
    with zipfile.ZipFile(fmu) as z:
        names = set(z.namelist())
        assert "sources/model.c" in names and "sources/model_vars.h" in names
        if version == "3.0":
            _check_build_description(z.read("sources/buildDescription.xml"), names)


def _check_build_description(xml: bytes, names: set[str]) -> None:
    """buildDescription.xml against fmpy's FMI 3.0 schema; every file it names is shipped."""
    import fmpy
    from lxml import etree

    schema = etree.XMLSchema(etree.parse(str(Path(fmpy.__file__).parent / "schema" / "fmi3"
                                             / "fmi3BuildDescription.xsd")))
    doc = etree.fromstring(xml)
    assert schema.validate(doc), schema.error_log
    for f in doc.iter("SourceFile"):
        assert f"sources/{f.get('name')}" in names


def _unpack(fmu: Path, folder: Path) -> Path:
    with zipfile.ZipFile(fmu) as z:
        z.extractall(folder)
    return folder


def _end_state(stdout: str) -> dict[str, float]:
    return {k: float(v) for k, v in (line.split() for line in stdout.splitlines())
            if k != "platform"}


@pytest.mark.slow
@needs_zig
@pytest.mark.skipif(shutil.which("qemu-aarch64") is None,
                    reason="needs qemu-aarch64 (apt-get install qemu-user) to run the Linux "
                           "arm64 binaries")
@pytest.mark.skipif(not (AARCH64_SYSROOT / "lib" / "ld-linux-aarch64.so.1").is_file(),
                    reason="needs an arm64 C library for qemu (apt-get install "
                           "libc6-arm64-cross)")
def test_linux_arm64_binaries_fly_the_loop_under_qemu(all_platforms, tmp_path):
    """fly_loop3.c, compiled for x86-64 by the system compiler and for arm64 by zig, flies
    the FMI 3.0 pair's x86_64-linux and aarch64-linux binaries: the same end state."""
    plant = _unpack(all_platforms[("EntryPlantC", "3.0")], tmp_path / "plant")
    guid = _unpack(all_platforms[("DragGuidanceC", "3.0")], tmp_path / "guidance")
    src = ROOT / "examples" / "c_importer" / "fly_loop3.c"
    flags = ["-O2", "-std=c99", "-D_POSIX_C_SOURCE=200809L", "-Wall", "-Werror",
             f"-I{fmi_headers()}", str(src), "-ldl"]
    x86, arm = tmp_path / "fly_loop3", tmp_path / "fly_loop3_aarch64"
    subprocess.run(["cc", *flags, "-o", str(x86)], check=True)
    subprocess.run([*cross_compiler(), "-target", "aarch64-linux-gnu", *flags, "-o", str(arm)],
                   check=True, capture_output=True)
    args = [str(plant), str(guid), "0.1", "1.1", "0.9"]  # the dispersed case
    native = subprocess.run([str(x86), *args], capture_output=True, text=True, check=True)
    emulated = subprocess.run(["qemu-aarch64", "-L", str(AARCH64_SYSROOT), str(arm), *args],
                              capture_output=True, text=True, check=True)
    assert "platform aarch64-linux" in emulated.stdout and "platform x86_64-linux" in native.stdout
    a, b = _end_state(native.stdout), _end_state(emulated.stdout)
    assert a["flight_end"] == b["flight_end"] == 1 and a["steps"] == b["steps"]
    assert 500 < a["speed"] <= 503.0 + 1e-9
    # -ffp-contract=off keeps arm64 from fusing multiply-adds: measured bit-identical (glibc's
    # libm is the same code on both); allowed 1 um and 1e-12 rad for another libm.
    for key in ("downrange", "altitude", "crossrange", "t_state", "speed"):
        assert abs(a[key] - b[key]) <= 1e-6, (key, a[key], b[key])
    assert abs(a["gamma"] - b["gamma"]) <= 1e-12


def test_build_without_a_cross_compiler_says_so_in_one_line(tmp_path, monkeypatch, capsys):
    """`entry-cosim build` where ziglang is missing: one line, this machine's binaries only."""
    from entry_cosim.cli import main as cli
    from entry_cosim.entry import system as loop
    from entry_cosim.fmu_src.native import binaries

    monkeypatch.setattr(binaries, "cross_compiler", lambda: None)
    # the pythonfmu pair is built as ever (the session's fixtures cover it): not rebuilt here
    monkeypatch.setattr(loop, "ensure_fmus", lambda out, force=False: [])
    assert cli.run_cli(["build", "--out", str(tmp_path)]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no cross compiler" in err[0] and "ziglang" in err[0], err
    for version, folder in (("2.0", tmp_path), ("3.0", tmp_path / "fmi3")):
        fmus = sorted(folder.glob("*.fmu"))
        assert [f.name for f in fmus] == ["DragGuidanceC.fmu", "EntryPlantC.fmu"]
        for fmu in fmus:
            assert set(binaries_of(fmu, tmp_path / "x" / version / fmu.stem)) == {
                local_platform(version)}


def test_help_names_every_fmu_and_platform_the_build_makes(capsys, monkeypatch):
    from entry_cosim.cli import main as cli

    monkeypatch.setenv("COLUMNS", "1000")  # argparse wraps at hyphens too

    assert cli.run_cli(["--help"]) == 0
    top = " ".join(capsys.readouterr().out.split())
    assert "FMI 2.0 and 3.0" in top and "build the six FMUs" in top
    assert cli.run_cli(["build", "--help"]) == 0
    words = set(re.split(r"[\s,()]+", capsys.readouterr().out))
    for table in PLATFORMS.values():
        for platform in table:
            assert platform in words, platform
