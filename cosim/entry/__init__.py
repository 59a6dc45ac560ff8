"""The guided entry: the entry loop's system from a plant and a guidance (system.py), the
experiment (experiment.py) and its checks, flying it (fly.py), its summary, files and figures,
and the loop exported as one FMU. Imports system, master, components."""
