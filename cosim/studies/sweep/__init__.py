"""Parameter sweeps: the grid runner and its figures."""
