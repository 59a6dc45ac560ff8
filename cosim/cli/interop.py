"""The CLI's interoperability commands: export-ssp (the loop as an SSP archive), check (an FMU
against the interface contract), export-fmu (the loop as one container FMU), and the run of
an SSP that is not an entry loop (`entry-cosim run --ssp`).

A run, a campaign or a sweep of swapped FMUs or of an SSP takes the same path as the
project's own loop (cosim/entry/experiment.py: one system description, then the master); only an
SSP whose components are not an entry loop gets the generic run below.

Exit codes as in cosim/cli/main.py: 0 success, 1 failed (or: check found errors), 2 bad input.
"""

from __future__ import annotations

import csv
import json
import sys
from pathlib import Path

from .options import EXIT_FAILED, EXIT_OK
from .options import FMU_DIR_HELP, opt, own, plant_interface, swap
from ..components.component import INTERFACES
from ..components.model_exchange import DEFAULT_SOLVER, SolverOptions
from ..errors import ComponentError, ConfigurationError, CosimulationError
from ..master.result import ERROR
from ..system.assignments import parse_assignments
from ..entry.experiment import EntryExperiment
from ..entry.checks import check
from ..entry import fly as flight
from ..entry.system import describe
from ..system.ssp import LIBCOSIM_FMI3, fmi3_components, write_ssp
from ..components.model_description import read as read_model_description, version_and_interfaces
from ..system.contract import Finding, check_fmu, errors, resolve
from ..entry.step_check import check_plant
from ..master.algorithm import comm_step_problem
from ..system.mapping import load_mapping
from ..system.suggest import write_suggestion
from ..entry.export_fmu import export_loop_fmu
from ..system.mapping import unit_of
from ..entry.outputs import jsonable
from ..system.description import (apply_aliases, locate_end, open_system, resolve_experiment,
                                  settings_for)
from ..system.ssp import read_ssp


def add_export_ssp(sub) -> None:
    e = sub.add_parser("export-ssp", help="write the closed loop as an SSP 1.0 archive",
                       parents=[opt("--plant", "plant FMU (default: ours)"),
                                opt("--controller", "guidance FMU (default: ours)"),
                                *swap(ssp=False), opt("--drag-rate"),
                                opt("--set", "a parameter binding written into the SSP, by "
                                    "contract or FMU name (repeatable)"),
                                own("--ssv", action="store_true", help="write parameter "
                                    "bindings as .ssv files instead of inline"),
                                opt("--fmu-dir", FMU_DIR_HELP),
                                opt("--fmus", "the project's pair to pack: python (default) or "
                                    "native (C: EntryPlantC through its mapping, "
                                    "DragGuidanceC)"),
                                plant_interface()])
    e.add_argument("out", type=Path, metavar="OUT.ssp", help="the SSP file to write")


def add_check(sub) -> None:
    c = sub.add_parser("check", help="check an FMU against the interface contract "
                                     "(docs/interface.md)",
                       parents=[own("--role", required=True, choices=("plant", "controller"),
                                    help="the contract to check against: plant or "
                                         "controller (docs/interface.md)"),
                                own("--mapping", type=Path, metavar="FILE.toml",
                                    help="check through this mapping (names, units, "
                                         "gain/offset)"),
                                opt("--plant-mapping", "the same as --mapping, for --role "
                                    "plant"),
                                opt("--controller-mapping", "the same as --mapping, for --role "
                                    "controller"),
                                opt("--comm-step", "with --fly: the communication step to "
                                    "check [s] (default 0.1)"),
                                opt("--fmu-dir", "with --fly: where our guidance FMU is (built "
                                    "when missing or stale; default build/fmu)"),
                                opt("--fmus", "with --fly: our guidance flown, python "
                                    "(default) or native")])
    c.add_argument("fmu", type=Path, metavar="FMU", help="the FMU to check")
    c.add_argument("--fly", action="store_true",
                   help="also fly the plant for its first seconds: with our guidance, the "
                        "plausibility of its mapped outputs; on the contract's open loop, its "
                        "co-simulation against its own Model Exchange (an FMU with both), "
                        "or the step against a finer one (co-simulation only)")
    c.add_argument("--suggest-mapping", type=Path, metavar="OUT.toml",
                   help="write a draft mapping for this FMU (matched by names, units and "
                        "descriptions; every guess is marked) to OUT.toml")


