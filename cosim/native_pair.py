"""The native pair: EntryPlantC and DragGuidanceC (C, no Python inside) in place of the
pythonfmu FMUs, chosen with `--fmus native` (EntryExperiment.fmus = "native").

DragGuidanceC has the contract's names. EntryPlantC is built like a third-party plant (bank
input in degrees, outputs with other names), so the entry loop takes it through its own
mapping (`fmu_src.native.native_mapping`), as any swapped FMU: the bank connection gets the
degrees' gain and the contract names of its outputs become aliases, so the results carry the
contract's column names (plant.velocity, plant.termination, ...) whichever pair flew.
"""

from __future__ import annotations

from pathlib import Path

FMU_SETS = ("python", "native")
NATIVE_PLANT = "EntryPlantC.fmu"
NATIVE_CONTROLLER = "DragGuidanceC.fmu"


def ensure_native_fmus(fmu_dir: str | Path, force: bool = False) -> list[Path]:
    """EntryPlantC.fmu and DragGuidanceC.fmu (FMI 2.0) in fmu_dir, FMI 3.0 in fmu_dir/fmi3,
    compiled when missing or stale."""
    from .fmu_src.native import ensure_all_native  # noqa: PLC0415

    return ensure_all_native(fmu_dir, force)[:2]


def plant_mapping_for(path):
    """native_mapping() if the FMU at path is EntryPlantC, else None."""
    from fmpy import read_model_description  # noqa: PLC0415

    from .fmu_src.native import native_mapping  # noqa: PLC0415

    try:
        name = read_model_description(str(path), validate=False).modelName
    except Exception:  # unreadable: the contract check says so
        return None
    return native_mapping() if name == "EntryPlantC" else None


__all__ = ["FMU_SETS", "ensure_native_fmus", "plant_mapping_for"]
