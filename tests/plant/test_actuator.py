"""The bank actuator inside the plant FMUs (plant/flight.py with plant/actuator.py, its C port
in fmu_src/native/csrc/entry_plant/model.c): the parameters are checked; a bank step flown through
the Python FMU agrees with a tight scipy solve of the point mass written again
(tests/oracles/lateral_reference.py) fed with the time-optimal profile written again here in closed
form; the flight does not depend on the communication step; the C plant (FMI 2.0 and 3.0)
flies a reversing command as the Python plant does; its Model Exchange refuses the
actuator."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest
from entry_cosim.components.factory import open_component
from entry_cosim.fmu_src.native.models import DEG_PER_RAD
from entry_cosim.plant.flight import EntryFlight
from entry_cosim.plant.parameters import PlantParameters
from fmpy import simulate_fmu
from scipy.integrate import solve_ivp

from ..oracles import lateral_reference as ref

D = math.pi / 180.0
ISSUE = {"bank_rate_limit": 0.3490658503988659, "bank_acceleration_limit": 0.08726646259971647}


def _wrapped(x):
    return (x + math.pi) % (2 * math.pi) - math.pi


# ---- the time-optimal rest-to-rest profile, written again (not plant/actuator.py) -------

def flown(t, t_step, a, b, wm, am):
    """Bank [rad] at t of a turn from a (at rest) to b (the plain difference b - a, |b - a|
    <= pi) starting at t_step: accelerate at am, coast at wm if it is reached (trapezoid),
    decelerate at am (the triangle when |b - a| <= wm^2 / am)."""
    d, s, u = abs(b - a), math.copysign(1.0, b - a), t - t_step
    if u <= 0.0:
        return a
    if d <= wm * wm / am:
        tp = math.sqrt(d / am)
        x = (0.5 * am * u * u if u < tp else d - 0.5 * am * (2 * tp - u) ** 2 if u < 2 * tp
             else d)
    else:
        ta, tc = wm / am, d / wm - wm / am
        x = (0.5 * am * u * u if u < ta else 0.5 * am * ta * ta + wm * (u - ta) if u < ta + tc
             else d - 0.5 * am * (2 * ta + tc - u) ** 2 if u < 2 * ta + tc else d)
    return a + s * x


def corners(t_step, a, b, wm, am):
    """The profile's phase boundaries (where sigma'' jumps)."""
    d = abs(b - a)
    if d <= wm * wm / am:
        tp = math.sqrt(d / am)
        return [t_step, t_step + tp, t_step + 2 * tp]
    ta, tc = wm / am, d / wm - wm / am
    return [t_step, t_step + ta, t_step + ta + tc, t_step + 2 * ta + tc]


def reference(t_end, bank):
    """(r, longitude, latitude, v, gamma, heading) at t_end of the paper's entry flown with
    bank(t), solve_ivp rtol 1e-10 between the profile's corners."""
    t_step, a, b, wm, am = bank
    cd0 = ref.MASS / (ref.BETA * ref.AREA)
    kd, kl = ref.AREA * cd0 / (2 * ref.MASS), ref.AREA * ref.LD * cd0 / (2 * ref.MASS)
    y = ref.initial_state(126.1e3, 6750.0, -14.4 * D, 0.0, 0.0, 90.0 * D)
    edges = [0.0, *corners(t_step, a, b, wm, am), t_end]
    for lo, hi in zip(edges[:-1], edges[1:]):
        sol = solve_ivp(lambda t, yy: ref._rhs(t, yy, flown(t, *bank), kd, kl, ref.RHO0),
                        (lo, hi), y, method="DOP853", rtol=1e-10, atol=1e-6)
        y = sol.y[:, -1]
    return ref.spherical(y)


# ---- parameters ---------------------------------------------------------------------------

def test_limits_are_checked_and_default_to_instantaneous():
    assert PlantParameters().bank_rate_limit == PlantParameters().bank_acceleration_limit == 0.0
    assert PlantParameters(**ISSUE).problems() == []
    for name, value in (("bank_rate_limit", -0.1), ("bank_rate_limit", math.nan),
                        ("bank_acceleration_limit", math.inf)):
        problems = PlantParameters(**{name: value}).problems()
        assert problems == [f"{name} = {value}: must be a finite number >= 0 (0: no limit)"]
        with pytest.raises(ValueError, match=name):
            EntryFlight(PlantParameters(**{name: value}))


# ---- the Python plant FMU against the independent reference -------------------------------

