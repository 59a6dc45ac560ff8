"""Compiling the native FMUs' binaries, for this machine and for every other platform, and
reading which platforms an FMU carries.

The local platform's binary is compiled by the system C compiler (`compiler()`), against the
FMI headers fmpy ships (`fmi_headers()`); the others by zig's C compiler (the `ziglang`
package: one compiler for Windows, macOS and Linux arm64, no SDK).
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path
import fmpy
import importlib.util


def fmi_headers() -> Path:

    return Path(fmpy.__file__).parent / "c-code"


def compiler() -> str:
    for cc in ("cc", "gcc", "clang"):
        if shutil.which(cc):
            return cc
    raise RuntimeError("no C compiler (cc, gcc or clang) on PATH: the native FMUs need one "
                       "(e.g. apt-get install gcc)")


COMPILE_FLAGS = ("-O2", "-std=c99", "-D_POSIX_C_SOURCE=200809L", "-ffp-contract=off", "-Wall",
                 "-Werror", "-shared", "-fPIC", "-fvisibility=hidden")

# Every platform the native FMUs carry a binary for: the folder under binaries/ (FMI 2.0 and
# FMI 3.0 names) -> the target of zig's C compiler. The local platform's binary is compiled
# by the system compiler (compiler()); the others by `python -m ziglang cc -target T`.
# The macOS targets name their oldest macOS (11.0: the first on Apple silicon; 10.15 for
# Intel), else zig would mark the libraries for the newest one.
PLATFORMS = {
    "2.0": {"linux64": "x86_64-linux-gnu", "win64": "x86_64-windows-gnu",
            "darwin64": "x86_64-macos.10.15"},
    "3.0": {"x86_64-linux": "x86_64-linux-gnu", "aarch64-linux": "aarch64-linux-gnu",
            "x86_64-windows": "x86_64-windows-gnu", "x86_64-darwin": "x86_64-macos.10.15",
            "aarch64-darwin": "aarch64-macos.11.0"},
}
CROSS_FLAGS = ("-g0", "-s")  # no debug information or local symbols in the libraries


def shared_library_suffix(platform: str) -> str:
    """.dll, .dylib or .so for a binaries/ folder name (FMI 2.0 or 3.0)."""
    if platform.startswith("win") or platform.endswith("windows"):
        return ".dll"
    return ".dylib" if "darwin" in platform else ".so"


def local_platform(fmi_version: str) -> str:
    """This machine's binaries/ folder for the FMI version (fmpy's names for it)."""

    return fmpy.platform if fmi_version == "2.0" else fmpy.platform_tuple


def cross_compiler() -> list[str] | None:
    """The command of zig's C compiler from the ziglang package, None if not installed."""

    if importlib.util.find_spec("ziglang") is None:
        return None
    return [sys.executable, "-m", "ziglang", "cc"]


NO_CROSS_COMPILER = ("no cross compiler (pip install 'entry-cosim[platforms]' for ziglang): "
                     "the native FMUs carry this platform's binary only")


def _run_compiler(cmd: list[str], out: Path) -> None:
    proc = subprocess.run(cmd, check=False, capture_output=True, text=True, cwd=out.parent)
    if proc.returncode != 0:
        raise RuntimeError(f"compiling {out.name} failed:\n{' '.join(cmd)}\n"
                           f"{proc.stdout}{proc.stderr}")


def compile_sources(sources_dir: Path, sources: list[str], out: Path, extra_flags=(),
                    target: str | None = None) -> None:
    """Compile the named .c files of sources_dir into the shared library out: with the system
    compiler, or with zig's for another platform (target, e.g. x86_64-windows-gnu)."""
    if target is None:
        head = [compiler()]
    else:
        zig = cross_compiler()
        if zig is None:
            raise RuntimeError(f"{out.name} for {target}: {NO_CROSS_COMPILER}")
        head = [*zig, "-target", target, *CROSS_FLAGS]
        if "macos" in target:  # the library's own name, not the path it was built at
            head.append(f"-Wl,-install_name,@rpath/{out.name}")
    cmd = [*head, *COMPILE_FLAGS, *extra_flags, f"-I{fmi_headers()}", f"-I{sources_dir}",
           *[str(sources_dir / s) for s in sources if s.endswith(".c")], "-o", str(out), "-lm"]
    _run_compiler(cmd, out)


def binary_platforms(path: str | Path) -> list[str]:
    """The binaries/ folders of the FMU at path, sorted."""
    with zipfile.ZipFile(path) as z:
        return sorted({n.split("/")[1] for n in z.namelist()
                       if n.startswith("binaries/") and n.count("/") == 2 and not n.endswith("/")})


__all__ = ["COMPILE_FLAGS", "NO_CROSS_COMPILER", "PLATFORMS", "binary_platforms",
           "compile_sources", "compiler", "cross_compiler", "fmi_headers", "local_platform",
           "shared_library_suffix"]
