"""The house reads top-down: CLI -> studies -> system description -> master -> components.
Every import inside the package (module level and inside functions) goes to the same layer
or below, and no two modules import each other, directly or round a loop."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "cosim"

LAYERS = {
    "cli": 6, "cli_build": 6, "cli_fly": 6, "interop_cli": 6, "cli_options": 6, "cli_args": 6,
    "experiment": 5, "campaign": 5, "sweep": 5, "plots": 5, "monolithic": 5, "floor": 5,
    "analysis": 5, "campaign_store": 5,
    "libcosim_run": 5, "ecos_run": 5, "loop_fmu": 5,
    "system": 4, "loop": 4, "ssp": 4, "suggest": 4,
    "check": 3,
    "description": 2, "mapping": 2, "native_pair": 2,
    "master": 1, "fastloop": 1,
    "component": 0, "component3": 0, "component_me": 0, "errors": 0, "platforms": 0,
}


def imports(path: Path) -> set[str]:
    """Sibling modules of the package that this one imports ('from .x import', 'from . import x')."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level == 1:
            if node.module:
                out.add(node.module.split(".")[0])
            else:
                out.update(a.name for a in node.names)
    return {m for m in out if (PACKAGE / f"{m}.py").exists()}


def test_every_module_has_a_layer():
    mods = {p.stem for p in PACKAGE.glob("*.py") if p.stem != "__init__"}
    assert mods <= set(LAYERS), sorted(mods - set(LAYERS))


def test_imports_go_down_and_never_round():
    graph = {p.stem: imports(p) for p in PACKAGE.glob("*.py") if p.stem != "__init__"}
    up = [(a, b) for a, deps in graph.items() for b in deps if LAYERS[b] > LAYERS[a]]
    assert up == [], f"imports that go up a layer: {up}"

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
