"""Units by name: an FMU whose unit attributes have no UnitDefinitions (as CasADi writes
them) is accepted as before, with one note naming the units read by name; `check` without a
mapping ends with the command that writes a draft."""

from __future__ import annotations

import re
import zipfile
from pathlib import Path

import pytest

from entry_cosim.cli.main import EXIT_FAILED, EXIT_OK, run_cli
from entry_cosim.entry import fly as flight
from entry_cosim.entry.experiment import EntryExperiment
from entry_cosim.system.contract import check_fmu
from entry_cosim.system.mapping import load_mapping

pytestmark = pytest.mark.fmu

MAPPING_FILE = Path(__file__).resolve().parents[2] / "examples" / "EntryPlantC.mapping.toml"


def _without_unit_definitions(src: Path, out: Path) -> Path:
    with zipfile.ZipFile(src) as z:
        files = {n: z.read(n) for n in z.namelist()}
    xml = files["modelDescription.xml"].decode()
    xml, n = re.subn(r"\s*<UnitDefinitions>.*?</UnitDefinitions>", "", xml, flags=re.S)
    assert n == 1
    files["modelDescription.xml"] = xml.encode()
    with zipfile.ZipFile(out, "w") as z:
        for name, data in files.items():
            z.writestr(name, data)
    return out


def test_units_without_definitions_are_read_by_name_with_one_note(native_plant_fmu, fmu_dir,
                                                                   tmp_path, capsys):
    bare = _without_unit_definitions(native_plant_fmu, tmp_path / "EntryPlantC.fmu")
    mapping = load_mapping(MAPPING_FILE, "plant")
    notes = [f for f in check_fmu(bare, "plant", mapping) if f.variable == "(units)"]
    assert len(notes) == 1 and notes[0].severity == "note"
    assert notes[0].message.startswith("no UnitDefinitions for kg, kg/m2, kg/m3, m, m/s, ")
    assert "read by name" in notes[0].message
    assert not [f for f in check_fmu(native_plant_fmu, "plant", mapping)
                if f.variable == "(units)"]  # defined: no note
    assert run_cli(["check", str(bare), "--role", "plant", "--mapping",
                    str(MAPPING_FILE)]) == EXIT_OK
    assert "note: (units): no UnitDefinitions" in capsys.readouterr().out
    # flown as before: the same end as the FMU with its definitions
    ends = [flight.run(EntryExperiment(fmu_dir=fmu_dir, fmus="native", plant_fmu=p,
                                       plant_mapping=MAPPING_FILE, comm_step=1.0)).summary
            for p in (native_plant_fmu, bare)]
    assert ends[0]["final_downrange_km"] == ends[1]["final_downrange_km"]


def test_check_without_a_mapping_ends_with_the_draft_command(supplier, capsys):
    assert run_cli(["check", str(supplier[0]), "--role", "plant"]) == EXIT_FAILED
    last = capsys.readouterr().out.strip().splitlines()[-1]
    assert last == (f"a draft mapping to start from: entry-cosim check {supplier[0]} --role "
                    "plant --suggest-mapping SupplierPlant.mapping.toml")