def add_export_fmu(sub) -> None:
    f = sub.add_parser("export-fmu", help="write the whole closed loop as one co-simulation "
                                          "FMU (fmpy's container FMU)",
                       parents=[opt("--fmus", "the pair inside: python (needs a host Python "
                                    "with numpy and scipy) or native (C: needs nothing)"),
                                opt("--set", "a parameter value of the loop FMU (repeatable)"),
                                opt("--comm-step", "the container's fixed step [s] (default "
                                    "0.1)"),
                                opt("--drag-rate"), opt("--fmu-dir", FMU_DIR_HELP)])
    f.add_argument("out", type=Path, metavar="OUT.fmu", help="the FMU file to write")


def _parameters(sets, drag_rate):

    params = parse_assignments(sets)
    if drag_rate != "observer":
        params["controller"].setdefault("drag_rate_source", drag_rate)
    return params


def cmd_export_ssp(args) -> int:

    for role in ("plant", "controller"):
        if getattr(args, f"{role}_mapping") is not None and getattr(args, role) is None:
            raise ConfigurationError(f"--{role}-mapping needs --{role} (the FMU it maps)")
    params = _parameters(args.set, args.drag_rate)
    exp = EntryExperiment(plant_fmu=args.plant, controller_fmu=args.controller,
                          fmu_dir=args.fmu_dir, plant_parameters=params["plant"],
                          controller_parameters=params["controller"],
                          plant_mapping=args.plant_mapping,
                          controller_mapping=args.controller_mapping,
                          fmus=args.fmus, plant_interface=args.plant_interface)
    check(exp)  # the parameters' names and types, before anything is built or written
    system = describe(exp)
    try:
        out = write_ssp(system, args.out, parameters_in_ssv=args.ssv)
        fmi3 = fmi3_components(system)
        if fmi3:
            print(f"entry-cosim export-ssp: warning: {', '.join(fmi3)}: FMI 3.0; "
                  f"{LIBCOSIM_FMI3}", file=sys.stderr)
        _warn_model_exchange(system)
    finally:
        system.cleanup()
    print(out)
    return EXIT_OK


def _warn_model_exchange(system) -> None:
    """An SSP with a Model Exchange only FMU: say which masters can run it."""

    for name, fmu in system.components:
        has = version_and_interfaces(fmu)[1]
        if "CoSimulation" not in has:
            print(f"warning: {name} FMU {Path(fmu).name} is Model Exchange only "
                  "(implementation=\"ModelExchange\" in the SSD): `entry-cosim run --ssp` "
                  "integrates it; libcosim takes co-simulation FMUs only", file=sys.stderr)
        elif system.interfaces.get(name) == "model-exchange":
            print(f"warning: {name} FMU {Path(fmu).name}: its Model Exchange interface chosen "
                  "(implementation=\"ModelExchange\" in the SSD): `entry-cosim run --ssp` "
                  "integrates it; a master that takes co-simulation FMUs only runs its "
                  "co-simulation interface or refuses it", file=sys.stderr)


def _role_mapping(args):
    given = [(flag, p) for flag, p in (("--mapping", args.mapping),
                                       (f"--{args.role}-mapping",
                                        getattr(args, f"{args.role}_mapping")))
             if p is not None]
    other = "controller" if args.role == "plant" else "plant"
    if getattr(args, f"{other}_mapping") is not None:
        raise ConfigurationError(f"--{other}-mapping: this check is of the {args.role}; give "
                                 f"its mapping with --mapping or --{args.role}-mapping")
    if len(given) > 1:
        raise ConfigurationError(f"{given[0][0]} and {given[1][0]}: give the mapping once")
    return given[0][1] if given else None


