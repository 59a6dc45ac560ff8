"""Every command with a table of bad inputs, each run as a user runs it (a subprocess):
exit code 2, exactly one line on stderr naming the culprit, no traceback, nothing written.

Classes: option types and ranges, --set, files read (missing, a folder, not UTF-8, not TOML,
not a zip, an FMU without or with a broken modelDescription.xml, a binary for another
platform or not a shared library, an SSP without or with a broken SystemStructure.ssd),
paths written (a file where a folder goes, a folder where a file goes, a file among the
parents, a place that cannot be written), and what only a combination of options makes
wrong (too many communication steps, a sample period longer than the flight, an
unreachable scheduler). The cases run in two processes (one per core), a sample again each as its own
process; `python -m tests.cli.test_bad_input` prints the table of exit codes and messages.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import zipfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
MAP = ROOT / "examples" / "EntryPlantC.mapping.toml"
UNWRITABLE = "/sys/entry-cosim-test"  # EPERM even for root
N = ["--fmus", "native"]
RUN = ["run", "--fmu-dir", "{FMU}"] + N
MC = ["mc", "--runs", "2", "--workers", "0", "--no-plot", "--no-progress", "--no-floor",
      "--fmu-dir", "{FMU}"] + N
SWEEP = ["sweep", "--workers", "0", "--no-plot", "--no-progress", "--fmu-dir", "{FMU}"] + N
GOOD_C = "{FMU}/EntryPlantC.fmu"
CHECK = ["check", GOOD_C, "--role", "plant"]
SSP = ["export-ssp", "out.ssp", "--fmu-dir", "{FMU}"] + N
EFMU = ["export-fmu", "out.fmu", "--fmu-dir", "{FMU}"] + N

# (class, argv, exit code, text the one stderr line must hold). {F}: the bad files below,
# {FMU}: the test session's FMUs; afile and adir exist in the folder each case runs in.
CASES = [
    # -- option types and ranges
    ("option", RUN + ["--comm-step", "abc"], 2, "--comm-step: 'abc' is not a number"),
    ("option", RUN + ["--comm-step", "0"], 2, "--comm-step: 0: must be a communication step"),
    ("option", RUN + ["--comm-step", "-0.1"], 2, "--comm-step: -0.1"),
    ("option", RUN + ["--comm-step", "inf"], 2, "--comm-step: inf"),
    ("option", RUN + ["--comm-step", "nan"], 2, "--comm-step: nan"),
    ("option", RUN + ["--stop-time", "0"], 2, "--stop-time: 0: must be a stop time"),
    ("option", RUN + ["--stop-time", "-5"], 2, "--stop-time: -5"),
    ("option", RUN + ["--controller-period", "0"], 2, "--controller-period: 0"),
    ("option", RUN + ["--controller-period", "x"], 2, "--controller-period: 'x'"),
    ("option", RUN + ["--latency", "-1"], 2, "--latency: -1: must be a latency"),
    ("option", RUN + ["--jitter", "nan"], 2, "--jitter: nan"),
    ("option", RUN + ["--jitter-seed", "-1"], 2, "--jitter-seed: -1: must be a seed"),
    ("option", RUN + ["--jitter-seed", "1.5"], 2, "--jitter-seed: '1.5' is not a whole"),
    ("option", RUN + ["--scheme", "euler"], 2, "--scheme: invalid choice: 'euler'"),
    ("option", RUN + ["--drag-rate", "guess"], 2, "--drag-rate: invalid choice: 'guess'"),
    ("option", RUN + ["--fmus", "rust"], 2, "--fmus: invalid choice: 'rust'"),
    ("option", RUN + ["--bogus"], 2, "unrecognized arguments: --bogus"),
    ("option", ["fly"], 2, "invalid choice: 'fly'"),
    ("option", [], 2, "required: COMMAND"),
    ("option", MC + ["--runs", "abc"], 2, "--runs: 'abc' is not a whole number"),
    ("option", MC + ["--runs", "0"], 2, "--runs: 0: must be a number of runs >= 1"),
    ("option", MC + ["--runs", "2.5"], 2, "--runs: '2.5' is not a whole number"),
    ("option", MC + ["--seed", "-1"], 2, "--seed: -1: must be a seed >= 0"),
    ("option", MC + ["--workers", "-1"], 2, "--workers: -1"),
    ("option", MC + ["--workers", "100000"], 2, "--workers: 100000: must be a number of "
                                                "worker processes >= 0 and <= 256"),
    ("option", MC + ["--stop-time", "inf"], 2, "--stop-time: inf"),
    ("option", EFMU + ["--comm-step", "0"], 2, "--comm-step: 0"),
    ("option", ["check", GOOD_C, "--role", "rover"], 2, "--role: invalid choice: 'rover'"),
    ("option", ["check", GOOD_C], 2, "required: --role"),
    ("option", SWEEP + ["--comm-step", "0.1,x"], 2, "sweep axis comm_step: 'x' is not a number"),
    ("option", SWEEP + ["--comm-step", "0.1,,0.2"], 2, "must be a comma-separated list"),
    ("option", SWEEP + ["--comm-step", "0.1,0.1"], 2, "a value is repeated"),
    ("option", SWEEP + ["--jitter-seed", "1.5"], 2, "jitter_seed: '1.5' is not a whole number"),
    ("option", SWEEP + ["--scheme", "gauss-seidel,euler"], 2, "scheme"),
    ("option", SWEEP + ["--comm-step", "0,0.1"], 2, "comm_step = 0"),
    ("option", SWEEP + ["--workers", "-1"], 2, "--workers: -1"),
    ("option", SWEEP, 2, "give at least one axis"),
    # -- combinations: checked after parsing, before anything runs
    ("combination", RUN + ["--comm-step", "1e-300"], 2,
     "comm_step = 1e-300 s: a flight to the stop time 1000 s would take 1e+303 communication "
     "steps; at most 10,000,000"),
    ("combination", RUN + ["--stop-time", "1e300"], 2, "would take 1e+301 communication steps"),
    ("combination", MC + ["--comm-step", "1e-9"], 2, "would take 1e+12 communication steps"),
    ("combination", SWEEP + ["--comm-step", "0.1,1e-300"], 2, "communication steps"),
    ("combination", RUN + ["--controller-period", "1e300"], 2,
     "controller period T_c = 1e+300 s: longer than the stop time 1000 s"),
    ("combination", RUN + ["--controller-period", "0.15"], 2, "must be a whole multiple"),
    ("combination", RUN + ["--latency", "0.05"], 2, "latency L = 0.05 s"),
    ("combination", RUN + ["--controller-period", "0.2", "--jitter", "0.1"], 2,
     "must stay below half its sample period"),
    ("combination", MC + ["--retry-failed"], 2, "--retry-failed) continues a campaign"),
    ("combination", RUN + ["--plant-mapping", str(MAP)], 2, "--plant-mapping needs --plant"),
    ("combination", RUN + ["--ssp", "{F}/nossd.ssp", "--plant", GOOD_C], 2,
     "--ssp describes the whole system"),
    ("combination", MC + ["--scheduler", "tcp://127.0.0.1:9"], 2,
     "--scheduler tcp://127.0.0.1:9: cannot connect"),
    ("combination", MC + ["--scheduler", "tcp://nowhere"], 2, "expected tcp://HOST:PORT"),
    ("combination", SWEEP + ["--comm-step", "0.1,0.5", "--scheduler", "tcp://127.0.0.1:9"], 2,
     "--scheduler tcp://127.0.0.1:9: cannot connect"),
    # -- --set
    ("set", RUN + ["--set", "plant.mass"], 2, "expected COMPONENT.VARIABLE=VALUE"),
    ("set", RUN + ["--set", "rover.mass=1"], 2, "unknown component 'rover'"),
    ("set", RUN + ["--set", "plant.noise_seed=banana"], 2,
     "plant.noise_seed = 'banana': must be a whole number"),
    ("set", RUN + ["--set", "plant.noise_seed=1.5"], 2, "plant.noise_seed = 1.5: must be a whole"),
    ("set", RUN + ["--set", "plant.mass_factor=1", "--set", "plant.mass_factor=2"], 2,
     "--set plant.mass_factor: given twice"),
    ("set", RUN + ["--set", "plant.masss=1"], 2, "did you mean mass"),
    ("set", RUN + ["--set", "controller.range_update=maybe"], 2, "must be true or false"),
    ("set", RUN + ["--set", "plant.density_factor=inf"], 2, "density_factor"),
    ("set", RUN + ["--set", "plant.bank_rate_limit=-1"], 2,
     "plant.bank_rate_limit = -1.0: must be a finite number >= 0 (0: no limit)"),
    ("set", RUN[:-2] + ["--set", "plant.bank_acceleration_limit=inf"], 2,
     "plant.bank_acceleration_limit = inf: must be a finite number >= 0"),
    ("set", MC + ["--set", "plant.bank_rate_limit=nan"], 2, "plant.bank_rate_limit = nan"),
    ("set", RUN + ["--set", "controller.eps=small"], 2, "controller.eps = 'small': must be a "
                                                         "number"),
    ("set", MC + ["--set", "plant.mass_factor=1", "--set", "plant.mass_factor=1"], 2,
     "given twice"),
    ("set", MC + ["--set", "plant.mass_factor=1"], 2,
     "dispersion 'plant.mass_factor': also set with --set"),
    ("set", SWEEP + ["--set", "controller.eps"], 2, "expected COMPONENT.VARIABLE=V1,V2"),
    ("set", SSP + ["--set", "plant.x=1", "--set", "plant.x=2"], 2, "given twice"),
    ("set", SSP[:-2] + ["--set", "plant.noise_seed=banana"], 2, "plant.noise_seed = 'banana'"),
    ("set", EFMU + ["--set", "rover.x=1"], 2, "unknown component 'rover'"),
    ("set", EFMU + ["--set", "plant.noise_seed=banana"], 2, "plant.noise_seed"),
    # -- files read
    ("read", RUN + ["--plant", "{F}/missing.fmu"], 2, "--plant: {F}/missing.fmu: no such file"),
    ("read", RUN + ["--plant", "{F}"], 2, "--plant: {F}: is a folder"),
    ("read", RUN + ["--plant", "{F}/text.fmu"], 2, "text.fmu: is not an FMU"),
    ("read", RUN + ["--plant", "{F}/nomd.fmu", "--plant-mapping", str(MAP)], 2,
     "nomd.fmu: not a readable FMU"),
    ("read", RUN + ["--plant", "{F}/badxml.fmu", "--plant-mapping", str(MAP)], 2,
     "badxml.fmu: not a readable FMU"),
    ("read", RUN + ["--plant", "{F}/notso.fmu", "--plant-mapping", str(MAP)], 2,
     "notso.fmu: its binaries/linux64/EntryPlantC.so is not a shared library"),
    ("read", RUN + ["--plant", "{F}/win.fmu", "--plant-mapping", str(MAP)], 2,
     "win.fmu: has binaries for win64 only"),
    ("read", RUN + ["--plant", "{F}/arm.fmu", "--plant-mapping", str(MAP)], 2,
     "arm.fmu: its binaries/linux64/EntryPlantC.so is built for another processor"),
    ("read", RUN + ["--controller", "{F}/text.fmu"], 2, "--controller: {F}/text.fmu"),
    ("read", RUN + ["--plant", GOOD_C, "--plant-mapping", "{F}/latin1.toml"], 2,
     "latin1.toml: is not UTF-8 text"),
    ("read", RUN + ["--plant", GOOD_C, "--plant-mapping", "{F}/broken.toml"], 2,
     "broken.toml: not valid TOML"),
    ("read", RUN + ["--plant", GOOD_C, "--plant-mapping", "{F}/missing.toml"], 2,
     "--plant-mapping: {F}/missing.toml: no such file"),
    ("read", RUN + ["--plant", GOOD_C, "--plant-mapping", "{F}"], 2, "is a folder"),
    ("read", RUN + ["--plant", GOOD_C, "--plant-mapping", "{F}/controller_role.toml"], 2,
     "is for the controller, given for the plant"),
    ("read", RUN + ["--ssp", "{F}/missing.ssp"], 2, "--ssp: {F}/missing.ssp: no such file"),
    ("read", RUN + ["--ssp", "{F}/text.fmu"], 2, "is not an SSP"),
    ("read", RUN + ["--ssp", "{F}/nossd.ssp"], 2, "nossd.ssp"),
    ("read", RUN + ["--ssp", "{F}/badxml.ssp"], 2, "badxml.ssp"),
    ("read", MC + ["--dispersions", "{F}/missing.toml"], 2, "--dispersions: {F}/missing.toml"),
    ("read", MC + ["--dispersions", "{F}"], 2, "--dispersions: {F}: is a folder"),
    ("read", MC + ["--dispersions", "{F}/latin1.toml"], 2, "latin1.toml: is not UTF-8 text"),
    ("read", MC + ["--dispersions", "{F}/broken.toml"], 2, "broken.toml: not valid TOML"),
    ("read", MC + ["--dispersions", "{F}/d_variable_number.toml"], 2,
     "dispersion #1: variable must be a name in quotes"),
    ("read", MC + ["--dispersions", "{F}/d_list_of_numbers.toml"], 2,
     "needs at least one [[dispersion]] table"),
    ("read", MC + ["--dispersions", "{F}/d_bool.toml"], 2,
     "low = true is true/false, not a number"),
    ("read", MC + ["--dispersions", "{F}/d_typo.toml"], 2, "unknown keys ['hgih']"),
    ("read", MC + ["--dispersions", "{F}/d_cauchy.toml"], 2, "distribution 'cauchy' must be"),
    ("read", MC + ["--dispersions", "{F}/d_output.toml"], 2,
     "plant.altitude: not a Real parameter of the plant"),
    ("read", MC + ["--dispersions", "{F}/d_empty.toml"], 2, "needs at least one"),
    ("read", ["check", "{F}/missing.fmu", "--role", "plant"], 2, "FMU: {F}/missing.fmu: no such"),
    ("read", ["check", "{F}", "--role", "plant"], 2, "is a folder"),
    ("read", ["check", "{F}/text.fmu", "--role", "plant"], 2, "text.fmu: is not an FMU"),
    ("read", ["check", "{F}/nomd.fmu", "--role", "plant"], 2, "nomd.fmu: not a readable FMU"),
    ("read", ["check", "{F}/badxml.fmu", "--role", "plant"], 2, "badxml.fmu: not a readable"),
    ("read", CHECK + ["--mapping", "{F}/latin1.toml"], 2, "latin1.toml: is not UTF-8 text"),
    ("read", CHECK + ["--mapping", "{F}/broken.toml"], 2, "broken.toml: not valid TOML"),
    ("read", CHECK + ["--controller-mapping", str(MAP)], 2, "this check is of the plant"),
    ("read", SSP + ["--plant", "{F}/missing.fmu"], 2, "--plant: {F}/missing.fmu: no such"),
    ("read", SSP + ["--plant", GOOD_C, "--plant-mapping", "{F}/latin1.toml"], 2,
     "latin1.toml: is not UTF-8"),
    ("read", SSP + ["--plant-mapping", str(MAP)], 2, "--plant-mapping needs --plant"),
    # -- paths written
    ("write", RUN + ["--out", "afile"], 2, "--out: afile: is a file; give a folder"),
    ("write", RUN + ["--out", "afile/sub"], 2, "is a file, not a folder"),
    ("write", RUN + ["--out", UNWRITABLE], 2, f"--out: {UNWRITABLE}: cannot be written"),
    ("write", RUN + ["--fmu-dir", "afile"], 2, "--fmu-dir: afile: is a file"),
    ("write", MC + ["--out", "afile"], 2, "--out: afile: is a file; give a folder"),
    ("write", MC + ["--out", UNWRITABLE], 2, f"--out: {UNWRITABLE}: cannot be written"),
    ("write", SWEEP + ["--comm-step", "0.1", "--out", "afile"], 2, "--out: afile: is a file"),
    ("write", SWEEP + ["--comm-step", "0.1", "--out", UNWRITABLE], 2,
     f"--out: {UNWRITABLE}: cannot be written"),
    ("write", ["build", "--out", "afile"], 2, "--out: afile: is a file; give a folder"),
    ("write", ["build", "--out", UNWRITABLE], 2, f"--out: {UNWRITABLE}: cannot be written"),
    ("write", CHECK + ["--suggest-mapping", "adir"], 2, "--suggest-mapping: adir: is a folder"),
    ("write", CHECK + ["--suggest-mapping", f"{UNWRITABLE}.toml"], 2,
     f"{UNWRITABLE}.toml: cannot be written"),
    ("write", CHECK + ["--suggest-mapping", "afile/x.toml"], 2, "is a file, not a folder"),
    ("write", ["export-ssp", "adir", "--fmu-dir", "{FMU}"] + N, 2,
     "OUT.ssp: adir: is a folder; give the file to write"),
    ("write", ["export-ssp", f"{UNWRITABLE}.ssp", "--fmu-dir", "{FMU}"] + N, 2,
     f"{UNWRITABLE}.ssp: cannot be written"),
    ("write", ["export-ssp", "afile/x.ssp", "--fmu-dir", "{FMU}"] + N, 2, "is a file, not a"),
    ("write", ["export-fmu", "adir", "--fmu-dir", "{FMU}"] + N, 2,
     "OUT.fmu: adir: is a folder; give the file to write"),
    ("write", ["export-fmu", f"{UNWRITABLE}.fmu", "--fmu-dir", "{FMU}"] + N, 2,
     f"{UNWRITABLE}.fmu: cannot be written"),
    ("write", ["reference", "--out", "adir"], 2, "--out: adir: is a folder"),
    ("write", ["reference", "--out", f"{UNWRITABLE}.csv"], 2,
     f"{UNWRITABLE}.csv: cannot be written"),
    ("write", ["reference", "--out", "afile/x.csv"], 2, "is a file, not a folder"),
]


def make_bad_files(folder: Path, fmu_dir: Path) -> Path:
    """The bad files the cases read, made from the session's EntryPlantC.fmu."""
    folder.mkdir(parents=True, exist_ok=True)
    src = fmu_dir / "EntryPlantC.fmu"

    def variant(name, edit):
        with zipfile.ZipFile(src) as zi, zipfile.ZipFile(folder / name, "w") as zo:
            for n in zi.namelist():
                out = edit(n, zi.read(n))
                if out is not None:
                    zo.writestr(*out)

    variant("nomd.fmu", lambda n, d: None if n == "modelDescription.xml" else (n, d))
    variant("badxml.fmu", lambda n, d: (n, d[:len(d) // 2]) if n == "modelDescription.xml"
            else (n, d))
    variant("notso.fmu", lambda n, d: (n, b"not a shared object") if n.endswith(".so")
            else (n, d))
    variant("win.fmu", lambda n, d: (n.replace("linux64", "win64").replace(".so", ".dll"), d)
            if n.startswith("binaries/") else (n, d))
    # an ELF for another processor: e_machine set to AArch64 (183)
    variant("arm.fmu", lambda n, d: (n, d[:18] + (183).to_bytes(2, "little") + d[20:])
            if n.endswith(".so") else (n, d))
    (folder / "text.fmu").write_text("hello")
    with zipfile.ZipFile(folder / "nossd.ssp", "w") as z:
        z.writestr("resources/readme.txt", "no SystemStructure.ssd")
    with zipfile.ZipFile(folder / "badxml.ssp", "w") as z:
        z.writestr("SystemStructure.ssd", "<ssd:SystemStructureDescription version=")
    (folder / "latin1.toml").write_bytes('role = "plant"  # d\xe9j\xe0\n'.encode("latin-1"))
    (folder / "broken.toml").write_text("role = = plant\n")
    (folder / "controller_role.toml").write_text('role = "controller"\n[variables]\n')
    disp = {
        "d_variable_number": "[[dispersion]]\nvariable = 5\n",
        "d_list_of_numbers": "dispersion = [1, 2]\n",
        "d_bool": '[[dispersion]]\nvariable = "plant.mass_factor"\nlow = true\nhigh = 1.1\n',
        "d_typo": '[[dispersion]]\nvariable = "plant.mass_factor"\nlow = 0.9\nhgih = 1\n',
        "d_cauchy": '[[dispersion]]\nvariable = "plant.mass_factor"\ndistribution = "cauchy"\n',
        "d_output": '[[dispersion]]\nvariable = "plant.altitude"\nlow = 0\nhigh = 1\n',
        "d_empty": "",
    }
    for name, text in disp.items():
        (folder / f"{name}.toml").write_text(text)
    return folder


def _snapshot(folder: Path) -> dict:
    return {str(p.relative_to(folder)): (p.stat().st_size if p.is_file() else None)
            for p in sorted(folder.rglob("*"))}


def _args(argv, bad: Path, fmu_dir: Path) -> list[str]:
    return [a.replace("{F}", str(bad)).replace("{FMU}", str(fmu_dir)) for a in argv]


def _prepare(cwd: Path) -> dict:
    cwd.mkdir(parents=True)
    (cwd / "afile").write_text("a file")
    (cwd / "adir").mkdir()
    return _snapshot(cwd)


def _left(cwd: Path, before: dict) -> list[str]:
    after = _snapshot(cwd)
    return sorted(set(after) - set(before)) + sorted(
        k for k in before if after.get(k, "gone") != before[k])


def _env() -> dict:
    env = dict(os.environ, PYTHONPATH=str(ROOT), MPLBACKEND="Agg")
    env.pop("ENTRY_COSIM_DEBUG", None)
    return env


def run_case(argv, bad: Path, fmu_dir: Path, cwd: Path):
    """One case as its own process, the console entry point's way (python -m
    entry_cosim.cli.main, ending in os._exit): (exit code, stdout, stderr, what it left)."""
    before = _prepare(cwd)
    proc = subprocess.run([sys.executable, "-m", "entry_cosim.cli.main",
                           *_args(argv, bad, fmu_dir)], cwd=cwd, capture_output=True,
                          text=True, timeout=120, env=_env())
    return proc.returncode, proc.stdout, proc.stderr, _left(cwd, before)


# Many cases in one process (imports once: numpy, scipy, fmpy take a second per process):
# each through run_cli, the CLI minus its final os._exit, in its own folder, its stdout and
# stderr captured; a traceback that escapes run_cli is printed into the case's stderr.
DRIVER = """
import contextlib, io, json, os, sys, traceback
from entry_cosim.cli.main import run_cli
out = []
for argv, cwd in json.loads(sys.stdin.read()):
    os.chdir(cwd)
    o, e = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(o), contextlib.redirect_stderr(e):
        try:
            rc = run_cli(argv)
        except BaseException:
            traceback.print_exc()
            rc = -1
    out.append([rc, o.getvalue(), e.getvalue()])
sys.__stdout__.write(json.dumps(out))
sys.__stdout__.flush()
os._exit(0)
"""


def run_cases(cases, bad: Path, fmu_dir: Path, root: Path):
    """The cases [(k, argv)] in one driver process: {k: (code, stdout, stderr, left)}."""
    befores = {k: _prepare(root / f"case{k}") for k, _ in cases}
    jobs = [[_args(argv, bad, fmu_dir), str(root / f"case{k}")] for k, argv in cases]
    proc = subprocess.run([sys.executable, "-c", DRIVER], input=json.dumps(jobs),
                          capture_output=True, text=True, timeout=600, env=_env())
    assert proc.returncode == 0 and "Traceback" not in proc.stderr, proc.stderr[-3000:]
    res = json.loads(proc.stdout)
    return {k: (*r, _left(root / f"case{k}", befores[k])) for (k, _), r in zip(cases, res)}


# One case of each class and command also as its own process: the exit code and the line
# are the console entry point's, the same as run_cli's.
OWN_PROCESS = sorted({next(k for k, c in enumerate(CASES) if c[0] == cls)
                      for cls in ("option", "combination", "set", "read", "write")}
                     | {next(k for k, c in enumerate(CASES) if c[1][:1] == [cmd])
                        for cmd in ("run", "mc", "sweep", "check", "export-ssp", "export-fmu",
                                    "reference", "build")})


@pytest.fixture(scope="module")
def outcomes(fmu_dir, native_plant_fmu, native_guidance_fmu, native_fmi3, tmp_path_factory):
    """Every case (two driver processes, one per core), a few again as their own process;
    and whether the shared files (the bad files, the session's FMUs) were left unchanged."""
    root = tmp_path_factory.mktemp("bad_input")
    bad = make_bad_files(root / "bad", fmu_dir)
    shared = _snapshot(bad), _snapshot(fmu_dir)
    cases = list(enumerate(c[1] for c in CASES))
    with ThreadPoolExecutor(2) as pool:
        halves = [pool.submit(run_cases, cases[i::2], bad, fmu_dir, root) for i in (0, 1)]
        results = {**halves[0].result(), **halves[1].result()}
        own = dict(zip(OWN_PROCESS, pool.map(
            lambda k: run_case(CASES[k][1], bad, fmu_dir, root / f"own{k}"), OWN_PROCESS)))
    now = _snapshot(bad), _snapshot(fmu_dir)
    # every FMU the native pair needs is there (with its FMI 3.0 twin, which the project
    # builds beside it on demand): nothing in --fmu-dir may change or be added
    unchanged = [sorted(k for k in set(a) | set(b) if a.get(k, "gone") != b.get(k, "gone"))
                 for a, b in zip(shared, now)]
    return {"results": results, "own": own, "bad": bad, "fmu_dir": fmu_dir,
            "unchanged": unchanged}


BOILERPLATE = {("--fmu-dir", "{FMU}"), ("--workers", "0"), ("--fmus", "native"),
               ("--runs", "2"), ("--no-plot",), ("--no-progress",), ("--no-floor",)}


def _id(case):
    """The case's command line without the options every case of its command shares."""
    cls, argv, _code, _needle = case
    shown, k = [], 0
    while k < len(argv):
        if tuple(argv[k:k + 2]) in BOILERPLATE:
            k += 2
        elif (argv[k],) in BOILERPLATE:
            k += 1
        else:
            shown.append(argv[k])
            k += 1
    return f"{cls}:" + " ".join(shown)[:90]


@pytest.mark.fmu
@pytest.mark.parametrize("k", range(len(CASES)), ids=[_id(c) for c in CASES])
def test_bad_input_is_one_line_exit_2_and_nothing_written(outcomes, k):
    _cls, _argv, code, needle = CASES[k]
    rc, out, err, left = outcomes["results"][k]
    needle = needle.replace("{F}", str(outcomes["bad"]))
    assert "Traceback" not in err + out
    lines = [x for x in err.splitlines() if x.strip()]
    assert len(lines) == 1, err
    assert "internal error" not in lines[0]
    assert needle in lines[0], lines[0]
    assert rc == code, (rc, lines[0])
    assert left == [], left  # no file, no folder, no temporary file left behind


@pytest.mark.fmu
@pytest.mark.parametrize("k", OWN_PROCESS, ids=[_id(CASES[k]) for k in OWN_PROCESS])
def test_as_its_own_process_the_same_code_and_line(outcomes, k):
    rc, out, err, left = outcomes["own"][k]
    rc_driver, _out, err_driver, _left_driver = outcomes["results"][k]
    assert (rc, err.strip()) == (rc_driver, err_driver.strip())
    assert "Traceback" not in err + out and left == []


@pytest.mark.fmu
def test_bad_input_leaves_the_files_it_reads_alone(outcomes):
    assert outcomes["unchanged"] == [[], []]


@pytest.mark.fmu
def test_run_warns_of_a_mapping_gain_that_overrides_the_units_as_check_does(
        fmu_dir, native_plant_fmu, native_guidance_fmu, tmp_path, capsys):
    from entry_cosim.cli.main import run_cli

    big = tmp_path / "big.toml"
    big.write_text(MAP.read_text().replace("gain = 57.29577951308232", "gain = 1e308"))
    assert "1e308" in big.read_text()
    run_cli(["check", str(native_plant_fmu), "--role", "plant", "--mapping", str(big)])
    said = [x for x in capsys.readouterr().out.splitlines() if "1e+308" in x]
    run_cli(["run", "--plant", str(native_plant_fmu), "--plant-mapping", str(big),
             "--fmu-dir", str(fmu_dir), "--fmus", "native", "--out", str(tmp_path / "r")])
    warned = [x for x in capsys.readouterr().err.splitlines() if "1e+308" in x]
    assert len(said) == 1 and said[0].strip().startswith("warning: bank_angle")
    assert warned == ["warning: plant: " + said[0].strip()[len("warning: "):]]


def test_every_command_is_in_the_table():
    from entry_cosim.cli.main import _parser

    sub = next(a for a in _parser()._actions if a.__class__.__name__ == "_SubParsersAction")
    tried = {argv[0] for _c, argv, _code, _n in CASES if argv}
    assert set(sub.choices) <= tried, set(sub.choices) - tried


if __name__ == "__main__":  # the table, for the docs: python -m tests.cli.test_bad_input
    import tempfile

    from entry_cosim.fmu_src.python_fmus.build import build_all
    from entry_cosim.fmu_src.native.build import build_native_guidance, build_native_plant

    with tempfile.TemporaryDirectory() as tmp:
        fmus = Path(tmp) / "fmu"
        build_all(fmus)
        build_native_plant(fmus)
        build_native_guidance(fmus)
        bad = make_bad_files(Path(tmp) / "bad", fmus)
        print("| class | command | exit | message |\n|---|---|---|---|")
        res = run_cases(list(enumerate(c[1] for c in CASES)), bad, fmus, Path(tmp))
        for k, case in enumerate(CASES):
            rc, _out, err, _left = res[k]
            msg = " ".join(err.split()).replace(str(bad), "BAD").replace(str(fmus), "FMUS")
            msg = msg.replace("|", "\\|")
            cmd = _id(case).partition(":")[2].replace(str(bad), "BAD").replace("|", "\\|")
            cmd = cmd.replace(str(ROOT) + "/", "").replace("{FMU}", "FMUS").replace("{F}", "BAD")
            msg = msg.replace(str(ROOT) + "/", "")
            print(f"| {case[0]} | `{cmd}` | {rc} | {msg} |")
        shutil.rmtree(tmp, ignore_errors=True)