def fly_components(comp, params, command, t_end, h, bank_input="bank_angle", scale=1.0):
    """Step one plant component by hand: command(t) held over each [t, t + h]; returns the
    outputs after every step as a dict of arrays (and the command times)."""
    comp.initialize(0.0, params)
    handles = comp.input_handles([bank_input])
    names = comp.output_names
    rows = []
    for k in range(round(t_end / h)):
        t = k * h
        comp.set_inputs(handles, [scale * command(t)])
        comp.do_step(t, h)
        rows.append(comp.get_outputs())
    return {n: np.array(col) for n, col in zip(names, zip(*rows))}


@pytest.mark.fmu
@pytest.mark.parametrize("limits", [(20.0, 5.0), (20.0, 3.0)], ids=["trapezoid", "triangle"])
def test_python_plant_fmu_flies_a_bank_step_as_the_independent_reference(plant_fmu, limits):
    """60 deg -> -60 deg at t = 50 s (through lift up, 120 deg), flown to t = 150 s at
    h = 0.1 s. 20 deg/s, 5 deg/s^2: a trapezoid (4 s, 2 s, 4 s; its corners on the RK4 grid);
    20 deg/s, 3 deg/s^2: a triangle (2 x 6.32 s, corners inside RK4 steps). Measured
    against the reference: latitude within 1.3e-11 rad, longitude 7e-12 rad, heading 1.1e-10
    rad, radius 2.1e-6 m, speed 1.9e-7 m/s; the flown bank at the communication points
    within 3.6e-15 rad of the closed form."""
    wm, am = limits[0] * D, limits[1] * D
    bank = (50.0, 60.0 * D, -60.0 * D, wm, am)
    comp = open_component("plant", plant_fmu)
    try:
        out = fly_components(comp, {"bank_rate_limit": wm, "bank_acceleration_limit": am},
                             lambda t: bank[1] if t < bank[0] - 1e-9 else bank[2], 150.0, 0.1)
    finally:
        comp.close()
    times = out["state_time"]
    expected_bank = np.array([flown(t, *bank) for t in times])
    assert np.max(np.abs(out["bank_angle_flown"] - expected_bank)) < 1e-13
    r, lon, lat, v, _gamma, heading = reference(150.0, bank)
    assert abs(out["latitude"][-1] - lat) < 5e-11
    assert abs(out["longitude"][-1] - lon) < 5e-11
    assert abs(out["heading"][-1] - heading) < 5e-10
    assert abs(out["radius"][-1] - r) < 1e-5
    assert abs(out["velocity"][-1] - v) < 1e-6
    # the test can tell the actuator from an instantaneous bank: the step flown at once
    # ends 4e-5 rad (triangle: 1e-4 rad) of heading away
    instant = reference(150.0, (50.0, 60.0 * D, -60.0 * D, 1e6, 1e6))
    assert abs(out["heading"][-1] - instant[5]) > 1e-5


# ---- independent of the communication step -------------------------------------------------

def _command(t):
    """60 deg, reversed to -60 deg at 50 s, to 170 deg at 100 s (the short way: through
    180 deg, lift down), to -170 deg at 150 s (20 deg through 180 deg)."""
    return (60.0 if t < 50.0 - 1e-9 else -60.0 if t < 100.0 - 1e-9 else
            170.0 if t < 150.0 - 1e-9 else -170.0) * D


def test_the_flight_does_not_depend_on_the_communication_step():
    """The command held over each whole second, flown in one step of 1 s or ten of 0.1 s
    (the same RK4 substeps): the profile restarts from a moving actuator at every step of
    the second flight. Measured at the trigger: downrange 7.1e-9 m, crossrange 3.6e-10 m,
    heading 3.8e-15 rad, trigger time 1.6e-12 s apart; the flown bank at every second within
    3.6e-15 rad."""
    p = PlantParameters(**ISSUE)
    one, ten = EntryFlight(p), EntryFlight(p)
    k = 0
    while not one.ended:
        sigma = _command(float(k))
        one.advance(k + 1.0, sigma)
        for j in range(10):
            ten.advance(k + (j + 1) / 10.0, sigma)
        if not one.ended:
            assert abs(one.bank_flown - ten.bank_flown) < 1e-14, k
        k += 1
    a, b = one.outputs(), ten.outputs()
    assert a["termination"] == b["termination"] == 1
    assert abs(a["downrange"] - b["downrange"]) < 1e-7
    assert abs(a["crossrange"] - b["crossrange"]) < 1e-8
    assert abs(a["heading"] - b["heading"]) < 1e-13
    assert abs(a["state_time"] - b["state_time"]) < 1e-9
    # and the actuator did fly this flight: at 105 s the bank is on its way from -60 deg to
    # 170 deg the short way, through -120 deg (4 s at 5 deg/s^2, then 1 s at 20 deg/s)
    on_the_way = EntryFlight(p)
    for k in range(105):
        on_the_way.advance(k + 1.0, _command(float(k)))
    assert on_the_way.bank_flown / D == pytest.approx(-120.0, abs=1e-9)


