"""Compatibility names: the system description and the entry loop moved.

SystemDescription, open_system, run_system, apply_aliases and settings_for live in
cosim/description.py; entry_loop_system in cosim/loop.py. This module only re-exports them
(it imports neither the experiment nor the studies).
"""

from __future__ import annotations

from .description import (Alias, StopCondition, SystemDescription, apply_aliases, open_system,
                          run_system, settings_for)
from .loop import entry_loop_system

__all__ = ["Alias", "StopCondition", "SystemDescription", "apply_aliases", "entry_loop_system",
           "open_system", "run_system", "settings_for"]
