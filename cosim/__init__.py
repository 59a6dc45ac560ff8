"""entry-cosim: Mars-entry drag-tracking guidance as FMI co-simulation components.

The import package: entry_cosim (the master, studies, interoperability; the cosim/ folder),
entry_cosim.plant and entry_cosim.controller (pure numerics), entry_cosim.fmu_src (the FMUs).
"""

from . import component3  # noqa: E402,F401  registers FMI 3.0 support with FmuComponent
from . import component_me  # noqa: E402,F401  registers Model Exchange support with FmuComponent
