"""The interface contract: the variable tables both kinds of FMU are made from (interface.py), the
one modelDescription.xml writer (model_description.py) and the generator of docs/interface.md
(docs.py). Pure data and text: imports nothing of the project."""
