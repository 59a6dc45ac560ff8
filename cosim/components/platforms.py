"""Can this machine load an FMU? Its binaries for this platform, by interface.

fmpy loads an FMI 2.0 binary from binaries/<platform>/ (linux64, win64, darwin64) and an
FMI 3.0 one from binaries/<arch>-<os>/ (x86_64-linux, ...): `fmpy.platform` and
`fmpy.platform_tuple`. binary_problem() says why this machine cannot load the binaries an
FMU ships (none for this platform, or one that is not a shared library of this processor);
the command line checks it as it parses an FMU's path (cosim/cli/options.py). require_platform()
refuses, in one line, an FMU that offers neither co-simulation nor model exchange with a
binary there, or one binary_problem() finds; which interfaces the master accepts is checked
apart from this (cosim/system/contract.py, cosim/components/factory.py).
"""

from __future__ import annotations

import platform
import sys
import zipfile
from pathlib import Path

import fmpy

from ..errors import FmuLoadError

__all__ = ["binary_problem", "loadable_interfaces", "require_platform"]

# This machine's binary folders in an FMU (FMI 2.0, FMI 3.0) and its ELF machine number.
_PLATFORMS = {"x86_64": (("linux64", "x86_64-linux"), 62),
              "aarch64": (("aarch64-linux",), 183)}


def _binary_folders(names) -> list[str]:
    """The platform folders under binaries/ that hold a file."""
    return sorted({n.split("/")[1] for n in names
                   if n.startswith("binaries/") and n.count("/") >= 2 and n.split("/")[2]})


def binary_problem(path: str | Path) -> str | None:
    """Why this machine cannot load the FMU at path, or None: if it ships binaries, one for
    this platform, and that one a shared library of this machine (a source-only FMU, or a
    machine other than Linux on x86-64 or AArch64, is left to its loader)."""

    known = _PLATFORMS.get(platform.machine())
    if not sys.platform.startswith("linux") or known is None:
        return None
    folders, machine = known
    try:
        with zipfile.ZipFile(path) as z:
            names = z.namelist()
            binaries = _binary_folders(names)
            if not binaries:
                return None
            ours = [n for n in names if n.split("/")[:2] in (["binaries", f] for f in folders)
                    and n.endswith(".so")]
            if not ours:
                return (f"has binaries for {', '.join(binaries)} only, none for this machine "
                        f"({' or '.join(folders)})")
            for n in ours:
                with z.open(n) as fh:
                    head = fh.read(20)
                if head[:4] != b"\x7fELF" or len(head) < 20:
                    return f"its {n} is not a shared library"
                if int.from_bytes(head[18:20], "little") != machine:
                    return (f"its {n} is built for another processor than this machine's "
                            f"({platform.machine()})")
    except zipfile.BadZipFile as exc:
        return f"is not a readable zip archive ({exc})"
    return None


def loadable_interfaces(path: str | Path, md) -> list[str]:
    """The interfaces ('CS', 'ME') of the FMU that have a binary for this machine's platform,
    where fmpy loads it from (binaries/<platform>/ in FMI 2.0, binaries/<arch-os>/ in 3.0)."""
    folder = fmpy.platform_tuple if md.fmiVersion == "3.0" else fmpy.platform
    try:
        with zipfile.ZipFile(path) as z:
            names = set(z.namelist())
    except (OSError, zipfile.BadZipFile):
        return []
    out = []
    for label, iface in (("CS", md.coSimulation), ("ME", md.modelExchange)):
        if iface is not None and (f"binaries/{folder}/{iface.modelIdentifier}"
                                  f"{fmpy.sharedLibraryExtension}") in names:
            out.append(label)
    return out


def require_platform(path: str | Path, md) -> None:
    """FmuLoadError in one line unless the FMU offers co-simulation or model exchange with a
    binary for this machine's platform, and binary_problem() finds nothing (which interfaces
    the master then accepts is checked apart from this)."""
    if loadable_interfaces(path, md):
        problem = binary_problem(path)
        if problem is not None:
            raise FmuLoadError(f"{Path(path).name}: {problem}")
        return
    if md.coSimulation is None and md.modelExchange is None:
        offered = [w for w, x in (("scheduled execution", getattr(md, "scheduledExecution", None)),)
                   if x is not None]
        raise FmuLoadError(f"{Path(path).name}: offers {' and '.join(offered) or 'no interface'}"
                           " only; this master flies co-simulation and model exchange")
    here = fmpy.platform_tuple if md.fmiVersion == "3.0" else fmpy.platform
    try:
        with zipfile.ZipFile(path) as z:
            names = z.namelist()
    except (OSError, zipfile.BadZipFile):
        names = []
    folders = _binary_folders(names)
    sources = any(n.startswith("sources/") and n.endswith(".c") for n in names)
    raise FmuLoadError(
        f"{Path(path).name}: no co-simulation or model-exchange binary for this platform "
        f"(binaries/{here}/); it has binaries for: {', '.join(folders) or 'none'}"
        + ("; it ships C sources: compile them for this platform" if sources else ""))