# ---- the C plant mirrors it ----------------------------------------------------------------

COMPARED = (("downrange", "downrange", 1e-5), ("crossrange", "crossrange", 1e-5),
            ("latitude", "latitude", 1e-12), ("longitude", "longitude", 1e-12),
            ("heading", "chi", 1e-12), ("altitude", "altitude", 1e-5),
            ("bank_angle_flown", "bank_angle_flown", 1e-12))


@pytest.mark.fmu
@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_c_plant_flies_a_reversing_command_as_the_python_plant(plant_fmu, native_plant_fmu,
                                                              native_fmi3, version):
    """_command (three reversals, two through 180 deg) under the issue's 20 deg/s, 5 deg/s^2,
    h = 0.5 s (five RK4 substeps of 0.1 s, profile corners inside them), to t = 250 s (the
    trigger ends both before). The C plant gets the command in degrees. Measured: every
    compared output equal to the bit on this machine, FMI 2.0 and 3.0 (the tolerances leave
    room for an FMA-contracting compiler or another libm, as tests/fmu_src/test_c_plant.py)."""
    c_fmu = native_plant_fmu if version == "2.0" else native_fmi3["plant"]
    py, c = open_component("plant", plant_fmu), open_component("plant", c_fmu)
    try:
        a = fly_components(py, ISSUE, _command, 250.0, 0.5)
        b = fly_components(c, ISSUE, _command, 250.0, 0.5, "bank_cmd_deg", DEG_PER_RAD)
    finally:
        py.close()
        c.close()
    assert a["termination"][-1] == b["flight_end"][-1] == 1
    for py_name, c_name, tol in COMPARED:
        assert np.max(np.abs(a[py_name] - b[c_name])) <= tol, py_name
    # the flown bank did pass through 180 deg (the short way from -60 to 170 deg)
    assert np.max(np.abs(a["bank_angle_flown"])) > 172.0 * D  # no command is beyond 170 deg


@pytest.mark.fmu
@pytest.mark.parametrize("which", ["python", "c"])
def test_before_the_first_step_the_flown_bank_is_the_input(plant_fmu, native_plant_fmu, which):
    """The actuator starts at rest on the first command: until the first step the flown bank
    output follows the bank input as set (wrapped to [-pi, pi)); after it, the actuator."""
    fmu, name, scale = ((plant_fmu, "bank_angle", 1.0) if which == "python" else
                        (native_plant_fmu, "bank_cmd_deg", DEG_PER_RAD))
    comp = open_component("plant", fmu)
    try:
        comp.initialize(0.0, ISSUE)
        handles = comp.input_handles([name])
        at = comp.output_names.index("bank_angle_flown")
        for sigma in (0.7, 3.5, -0.2):
            comp.set_inputs(handles, [scale * sigma])
            assert comp.get_outputs()[at] == pytest.approx(_wrapped(sigma), abs=1e-15)
        comp.do_step(0.0, 1.0)
        comp.set_inputs(handles, [scale * 1.2])  # the next command: the bank moves at 1 s
        comp.do_step(1.0, 1.0)
        # 1 s from rest at 5 deg/s^2 towards +1.2 rad: -0.2 rad + 2.5 deg
        assert comp.get_outputs()[at] == pytest.approx(-0.2 + 2.5 * D, abs=1e-14)
    finally:
        comp.close()


@pytest.mark.fmu
@pytest.mark.parametrize("name", sorted(ISSUE))
def test_c_plant_model_exchange_refuses_the_actuator(native_plant_fmu, name):
    """The profile is built per communication step from the held command: Model Exchange
    has no step, so a non-zero limit is refused at initialization, the one log line naming
    the parameter and why."""
    lines = []
    with pytest.raises(Exception, match="ExitInitializationMode"):
        simulate_fmu(str(native_plant_fmu), fmi_type="ModelExchange", stop_time=10.0,
                     start_values={name: ISSUE[name]}, debug_logging=True,
                     logger=lambda *args: lines.append(args[-1].decode()
                                                       if isinstance(args[-1], bytes)
                                                       else str(args[-1])))
    refused = [m for m in lines if "co-simulation only" in m]
    assert len(refused) == 1 and name in refused[0], lines
    assert "\n" not in refused[0]


# ---- the issue's command, as written -------------------------------------------------------

SET = ["--set", f"plant.bank_rate_limit={ISSUE['bank_rate_limit']!r}",
       "--set", f"plant.bank_acceleration_limit={ISSUE['bank_acceleration_limit']!r}"]


