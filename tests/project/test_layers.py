"""The house reads top-down: its folders are its layers.

Between the packages: plant/ (the vehicle) and controller/ (the guidance) are pure numerics;
fmu_src/ turns them into FMUs; cosim/ (the import package entry_cosim itself) is the master,
the studies and the CLI. A package imports only packages below it (PACKAGES); plant/ and
controller/ never import fmpy, pythonfmu or another FMI tool.

Inside cosim/ and fmu_src/ every module lives in a wing, a subpackage, and a wing imports
only wings below it or itself (WINGS: components < master < system < entry < studies < cli,
with errors.py under all; contract < native, python_fmus). plant/ and controller/ are flat
and keep a table of their modules' layers. No module imports another round a loop, and a
project module is imported at the top of the module that needs it, never inside a function
(a function-local import of a third-party library is allowed where a comment beside it says
what it saves at start-up)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

PACKAGES = {"plant": 0, "controller": 1, "fmu_src": 2, "cosim": 3}  # folder -> rank
WINGS = {  # folder -> {wing: rank}; "" is a module at the package's top
    "cosim": {"": 0, "components": 1, "master": 2, "system": 3, "entry": 4, "studies": 5,
              "cli": 6},
    "fmu_src": {"": 0, "contract": 0, "native": 1, "python_fmus": 1},
}
# fmu_src/progress.py: what both build wings report as they go (under them, like errors.py)
TOP_MODULES = {"cosim": {"__init__", "errors"}, "fmu_src": {"__init__", "progress"}}
FLAT_LAYERS = {
    "plant": {"flight": 2, "dynamics": 1,
              "parameters": 0, "geometry": 0, "sensors": 0, "actuator": 0},
    "controller": {
        "reference_design": 2,  # the offline design of the reference profile (not shipped)
        "computer": 2,  # one guidance step: sample() and step(), the specification of the FMUs
        "parameters": 2,  # the guidance parameters' one table of checks
        "modes": 1, "timing": 1,
        "bank_model": 0,  # the guidance's model of its bank actuator
        "guidance": 0, "observer": 0, "reference": 0, "lateral": 0},
}
NUMERICS_MAY_NOT_IMPORT = ("fmpy", "pythonfmu", "libcosimpy", "ecospy")
# the slave templates are run inside their FMU, where they import their bundle by name
NOT_IMPORTED_HERE = {"fmu_src/python_fmus/entry_plant.py", "fmu_src/python_fmus/drag_guidance.py"}


def _dotted(path: Path) -> list[str]:
    """The module path under entry_cosim of a file of the project, e.g.
    cosim/master/algorithm.py -> ['master', 'algorithm'], plant/flight.py -> ['plant', 'flight']."""
    rel = path.relative_to(ROOT).with_suffix("").parts
    parts = list(rel[1:]) if rel[0] == "cosim" else list(rel)
    return parts[:-1] if parts and parts[-1] == "__init__" else parts


def _exists(parts: list[str]) -> bool:
    base = ROOT / ("cosim" if not parts or parts[0] not in ("plant", "controller", "fmu_src")
                   else "")
    p = base.joinpath(*parts)
    return p.with_suffix(".py").is_file() or (p / "__init__.py").is_file()


def _imports(path: Path, text: str | None = None):
    """(project modules imported, as module paths under entry_cosim; third-party top-level
    names; function-local imports as (line, target, is project)) of the file at path."""
    tree = ast.parse(path.read_text() if text is None else text)
    here = _dotted(path)
    package = here if path.name == "__init__.py" else here[:-1]
    project, external, local = [], set(), []
    parents = {}
    for node in ast.walk(tree):
        for child in ast.iter_child_nodes(node):
            parents[child] = node

    def type_checking_only(node):
        while node in parents:
            node = parents[node]
            if isinstance(node, ast.If) and ast.unparse(node.test).endswith("TYPE_CHECKING"):
                return True
        return False

    def in_function(node):
        while node in parents:
            node = parents[node]
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                return True
        return False

    for node in ast.walk(tree):
        found = []
        if isinstance(node, ast.Import):
            for a in node.names:
                parts = a.name.split(".")
                found.append(parts[1:] if parts[0] == "entry_cosim" else ("ext", parts[0]))
        elif isinstance(node, ast.ImportFrom):
            module = node.module.split(".") if node.module else []
            if node.level == 0 and (not module or module[0] != "entry_cosim"):
                found.append(("ext", module[0]))
            else:
                base = (module[1:] if node.level == 0 else
                        package[:len(package) - (node.level - 1)] + module)
                for a in node.names:
                    found.append(base + [a.name] if _exists(base + [a.name]) else base)
        else:
            continue
        if type_checking_only(node):
            continue  # an annotation's name, never imported at run time
        for f in found:
            if isinstance(f, tuple):
                external.add(f[1])
            else:
                project.append(f)
            if in_function(node):
                local.append((node.lineno, f, not isinstance(f, tuple)))
    return project, external, local


def _place(parts: list[str]) -> tuple[str, str]:
    """(package folder, wing) of a module path under entry_cosim."""
    if parts and parts[0] in ("plant", "controller", "fmu_src"):
        folder, rest = parts[0], parts[1:]
    else:
        folder, rest = "cosim", parts
    if folder in WINGS:
        return folder, rest[0] if len(rest) > 1 else ""
    return folder, rest[0] if rest else ""


def _files(folder: str) -> list[Path]:
    return sorted(p for p in (ROOT / folder).rglob("*.py")
                  if "__pycache__" not in p.parts and p.name != "__main__.py")


ALL = [p for folder in PACKAGES for p in _files(folder)]


def _name(p: Path) -> str:
    return p.relative_to(ROOT).as_posix()


@pytest.mark.parametrize("folder", WINGS)
def test_every_module_lives_in_a_wing(folder):
    loose = [_name(p) for p in (ROOT / folder).glob("*.py")
             if p.stem not in TOP_MODULES[folder]]
    assert loose == [], f"modules of {folder}/ outside a wing: {loose}"
    wings = {p.parent.relative_to(ROOT / folder).parts[0] for p in _files(folder)
             if p.parent != ROOT / folder}
    assert wings <= set(WINGS[folder]), sorted(wings - set(WINGS[folder]))


@pytest.mark.parametrize("folder", FLAT_LAYERS)
def test_every_flat_module_has_a_layer(folder):
    assert {p.stem for p in _files(folder) if p.stem != "__init__"} <= set(FLAT_LAYERS[folder])


def test_imports_go_down_the_packages_and_wings():
    up = []
    for p in ALL:
        if _name(p) in NOT_IMPORTED_HERE:
            continue
        src_folder, src_wing = _place(_dotted(p))
        project, external, _ = _imports(p)
        for target in project:
            folder, wing = _place(target)
            if folder != src_folder:
                if PACKAGES[folder] >= PACKAGES[src_folder]:
                    up.append((_name(p), ".".join(target)))
            elif folder in WINGS:
                rank = WINGS[folder]
                if rank[wing] > rank[src_wing] or (
                        rank[wing] == rank[src_wing] and wing != src_wing and wing):
                    up.append((_name(p), ".".join(target)))
            elif src_wing and FLAT_LAYERS[folder][wing] > FLAT_LAYERS[folder][src_wing]:
                up.append((_name(p), ".".join(target)))
        if src_folder in ("plant", "controller"):
            up += [(_name(p), x) for x in sorted(external) if x in NUMERICS_MAY_NOT_IMPORT]
    assert up == [], f"imports that go up (or sideways between wings): {up}"


def test_no_module_imports_itself_round_a_loop():
    graph = {}
    for p in ALL:
        if _name(p) in NOT_IMPORTED_HERE:
            continue
        me = ".".join(_dotted(p))
        graph[me] = {".".join(t) for t in _imports(p)[0]} - {me}
    # a package's __init__ is imported on the way to any of its modules: not a dependency here

    def reach(start):
        seen, todo = set(), [start]
        while todo:
            for n in graph.get(todo.pop(), ()):
                if n not in seen:
                    seen.add(n)
                    todo.append(n)
        return seen

    cycles = sorted(m for m in graph if m in reach(m))
    assert cycles == [], f"modules on an import cycle: {cycles}"


def test_imports_wait_only_where_start_up_says_why():
    """Every import is at the top of its module (function-local ones once hid the layers),
    except where the comment beside it says what importing it at start-up would cost
    ("start-up: ...") or that the library is optional ("optional: ..."). A project module
    waits only in the CLI, for a command that needs Dask."""
    unexplained, project_elsewhere = [], []
    for p in ALL:
        if _name(p) in NOT_IMPORTED_HERE:
            continue
        lines = p.read_text().split("\n")
        for line, _target, is_project in _imports(p)[2]:
            where = f"{_name(p)}:{line}"
            text = lines[line - 1]
            if "# start-up:" not in text and "# optional:" not in text:
                unexplained.append(where)
            if is_project and not _name(p).startswith("cosim/cli/"):
                project_elsewhere.append(where)
    assert unexplained == [], f"local imports without a reason beside them: {unexplained}"
    assert project_elsewhere == [], f"project modules imported inside functions: {project_elsewhere}"


def test_the_import_scanner_sees_every_kind_of_import(tmp_path):
    """The rules above see what they guard: relative imports of a sibling, of a wing above,
    of another package, absolute entry_cosim imports, imports inside functions."""
    path = ROOT / "cosim" / "master" / "probe.py"  # never written: the text is given
    text = ("from . import schedules\nfrom ..system.mapping import Mapping\n"
            "def f():\n    from ..errors import ConfigurationError\n"
            "    from ...plant import flight\n    import entry_cosim.controller.guidance\n"
            "    import fmpy  # start-up: 0.1 s\n")
    project, external, local = _imports(path, text)
    assert [".".join(t) for t in project] == ["master.schedules", "system.mapping", "errors",
                                              "plant.flight", "controller.guidance"]
    assert external == {"fmpy"}
    assert [(line, is_project) for line, _, is_project in local] == [
        (4, True), (5, True), (6, True), (7, False)]
    assert [_place(t) for t in project] == [("cosim", "master"), ("cosim", "system"),
                                            ("cosim", ""), ("plant", "flight"),
                                            ("controller", "guidance")]


@pytest.mark.parametrize("init", sorted(_name(p) for p in ALL if p.name == "__init__.py"
                                        and p.parent.name not in ("plant", "controller")))
def test_package_inits_import_nothing(init):
    """Importing entry_cosim or one of its wings has no side effects: components are chosen
    by components.factory.open_component, not registered by importing their modules."""
    tree = ast.parse((ROOT / init).read_text())
    assert not [n for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom))]


def _private_imports(text: str) -> list[tuple[int, str]]:
    """(line, name) of every `from <project module> import _name` in a module's text."""
    out = []
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.ImportFrom) and (node.level > 0 or (
                node.module or "").startswith("entry_cosim")):
            out += [(node.lineno, a.name) for a in node.names
                    if a.name.startswith("_") and not a.name.startswith("__")]
    return out


