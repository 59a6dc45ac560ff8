"""The guidance that knows its actuator (controller/bank_model.py) in the vectorised
prototype of benchmarks/lateral_study.py, against today's guidance, on the paper's draws.

    python benchmarks/actuator_study.py [--runs 1000] [--json benchmarks/results_actuator.json]
    python benchmarks/actuator_study.py --timing [--runs 200]
                                        [--json benchmarks/results_actuator_timing.json]

fly() is lateral_study.fly with the guidance's actuator model (`aware`: the limits the
guidance is told, `rate` [rad/s] and `accel` [rad/s^2]), written for arrays as
controller/bank_model.py and controller/computer.py do it: the law on the drag error
predicted over the horizon rate/accel with the model's bank under the command sent, a
reversal's way round chosen by its lift cost and kept until the model's bank has crossed,
the command within LEAD of the model's bank, the cheap-swing rule in slew time, the
observer told the saturation (g0 u - nu on its x2 channel; `feed` = 1: also the model's
lift shortfall). The plant's actuator starts at rest on the first command (as the plant
FMUs' does; lateral_study.fly starts it at 0). Checked against the scalar computer
(controller/computer.py) flying plant/flight.py: check_scalar(), run first by main().

Ablations (`aware` keys): direction = "short" (the shorter way always), horizon = 0 (no
prediction), feed = 1.

--timing sweeps the guidance period T and the observer's eps for the lateral_timing.py
cases (today's guidance: that file's results) with the actuator-aware guidance, plant and
guidance at the same limits, for the two actuator settings of TIMING_ACTUATORS and the
instantaneous bank (where the aware guidance is today's).

    python benchmarks/actuator_study.py --predict [--runs 50] [--only WORD ...]
    python benchmarks/actuator_study.py --merge PART.json ... [--update-docs]

--predict is the stability map (docs/lateral.md): for each column of COLUMNS and eps, the
sample-rate limit T* (the drag-tracking RMS reaching CRITERION x its T = 0.1 s value) as
controller/timing.reduced_loop_rms predicts it from the T = 0.1 s flight (fly(trace=True))
and as the flights give it, both searched by period_limit (coarse grid, then bisection on
the 0.1 s multiples); --only runs some columns into a scratch part, --merge joins parts
into results_lateral_stability.json (a part on other draws kept beside the map as a check).
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
import time
from pathlib import Path

import numpy as np
from results_files import UPDATE_DOCS_HELP, results_path, write_results
from entry_cosim.studies.campaign.config import PAPER_MC_GAINS
from entry_cosim.controller.bank_model import LEAD
from entry_cosim.controller.guidance import GuidanceGains as Gains
from entry_cosim.controller.guidance import GuidanceModel
from entry_cosim.controller.lateral import LateralSettings, observer_mismatch_gain
from entry_cosim.controller.modes import K_MAX, K_MIN, RangeUpdateSettings
from entry_cosim.controller.observer import discretize, observer_matrices
from entry_cosim.controller.reference import ReferenceProfile
from entry_cosim.controller import timing  # noqa: E402
from entry_cosim.controller.timing import (actuator_period_limit, forcing_from_trace,
                                           reduced_loop_rms)
from entry_cosim.entry.summary import TARGET_ALTITUDE, TARGET_DOWNRANGE
from entry_cosim.plant.actuator import reversal_time
from entry_cosim.plant.parameters import PlantParameters

sys.path.insert(0, str(Path(__file__).resolve().parent))
from lateral_study import (ACCEL_5, RATE_20, EnergyTable, actuator_state,  # noqa: E402
                           actuator_vec, derivs, draws, floor, stats)
from lateral_timing import case_stats  # noqa: E402

H = 0.1
TWO_PI = 2.0 * math.pi
DEG = math.pi / 180.0
AWARE = {"rate": RATE_20, "accel": ACCEL_5, "direction": "commit", "horizon": None,
         "feed": 0.0, "implicit": True}
# the timing sweep's actuators (plant and guidance told the same): the issue's, and one
# twice as fast
TIMING_ACTUATORS = {"20deg/s,5deg/s2": (RATE_20, ACCEL_5),
                    "40deg/s,10deg/s2": (2 * RATE_20, 2 * ACCEL_5)}
PERIODS = (0.1, 0.3, 0.6, 1.0, 1.5, 2.0, 3.0, 4.0)
EPSILONS = (0.3, 0.481, 1.0, 2.0)


wrap = timing.wrap_angle
# controller/bank_model's slew, its mean cos and its lift cost, for arrays
profile_e, lift_cost, mean_cos = timing.slew_profile, timing.slew_lift_cost, timing.slew_mean_cos


def duration(prof):
    return prof[0] + prof[1] + prof[2]


def swing_ok(aw, sm, wm, reversed_target):
    """The model's slew time to the reversed bank, the faster way round."""
    e1 = wrap(reversed_target - sm)
    e2 = e1 - np.where(e1 >= 0, TWO_PI, -TWO_PI)
    return np.minimum(duration(profile_e(e1, wm, aw['rate'], aw['accel'])),
                      duration(profile_e(e2, wm, aw['rate'], aw['accel'])))


