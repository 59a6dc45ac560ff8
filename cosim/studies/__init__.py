"""Studies of many flights: Monte Carlo campaigns (campaign/), parameter sweeps (sweep/), the
physical floor of a draw (floor.py), and how they fly their tasks on Dask workers (engine.py,
worker_cache.py). Imports entry and below."""
