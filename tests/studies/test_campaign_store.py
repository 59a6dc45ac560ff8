"""A campaign folder survives anything: --resume completes it to the rows of an uninterrupted
campaign, or refuses in one line and changes nothing (cosim/studies/campaign/store.py).

Each case below is one a user met: a torn header, a lost campaign.json, a second process,
short, glued and garbled rows, a smaller --runs, a campaign where every run failed, runs.csv
unwritable mid-campaign; then random damage at random bytes (hypothesis). Flown with the
native pair, in this process, without the floor: a run takes a few milliseconds.
"""

from __future__ import annotations

import csv
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from entry_cosim.studies.campaign import runner as mc
from entry_cosim.studies.campaign.config import CampaignConfig
from entry_cosim.studies.campaign import store
from entry_cosim.entry import experiment as ex
from entry_cosim.cli.main import EXIT_FAILED, EXIT_OK, EXIT_USAGE, run_cli
from entry_cosim.errors import ConfigurationError

ROOT = Path(__file__).resolve().parents[2]
RUNS, SEED = 5, 7


@pytest.fixture(scope="module")
def native_dir(fmu_dir, native_plant_fmu, native_guidance_fmu):
    return fmu_dir


def config(fmu_dir, runs=RUNS, seed=SEED, **base):
    return CampaignConfig(runs=runs, seed=seed, floor=False, base=ex.EntryExperiment(
        fmu_dir=fmu_dir, fmus="native", comm_step=0.5, **base))


def fly(cfg, out, resume=True, **kw):
    notes = []
    res = mc.run_campaign(cfg, out, workers=0, resume=resume, progress=False, plots=False,
                          warn=notes.append, **kw)
    return res, notes


