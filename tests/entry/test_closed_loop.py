"""The paper's closed loop through the real FMUs and the master, against independent references."""

from __future__ import annotations

import math

import numpy as np
import pytest

from entry_cosim.entry import experiment as ex
from entry_cosim.entry import fly as flight
from entry_cosim.entry.summary import at_communication_time
from entry_cosim.components.factory import open_component
from entry_cosim.master.algorithm import Master, Settings
from tests.oracles.monolithic import sampled_data_loop
from entry_cosim.plant import PlantParameters

from ..oracles import paper_reference as pr

pytestmark = pytest.mark.fmu

DISPERSED = {"density_factor": 1.1, "cd_factor": 0.9}


def fly(loop, fmu_dir, **kw):
    plant = kw.pop("plant", {})
    return flight.run(ex.EntryExperiment(fmu_dir=fmu_dir, plant_parameters=plant, **kw), master=loop)


@pytest.mark.parametrize("drag_rate,paper_km", [("measured", 0.00475), ("observer", 0.0722)])
def test_nominal_downrange_error_beats_the_paper(loop, fmu_dir, drag_rate, paper_km):
    """Paper, Section 4: downrange errors 0.00475 km (state feedback), 0.0722 km (observer)."""
    run = fly(loop, fmu_dir, drag_rate=drag_rate, comm_step=0.1)
    s = run.summary
    assert s["termination"] == "velocity-trigger"
    assert s["scheme"] == "gauss-seidel"
    assert abs(s["downrange_error_km"]) < paper_km
    assert abs(s["final_velocity_mps"] - 503.0) < 1e-9
    # the value itself, from the paper's equations (measured agreement: 0.4-1.3 um, 40 nm)
    ref = pr.closed_loop(pr.Vehicle(), h=0.1, observer=drag_rate == "observer")
    assert abs(s["downrange_error_km"] * 1e3 - (ref.downrange - pr.TARGET_DOWNRANGE_M)) < 1.5e-5
    assert abs(s["altitude_error_km"] * 1e3 - (ref.altitude - pr.TABLE_1["hf_m"])) < 5e-7
    readme_m = {"measured": (-1.43, -0.04), "observer": (-2.28, -0.07)}[drag_rate]
    assert s["downrange_error_km"] * 1e3 == pytest.approx(readme_m[0], abs=0.005)
    assert s["altitude_error_km"] * 1e3 == pytest.approx(readme_m[1], abs=0.005)


@pytest.mark.parametrize("comm_step,scheme", [(0.1, "gauss-seidel"), (1.0, "gauss-seidel"),
                                              (0.1, "jacobi")])
def test_dispersed_case_matches_the_papers_equations(loop, fmu_dir, comm_step, scheme):
    """Density x1.1, C_D x0.9, observer: the co-simulation through the FMUs against
    tests/oracles/paper_reference.py, the same sampled-data loop written again from the paper's
    equations (no code shared with entry_cosim.plant or .controller) and integrated by
    DOP853 at rtol 1e-12 (Jacobi: the command from the plant state one step old).
    Measured: 1.27-1.35 um downrange, 40-44 nm altitude, 1.2 ns in time (the plant's RK4
    truncation error at its 0.1 s step); the tolerances are about ten times that."""
    run = fly(loop, fmu_dir, plant=DISPERSED, comm_step=comm_step, scheme=scheme)
    ref = pr.closed_loop(pr.Vehicle(**DISPERSED), h=comm_step, scheme=scheme)
    s = run.summary
    assert s["termination"] == "velocity-trigger"
    assert s["communication_steps"] == ref.samples
    assert abs(s["final_downrange_km"] * 1e3 - ref.downrange) < 1.5e-5
    assert abs(s["final_altitude_km"] * 1e3 - ref.altitude) < 5e-7
    assert abs(s["final_time_s"] - ref.time) < 1.5e-8
    assert abs(s["downrange_error_km"] - (ref.downrange - pr.TARGET_DOWNRANGE_M) / 1e3) < 1.5e-8
    if (comm_step, scheme) == (0.1, "gauss-seidel"):  # docs/results.md: 1.607 km short, 93 m low
        assert s["downrange_error_km"] == pytest.approx(-1.607, abs=5e-4)
        assert s["altitude_error_km"] == pytest.approx(-0.093, abs=5e-4)
    # The dispersion is real: it moves the end point by far more than the tolerance.
    nominal = pr.closed_loop(pr.Vehicle(), h=comm_step, scheme=scheme)
    assert abs(nominal.downrange - ref.downrange) > 100.0


def test_dispersed_case_matches_monolithic_sampled_data_loop(loop, fmu_dir):
    """cosim.monolithic (which shares the physics with the FMUs) agrees too: measured
    1.3 um downrange, 40 nm altitude at h = 0.1 s."""
    run = fly(loop, fmu_dir, plant=DISPERSED, comm_step=0.1)
    mono = sampled_data_loop(PlantParameters(**DISPERSED), comm_step=0.1)
    assert run.summary["termination"] == mono.ended_by == "velocity-trigger"
    assert abs(run.summary["final_downrange_km"] * 1e3 - mono.downrange) < 1.5e-5
    assert abs(run.summary["final_altitude_km"] * 1e3 - mono.altitude) < 5e-7


