"""A campaign's summary and figures streamed from runs.csv (issue 27): the same numbers as
the in-memory computation they replace (tests/oracles/campaign_stats_reference.py), whatever
the chunk size or the order of the rows in the file; the figures written, their histograms
those of every run, their sample deterministic in the seed; a resume that completes the
campaign; and the client's memory for the statistics flat in the number of rows.

The campaign: the native pair in this process with the floor on, a stop time that some of
the dispersed flights do not reach before the velocity trigger (their rows are failed but
carry numbers: a mean over them would move), and the lateral channel's columns.
"""

from __future__ import annotations

import csv
import json
import math
import random
import tracemalloc
from pathlib import Path

import numpy as np
import pytest

from entry_cosim.entry import experiment as ex
from entry_cosim.entry.plots import HISTOGRAM_BINS
from entry_cosim.studies.campaign import runner as mc
from entry_cosim.studies.campaign.analysis import explain, explain_file
from entry_cosim.studies.campaign import store
from entry_cosim.studies.campaign.columns import read_chunks
from entry_cosim.studies.campaign.config import CampaignConfig
from entry_cosim.studies.campaign.dispersions import TABLE_2
from entry_cosim.studies.campaign.figures import FigureSample, figure_data
from entry_cosim.studies.campaign.stats import SummaryStream, scan, summarize_file

from ..oracles import campaign_stats_reference as old

RUNS, SEED, STOP = 60, 3, 240.0  # 4 of the 60 flights stop at 240 s, before the trigger
# what differs only by the summation order (chunks combined pairwise against numpy's
# pairwise sum of all the values at once); everything else must be the same float
ROUNDING = {"mean", "standard_deviation", "downrange_floor_std_km", "downrange_floor_rms_km",
            "altitude_floor_std_km", "downrange_std_km", "downrange_std_over_floor_std",
            "reachable_downrange_std_km", "excess_over_floor_rms_km",
            "altitude_minus_floor_std_km", "altitude_minus_floor_mean_km"}


def config(fmu_dir, runs=RUNS, seed=SEED):
    return CampaignConfig(runs=runs, seed=seed, dispersions=TABLE_2, base=ex.EntryExperiment(
        fmu_dir=fmu_dir, fmus="native", stop_time=STOP))


