"""Commands write where they say: `reference` writes the shipped table only when asked."""

from __future__ import annotations

import pytest

from entry_cosim.cli.main import run_cli


def test_reference_writes_a_scratch_table_unless_asked_for_the_shipped_one(
        tmp_path, monkeypatch, capsys):
    from entry_cosim.controller import reference
    from entry_cosim.controller.reference import ReferenceProfile

    shipped = tmp_path / "shipped.csv"  # stands for controller/data/'s tracked table
    monkeypatch.setattr(reference, "DATA_FILE", shipped)
    monkeypatch.chdir(tmp_path)
    assert run_cli(["reference"]) == 0
    scratch = tmp_path / "results" / "reference" / "reference_trajectory.csv"
    assert scratch.is_file() and not shipped.exists()
    assert capsys.readouterr().out.splitlines()[-1] == (
        "wrote results/reference/reference_trajectory.csv")
    assert run_cli(["reference", "--update-shipped"]) == 0
    assert shipped.read_text() == scratch.read_text()  # the same design, deterministic
    assert "the shipped table" in capsys.readouterr().out.splitlines()[-1]
    ReferenceProfile.load(shipped)


def test_reference_out_and_update_shipped_together_are_refused(tmp_path, capsys):
    assert run_cli(["reference", "--update-shipped", "--out", str(tmp_path / "x.csv")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--update-shipped" in err
    assert not (tmp_path / "x.csv").exists()


@pytest.mark.parametrize("command", ["run", "mc", "sweep", "export-ssp", "export-fmu"])
def test_documented_defaults_write_under_results_or_build(command):
    """A command's default output is under results/ (or the FMUs' build/): never the
    repository's root."""
    import argparse

    from entry_cosim.cli.main import _parser

    sub = next(a for a in _parser()._actions if isinstance(a, argparse._SubParsersAction))
    for a in sub.choices[command]._actions:
        if a.dest in ("out", "fmu_dir") and a.default is not None:
            assert str(a.default).split("/")[0] in ("results", "build"), (a.dest, a.default)


@pytest.mark.fmu
def test_a_run_or_campaign_without_figures_removes_an_earlier_ones(tmp_path, capfd, fmu_dir,
                                                                   native_plant_fmu,
                                                                   native_guidance_fmu):
    """`run` without --plot, `mc --no-plot`: the figures an earlier flight left in the folder
    would pass for this one's; they go, and the command says so (a user's own file stays)."""
    run_out, mc_out = tmp_path / "run", tmp_path / "mc"
    for folder, names in ((run_out, ("drag.png", "lateral.png")),
                          (mc_out, ("fig11_errors.png", "floor_errors.png"))):
        folder.mkdir()
        for name in (*names, "mine.png"):
            (folder / name).write_bytes(b"old")
    assert run_cli(["run", "--fmus", "native", "--fmu-dir", str(fmu_dir), "--out",
                    str(run_out)]) == 0
    err = capfd.readouterr().err
    assert f"entry-cosim run: removed drag.png, lateral.png from {run_out}" in err
    assert sorted(p.name for p in run_out.glob("*.png")) == ["mine.png"]
    assert run_cli(["mc", "--runs", "2", "--workers", "0", "--no-plot", "--no-progress",
                    "--fmus", "native", "--fmu-dir", str(fmu_dir), "--out", str(mc_out)]) == 0
    assert "entry-cosim mc: removed fig11_errors.png, floor_errors.png" in capfd.readouterr().err
    assert sorted(p.name for p in mc_out.glob("*.png")) == ["mine.png"]
