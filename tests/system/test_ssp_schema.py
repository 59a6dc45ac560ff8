"""Every .ssd and .ssv the project writes is valid against the SSP 1.0 schemas shipped with
fmpy (validated here with lxml directly), and `run --ssp` reports a foreign file's schema
errors as warnings with line numbers (and still runs what it can)."""

from __future__ import annotations

import zipfile
from pathlib import Path

import pytest

lxml_etree = pytest.importorskip("lxml.etree")

from entry_cosim.cli.main import EXIT_OK, run_cli  # noqa: E402
from entry_cosim.system.mapping import parse_mapping, load_mapping  # noqa: E402
from entry_cosim.system.ssp import SSD_NAME, write_ssp  # noqa: E402
from entry_cosim.system.ssp_schema import schema_dir  # noqa: E402
from entry_cosim.entry.system import entry_loop_system  # noqa: E402
from tests.system.test_suppliers import GUIDANCE_MAP, PLANT_MAP  # noqa: E402
from tests.system.test_ssp import C_MAPPING  # noqa: E402

pytestmark = pytest.mark.fmu

XSD = {"SystemStructureDescription": "SystemStructureDescription.xsd",
       "ParameterSet": "SystemStructureParameterValues.xsd"}


def schema_errors(data: bytes) -> list[str]:
    doc = lxml_etree.fromstring(data)
    local = lxml_etree.QName(doc).localname
    schema = lxml_etree.XMLSchema(lxml_etree.parse(str(schema_dir() / XSD[local])))
    schema.validate(doc)
    return [f"{e.line}: {e.message}" for e in schema.error_log]


def archive_errors(ssp: Path) -> dict[str, list[str]]:
    out = {}
    with zipfile.ZipFile(ssp) as z:
        for name in z.namelist():
            if name.endswith((".ssd", ".ssv")):
                out[name] = schema_errors(z.read(name))
    return out


def test_every_ssp_we_write_is_schema_valid(tmp_path, plant_fmu, controller_fmu,
                                            native_plant_fmu, supplier):
    params = {"plant": {"density_factor": 1.1, "noise_seed": 3},
              "controller": {"drag_rate_source": "observer"}}
    m = load_mapping(PLANT_MAP)
    cond = parse_mapping({"role": "plant", "stop_when": "velocity <= 503", "variables": {
        k: v.name for k, v in m.variables.items() if k != "termination"}}, "cond")
    systems = {
        "own": entry_loop_system(plant_fmu, controller_fmu, parameters=params),
        "c_plant": entry_loop_system(native_plant_fmu, controller_fmu, load_mapping(C_MAPPING),
                                     parameters=params),
        "supplier": entry_loop_system(supplier[0], supplier[1], load_mapping(PLANT_MAP),
                                      load_mapping(GUIDANCE_MAP),
                                      parameters={"plant": {"density_factor": 1.1}}),
        "condition": entry_loop_system(supplier[0], controller_fmu, cond),
    }
    seen = 0
    for name, system in systems.items():
        for ssv in (False, True):
            path = write_ssp(system, tmp_path / f"{name}_{ssv}.ssp", parameters_in_ssv=ssv)
            found = archive_errors(path)
            assert SSD_NAME in found
            seen += len(found)
            assert all(v == [] for v in found.values()), (name, ssv, found)
    assert seen >= 8 + 3  # every .ssd, and the .ssv files of the bound parameters


def test_run_ssp_reports_schema_errors_of_a_foreign_file_as_warnings(tmp_path, plant_fmu,
                                                                     controller_fmu, capsys):
    """An SSD as an older writer made it (annotations under ssc:, which the schema refuses):
    read and flown all the same, its schema errors printed as warnings with their lines."""
    good = write_ssp(entry_loop_system(plant_fmu, controller_fmu), tmp_path / "good.ssp")
    with zipfile.ZipFile(good) as z:
        members = {n: z.read(n) for n in z.namelist()}
    text = members[SSD_NAME].decode()
    text = text.replace("<ssd:Annotations>", "<ssc:Annotations>").replace(
        "</ssd:Annotations>", "</ssc:Annotations>")
    members[SSD_NAME] = text.encode()
    line = next(i for i, s in enumerate(text.splitlines(), 1) if "<ssc:Annotations>" in s)
    old = tmp_path / "old.ssp"
    with zipfile.ZipFile(old, "w") as z:
        for n, data in members.items():
            z.writestr(n, data)
    assert run_cli(["run", "--ssp", str(old), "--comm-step", "1", "--out",
                    str(tmp_path / "out")]) == EXIT_OK
    err = capsys.readouterr().err
    assert f"warning: {SSD_NAME}:{line}: Element '{{http://ssp-standard.org/SSP1/" \
           "SystemStructureCommon}Annotations': This element is not expected" in err
