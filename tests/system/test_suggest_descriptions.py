"""Drafts that read the FMU's own words (system/suggest.py): a description naming a contract
variable outweighs a symbol guess from the name, and a conflict is said as one. The FMU is
SupplierPlant.fmu repacked with its angles named as another author might (theta the
longitude, phi the latitude: the paper's symbols the other way round); its binary works by
value reference, so it flies as it is."""

from __future__ import annotations

import re
import tomllib
import zipfile
from pathlib import Path

import pytest

from entry_cosim.entry import fly as flight
from entry_cosim.entry.experiment import EntryExperiment
from entry_cosim.system.suggest import described, render

pytestmark = pytest.mark.fmu


def _renamed(src: Path, out: Path, names: dict[str, tuple[str, str]]) -> Path:
    """src with variables renamed {old: (new name, new description)} in its XML."""
    with zipfile.ZipFile(src) as z:
        files = {n: z.read(n) for n in z.namelist()}
    xml = files["modelDescription.xml"].decode()
    for old, (new, text) in names.items():
        xml, n = re.subn(rf'name="{re.escape(old)}"( valueReference="\d+") description="[^"]*"',
                         rf'name="{new}"\1 description="{text}"', xml)
        assert n == 1, old
    files["modelDescription.xml"] = xml.encode()
    with zipfile.ZipFile(out, "w") as z:
        for n, data in files.items():
            z.writestr(n, data)
    return out


def test_a_description_outweighs_the_symbol_and_the_conflict_is_said(supplier, fmu_dir,
                                                                      tmp_path):
    fmu = _renamed(supplier[0], tmp_path / "ThetaPhiPlant.fmu",
                   {"lon": ("theta", "longitude"), "lat": ("phi", "latitude")})
    text, _ = render(fmu, "plant")
    lines = {ln.split(" = ")[0]: ln for ln in text.splitlines() if " = " in ln}
    assert lines["longitude"].startswith('longitude = "theta"')
    assert "conflict: name suggests latitude, description says longitude" in lines["longitude"]
    assert lines["latitude"].startswith('latitude = "phi"')
    assert "conflict: name suggests longitude, description says latitude" in lines["latitude"]
    # the draft flies as it is, and the plausibility check finds nothing to say
    draft = tomllib.loads(text)
    draft["source"] = "draft"
    run = flight.run(EntryExperiment(fmu_dir=fmu_dir, plant_fmu=fmu, plant_mapping=draft,
                                     stop_time=25.0))
    assert not [w for w in run.warnings if "plausibility" in w]


def test_names_and_descriptions_that_agree_say_no_conflict(supplier, tmp_path):
    """theta described as the latitude (the paper's symbols): matched by both, no conflict."""
    fmu = _renamed(supplier[0], tmp_path / "PaperSymbols.fmu",
                   {"lon": ("phi", "Longitude phi"), "lat": ("theta", "Latitude theta")})
    text, _ = render(fmu, "plant")
    assert 'longitude = "phi"' in text and 'latitude = "theta"' in text
    assert "conflict" not in text


class _Var:
    def __init__(self, description):
        self.description = description


@pytest.mark.parametrize("description, key", [
    ("Longitude", "longitude"), ("the latitude of the vehicle", "latitude"),
    ("Drag acceleration D as measured", "drag_accel"), ("Flight path angle", "flight_path_angle"),
    ("Time derivative of the drag acceleration", None), ("Atmospheric density factor", None),
    ("Bank angle command", "bank_angle"), (None, None),
])
def test_what_a_description_names(description, key):
    keys = ["longitude", "latitude", "drag_accel", "drag_accel_true", "flight_path_angle",
            "density", "density_factor", "bank_angle", "drag_rate"]
    assert described(_Var(description), keys) == key
