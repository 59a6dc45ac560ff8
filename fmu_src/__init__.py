"""FMU sources: the pythonfmu slaves, their variable tables and the build."""
