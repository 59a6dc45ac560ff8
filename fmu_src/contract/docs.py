"""Write docs/interface.md, the contract a third-party FMU must meet, from the variable tables.

    python -m entry_cosim.fmu_src.contract.docs            # rewrite docs/interface.md
    python -m entry_cosim.fmu_src.contract.docs --check    # exit 1 if docs/interface.md is out of date
"""

from __future__ import annotations

import sys
from pathlib import Path

from .interface import DERIVATIONS, GUIDANCE_VARIABLES, LOOP_CONNECTIONS, PLANT_SIGNALS, PLANT_VARIABLES, READ_WHEN, tier_of
from .model_description import FMI3_TYPE

DOC = Path(__file__).resolve().parents[2] / "docs" / "interface.md"

INTRO = """\
# FMU interface contract

This file is generated from `fmu_src/contract/interface.py` by `python -m entry_cosim.fmu_src.contract.docs`; edit the
tables there, not this file.

Two FMI 2.0 co-simulation FMUs make the closed loop: **EntryPlant** (the vehicle, its
atmosphere and its sensors) and **DragGuidance** (the guidance law and the high-gain
observer). Either can be replaced by an FMU from another tool that meets this contract:
the variables below with these names, causalities, types and units (SI throughout; angles in
radians), and the timing semantics that follow. An FMU with other names or units connects
through a mapping file (`--plant-mapping`, `--controller-mapping`; see
[Bringing your own FMU](own-fmu.md)): its names, and units converted from its own unit
definitions.

FMI 3.0 FMUs meet the same contract: its Real is a Float64 (or Float32), its Integer an
Int32 (or any IntN/UIntN), compared by kind; `entry-cosim check` names the FMU's own types.
A variable's unit is its `unit` attribute or, without one, the unit of its `declaredType`
(FMI 3.0 `Float64Type`, FMI 2.0 `SimpleType`), converted through the BaseUnit factor and
offset of its unit definition.

## What needs each variable (tiers)

The column "needed by" of every table says which tier needs the variable:

* **the loop**: the plant signals the connected guidance reads, the bank command, and a stop
  signal. A replacement must have these. The loop is built from what the guidance actually
  has: each guidance input is fed by one plant signal (any plant output of this contract).
  The stop signal may be an Integer, a Boolean or a Real output (the flight ends when it is
  non-zero or true) or, for a plant without one, a condition on a plant output named in the
  plant's mapping (`stop_when = "velocity <= 503"`), which the master evaluates at
  communication points, interpolating the end state linearly to the crossing (on a Model
  Exchange plant: located by the master's integrator as a state event). The threshold
  may be a plant parameter (`stop_when = "velocity <= trigger_velocity"`): the master
  compares with the value that parameter has in each run (`--set`, sweeps, dispersions).
  A mapping that gives both a stop signal and `stop_when` keeps both: the flight ends where
  either first holds (`check` and `run` warn).
* **the summary**: altitude and downrange at the end. When absent they are derived:
{derivations}  The summary says what it derived (`derived`) and what was not given (`not_given`).
* **diagnostics**: everything else (`state_time`, crossrange, density, gravity, the true
  accelerations, every guidance output except its command). A missing diagnostic is a note
  in `entry-cosim check`, never an error; the summary, the CSV and the figures leave it out
  and say so.

Parameters are needed only by a study that sets them (by these contract names; a mapping
gives the FMU's names).

## Timing semantics

* Communication points are t_k = t0 + k h. The master sets inputs at t_k, reads outputs at
  t_k, then calls `fmi2DoStep(t_k, h)` on every FMU.
* **Plant**: `bank_angle` is held constant over [t_k, t_k + h] (zero-order hold). After the
  step, every output describes the state at t_k + h, except after the flight has ended inside
  the step: then `termination` is non-zero and says why, and every output describes
  the state *at the event*, whose time is `state_time`. The plant has no direct feedthrough:
  no output depends on `bank_angle` at the same instant (ModelStructure declares
  `dependencies=""`). Its results must not depend on h beyond its integrator's accuracy
  (`run` and `check --fly` measure it on the plant's first seconds: own-fmu.md).
* **Guidance**: a sampled-data computer with period h. Its outputs at t_k are a direct
  feedthrough of its inputs at t_k (after `fmi2SetReal` on the inputs, `fmi2GetReal` returns
  the command for those inputs); `fmi2DoStep(t_k, h)` advances the observer over
  [t_k, t_k + h] with the sample taken at t_k held. The reference D*(t) is looked up at the
  current communication time.
* **Coupling**: with the master's default Gauss-Seidel scheme and the order
  (plant, controller), the command held over [t_k, t_k + h] is computed from the plant
  outputs at t_k (zero delay). With Jacobi it is computed from the plant outputs at t_(k-1)
  (one step of delay in the measurement path), as in libcosim.
* **Flight-computer timing** (the master's, so it holds for any guidance FMU):
  `--latency L` applies the command computed from the sample at t_k from t_k + L until the
  next command arrives (L a whole multiple of h, 0 <= L <= T_c; over [t0, t0 + L) the
  first command). With L = T_c under Gauss-Seidel the loop is a pure one-period command
  delay: the command is computed at t_k from the sample, the observer state and the
  reference *at t_k*, and flown over [t_k + T_c, t_k + 2 T_c]. Jacobi is not that: its
  command over [t_k, t_k + T_c] comes from the *previous* sample but is computed with the
  observer state and the reference of t_k, a mismatch the law reads as a drag error.
  Measured on the dispersed case (density x1.1, C_D x0.9, observer): downrange error
  -1.607 km without delay, -1.613 km with L = T_c, -2.475 km with Jacobi at h = 0.1 s;
  -1.637, -1.715 and -8.339 km at h = 1 s. `--jitter J` moves each guidance sample by
  whole plant steps drawn within +-J; the guidance is stepped by the actual time between
  its samples (`fmi2DoStep`'s step size), and must use it.
* **Stop**: the master stops at the first communication point where the plant's
  `termination` (or the output the mapping names for it) is non-zero or true, or where the
  mapping's `stop_when` condition holds. The standard's own stop channel is honoured too,
  for any FMU of the loop: FMI 3.0 `fmi3DoStep` returning `terminateSimulation = true`;
  FMI 2.0 `fmi2DoStep` returning `fmi2Discard` with `fmi2GetBooleanStatus(fmi2Terminated)`
  true (a discard without it, or with an error logged, is a failed step); for a Model
  Exchange plant the `terminateSimulation` flag of `fmi2NewDiscreteStates` /
  `fmi3UpdateDiscreteStates` (or of the completed-integrator-step call). The FMU is not
  stepped again; the master exchanges and records at the next communication point and ends
  there (`end_located_by = "terminate-simulation"`, the end time the FMU's
  `lastSuccessfulTime` / event time). A stop signal or `stop_when` that holds at that point
  wins, and is located as always; a plant with neither ends only through this channel or at
  the stop time.
* **Model Exchange plants**: a plant FMU that offers Model Exchange and no Co-Simulation is
  integrated by the master between communication points with `bank_angle` held (scipy RK45,
  `--me-rtol`, default 1e-8; `--me-method DOP853`), its state events located from its event
  indicators to 1e-10 s, its time events and event iterations handled, its
  completed-integrator-step call made after every accepted integrator step (unless the FMU
  says it needs none) and its answer acted on there. Its stop signal (turning at an event
  or inside a step) and its `stop_when` are located by the integrator as state events: the
  flight ends at the event's instant, the outputs of that instant recorded at the next
  communication point (`end_located_by = "state-event"`).
* **Errors**: an FMU that cannot go on (non-finite input, invalid parameter, divergence)
  returns `fmi2Discard` or `fmi2Error` and logs why with status error; a pythonfmu FMU logs
  invalid parameters at `fmi2ExitInitializationMode` (which it cannot fail) and refuses every
  step after that.

"""


