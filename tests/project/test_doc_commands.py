"""Every command in a code block of README.md and docs/*.md runs here, as the page gives it,
or carries a visible marker saying why it cannot: a page that drifts fails.

What is a command: each line of a ```bash (or sh, shell, bat) block, lines ending in a
backslash joined, comments aside (a block runs as one bash script, so its variables carry
from line to line); each `$ ` line of a ```text block, with the lines under it as the
output it shows; a ```python block as one script. A ```text block without `$ ` lines, and
toml or unnamed blocks, show files or usage, not commands.

The marker: a comment `# not run here: WHY` (bat: `REM not run here: WHY`) on a command's
line, or as the first line of a block for all of it; `# output not compared: WHY` on a `$`
line runs it (and checks its exit code) without comparing what it prints.

How a shown output is compared: its lines in order, each exactly (trailing blanks aside),
consecutive except where a line `...` stands for any number of lines; a line ending in
`...` matches any line that begins with the rest. A trailing annotation after three or more
blanks, `(... exit code N ...)` or `(... exit N ...)`, is the exit code the command must
return (0 otherwise) and is not part of the line.

Where each page's commands run: a scratch folder holding build/fmu (the session's FMUs:
the pythonfmu and native pairs, FMI 3.0, the supplier FMUs), links to examples/ and
benchmarks/, and results/; `entry-cosim` and `python` are this environment's. Long
commands run at a smaller size, by these rules (the page shows the full one):
`--runs N` with N > 3 runs 3, and a campaign without --workers or --scheduler runs in this
process (--workers 0); each comma-separated list of a sweep keeps its first two values;
`--update-docs` is dropped (a test must not rewrite the pages from a 3-run campaign); a
leading `pip install ... &&` is dropped (installing is tests/project/test_install.py's).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PAGES = ["README.md", *sorted(f"docs/{p.name}" for p in (ROOT / "docs").glob("*.md"))]
SHELL = {"bash", "sh", "shell", "bat"}
NOT_RUN = re.compile(r"(?:#|\bREM)\s*not run here:\s*(.+?)\s*$")
NOT_COMPARED = re.compile(r"#\s*output not compared:\s*(.+?)\s*$")
ANNOTATION = re.compile(r"\s{3,}\(([^()]*)\)\s*$")
EXIT = re.compile(r"\bexit(?: code)? (\d+)\b")
FENCE = re.compile(r"^```(\w*)[^\n]*\n(.*?)^```", re.S | re.M)


@dataclass
class Block:
    page: str
    line: int
    lang: str
    commands: list[str] = field(default_factory=list)  # to run (shell: one script)
    outputs: list[list[str] | None] = field(default_factory=list)  # text: shown output
    exits: list[int] = field(default_factory=list)
    not_run: list[tuple[str, str]] = field(default_factory=list)  # (command, why)

    @property
    def id(self) -> str:
        return f"{self.page}:{self.line}"


def _joined(body: str) -> list[str]:
    out, cur = [], ""
    for raw in body.splitlines():
        cur += raw.rstrip()
        if cur.endswith("\\"):
            cur = cur[:-1] + " "
            continue
        out.append(cur)
        cur = ""
    return out + ([cur] if cur else [])


def parse(page: str) -> list[Block]:
    text = (ROOT / page).read_text()
    found = []
    for m in FENCE.finditer(text):
        lang, body = m.group(1).lower(), m.group(2)
        block = Block(page, text[:m.start()].count("\n") + 1, lang)
        lines = _joined(body)
        head = next((x for x in lines if x.strip()), "")
        whole = NOT_RUN.search(head) if head.lstrip().startswith(("#", "REM")) else None
        if lang in SHELL:
            for x in lines:
                if not x.strip() or x.lstrip().startswith(("#", "REM")):
                    continue
                why = whole or NOT_RUN.search(x)
                if why:
                    block.not_run.append((x.strip(), why.group(1)))
                else:
                    block.commands.append(x)
        elif lang == "text" and any(x.startswith("$ ") for x in lines):
            for x in lines:
                if x.startswith("$ "):
                    cmd = x[2:]
                    why = whole or NOT_RUN.search(cmd)
                    if why:
                        block.not_run.append((cmd.strip(), why.group(1)))
                        block.outputs.append(None)  # its output lines are skipped below
                        block.commands.append(None)
                        continue
                    block.commands.append(cmd)
                    block.outputs.append(None if NOT_COMPARED.search(cmd) else [])
                elif block.outputs and block.outputs[-1] is not None:
                    block.outputs[-1].append(x)
            keep = [i for i, c in enumerate(block.commands) if c is not None]
            block.commands = [block.commands[i] for i in keep]
            block.outputs = [block.outputs[i] for i in keep]
            block.outputs, block.exits = zip(*[_expected(o) for o in block.outputs]) \
                if block.outputs else ((), ())
        elif lang == "python":
            if whole:
                block.not_run.append(("python block", whole.group(1)))
            else:
                block.commands.append(body)
        else:
            continue
        if block.commands or block.not_run:
            found.append(block)
    return found


def _expected(lines):
    """(the output lines without annotations, the exit code an annotation gives or 0)."""
    if lines is None:
        return None, 0
    code, out = 0, []
    for x in lines:
        m = ANNOTATION.search(x)
        if m:
            e = EXIT.search(m.group(1))
            code = int(e.group(1)) if e else code
            x = x[:m.start()]
        out.append(x.rstrip())
    while out and not out[-1]:
        out.pop()
    return out, code


def reduced(cmd: str) -> str:
    """The command at the test suite's size (the module docstring's rules)."""
    cmd = re.sub(r"^\s*pip install [^&]*&&\s*", "", cmd)
    cmd = re.sub(r"\s--update-docs\b", "", cmd)
    cmd = re.sub(r"--runs (\d+)", lambda m: f"--runs {min(int(m.group(1)), 3)}", cmd)
    if re.search(r"\bentry-cosim mc\b", cmd) and not re.search(r"--workers|--scheduler", cmd):
        cmd = re.sub(r"\bentry-cosim mc\b", "entry-cosim mc --workers 0", cmd)
    if re.search(r"\bentry-cosim sweep\b", cmd):
        cmd = re.sub(r"(--[\w-]+(?:\s+[\w.]+=)?\s*)([^\s,]+(?:,[^\s,]+){2,})",
                     lambda m: m.group(1) + ",".join(m.group(2).split(",")[:2]), cmd)
    return cmd


def matches(shown: list[str], got: list[str]) -> bool:
    """shown (with `...` gaps and `...` prefixes) in got, in order (the docstring's rule)."""
    def line_ok(s, g):
        return g.rstrip().startswith(s[:-3].rstrip()) if s.endswith("...") else s == g.rstrip()

    def at(i, j):  # shown[i:] matches got from j on
        if i == len(shown):
            return True
        if shown[i].strip() == "...":
            return any(at(i + 1, k) for k in range(j, len(got) + 1))
        return j < len(got) and line_ok(shown[i], got[j]) and at(i + 1, j + 1)

    if not shown:
        return True
    return any(at(0, j) for j in range(len(got)))


BLOCKS = [b for page in PAGES for b in parse(page)]


@pytest.fixture(scope="module")
def scratch(tmp_path_factory, fmu_dir, native_plant_fmu, native_guidance_fmu, native_fmi3,
            supplier, supplier3):
    """{page: its scratch folder} (made on first use; a page's blocks share it, in order)."""
    from build_suppliers import build_me_plant, build_me_plant3
    from entry_cosim.fmu_src.native.build import ensure_all_native

    ensure_all_native(fmu_dir)
    build_me_plant(fmu_dir)
    build_me_plant3(fmu_dir)
    folders = {}

    def get(page):
        if page not in folders:
            d = tmp_path_factory.mktemp(page.replace("/", "_").replace(".md", ""))
            shutil.copytree(fmu_dir, d / "build" / "fmu", ignore=shutil.ignore_patterns("*.tmp"))
            for name in ("examples", "benchmarks"):
                (d / name).symlink_to(ROOT / name)
            (d / "results").mkdir()
            folders[page] = d
        return folders[page]

    return get


def _env():
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env['PATH']}"
    env["MPLBACKEND"] = "Agg"
    env["COLUMNS"] = "200"
    return env


