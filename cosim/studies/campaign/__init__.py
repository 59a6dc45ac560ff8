"""A Monte Carlo campaign: its configuration and dispersions, the runner, the store (runs.csv),
resuming, statistics (Table 3) and the analysis of its spread."""
