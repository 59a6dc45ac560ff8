"""The CLI's interoperability commands: export-ssp, check, and run --ssp / --plant-mapping.

Exit codes as in cosim/cli.py: 0 success, 1 failed (or: check found errors), 2 bad input.
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from .errors import ConfigurationError, CosimulationError, FmuLoadError

EXIT_OK, EXIT_FAILED = 0, 1


def add_run_arguments(r) -> None:
    r.add_argument("--ssp", type=Path, metavar="FILE.ssp",
                   help="run this SSP system (components, connections with "
                        "LinearTransformations, parameter bindings) instead of the built-in loop; "
                        "--set overrides its parameters")
    r.add_argument("--plant-mapping", type=Path, metavar="FILE.toml",
                   help="connect the --plant FMU through this mapping (its names and units "
                        "for the contract's, e.g. examples/EntryPlantC.mapping.toml)")


def add_parsers(sub) -> None:
    e = sub.add_parser("export-ssp", help="write the closed loop as an SSP 1.0 archive")
    e.add_argument("out", type=Path, metavar="OUT.ssp")
    e.add_argument("--plant", type=Path, metavar="PATH.fmu", help="plant FMU (default: ours)")
    e.add_argument("--plant-mapping", type=Path, metavar="FILE.toml",
                   help="mapping of the --plant FMU onto the contract")
    e.add_argument("--controller", type=Path, metavar="PATH.fmu",
                   help="guidance FMU (default: ours)")
    e.add_argument("--drag-rate", default="observer", choices=("observer", "measured"))
    e.add_argument("--set", action="append", default=[], metavar="COMPONENT.VARIABLE=VALUE",
                   help="a parameter binding written into the SSP (repeatable)")
    e.add_argument("--ssv", action="store_true",
                   help="write parameter bindings as .ssv files instead of inline")
    e.add_argument("--fmu-dir", type=Path, default=Path("build/fmu"),
                   help="where the project's FMUs are (built there if missing)")
    e.add_argument("--fmus", default="python", choices=("python", "native"),
                   help="the project's pair to pack: python (default) or native (C: "
                        "EntryPlantC through its mapping, DragGuidanceC)")

    c = sub.add_parser("check", help="check an FMU against the interface contract "
                                     "(docs/interface.md)")
    c.add_argument("fmu", type=Path, metavar="FMU")
    c.add_argument("--role", required=True, choices=("plant", "controller"))
    c.add_argument("--mapping", type=Path, metavar="FILE.toml",
                   help="check through this mapping (names, gain/offset)")


def _parameters(sets, drag_rate):
    from .experiment import parse_assignment  # noqa: PLC0415

    params = {"plant": {}, "controller": {"drag_rate_source": drag_rate}}
    for text in sets:
        comp, var, value = parse_assignment(text)
        params[comp][var] = value
    return params


def _loop_system(plant, plant_mapping, controller, params, fmu_dir, fmus="python"):
    from .check import require_contract  # noqa: PLC0415
    from .experiment import ensure_fmus  # noqa: PLC0415
    from .mapping import load_mapping  # noqa: PLC0415
    from .system import entry_loop_system  # noqa: PLC0415

    if plant_mapping is not None and plant is None:
        raise ConfigurationError("--plant-mapping needs --plant (the FMU it maps)")
    for label, path in (("--plant", plant), ("--controller", controller)):
        if path is not None and not Path(path).is_file():
            raise FmuLoadError(f"{label} {path}: no such file")
    mapping = load_mapping(plant_mapping, "plant") if plant_mapping else None
    if fmus == "native" and plant is None and mapping is None:
        from .fmu_src.native import native_mapping  # noqa: PLC0415

        mapping = native_mapping()  # EntryPlantC meets the contract through it
    if plant is None or controller is None:
        own_plant, own_ctrl = ensure_fmus(fmu_dir, fmus=fmus)
        plant = plant or own_plant
        controller = controller or own_ctrl
    if plant != Path(fmu_dir) / "EntryPlant.fmu" or mapping is not None:
        require_contract(plant, "plant", mapping)
    return entry_loop_system(Path(plant), Path(controller), mapping, None, params)


def cmd_export_ssp(args) -> int:
    from .ssp import write_ssp  # noqa: PLC0415

    system = _loop_system(args.plant, args.plant_mapping, args.controller,
                          _parameters(args.set, args.drag_rate), args.fmu_dir, args.fmus)
    out = write_ssp(system, args.out, parameters_in_ssv=args.ssv)
    print(out)
    return EXIT_OK


def cmd_check(args) -> int:
    from .check import check_fmu, errors  # noqa: PLC0415
    from .mapping import load_mapping  # noqa: PLC0415

    mapping = load_mapping(args.mapping, args.role) if args.mapping else None
    found = check_fmu(args.fmu, args.role, mapping)
    for f in found:
        print(f"  {f}")
    bad = errors(found)
    verdict = (f"{len(bad)} error(s): does NOT meet" if bad else "meets")
    print(f"{args.fmu.name} {verdict} the {args.role} contract (docs/interface.md)"
          + (f" through {args.mapping}" if args.mapping else ""))
    return EXIT_FAILED if bad else EXIT_OK


def _units(system) -> dict[str, str]:
    from fmpy import read_model_description  # noqa: PLC0415

    units = {}
    for name, path in system.components:
        md = read_model_description(str(path), validate=False)
        for v in md.modelVariables:
            if v.causality == "output":
                units[f"{name}.{v.name}"] = v.unit or ""
    for a in system.aliases:
        units.setdefault(f"{a.component}.{a.name}", "")
    return units


def _generic_summary(result, system) -> dict:
    return {"status": "ok" if result.ended_by == "stop-signal" else "no-termination",
            "termination": result.ended_by, "final_time_s": float(result.time[-1]),
            "communication_steps": result.steps, "ssp": str(system.source)}


def cmd_run_ssp(args, print_summary) -> int:
    """`entry-cosim run --ssp FILE` or `run --plant X --plant-mapping M` (turned into an SSP)."""
    from . import experiment as ex  # noqa: PLC0415
    from .ssp import read_ssp, write_ssp  # noqa: PLC0415
    from .system import entry_experiment_for, run_system  # noqa: PLC0415

    if args.ssp is not None and (args.plant or args.controller or args.plant_mapping):
        raise ConfigurationError("--ssp describes the whole system: give it without --plant, "
                                 "--controller or --plant-mapping")
    with tempfile.TemporaryDirectory(prefix="entry_ssp_") as tmp:
        if args.ssp is not None:
            system = read_ssp(args.ssp)
            overrides = {}
            for text in args.set:
                comp, var, value = ex.parse_assignment(text)
                overrides.setdefault(comp, {})[var] = value
        else:
            loop = _loop_system(args.plant, args.plant_mapping, args.controller,
                                _parameters(args.set, args.drag_rate), args.fmu_dir)
            system = read_ssp(write_ssp(loop, Path(tmp) / "mapped.ssp"))
            overrides = {}
        try:
            status = EXIT_OK
            try:
                result = run_system(system, comm_step=args.comm_step, scheme=args.scheme,
                                    stop_time=args.stop_time, overrides=overrides)
            except CosimulationError as err:
                print(f"error: {err}", file=sys.stderr)
                if err.partial is None:
                    return EXIT_FAILED
                from .system import apply_aliases  # noqa: PLC0415

                result, status = apply_aliases(err.partial, system), EXIT_FAILED
            for comp, values in overrides.items():
                system.parameters.setdefault(comp, {}).update(values)
            exp = entry_experiment_for(system, args.comm_step, args.scheme)
            try:
                summary = ex.summarize(result, exp) if exp is not None else None
            except KeyError:  # not the entry loop's outputs: a generic summary
                summary = None
            if summary is None:
                summary = _generic_summary(result, system)
                exp = exp or ex.EntryExperiment(comm_step=args.comm_step, scheme=args.scheme)
            summary["ssp"] = str(args.ssp) if args.ssp else None
            files = ex.write_outputs(ex.EntryRun(exp, result, summary, _units(system)), args.out)
        finally:
            system.cleanup()
    print(f"entry-cosim run: {'finished' if status == EXIT_OK else 'FAILED'}"
          + (f" ({args.ssp})" if args.ssp else f" ({args.plant} through {args.plant_mapping})"))
    print_summary(summary)
    print("wrote " + ", ".join(str(f) for f in files))
    return status


__all__ = ["add_parsers", "add_run_arguments", "cmd_check", "cmd_export_ssp", "cmd_run_ssp"]