def test_jacobi_is_the_loop_with_one_step_of_measurement_delay(loop, fmu_dir):
    """Measured drag rate: against the paper's equations with the one-step delay (measured:
    0.4 um downrange); Gauss-Seidel ends elsewhere by far more."""
    run = fly(loop, fmu_dir, drag_rate="measured", scheme="jacobi", comm_step=0.1)
    ref = pr.closed_loop(pr.Vehicle(), h=0.1, observer=False, scheme="jacobi")
    assert abs(run.summary["final_downrange_km"] * 1e3 - ref.downrange) < 1.5e-5
    assert abs(run.summary["final_altitude_km"] * 1e3 - ref.altitude) < 5e-7
    gs = pr.closed_loop(pr.Vehicle(), h=0.1, observer=False)
    # docs/results.md: -597 m (Jacobi) against -1.43 m (Gauss-Seidel) at h = 0.1 s
    assert abs(gs.downrange - ref.downrange) > 500.0


def test_gauss_seidel_command_uses_plant_outputs_of_the_same_instant(loop, fmu_dir):
    """Zero delay: the controller's recorded error at t_k is D(t_k) - D*(t_k)."""
    run = fly(loop, fmu_dir, comm_step=0.5)
    col = run.result.columns
    synced = at_communication_time(col["plant.state_time"], run.result.time)
    assert synced.sum() == len(synced) - 1  # all but the trigger row
    x1 = (col["plant.drag_accel"] - col["controller.drag_ref"])[synced]
    assert np.allclose(col["controller.drag_error"][synced], x1, rtol=0, atol=1e-12)
    assert np.array_equal(run.result.time, np.arange(len(run.result.time)) * 0.5)


def _open_loop_plant(plant_fmu, comm_step, bank):
    comp = open_component("plant", plant_fmu)
    try:
        master = Master([comp], [])
        # no controller: drive the bank input through the parameters-free input start value
        res = master.run(Settings(comm_step=comm_step, stop_signal=("plant", "termination")),
                         {"plant": {"bank_angle": bank}})
    finally:
        comp.close()
    return res


@pytest.mark.parametrize("comm_step", [0.01, 1.0])
def test_plant_fmu_open_loop_independent_of_comm_step(plant_fmu, comm_step):
    """Constant bank 60 deg, the paper's entry, against the paper's equations
    (tests/oracles/paper_reference.py, DOP853 at rtol 1e-12). Measured: 0.3 um downrange,
    8 nm altitude, 2e-10 s; the tolerances are about ten times that."""
    bank = math.radians(60.0)
    ref = pr.open_loop(pr.Vehicle(), bank)
    res = _open_loop_plant(plant_fmu, comm_step, bank)
    assert res.final("plant.termination") == 1
    assert abs(res.final("plant.downrange") - ref.downrange) < 4e-6
    assert abs(res.final("plant.downrange") - pr.R0 * ref.state[1]) < 4e-6  # on the equator
    assert abs(res.final("plant.altitude") - ref.altitude) < 1e-7
    assert abs(res.final("plant.state_time") - ref.time) < 3e-9


@pytest.mark.parametrize("comm_step", [0.1, 1.0])
def test_latency_of_one_period_is_a_pure_command_delay(loop, fmu_dir, comm_step):
    """--latency T_c under Gauss-Seidel against a monolithic solve_ivp of the sampled loop
    whose command, computed at t_k from the sample, observer and reference at t_k, is
    applied over [t_(k+1), t_(k+2)]: micrometres apart (measured 1.3e-6 m downrange at
    0.1 s, 2.0e-6 m at 1 s, 5e-8 m altitude; the tolerance is ten times that)."""
    run = fly(loop, fmu_dir, plant=DISPERSED, comm_step=comm_step, latency=comm_step)
    mono = sampled_data_loop(PlantParameters(**DISPERSED), comm_step=comm_step,
                             command_delay=True)
    assert run.summary["termination"] == mono.ended_by == "velocity-trigger"
    assert run.summary["latency_s"] == comm_step
    dr = run.summary["final_downrange_km"] * 1e3 - mono.downrange
    dh = run.summary["final_altitude_km"] * 1e3 - mono.altitude
    assert abs(dr) < 2e-5 and abs(dh) < 1e-6, (dr, dh)
    # the delay is real (it moves the end by far more than that), and it is not Jacobi,
    # whose command comes from the previous sample but the observer and reference of now
    zero = fly(loop, fmu_dir, plant=DISPERSED, comm_step=comm_step)
    jacobi = fly(loop, fmu_dir, plant=DISPERSED, comm_step=comm_step, scheme="jacobi")
    assert abs(run.summary["final_downrange_km"] - zero.summary["final_downrange_km"]) > 1e-3
    assert abs(run.summary["final_downrange_km"] - jacobi.summary["final_downrange_km"]) > 0.1