def test_no_module_borrows_another_modules_privates():
    """A module uses what another offers (its public names), never its privates: the FMU
    classes once imported each other's _LOG_SINKS, _Inputs and loggers to reuse them by
    inheritance. The scanner sees the form it forbids."""
    assert _private_imports("from .fmi2 import _LOG_SINKS, FmuComponent\n"
                            "from entry_cosim.x import _y\nfrom fmpy import _z\n") == [
        (1, "_LOG_SINKS"), (2, "_y")]
    found = [f"{_name(p)}:{line} {name}" for p in ALL if _name(p) not in NOT_IMPORTED_HERE
             for line, name in _private_imports(p.read_text())]
    assert found == [], f"private names imported from another module: {found}"


def test_fmu_components_are_composed_not_inherited():
    """One FMU class, given its FMI version and its interface as parts: no class of the
    project derives from FmuComponent (a version or an interface as a subclass overriding
    most of it is what the parts replaced)."""
    derived = []
    for p in ALL:
        for node in ast.walk(ast.parse(p.read_text())):
            if isinstance(node, ast.ClassDef) and any(
                    ast.unparse(b).split(".")[-1] == "FmuComponent" for b in node.bases):
                derived.append(f"{_name(p)}:{node.lineno} {node.name}")
    assert derived == [], f"subclasses of FmuComponent: {derived}"