def _offset(x, radius, tx, ty):
    """The crossrange offset [m] of the state x from the target plane (fly's lateral logic)."""
    _r, lon, lat, _v, _g, chi = x
    ch, sh = np.cos(chi), np.sin(chi)
    ct, st, cp, sp = np.cos(lat), np.sin(lat), np.cos(lon), np.sin(lon)
    rv = (ct * cp, ct * sp, st)
    vv = (-ch * st * cp - sh * sp, -ch * st * sp + sh * cp, ch * ct)
    nx = rv[1] * vv[2] - rv[2] * vv[1]
    ny = rv[2] * vv[0] - rv[0] * vv[2]
    return radius * np.arcsin(np.clip(nx * tx + ny * ty, -1, 1))


def fly(factors: np.ndarray, *, lateral: LateralSettings | None = None, rate: float = 0.0,
        accel: float = 0.0, aware: dict | None = None, constant_bank: float | None = None, flown_observer: bool = False,
        stop_time: float = 1000.0, record: bool = False, period: float = H,
        gains: dict | None = None, window: float = 15.0, trace: bool = False) -> dict:
    """All draws at once; returns the trigger states and counters (arrays over the draws).
    period: the guidance period T (a whole number of plant steps H; the observer
    discretized, the range update filtered and the command held over T); gains: the
    guidance gains (default the Monte Carlo gains). The observer's drag-rate estimate error
    (estimate minus the true drag rate at each sample) is split into the samples less than
    `window` [s] after a reversal and the others ("obs_*" arrays).
    With lateral logic, draw 0 is also sampled by controller/lateral.LateralLogic with the
    same inputs, and its sign must equal the arrays' at every step (the rewrite is checked
    against the module, not trusted).
    trace: also out["forcing"], the flight's trajectory and the guidance's inputs at every
    guidance sample (at period H, every plant step: what timing.forcing_from_trace builds
    controller/timing.reduced_loop_rms's LoopForcing from)."""
    p = PlantParameters()
    n = len(factors)
    mass_f, dens_f, cl_f, cd_f = factors.T
    cd0 = p.mass / (p.ballistic_coefficient * p.reference_area)
    k_drag = p.reference_area * cd0 * cd_f / (2 * p.mass * mass_f)
    k_lift = p.reference_area * p.lift_to_drag * cd0 * cl_f / (2 * p.mass * mass_f)
    rho0 = p.density_surface * dens_f
    x = np.array([np.full(n, p.planet_radius + p.initial_altitude), np.zeros(n), np.zeros(n),
                  np.full(n, p.initial_velocity), np.full(n, p.initial_flight_path_angle),
                  np.full(n, p.initial_heading)])
    gm = GuidanceModel()
    gains = dict(PAPER_MC_GAINS, **(gains or {}))
    n_per = round(period / H)
    if n_per < 1 or abs(n_per * H - period) > 1e-9:
        raise ValueError(f"period = {period} s: must be a whole number of {H} s steps")
    e0, a_, b_ = gains["eps0"], gains["a"], gains["b"]
    m_obs, n_obs = observer_matrices(a_, b_, e0, gains["l1"], gains["l2"], gains["eps"])
    phi, gam = discretize(m_obs, n_obs, period, "exact")
    gam_d = observer_mismatch_gain(m_obs, period)
    table = EnergyTable(ReferenceProfile.load())
    ru = RangeUpdateSettings()
    alpha = 1.0 - math.exp(-period / ru.time_constant)
    obs = {f"obs_{k}": np.zeros(n) for k in ("sq_in", "n_in", "max_in", "sq_out", "n_out",
                                                "max_out", "peak_rate", "x1_sq",
                                                "samples", "full_swings", "step_sum",
                                                "step_n")}
    u_prev = np.zeros(n)
    mag_prev = np.zeros(n)
    cmd = np.zeros(n)
    cmd_prev = np.zeros(n)  # the command sent at the last sample (the aware law's plan)
    xh1, xh2 = np.zeros(n), np.zeros(n)
    k = np.ones(n)
    frozen = np.zeros(n, bool)
    sign = np.zeros(n)
    last_rev = np.full(n, -np.inf)
    reversals = np.zeros(n, int)
    flown, flown_rate = np.zeros(n), np.zeros(n)
    active = np.ones(n, bool)
    final = np.full((6, n), np.nan)
    t_final = np.full(n, np.nan)
    term = np.zeros(n, int)  # 1 trigger, 2 ground, 3 skip-out, 0 stop time
    sat_count = np.zeros(n)
    steps = np.zeros(n)
    target_lon = TARGET_DOWNRANGE / p.planet_radius
    tx, ty = math.cos(target_lon), math.sin(target_lon)  # target on the equator
    smooth = rate > 0.0 and accel > 0.0
    hist = [] if record else None
    tr = {key: [] for key in ("r", "v", "gamma", "drag", "lift", "energy", "d", "d_e", "d_ee",
                              "k", "togo", "ref_togo", "ref_togo_e", "ref_togo_r", "lon", "lat",
                              "chi", "offset", "offset_lon", "offset_lat", "offset_chi", "sign",
                              "cbar", "sbar", "active")}
    twin = None  # (the lateral logic's arrays are checked in benchmarks/lateral_study.py)
    aw = dict(AWARE, **aware) if aware is not None else None
    if aw is not None:
        g_rate, g_accel = aw['rate'], aw['accel']
        horizon = aw['horizon'] if aw['horizon'] is not None else g_rate / g_accel
        sm, wm = np.zeros(n), np.zeros(n)
        t_swing = reversal_time(lateral.reversal_max_swing, g_rate, g_accel)
    for step in range(round(stop_time / H)):
        t = step * H
        r, lon, lat, v, gamma, chi = x
        q = rho0 * np.exp(-(r - p.planet_radius) / p.scale_height) * v * v
        drag, lift = k_drag * q, k_lift * q
        if constant_bank is not None:
            cmd = np.full(n, constant_bank)
        elif step % n_per == 0:
            energy = 0.5 * v * v - gm.mu / r
            d, d_e, d_ee = table.drag(energy)
            g = gm.mu / (r * r)
            e_dot = -drag * v
            d_ref, dd_ref = k * d, k * d_e * e_dot
            x1 = drag - d_ref
            rate_used = dd_ref + xh2
            # the true drag rate (the plant's scale height and gravity) and the estimate error
            sg_ = np.sin(gamma)
            true_rate = drag * (-v * sg_ / p.scale_height - 2 * drag / v
                                - 2 * (p.mu / (r * r)) * sg_ / v)
            est_err = np.abs(rate_used - true_rate)
            near = (t - last_rev < window) & active
            far = ~(t - last_rev < window) & active
            obs["obs_sq_in"] += np.where(near, est_err ** 2, 0.0)
            obs["obs_n_in"] += near
            obs["obs_max_in"] = np.where(near, np.maximum(obs["obs_max_in"], est_err),
                                         obs["obs_max_in"])
            obs["obs_sq_out"] += np.where(far, est_err ** 2, 0.0)
            obs["obs_n_out"] += far
            obs["obs_max_out"] = np.where(far, np.maximum(obs["obs_max_out"], est_err),
                                          obs["obs_max_out"])
            obs["obs_x1_sq"] += np.where(active, x1 ** 2, 0.0)
            obs["obs_samples"] += active
            obs["obs_peak_rate"] = np.where(active, np.maximum(obs["obs_peak_rate"],
                                                               np.abs(true_rate)),
                                            obs["obs_peak_rate"])
            e_ddot = -(rate_used * v - drag * (drag + g * np.sin(gamma)))
            ddd_ref = k * (d_ee * e_dot * e_dot + d_e * e_ddot)
            # drag_dynamics (controller/guidance.py) for arrays
            hs = gm.scale_height
            s_, c_ = np.sin(gamma), np.cos(gamma)
            a_a = -v * s_ / hs - 2 * drag / v - 2 * g * s_ / v
            d_dot = drag * a_a
            v_dot = -drag - g * s_
            g_dot = -2 * g * v * s_ / r
            gd0 = (v / r - g / v) * c_
            a_dot0 = (-(v_dot * s_ + v * c_ * gd0) / hs - 2 * (d_dot * v - drag * v_dot) / v ** 2
                      - 2 * (g_dot * s_ + g * c_ * gd0) / v + 2 * g * s_ * v_dot / v ** 2)
            f = drag * a_a * a_a + drag * a_dot0
            g0 = -(v / hs + 2 * g / v) * lift * drag * c_ / v
            x1_l, x2_l = x1, rate_used - dd_ref
            nu = None
            if aw is not None and horizon > 0 and step > 0:  # the law on the predicted error
                prof_p = profile_e(wrap(cmd_prev - sm), wm, g_rate, g_accel)
                c_p = mean_cos(prof_p, sm, horizon, g_accel)
                acc_p = f + g0 * c_p - ddd_ref
                if aw['implicit']:  # the command's own slew in the prediction (one Newton step)
                    toward = np.where(np.abs(cmd_prev) < math.pi / 2, 1.0, -1.0) * np.where(
                        cmd_prev >= 0, 1.0, -1.0) * DEG
                    c_d = mean_cos(profile_e(wrap(cmd_prev + toward - sm), wm, g_rate, g_accel),
                                   sm, horizon, g_accel)
                    w_c = np.clip((c_d - c_p) / (np.cos(cmd_prev + toward) - np.cos(cmd_prev)),
                                  0.0, 1.0)
                    ka, kb = -a_ / e0 ** 2, -b_ / e0
                    big_b = ka * horizon * horizon / 2 + kb * horizon
                    nu0 = -f + ddd_ref + ka * (x1 + x2_l * horizon) + kb * x2_l
                    nu = (nu0 + big_b * (acc_p - g0 * w_c * np.cos(cmd_prev))) / (1 - big_b * w_c)
                else:
                    x1_l = x1 + x2_l * horizon + 0.5 * acc_p * horizon * horizon
                    x2_l = x2_l + acc_p * horizon
            if nu is None:
                nu = -f + ddd_ref - a_ / e0 ** 2 * x1_l - b_ / e0 * x2_l
            u_raw = nu / g0
            cmax = math.cos(lateral.bank_margin) if lateral is not None else 1.0
            u = np.clip(u_raw, -cmax, cmax)
            saturated = u != u_raw
            # the law's command swinging from one limit to the other between two samples
            # (a bang-bang limit cycle of the sampled loop)
            obs["obs_full_swings"] += active & (np.abs(u - u_prev) >= 2 * cmax - 1e-12)
            u_prev = u
            sat_count += saturated & active  # counted per guidance sample
            mag = np.arccos(u)
            # the command's step between samples away from reversals
            steady = active & (step > 0) & (t - last_rev >= window)
            obs["obs_step_sum"] += np.where(steady, np.abs(mag - mag_prev), 0.0)
            obs["obs_step_n"] += steady
            mag_prev = mag
            if lateral is None:
                cmd = mag
            else:
                # controller/lateral.LateralLogic.sample for arrays
                offset = _offset(x, p.planet_radius, tx, ty)
                first = sign == 0
                sign = np.where(first, np.where(offset > 0, -1.0, 1.0), sign)
                xc = np.clip((v - lateral.corridor_velocity_low)
                             / (lateral.corridor_velocity_high - lateral.corridor_velocity_low), 0, 1)
                dband = lateral.corridor_low + (lateral.corridor_high - lateral.corridor_low) \
                    * xc ** lateral.corridor_exponent
                outside = np.where(sign > 0, offset > dband, offset < -dband)
                rev = (outside & ~first & ~frozen & (v > lateral.reversal_min_velocity)
                       & (t - last_rev >= lateral.reversal_min_interval)
                       & ((swing_ok(aw, sm, wm, -sign * mag) <= t_swing if aw is not None else
                          (2 * np.minimum(mag, math.pi - mag) <= lateral.reversal_max_swing))
                          | (np.abs(offset) > lateral.critical_corridor_factor * dband))
                       & active)
                sign = np.where(rev, -sign, sign)
                last_rev = np.where(rev, t, last_rev)
                reversals += rev
                cmd = sign * mag
                if aw is not None:  # controller/bank_model.py BankModel.plan for arrays
                    if step == 0:  # the model (and the plant's actuator) at rest on it
                        sm, rdir = cmd.copy(), np.zeros(n)
                        flown = cmd.copy()
                    e1 = wrap(cmd - sm)
                    if aw['direction'] == 'commit' and rev.any():
                        e2 = e1 - np.where(e1 >= 0, TWO_PI, -TWO_PI)
                        c1 = lift_cost(profile_e(e1, wm, g_rate, g_accel), sm, u, g_accel)
                        c2 = lift_cost(profile_e(e2, wm, g_rate, g_accel), sm, u, g_accel)
                        pick = np.where(c2 < c1, np.sign(e2), np.sign(e1))
                        rdir = np.where(rev, pick, rdir)
                    rdir = np.where(sm * sign > 0, 0.0, rdir)
                    e = np.where((rdir != 0) & (np.sign(e1) != rdir), e1 + rdir * TWO_PI, e1)
                    e_sent = np.clip(e, -LEAD, LEAD)
                    cmd = wrap(sm + e_sent)
                    cmd_prev = cmd
                if twin is not None and active[0]:
                    scalar = twin.sample(t, float(mag[0]), float(offset[0]), float(v[0]),
                                         bool(frozen[0]))
                    if scalar != cmd[0] and abs(scalar - cmd[0]) > 1e-12:
                        raise AssertionError(f"lateral logic: arrays {cmd[0]} != "
                                             f"LateralLogic {scalar} at t = {t} s")
            if trace:
                for key, val in (("r", r), ("v", v), ("gamma", gamma), ("drag", drag),
                                 ("lift", lift), ("energy", energy), ("d", d), ("d_e", d_e),
                                 ("d_ee", d_ee), ("k", k),
                                 ("sign", sign if lateral is not None else np.ones(n)),
                                 ("active", active)):
                    tr[key].append(np.array(val, dtype=float))
            # observer and range update over [t, t + H] with the sample held
            dist = np.zeros(n)
            if aw is not None:  # the model over the period; the observer told the saturation
                prof_m = profile_e(e_sent, wm, g_rate, g_accel)
                cbar = mean_cos(prof_m, sm, period, g_accel)
                dist = g0 * u - nu + aw['feed'] * g0 * (cbar - u)
                s_next, wm = actuator_state(prof_m, sm, period, g_accel)
                sm = wrap(s_next)
            elif flown_observer:
                dist = g0 * (np.cos(flown) - u)
            xh1, xh2 = (phi[0, 0] * xh1 + phi[0, 1] * xh2 + gam[0] * x1 + gam_d[0] * dist,
                        phi[1, 0] * xh1 + phi[1, 1] * xh2 + gam[1] * x1 + gam_d[1] * dist)
            togo = TARGET_DOWNRANGE - p.planet_radius * lon
            frozen = frozen | (togo < ru.freeze_range)
            ref_togo = table.range_to_trigger(energy, r, gm.mu)
            kraw = np.where(togo <= 0, K_MAX, np.clip(ref_togo / np.where(togo > 0, togo, 1.0),
                                                       K_MIN, K_MAX))
            k = np.where(frozen, k, k + alpha * (kraw - k))
            if trace:  # the range to go and its reference, with the latter's partials
                tr["togo"].append(togo.copy())
                tr["ref_togo"].append(ref_togo.copy())
                tr["ref_togo_e"].append((table.range_to_trigger(energy + 1e3, r, gm.mu)
                                         - table.range_to_trigger(energy - 1e3, r, gm.mu)) / 2e3)
                tr["ref_togo_r"].append((table.range_to_trigger(energy, r + 10.0, gm.mu)
                                         - table.range_to_trigger(energy, r - 10.0, gm.mu)) / 20.0)
                for key, val in (("lon", lon), ("lat", lat), ("chi", chi)):
                    tr[key].append(val.copy())
                for key, i in (("offset_lon", 1), ("offset_lat", 2), ("offset_chi", 5)):
                    up, down = x.copy(), x.copy()
                    up[i] += 1e-6
                    down[i] -= 1e-6
                    tr[key].append((_offset(up, p.planet_radius, tx, ty)
                                    - _offset(down, p.planet_radius, tx, ty)) / 2e-6)
                tr["offset"].append(_offset(x, p.planet_radius, tx, ty))
        # the bank over the step: the actuator's profile at the RK4 stage times
        if smooth:
            prof = actuator_vec(flown, flown_rate, cmd, rate, accel)
            s0 = flown
            s_half = actuator_state(prof, flown, 0.5 * H, accel)[0]
            s_end, w_end = actuator_state(prof, flown, H, accel)
        elif rate > 0.0:
            e = np.mod(cmd - flown + math.pi, 2 * math.pi) - math.pi
            s0 = flown
            s_half = flown + np.clip(e, -rate * 0.5 * H, rate * 0.5 * H)
            s_end = flown + np.clip(e, -rate * H, rate * H)
            w_end = np.zeros(n)
        else:
            s0 = s_half = s_end = cmd
            w_end = np.zeros(n)
        k1 = derivs(x, s0, k_drag, k_lift, rho0, p)
        k2 = derivs(x + 0.5 * H * k1, s_half, k_drag, k_lift, rho0, p)
        k3 = derivs(x + 0.5 * H * k2, s_half, k_drag, k_lift, rho0, p)
        k4 = derivs(x + H * k3, s_end, k_drag, k_lift, rho0, p)
        if trace:
            tr["cbar"].append((np.cos(s0) + 4 * np.cos(s_half) + np.cos(s_end)) / 6)
            tr["sbar"].append((np.sin(s0) + 4 * np.sin(s_half) + np.sin(s_end)) / 6)
        xn = x + H / 6.0 * (k1 + 2 * (k2 + k3) + k4)
        if record:
            hist.append((t, x[3].copy(), x[2].copy() * p.planet_radius, flown.copy(),
                         cmd.copy(), reversals.copy()))
        flown = np.mod(s_end + math.pi, 2 * math.pi) - math.pi
        flown_rate = w_end
        steps += active
        trig = active & (xn[3] <= p.trigger_velocity)
        if trig.any():
            fr = (x[3] - p.trigger_velocity) / (x[3] - xn[3])
            xi = x + fr * (xn - x)
            final[:, trig] = xi[:, trig]
            t_final[trig] = (t + fr * H)[trig]
            term[trig] = 1
        ground = active & ~trig & (xn[0] <= p.planet_radius)
        skip = active & ~trig & (xn[0] >= p.planet_radius + p.skip_out_altitude)
        for mask, code in ((ground, 2), (skip, 3)):
            if mask.any():
                final[:, mask] = xn[:, mask]
                t_final[mask] = t + H
                term[mask] = code
        active = active & ~trig & ~ground & ~skip
        x = np.where(active, xn, x)
        if not active.any():
            break
    still = active
    final[:, still] = x[:, still]
    r, lon, lat = final[0], final[1], final[2]
    out = {"downrange_error_km": (p.planet_radius * lon - TARGET_DOWNRANGE) / 1e3,
           "crossrange_km": p.planet_radius * lat / 1e3,
           "altitude_error_km": (r - p.planet_radius - TARGET_ALTITUDE) / 1e3,
           "termination": term, "reversals": reversals, "time": t_final,
           "saturated_fraction": sat_count / np.maximum(np.ceil(steps / n_per), 1), **obs}
    tl = TARGET_DOWNRANGE / p.planet_radius
    hv = np.sin(0.5 * lat) ** 2 + np.cos(lat) * np.sin(0.5 * (lon - tl)) ** 2
    out["miss_km"] = 2 * p.planet_radius * np.arcsin(np.sqrt(np.clip(hv, 0, 1))) / 1e3
    if record:
        out["history"] = hist
    if trace:
        out["forcing"] = {key: np.array(val) for key, val in tr.items()}
    return out