@pytest.mark.parametrize("method", ["exact", "euler", "rk4"])
def test_jittered_samples_reach_each_observer_discretization(loop, fmu_dir, method):
    """With jitter, the guidance FMU is stepped by the actual elapsed time between its
    samples, and each discretization uses it: its observer states follow the recursion
    xh(j+1) = Phi(dt_j) xh(j) + Gamma(dt_j) x1(j) with the actual dt_j (recomputed here
    with controller.discretize) to rounding, and not with the nominal period."""
    from entry_cosim.controller import discretize, observer_matrices

    run = fly(loop, fmu_dir, comm_step=0.1, controller_period=0.5, jitter=0.2, jitter_seed=4,
              controller_parameters={"observer_discretization": method})
    res = run.result
    rows = res.samples["controller"]
    dt = np.diff(res.time[rows])
    assert len(set(np.round(dt, 9))) > 3  # the samples really are jittered
    assert np.all(np.abs(dt - 0.5) <= 0.4 + 1e-9)
    m, n = observer_matrices(1.982, 3.0, 5.0, 2.0, 1.0, 0.481)
    x1 = res["controller.drag_error"][rows]
    z = np.array([res["controller.drag_error_estimate"][rows],
                  res["controller.drag_rate_error_estimate"][rows]])
    worst = nominal_worst = 0.0
    for j in range(len(rows) - 2):
        phi, gam = discretize(m, n, dt[j], method)
        pred = phi @ z[:, j] + gam * x1[j]
        worst = max(worst, float(np.max(np.abs(pred - z[:, j + 1]) / (1e-3 + np.abs(z[:, j + 1])))))
        phi0, gam0 = discretize(m, n, 0.5, method)
        pred0 = phi0 @ z[:, j] + gam0 * x1[j]
        nominal_worst = max(nominal_worst, float(np.max(np.abs(pred0 - z[:, j + 1])
                                                        / (1e-3 + np.abs(z[:, j + 1])))))
    assert worst < 1e-9, worst
    assert nominal_worst > 1e-3  # the nominal period would not reproduce them


def test_lateral_logic_lands_on_the_target_plane_in_both_pairs(fmu_dir, native_plant_fmu,
                                                              native_guidance_fmu):
    """The paper's nominal flight turns to one side: it ends 42.5 km off the entry plane (the
    target lies on it, 12.2 deg east along the equator). With the lateral logic (its
    defaults) it ends 0.145 km off after 4 reversals (measured; energy indexing and the
    range update: 0.52 km, 5 reversals), the bank signed and its magnitude in the margin.
    The Python pair and the native pair fly the same flight: reversals at the same samples,
    downrange and altitude equal to the bit, crossrange within 8e-14 km, the bank within
    2.3e-12 rad (measured; the observer's last bits, tests/controller/test_computer_spec.py)."""
    runs = {}
    for fmus, extra in (("python", {}), ("native", {"plant_fmu": native_plant_fmu,
                                                  "controller_fmu": native_guidance_fmu})):
        for lateral in (False, True):
            runs[fmus, lateral] = flight.run(ex.EntryExperiment(
                fmu_dir=fmu_dir, fmus=fmus, controller_parameters={"lateral": lateral},
                **extra))
    for fmus in ("python", "native"):
        off, on = runs[fmus, False], runs[fmus, True]
        assert off.summary["termination"] == on.summary["termination"] == "velocity-trigger"
        assert abs(off.summary["crossrange_km"]) > 40.0
        assert abs(on.summary["crossrange_km"]) < 0.5
        bank = off.result.columns["controller.bank_angle"]
        assert (bank >= 0.0).all() and not off.result.columns["controller.bank_reversals"].any()
        col = on.result.columns
        reversals = col["controller.bank_reversals"]
        assert 1 <= reversals[-1] <= 6
        bank = col["controller.bank_angle"]
        assert (bank < 0).any() and (bank > 0).any()
        margin = math.radians(10.0)
        assert (np.abs(bank) >= margin).all() and (np.abs(bank) <= math.pi - margin).all()
        # the target offset near the trigger is about the crossrange (measured: 0.085 km
        # apart: the offset is the crossrange abeam of the target, the other the trigger's)
        assert abs(col["controller.target_offset"][-1] / 1e3
                   - on.summary["crossrange_km"]) < 0.15
    py, c = runs["python", True], runs["native", True]
    assert np.array_equal(py.result.columns["controller.bank_reversals"],
                          c.result.columns["controller.bank_reversals"])
    for key in ("downrange_error_km", "altitude_error_km"):
        assert py.summary[key] == c.summary[key], key
    assert abs(py.summary["crossrange_km"] - c.summary["crossrange_km"]) < 1e-12
    assert np.max(np.abs(py.result.columns["controller.bank_angle"]
                         - c.result.columns["controller.bank_angle"])) < 1e-10
