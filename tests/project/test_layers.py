"""The house reads top-down, in each of its four packages and between them.

Between the packages: plant/ (the vehicle) and controller/ (the guidance) are pure numerics;
fmu_src/ turns them into FMUs; cosim/ (the top-level package, entry_cosim) is the master, the
studies and the CLI. A package imports only packages of PACKAGES below it: plant and
controller never import fmpy, pythonfmu, fmu_src or a cosim module; fmu_src never imports a
cosim module.

Inside a package: every import of a sibling module (module level and inside functions) goes
to the same layer of that package's table or below, and no two modules import each other,
directly or round a loop. Inside cosim/ the house reads CLI -> studies -> system description
-> master -> components."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

LAYERS = {  # cosim/
    "cli": 6, "cli_build": 6, "cli_fly": 6, "interop_cli": 6, "cli_options": 6, "cli_args": 6,
    "experiment": 5, "campaign": 5, "sweep": 5, "plots": 5, "monolithic": 5, "floor": 5,
    "sweep_plots": 5,
    "analysis": 5, "campaign_store": 5,
    "assignments": 5, "experiment_check": 5, "flight": 5, "flight_summary": 5, "outputs": 5,
    "campaign_config": 5, "campaign_resume": 5, "campaign_stats": 5, "dispersions": 5,
    "engine": 5, "worker_cache": 5,
    "libcosim_run": 5, "ecos_run": 5, "external": 5, "loop_fmu": 5,
    "loop": 4, "ssp": 4, "suggest": 4,
    "check": 3, "ssp_schema": 0,
    "description": 2, "mapping": 2, "native_pair": 2,
    "master": 1, "fastloop": 1,
    "recorder": 0, "schedules": 0, "comparisons": 0,
    "factory": 0, "component": 0, "component3": 0, "component_me": 0, "errors": 0, "platforms": 0,
}
PLANT_LAYERS = {
    "flight": 2,
    "dynamics": 1,
    "parameters": 0, "geometry": 0, "sensors": 0, "actuator": 0,
}
CONTROLLER_LAYERS = {
    "reference_design": 2,  # the offline design of the reference profile (not shipped)
    "computer": 2,  # one guidance step: sample() and step(), the specification of the FMUs
    "parameters": 2,  # the guidance parameters' one table of checks
    "modes": 1, "timing": 1,
    "guidance": 0, "observer": 0, "reference": 0, "lateral": 0,
}
FMU_SRC_LAYERS = {
    "entry_plant": 4, "drag_guidance": 4,  # the pythonfmu slaves (shipped)
    "native_build": 3, "foreign": 3, "build": 3, "docs": 3,  # build or document the FMUs
    "native": 2,  # the native FMUs' definitions
    "model_description": 1, "binaries": 1,  # modelDescription.xml; compiling for platforms
    "interface": 0, "support": 0,  # the variable tables; the slaves' plumbing
}
# package folder -> (its import name under entry_cosim, its rank, its layer table)
PACKAGES = {
    "plant": ("plant", 0, PLANT_LAYERS),
    "controller": ("controller", 1, CONTROLLER_LAYERS),
    "fmu_src": ("fmu_src", 2, FMU_SRC_LAYERS),
    "cosim": ("", 3, LAYERS),
}
SUBPACKAGES = {name for name, _, _ in PACKAGES.values() if name}
NUMERICS_MAY_NOT_IMPORT = ("fmpy", "pythonfmu", "libcosimpy", "ecospy")


def _classify(parts: list[str]) -> tuple[str, str]:
    """(package folder, its module) of a module path under entry_cosim, e.g.
    ['fmu_src', 'native'] -> ('fmu_src', 'native'), ['mapping'] -> ('cosim', 'mapping')."""
    if parts and parts[0] in SUBPACKAGES:
        folder = next(f for f, (name, _, _) in PACKAGES.items() if name == parts[0])
        return folder, parts[1] if len(parts) > 1 else ""
    return "cosim", parts[0] if parts else ""


def _imports(path: Path, folder: str) -> tuple[set[str], set[str], set[str]]:
    """(sibling modules, other packages of the project, third-party top-level modules) that the
    module at path imports, at module level or inside functions."""
    siblings, packages, external = set(), set(), set()
    here = [PACKAGES[folder][0]] if PACKAGES[folder][0] else []  # its path under entry_cosim
    targets = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names = [a.name.split(".") for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            module = node.module.split(".") if node.module else []
            if node.level == 0:
                names = [module]
            else:  # relative: from this package's place under entry_cosim
                base = here[:len(here) - (node.level - 1)] if node.level > 1 else here
                names = ([base + module] if module else
                         [base + [a.name] for a in node.names])
                names = [["entry_cosim", *n] for n in names]
        else:
            continue
        for n in names:
            if n[0] == "entry_cosim":
                targets.append(n[1:])
            else:
                external.add(n[0])
    for parts in targets:
        pkg, module = _classify(parts)
        if pkg != folder:
            packages.add(pkg)
        elif module and (path.parent / f"{module}.py").exists():
            siblings.add(module)
    return siblings, packages, external


def _modules(folder: str) -> list[Path]:
    return [p for p in sorted((ROOT / folder).glob("*.py")) if p.stem != "__init__"]


@pytest.mark.parametrize("folder", PACKAGES)
def test_every_module_has_a_layer(folder):
    table = PACKAGES[folder][2]
    mods = {p.stem for p in _modules(folder)}
    assert mods <= set(table), sorted(mods - set(table))


@pytest.mark.parametrize("folder", PACKAGES)
def test_imports_go_down_and_never_round(folder):
    table = PACKAGES[folder][2]
    graph = {p.stem: _imports(p, folder)[0] for p in _modules(folder)}
    up = [(a, b) for a, deps in graph.items() for b in deps if table[b] > table[a]]
    assert up == [], f"imports that go up a layer of {folder}/: {up}"

    def reach(start):
        seen, todo = set(), [start]
        while todo:
            for n in graph.get(todo.pop(), ()):
                if n not in seen:
                    seen.add(n)
                    todo.append(n)
        return seen

    cycles = sorted(m for m in graph if m in reach(m))
    assert cycles == [], f"modules of {folder}/ on an import cycle: {cycles}"


@pytest.mark.parametrize("folder", PACKAGES)
def test_packages_import_only_packages_below(folder):
    rank = PACKAGES[folder][1]
    up = []
    for p in [*_modules(folder), ROOT / folder / "__init__.py"]:
        _, packages, external = _imports(p, folder)
        up += [(f"{folder}/{p.name}", other) for other in sorted(packages)
               if PACKAGES[other][1] >= rank]
        if folder in ("plant", "controller"):
            up += [(f"{folder}/{p.name}", x) for x in sorted(external)
                   if x in NUMERICS_MAY_NOT_IMPORT]
    assert up == [], f"imports of a package at or above {folder}/'s rank: {up}"


def test_the_import_scanner_sees_every_kind_of_import(tmp_path):
    """The rules above see what they guard: relative imports from entry_cosim (a cosim module
    or another package), absolute entry_cosim imports, imports inside functions."""
    src = tmp_path / "fmu_src"
    src.mkdir()
    (src / "interface.py").write_text("")
    mod = src / "m.py"
    mod.write_text("from . import interface\n"
                   "def f():\n    from ..mapping import Mapping\n"
                   "    from ..plant import flight\n    import entry_cosim.controller.guidance\n"
                   "    import fmpy\n")
    siblings, packages, external = _imports(mod, "fmu_src")
    assert siblings == {"interface"}
    assert packages == {"cosim", "plant", "controller"}
    assert external == {"fmpy"}


def test_the_package_init_imports_nothing():
    """Importing entry_cosim has no side effects: components are chosen by
    factory.open_component, not registered by importing their modules."""
    tree = ast.parse((ROOT / "cosim" / "__init__.py").read_text())
    assert not [n for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom))]