def cmd_check(args) -> int:

    path = _role_mapping(args)
    mapping = load_mapping(path, args.role) if path else None
    if args.suggest_mapping is not None:

        out, n_guess = write_suggestion(args.fmu, args.role, args.suggest_mapping)
        print(f"wrote {out}: a draft {args.role} mapping, {n_guess} line(s) marked as guesses; "
              f"edit it, then: entry-cosim check {args.fmu} --role {args.role} --mapping {out}")
        return EXIT_OK
    found = check_fmu(args.fmu, args.role, mapping)
    if args.fly and args.role == "plant" and not errors(found):
        found += _fly_checks(args, mapping)
    order = {"error": 0, "warning": 1, "note": 2}
    params = [f for f in found if f.severity == "note" and "missing parameter" in f.message]
    for f in sorted(found, key=lambda f: order.get(f.severity, 3)):
        if f not in params:
            print(f"  {f}")
    if params:
        print(f"  note: {len(params)} contract parameter(s) not in this FMU (only a study that "
              "sets them needs them): " + ", ".join(f.variable for f in params))
    bad = errors(found)
    verdict = (f"{len(bad)} error(s): does NOT meet" if bad else "meets")
    notes = sum(f.severity == "note" for f in found)
    warns = sum(f.severity == "warning" for f in found)
    print(f"{args.fmu.name} {verdict} the {args.role} contract (docs/interface.md)"
          + (f" through {path}" if path else "")
          + (f"; {warns} warning(s), {notes} note(s)" if warns or notes else ""))
    if bad and path is None:  # no mapping yet: the draft is one command away
        print(f"a draft mapping to start from: entry-cosim check {args.fmu} --role {args.role} "
              f"--suggest-mapping {Path(args.fmu).stem}.mapping.toml")
    return EXIT_FAILED if bad else EXIT_OK


def _fly_checks(args, mapping) -> list:
    """check --fly, as findings: the plausibility of the plant's first seconds flown by our
    guidance (cosim/entry/plausibility.py: a note, and a warning per fault), and its
    interface or step check (cosim/entry/step_check.py: a warning when its answer depends
    on them, else a note with the figures)."""
    problem = comm_step_problem(args.comm_step)
    if problem:
        raise ConfigurationError(f"--comm-step: {problem}")
    out = []
    try:
        _run, report = flight.plausibility_flight(args.fmu, mapping, args.comm_step,
                                                  fmu_dir=args.fmu_dir, fmus=args.fmus)
        out.append(Finding("note", "(plausibility)", report.note()))
        out += [Finding("warning", "(plausibility)", w) for w in report.warnings()]
    except CosimulationError as err:
        out.append(Finding("warning", "(plausibility)", f"the flight failed: {err}"))
    resolved, _ = resolve(args.fmu, "plant", mapping)
    c = check_plant(args.fmu, resolved, args.comm_step)
    if c is None:
        out.append(Finding("note", "(model)", "--fly: Model Exchange only: the master "
                           "integrates it (its answer does not move with the communication "
                           "step)"))
    else:
        out.append(Finding("warning" if c.depends or c.problem else "note", "(model)",
                           c.line()))
    return out


def cmd_export_fmu(args) -> int:

    params = parse_assignments(args.set)
    params["controller"].setdefault("drag_rate_source", args.drag_rate)
    ctrl = {k: v for k, v in params["controller"].items() if k != "drag_rate_source"}
    check(EntryExperiment(fmu_dir=args.fmu_dir, fmus=args.fmus, comm_step=args.comm_step,
                          drag_rate=params["controller"]["drag_rate_source"],
                          plant_parameters=params["plant"], controller_parameters=ctrl))
    print(export_loop_fmu(args.out, args.fmus, params, args.fmu_dir, args.comm_step))
    return EXIT_OK


def _units(system) -> dict[str, str]:


    units = {}
    for name, path in system.components:
        md = read_model_description(path)
        for v in md.modelVariables:
            if v.causality == "output":
                units[f"{name}.{v.name}"] = unit_of(v)
    return units


# Options of `run` that mean something for the entry pair only: refused for a generic SSP
# (flag, dest, its default), in one line that says so.
ENTRY_ONLY = (("--latency", "latency", 0.0), ("--jitter", "jitter", 0.0),
              ("--jitter-seed", "jitter_seed", 0), ("--controller-period", "controller_period",
                                                    None),
              ("--plant-interface", "plant_interface", "auto"),
              ("--drag-rate", "drag_rate", "observer"), ("--plot", "plot", False),
              ("--fmus", "fmus", "python"))


