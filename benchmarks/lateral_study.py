"""Vectorised prototype of the closed loop with lateral logic and a bank actuator.

    python benchmarks/lateral_study.py [--runs 1000] [--json OUT.json] [--check-scalar]

All draws are flown at once (numpy arrays over the draws), with the physics of the
project's campaign: the paper's Table 2 dispersions drawn from SeedSequence([seed, i]) in
the campaign's order (mass, density, C_L, C_D), the Monte Carlo gains, h = 0.1 s, the
high-gain observer (exact discretization), energy indexing and the range update
(controller/modes.py), the plant's Eqs. 1a-1f with one RK4 step per 0.1 s (plant/flight.py
with max_step = 0.1), the trigger at 503 m/s (the state interpolated linearly in V between
the two samples that bracket it: within ~1 m of the plant's located event). The bank
actuator is plant/actuator.py's profile written for arrays (checked against it at start);
the bank seen by the RK4 stages is the profile at the stage times. The lateral logic is
controller/lateral.py's, written for arrays (same rules, same parameters).

Checked against the project's own master: `entry-cosim run` with the Monte Carlo gains,
energy indexing, the range update and plant factors (1.02, 0.9, 1.2, 0.85) ends at
downrange error -0.509256 km, altitude error -1.30068 km, crossrange -62.1255 km at
232.524 s; fly() gives -0.509256, -1.300679, -62.12545 km at 232.5237 s.

Cases (each on the same draws): no lateral logic; lateral + instantaneous bank; lateral +
the 20 deg/s, 5 deg/s^2 actuator; the issue's quick prototype (no bank margin, reversals
10 s apart at any swing) against the design (controller/lateral.py's defaults), and the
observer fed the command or the flown bank. One 1000-draw case takes about 15-25 s.
fly() also takes a guidance period (a whole number of plant steps) and other observer gains,
and records the observer's drag-rate estimate error near reversals and away from them
(benchmarks/lateral_timing.py sweeps them).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from entry_cosim.studies.campaign.config import PAPER_MC_GAINS
from entry_cosim.studies.campaign.dispersions import TABLE_2
from entry_cosim.controller import timing
from entry_cosim.controller.guidance import GuidanceModel
from entry_cosim.controller.lateral import (
    LateralLogic,
    LateralSettings,
    observer_mismatch_gain,
)
from entry_cosim.controller.modes import K_MAX, K_MIN, RangeUpdateSettings
from entry_cosim.controller.observer import discretize, observer_matrices
from entry_cosim.controller.reference import ReferenceProfile, quintic_coefficients
from entry_cosim.entry.summary import TARGET_ALTITUDE, TARGET_DOWNRANGE
from entry_cosim.plant.actuator import BankProfile
from entry_cosim.plant.parameters import PlantParameters

DEG = math.pi / 180.0
H = 0.1
RATE_20 = 20.0 * DEG
ACCEL_5 = 5.0 * DEG


def draws(runs: int, seed: int = 0) -> np.ndarray:
    """(runs, 4): mass, density, C_L, C_D factors as the campaign draws them."""
    out = np.empty((runs, len(TABLE_2)))
    for i in range(runs):
        rng = np.random.default_rng(np.random.SeedSequence([seed, i]))
        out[i] = [d.sample(rng) for d in TABLE_2]
    return out


class EnergyTable:
    """controller/modes.EnergyReference for arrays (same quintic, same end rules)."""

    def __init__(self, profile: ReferenceProfile):
        e = profile.column("energy")
        y = np.column_stack([profile.column("drag"), profile.column("drag_energy_slope"),
                             profile.column("drag_energy_curvature")])
        self.h = np.diff(e)
        self.coef = np.column_stack(quintic_coefficients(
            self.h, y[:-1, 0], y[:-1, 1], y[:-1, 2], y[1:, 0], y[1:, 1], y[1:, 2]))
        self.e, self.neg_e, self.first, self.last = e, -e, y[0], float(y[-1, 0])
        dr = profile.column("downrange")
        self.togo = dr[-1] - dr
        self.vel = profile.column("velocity")
        vf = self.vel[-1]
        self.mu_over_rf = 0.5 * vf * vf - e[-1]

    def _loc(self, energy):
        i = np.clip(np.searchsorted(self.neg_e, -energy, side="right") - 1, 0, len(self.h) - 1)
        return i, (energy - self.e[i]) / self.h[i]

    def drag(self, energy):
        i, s = self._loc(energy)
        c = self.coef[i]
        h = self.h[i]
        y = c[:, 0] + s * (c[:, 1] + s * (c[:, 2] + s * (c[:, 3] + s * (c[:, 4] + s * c[:, 5]))))
        dy = c[:, 1] + s * (2 * c[:, 2] + s * (3 * c[:, 3] + s * (4 * c[:, 4] + s * 5 * c[:, 5])))
        ddy = 2 * c[:, 2] + s * (6 * c[:, 3] + s * (12 * c[:, 4] + s * 20 * c[:, 5]))
        dy, ddy = dy / h, ddy / (h * h)
        above, below = energy >= self.e[0], energy <= self.e[-1]
        y = np.where(above, self.first[0], np.where(below, self.last, y))
        dy = np.where(above, self.first[1], np.where(below, 0.0, dy))
        ddy = np.where(above, self.first[2], np.where(below, 0.0, ddy))
        return y, dy, ddy

    def range_to_trigger(self, energy, r, mu):
        i, s = self._loc(energy)
        togo = self.togo[i] + s * (self.togo[i + 1] - self.togo[i])
        togo = np.where(energy >= self.e[0], self.togo[0], np.where(energy <= self.e[-1], 0.0, togo))
        v = self.vel[i] + s * (self.vel[i + 1] - self.vel[i])
        v = np.where(energy >= self.e[0], self.vel[0], np.where(energy <= self.e[-1], self.vel[-1], v))
        r_ref = mu / (0.5 * v * v - energy)
        r_f = mu / self.mu_over_rf
        return togo - (mu / (r_f * r_f)) * (r - r_ref) / self.last


def actuator_vec(sig0, w0, cmd, wm, am):
    """BankProfile for arrays (wm, am > 0): returns (phase times t1, t2, t3, s, wp, w0, e)."""
    e = np.mod(cmd - sig0 + math.pi, 2 * math.pi) - math.pi
    w0 = np.clip(w0, -wm, wm)
    margin = e - w0 * np.abs(w0) / (2 * am)
    on = np.abs(margin) <= 1e-12
    s = np.where(margin > 0, 1.0, -1.0)
    big_e, big_w0 = s * e, s * w0
    wp = np.minimum(wm, np.sqrt(np.maximum(0.0, (2 * am * big_e + big_w0 ** 2) / 2)))
    t1 = np.maximum(0.0, (wp - big_w0) / am)
    t2 = np.where(wp > 0, np.maximum(0.0, (big_e - (2 * wp ** 2 - big_w0 ** 2) / (2 * am))
                                     / np.where(wp > 0, wp, 1.0)), 0.0)
    # on the switching curve: brake only (phase 3 from |w0|, in the direction of w0)
    s = np.where(on, np.where(w0 >= 0, 1.0, -1.0), s)
    wp = np.where(on, np.abs(w0), wp)
    t1 = np.where(on, 0.0, t1)
    t2 = np.where(on, 0.0, t2)
    t3 = wp / am
    return t1, t2, t3, s, wp, w0, e


actuator_state = timing.slew_state  # (flown bank, rate) at tau of the profile


def check_actuator_vec() -> float:
    """Largest difference [rad] of actuator_vec against plant/actuator.BankProfile."""
    rng = np.random.default_rng(1)
    n = 2000
    sig0, cmd = rng.uniform(-math.pi, math.pi, n), rng.uniform(-math.pi, math.pi, n)
    w0 = rng.uniform(-RATE_20, RATE_20, n)
    tau = rng.uniform(0.0, 12.0, n)
    prof = actuator_vec(sig0, w0, cmd, RATE_20, ACCEL_5)
    got, _ = actuator_state(prof, sig0, tau, ACCEL_5)
    want = np.array([BankProfile(a, b, c, RATE_20, ACCEL_5).state(t)[0]
                     for a, b, c, t in zip(sig0, w0, cmd, tau)])
    return float(np.max(np.abs(got - want)))


def derivs(x, sigma, k_drag, k_lift, rho0, p):
    r, _phi, theta, v, gamma, chi = x
    rho = rho0 * np.exp(-(r - p.planet_radius) / p.scale_height)
    q = rho * v * v
    drag, lift, g = k_drag * q, k_lift * q, p.mu / (r * r)
    sg, cg = np.sin(gamma), np.cos(gamma)
    sc, cc = np.sin(chi), np.cos(chi)
    vcg_r = v * cg / r
    return np.array([v * sg, vcg_r * sc / np.cos(theta), vcg_r * cc, -drag - g * sg,
                     lift * np.cos(sigma) / v - (g / v - v / r) * cg,
                     lift * np.sin(sigma) / (v * cg) + vcg_r * sc * np.tan(theta)])


def fly(factors: np.ndarray, *, lateral: LateralSettings | None = None, rate: float = 0.0,
        accel: float = 0.0, constant_bank: float | None = None, flown_observer: bool = False,
        stop_time: float = 1000.0, record: bool = False, period: float = H,
        gains: dict | None = None, window: float = 15.0) -> dict:
    """All draws at once; returns the trigger states and counters (arrays over the draws).
    period: the guidance period T (a whole number of plant steps H; the observer
    discretized, the range update filtered and the command held over T); gains: the
    guidance gains (default the Monte Carlo gains). The observer's drag-rate estimate error
    (estimate minus the true drag rate at each sample) is split into the samples less than
    `window` [s] after a reversal and the others ("obs_*" arrays).
    With lateral logic, draw 0 is also sampled by controller/lateral.LateralLogic with the
    same inputs, and its sign must equal the arrays' at every step (the rewrite is checked
    against the module, not trusted)."""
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
    twin = LateralLogic(lateral) if lateral is not None else None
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
            nu = -f + ddd_ref - a_ / e0 ** 2 * x1 - b_ / e0 * (rate_used - dd_ref)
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
                ch, sh = np.cos(chi), np.sin(chi)
                ct, st, cp, sp = np.cos(lat), np.sin(lat), np.cos(lon), np.sin(lon)
                rv = (ct * cp, ct * sp, st)
                vv = (-ch * st * cp - sh * sp, -ch * st * sp + sh * cp, ch * ct)
                nx = rv[1] * vv[2] - rv[2] * vv[1]
                ny = rv[2] * vv[0] - rv[0] * vv[2]
                offset = p.planet_radius * np.arcsin(np.clip(nx * tx + ny * ty, -1, 1))
                first = sign == 0
                sign = np.where(first, np.where(offset > 0, -1.0, 1.0), sign)
                xc = np.clip((v - lateral.corridor_velocity_low)
                             / (lateral.corridor_velocity_high - lateral.corridor_velocity_low), 0, 1)
                dband = lateral.corridor_low + (lateral.corridor_high - lateral.corridor_low) \
                    * xc ** lateral.corridor_exponent
                outside = np.where(sign > 0, offset > dband, offset < -dband)
                rev = (outside & ~first & ~frozen & (v > lateral.reversal_min_velocity)
                       & (t - last_rev >= lateral.reversal_min_interval)
                       & ((2 * np.minimum(mag, math.pi - mag) <= lateral.reversal_max_swing)
                          | (np.abs(offset) > lateral.critical_corridor_factor * dband))
                       & active)
                sign = np.where(rev, -sign, sign)
                last_rev = np.where(rev, t, last_rev)
                reversals += rev
                cmd = sign * mag
                if active[0]:
                    scalar = twin.sample(t, float(mag[0]), float(offset[0]), float(v[0]),
                                         bool(frozen[0]))
                    if scalar != cmd[0] and abs(scalar - cmd[0]) > 1e-12:
                        raise AssertionError(f"lateral logic: arrays {cmd[0]} != "
                                             f"LateralLogic {scalar} at t = {t} s")
            # observer and range update over [t, t + H] with the sample held
            dist = np.zeros(n)
            if flown_observer:
                dist = g0 * (np.cos(flown) - u)
            xh1, xh2 = (phi[0, 0] * xh1 + phi[0, 1] * xh2 + gam[0] * x1 + gam_d[0] * dist,
                        phi[1, 0] * xh1 + phi[1, 1] * xh2 + gam[1] * x1 + gam_d[1] * dist)
            togo = TARGET_DOWNRANGE - p.planet_radius * lon
            frozen = frozen | (togo < ru.freeze_range)
            ref_togo = table.range_to_trigger(energy, r, gm.mu)
            kraw = np.where(togo <= 0, K_MAX, np.clip(ref_togo / np.where(togo > 0, togo, 1.0),
                                                       K_MIN, K_MAX))
            k = np.where(frozen, k, k + alpha * (kraw - k))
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
    return out


def floor(factors: np.ndarray) -> dict:
    """cosim/studies/floor.py's floor for arrays: full lift up and down flights."""
    up = fly(factors, constant_bank=0.0)
    down = fly(factors, constant_bank=math.pi)
    d_up = np.where(up["termination"] == 1, up["downrange_error_km"], np.inf)
    d_down = np.where(down["termination"] == 1, down["downrange_error_km"], -np.inf)
    fl = np.where(d_up < 0, d_up, np.where(d_down > 0, d_down, 0.0))
    return {"floor_km": fl, "reachable": fl == 0.0}


