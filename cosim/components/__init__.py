"""Components: what the master sees of a simulator (the Component interface), FMUs through fmpy
(FMI 2.0 and 3.0, co-simulation and Model Exchange), the factory that picks one from a
modelDescription, platforms, and a constant source. The lowest wing: imports nothing of the
project but errors."""
