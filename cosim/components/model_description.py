"""The one reader of an FMU's modelDescription.xml: fmpy's parser (not validated here: the
contract check reports what validation finds), one error text naming the FMU, and a cache
keyed by the file's path, size and modification time, so that the factory, the contract
check, the SSP writer and the CLI read a file once however often they ask."""

from __future__ import annotations

import functools
from pathlib import Path

from fmpy import read_model_description

from ..errors import FmuLoadError

INTERFACES = {"coSimulation": "CoSimulation", "modelExchange": "ModelExchange",
              "scheduledExecution": "ScheduledExecution"}


def read(path: str | Path, name: str | None = None):
    """fmpy's ModelDescription of the FMU at path; FmuLoadError in one line (naming the
    component `name`, when given, and the file) when it is missing or unreadable."""
    path = Path(path)
    label = f"{name}: " if name else ""
    try:
        stat = path.stat()
    except OSError:
        raise FmuLoadError(f"{label}{path}: no such FMU") from None
    if not path.is_file():
        raise FmuLoadError(f"{label}{path}: no such FMU (not a file)")
    try:
        return _read(str(path.resolve()), stat.st_size, stat.st_mtime_ns)
    except Exception as exc:  # fmpy raises zipfile/xml/its own errors
        raise FmuLoadError(f"{label}{path}: not a readable FMU: {exc}") from None


@functools.lru_cache(maxsize=64)
def _read(path: str, _size: int, _mtime_ns: int):
    return read_model_description(path, validate=False)


def version_and_interfaces(path: str | Path) -> tuple[str | None, set[str]]:
    """(fmiVersion, the interfaces its modelDescription declares: CoSimulation,
    ModelExchange, ScheduledExecution), or (None, set()) when it cannot be read."""
    try:
        md = read(path)
    except FmuLoadError:
        return None, set()
    return md.fmiVersion, {label for attr, label in INTERFACES.items()
                           if getattr(md, attr, None) is not None}


__all__ = ["read", "version_and_interfaces"]
