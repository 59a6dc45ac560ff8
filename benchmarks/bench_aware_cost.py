"""What the actuator-aware law costs per guidance sample, Python and C.

    python benchmarks/bench_aware_cost.py [--json benchmarks/results_aware_cost.json]

The inputs of one closed-loop flight (the plant, plant/flight.py, with the 20 deg/s,
5 deg/s^2 actuator, a dispersed draw, h = 0.1 s, the aware guidance flying it) are recorded,
then walked again by the guidance alone, with and without the limits told (energy indexing,
range update, lateral logic, Monte Carlo gains): the Python computer (sample + step,
controller/computer.py) and the C guidance (DragGuidanceC.fmu through fmpy: set the inputs,
read the outputs, doStep; the FMI calls are the same in both walks, so the difference is the
law's). Median of `repeats` walks each; the ratio and the difference per sample in one run.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

from entry_cosim.components.fmu import FmuComponent
from entry_cosim.controller import (GuidanceComputer, GuidanceInputs,
                                    GuidanceSettings, ReferenceProfile)
from entry_cosim.controller.modes import EnergyReference
from entry_cosim.fmu_src.contract import interface
from entry_cosim.fmu_src.native.build import build_native_guidance
from entry_cosim.plant.flight import EntryFlight
from entry_cosim.plant.parameters import PlantParameters
from entry_cosim.studies.campaign.config import PAPER_MC_GAINS

DEG = math.pi / 180.0
H = 0.1
LIMITS = {"bank_rate_limit": 20.0 * DEG, "bank_acceleration_limit": 5.0 * DEG}
PARAMS = {"indexing": "energy", "range_update": True, "lateral": True, **PAPER_MC_GAINS}
STARTS = {v.name: v.start for v in interface.GUIDANCE_VARIABLES if v.causality == "parameter"}
PROFILE = ReferenceProfile.load()


def computer(told: bool) -> GuidanceComputer:
    s = GuidanceSettings.from_parameters({**STARTS, **PARAMS, **(LIMITS if told else {})})
    return GuidanceComputer(s, PROFILE, EnergyReference(PROFILE))


def record() -> list[GuidanceInputs]:
    p = PlantParameters(mass_factor=1.02, density_factor=0.9, cl_factor=1.2, cd_factor=0.85,
                        bank_rate_limit=LIMITS["bank_rate_limit"],
                        bank_acceleration_limit=LIMITS["bank_acceleration_limit"])
    flight, c, rows = EntryFlight(p), computer(True), []
    while not flight.ended:
        o = flight.outputs()
        u = GuidanceInputs(*(o[n] for n in GuidanceInputs._fields))
        rows.append(u)
        out = c.sample(len(rows) * H - H, u)
        c.step(H)
        flight.advance(len(rows) * H, out.bank_angle)
    return rows


def walk_python(rows, told: bool) -> float:
    c = computer(told)
    t0 = time.perf_counter()
    for k, u in enumerate(rows):
        c.sample(k * H, u)
        c.step(H)
    return (time.perf_counter() - t0) / len(rows)


def walk_c(fmu, rows, told: bool) -> float:
    comp = FmuComponent("controller", fmu)
    try:
        comp.initialize(0.0, {**PARAMS, **(LIMITS if told else {})})
        s = comp.fmu
        vr = {v.name: v.valueReference for v in comp.model_description.modelVariables}
        ins = [vr[n] for n in GuidanceInputs._fields]
        out = [vr["bank_angle"], vr["bank_cos"]]
        t0 = time.perf_counter()
        for k, u in enumerate(rows):
            s.setReal(ins, list(u))
            s.getReal(out)
            s.doStep(k * H, H)
        return (time.perf_counter() - t0) / len(rows)
    finally:
        comp.close()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", type=Path)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args(argv)
    rows = record()
    out = {"samples": len(rows), "repeats": args.repeats,
           "command": "python benchmarks/bench_aware_cost.py --json "
                      "benchmarks/results_aware_cost.json"}
    with tempfile.TemporaryDirectory() as tmp:
        fmu = build_native_guidance(tmp)
        for lang, walk in (("python", lambda told: walk_python(rows, told)),
                           ("c", lambda told: walk_c(fmu, rows, told))):
            for told in (False, True, False, True):  # interleaved, then the medians
                out.setdefault(f"{lang}_{'aware' if told else 'today'}_us", []).append(
                    statistics.median(walk(told) for _ in range(args.repeats)) * 1e6)
    for lang in ("python", "c"):
        a, b = (min(out.pop(f"{lang}_{k}_us")) for k in ("today", "aware"))
        out[f"{lang}_today_us"], out[f"{lang}_aware_us"] = a, b
        out[f"{lang}_extra_us"], out[f"{lang}_ratio"] = b - a, b / a
        print(f"{lang}: {a:.2f} us -> {b:.2f} us per sample (+{b - a:.2f} us, {b / a:.2f}x)")
    if args.json:
        args.json.write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
