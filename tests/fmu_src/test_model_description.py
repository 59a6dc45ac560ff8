"""The one modelDescription writer (fmu_src/contract/model_description.py) writes, for every native and
supplier-style FMU, what these FMUs shipped before it existed: tests/fixtures/model_descriptions/ holds
those files (written by the former per-module writers of native.py and foreign.py). Compared
as canonical XML (C14N 2.0: attribute order and indentation aside), the GUID blanked (it is a
hash of the C sources, which change on their own). One file differs from what shipped, on
purpose: LinearTransformation-3.0.xml now defines the unit "s" of its `time` (fmpy validate
refused it before). DragGuidanceC-*.xml are the writer's since the guidance gained the
lateral logic's variables (docs/lateral.md)."""

from __future__ import annotations

import re
from pathlib import Path
from xml.etree import ElementTree as ET

import pytest

import build_suppliers as foreign
from entry_cosim.fmu_src.native import models as native, build as native_build

SHIPPED = Path(__file__).resolve().parents[1] / "fixtures" / "model_descriptions"
WRITERS = {
    **{f"{s.identifier}-{v}": (lambda s=s, v=v: native_build.model_description(s, v).decode())
       for s in (native.PLANT, native.GUIDANCE, native.LINEAR) for v in ("2.0", "3.0")},
    "SupplierEntryPlant": foreign.plant_model_description,
    "SupplierGuidance": foreign.guidance_model_description,
    "SupplierEntryPlant3": foreign.plant3_model_description,
    "SupplierMEPlant": foreign.me_plant_model_description,
    "SupplierMEPlant3": foreign.me_plant3_model_description,
}


def canonical(xml: str) -> str:
    text = ET.canonicalize(xml, strip_text=True)
    return re.sub(r'(guid|instantiationToken)="[^"]*"', r'\1=""', text)


def test_every_shipped_description_has_its_writer():
    assert sorted(p.stem for p in SHIPPED.glob("*.xml")) == sorted(WRITERS)


@pytest.mark.parametrize("name", sorted(WRITERS))
def test_the_writer_writes_what_shipped(name):
    assert canonical(WRITERS[name]()) == canonical((SHIPPED / f"{name}.xml").read_text())


def test_the_native_fmi2_descriptions_are_byte_identical_but_the_guid():
    """FMI 2.0 native descriptions: the same bytes (the 3.0 ones differ in the attribute
    order of `time` only, which the canonical comparison above leaves aside)."""
    for s in (native.PLANT, native.GUIDANCE, native.LINEAR):
        new = native_build.model_description(s, "2.0").decode()
        old = (SHIPPED / f"{s.identifier}-2.0.xml").read_text()
        blank = lambda t: re.sub(r'guid="[^"]*"', 'guid=""', t)  # noqa: E731
        assert blank(new) == blank(old), s.identifier


@pytest.mark.fmu
@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_linear_transformation_is_a_valid_fmu(tmp_path, version):
    """The smallest native FMU, both standards, through fmpy's validation (its FMI 3.0
    description once lacked the unit of `time`); the plant's and the guidance's are
    validated where they are built (test_platforms, test_native_*)."""
    import subprocess
    import sys

    fmu = native_build.build_native(native.LINEAR, tmp_path, version)
    proc = subprocess.run([sys.executable, "-m", "fmpy", "validate", str(fmu)], check=False,
                          capture_output=True, text=True)
    assert proc.returncode == 0 and "No problems found" in proc.stdout, proc.stdout