def rows_of(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


@pytest.fixture(scope="module")
def campaign(fmu_dir, native_plant_fmu, native_guidance_fmu, tmp_path_factory):
    out = tmp_path_factory.mktemp("streamed")
    cfg = config(fmu_dir)
    res = mc.run_campaign(cfg, out, workers=0, progress=False, plots=True)
    return res, rows_of(out / "runs.csv"), cfg


def reference(rows, cfg):
    """The summary as the runner computed it before: every row in memory, sorted by run."""
    return old.summarize_runs(sorted(rows, key=lambda r: int(r["run"])), cfg)


def assert_same(new, ref, path="summary", rel=1e-13):
    """new == ref key by key; the ROUNDING numbers to rel, the rest exactly."""
    if isinstance(ref, dict):
        assert isinstance(new, dict) and list(new) == list(ref), path
        for k in ref:
            assert_same(new[k], ref[k], f"{path}.{k}", rel)
    elif path.rsplit(".", 1)[-1] in ROUNDING and isinstance(ref, float):
        assert new == pytest.approx(ref, rel=rel, abs=1e-300), path
    else:
        assert type(new) is type(ref) and new == ref, f"{path}: {new!r} != {ref!r}"


@pytest.mark.fmu
def test_the_campaign_has_what_the_comparisons_need(campaign):
    """Failed rows with numbers, draws that cannot reach the target, a p99 that is neither
    column's maximum nor the other column's: so each test below can fail."""
    _, rows, cfg = campaign
    failed = [r for r in rows if r["status"] == "failed"]
    assert len(rows) == RUNS and failed and all(r["downrange_error_km"] != "" for r in failed)
    ref = reference(rows, cfg)
    lat, fl = ref["lateral"], ref["floor"]
    assert 0 < fl["unreachable"] < fl["count"] == RUNS - len(failed)
    p_cross, p_miss = (lat[k]["reachable_abs_p99"] for k in ("crossrange_km", "miss_km"))
    assert p_cross != p_miss and p_cross < lat["crossrange_km"]["max_abs"]
    assert lat["crossrange_km"]["reachable_count"] < lat["crossrange_km"]["count"]


@pytest.mark.fmu
def test_summary_json_is_the_in_memory_summary_bit_for_bit(campaign):
    """The file read as one chunk (the runner's chunk holds 4096 rows): numpy's own numbers,
    every one the same float."""
    res, rows, cfg = campaign
    on_disk = json.loads((res.out_dir / "summary.json").read_text())
    ref = json.loads(json.dumps(reference(rows, cfg)))
    for k in ("wall_time_s", "runs_flown_now"):
        on_disk.pop(k)
    ref["campaign"] = on_disk["campaign"]  # the FMU paths of this test's folder
    assert on_disk == ref


@pytest.mark.fmu
@pytest.mark.parametrize("chunk_rows", [1, 2, 7, RUNS - 1, RUNS, RUNS + 1])
def test_every_chunk_size_gives_the_same_summary(campaign, chunk_rows):
    """Chunk boundaries anywhere, one row a chunk included: counts, extremes and the p99
    exact; means and standard deviations to rounding."""
    res, rows, cfg = campaign
    new = summarize_file(res.out_dir / "runs.csv", cfg, chunk_rows=chunk_rows)
    assert_same(new, reference(rows, cfg))


@pytest.mark.fmu
def test_the_order_of_the_rows_in_the_file_does_not_matter(campaign, tmp_path):
    """Dask appends rows in the order runs finish: the same summary from a shuffled file."""
    res, rows, cfg = campaign
    lines = (res.out_dir / "runs.csv").read_bytes().split(b"\r\n")
    head, body = lines[0], [x for x in lines[1:] if x]
    random.Random(1).shuffle(body)
    path = tmp_path / "runs.csv"
    path.write_bytes(b"\r\n".join([head, *body]) + b"\r\n")
    assert_same(summarize_file(path, cfg, chunk_rows=7), reference(rows, cfg))


@pytest.mark.fmu
def test_the_figures_are_written_with_every_run_in_their_histograms(campaign):
    res, rows, cfg = campaign
    names = {p.name for p in res.files if p.suffix == ".png"}
    assert names == {"fig11_errors.png", "histograms.png", "lateral_histograms.png",
                     "floor_errors.png"}
    assert all((res.out_dir / n).stat().st_size > 10_000 for n in names)
    first = FigureSample(SEED)
    scan(res.out_dir / "runs.csv", [first], chunk_rows=7)
    data = figure_data(res.out_dir / "runs.csv", first, chunk_rows=7)
    ok = [r for r in rows if r["status"] == "ok" and r["termination"] == "velocity-trigger"]
    assert data["count"] == len(ok) == len(data["run"]) and int(data["others"]) == RUNS - len(ok)
    assert sorted(data["run"]) == sorted(int(r["run"]) for r in ok)
    for k in ("downrange_error_km", "altitude_error_km", "crossrange_km", "miss_km"):
        counts, edges = data["histograms"][k]
        want, want_edges = np.histogram([float(r[k]) for r in ok], bins=HISTOGRAM_BINS)
        np.testing.assert_array_equal(edges, want_edges)
        np.testing.assert_array_equal(counts, want)


@pytest.mark.fmu
def test_the_scatter_sample_is_the_seeds_whatever_the_order(campaign, tmp_path):
    """Above its size the sample is k of the runs at the trigger, chosen by the seed alone:
    the same from a shuffled file, another for another seed, never a failed run."""
    res, rows, cfg = campaign
    path = res.out_dir / "runs.csv"
    lines = path.read_bytes().split(b"\r\n")
    body = [x for x in lines[1:] if x]
    random.Random(2).shuffle(body)
    shuffled = tmp_path / "runs.csv"
    shuffled.write_bytes(b"\r\n".join([lines[0], *body]) + b"\r\n")

    def sample(p, seed, chunk_rows):
        first = FigureSample(seed, k=10)
        scan(p, [first], chunk_rows=chunk_rows)
        return first.sample.in_run_order()

    a = sample(path, SEED, 7)
    b = sample(shuffled, SEED, 3)
    assert len(a["run"]) == 10
    np.testing.assert_array_equal(a["run"], b["run"])
    np.testing.assert_array_equal(a["downrange_error_km"], b["downrange_error_km"])
    assert list(sample(path, SEED + 1, 7)["run"]) != list(a["run"])
    by_run = {int(r["run"]): r for r in rows}
    for i, dr in zip(a["run"], a["downrange_error_km"]):
        assert by_run[i]["status"] == "ok" and float(by_run[i]["downrange_error_km"]) == dr


@pytest.mark.fmu
def test_a_resume_after_lost_and_repeated_rows_gives_the_uninterrupted_summary(
        campaign, tmp_path):
    """runs.csv with a third of its rows lost, one repeated as failed before its ok copy, a
    garbled line and a torn tail: the resume keeps one row per run (the ok one), flies the
    lost runs, and its summary is the uninterrupted campaign's."""
    res, rows, cfg = campaign
    out = tmp_path / "c"
    out.mkdir()
    (out / "campaign.json").write_bytes((res.out_dir / "campaign.json").read_bytes())
    lines = (res.out_dir / "runs.csv").read_bytes().split(b"\r\n")
    head, body = lines[0], [x for x in lines[1:] if x]
    key = json.loads((res.out_dir / "campaign.json").read_text())["campaign_key"]
    kept = [x for k, x in enumerate(body) if k % 3]  # rows in file order: rows[k] is body[k]
    ok_row = next(r for k, r in enumerate(rows) if k % 3 and r["status"] == "ok")
    as_failed = store.format_row({**ok_row, "status": "failed", "error": "an earlier try"},
                                 cfg.columns(), key).rstrip("\r\n").encode()
    kept[2] = kept[2][:40] + (b"y" if kept[2][40:41] == b"x" else b"x") + kept[2][41:]
    damaged = [as_failed] + kept + [body[5][:30]]
    (out / "runs.csv").write_bytes(b"\r\n".join([head, *damaged]))  # torn: no newline
    notes = []
    again = mc.run_campaign(cfg, out, workers=0, resume=True, progress=False, plots=False,
                            warn=notes.append)
    assert notes and "2 damaged line(s)" in notes[0]
    after = rows_of(out / "runs.csv")
    assert sorted(int(r["run"]) for r in after) == list(range(RUNS))
    assert [r for r in after if r["run"] == ok_row["run"]][0]["status"] == "ok"
    assert again.summary["runs_flown_now"] == RUNS - len(kept) + 1  # the garbled row's too
    assert_same(again.summary["table_3"], reference(rows, cfg)["table_3"])
    assert_same(again.summary["floor"], reference(rows, cfg)["floor"])


def _synthetic_runs_csv(path: Path, rows: list[dict], columns: list[str], n: int) -> None:
    """n rows made of the campaign's, run numbers 0..n-1 (the statistics do not read the
    CRC column, so the copies need no valid one)."""
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(columns)
        for i in range(n):
            r = rows[i % len(rows)]
            w.writerow([i if c == "run" else r[c] for c in columns])


@pytest.mark.fmu
def test_the_statistics_memory_does_not_grow_with_the_rows(campaign, tmp_path):
    """Peak Python memory (tracemalloc: numpy's arrays included) of the summary and the
    figures' passes over 10 000 and over 40 000 rows: within 1 MB (the rows kept in memory,
    as before, would be ~90 MB more; measured: 4.7 MB at 10^4 and at 6·10^4 rows)."""
    res, rows, cfg = campaign
    columns = list(rows[0])
    peaks = {}
    for n in (10_000, 40_000):
        path = tmp_path / f"runs_{n}.csv"
        _synthetic_runs_csv(path, rows, columns, n)
        tracemalloc.start()
        first = FigureSample(SEED, k=1000)
        summary = summarize_file(path, cfg, also=[first])
        figure_data(path, first)
        peaks[n] = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        assert summary["runs"] == n
    assert peaks[40_000] < peaks[10_000] + 1_000_000, peaks


def test_read_chunks_gives_every_row_once_and_blank_for_a_missing_column(tmp_path):
    path = tmp_path / "runs.csv"
    path.write_text("run,a,b\r\n" + "".join(f"{i},{i * 0.5!r},\r\n" for i in range(10)))
    for chunk_rows in (1, 3, 9, 10, 11):
        chunks = list(read_chunks(path, ["b", "run", "missing"], chunk_rows))
        assert [len(c["run"]) for c in chunks[:-1]] == [chunk_rows] * (len(chunks) - 1)
        assert [x for c in chunks for x in c["run"]] == [str(i) for i in range(10)]
        assert all(set(c["b"]) == {""} == set(c["missing"]) for c in chunks)
    one = list(read_chunks(path, ["a"], 4))
    assert [x for c in one for x in c["a"]] == [repr(i * 0.5) for i in range(10)]


def test_the_streamed_moments_agree_with_numpy_over_many_chunks():
    """Chunks combined pairwise: 3·10^4 values in 8 chunks against numpy over all of them
    (measured: equal to 1e-16 relative), the p99 of the largest exact."""
    rng = np.random.default_rng(0)
    x = rng.normal(3.0, 7.0, 30_000)
    rows = [{"status": "ok", "termination": "velocity-trigger", "downrange_error_km": repr(v),
             "altitude_error_km": repr(v / 7), "crossrange_km": repr(v * 3), "miss_km": "",
             "floor_km": repr(0.0 if v < 10 else v - 10), "altitude_floor_km": ""}
            for v in x.tolist()]
    cfg = CampaignConfig(runs=len(rows))
    stream = SummaryStream(cfg, len(rows))
    for k in range(0, len(rows), 4096):
        part = rows[k:k + 4096]
        stream.add({n: [r.get(n) for r in part] for n in SummaryStream.names})
    assert_same(stream.result(), old.summarize_runs(rows, cfg), rel=1e-14)
    t3 = stream.result()["table_3"]["downrange_error_km"]
    assert math.isclose(t3["mean"], x.mean(), rel_tol=1e-15)


@pytest.mark.fmu
def test_the_analysis_command_reads_the_file_by_columns(campaign):
    """python -m ...campaign.analysis: the same regression from the columns read in chunks
    as from every row in memory (the same values in the same order: the same floats)."""
    res, rows, _ = campaign
    assert explain_file(res.out_dir / "runs.csv") == explain(rows)
