"""Components: what the master sees of a simulator (the Component interface), FMUs through fmpy
(one class, FmuComponent, given its FMI version part, 2.0 or 3.0, and its interface part,
co-simulation or Model Exchange), the factory that makes one from a modelDescription,
platforms, and a constant source. The lowest wing: imports nothing of the
project but errors."""
