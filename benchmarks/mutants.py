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

    python benchmarks/mutants.py [--only ID...] [--new tests/test_x.py ...] [--check]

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

GROUPS = {
    "master": ["tests/test_master.py", "tests/test_master_multirate.py",
               "tests/test_master_timing.py", "tests/test_transformations.py",
               "tests/test_sample_rate.py", "tests/test_timing.py",
               "tests/test_flight_computer.py"],
    "plant": ["tests/test_plant.py", "tests/test_c_plant.py", "tests/test_fmus.py",
              "tests/test_paper_reference.py"],
    "guidance": ["tests/test_guidance.py", "tests/test_fmus.py", "tests/test_closed_loop.py",
                 "tests/test_native_pair.py"],
    "native": ["tests/test_c_plant.py", "tests/test_native_pair.py"],
    "glue": ["tests/test_native_pair.py", "tests/test_c_plant.py",
             "tests/test_fmi3_supplier.py"],
    "mapping": ["tests/test_transformations.py", "tests/test_foreign.py",
                "tests/test_check.py"],
    "campaign": ["tests/test_campaign.py", "tests/test_floor_modes.py"],
    "ssp": ["tests/test_ssp.py", "tests/test_ssp_schema.py", "tests/test_ssp_campaign.py",
            "tests/test_libcosim.py"],
}