def _generic_refusals(args) -> None:
    given = getattr(args, "given_options", set())
    for flag, dest, default in ENTRY_ONLY:
        if getattr(args, dest, default) != default or dest in given:
            hint = (": choose a component's interface with --interface COMPONENT="
                    "model-exchange" if dest == "plant_interface" else "")
            raise ConfigurationError(f"{flag}: an option of the entry pair (plant and "
                                     f"controller); {args.ssp} is a generic system{hint}")


def _generic_sets(texts, names) -> dict[str, dict[str, str]]:
    """--set COMPONENT.VARIABLE=VALUE for a generic system: {component: {variable: text}},
    the text converted by each variable's own type when it is set (a 64-bit integer without
    loss, an array as values separated by spaces)."""
    out: dict[str, dict[str, str]] = {}
    for text in texts:
        target, eq, value = text.partition("=")
        comp, dot, var = target.strip().partition(".")
        if not eq or not dot or not var:
            raise ConfigurationError(f"--set {text!r}: give COMPONENT.VARIABLE=VALUE")
        if comp not in names:
            raise ConfigurationError(f"--set {text!r}: no component {comp!r} in the system; "
                                     f"it has {', '.join(names)}")
        if var in out.get(comp, {}):
            raise ConfigurationError(f"--set {comp}.{var}: given twice; give it once")
        out.setdefault(comp, {})[var] = value
    return out


def _generic_interfaces(texts, names) -> dict[str, str]:
    out = {}
    for text in texts:
        comp, eq, iface = text.partition("=")
        if not eq or iface not in INTERFACES[1:]:
            raise ConfigurationError(f"--interface {text!r}: give COMPONENT=co-simulation or "
                                     "COMPONENT=model-exchange")
        if comp not in names:
            raise ConfigurationError(f"--interface {text!r}: no component {comp!r} in the "
                                     f"system; it has {', '.join(names)}")
        out[comp] = iface
    return out


def _cell(x) -> str:
    if isinstance(x, float):  # (numpy's float64 is one)
        return repr(float(x))
    return str(x)


def _write_generic(out: Path, result, units, summary, names) -> list[Path]:
    """trajectory.csv (floats as repr, Int64/UInt64 as written, String as text, Binary as
    hex; names: its columns when no result was recorded) and summary.json."""
    out.mkdir(parents=True, exist_ok=True)
    traj = out / "trajectory.csv"
    names = list(result.columns) if result is not None else names
    with open(traj, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["time [s]"] + [f"{n} [{units[n]}]" if units.get(n) else n for n in names])
        if result is not None:
            cols = [result.time] + [result.columns[n] for n in names]
            for k in range(len(result.time)):
                w.writerow([_cell(c[k]) for c in cols])
    summ = out / "summary.json"
    summ.write_text(json.dumps(jsonable(summary), indent=2) + "\n")
    return [traj, summ]


def _print_generic(summary: dict) -> None:
    keys = ("status", "termination", "final_time_s", "communication_steps", "comm_step_s",
            "start_time_s", "stop_time_s", "scheme")
    width = max(map(len, keys))
    for k in keys:
        v = summary.get(k)
        print(f"  {k:<{width}}  {v:.6g}" if isinstance(v, float) else f"  {k:<{width}}  {v}")
    for name, c in summary["components"].items():
        print(f"  component {name}: {c['fmu']}, FMI {c['fmi_version']} {c['interface']}")