def _need(v, role: str) -> str:
    tier = tier_of(v, role)
    if v.name == "termination":
        return "the loop (stop signal: Integer, Boolean or Real, or a stop_when condition)"
    if role == "plant" and tier == "loop" and v.causality == "output":
        return "the loop, when the guidance reads it"
    if role == "controller" and v.causality == "input":
        if v.name in READ_WHEN:  # read only in one mode: a plant without it flies the mode off
            param, value = READ_WHEN[v.name]
            said = ("true" if value else "false") if isinstance(value, bool) else repr(value)
            return f"the loop, when the guidance has it and {param} = {said}"
        return "the loop, when the guidance has it"
    return {"loop": "the loop", "summary": "the summary (derived when absent)",
            "diagnostic": "diagnostics", "parameter": "a study that sets it"}[tier]


def _table(variables, causality: str, role: str) -> str:
    rows = [v for v in variables if v.causality == causality]
    if not rows:
        return ""
    lines = ["| name | type (FMI 2.0 / 3.0) | unit | start | needed by | description |",
             "|---|---|---|---|---|---|"]
    for v in rows:
        start = "" if v.start is None else (f"{v.start!r}" if isinstance(v.start, str)
                                             else f"{v.start:.10g}")
        unit = v.unit or "-"
        note = " *(optional: a replacement FMU may leave it out)*" if v.optional else ""
        lines.append(f"| `{v.name}` | {v.kind} / {FMI3_TYPE.get(v.kind, v.kind)} | {unit} | "
                     f"{start} | {_need(v, role)} | "
                     f"{v.description}{note} |")
    return "\n".join(lines) + "\n"


def render() -> str:
    derivations = "".join(f"  `{k}` = {DERIVATIONS[k]};\n" for k in ("altitude", "downrange"))
    out = [INTRO.replace("{derivations}", derivations)]
    for title, role, variables in (("EntryPlant", "plant", PLANT_VARIABLES),
                                   ("DragGuidance", "controller", GUIDANCE_VARIABLES)):
        out.append(f"## {title}\n")
        for causality, heading in (("input", "Inputs"), ("parameter", "Parameters"),
                                   ("output", "Outputs")):
            table = _table(variables, causality, role)
            if table:
                out.append(f"### {heading}\n\n{table}")
    out.append("A replacement guidance may read any plant output instead of (or besides) "
               "these inputs: " + ", ".join(f"`{n}`" for n in PLANT_SIGNALS) + ". Its "
               "controller mapping names the plant signal that feeds each of its inputs, e.g. "
               "`altitude = { name = \"alt_nav_km\" }` (units converted from its unit "
               "definitions).\n")
    out.append("## Connections of the closed loop (the project's own two FMUs)\n\n"
               "| from | to |\n|---|---|\n"
               + "".join(f"| `{a}.{b}` | `{c}.{d}` |\n" for a, b, c, d in LOOP_CONNECTIONS))
    return "\n".join(out)


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    text = render()
    if "--check" in argv:
        if not DOC.is_file() or DOC.read_text() != text:
            print(f"{DOC} is out of date: run python -m entry_cosim.fmu_src.contract.docs", file=sys.stderr)
            return 1
        return 0
    DOC.parent.mkdir(exist_ok=True)
    DOC.write_text(text)
    print(DOC)
    return 0


if __name__ == "__main__":
    sys.exit(main())
