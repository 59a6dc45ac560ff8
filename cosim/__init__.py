"""entry-cosim: Mars-entry drag-tracking guidance as FMI co-simulation components.

The import package: entry_cosim (the master, studies, interoperability; the cosim/ folder),
entry_cosim.plant and entry_cosim.controller (pure numerics), entry_cosim.fmu_src (the FMUs).
"""