def rows_of(out):
    with open(Path(out) / "runs.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    return rows


def by_run(out):
    rows = rows_of(out)
    assert len({r["run"] for r in rows}) == len(rows), "a run appears twice"
    return {r["run"]: r for r in rows}


@pytest.fixture(scope="module")
def reference(native_dir, tmp_path_factory):
    """An uninterrupted campaign: its folder and its rows by run."""
    out = tmp_path_factory.mktemp("ref")
    fly(config(native_dir), out, resume=False)
    return out, by_run(out)


def damaged_copy(reference, tmp_path, edit):
    out = tmp_path / "c"
    out.mkdir()
    for name in ("runs.csv", "campaign.json"):
        (out / name).write_bytes((reference[0] / name).read_bytes())
    data = (out / "runs.csv").read_bytes()
    (out / "runs.csv").write_bytes(edit(data))
    return out


def cli(native_dir, out, *extra, runs=RUNS, seed=SEED):
    return run_cli(["mc", "--runs", str(runs), "--seed", str(seed), "--comm-step", "0.5",
                    "--workers", "0", "--no-floor", "--no-plot", "--no-progress", "--fmus",
                    "native", "--fmu-dir", str(native_dir), "--out", str(out), *extra])


def one_line(text):
    lines = [x for x in text.splitlines() if x.strip()]
    assert len(lines) == 1, lines
    assert "Traceback" not in text
    return lines[0]


# -- 1. a header torn while it was written ---------------------------------------------------

@pytest.mark.fmu
def test_torn_header_resumes_to_the_uninterrupted_rows(native_dir, reference, tmp_path):
    out = damaged_copy(reference, tmp_path, lambda d: d[:25])
    res, notes = fly(config(native_dir), out)
    assert by_run(out) == reference[1] and res.summary["runs_flown_now"] == RUNS
    assert (out / "runs.csv").read_bytes().count(b"\n") == RUNS + 1
    assert notes == []  # a torn header holds no run: nothing to warn about


# -- 2. campaign.json lost ------------------------------------------------------------------

@pytest.mark.fmu
def test_lost_campaign_json_refuses_another_seed_and_changes_nothing(native_dir, reference,
                                                                      tmp_path, capsys):
    out = damaged_copy(reference, tmp_path, lambda d: d[:d.index(b"\n", d.index(b"\n") + 1)
                                                         + 1])  # header + run 0
    (out / "campaign.json").unlink()
    before = (out / "runs.csv").read_bytes()
    assert cli(native_dir, out, "--resume", seed=SEED + 1) == EXIT_USAGE
    assert "campaign.json is missing" in one_line(capsys.readouterr().err)
    assert (out / "runs.csv").read_bytes() == before
    assert sorted(p.name for p in out.iterdir()) == ["runs.csv"]
    # the same campaign's rows prove they are its own: it completes, campaign.json again
    assert cli(native_dir, out, "--resume") == EXIT_OK
    assert by_run(out) == reference[1]
    assert json.loads((out / "campaign.json").read_text())["seed"] == SEED


@pytest.mark.fmu
def test_foreign_campaign_json_is_refused(native_dir, reference, tmp_path, capsys):
    out = damaged_copy(reference, tmp_path, lambda d: d)
    stored = json.loads((out / "campaign.json").read_text())
    (out / "campaign.json").write_text(json.dumps({**stored, "seed": 8}))
    snapshot = {p.name: p.read_bytes() for p in out.iterdir()}
    assert cli(native_dir, out, "--resume") == EXIT_USAGE
    assert "different seed" in one_line(capsys.readouterr().err)
    (out / "campaign.json").write_text("{ not json")
    snapshot["campaign.json"] = b"{ not json"
    assert cli(native_dir, out, "--resume") == EXIT_USAGE
    assert "campaign.json cannot be read" in one_line(capsys.readouterr().err)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == snapshot


# -- 3. another process writing --------------------------------------------------------------

@pytest.mark.fmu
def test_second_campaign_into_a_running_folder_is_refused(native_dir, reference, tmp_path,
                                                          capsys):
    """A campaign that waits before run 3 (fault hook) holds the folder: a resume meanwhile
    is refused and names its PID; once it is killed (SIGKILL) its lock is gone with it and
    the resume completes the campaign."""
    out = tmp_path / "busy"
    cmd = [sys.executable, "-m", "entry_cosim.cli.main", "mc", "--runs", str(RUNS), "--seed",
           str(SEED), "--comm-step", "0.5", "--workers", "0", "--no-floor", "--no-plot",
           "--no-progress", "--fmus", "native", "--fmu-dir", str(native_dir), "--out",
           str(out)]
    env = dict(os.environ, PYTHONPATH=str(ROOT), **{mc.FAULT_HANG_RUN: "3"})
    proc = subprocess.Popen(cmd, env=env, start_new_session=True, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            if (out / "runs.csv").exists() and (out / "runs.csv").read_bytes().count(b"\n") >= 4:
                break
            time.sleep(0.05)
        before = (out / "runs.csv").read_bytes()
        assert cli(native_dir, out, "--resume") == EXIT_USAGE
        line = one_line(capsys.readouterr().err)
        assert f"PID {proc.pid}" in line and "being written" in line
        assert (out / "runs.csv").read_bytes() == before
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    assert (out / store.LOCK_NAME).exists()  # left by the killed owner, but not held
    assert cli(native_dir, out, "--resume") == EXIT_OK
    assert by_run(out) == reference[1]
    assert not (out / store.LOCK_NAME).exists()


def test_the_lock_is_exclusive_and_released(tmp_path):
    with store.CampaignLock(tmp_path):
        owner = json.loads((tmp_path / store.LOCK_NAME).read_text())
        assert owner["pid"] == os.getpid()
        with pytest.raises(ConfigurationError, match=f"PID {os.getpid()} on"):
            store.CampaignLock(tmp_path).acquire()
    assert not (tmp_path / store.LOCK_NAME).exists()
    store.CampaignLock(tmp_path).acquire().release()


# -- 4, 5. short, glued and garbled rows -----------------------------------------------------

def _lines(data):
    return data.split(b"\n")


def short_row(data):  # run 1's row cut short but ending in a newline
    ls = _lines(data)
    ls[2] = ls[2][:30]
    return b"\n".join(ls)


def glued_rows(data):  # run 1's row torn, run 2's glued on
    ls = _lines(data)
    ls[2:4] = [ls[2][:40] + ls[3]]
    return b"\n".join(ls)


def glued_in_the_run_number(data):  # "1" + run 2's row: a line that reads as run 12 ...
    ls = _lines(data)
    ls[2:4] = [ls[2][:1] + ls[3]]
    return b"\n".join(ls)


def garbled_value(data):  # a number of run 2's row replaced by xyz
    ls = _lines(data)
    f = ls[3].split(b",")
    f[5] = b"xyz"
    ls[3] = b",".join(f)
    return b"\n".join(ls)


def edited_digit(data):  # a digit of run 3's downrange error changed: still a number
    ls = _lines(data)
    f = ls[4].split(b",")
    f[5] = f[5][:4] + (b"1" if f[5][4:5] != b"1" else b"2") + f[5][5:]
    ls[4] = b",".join(f)
    return b"\n".join(ls)


def not_utf8(data):
    ls = _lines(data)
    ls[2] = ls[2][:10] + b"\xff\xfe" + ls[2][12:]
    return b"\n".join(ls)


@pytest.mark.fmu
@pytest.mark.parametrize("edit, damaged", [(short_row, 1), (glued_rows, 1),
                                           (glued_in_the_run_number, 1), (garbled_value, 1),
                                           (edited_digit, 1), (not_utf8, 1)])
def test_damaged_rows_are_dropped_and_flown_again(native_dir, reference, tmp_path, capsys,
                                                  edit, damaged):
    out = damaged_copy(reference, tmp_path, edit)
    assert cli(native_dir, out, "--resume") == EXIT_OK
    err = capsys.readouterr().err
    assert f"{damaged} damaged line(s) dropped" in err and "Traceback" not in err
    assert by_run(out) == reference[1]


# -- 6. a smaller --runs ---------------------------------------------------------------------

@pytest.mark.fmu
def test_resume_with_fewer_runs_is_refused_and_changes_nothing(native_dir, reference, tmp_path,
                                                               capsys):
    out = damaged_copy(reference, tmp_path, lambda d: d)
    snapshot = {p.name: p.read_bytes() for p in out.iterdir()}
    assert cli(native_dir, out, "--resume", runs=3) == EXIT_USAGE
    line = one_line(capsys.readouterr().err)
    assert f"holds a campaign of {RUNS} runs" in line and f"--runs {RUNS} or more" in line
    assert {p.name: p.read_bytes() for p in out.iterdir()} == snapshot
    # more runs extend it: the first RUNS rows are the reference's
    assert cli(native_dir, out, "--resume", runs=RUNS + 2) == EXIT_OK
    rows = by_run(out)
    assert len(rows) == RUNS + 2 and {k: rows[k] for k in reference[1]} == reference[1]


# -- 7. a campaign where every run failed ----------------------------------------------------

@pytest.mark.fmu
def test_a_campaign_where_every_run_failed_exits_1_and_says_so(native_dir, tmp_path, capsys):
    disp = tmp_path / "d.toml"
    disp.write_text('[[dispersion]]\nvariable = "plant.mass_factor"\nlow = -1.0\n'
                    'high = -0.5\n')
    assert cli(native_dir, tmp_path / "m", "--dispersions", str(disp), runs=3) == EXIT_FAILED
    last = capsys.readouterr().out.strip().splitlines()[-1]
    assert "all 3 runs failed" in last and "mass_factor" in last
    assert cli(native_dir, tmp_path / "s", "--stop-time", "10", runs=2) == EXIT_FAILED
    last = capsys.readouterr().out.strip().splitlines()[-1]
    assert "all 2 runs failed" in last and "no termination before 10 s" in last


@pytest.mark.fmu
def test_some_failed_runs_are_counted_in_the_last_line(native_dir, tmp_path, capsys):
    disp = tmp_path / "d.toml"  # about half the draws have a negative mass
    disp.write_text('[[dispersion]]\nvariable = "plant.mass_factor"\nlow = -1.0\nhigh = 1.0\n')
    assert cli(native_dir, tmp_path / "m", "--dispersions", str(disp), runs=6) == EXIT_OK
    failed = sum(r["status"] == "failed" for r in rows_of(tmp_path / "m"))
    assert 0 < failed < 6
    last = capsys.readouterr().out.strip().splitlines()[-1]
    assert last.startswith("entry-cosim mc: 6 of 6 runs, ") and f"{failed} failed" in last


# -- 8. runs.csv unwritable mid-campaign -----------------------------------------------------

FSIZE_SCRIPT = """
import resource, sys
from entry_cosim.studies.campaign import runner as mc
from entry_cosim.studies.campaign.config import CampaignConfig
from entry_cosim.cli.main import main
fly, path = mc.fly, sys.argv[1]
def fly_then_fill_the_disk(config, i, *rest):
    row = fly(config, i, *rest)
    if i == 2:  # from now on runs.csv cannot grow (EFBIG, as a full disk or quota)
        import os
        resource.setrlimit(resource.RLIMIT_FSIZE, (os.path.getsize(path),
                                                   resource.getrlimit(resource.RLIMIT_FSIZE)[1]))
    return row
mc.fly = fly_then_fill_the_disk
main(sys.argv[2:])
"""


@pytest.mark.fmu
def test_runs_csv_unwritable_mid_campaign_loses_nothing(native_dir, reference, tmp_path):
    out = tmp_path / "full"
    args = ["mc", "--runs", str(RUNS), "--seed", str(SEED), "--comm-step", "0.5", "--workers",
            "0", "--no-floor", "--no-plot", "--no-progress", "--fmus", "native", "--fmu-dir",
            str(native_dir), "--out", str(out)]
    proc = subprocess.run([sys.executable, "-c", FSIZE_SCRIPT, str(out / "runs.csv"), *args],
                          capture_output=True, text=True, timeout=120,
                          env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert proc.returncode == EXIT_FAILED, proc.stderr
    line = one_line(proc.stderr)
    assert "runs.csv: cannot be written (File too large)" in line and "--resume" in line
    assert sorted(by_run(out)) == ["0", "1"]
    assert not (out / "summary.json").exists() and not (out / store.LOCK_NAME).exists()
    assert not [p for p in out.iterdir() if p.name.endswith(".tmp")]
    res, _ = fly(config(native_dir), out)
    assert by_run(out) == reference[1] and res.summary["runs_flown_now"] == RUNS - 2


# -- any damage at any byte ------------------------------------------------------------------

@pytest.mark.fmu
@settings(max_examples=25, deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_random_damage_resumes_to_the_uninterrupted_rows(native_dir, reference, data):
    """Truncate runs.csv at a random byte, and maybe also cut a random span out of it (a
    torn row glued to a later one) or overwrite a span with random bytes: --resume always
    ends with each run once, every row equal to the uninterrupted campaign's."""
    ref = (reference[0] / "runs.csv").read_bytes()
    cut = data.draw(st.integers(0, len(ref)), label="truncate at")
    damaged = ref[:cut]
    how = data.draw(st.sampled_from(["truncate", "cut a span", "overwrite a span"]))
    if how != "truncate" and len(damaged) > 2:
        a = data.draw(st.integers(0, len(damaged) - 1), label="span start")
        b = data.draw(st.integers(a + 1, min(len(damaged), a + 200)), label="span end")
        if how == "cut a span":
            damaged = damaged[:a] + damaged[b:]
        else:
            noise = data.draw(st.binary(min_size=b - a, max_size=b - a), label="noise")
            damaged = damaged[:a] + noise + damaged[b:]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp)
        (out / "campaign.json").write_bytes((reference[0] / "campaign.json").read_bytes())
        (out / "runs.csv").write_bytes(damaged)
        try:
            fly(config(native_dir), out)
        except ConfigurationError as err:
            # refused only when the damage hit the header itself: then nothing changed
            assert "columns" in str(err) or "is not a runs.csv" in str(err)
            assert (out / "runs.csv").read_bytes() == damaged
            return
        assert by_run(out) == reference[1]


def test_rows_prove_their_campaign():
    cols = ["run", "x", "status"]
    line = store.format_row({"run": 3, "x": 1.5, "status": "ok"}, cols, "k1")
    assert store._parse(line.rstrip("\r\n").encode(), cols, 3, "k1") == {
        "run": "3", "x": "1.5", "status": "ok"}
    assert store._parse(line.rstrip("\r\n").encode(), cols, 3, "k2") is None  # other campaign
    key = store.campaign_key({"runs": 5, "seed": 1})
    assert key == store.campaign_key({"runs": 9, "seed": 1}) != store.campaign_key(
        {"runs": 5, "seed": 2})
    assert replace(CampaignConfig(runs=3), runs=4).columns() == CampaignConfig(
        runs=3).columns()
