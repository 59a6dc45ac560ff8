"""Drag-tracking guidance: the ISS guidance law, the high-gain observer, the reference profile,
and the guidance computer that samples them (computer.py) with its parameter table
(parameters.py).

Pure numerics in SI units; nothing here imports an FMI library. `reference_design` (which
imports the plant) is the offline generator of the reference table and is not shipped in
the guidance FMU.
"""

from .computer import GuidanceComputer, GuidanceInputs, GuidanceOutputs, GuidanceSettings
from .guidance import (Command, GuidanceGains, GuidanceModel, drag_dynamics, drag_rate_model,
                       guidance_law, window_mean_to_now)
from .observer import (DISCRETIZATIONS, HighGainObserver, discretize, observer_matrices,
                       stability_limit)
from .reference import DATA_FILE, ReferenceProfile

__all__ = [
    "Command", "DATA_FILE", "DISCRETIZATIONS", "GuidanceComputer", "GuidanceGains",
    "GuidanceInputs", "GuidanceModel", "GuidanceOutputs", "GuidanceSettings", "HighGainObserver",
    "ReferenceProfile", "discretize", "drag_dynamics", "drag_rate_model", "guidance_law",
    "observer_matrices", "stability_limit", "window_mean_to_now",
]
