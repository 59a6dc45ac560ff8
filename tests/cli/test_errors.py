"""Bad input gets a clear error naming the thing at fault; nothing done is lost."""

from __future__ import annotations

import json
import math
import platform
import sys

import pytest

from entry_cosim.cli.main import EXIT_FAILED, EXIT_USAGE, run_cli
from entry_cosim.components.factory import open_component
from entry_cosim.errors import ComponentError, ConfigurationError, FmuLoadError


@pytest.mark.parametrize("args,needle", [
    (["--set", "plant.mass=-1"], "mass"),
    (["--set", "plant.mass_factor=0"], "mass_factor"),
    (["--set", "controller.eps=0"], "eps"),
    (["--set", "controller.eps0=-5"], "eps0"),
    (["--set", "plant.density_factor=nan"], "density_factor"),
    (["--comm-step", "0"], "--comm-step: 0: must be a communication step"),
    (["--comm-step", "-0.1"], "--comm-step: -0.1"),
    (["--set", "plant.no_such_thing=1"], "no_such_thing"),
    (["--set", "plant.masss=1"], "did you mean mass"),
    (["--set", "plant.altitude=5"], "output, not a parameter"),
    (["--set", "rover.mass=1"], "unknown component 'rover'"),
    (["--set", "plant.mass"], "COMPONENT.VARIABLE=VALUE"),
    (["--set", "controller.observer_discretization=trapezoid"], "observer_discretization"),
    (["--set", "controller.eps=small"], "must be a number"),
])
def test_cli_rejects_bad_values_before_anything_runs(tmp_path, capsys, args, needle):
    fmu_dir = tmp_path / "fmu"
    out = tmp_path / "out"
    code = run_cli(["run", "--fmu-dir", str(fmu_dir), "--out", str(out)] + args)
    err = capsys.readouterr().err
    assert code == EXIT_USAGE
    assert needle in err
    assert "Traceback" not in err
    assert not fmu_dir.exists() and not out.exists()  # nothing was built, nothing written


def test_cli_reports_every_problem_at_once(tmp_path, capsys):
    code = run_cli(["run", "--fmu-dir", str(tmp_path / "f"), "--set", "plant.mass=-1",
                    "--set", "controller.eps=0", "--latency", "0.05"])
    err = capsys.readouterr().err
    assert code == EXIT_USAGE
    for needle in ("mass", "eps", "latency L = 0.05"):
        assert needle in err