def stats(res: dict, fl: dict, base: dict | None = None) -> dict:
    ok = res["termination"] == 1
    reach = ok & fl["reachable"]
    cr = res["crossrange_km"]
    out = {"runs_ok": int(ok.sum()),
           "downrange_std_km": float(np.std(res["downrange_error_km"][ok], ddof=1)),
           "downrange_std_over_floor": float(np.std(res["downrange_error_km"][ok], ddof=1)
                                             / np.std(fl["floor_km"], ddof=1)),
           "reachable_downrange_std_km": float(np.std(res["downrange_error_km"][reach], ddof=1)),
           "crossrange_mean_km": float(np.mean(cr[ok])),
           "crossrange_std_km": float(np.std(cr[ok], ddof=1)),
           "crossrange_abs_p99_reachable_km": float(np.percentile(np.abs(cr[reach]), 99)),
           "crossrange_abs_max_km": float(np.max(np.abs(cr[ok]))),
           "miss_p99_reachable_km": float(np.percentile(res["miss_km"][reach], 99)),
           "miss_mean_reachable_km": float(np.mean(res["miss_km"][reach])),
           "reversals_max": int(res["reversals"].max()),
           "reversals_mean": float(res["reversals"].mean()),
           "altitude_mean_km": float(np.mean(res["altitude_error_km"][ok])),
           "altitude_std_km": float(np.std(res["altitude_error_km"][ok], ddof=1)),
           "saturated_fraction_mean": float(np.mean(res["saturated_fraction"][ok]))}
    if base is not None:
        both = ok & (base["termination"] == 1)
        dd = np.abs(res["downrange_error_km"][both]) - np.abs(base["downrange_error_km"][both])
        da = res["altitude_error_km"][both] - base["altitude_error_km"][both]
        out.update({"vs_base_abs_downrange_increase_mean_km": float(dd.mean()),
                    "vs_base_abs_downrange_increase_max_km": float(dd.max()),
                    "vs_base_altitude_change_mean_km": float(da.mean()),
                    "vs_base_altitude_change_std_km": float(np.std(da, ddof=1))})
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--json", type=Path)
    ap.add_argument("--cases", default="all")
    args = ap.parse_args(argv)
    err = check_actuator_vec()
    print(f"actuator: arrays vs plant/actuator.py, max |diff| = {err:.2e} rad")
    assert err < 1e-9, err
    f = draws(args.runs, args.seed)
    t0 = time.perf_counter()
    fl = floor(f)
    print(f"floor: std {np.std(fl['floor_km'], ddof=1):.2f} km, "
          f"{int((~fl['reachable']).sum())} unreachable ({time.perf_counter() - t0:.1f} s)")
    design = LateralSettings()
    # the quick prototype: no margin, no wait for a cheap swing, 10 s apart
    prototype = replace(design, bank_margin=0.0, reversal_max_swing=math.pi,
                        critical_corridor_factor=1.0, reversal_min_interval=10.0)
    act = {"rate": RATE_20, "accel": ACCEL_5}
    cases = {
        "no lateral logic": {},
        "no lateral logic, actuator": dict(act),
        "prototype lateral, instantaneous bank": {"lateral": prototype},
        "prototype lateral, actuator": {"lateral": prototype, **act},
        "design, instantaneous bank": {"lateral": design},
        "design, actuator, observer fed the command": {"lateral": design, **act},
        "design, actuator, observer fed the flown bank": {"lateral": design, **act,
                                                          "flown_observer": True},
    }
    if args.cases != "all":
        keep = args.cases.split(",")
        cases = {k: v for i, (k, v) in enumerate(cases.items()) if str(i) in keep}
    results, table = {}, {}
    base = inst = None
    for label, kw in cases.items():
        t0 = time.perf_counter()
        res = fly(f, **kw)
        if label == "no lateral logic":
            base = res
        st = stats(res, fl, base if label != "no lateral logic" else None)
        if label == "design, instantaneous bank":
            inst = res
        if label.startswith("design, actuator") and inst is not None:
            both = (res["termination"] == 1) & (inst["termination"] == 1)
            dd = (np.abs(res["downrange_error_km"][both])
                  - np.abs(inst["downrange_error_km"][both]))
            da = res["altitude_error_km"][both] - inst["altitude_error_km"][both]
            st.update({"vs_instantaneous_abs_downrange_increase_mean_km": float(dd.mean()),
                       "vs_instantaneous_abs_downrange_increase_max_km": float(dd.max()),
                       "vs_instantaneous_altitude_change_mean_km": float(da.mean()),
                       "vs_instantaneous_altitude_change_std_km": float(np.std(da, ddof=1))})
        st["seconds"] = time.perf_counter() - t0
        results[label] = res
        table[label] = st
        print(f"\n{label} ({st['seconds']:.1f} s)")
        for key, value in st.items():
            print(f"  {key}: {value:.3f}" if isinstance(value, float) else f"  {key}: {value}")
    if args.json:
        args.json.write_text(json.dumps(table, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