@pytest.mark.fmu
def test_run_takes_the_limits_on_the_python_and_the_native_plant(fmu_dir, tmp_path):
    """`entry-cosim run --set plant.bank_rate_limit=... --set plant.bank_acceleration_limit=...`
    with the Python FMUs and with --fmus native: the flown bank is recorded, moves no faster
    than 20 deg/s between communication points, starts at the first command in the row at
    t0 (Python loop for the Python pair, compiled loop for the native), lags the command, and
    both pairs end at the same downrange (measured: equal to the bit at h = 0.1 s; 1e-6 m
    allowed)."""
    from entry_cosim.cli.main import EXIT_OK, run_cli

    summaries = {}
    for fmus in ("python", "native"):
        out = tmp_path / fmus
        extra = ["--fmus", "native"] if fmus == "native" else []
        assert run_cli(["run", "--fmu-dir", str(fmu_dir), "--out", str(out), "--comm-step",
                        "0.5", *extra, *SET]) == EXIT_OK
        summary = json.loads((out / "summary.json").read_text())
        assert summary["parameters"]["plant"] == ISSUE
        with open(out / "trajectory.csv") as fh:
            rows = list(csv.DictReader(fh))
        flown = np.array([float(r["plant.bank_angle_flown [rad]"]) for r in rows])
        cmd = np.array([float(r["controller.bank_angle [rad]"]) for r in rows])
        # the actuator starts at rest on the first command: the row at t0 shows it (the
        # plant is read again after the exchange at t0 set its input; it read 0 before)
        # and holds it until the first step ends
        assert flown[0] == pytest.approx(cmd[0], abs=1e-15)
        assert flown[1] == pytest.approx(cmd[0], abs=1e-15)
        step = np.abs(_wrapped(np.diff(flown)))
        assert np.max(step) <= ISSUE["bank_rate_limit"] * 0.5 * (1 + 1e-12)
        assert np.max(np.abs(_wrapped(flown - cmd))) > 5.0 * D  # it does lag the command
        summaries[fmus] = summary
    assert summaries["python"]["downrange_error_km"] == pytest.approx(
        summaries["native"]["downrange_error_km"], abs=1e-9)


@pytest.mark.fmu
def test_mc_takes_the_limits(fmu_dir, tmp_path):
    """`entry-cosim mc ... --set ...` with the native pair: every run flown with the limits
    (the campaign records them) and a different end than without them."""
    from entry_cosim.cli.main import EXIT_OK, run_cli

    args = ["mc", "--runs", "2", "--workers", "0", "--no-plot", "--no-progress", "--no-floor",
            "--fmu-dir", str(fmu_dir), "--fmus", "native", "--comm-step", "0.5"]
    assert run_cli(args + ["--out", str(tmp_path / "on"), *SET]) == EXIT_OK
    assert run_cli(args + ["--out", str(tmp_path / "off")]) == EXIT_OK
    campaign = json.loads((tmp_path / "on" / "campaign.json").read_text())
    assert campaign["parameters"]["plant"] == ISSUE
    ends = {}
    for case in ("on", "off"):
        with open(tmp_path / case / "runs.csv") as fh:
            rows = list(csv.DictReader(fh))
        assert [r["status"] for r in rows] == ["ok", "ok"]
        ends[case] = [float(r["downrange_error_km"]) for r in rows]
    assert all(abs(a - b) > 1e-3 for a, b in zip(ends["on"], ends["off"]))


@pytest.mark.fmu
@pytest.mark.parametrize("which", ["python", "c", "c3"])
@pytest.mark.parametrize("command", [math.pi, -math.pi])
def test_a_half_turn_command_turns_the_negative_way_in_both_plants(plant_fmu, native_plant_fmu,
                                                                    native_fmi3, which,
                                                                    command):
    """The shorter way round has a tie at exactly 180 deg; the documented rule (the error
    wrapped to [-pi, pi)) breaks it negative. From rest at 0, a command of +pi or -pi: after
    1 s at 5 deg/s^2 the flown bank is -2.5 deg in the Python plant and in the C plant (its
    own wrap_angle, FMI 2.0 and 3.0), not +2.5 deg."""
    fmu, name, scale = {"python": (plant_fmu, "bank_angle", 1.0),
                        "c": (native_plant_fmu, "bank_cmd_deg", DEG_PER_RAD),
                        "c3": (native_fmi3["plant"], "bank_cmd_deg", DEG_PER_RAD)}[which]
    comp = open_component("plant", fmu)
    try:
        comp.initialize(0.0, ISSUE)
        handles = comp.input_handles([name])
        at = comp.output_names.index("bank_angle_flown")
        comp.set_inputs(handles, [0.0])
        comp.do_step(0.0, 1.0)
        comp.set_inputs(handles, [scale * command])
        comp.do_step(1.0, 1.0)
        assert comp.get_outputs()[at] == pytest.approx(-2.5 * D, abs=1e-14)
    finally:
        comp.close()
