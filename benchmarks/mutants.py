"""How much of what the fast suite guards it catches: plant realistic one-line bugs, one at
a time, and run a part of the fast suite that covers the file on each.

Each mutant is (id, file, old text, new text, group): the file's one occurrence of `old`
becomes `new`, `pytest -x -q -m "not slow"` runs on the group's test files, and the file is
restored (in a `finally`, from the text read before), whatever happens. A mutant is caught
when that run fails (or does not end within --timeout); the first failing test is noted.
Before/after: the groups hold the tests as they were; --new FILE... names test files added
since, and a mutant the groups do not catch is run on those alone, so one pass gives both
rates (without and with them). C mutants rebuild the FMUs: the session fixtures of
tests/conftest.py build them afresh for every pytest run.

    python benchmarks/mutants.py [--set first|fresh|all] [--only ID...] [--timeout S]
                                 [--new tests/test_x.py ...] [--check]

--check only verifies that every `old` occurs exactly once. Run it on a clean tree (it
refuses otherwise) and on nothing else at the same time: the files are changed in place.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

GROUPS = {  # each group's fastest and most specific files first (pytest -x stops early)
    "master": ["tests/master/test_stop_thresholds.py", "tests/master/test_master.py",
               "tests/master/test_multirate.py", "tests/master/test_timing.py",
               "tests/master/test_transformations.py", "tests/master/test_twin_paths.py", "tests/system/test_offsets_and_start_times.py",
               "tests/entry/test_flight_computer.py"],
    "plant": ["tests/plant/test_boundaries.py", "tests/plant/test_plant.py", "tests/controller/test_lateral.py",
              "tests/master/test_twin_paths.py", "tests/fmu_src/test_c_plant.py"],
    "guidance": ["tests/controller/test_guidance_walks.py", "tests/controller/test_guidance.py", "tests/controller/test_modes.py",
                 "tests/controller/test_computer_spec.py", "tests/entry/test_flight_computer.py"],
    "native": ["tests/plant/test_boundaries.py", "tests/controller/test_guidance_walks.py",
               "tests/fmu_src/test_c_plant.py", "tests/master/test_twin_paths.py", "tests/controller/test_computer_spec.py",
               "tests/system/test_native_pair.py"],
    "glue": ["tests/fmu_src/test_glue_calls.py", "tests/system/test_native_pair.py", "tests/fmu_src/test_c_plant.py",
             "tests/master/test_twin_paths.py", "tests/fmu_src/test_state_machine.py"],
    "fastloop": ["tests/master/test_stop_thresholds.py", "tests/master/test_compiled_loop.py",
                 "tests/components/test_fmu_terminates.py", "tests/master/test_twin_paths.py"],
    "mapping": ["tests/master/test_transformations.py", "tests/system/test_contract.py", "tests/system/test_offsets_and_start_times.py",
                "tests/system/test_suppliers.py"],
    "campaign": ["tests/studies/test_campaign_edges.py", "tests/entry/test_summary_edges.py",
                 "tests/entry/test_summary_fields.py", "tests/studies/test_draw_recipe.py",
                 "tests/studies/test_campaign.py", "tests/studies/test_floor_cache.py",
                 "tests/studies/test_campaign_store.py"],
    "ssp": ["tests/system/test_ssp_aliases.py", "tests/system/test_ssp.py", "tests/system/test_ssp_schema.py",
            "tests/system/test_offsets_and_start_times.py", "tests/studies/test_ssp_campaign.py"],
}

PLANT_C = "fmu_src/native/csrc/entry_plant/model.c"
GUID_C = "fmu_src/native/csrc/drag_guidance/model.c"
MUTANTS = [
    # the plant
    ("plant-substeps-truncated", "plant/flight.py",
     "n = max(1, math.ceil(span / self.p.max_step - 1e-9))",
     "n = max(1, int(span / self.p.max_step))", "plant"),
    ("plant-gravity-sign", "plant/dynamics.py", "        -drag - g * sg,\n",
     "        -drag + g * sg,\n", "plant"),
    ("plant-drag-rate-factor", "plant/dynamics.py",
     "return drag * (-v * sg / hs + 2.0 * (-drag - g * sg) / v)",
     "return drag * (-v * sg / hs + (-drag - g * sg) / v)", "plant"),
    ("plant-start-time-ignored", "fmu_src/python_fmus/entry_plant.py",
     "        self._start_time = start_time\n", "        self._start_time = 0.0\n", "plant"),
    ("cplant-substeps-truncated", PLANT_C, "n = (int)ceil(span / p->max_step - 1e-9);",
     "n = (int)(span / p->max_step);", "native"),
    ("cplant-heading-sign", PLANT_C,
     "dx[5] = lift * sin(sigma) / (v * cg) + vcg_r * sc * tan(theta);",
     "dx[5] = lift * sin(sigma) / (v * cg) - vcg_r * sc * tan(theta);", "native"),
    ("cplant-start-time", PLANT_C, "p->t = inst->start_time;", "p->t = 0.0;", "native"),
    # the guidance
    ("guidance-window-half", "controller/guidance.py",
     "drag = drag_mean + drag_rate * window / 2.0", "drag = drag_mean + drag_rate * window",
     "guidance"),
    ("guidance-b-term", "controller/guidance.py",
     "nu = -f + drag_ddot_ref - gains.a / (e0 * e0) * x1 - gains.b / e0 * x2",
     "nu = -f + drag_ddot_ref - gains.a / (e0 * e0) * x1 - gains.b * x2", "guidance"),
    ("observer-update-uses-new-x1hat", "controller/observer.py",
     "        self.x2_hat = p10 * z1 + p11 * z2 + g1 * x1",
     "        self.x2_hat = p10 * self.x1_hat + p11 * z2 + g1 * x1", "guidance"),
    ("cguidance-window-sixth", GUID_C, "- ddot * window * window / 6.0;",
     "- ddot * window * window / 2.0;", "native"),
    ("cguidance-observer-n1", GUID_C,
     "m->n[1] = m->l2 / pow(m->eps, 2.0) - m->a / pow(m->eps0, 2.0);",
     "m->n[1] = m->l2 / pow(m->eps, 2.0) - m->a / m->eps0;", "native"),
    # the master: plain and timed exchange, both schemes, transformations, time
    ("master-plain-offset-dropped", "cosim/master/schedules.py",
     "return [outputs[j][p] * g + o for (j, p), (g, o) in zip(sources, transform)]",
     "return [outputs[j][p] * g for (j, p), (g, o) in zip(sources, transform)]", "master"),
    ("master-identity-ignores-offset", "cosim/master/algorithm.py",
     "return self.gain == 1.0 and self.offset == 0.0",
     "return self.gain == 1.0", "master"),
    ("master-timed-gain-abs", "cosim/master/schedules.py",
     "return [outputs[j][p] * g + o for (j, p), (g, o) in zip(sources, transform)]",
     "return [outputs[j][p] * abs(g) + o for (j, p), (g, o) in zip(sources, transform)]",
     "master"),
    ("master-jacobi-forward-group-dropped", "cosim/master/schedules.py",
     "for handles, sources, tf in ((h1, s1, t1), (h2, s2, t2)):",
     "for handles, sources, tf in ((h2, s2, t2),):", "master"),
    ("master-timed-inactive-get-inputs", "cosim/master/schedules.py",
     "            if active[i] and handles is not None:\n",
     "            if handles is not None:\n", "master"),
    ("master-n-max-ignores-t0", "cosim/master/algorithm.py",
     "n_max = max(0, math.floor((settings.stop_time - t0) / h + 1e-9))",
     "n_max = max(0, math.floor(settings.stop_time / h + 1e-9))", "master"),
    ("master-latency-one-short", "cosim/master/schedules.py",
     "self._queues[i].append((k + self._delays[i], fresh))",
     "self._queues[i].append((k + self._delays[i] - 1, fresh))", "master"),
    ("master-jitter-step-nominal", "cosim/master/schedules.py", "c.do_step(t, s.length * self._h)",
     "c.do_step(t, s.n * self._h)", "master"),
    ("master-jitter-sample0-moves", "cosim/master/schedules.py", "if j == 0 or jitter == 0.0:",
     "if jitter == 0.0:", "master"),
    # the mappings and the loop they make
    ("loop-composed-offset-sign", "cosim/entry/system.py",
     "mi.offset - mi.gain * po.offset / po.gain))",
     "mi.offset + mi.gain * po.offset / po.gain))", "mapping"),
    ("loop-alias-offset-sign", "cosim/entry/system.py",
     "aliases.append(Alias(role, contract, m.name, 1.0 / m.gain, -m.offset / m.gain))",
     "aliases.append(Alias(role, contract, m.name, 1.0 / m.gain, m.offset / m.gain))",
     "mapping"),
    ("loop-bank-gain-inverted", "cosim/entry/system.py",
     'conns.append(Connection("controller", co.name, "plant", pi.name, pi.gain / co.gain,',
     'conns.append(Connection("controller", co.name, "plant", pi.name, abs(pi.gain) / co.gain,',
     "mapping"),
    ("mapping-unit-offset-unscaled", "cosim/system/mapping.py",
     "return 1.0 / factor, -offset / factor", "return 1.0 / factor, -offset", "mapping"),
    ("mapping-offset-only-not-explicit", "cosim/system/mapping.py",
     'explicit="gain" in value or "offset" in value)', 'explicit="gain" in value)',
     "mapping"),
    # the campaign: draws and statistics
    ("campaign-seed-order", "cosim/studies/campaign/config.py", "SeedSequence([self.seed, i])",
     "SeedSequence([i, self.seed])", "campaign"),
    ("campaign-draw-sorted", "cosim/studies/campaign/config.py",
     "return {d.variable: d.sample(rng) for d in self.dispersions}",
     ("return {d.variable: d.sample(rng) for d in sorted(self.dispersions, "
      "key=lambda d: d.variable)}"), "campaign"),
    ("campaign-std-ddof0", "cosim/studies/campaign/stats.py",
     '"standard_deviation": float(x.std(ddof=1)) if len(x) > 1 else 0.0,\n        "smallest',
     '"standard_deviation": float(x.std()) if len(x) > 1 else 0.0,\n        "smallest',
     "campaign"),
    ("campaign-stats-all-ok-runs", "cosim/studies/campaign/stats.py",
     'ok = [r for r in rows if r["status"] == "ok" and r["termination"] == "velocity-trigger"]',
     'ok = [r for r in rows if r["status"] == "ok"]', "campaign"),
    ("campaign-reachable-includes-short", "cosim/studies/campaign/stats.py", "reach = err[fl == 0.0]",
     "reach = err[fl <= 0.0]", "campaign"),
    ("campaign-excess-sign", "cosim/studies/campaign/stats.py",
     "excess_over_floor_rms_km=float(np.sqrt(np.mean((err - fl) ** 2))),",
     "excess_over_floor_rms_km=float(np.sqrt(np.mean((err + fl) ** 2))),", "campaign"),
    ("floor-short-includes-zero", "cosim/studies/floor.py",
     '"unreachable_short": int(np.sum(fl < 0.0)),',
     '"unreachable_short": int(np.sum(fl <= 0.0)),', "campaign"),
    # the SSP code
    ("ssp-read-offset-default", "cosim/system/ssp.py",
     'offset = _number(label, child, "offset", 0.0)',
     'offset = _number(label, child, "offset", 1.0)', "ssp"),
    ("ssp-start-time-ignored", "cosim/system/ssp.py",
     'system.start_time = _number("ssd:DefaultExperiment", el, "startTime", 0.0)',
     'system.start_time = 0.0', "ssp"),
    # the C glue
    ("glue3-start-time", "fmu_src/native/csrc/fmi3_glue.c",
     "inst->start_time = inst->time = startTime;",
     "inst->start_time = inst->time = 0.0 * startTime;", "glue"),
    ("glue2-start-time", "fmu_src/native/csrc/fmi2_glue.c",
     "inst->start_time = inst->time = startTime;",
     "inst->start_time = inst->time = 0.0 * startTime;", "glue"),
    ("glue-exit-init-time", "fmu_src/native/csrc/instance.c",
     "    inst->time = inst->start_time;\n    if (model_exit_initialization(inst) != 0) {",
     "    inst->time = 0.0;\n    if (model_exit_initialization(inst) != 0) {", "glue"),
    ("glue-step-not-dirty", "fmu_src/native/csrc/instance.c",
     "    inst->time = t + h;\n    inst->dirty = 1;\n", "    inst->time = t + h;\n", "glue"),
]


# A second, fresh set (written after the refactor into one-job modules): `--set fresh`.
FASTLOOP_C = "cosim/master/compiled_loop.c"
FRESH = [
    # the plant (Python)
    ("f-plant-gamma-centrifugal-sign", "plant/dynamics.py",
     "lift * math.cos(sigma) / v - (g / v - v / r) * cg,",
     "lift * math.cos(sigma) / v - (g / v + v / r) * cg,", "plant"),
    ("f-plant-longitude-rate-cos", "plant/dynamics.py",
     "vcg_r * sc / math.cos(theta),", "vcg_r * sc * math.cos(theta),", "plant"),
    ("f-plant-kdrag-half-dropped", "plant/dynamics.py",
     "self.k_drag = p.reference_area * p.drag_coefficient / (2.0 * p.flown_mass)",
     "self.k_drag = p.reference_area * p.drag_coefficient / p.flown_mass", "plant"),
    ("f-plant-crossrange-normal-sign", "plant/geometry.py",
     "dn = px * n0 + py * n1 + pz * n2", "dn = px * n0 + py * n1 - pz * n2", "plant"),
    ("f-plant-sensor-index-no-guard", "plant/sensors.py",
     "return math.floor(t / period + 1e-9)", "return math.floor(t / period)", "plant"),
    ("f-plant-sensor-bias-sign", "plant/sensors.py", "x = true + bias", "x = true - bias",
     "plant"),
    ("f-plant-skip-out-direction", "plant/flight.py",
     "(_R, p.planet_radius + p.skip_out_altitude, +1, Termination.SKIP_OUT),",
     "(_R, p.planet_radius + p.skip_out_altitude, -1, Termination.SKIP_OUT),", "plant"),
    ("f-plant-average-window-index0", "plant/flight.py",
     "self._avg = [p.accel_average_period, t0, 1, 0.0, drag0]",
     "self._avg = [p.accel_average_period, t0, 0, 0.0, drag0]", "plant"),
    ("f-plant-wrap-minus-pi", "plant/actuator.py", "    if y < 0.0:\n        y += TWO_PI",
     "    if y <= 0.0:\n        y += TWO_PI", "plant"),
    # the plant (C)
    ("f-cplant-longitude-rate-cos", PLANT_C, "dx[1] = vcg_r * sc / cos(theta);",
     "dx[1] = vcg_r * sc;", "native"),
    ("f-cplant-cl-factor-dropped", PLANT_C,
     "double cl = v[VR_LIFT_TO_DRAG] * nominal_cd * v[VR_CL_FACTOR];",
     "double cl = v[VR_LIFT_TO_DRAG] * nominal_cd;", "native"),
    ("f-cplant-skip-level-altitude", PLANT_C,
     "p->ev_level[2] = v[VR_PLANET_RADIUS] + v[VR_SKIP_OUT_ALTITUDE];",
     "p->ev_level[2] = v[VR_SKIP_OUT_ALTITUDE];", "native"),
    ("f-cplant-average-lift-unscaled", PLANT_C,
     "v[VR_LIFT_ACC] = p->avg_mean * (p->c.k_lift / p->c.k_drag);",
     "v[VR_LIFT_ACC] = p->avg_mean;", "native"),
    # the guidance (Python)
    ("f-guidance-rate-model-gravity", "controller/guidance.py",
     "return drag * (-v * s / m.scale_height - 2.0 * drag / v - 2.0 * g * s / v)",
     "return drag * (-v * s / m.scale_height - 2.0 * drag / v - g * s / v)", "guidance"),
    ("f-guidance-window-lift-unscaled", "controller/guidance.py",
     "lift = lift_mean * (drag / drag_mean) if drag_mean != 0.0 else lift_mean",
     "lift = lift_mean", "guidance"),
    ("f-observer-rk4-gamma-term", "controller/observer.py",
     "gamma = period * (eye + mt / 2.0 + mt2 / 6.0 + mt3 / 24.0) @ n",
     "gamma = period * (eye + mt / 2.0 + mt2 / 6.0 + mt3 / 6.0) @ n", "guidance"),
    ("f-observer-period-change-ignored", "controller/observer.py",
     "if period != self._period:", "if self._period is None:", "guidance"),
    ("f-modes-raw-scale-at-target", "controller/modes.py",
     "    if range_to_go <= 0.0:\n        return K_MAX",
     "    if range_to_go < 0.0:\n        return K_MAX", "guidance"),
    ("f-modes-filter-euler", "controller/modes.py",
     "alpha = 1.0 - math.exp(-period / self.settings.time_constant)",
     "alpha = period / self.settings.time_constant", "guidance"),
    ("f-modes-e-ddot-gravity-sign", "controller/modes.py",
     "e_ddot = -(drag_rate * v - drag * (drag + g * math.sin(gamma)))",
     "e_ddot = -(drag_rate * v - drag * (drag - g * math.sin(gamma)))", "guidance"),
    ("f-modes-trigger-correction-sign", "controller/modes.py",
     "return self.range_to_go(energy) - g_f * dr / self._last",
     "return self.range_to_go(energy) + g_f * dr / self._last", "guidance"),
    ("f-computer-window-rate-unscaled", "controller/computer.py",
     "now_rate, now_ddot = k * dd_t + obs.x2_hat, k * ddd_t",
     "now_rate, now_ddot = dd_t + obs.x2_hat, k * ddd_t", "guidance"),
    ("f-parameters-closed-open-swapped", "controller/parameters.py",
     "return value >= self.lower if self.closed else value > self.lower",
     "return value > self.lower if self.closed else value >= self.lower", "guidance"),
    # the guidance (C)
    ("f-cguidance-m11-eps", GUID_C, "m->m[1][1] = -m->b / m->eps0;",
     "m->m[1][1] = -m->b / m->eps;", "native"),
    ("f-cguidance-freeze-still-updates", GUID_C,
     "if (togo < m->freeze) { m->frozen = 1; return; }",
     "if (togo < m->freeze) { m->frozen = 1; }", "native"),
    ("f-cguidance-eff-ddot-edot-once", GUID_C,
     "out[2] = d_e[2] * e_dot * e_dot + d_e[1] * e_ddot;",
     "out[2] = d_e[2] * e_dot + d_e[1] * e_ddot;", "native"),
    # the master: schedules, recorder, thresholds, compiled loop
    ("f-master-jitter-in-seconds", "cosim/master/schedules.py",
     "x = jitter_draw(seed, component, j) * jitter / h",
     "x = jitter_draw(seed, component, j) * jitter", "master"),
    ("f-master-arrive-one-late", "cosim/master/schedules.py", "while q and q[0][0] <= k:",
     "while q and q[0][0] < k:", "master"),
    ("f-master-timed-first-exchange-scheme", "cosim/master/schedules.py",
     'self._exchange(0, [True] * len(self._plan), "gauss-seidel", True)',
     "self._exchange(0, [True] * len(self._plan), self._scheme, True)", "master"),
    ("f-master-threshold-offset-sign", "cosim/master/algorithm.py", "when_x = a * float(value) + b",
     "when_x = a * float(value) - b", "master"),
    ("f-recorder-first-column", "cosim/master/recorder.py", "        col = 1\n", "        col = 0\n",
     "master"),
    ("f-fastloop-latency-only-plain", "cosim/master/compiled.py",
     "general = general or s.rate != 1 or s.delay != 0 or s.jitter != 0.0",
     "general = general or s.rate != 1 or s.jitter != 0.0", "fastloop"),
    ("f-cloop-timed-first-exchange-scheme", FASTLOOP_C,
     "int st = r->general ? timed_exchange(&x, 0, active, 0, 1) : gauss_seidel(&x);",
     "int st = r->general ? timed_exchange(&x, 0, active, r->scheme, 1) : gauss_seidel(&x);",
     "fastloop"),
    ("f-cloop-jitter-in-seconds", FASTLOOP_C, "double y = u * jitter / h;",
     "double y = u * jitter;", "fastloop"),
    ("f-cloop-latency-one-short", FASTLOOP_C, "q->at[slot] = k + c->delay;",
     "q->at[slot] = k + c->delay - 1;", "fastloop"),
    ("f-cloop-offset-dropped", FASTLOOP_C,
     "for (int p = 0; p < n; p++) buf[p] = src[s[p]] * gain[p] + off[p];",
     "for (int p = 0; p < n; p++) buf[p] = src[s[p]] * gain[p];", "fastloop"),
    ("f-cloop-jitter-step-nominal", FASTLOOP_C,
     "double hi = r->general ? (double)(sched[i].next - sched[i].current) * h : h;",
     "double hi = r->general ? (double)comps[i].rate * h : h;", "fastloop"),
    # the mappings
    ("f-mapping-base-unit-offset-default", "cosim/system/mapping.py",
     "return exps, float(b.factor or 1.0), float(b.offset or 0.0)",
     "return exps, float(b.factor or 1.0), float(b.offset or 1.0)", "mapping"),
    # the campaign
    ("f-dispersion-std-zero-refused", "cosim/studies/campaign/dispersions.py",
     "if self.mean is None or self.std is None or self.std < 0:",
     "if self.mean is None or self.std is None or self.std <= 0:", "campaign"),
    ("f-stats-smallest-absolute", "cosim/studies/campaign/stats.py",
     '"smallest_absolute": float(np.abs(x).min()),', '"smallest_absolute": float(abs(x.min())),',
     "campaign"),
    ("f-stats-reachable-max-abs", "cosim/studies/campaign/stats.py",
     "reachable_downrange_max_abs_km=float(np.abs(reach).max())",
     "reachable_downrange_max_abs_km=float(reach.max())", "campaign"),
    ("f-stats-empty-termination-key", "cosim/studies/campaign/stats.py",
     'reason = r["termination"] or "none"', 'reason = r["termination"]', "campaign"),
    ("f-resume-last-ok-wins", "cosim/studies/campaign/resume.py",
     'if i not in chosen or (rows[chosen[i]]["status"] != "ok" and r["status"] == "ok"):',
     'if i not in chosen or r["status"] == "ok":', "campaign"),
    ("f-resume-beyond-off-by-one", "cosim/studies/campaign/resume.py",
     'if int(r["run"]) >= config.runs})', 'if int(r["run"]) > config.runs})', "campaign"),
    ("f-cache-key-controller-mapping-dropped", "cosim/studies/worker_cache.py",
     "repr(exp.plant_mapping), repr(exp.controller_mapping), repr(exp.solver()),",
     "repr(exp.plant_mapping), repr(exp.solver()),", "campaign"),
    ("f-cache-floor-default-scale-height", "cosim/studies/worker_cache.py",
     'float(ctrl.get("scale_height", DEFAULT_SCALE_HEIGHT)))', "DEFAULT_SCALE_HEIGHT)",
     "campaign"),
    ("f-summary-sync-exact-equality", "cosim/entry/summary.py",
     "return np.abs(state_time - time) <= 1e-9 * np.maximum(1.0, np.abs(time))",
     "return state_time == time", "campaign"),
    ("f-summary-contract-offset-dropped", "cosim/entry/summary.py",
     "return x * a.factor + a.offset if a is not None else x",
     "return x * a.factor if a is not None else x", "campaign"),
    ("f-summary-latency-in-steps", "cosim/entry/summary.py",
     '"latency_s": exp.comm_step * exp.latency_steps(),', '"latency_s": exp.latency_steps(),',
     "campaign"),
    # the SSP code
    ("f-ssp-alias-offset-default", "cosim/system/ssp.py", '_number(where, el, "offset", 0.0)',
     '_number(where, el, "offset", 1.0)', "ssp"),
    ("f-ssp-alias-factor-inverted", "cosim/system/ssp.py",
     "variable=a.variable, factor=repr(float(a.factor)),",
     "variable=a.variable, factor=repr(1.0 / float(a.factor)),", "ssp"),
    ("f-description-to-fmu-order", "cosim/system/description.py",
     "return (value - self.offset) / self.factor", "return value / self.factor - self.offset",
     "ssp"),
    ("f-description-offset-only-alias-unapplied", "cosim/system/description.py",
     "and (a.factor, a.offset) != (1.0, 0.0)):", "and a.factor != 1.0):", "ssp"),
    ("f-description-locate-end-sign", "cosim/system/description.py",
     "min(1.0, max(0.0, (x - y0) / (y1 - y0)))", "min(1.0, max(0.0, (y0 - x) / (y1 - y0)))",
     "ssp"),
    # the FMI glue
    ("f-glue-parameter-refused-in-init", "fmu_src/native/csrc/instance.c",
     "inst->mode != MODE_INSTANTIATED &&\n        inst->mode != MODE_INIT) {",
     "inst->mode != MODE_INSTANTIATED) {", "glue"),
    ("f-glue-set-state-clean", "fmu_src/native/csrc/instance.c", "inst->dirty = s->dirty;",
     "inst->dirty = 0;", "glue"),
    ("f-glue-reset-keeps-values", "fmu_src/native/csrc/instance.c",
     "void glue_reset(Instance *inst) {\n    set_defaults(inst);\n",
     "void glue_reset(Instance *inst) {\n", "glue"),
    ("f-glue2-last-successful-start", "fmu_src/native/csrc/fmi2_glue.c",
     "{ *value = INST(c)->time; return fmi2OK; }",
     "{ *value = INST(c)->start_time; return fmi2OK; }", "glue"),
    ("f-glue3-time-variable-start", "fmu_src/native/csrc/fmi3_glue.c",
     "if (vr[i] == VR_TIME) value[i] = inst->time;",
     "if (vr[i] == VR_TIME) value[i] = inst->start_time;", "glue"),
]
SETS = {"first": MUTANTS, "fresh": FRESH}


def run_pytest(files, timeout):
    cmd = [sys.executable, "-m", "pytest", "-x", "-q", "-m", "not slow", "-p",
           "no:cacheprovider", "-rfE", *files]
    env = {**os.environ, "MPLBACKEND": "Agg"}
    try:
        p = subprocess.run(cmd, check=False, cwd=ROOT, capture_output=True, text=True,
                           timeout=timeout, env=env)
    except subprocess.TimeoutExpired:
        return True, "timeout"
    if p.returncode == 0:
        return False, ""
    m = re.search(r"^(FAILED|ERROR) (\S+)", p.stdout, re.MULTILINE)
    return True, m.group(2) if m else f"exit {p.returncode}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--set", choices=("first", "fresh", "all"), default="first",
                    help="the first set (MUTANTS), the fresh one (FRESH), or both")
    ap.add_argument("--only", nargs="*", default=None)
    ap.add_argument("--new", nargs="*", default=[])
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--timeout", type=float, default=900.0)
    args = ap.parse_args(argv)
    mutants = MUTANTS + FRESH if args.set == "all" else SETS[args.set]
    ids = [m[0] for m in MUTANTS + FRESH]
    if len(set(ids)) != len(ids):
        print("mutant ids are not unique")
        return 2
    for mid, path, old, new, group in mutants:
        n = (ROOT / path).read_text().count(old)
        if n != 1 or group not in GROUPS:
            print(f"{mid}: {path}: {n} occurrences of the old text (or group {group!r})")
            return 2
    if args.check:
        print(f"{len(mutants)} mutants, each old text found once")
        return 0
    if subprocess.run(["git", "diff", "--quiet", "--", "."], check=False,
                      cwd=ROOT).returncode != 0:
        print("the tree has changes: commit or stash them first")
        return 2
    before = after = total = 0
    for mid, path, old, new, group in mutants:
        if args.only and mid not in args.only:
            continue
        total += 1
        file = ROOT / path
        text = file.read_text()
        t = time.perf_counter()
        try:
            file.write_text(text.replace(old, new))
            caught, by = run_pytest(GROUPS[group], args.timeout)
            caught_after, by_after = caught, by
            if not caught and args.new:
                caught_after, by_after = run_pytest(args.new, args.timeout)
        finally:
            file.write_text(text)
        before += caught
        after += caught_after
        verdict = ("caught" if caught else
                   "caught by the new tests" if caught_after else "SURVIVED")
        print(f"{mid:38s} {verdict:24s} {by or by_after}  ({time.perf_counter() - t:.0f} s)",
              flush=True)
    if total:
        print(f"caught: {before}/{total} by the groups, {after}/{total} with "
              f"{' '.join(args.new) or 'nothing more'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
