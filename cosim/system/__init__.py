"""System descriptions: what a co-simulation is before it runs. Components, connections and their
transformations (description.py), mapping files (mapping.py), the interface contract's check and
resolver (contract.py), draft mappings (suggest.py), SSP files in and out (ssp.py), --set values
(assignments.py), and other masters that fly an SSP (libcosim.py, ecos.py). Imports master and
components."""
