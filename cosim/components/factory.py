"""open_component: the master's component for an FMU file, chosen from its modelDescription.

Every FMU is an FmuComponent (cosim/components/fmu.py), its FMI version part (2.0 or 3.0) read
from the modelDescription; the interface part is chosen here: co-simulation
(cosim/components/co_simulation.py) where the FMU has it, or Model Exchange
(cosim/components/model_exchange.py, which the master integrates with `solver`) when the
FMU has no co-simulation or when interface="model-exchange" asks for it. Every caller (the entry
experiment, SSP systems, campaigns, sweeps, floor flights) opens FMUs through it, so each
takes either version and either interface, and loops mix them.
"""

from __future__ import annotations

from pathlib import Path

from . import model_description
from .co_simulation import CoSimulation
from .component import INTERFACES
from .fmu import FmuComponent
from .model_description import version_and_interfaces
from .model_exchange import ModelExchange, SolverOptions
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
    a Model Exchange FMU is integrated (default: model_exchange.DEFAULT_SOLVER); unzip_dir:
    an extracted copy of the FMU to use (kept at close)."""
    if interface not in INTERFACES:
        raise ConfigurationError(f"{name}: interface {interface!r}: must be one of "
                                 + ", ".join(INTERFACES))
    _version, interfaces = version_and_interfaces(path)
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
        interface_part = ModelExchange(solver)  # integrated by the master
    else:
        interface_part = CoSimulation()
    return FmuComponent(name, path, unzip_dir, interface_part)


def _require_functions(path) -> None:
    """FmuLoadError naming the functions a binary lacks (components/validity.py), before fmpy
    would meet the first one missing in the middle of a run."""
    try:
        md = model_description.read(path)
    except FmuLoadError:
        return  # unreadable: the component's own loading says so
    require_functions(path, md)


__all__ = ["open_component"]