def check_scalar(indices=(0, 233, 904)) -> float:
    """Largest |downrange| and |crossrange| difference [km] of fly(aware) against the scalar
    guidance computer (controller/computer.py, told the same limits) flying plant/flight.py
    with the 20 deg/s, 5 deg/s^2 actuator, h = 0.1 s, on a few draws: the arrays are the
    computer's law, not a second design (the trigger is interpolated here and located by
    the plant there; measured: within 0.2 km)."""
    from entry_cosim.controller import (GuidanceComputer, GuidanceGains,  # noqa: PLC0415
                                        GuidanceInputs, GuidanceSettings)
    from entry_cosim.controller.modes import EnergyReference  # noqa: PLC0415
    from entry_cosim.plant.flight import EntryFlight  # noqa: PLC0415

    f = draws(max(indices) + 1)[list(indices)]
    arrays = fly(f, lateral=LateralSettings(), rate=RATE_20, accel=ACCEL_5, aware={})
    ref = ReferenceProfile.load()
    g = PAPER_MC_GAINS
    settings = GuidanceSettings(
        GuidanceGains(*(g[k] for k in ("eps0", "a", "b", "l1", "l2", "eps"))),
        GuidanceModel(), 0.0, "observer", "exact", "energy", True, RangeUpdateSettings(),
        TARGET_DOWNRANGE, True, LateralSettings(), bank_rate_limit=RATE_20,
        bank_acceleration_limit=ACCEL_5)
    worst = 0.0
    for j, fac in enumerate(f):
        p = PlantParameters(mass_factor=fac[0], density_factor=fac[1], cl_factor=fac[2],
                            cd_factor=fac[3], bank_rate_limit=RATE_20,
                            bank_acceleration_limit=ACCEL_5)
        flight, computer, t = EntryFlight(p), GuidanceComputer(settings, ref,
                                                              EnergyReference(ref)), 0.0
        k = 0
        while not flight.ended:
            o = flight.outputs()
            out = computer.sample(t, GuidanceInputs(*(o[n] for n in GuidanceInputs._fields)))
            computer.step(H)
            flight.advance(t + H, out.bank_angle)
            k += 1
            t = k * H
        o = flight.outputs()
        worst = max(worst, abs((o["downrange"] - TARGET_DOWNRANGE) / 1e3
                               - arrays["downrange_error_km"][j]),
                    abs(o["crossrange"] / 1e3 - arrays["crossrange_km"][j]))
    return worst