def _run(script: str, cwd: Path, python: bool = False) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-c", script] if python else ["bash", "-e", "-c", script]
    return subprocess.run(cmd, cwd=cwd, env=_env(), capture_output=True, text=True,
                          timeout=900)


@pytest.mark.slow
@pytest.mark.fmu
@pytest.mark.parametrize("block", [b for b in BLOCKS if b.commands], ids=lambda b: b.id)
def test_doc_block_runs_as_shown(block, scratch):
    cwd = scratch(block.page)
    if block.lang == "python":
        proc = _run(block.commands[0], cwd, python=True)
        assert proc.returncode == 0, f"{block.id}: {proc.stderr[-3000:]}"
        return
    if block.lang in SHELL:
        script = "\n".join(reduced(c) for c in block.commands)
        proc = _run(script, cwd)
        assert proc.returncode == 0, f"{block.id}:\n{script}\n{proc.stdout[-2000:]}" \
                                     f"{proc.stderr[-3000:]}"
        return
    for cmd, shown, code in zip(block.commands, block.outputs, block.exits):
        run_cmd = NOT_COMPARED.sub("", reduced(cmd)).rstrip()
        proc = _run(run_cmd + " 2>&1", cwd)
        assert proc.returncode == code, f"{block.id}: `{cmd}` exit {proc.returncode}, the " \
                                        f"page says {code}:\n{proc.stdout[-3000:]}"
        if shown is not None:
            got = proc.stdout.splitlines()
            assert matches(list(shown), got), (f"{block.id}: `{cmd}` printed\n"
                                               + "\n".join(got[:60]) + "\nthe page shows\n"
                                               + "\n".join(shown))


