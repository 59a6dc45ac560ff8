"""The master: a fixed-step co-simulation algorithm (algorithm.py) with its schedules, recorder and
stop comparisons, and the same exchange loop compiled to C (compiled.py, compiled_loop.c). It
knows components and connections, not what they model. Imports only components below it."""
