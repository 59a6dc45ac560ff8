"""The native C FMUs (EntryPlantC, DragGuidanceC, LinearTransformation; FMI 2.0 and 3.0): their
definitions (models.py), their build (build.py), compilers and platforms (binaries.py) and the C
sources (csrc/)."""