def test_missing_and_wrong_fmu_paths_say_which_and_why(tmp_path, capsys):
    code = run_cli(["run", "--plant", str(tmp_path / "nope.fmu"), "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == EXIT_USAGE and "--plant" in err and "nope.fmu" in err and "no such file" in err

    bogus = tmp_path / "bogus.fmu"
    bogus.write_text("not a zip")
    with pytest.raises(FmuLoadError, match="bogus.fmu.*not a readable FMU"):
        open_component("plant", bogus)


@pytest.mark.fmu
@pytest.mark.skipif(platform.machine() != "x86_64" or not sys.platform.startswith("linux"),
                    reason="edits a linux64 binary into an AArch64 one")
def test_a_binary_for_another_processor_is_refused_in_one_line(tmp_path, native_plant_fmu):
    """The check the command line makes as it parses an FMU's path (platforms.binary_problem)
    also guards opening the FMU from Python: an FMU whose linux64 binary is an AArch64 ELF
    (e_machine 183) is refused naming the binary, before fmpy tries to load it."""
    import zipfile

    from entry_cosim.system.contract import check_fmu
    from entry_cosim.system.native_pair import native_mapping

    arm = tmp_path / "arm.fmu"
    with zipfile.ZipFile(native_plant_fmu) as zi, zipfile.ZipFile(arm, "w") as zo:
        for n in zi.namelist():
            d = zi.read(n)
            zo.writestr(n, d[:18] + (183).to_bytes(2, "little") + d[20:] if n.endswith(".so")
                        else d)
    needle = r"arm\.fmu: its binaries/linux64/EntryPlantC\.so is built for another processor"
    with pytest.raises(FmuLoadError, match=needle):
        open_component("plant", arm)
    with pytest.raises(FmuLoadError, match=needle):
        check_fmu(arm, "plant", native_mapping())
    comp = open_component("plant", native_plant_fmu)  # the unedited one opens
    comp.close()


@pytest.mark.fmu
def test_fmu_reports_invalid_parameter_through_its_log(plant_fmu):
    """Bypassing the CLI's checks (mass = 0 is inside the declared min of 0, so only the
    FMU's own check catches it): the FMU itself refuses, naming the parameter."""
    comp = open_component("plant", plant_fmu)
    try:
        with pytest.raises(ComponentError) as info:
            comp.initialize(0.0, {"mass": 0.0})
        assert "mass = 0.0: must be > 0" in str(info.value)
        assert "fatal" not in str(info.value)
    finally:
        comp.close()


@pytest.mark.fmu
def test_guidance_fmu_rejects_unknown_drag_rate_source(controller_fmu):
    comp = open_component("controller", controller_fmu)
    try:
        with pytest.raises(ComponentError, match="drag_rate_source = 'psychic'"):
            comp.initialize(0.0, {"drag_rate_source": "psychic"})
    finally:
        comp.close()


@pytest.mark.fmu
def test_declared_ranges_are_checked_against_the_model_description(plant_fmu):
    comp = open_component("plant", plant_fmu)
    try:
        with pytest.raises(ConfigurationError, match=r"plant.mass = -3: outside \[0, inf\]"):
            comp.check_parameters({"mass": -3.0})
        with pytest.raises(ConfigurationError, match="plant.altitude: is output"):
            comp.check_parameters({"altitude": 1.0})
    finally:
        comp.close()


@pytest.mark.fmu
@pytest.mark.parametrize("which,name", [("plant", "bank_angle"), ("controller", "drag_accel")])
def test_nan_input_is_an_error_not_a_nan_flight(plant_fmu, controller_fmu, which, name):
    path = plant_fmu if which == "plant" else controller_fmu
    comp = open_component(which, path)
    try:
        comp.initialize(0.0, {})
        comp.set_inputs(comp.input_handles([name]), [math.nan])
        with pytest.raises(ComponentError) as info:
            comp.do_step(0.0, 0.1)
        text = str(info.value)
        assert "non-finite input" in text and f"{name} = nan" in text and "t = 0.0" in text
        assert info.value.status == 2  # fmi2Discard, with the message (not a bare fatal)
    finally:
        comp.close()


def test_nan_parameter_is_refused_before_the_fmu_sees_it(plant_fmu):
    comp = open_component("plant", plant_fmu)
    try:
        with pytest.raises(ConfigurationError, match="plant.mass = nan: not a number"):
            comp.initialize(0.0, {"mass": math.nan})
    finally:
        comp.close()


@pytest.mark.fmu
def test_failure_in_flight_keeps_what_was_recorded(fmu_dir, tmp_path, capsys):
    """An observer made unstable (forward Euler, period far past its limit) diverges in
    flight: the run fails with exit code 1, and the trajectory up to the failure is written."""
    out = tmp_path / "out"
    code = run_cli(["run", "--fmu-dir", str(fmu_dir), "--out", str(out), "--comm-step", "1",
                    "--set", "controller.observer_discretization=euler",
                    "--set", "controller.eps=0.02"])
    captured = capsys.readouterr()
    assert code == EXIT_FAILED
    assert "observer diverged" in captured.err
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "failed" and "observer diverged" in summary["error"]
    rows = (out / "trajectory.csv").read_text().splitlines()
    assert len(rows) > 10  # header + the rows up to the failure


@pytest.mark.fmu
def test_messages_reach_their_own_component_after_another_is_freed(plant_fmu):
    """Each instance's log messages go to that instance, also after a newer instance has
    been freed (fmpy's logger proxy keeps one static pointer; a freed per-instance callback
    there used to crash the process on the next message)."""
    old = open_component("old", plant_fmu)
    new = open_component("new", plant_fmu)
    new.close()
    try:
        old.initialize(0.0, {})
        old.set_inputs(old.input_handles(["bank_angle"]), [math.nan])
        with pytest.raises(ComponentError) as info:
            old.do_step(0.0, 0.1)
        assert "[old] non-finite input" in str(info.value)
    finally:
        old.close()


@pytest.mark.fmu
@pytest.mark.parametrize("density,reason", [
    ("1e308", "non-finite output at t = 0.0 s: drag_acc = inf"),
    ("1e150", "plant: fmi2DoStep(t=0, h=0.1) returned error\n  the state became non-finite"),
], ids=["first-get", "guidance-inf"])
@pytest.mark.filterwarnings("error::RuntimeWarning")  # the partial run's summary of huge values
def test_a_native_plant_failure_says_why_without_a_traceback(
        fmu_dir, native_plant_fmu, native_guidance_fmu, tmp_path, capsys, density, reason):
    """A surface density so absurd that the native plant's first outputs are infinite (its
    first get refused, nothing recorded yet), or that its first step with the guidance's
    command (its unbounded unsaturated cosine clipped to a finite output) leaves its state
    non-finite: the run fails with the reason, naming the FMU and the call, and no
    traceback."""
    code = run_cli(["run", "--fmu-dir", str(fmu_dir), "--fmus", "native", "--out",
                    str(tmp_path / "out"), "--set", f"plant.density_surface={density}"])
    err = capsys.readouterr().err
    assert code == EXIT_FAILED
    assert reason in err
    assert "Traceback" not in err
