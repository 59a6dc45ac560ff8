"""What a process keeps open between the runs it flies (a Dask worker, or this process
with workers=0): one Master per system, one floor flyer per system, each keyed by what
makes two experiments' systems differ and reset between runs."""

from __future__ import annotations

from ..entry import experiment as ex
from ..entry import fly as flight
from ..entry.summary import TARGET_ALTITUDE, TARGET_DOWNRANGE, reference
from ..errors import EntryCosimError
from .campaign.store import one_line
from .floor import FLOOR_COLUMNS, SystemFloorFlyer, floor_row
from ..system.mapping import TABLES
from ..entry.system import describe

# [m] the guidance's h_s unless set: the contract's start value
DEFAULT_SCALE_HEIGHT = float(next(v.start for v in TABLES["controller"]
                                  if v.name == "scale_height"))

_MASTERS: dict = {}  # per process: system_key(exp) -> open Master
_FLOORS: dict = {}  # per process: system_key(exp) -> open floor flyer


def system_key(exp: ex.EntryExperiment) -> tuple:
    """What makes two experiments' systems differ: the FMU (or SSP) files, the mappings,
    the Model Exchange solver and the plant's interface (parameters are set at each run)."""
    return (str(exp.fmu_path("plant")), str(exp.fmu_path("controller")), exp.ssp is not None,
            repr(exp.plant_mapping), repr(exp.controller_mapping), repr(exp.solver()),
            exp.plant_interface)


def master_for(exp: ex.EntryExperiment, key: tuple | None = None):
    """The open Master of the experiment's system (opened at its first run); key: its
    system_key(exp), when the caller has it."""
    key = system_key(exp) if key is None else key
    master = _MASTERS.get(key)
    if master is None:
        master = flight.open_master(exp)
        _MASTERS[key] = master
    return master


def floor_of(exp: ex.EntryExperiment, key: tuple | None = None) -> dict:
    """The floor columns of this draw (its plant parameters), flown with the same plant;
    key: system_key(exp), when the caller has it."""
    # the plant's wiring depends on both mappings
    key = system_key(exp) if key is None else key
    try:
        if key not in _FLOORS:
            _FLOORS[key] = _open_floor_flyer(exp)
        flyer = _FLOORS[key].use(exp)
        ctrl = exp.parameters()["controller"]
        return floor_row(flyer, exp.plant_parameters, TARGET_DOWNRANGE, TARGET_ALTITUDE,
                         reference().final_drag,
                         float(ctrl.get("scale_height", DEFAULT_SCALE_HEIGHT)))
    except EntryCosimError as err:
        return {k: "" for k in FLOOR_COLUMNS} | {
            "floor_reachable": one_line(f"failed: {err}")[:200]}


class _OwnedFloorFlyer(SystemFloorFlyer):
    """A SystemFloorFlyer that frees the system description's files (an SSP's) on close."""

    def __init__(self, system, exp):
        self.described = system
        super().__init__(system, exp)

    def close(self) -> None:
        try:
            super().close()
        finally:
            self.described.cleanup()


def _open_floor_flyer(exp: ex.EntryExperiment):
    """The floor flyer of the experiment's plant: its own, swapped through a mapping, or an
    SSP's (the flyer reads the system's names, units, stop and an SSP's bindings)."""

    system = describe(exp)
    if exp.ssp is None:
        # A loop's parameters are each draw's, which each flight sets (as open_master's)
        system.parameters = {}
    try:
        return _OwnedFloorFlyer(system, exp)
    except Exception:
        system.cleanup()
        raise



def close_all() -> None:
    """Close every master and floor flyer this process holds, and forget them."""
    for master in list(_MASTERS.values()):
        try:
            flight.close_master(master)
        except Exception:
            pass
    _MASTERS.clear()
    for flyer in list(_FLOORS.values()):
        try:
            flyer.close()
        except Exception:
            pass
    _FLOORS.clear()


__all__ = ["DEFAULT_SCALE_HEIGHT", "close_all", "floor_of", "master_for", "system_key"]
