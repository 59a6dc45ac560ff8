"""The command line, `entry-cosim` (main.py): build, run, mc, sweep, export-ssp, export-fmu, check,
reference. The top wing: it imports every wing below and nothing imports it."""
