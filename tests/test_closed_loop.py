"""The paper's closed loop through the real FMUs and the master, against independent references."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from entry_cosim import experiment as ex
from entry_cosim.component import FmuComponent
from entry_cosim.master import Master, Settings
from entry_cosim.monolithic import sampled_data_loop
from entry_cosim.plant import Coefficients, PlantParameters, derivatives

pytestmark = pytest.mark.fmu

DISPERSED = {"density_factor": 1.1, "cd_factor": 0.9}


def fly(loop, fmu_dir, **kw):
    plant = kw.pop("plant", {})
    return ex.run(ex.EntryExperiment(fmu_dir=fmu_dir, plant_parameters=plant, **kw), master=loop)


@pytest.mark.parametrize("drag_rate,paper_km", [("measured", 0.00475), ("observer", 0.0722)])
def test_nominal_downrange_error_beats_the_paper(loop, fmu_dir, drag_rate, paper_km):
    """Paper, Section 4: downrange errors 0.00475 km (state feedback), 0.0722 km (observer)."""
    run = fly(loop, fmu_dir, drag_rate=drag_rate, comm_step=0.1)
    s = run.summary
    assert s["termination"] == "velocity-trigger"
    assert s["scheme"] == "gauss-seidel"
    assert abs(s["downrange_error_km"]) < paper_km
    assert abs(s["final_velocity_mps"] - 503.0) < 1e-6
    assert abs(s["altitude_error_km"]) < 0.01  # the reference ends at 10 km


@pytest.mark.parametrize("comm_step", [0.1, 1.0])
def test_dispersed_case_matches_monolithic_sampled_data_loop(loop, fmu_dir, comm_step):
    """Co-simulation vs. one solve_ivp (DOP853, rtol 1e-11) of the same sampled-data loop:
    within 10 m downrange and 2 m altitude (issue requirement; measured: micrometres)."""
    run = fly(loop, fmu_dir, plant=DISPERSED, comm_step=comm_step)
    mono = sampled_data_loop(PlantParameters(**DISPERSED), comm_step=comm_step)
    assert run.summary["termination"] == mono.ended_by == "velocity-trigger"
    dr = run.summary["final_downrange_km"] * 1e3 - mono.downrange
    dh = run.summary["final_altitude_km"] * 1e3 - mono.altitude
    assert abs(dr) < 10.0, dr
    assert abs(dh) < 2.0, dh
    assert abs(run.summary["final_time_s"] - mono.final_time) < 1e-3
    # The dispersion is real: it moves the end point by far more than the tolerance.
    nominal = fly(loop, fmu_dir, comm_step=comm_step)
    assert abs(run.summary["final_downrange_km"] - nominal.summary["final_downrange_km"]) > 0.1


def test_jacobi_is_the_loop_with_one_step_of_measurement_delay(loop, fmu_dir):
    run = fly(loop, fmu_dir, drag_rate="measured", scheme="jacobi", comm_step=0.1)
    mono = sampled_data_loop(measured_drag_rate=True, comm_step=0.1, measurement_delay=True)
    assert abs(run.summary["final_downrange_km"] * 1e3 - mono.downrange) < 1.0
    assert abs(run.summary["final_altitude_km"] * 1e3 - mono.altitude) < 0.5
    gs = fly(loop, fmu_dir, drag_rate="measured", comm_step=0.1)
    assert abs(gs.summary["final_downrange_km"] - run.summary["final_downrange_km"]) > 0.05


def test_gauss_seidel_command_uses_plant_outputs_of_the_same_instant(loop, fmu_dir):
    """Zero delay: the controller's recorded error at t_k is D(t_k) - D*(t_k)."""
    run = fly(loop, fmu_dir, comm_step=0.5)
    col = run.result.columns
    synced = col["plant.state_time"] == run.result.time
    x1 = (col["plant.drag_accel"] - col["controller.drag_ref"])[synced]
    assert np.allclose(col["controller.drag_error"][synced], x1, rtol=0, atol=1e-12)
    assert np.array_equal(run.result.time, np.arange(len(run.result.time)) * 0.5)


def _open_loop_plant(plant_fmu, comm_step, bank):
    comp = FmuComponent("plant", plant_fmu)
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
    """Constant bank 60 deg: downrange at the trigger within 1 m of solve_ivp (rtol 1e-12)."""
    bank = math.radians(60.0)
    p = PlantParameters()
    c = Coefficients(p)

    def trigger(t, x):
        return x[3] - p.trigger_velocity

    trigger.terminal, trigger.direction = True, -1
    x0 = [p.planet_radius + p.initial_altitude, 0.0, 0.0, p.initial_velocity,
          p.initial_flight_path_angle, p.initial_heading]
    sol = solve_ivp(lambda t, x: derivatives(t, x, bank, c), (0, 2000), x0, method="DOP853",
                    rtol=1e-12, atol=1e-9, events=trigger)
    xf = sol.y_events[0][0]
    res = _open_loop_plant(plant_fmu, comm_step, bank)
    assert res.final("plant.termination") == 1
    assert abs(res.final("plant.downrange") - p.planet_radius * xf[1]) < 1.0
    assert abs(res.final("plant.altitude") - (xf[0] - p.planet_radius)) < 1.0
    assert abs(res.final("plant.state_time") - sol.t_events[0][0]) < 1e-3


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
