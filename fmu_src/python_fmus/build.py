"""Build EntryPlant.fmu and DragGuidance.fmu with pythonfmu.

For each FMU the build stages a folder with
  * the slave script, its @BUNDLE@ placeholder replaced by the bundle's package name;
  * the bundle package: the numerics package (plant/ or controller/, with its data files)
    plus fmu_src/contract/interface.py and fmu_src/python_fmus/support.py, under the name
    `<fmu>_<hash of its content>`, unique to the FMU and to the version of its code, because
    every pythonfmu FMU in a process shares one sys.modules;
then runs pythonfmu's builder and completes modelDescription.xml with what pythonfmu 0.7
does not write: units (UnitDefinitions and unit attributes), min and max values, a
DefaultExperiment (model_description.DEFAULT_EXPERIMENT, as the native FMUs'),
InitialUnknowns, and the output dependencies (plant outputs: none, i.e. no direct
feedthrough; guidance outputs: every input).

The builder imports the staged slave, so `build_all` runs it in a child process: the
process that builds never holds modules from a deleted staging folder.
"""

from __future__ import annotations

import hashlib
import shutil
import subprocess
import sys
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path
from xml.etree import ElementTree as ET

from .. import progress
from ..contract import interface
from ..contract.interface import UNITS
from ..contract.model_description import DEFAULT_EXPERIMENT, pretty, unit_definitions

ROOT = Path(__file__).resolve().parents[2]
HERE = Path(__file__).resolve().parent


@dataclass(frozen=True)
class FmuSpec:
    name: str  # model identifier and FMU file stem
    script: str  # slave template in fmu_src/
    package: str  # numerics package bundled with it
    exclude: tuple  # files of the package not shipped
    table: str  # name of its variable table in interface.py
    feedthrough: bool  # do its outputs depend directly on its inputs?


SPECS = (
    FmuSpec("EntryPlant", "entry_plant.py", "plant", (), "PLANT_VARIABLES", False),
    FmuSpec("DragGuidance", "drag_guidance.py", "controller", ("reference_design.py",),
            "GUIDANCE_VARIABLES", True),
)



def _bundle_files(spec: FmuSpec) -> list[tuple[Path, str]]:
    """(source file, path inside the bundle package) for everything the FMU ships."""
    pkg = ROOT / spec.package
    files = []
    for f in sorted(pkg.rglob("*")):
        rel = f.relative_to(pkg)
        if f.is_dir() or "__pycache__" in rel.parts or f.name in spec.exclude:
            continue
        if f.suffix in (".pyc",):
            continue
        files.append((f, rel.as_posix()))
    files += [(HERE.parent / "contract" / "interface.py", "interface.py"),
              (HERE / "support.py", "support.py")]
    return files


def bundle_name(spec: FmuSpec) -> str:
    """Package name of the FMU's numerics: model name plus a hash of everything shipped."""
    h = hashlib.sha256()
    for src, rel in _bundle_files(spec) + [(HERE / spec.script, spec.script)]:
        h.update(rel.encode())
        h.update(src.read_bytes())
    return f"{spec.name.lower()}_{h.hexdigest()[:10]}"


def _stage(spec: FmuSpec, stage: Path) -> Path:
    bundle = bundle_name(spec)
    for src, rel in _bundle_files(spec):
        dest = stage / bundle / rel
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(src, dest)
    script = stage / f"{bundle}_slave.py"
    text = (HERE / spec.script).read_text().replace("@BUNDLE@", bundle)
    script.write_text(text)
    return script