def target_cases() -> dict:
    """The issue's cases: today's guidance, the aware one told the plant's limits, 50 % off
    both ways, and its ablations (all with the plant's 20 deg/s, 5 deg/s^2 actuator)."""
    act = {"rate": RATE_20, "accel": ACCEL_5, "lateral": LateralSettings()}
    return {
        "today's guidance (observer fed the command)": dict(act),
        "aware, told the plant's limits": {**act, "aware": {}},
        "aware, told 1.5 x the limits": {**act, "aware": {"rate": 1.5 * RATE_20,
                                                          "accel": 1.5 * ACCEL_5}},
        "aware, told 0.5 x the limits": {**act, "aware": {"rate": 0.5 * RATE_20,
                                                          "accel": 0.5 * ACCEL_5}},
        "aware, observer fed the model's bank (feed 1)": {**act, "aware": {"feed": 1.0}},
        "aware, feed 1, told 0.5 x the limits": {**act, "aware": {
            "feed": 1.0, "rate": 0.5 * RATE_20, "accel": 0.5 * ACCEL_5}},
        "aware without the prediction (horizon 0)": {**act, "aware": {"horizon": 0.0}},
        "aware, the shorter way always": {**act, "aware": {"direction": "short"}},
    }


def timing(runs: int) -> dict:
    """The drag-tracking RMS and the outcome per (guidance, actuator, eps, T): today's
    guidance (observer fed the flown bank, as lateral_timing.py) and the aware one, each with
    the actuators of TIMING_ACTUATORS (plant and guidance told the same), and the
    instantaneous bank (where both guidances are the same)."""
    f = draws(runs)
    fl = floor(f)
    table: dict = {}
    cases = []  # (today's guidance at the actuator and instantaneous: lateral_timing.py)
    for name, (rate, accel) in TIMING_ACTUATORS.items():
        cases += [("aware", name, rate, accel)]
        if name != "20deg/s,5deg/s2":
            cases += [("today", name, rate, accel)]
    for guidance, name, rate, accel in cases:
        for eps in EPSILONS:
            row = table.setdefault(guidance, {}).setdefault(name, {}).setdefault(
                f"eps={eps:g}", {})
            for t in PERIODS:
                t0 = time.perf_counter()
                kw = ({"aware": {"rate": rate, "accel": accel}} if guidance == "aware"
                      else {"flown_observer": rate > 0.0})
                res = fly(f, lateral=LateralSettings(), rate=rate, accel=accel, period=t,
                          gains={"eps": eps}, **kw)
                st = row[f"T={t:g}"] = case_stats(res, fl)
                st["seconds"] = time.perf_counter() - t0
                print(f"{guidance} {name} eps {eps:5.3f} T {t:4.1f}: drag rms "
                      f"{st['drag_error_rms']:.3f} dr std "
                      f"{st['downrange_std_km'] or math.nan:.2f} ({st['seconds']:.1f} s)",
                      flush=True)
    return table


