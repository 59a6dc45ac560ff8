"""Can this machine load an FMU? Its binaries for this platform, by interface.

fmpy loads an FMI 2.0 binary from binaries/<platform>/ (linux64, win64, darwin64) and an
FMI 3.0 one from binaries/<arch>-<os>/ (x86_64-linux, ...): `fmpy.platform` and
`fmpy.platform_tuple`. require_platform() refuses, in one line, an FMU that offers neither
co-simulation nor model exchange with a binary there; which interfaces the master accepts
is checked apart from this (cosim/check.py, cosim/component.py).
"""

from __future__ import annotations

import zipfile
from pathlib import Path

from .errors import FmuLoadError

__all__ = ["loadable_interfaces", "require_platform"]


def loadable_interfaces(path: str | Path, md) -> list[str]:
    """The interfaces ('CS', 'ME') of the FMU that have a binary for this machine's platform,
    where fmpy loads it from (binaries/<platform>/ in FMI 2.0, binaries/<arch-os>/ in 3.0)."""
    from fmpy import platform, platform_tuple, sharedLibraryExtension  # noqa: PLC0415

    folder = platform_tuple if md.fmiVersion == "3.0" else platform
    try:
        with zipfile.ZipFile(path) as z:
            names = set(z.namelist())
    except (OSError, zipfile.BadZipFile):
        return []
    out = []
    for label, iface in (("CS", md.coSimulation), ("ME", md.modelExchange)):
        if iface is not None and (f"binaries/{folder}/{iface.modelIdentifier}"
                                  f"{sharedLibraryExtension}") in names:
            out.append(label)
    return out


def require_platform(path: str | Path, md) -> None:
    """FmuLoadError in one line unless the FMU offers co-simulation or model exchange with a
    binary for this machine's platform (which interfaces the master then accepts is
    checked apart from this)."""
    from fmpy import platform, platform_tuple  # noqa: PLC0415

    if loadable_interfaces(path, md):
        return
    here = platform_tuple if md.fmiVersion == "3.0" else platform
    try:
        with zipfile.ZipFile(path) as z:
            names = z.namelist()
    except (OSError, zipfile.BadZipFile):
        names = []
    folders = sorted({n.split("/")[1] for n in names
                      if n.startswith("binaries/") and n.count("/") >= 2 and n.split("/")[2]})
    sources = any(n.startswith("sources/") and n.endswith(".c") for n in names)
    raise FmuLoadError(
        f"{Path(path).name}: no co-simulation or model-exchange binary for this platform "
        f"(binaries/{here}/); it has binaries for: {', '.join(folders) or 'none'}"
        + ("; it ships C sources: compile them for this platform" if sources else ""))