def cmd_run_generic_ssp(args, print_summary) -> int:
    """`entry-cosim run --ssp FILE` of a system that is not an entry loop (no components
    named plant and controller): run it, record every output, a summary of the system flown.

    Options: --comm-step, --stop-time (each: the command line's, else the SSD's
    DefaultExperiment, else the FMUs', else built-in: description.resolve_experiment),
    --scheme, --set COMPONENT.VARIABLE=VALUE (any component), --interface COMPONENT=
    INTERFACE, --me-rtol/--me-method (each Model Exchange component); the entry pair's own
    options are refused (ENTRY_ONLY). A failure at any instant, t0 included, writes the
    folder with what was recorded and a summary that says it failed (exit 1)."""

    _generic_refusals(args)
    solver = SolverOptions(rtol=getattr(args, "me_rtol", DEFAULT_SOLVER.rtol),
                           method=getattr(args, "me_method", DEFAULT_SOLVER.method))
    bad = solver.problems()
    if bad:
        raise ConfigurationError("; ".join(bad))
    given = getattr(args, "given_options", set())
    system = read_ssp(args.ssp)
    try:
        names = [n for n, _ in system.components]
        overrides = _generic_sets(args.set, names)
        interfaces = _generic_interfaces(getattr(args, "interface", []) or [], names)
        exp = resolve_experiment(system, args.comm_step if "comm_step" in given else None,
                                 args.stop_time if "stop_time" in given else None)
        system.start_time = exp["start_time"][0]
        settings = settings_for(system, exp["comm_step"][0], args.scheme, exp["stop_time"][0])
        problems = settings.problems()
        if problems:
            raise ConfigurationError("; ".join(problems))
        for w in system.warnings:
            print(f"warning: {w}", file=sys.stderr)
        master = open_system(system, overrides, solver=solver, interfaces=interfaces)
        try:
            components = {c.name: {"fmu": Path(c.path).name,
                                   "fmi_version": c.model_description.fmiVersion,
                                   "interface": ("model-exchange" if hasattr(c, "solver")
                                                 else "co-simulation")}
                          for c in master.components}
            columns = [f"{c.name}.{n}" for c in master.components for n in c.output_names]
            skipped = [f"{c.name}.{n} ({t})" for c in master.components
                       for n, t in getattr(c, "skipped_outputs", ())]
            if skipped:
                print(f"note: not recorded (this master does not exchange clocks): "
                      f"{', '.join(skipped)}", file=sys.stderr)
            summary = {"status": "ok", "system": system.name, "ssp": str(args.ssp),
                       "components": components,
                       "start_time_s": settings.start_time, "stop_time_s": settings.stop_time,
                       "comm_step_s": settings.comm_step, "scheme": settings.scheme,
                       "experiment_from": {k: v[1] for k, v in exp.items()}}
            status, result = EXIT_OK, None
            try:
                result = master.run(settings)
                locate_end(result, system)
                result = apply_aliases(result, system)
            except CosimulationError as err:
                print(f"error: {err}", file=sys.stderr)
                status, summary["status"], summary["error"] = EXIT_FAILED, "failed", str(err)
                result = apply_aliases(err.partial, system) if err.partial is not None else None
            except ComponentError as err:  # in initialization, before any row
                err = CosimulationError(settings.start_time, [err])
                print(f"error: {err}", file=sys.stderr)
                status, summary["status"], summary["error"] = EXIT_FAILED, "failed", str(err)
            rows = 0 if result is None else len(result.time)
            summary.update(
                termination=result.ended_by if result is not None else ERROR,
                final_time_s=float(result.time[-1]) if rows else None,
                communication_steps=result.steps if result is not None else 0)
            if result is not None and result.metadata.get("terminated"):
                summary["terminated"] = result.metadata["terminated"]
        finally:
            master.close()
        files = _write_generic(Path(args.out), result, _units(system), summary, columns)
    finally:
        system.cleanup()
    print(f"entry-cosim run: {'finished' if status == EXIT_OK else 'FAILED'} ({args.ssp})")
    _print_generic(summary)
    print("wrote " + ", ".join(str(f) for f in files))
    return status


def is_entry_ssp(path) -> bool:
    """Has the SSP components named plant and controller (an entry loop)?"""

    system = read_ssp(path)
    try:
        return {"plant", "controller"} <= {n for n, _ in system.components}
    finally:
        system.cleanup()


__all__ = ["add_check", "add_export_fmu", "add_export_ssp", "cmd_check", "cmd_export_fmu", "cmd_export_ssp", "cmd_run_generic_ssp",
           "is_entry_ssp"]