CRITERION = 1.2  # the drag-tracking RMS this many times its T = 0.1 s value: a limit in flight
# the stability map's columns: (plant and guidance limits [rad/s], [rad/s^2], aware)
COLUMNS = {"instantaneous": (0.0, 0.0, False),
           "today's, 20°/s, 5°/s²": (RATE_20, ACCEL_5, False),
           "aware, 20°/s, 5°/s²": (RATE_20, ACCEL_5, True),
           "today's, 40°/s, 10°/s²": (2 * RATE_20, 2 * ACCEL_5, False),
           "aware, 40°/s, 10°/s²": (2 * RATE_20, 2 * ACCEL_5, True)}
# where the committed sweep (--timing) flew the same case on the same draws
SWEPT = {"aware, 20°/s, 5°/s²": ("aware", "20deg/s,5deg/s2"),
         "today's, 40°/s, 10°/s²": ("today", "40deg/s,10deg/s2"),
         "aware, 40°/s, 10°/s²": ("aware", "40deg/s,10deg/s2")}


def period_limit(rms, factor: float = CRITERION, coarse=PERIODS) -> tuple:
    """(T* [s] or None, {T: rms}): the first period at which rms(T) reaches `factor` x
    rms(0.1): the coarse grid first, then bisection on the plant step's multiples inside
    the first coarse interval that crosses, interpolated linearly in log T between the two
    neighbouring multiples (so the limit is resolved to one plant step, 0.1 s, whatever the
    coarse grid). rms: T -> drag-tracking RMS, called once per period."""
    seen: dict = {}

    def at(n):
        t = round(n * H, 10)
        if t not in seen:
            seen[t] = rms(t)
        return seen[t]

    ns = [round(t / H) for t in coarse]
    ref = at(ns[0]) * factor
    lo = None
    for a, b in zip(ns, ns[1:]):
        if at(b) >= ref:
            lo, hi = a, b
            break
    if lo is None:
        return None, seen
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if at(mid) >= ref else (mid, hi)
    y0, y1 = at(lo), at(hi)
    w = (ref - y0) / (y1 - y0)
    t0, t1 = lo * H, hi * H
    return float(math.exp(math.log(t0) + w * (math.log(t1) - math.log(t0)))), seen


