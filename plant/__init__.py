"""Mars entry plant: point-mass dynamics, exponential atmosphere, RK4 flight with events.

Pure numerics in SI units; nothing here imports an FMI library or does I/O.
"""

from .dynamics import Coefficients, aerodynamics, derivatives, drag_rate
from .flight import EntryFlight, Termination, rk4_step
from .geometry import EntryFrame
from .parameters import DEG, PlantParameters

__all__ = [
    "DEG", "Coefficients", "EntryFlight", "EntryFrame", "PlantParameters", "Termination",
    "aerodynamics", "derivatives", "drag_rate", "rk4_step",
]
