"""The README and docs/ against what they describe: the speed tables against the committed
benchmark results, every relative link and anchor, every figure listed with its command, and
the README's two commands as CI runs them."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
PAGES = [ROOT / "README.md", *sorted(DOCS.glob("*.md"))]


def _readme_block():
    path = ROOT / "benchmarks" / "readme_block.py"
    spec = importlib.util.spec_from_file_location("readme_block", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_speed_page_is_the_committed_measurements():
    """Every benchmark block of docs/ (speed.md; the Model Exchange ones also in native.md
    and own-fmu.md) is its results file rendered."""
    rb = _readme_block()
    for mark in rb.ALL_BLOCKS:
        page = rb.page(mark)
        text = page.read_text()
        m = re.search(rf"<!-- {re.escape(mark)} -->\n(.*?)<!-- /{re.escape(mark)} -->", text, re.S)
        assert m, f"docs/{page.name} has no {mark} block"
        assert m.group(1) == rb.render(mark), (
            f"docs/{page.name} {mark} differs from its results file: "
            "run python benchmarks/readme_block.py --from-results")


def test_lateral_page_is_the_committed_measurements():
    """docs/lateral.md's tables are their benchmarks' results files, rendered."""
    rb = _readme_block()
    text = rb.LATERAL.read_text()
    for mark in rb.LATERAL_BLOCKS:
        m = re.search(rf"<!-- {re.escape(mark)} -->\n(.*?)<!-- /{re.escape(mark)} -->", text, re.S)
        assert m, f"docs/lateral.md has no {mark} block"
        assert m.group(1) == rb.render(mark), (
            f"docs/lateral.md {mark} differs from its results file: "
            "run python benchmarks/readme_block.py --from-results")


def test_lateral_targets_follow_the_measurements():
    """The targets' verdicts are read from the numbers: a worse measurement says missed."""
    import json

    rb = _readme_block()
    out = json.loads((ROOT / "benchmarks" / "results_lateral_native.json").read_text())
    out["cases"]["told the actuator's limits"]["crossrange_std_km"] = 1.234
    assert "| crossrange std (km) | ≤ 1.0 | 1.09 | **1.23** (missed) |" in \
        rb.render_lateral_targets(out)


def test_speed_block_follows_its_results_file(tmp_path):
    """A changed measurement changes the rendered table (the renderer reads the number)."""
    import json

    rb = _readme_block()
    out = json.loads((ROOT / "benchmarks" / "results_campaign.json").read_text())
    out["wall_time_2_workers_s"] = 12.345
    assert "| 2 | 12.3 s |" in rb.render_campaign(out)
    me = json.loads((ROOT / "benchmarks" / "results_native_me.json").read_text())
    me["FMI 2.0, h=0.1"]["me_over_cs"] = 1.234
    assert "| **1.23** |" in rb.render_native_me_targets(me)
    page = tmp_path / "speed.md"
    page.write_text("a\n<!-- bench:campaign -->\nold\n<!-- /bench:campaign -->\nb\n")
    assert rb.update_doc("bench:campaign", "new\n", page)
    assert page.read_text() == "a\n<!-- bench:campaign -->\nnew\n<!-- /bench:campaign -->\nb\n"
    assert not rb.update_doc("bench:absent", "x\n", page)


def _slug(heading: str) -> str:
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def test_links_and_anchors_resolve():
    anchors = {}
    for page in PAGES:
        text = re.sub(r"```.*?```", "", page.read_text(), flags=re.S)
        anchors[page.resolve()] = {_slug(h) for h in re.findall(r"^#+ (.*)$", text, re.M)}
    broken = []
    for page in PAGES:
        for target in re.findall(r"\]\(([^)\s]+)\)", page.read_text()):
            if target.startswith(("http://", "https://")):
                continue
            path, _, frag = target.partition("#")
            dest = (page.parent / path).resolve() if path else page.resolve()
            if not dest.exists():
                broken.append(f"{page.name}: {target} (no such file)")
            elif frag and dest.suffix == ".md" and frag not in anchors[dest]:
                broken.append(f"{page.name}: {target} (no such heading)")
    assert not broken, broken


def test_every_figure_is_listed_with_its_command():
    listing = (DOCS / "figures.md").read_text()
    shown = "".join(p.read_text() for p in PAGES)
    for png in sorted((DOCS / "figures").rglob("*.png")):
        rel = png.relative_to(DOCS / "figures")
        folder = rel.parent.as_posix()
        assert f"figures/{rel.as_posix()}" in shown, f"{rel}: no page shows it"
        rows = [r for r in listing.splitlines() if r.startswith("|") and f"`{folder}/" in r]
        assert rows, f"{rel}: not in docs/figures.md"
        assert any(f"--out docs/figures/{folder}" in r for r in rows), (
            f"{rel}: docs/figures.md gives no command writing docs/figures/{folder}")


def test_readme_is_a_front_door_with_the_commands_ci_runs():
    readme = (ROOT / "README.md").read_text()
    assert len(readme.splitlines()) <= 250
    ci = (ROOT / ".ci" / "run").read_text()
    test_command = 'pip install -e ".[test]" && python -m pytest'
    # (the README's line may carry the docs runner's "# not run here: ..." after it)
    assert test_command in ci and re.search(rf"```bash\n{re.escape(test_command)}( +#[^\n]*)?\n```",
                                            readme)
    assert "```bash\npip install -e . && entry-cosim run --plot\n```" in readme