PLANT_C = "fmu_src/csrc/entry_plant/model.c"
GUID_C = "fmu_src/csrc/drag_guidance/model.c"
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
    ("plant-start-time-ignored", "fmu_src/entry_plant.py",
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
    ("master-plain-offset-dropped", "cosim/schedules.py",
     "return [outputs[j][p] * g + o for (j, p), (g, o) in zip(sources, transform)]",
     "return [outputs[j][p] * g for (j, p), (g, o) in zip(sources, transform)]", "master"),
    ("master-identity-ignores-offset", "cosim/master.py",
     "return self.gain == 1.0 and self.offset == 0.0",
     "return self.gain == 1.0", "master"),
    ("master-timed-gain-abs", "cosim/schedules.py",
     "return [outputs[j][p] * g + o for (j, p), (g, o) in zip(sources, transform)]",
     "return [outputs[j][p] * abs(g) + o for (j, p), (g, o) in zip(sources, transform)]",
     "master"),
    ("master-jacobi-forward-group-dropped", "cosim/schedules.py",
     "for handles, sources, tf in ((h1, s1, t1), (h2, s2, t2)):",
     "for handles, sources, tf in ((h2, s2, t2),):", "master"),
    ("master-timed-inactive-get-inputs", "cosim/schedules.py",
     "            if active[i] and handles is not None:\n",
     "            if handles is not None:\n", "master"),
    ("master-n-max-ignores-t0", "cosim/master.py",
     "n_max = max(0, math.floor((settings.stop_time - t0) / h + 1e-9))",
     "n_max = max(0, math.floor(settings.stop_time / h + 1e-9))", "master"),
    ("master-latency-one-short", "cosim/schedules.py",
     "self._queues[i].append((k + self._delays[i], fresh))",
     "self._queues[i].append((k + self._delays[i] - 1, fresh))", "master"),
    ("master-jitter-step-nominal", "cosim/schedules.py", "c.do_step(t, s.length * self._h)",
     "c.do_step(t, s.n * self._h)", "master"),
    ("master-jitter-sample0-moves", "cosim/schedules.py", "if j == 0 or jitter == 0.0:",
     "if jitter == 0.0:", "master"),
    # the mappings and the loop they make
    ("loop-composed-offset-sign", "cosim/loop.py",
     "mi.offset - mi.gain * po.offset / po.gain))",
     "mi.offset + mi.gain * po.offset / po.gain))", "mapping"),
    ("loop-alias-offset-sign", "cosim/loop.py",
     "aliases.append(Alias(role, contract, m.name, 1.0 / m.gain, -m.offset / m.gain))",
     "aliases.append(Alias(role, contract, m.name, 1.0 / m.gain, m.offset / m.gain))",
     "mapping"),
    ("loop-bank-gain-inverted", "cosim/loop.py",
     'conns.append(Connection("controller", co.name, "plant", pi.name, pi.gain / co.gain,',
     'conns.append(Connection("controller", co.name, "plant", pi.name, abs(pi.gain) / co.gain,',
     "mapping"),
    ("mapping-unit-offset-unscaled", "cosim/mapping.py",
     "return 1.0 / factor, -offset / factor", "return 1.0 / factor, -offset", "mapping"),
    ("mapping-offset-only-not-explicit", "cosim/mapping.py",
     'explicit="gain" in value or "offset" in value)', 'explicit="gain" in value)',
     "mapping"),
    # the campaign: draws and statistics
    ("campaign-seed-order", "cosim/campaign.py", "SeedSequence([self.seed, i])",
     "SeedSequence([i, self.seed])", "campaign"),
    ("campaign-draw-sorted", "cosim/campaign.py",
     "return {d.variable: d.sample(rng) for d in self.dispersions}",
     ("return {d.variable: d.sample(rng) for d in sorted(self.dispersions, "
      "key=lambda d: d.variable)}"), "campaign"),
    ("campaign-std-ddof0", "cosim/campaign.py",
     '"standard_deviation": float(x.std(ddof=1)) if len(x) > 1 else 0.0,',
     '"standard_deviation": float(x.std()) if len(x) > 1 else 0.0,', "campaign"),
    ("campaign-stats-all-ok-runs", "cosim/campaign.py",
     'ok = [r for r in rows if r["status"] == "ok" and r["termination"] == "velocity-trigger"]',
     'ok = [r for r in rows if r["status"] == "ok"]', "campaign"),
    ("campaign-reachable-includes-short", "cosim/campaign.py", "reach = err[fl == 0.0]",
     "reach = err[fl <= 0.0]", "campaign"),
    ("campaign-excess-sign", "cosim/campaign.py",
     "excess_over_floor_rms_km=float(np.sqrt(np.mean((err - fl) ** 2))),",
     "excess_over_floor_rms_km=float(np.sqrt(np.mean((err + fl) ** 2))),", "campaign"),
    ("floor-short-includes-zero", "cosim/floor.py",
     '"unreachable_short": int(np.sum(fl < 0.0)),',
     '"unreachable_short": int(np.sum(fl <= 0.0)),', "campaign"),
    # the SSP code
    ("ssp-read-offset-default", "cosim/ssp.py",
     'offset = _number(label, child, "offset", 0.0)',
     'offset = _number(label, child, "offset", 1.0)', "ssp"),
    ("ssp-start-time-ignored", "cosim/ssp.py",
     'system.start_time = _number("ssd:DefaultExperiment", el, "startTime", 0.0)',
     'system.start_time = 0.0', "ssp"),
    # the C glue
    ("glue3-start-time", "fmu_src/csrc/fmi3_glue.c",
     "inst->start_time = inst->time = startTime;",
     "inst->start_time = inst->time = 0.0 * startTime;", "glue"),
    ("glue2-start-time", "fmu_src/csrc/fmi2_glue.c",
     "inst->start_time = inst->time = startTime;",
     "inst->start_time = inst->time = 0.0 * startTime;", "glue"),
    ("glue-exit-init-time", "fmu_src/csrc/instance.c",
     "    inst->time = inst->start_time;\n    if (model_exit_initialization(inst) != 0) {",
     "    inst->time = 0.0;\n    if (model_exit_initialization(inst) != 0) {", "glue"),
    ("glue-step-not-dirty", "fmu_src/csrc/instance.c",
     "    inst->time = t + h;\n    inst->dirty = 1;\n", "    inst->time = t + h;\n", "glue"),
]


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
    ap.add_argument("--only", nargs="*", default=None)
    ap.add_argument("--new", nargs="*", default=[])
    ap.add_argument("--check", action="store_true")
    ap.add_argument("--timeout", type=float, default=900.0)
    args = ap.parse_args(argv)
    for mid, path, old, new, group in MUTANTS:
        n = (ROOT / path).read_text().count(old)
        if n != 1 or group not in GROUPS:
            print(f"{mid}: {path}: {n} occurrences of the old text (or group {group!r})")
            return 2
    if args.check:
        print(f"{len(MUTANTS)} mutants, each old text found once")
        return 0
    if subprocess.run(["git", "diff", "--quiet", "--", "."], check=False,
                      cwd=ROOT).returncode != 0:
        print("the tree has changes: commit or stash them first")
        return 2
    before = after = total = 0
    for mid, path, old, new, group in MUTANTS:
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
