"""The CLI's interoperability commands: export-ssp (the loop as an SSP archive), check (an FMU
against the interface contract), export-fmu (the loop as one container FMU), and the run of
an SSP that is not an entry loop (`entry-cosim run --ssp`).

A run, a campaign or a sweep of swapped FMUs or of an SSP takes the same path as the
project's own loop (cosim/entry/experiment.py: one system description, then the master); only an
SSP whose components are not an entry loop gets the generic run below.

Exit codes as in cosim/cli/main.py: 0 success, 1 failed (or: check found errors), 2 bad input.
"""

from __future__ import annotations

import sys
from pathlib import Path

from .options import EXIT_FAILED, EXIT_OK
from .options import FMU_DIR_HELP, opt, own, plant_interface, swap
from ..errors import ConfigurationError, CosimulationError
from ..master.result import STOP_TIME
from ..system.assignments import parse_assignments
from ..entry.experiment import EntryExperiment
from ..entry.checks import check
from ..entry.system import describe
from ..system.ssp import LIBCOSIM_FMI3, fmi3_components, write_ssp
from ..components.model_description import read as read_model_description, version_and_interfaces
from ..system.contract import check_fmu, errors
from ..system.mapping import load_mapping
from ..system.suggest import write_suggestion
from ..entry.export_fmu import export_loop_fmu
from ..system.mapping import unit_of
from ..entry import fly as flight
from ..entry.outputs import write_outputs
from ..system.description import apply_aliases, run_system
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
                                    "controller")])
    c.add_argument("fmu", type=Path, metavar="FMU", help="the FMU to check")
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


def cmd_run_generic_ssp(args, print_summary) -> int:
    """`entry-cosim run --ssp FILE` of a system that is not an entry loop (no components
    named plant and controller): run it, record every output, a generic summary."""

    system = read_ssp(args.ssp)
    try:
        for w in system.warnings:
            print(f"warning: {w}", file=sys.stderr)
        overrides = {c: v for c, v in parse_assignments(args.set).items() if v}
        status = EXIT_OK
        try:
            result = run_system(system, comm_step=args.comm_step, scheme=args.scheme,
                                stop_time=args.stop_time, overrides=overrides)
        except CosimulationError as err:
            print(f"error: {err}", file=sys.stderr)
            if err.partial is None:
                return EXIT_FAILED
            result, status = apply_aliases(err.partial, system), EXIT_FAILED
        summary = {"status": "ok" if result.ended_by != STOP_TIME else "no-termination",
                   "termination": result.ended_by, "final_time_s": float(result.time[-1]),
                   "communication_steps": result.steps, "ssp": str(args.ssp)}
        exp = EntryExperiment(comm_step=args.comm_step, scheme=args.scheme)
        files = write_outputs(flight.EntryRun(exp, result, summary, _units(system)), args.out)
    finally:
        system.cleanup()
    print(f"entry-cosim run: {'finished' if status == EXIT_OK else 'FAILED'} ({args.ssp})")
    print_summary(summary)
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