def _complete_model_description(xml: bytes, table, feedthrough: bool) -> bytes:
    root = ET.fromstring(xml)
    by_name = {v.name: v for v in table}
    units = unit_definitions({v.unit: UNITS[v.unit] for v in table
                              if v.kind == "Real" and v.unit})
    children = list(root)
    cosim_index = next(i for i, c in enumerate(children) if c.tag == "CoSimulation")
    root.insert(cosim_index + 1, units)
    if root.find("DefaultExperiment") is None:
        mv_index = list(root).index(root.find("ModelVariables"))
        root.insert(mv_index, ET.Element("DefaultExperiment", DEFAULT_EXPERIMENT))

    variables = root.find("ModelVariables")
    index_of, inputs = {}, []
    for i, sv in enumerate(variables, start=1):
        var = by_name[sv.get("name")]
        index_of[var.name] = i
        if var.causality == "input":
            inputs.append(i)
        if var.kind == "Real":
            real = sv.find("Real")
            if var.unit:
                real.set("unit", var.unit)
            if var.min is not None:
                real.set("min", repr(float(var.min)))
            if var.max is not None:
                real.set("max", repr(float(var.max)))

    structure = root.find("ModelStructure")
    outputs = structure.find("Outputs")
    deps = inputs if feedthrough else []
    for unknown in outputs:
        unknown.set("dependencies", " ".join(map(str, deps)))
        if deps:
            unknown.set("dependenciesKind", " ".join("dependent" for _ in deps))
    initial = ET.SubElement(structure, "InitialUnknowns")
    for unknown in outputs:
        ET.SubElement(initial, "Unknown", index=unknown.get("index"))
    return pretty(root)


def _rewrite_zip(path: Path, member: str, data: bytes) -> None:
    tmp = path.with_suffix(".tmp")
    with zipfile.ZipFile(path) as src, zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as dst:
        for info in src.infolist():
            dst.writestr(info, data if info.filename == member else src.read(info.filename))
    tmp.replace(path)


def build_one(spec: FmuSpec, out_dir: Path) -> Path:
    """Build one FMU into out_dir in this process (see build_all for the isolated way)."""
    from pythonfmu.builder import FmuBuilder  # start-up: only a build needs pythonfmu's builder

    table = getattr(interface, spec.table)
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f"stage_{spec.name}_") as tmp:
        script = _stage(spec, Path(tmp))
        built = Path(FmuBuilder.build_FMU(script, dest=out_dir,
                                          project_files=[script.parent / bundle_name(spec)]))
    target = out_dir / f"{spec.name}.fmu"
    if built != target:
        built.replace(target)
    with zipfile.ZipFile(target) as z:
        xml = z.read("modelDescription.xml")
    completed = _complete_model_description(xml, table, spec.feedthrough)
    _rewrite_zip(target, "modelDescription.xml", completed)
    return target


BUILT = "built:"  # the child's line for each FMU it has built


def build_all(out_dir: str | Path) -> list[Path]:
    """Build both FMUs into out_dir, in a child Python process; returns their paths. The
    child names each FMU as it finishes: one line of progress.py's report each (when a caller
    asked for one)."""
    out_dir = Path(out_dir).resolve()
    with tempfile.TemporaryFile("w+") as err:  # read after the child ends: no pipe to fill
        proc = subprocess.Popen(
            [sys.executable, "-u", "-m", "entry_cosim.fmu_src.python_fmus.build", str(out_dir)],
            cwd=ROOT, stdout=subprocess.PIPE, stderr=err, text=True)
        lines = []
        for spec in SPECS:
            with progress.step(f"{spec.name}.fmu (pythonfmu, FMI 2.0)"):
                while not (line := proc.stdout.readline()).startswith(BUILT):
                    lines.append(line)  # anything the builder itself prints
                    if not line:  # it failed: the step says so, the error below says why
                        proc.wait()
                        raise _failed(lines, err)
        lines += proc.stdout.readlines()
        if proc.wait() != 0:
            raise _failed(lines, err)
    return [out_dir / f"{s.name}.fmu" for s in SPECS]


def _failed(lines, err) -> RuntimeError:
    err.seek(0)
    return RuntimeError(f"FMU build failed:\n{''.join(lines)}\n{err.read()}")


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    out_dir = Path(argv[0] if argv else ROOT / "build" / "fmu")
    for spec in SPECS:
        print(BUILT, build_one(spec, out_dir), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