@pytest.mark.parametrize("block", [b for b in BLOCKS if b.not_run], ids=lambda b: b.id)
def test_a_command_not_run_says_why(block):
    for cmd, why in block.not_run:
        assert len(why.split()) >= 3, f"{block.id}: `{cmd}`: say why it is not run"


def test_the_runner_finds_commands_on_every_page_that_has_them():
    pages = {b.page for b in BLOCKS}
    assert {"README.md", "docs/own-fmu.md", "docs/interop.md", "docs/native.md",
            "docs/results.md", "docs/studies.md"} <= pages
    assert sum(len(b.commands) for b in BLOCKS) >= 30


def test_matching_rules():
    assert matches(["a", "...", "d"], ["x", "a", "b", "c", "d"])
    assert not matches(["a", "d"], ["a", "b", "d"])
    assert matches(["wrote x: then: ..."], ["wrote x: then: entry-cosim check"])
    assert _expected(["EntryPlantC.fmu 6 error(s)   (exit code 1)"]) == (
        ["EntryPlantC.fmu 6 error(s)"], 1)
    assert reduced("entry-cosim mc --runs 1000 --seed 0") == (
        "entry-cosim mc --workers 0 --runs 3 --seed 0")
    assert reduced("entry-cosim sweep --controller-period 0.1,0.2,0.4 --set a.b=1,2,3 "
                   "--set c.d=x,y") == (
        "entry-cosim sweep --controller-period 0.1,0.2 --set a.b=1,2 --set c.d=x,y")


def test_readme_campaign_times_are_the_benchmarks():
    """The README's times of a first 1000-run campaign are benchmarks/bench_native.py's, as
    committed in results_native.json (measured, not typed)."""
    import json

    t = json.loads((ROOT / "benchmarks" / "results_native.json").read_text())["campaign_s"]
    readme = " ".join((ROOT / "README.md").read_text().split())
    assert f"{t['native_2w']:.1f} s on 2 workers, {t['native_1w']:.1f} s on 1" in readme
    assert f"({t['python_2w']:.0f} s on 2 workers in the same benchmark" in readme


@pytest.mark.fmu
def test_the_plant_alone_rows_are_the_csv_the_command_writes(tmp_path, plant_fmu):
    """interop.md's `fmpy simulate` of the plant alone: its output is not printed but
    written to results/plant.csv; the rows the page shows are that file's, to their digits."""
    import numpy as np

    block = next(b for b in BLOCKS if b.page == "docs/interop.md" and any(
        "fmpy simulate" in c for c in b.commands))
    text = (ROOT / block.page).read_text().splitlines()[block.line:]
    rows = [x for x in text[:20] if re.match(r"^\s+\d+ \|", x)]
    assert len(rows) >= 4
    (tmp_path / "build" / "fmu").mkdir(parents=True)
    shutil.copy(plant_fmu, tmp_path / "build" / "fmu" / plant_fmu.name)
    (tmp_path / "results").mkdir()
    cmd = NOT_COMPARED.sub("", block.commands[0])
    proc = _run(cmd, tmp_path)
    assert proc.returncode == 0, proc.stderr
    csv = np.genfromtxt(tmp_path / "results" / "plant.csv", delimiter=",", names=True)
    for row in rows:
        cells = [c.split("(")[0].strip() for c in row.split("|")]
        t = float(cells[0])
        k = int(np.flatnonzero(csv["time"] == t)[0])
        for name, shown in zip(("altitude", "velocity", "downrange", "termination"), cells[1:]):
            digits = len(shown.replace(".", "").lstrip("0")) or 1
            assert float(f"{csv[name][k]:.{digits}g}") == float(shown), (t, name, shown)
