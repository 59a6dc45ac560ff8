"""The pythonfmu FMUs (EntryPlant.fmu, DragGuidance.fmu): the slave templates, the plumbing they
ship with, and their build."""