def predict(runs: int, committed: Path | None, only: list | None = None) -> dict:
    """The stability map: per column of COLUMNS and eps, the period limit at CRITERION
    predicted by controller/timing.reduced_loop_rms along the T = 0.1 s flight and the one
    flown (fly at each period period_limit asks for; the committed sweep's flights reused
    where it flew the same case on the same draws, checked at T = 0.1 s), with the linear
    prediction of controller/timing.actuator_period_limit beside them."""
    f = draws(runs)
    fl = floor(f)
    lat = LateralSettings()
    p = PlantParameters()
    swept = json.loads(committed.read_text()) if committed and committed.exists() else None
    if swept is not None and swept["runs"] != runs:
        swept = None
    out = {"criterion": CRITERION, "runs": runs, "seed": 0, "plant_step_s": H,
           "epsilons": EPSILONS, "coarse_periods_s": PERIODS,
           "command": f"python benchmarks/actuator_study.py --predict --runs {runs}", "columns": {}}
    for label, (rate, accel, aware) in COLUMNS.items():
        if only and not any(o in label for o in only):
            continue
        col = out["columns"][label] = {}
        for eps in EPSILONS:
            t0 = time.perf_counter()
            kw = ({"aware": {"rate": rate, "accel": accel}} if aware
                  else {"flown_observer": rate > 0.0})

            def flight(t, trace=False):
                return fly(f, lateral=lat, rate=rate, accel=accel, period=t,
                           gains={"eps": eps}, trace=trace, **kw)

            base_run = flight(H, trace=True)
            base = case_stats(base_run, fl)["drag_error_rms"]
            cache = {H: base}
            if label in SWEPT and swept is not None:
                rows = swept["cases"][SWEPT[label][0]][SWEPT[label][1]][f"eps={eps:g}"]
                if abs(rows["T=0.1"]["drag_error_rms"] - base) <= 1e-9 * base:
                    cache.update({float(k[2:]): r["drag_error_rms"] for k, r in rows.items()})
            forcing = forcing_from_trace(base_run["forcing"], base_run["termination"] == 1, H,
                                         math.cos(lat.bank_margin), p.scale_height, p.mu,
                                         p.planet_radius, RangeUpdateSettings(), lat)
            g = Gains(*(PAPER_MC_GAINS[k] for k in ("eps0", "a", "b", "l1", "l2")), eps)

            def flown_rms(t):
                if t not in cache:
                    cache[t] = case_stats(flight(t), fl)["drag_error_rms"]
                return cache[t]

            def model_rms(t):
                return base if t == H else reduced_loop_rms(forcing, g, t, rate, accel, aware)

            t1 = time.perf_counter()
            pred, pred_seen = period_limit(model_rms)
            t2 = time.perf_counter()
            flown, flown_seen = period_limit(flown_rms)
            if pred is not None and flown is not None and not 0.85 <= pred / flown <= 1.15:
                for t in pred_seen:  # outside 15 %: the flights at the prediction's periods too
                    flown_seen[t] = flown_rms(t)
            omega = math.radians(base_run["obs_step_sum"][base_run["termination"] == 1].sum()
                                 / max(base_run["obs_step_n"][base_run["termination"] == 1]
                                       .sum(), 1)) / H
            lin = actuator_period_limit(g, rate, accel, omega,
                                        rate / accel if aware and accel > 0 else 0.0)
            col[f"eps={eps:g}"] = {
                "predicted_s": pred, "flown_s": flown,
                "linear_s": lin if math.isfinite(lin) else None,
                "rms_t01": base,
                "predicted_ratio": {f"T={t:g}": v / base for t, v in sorted(pred_seen.items())},
                "flown_ratio": {f"T={t:g}": v / base for t, v in sorted(flown_seen.items())},
                "model_seconds": t2 - t1, "seconds": time.perf_counter() - t0}
            print(f"{label} eps {eps:g}: predicted {pred}, flown {flown}, linear {lin:.2f} "
                  f"(model {t2 - t1:.0f} s, all {time.perf_counter() - t0:.0f} s)", flush=True)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, help="draws (default 1000; --predict: 50)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", type=Path)
    ap.add_argument("--timing", action="store_true")
    ap.add_argument("--predict", action="store_true",
                    help="the stability map from the committed lateral_timing and "
                         "actuator_timing results into the lateral_stability results")
    ap.add_argument("--only", nargs="+", metavar="WORD",
                    help="--predict: the columns whose label holds one of these words")
    ap.add_argument("--merge", nargs="+", type=Path, metavar="PART.json",
                    help="the stability map from --predict --only runs' files, flying nothing "
                         "(the first part's draws; parts on other draws kept as a check)")
    ap.add_argument("--update-docs", action="store_true", help=UPDATE_DOCS_HELP)
    args = ap.parse_args(argv)
    if args.merge:
        parts = [json.loads(x.read_text()) for x in args.merge]
        out = dict(parts[0], columns={})
        for label in COLUMNS:  # the map's order; a part on other draws: a check beside it
            for part in parts:
                if label in part["columns"]:
                    into = (out["columns"] if part["runs"] == out["runs"] else
                            out.setdefault("other_draws", {}).setdefault(
                                f"runs={part['runs']}", {}))
                    into[label] = part["columns"][label]
        write_results("lateral_stability", out, args.update_docs, indent=1)
        if args.update_docs:
            from readme_block import update_lateral_docs  # noqa: PLC0415

            update_lateral_docs()
        return 0
    if args.predict:
        out = predict(args.runs or 50, results_path("actuator_timing", True), args.only)
        if args.only:
            tag = re.sub(r"\W+", "_", "_".join(args.only)) + f"_runs{out['runs']}"
            path = results_path(f"lateral_stability_{tag}", False)
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(json.dumps(out, indent=1) + "\n")
            print(f"wrote {path} (a part: --merge it)")
            return 0
        write_results("lateral_stability", out, args.update_docs, indent=1)
        if args.update_docs:
            from readme_block import update_lateral_docs  # noqa: PLC0415

            update_lateral_docs()
        return 0
    args.runs = args.runs or 1000
    if args.timing:
        out = {"runs": args.runs, "seed": 0, "plant_step_s": H,
               "command": f"python benchmarks/actuator_study.py --timing --runs {args.runs} "
                          "--json benchmarks/results_actuator_timing.json",
               "periods_s": PERIODS, "epsilons_s": EPSILONS,
               "actuators": {k: [math.degrees(x) for x in v] for k, v in TIMING_ACTUATORS.items()},
               "cases": timing(args.runs)}
        if args.json:
            args.json.write_text(json.dumps(out, indent=1) + "\n")
        return 0
    err = check_scalar()
    print(f"arrays against the scalar computer: max |difference| {err:.3f} km")
    assert err < 0.5, err
    f = draws(args.runs, args.seed)
    fl = floor(f)
    table = {}
    for label, kw in target_cases().items():
        t0 = time.perf_counter()
        st = stats(fly(f, **kw), fl)
        st["seconds"] = time.perf_counter() - t0
        table[label] = st
        print(f"{label}: ÷ floor {st['downrange_std_over_floor']:.3f}, reachable downrange "
              f"std {st['reachable_downrange_std_km']:.2f} km, crossrange std "
              f"{st['crossrange_std_km']:.2f} km, p99 {st['crossrange_abs_p99_reachable_km']:.2f}"
              f" km, reversals {st['reversals_max']} ({st['seconds']:.0f} s)", flush=True)
    if args.json:
        args.json.write_text(json.dumps({
            "runs": args.runs, "seed": args.seed, "scalar_check_km": err,
            "command": f"python benchmarks/actuator_study.py --runs {args.runs} "
                       "--json benchmarks/results_actuator.json", "cases": table},
            indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
