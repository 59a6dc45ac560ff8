"""open_component: the master's component for an FMU file, chosen from its modelDescription.

FMI 2.0 co-simulation: FmuComponent (cosim/components/fmi2.py); FMI 3.0 co-simulation:
Fmu3Component (cosim/components/fmi3.py); Model Exchange of either version, when the FMU has no
co-simulation or when interface="model-exchange" asks for it: FmuMEComponent
(cosim/components/model_exchange.py), which the master integrates with `solver`. Every caller (the entry
experiment, SSP systems, campaigns, sweeps, floor flights) opens FMUs through it, so each
takes either version and either interface, and loops mix them.
"""

from __future__ import annotations

from pathlib import Path

from .fmi2 import INTERFACES, FmuComponent
from .fmi3 import Fmu3Component
from . import model_description
from .model_description import version_and_interfaces
from .model_exchange import FmuMEComponent, SolverOptions
from .validity import require_functions
from ..errors import ConfigurationError, FmuLoadError

_WORDS = {"CoSimulation": "co-simulation", "ModelExchange": "model exchange",
          "ScheduledExecution": "scheduled execution"}
FLOWN = "co-simulation and model exchange"  # the interfaces this master flies
_WANTED = {"co-simulation": "CoSimulation", "model-exchange": "ModelExchange"}


def _interface_words(interfaces) -> str:
    return " and ".join(_WORDS[i] for i in sorted(interfaces)) or "neither"


def open_component(name: str, path: str | Path, unzip_dir: str | Path | None = None,
                   solver: SolverOptions | None = None,
                   interface: str = "auto") -> FmuComponent:
    """The component for the FMU at path, named `name` in the system.

    interface: "auto" (co-simulation where the FMU has it, else model exchange),
    "co-simulation" or "model-exchange" (FmuLoadError when the FMU lacks it; an FMU that
    offers neither, e.g. FMI 3.0 Scheduled Execution only, is refused naming what it offers). solver: how
    a Model Exchange FMU is integrated (default: component_me.DEFAULT_SOLVER); unzip_dir:
    an extracted copy of the FMU to use (kept at close)."""
    if interface not in INTERFACES:
        raise ConfigurationError(f"{name}: interface {interface!r}: must be one of "
                                 + ", ".join(INTERFACES))
    version, interfaces = version_and_interfaces(path)
    if interfaces and not interfaces & {"CoSimulation", "ModelExchange"}:
        raise FmuLoadError(f"{name}: {Path(path).name} offers {_interface_words(interfaces)} "
                           f"only; this master flies {FLOWN}")
    _require_functions(path)
    wanted = _WANTED.get(interface)
    if wanted is not None and interfaces and wanted not in interfaces:
        raise FmuLoadError(f"{name}: {Path(path)} has no {_interface_words({wanted})} "
                           f"interface (it has {_interface_words(interfaces)})")
    if wanted == "ModelExchange" or ("CoSimulation" not in interfaces
                                     and "ModelExchange" in interfaces):
        return FmuMEComponent(name, path, unzip_dir, solver)  # integrated by the master
    if version == "3.0":
        return Fmu3Component(name, path, unzip_dir)
    return FmuComponent(name, path, unzip_dir)


def _require_functions(path) -> None:
    """FmuLoadError naming the functions a binary lacks (components/validity.py), before fmpy
    would meet the first one missing in the middle of a run."""
    try:
        md = model_description.read(path)
    except FmuLoadError:
        return  # unreadable: the component's own loading says so
    require_functions(path, md)


__all__ = ["open_component"]
