"""entry-cosim: build the FMUs, fly the guided entry, regenerate the reference.

Exit codes: 0 success, 1 the co-simulation failed (partial results are still written; a
campaign: no run succeeded, or runs.csv could not be written), 2 bad input (one line naming
it; nothing was run or written), 130 interrupted. The process ends with os._exit after flushing its output,
because a process that loaded a pythonfmu FMU can abort during interpreter shutdown
after correct results; the exit code is therefore always the true one.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from .errors import ConfigurationError, CosimulationError, EntryCosimError, FmuLoadError
from . import interop_cli, loop_fmu
from .cli_args import OneLineParser, apply_types

EXIT_OK, EXIT_FAILED, EXIT_USAGE = 0, 1, 2


def _add_timing_arguments(p) -> None:
    """A flight computer's timing (run, mc; sweep takes lists of the same)."""
    p.add_argument("--latency", type=float, default=0.0, metavar="L",
                   help="command latency [s]: the command computed from the sample at t_k is "
                        "applied from t_k + L (a whole multiple of --comm-step, 0 <= L <= T_c; "
                        "default 0)")
    p.add_argument("--jitter", type=float, default=0.0, metavar="J",
                   help="sample-time jitter [s]: each guidance sample moves by whole plant "
                        "steps drawn uniformly within +-J (default 0)")
    p.add_argument("--jitter-seed", type=int, default=0, metavar="S",
                   help="seed of the jitter (default 0)")


def _add_me_arguments(p) -> None:
    """How the master integrates a Model Exchange plant (run, mc, sweep)."""
    from .component_me import DEFAULT_SOLVER, METHODS  # noqa: PLC0415

    p.add_argument("--me-rtol", type=float, default=DEFAULT_SOLVER.rtol, metavar="TOL",
                   help="a Model Exchange plant: relative tolerance of the master's integrator "
                        f"between communication points (default {DEFAULT_SOLVER.rtol:g})")
    p.add_argument("--me-method", default=DEFAULT_SOLVER.method, choices=METHODS,
                   help="a Model Exchange plant: scipy's Runge-Kutta method (default "
                        f"{DEFAULT_SOLVER.method})")
    interop_cli.add_plant_interface_argument(p)


def _add_fmus_argument(p) -> None:
    p.add_argument("--fmus", default="python", choices=("python", "native"),
                   help="the project's pair to fly: python (pythonfmu EntryPlant, DragGuidance; "
                        "default) or native (C: EntryPlantC, DragGuidanceC)")


def _parser() -> argparse.ArgumentParser:
    p = OneLineParser(
        prog="entry-cosim", formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="exit codes: 0 done (mc: every run on disk, at least one succeeded; its last "
               "line counts the\nfailed ones); 1 it ran and failed (a flight, every run of a "
               "campaign, runs.csv unwritable\nmid-campaign: --resume completes it); 2 bad "
               "input, one line naming it, nothing run or written;\n130 interrupted",
        description="Mars-entry drag-tracking guidance (ISS law + high-gain observer) as FMI "
                    "co-simulation FMUs (pythonfmu FMI 2.0; native C FMI 2.0 and 3.0): an "
                    "entry-plant FMU, a guidance FMU and an fmpy master.")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    b = sub.add_parser("build", help="build the six FMUs: EntryPlant.fmu and DragGuidance.fmu "
                                     "(pythonfmu), EntryPlantC.fmu and DragGuidanceC.fmu (C, "
                                     "FMI 2.0) and fmi3/ (C, FMI 3.0), the C ones with "
                                     "binaries for Linux, Windows and macOS",
                       description="Build the six FMUs into --out. The C FMUs carry this "
                                   "machine's binary (system C compiler) and, with the "
                                   "ziglang package installed (pip install "
                                   "'entry-cosim[platforms]'), those of linux64, win64, "
                                   "darwin64 (FMI 2.0) and x86_64-linux, aarch64-linux, "
                                   "x86_64-windows, x86_64-darwin, aarch64-darwin (FMI 3.0).")
    b.add_argument("--out", type=Path, default=Path("build/fmu"),
                   help="folder for the FMUs (default: build/fmu)")

    r = sub.add_parser("run", help="co-simulate one guided entry and write its results",
                       description="Co-simulate one guided entry and write its results. The "
                                   "pair it flies (--fmus) is built into --fmu-dir when "
                                   "missing or stale (this machine's binaries; `entry-cosim "
                                   "build` makes all six FMUs with every platform's).")
    r.add_argument("--controller-period", type=float, default=None, metavar="T",
                   help="guidance sample period T_c [s], a whole multiple of --comm-step "
                        "(default: the communication step); the plant keeps stepping every "
                        "H with the command held")
    r.add_argument("--comm-step", type=float, default=0.1, metavar="H",
                   help="communication step [s] (default 0.1)")
    _add_timing_arguments(r)
    _add_me_arguments(r)
    r.add_argument("--scheme", default="gauss-seidel", choices=("gauss-seidel", "jacobi"),
                   help="coupling: gauss-seidel (zero-delay loop, default) or jacobi "
                        "(one step of delay)")
    r.add_argument("--drag-rate", default="observer", choices=("observer", "measured"),
                   help="drag rate fed to the law: observer estimate (default) or the "
                        "plant's true drag rate (the paper's state-feedback case)")
    r.add_argument("--set", action="append", default=[], metavar="COMPONENT.VARIABLE=VALUE",
                   help="set an FMU parameter, e.g. plant.density_factor=1.1 or "
                        "controller.eps=0.3 (repeatable)")
    r.add_argument("--plant", type=Path, metavar="PATH.fmu",
                   help="use this plant FMU instead of the project's EntryPlant")
    r.add_argument("--controller", type=Path, metavar="PATH.fmu",
                   help="use this guidance FMU instead of the project's DragGuidance")
    r.add_argument("--stop-time", type=float, default=1000.0,
                   help="give up if the flight has not ended by then [s] (default 1000)")
    r.add_argument("--out", type=Path, default=Path("results/run"),
                   help="output folder (default results/run)")
    r.add_argument("--plot", action="store_true", help="also write the paper's figures as PNG")
    r.add_argument("--fmu-dir", type=Path, default=Path("build/fmu"),
                   help="where the project's FMUs are (built there if missing)")
    _add_fmus_argument(r)
    interop_cli.add_swap_arguments(r)
    interop_cli.add_parsers(sub)
    loop_fmu.add_parser(sub)

    m = sub.add_parser("mc", help="Monte Carlo campaign of dispersed flights on Dask",
                       description="Fly N dispersed entries (default: the paper's Table 2 "
                                   "dispersions and Monte Carlo gains eps0=20, a=20, b=5, l1=2, "
                                   "l2=1, eps=0.45) and write runs.csv, summary.json, figures.",
                       epilog="exit codes: 0 every run on disk and at least one succeeded "
                              "(the last line counts the failed ones); 1 none succeeded, or "
                              "runs.csv could not be written mid-campaign (--resume completes "
                              "it); 2 bad input or a folder --resume refuses (nothing changed)")
    m.add_argument("--runs", type=int, default=1000, help="number of runs (default 1000)")
    m.add_argument("--seed", type=int, default=0, help="campaign seed (default 0); run i's "
                   "dispersions depend only on (seed, i)")
    m.add_argument("--dispersions", type=Path, metavar="FILE.toml",
                   help="dispersion file (default: the paper's Table 2)")
    m.add_argument("--set", action="append", default=[], metavar="COMPONENT.VARIABLE=VALUE",
                   help="fix an FMU parameter for every run (repeatable)")
    m.add_argument("--controller-period", type=float, default=None, metavar="T",
                   help="guidance sample period [s] (default: the communication step)")
    m.add_argument("--comm-step", type=float, default=0.1, metavar="H",
                   help="communication step [s] (default 0.1)")
    _add_timing_arguments(m)
    _add_me_arguments(m)
    m.add_argument("--scheme", default="gauss-seidel", choices=("gauss-seidel", "jacobi"))
    m.add_argument("--drag-rate", default="observer", choices=("observer", "measured"))
    m.add_argument("--stop-time", type=float, default=1000.0)
    m.add_argument("--plant", type=Path, metavar="PATH.fmu")
    m.add_argument("--controller", type=Path, metavar="PATH.fmu")
    interop_cli.add_swap_arguments(m)
    m.add_argument("--fmu-dir", type=Path, default=Path("build/fmu"))
    _add_fmus_argument(m)
    m.add_argument("--workers", type=int, default=None,
                   help="Dask worker processes on this machine (default: number of cores; "
                        "0: fly in this process)")
    m.add_argument("--scheduler", metavar="ADDRESS",
                   help="run on an existing Dask cluster, e.g. tcp://10.0.0.5:8786")
    m.add_argument("--resume", action="store_true",
                   help="continue the campaign in --out, flying only the missing runs")
    m.add_argument("--retry-failed", action="store_true",
                   help="with --resume: fly the runs recorded as failed again too")
    m.add_argument("--out", type=Path, default=Path("results/mc"),
                   help="output folder (default results/mc)")
    m.add_argument("--no-progress", action="store_true", help="no progress bar")
    m.add_argument("--no-plot", action="store_true", help="no figures")
    m.add_argument("--no-floor", action="store_true",
                   help="do not fly each draw's plant at full lift up and down (the floor "
                        "columns of runs.csv)")

    w = sub.add_parser("sweep", help="fly a grid over FMU parameters and master settings",
                       description="Every option takes a comma-separated list; the grid is "
                                   "their product, e.g. --controller-period 0.1,0.5,1 "
                                   "--set controller.eps=0.2,0.481")
    w.add_argument("--controller-period", metavar="T1,T2,...", help="guidance sample periods [s]")
    w.add_argument("--comm-step", metavar="H1,H2,...", help="plant communication steps [s] "
                   "(default 0.1)")
    w.add_argument("--latency", metavar="L1,L2,...", help="command latencies [s]")
    w.add_argument("--latency-fraction", metavar="F1,F2,...",
                   help="command latencies as fractions of each point's T_c (0 to 1)")
    w.add_argument("--jitter", metavar="J1,J2,...", help="sample-time jitters [s]")
    w.add_argument("--accelerometer", metavar="A1,A2,...",
                   help="instantaneous, average (an integrating accelerometer whose window is "
                        "each point's T_c) and/or average-told (the guidance told so too)")
    w.add_argument("--jitter-seed", metavar="S1,S2,...", help="jitter seeds")
    w.add_argument("--scheme", metavar="S1,S2", help="gauss-seidel and/or jacobi")
    w.add_argument("--drag-rate", metavar="D1,D2", help="observer and/or measured")
    w.add_argument("--set", action="append", default=[], metavar="COMPONENT.VARIABLE=V1,V2,...",
                   help="an FMU parameter axis, e.g. controller.observer_discretization=exact,"
                        "euler or plant.accel_noise_std=0,0.01 (repeatable)")
    w.add_argument("--plant", type=Path, metavar="PATH.fmu")
    w.add_argument("--controller", type=Path, metavar="PATH.fmu")
    interop_cli.add_swap_arguments(w)
    w.add_argument("--fmu-dir", type=Path, default=Path("build/fmu"))
    _add_fmus_argument(w)
    w.add_argument("--stop-time", type=float, default=1000.0)
    _add_me_arguments(w)
    w.add_argument("--workers", type=int, default=None,
                   help="Dask worker processes (default: number of cores; 0: in this process)")
    w.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask cluster")
    w.add_argument("--out", type=Path, default=Path("results/sweep"))
    w.add_argument("--no-progress", action="store_true")
    w.add_argument("--no-plot", action="store_true")

    g = sub.add_parser("reference", help="redesign the reference trajectory and write its table")
    g.add_argument("--out", type=Path, default=None,
                   help="file to write (default: the table shipped in the guidance FMU)")
    apply_types(p)  # every option's type and range (cosim/cli_args.py)
    return p


def _experiment(args):
    from .assignments import parse_assignments  # noqa: PLC0415
    from .experiment import EntryExperiment  # noqa: PLC0415

    params = parse_assignments(args.set)
    if "drag_rate_source" in params["controller"]:
        args.drag_rate = params["controller"].pop("drag_rate_source")
    return EntryExperiment(
        plant_fmu=args.plant, controller_fmu=args.controller, fmu_dir=args.fmu_dir,
        comm_step=args.comm_step, scheme=args.scheme, drag_rate=args.drag_rate,
        plant_parameters=params["plant"], controller_parameters=params["controller"],
        stop_time=args.stop_time, controller_period=getattr(args, "controller_period", None),
        latency=getattr(args, "latency", 0.0), jitter=getattr(args, "jitter", 0.0),
        jitter_seed=getattr(args, "jitter_seed", 0),
        ssp=_ssp_argument(args), fmus=getattr(args, "fmus", "python"),
        **_me_options(args), **_mappings(args))


def _me_options(args) -> dict:
    return {k: getattr(args, k) for k in ("me_rtol", "me_method", "plant_interface")
            if hasattr(args, k)}


def _mappings(args) -> dict:
    """--plant-mapping / --controller-mapping: each needs the FMU it maps."""
    out = {}
    for role in ("plant", "controller"):
        path = getattr(args, f"{role}_mapping", None)
        if path is None:
            continue
        if getattr(args, role, None) is None:
            raise ConfigurationError(f"--{role}-mapping needs --{role} (the FMU it maps)"
                                     + ("; an SSP carries its own" if getattr(args, "ssp", None)
                                        else ""))
        if not Path(path).is_file():
            raise ConfigurationError(f"--{role}-mapping {path}: no such file")
        out[f"{role}_mapping"] = Path(path)
    return out


def _require_fmu_files(exp) -> None:
    """A --plant/--controller that names no file is a usage error, said before anything runs."""
    for comp in ("plant", "controller"):
        if not exp.own_fmu(comp) and not exp.fmu_path(comp).is_file():
            raise FmuLoadError(f"--{comp} {exp.fmu_path(comp)}: no such file")


def _ssp_argument(args):
    ssp = getattr(args, "ssp", None)
    if ssp is not None and (args.plant or args.controller):
        raise ConfigurationError("--ssp describes the whole system: give it without --plant "
                                 "or --controller")
    if ssp is not None and not Path(ssp).exists():
        raise FmuLoadError(f"--ssp {ssp}: no such file")
    return ssp


def _print_summary(summary: dict) -> None:
    keys = ("termination", "downrange_error_km", "altitude_error_km", "crossrange_km",
            "final_time_s", "final_velocity_mps", "drag_error_rms",
            "drag_rate_estimate_error_rms", "comm_step_s", "controller_period_s", "scheme",
            "drag_rate_source")
    keys += tuple(k for k in ("latency_s", "jitter_s", "jitter_seed") if summary.get(k))
    width = max(map(len, keys))
    for k in keys:
        v = summary.get(k)
        text = f"{v:.6g}" if isinstance(v, float) else ("not given" if v is None else str(v))
        print(f"  {k:<{width}}  {text}")
    if summary.get("end_located_by") == "communication-point":
        print(f"  the end was located by the master at a communication point ({summary['stop']})"
              ", the final state interpolated to the crossing")
    elif summary.get("end_located_by") == "terminate-simulation":
        print(f"  the FMU asked to end the simulation ({summary['stop']}); the flight ended at "
              "that communication point")
    for col, how in summary.get("derived", {}).items():
        print(f"  derived {col}: {how}")
    if summary.get("not_given"):
        print("  not given by the FMUs (left out): " + ", ".join(summary["not_given"]))
    paper = summary.get("paper_downrange_error_km")
    params = summary.get("parameters", {})
    paper_case = (not params.get("plant") and set(params.get("controller", {}))
                  <= {"drag_rate_source"} and not summary.get("ssp")
                  and str(summary.get("plant_fmu", "")).endswith("EntryPlant.fmu")
                  and str(summary.get("controller_fmu", "")).endswith("DragGuidance.fmu"))
    if paper is not None and paper_case and summary.get("termination") == "velocity-trigger":
        ours = abs(summary["downrange_error_km"])
        print(f"  paper's downrange error for this case: {paper} km; ours {ours:.5f} km "
              f"({'within' if ours <= paper else 'ABOVE'} the paper's)")


def cmd_build(args) -> int:
    from .campaign_store import prepare_out_folder  # noqa: PLC0415
    from .loop import ensure_fmus  # noqa: PLC0415

    prepare_out_folder(args.out)
    from .fmu_src.binaries import (NO_CROSS_COMPILER, binary_platforms,  # noqa: PLC0415
                                   cross_compiler)
    from .fmu_src.native_build import ensure_all_native  # noqa: PLC0415

    for path in ensure_fmus(args.out, force=True):
        print(path)
    if cross_compiler() is None:
        print(f"entry-cosim build: note: {NO_CROSS_COMPILER}", file=sys.stderr)
    try:  # EntryPlantC, DragGuidanceC (FMI 2.0) and fmi3/ (FMI 3.0), every platform
        for path in ensure_all_native(args.out, force=True, platforms="all"):
            print(f"{path} ({', '.join(binary_platforms(path))})")
        from .fastloop import build_library  # noqa: PLC0415

        print(build_library(force=True))  # the master's compiled exchange loop
    except RuntimeError as exc:  # no C compiler, or it failed: say so, keep the Python FMUs
        print(f"entry-cosim build: error: {exc}", file=sys.stderr)
        return EXIT_FAILED
    return EXIT_OK


def cmd_run(args) -> int:
    from .experiment_check import check  # noqa: PLC0415
    from . import flight  # noqa: PLC0415
    from .outputs import write_outputs  # noqa: PLC0415

    if args.ssp is not None and Path(args.ssp).exists() and not (
            args.plant or args.controller) and not interop_cli.is_entry_ssp(args.ssp):
        return interop_cli.cmd_run_generic_ssp(args, _print_summary)
    exp = _experiment(args)
    check(exp)  # before anything is built or loaded
    _require_fmu_files(exp)
    from .campaign_store import missing_parents, prepare_out_folder  # noqa: PLC0415

    created = missing_parents(args.out)
    prepare_out_folder(args.out)  # a folder that cannot be written: said before the flight
    try:
        run_ = flight.run(exp)
        status = EXIT_OK
    except CosimulationError as err:
        run_ = getattr(err, "partial_run", None)
        print(f"error: {err}", file=sys.stderr)
        if run_ is None:
            _remove_if_empty(args.out, created)
            return EXIT_FAILED
        status = EXIT_FAILED
    except BaseException:  # nothing was flown: leave no empty folder behind
        _remove_if_empty(args.out, created)
        raise
    for w in run_.warnings:
        print(f"warning: {w}", file=sys.stderr)
    try:
        files = write_outputs(run_, args.out)
    except OSError as exc:
        raise ConfigurationError(f"--out {args.out}: cannot be written ({exc.strerror})"
                                 ) from None
    if args.plot and run_.result.time.size > 1:
        from .plots import left_out, make_figures  # noqa: PLC0415

        files += make_figures(run_, args.out)
        for name, cols in left_out(run_).items():
            print(f"  figure {name} left out: the FMUs do not give {', '.join(cols)}")
    print(f"entry-cosim run: {'finished' if status == EXIT_OK else 'FAILED'}"
          + (f" ({exp.ssp})" if exp.ssp else ""))
    _print_summary(run_.summary)
    print("wrote " + ", ".join(str(f) for f in files))
    if run_.summary.get("status") == "no-termination" and status == EXIT_OK:
        print("warning: the flight did not end before --stop-time", file=sys.stderr)
        status = EXIT_FAILED
    return status


def _remove_if_empty(folder, created: list) -> None:
    from .campaign_store import remove_empty  # noqa: PLC0415

    remove_empty(created)


def cmd_mc(args) -> int:
    from . import campaign as mc  # noqa: PLC0415
    from .campaign_config import CampaignConfig  # noqa: PLC0415
    from .dispersions import TABLE_2, load_dispersions  # noqa: PLC0415

    base = _experiment(args)
    dispersions = load_dispersions(args.dispersions) if args.dispersions else TABLE_2
    config = CampaignConfig(runs=args.runs, seed=args.seed, dispersions=dispersions,
                               base=base, floor=not args.no_floor)
    _require_fmu_files(base)
    res = mc.run_campaign(config, args.out, workers=args.workers, scheduler=args.scheduler,
                          resume=args.resume, progress=not args.no_progress,
                          plots=not args.no_plot, retry_failed=args.retry_failed)
    s = res.summary
    print(f"entry-cosim mc: {s['runs']} of {s['runs_requested']} runs on disk "
          f"({s['runs_flown_now']} flown now in {s['wall_time_s']:.1f} s), "
          f"{s['failed']} failed; terminations {s['terminations']}")
    for key in ("downrange_error_km", "altitude_error_km"):
        st, paper = s["table_3"][key], s["paper_table_3"][key]
        if st.get("count"):
            print(f"  {key:<20} min {st['minimum']:9.4f}  max {st['maximum']:9.4f}  "
                  f"mean {st['mean']:9.4f}  std {st['standard_deviation']:9.4f}  "
                  f"min|.| {st['smallest_absolute']:8.4f}   (paper: min {paper['minimum']}, "
                  f"max {paper['maximum']}, mean {paper['mean']}, "
                  f"std {paper['standard_deviation']})")
    fl = s.get("floor", {})
    if fl.get("count"):
        def num(key):
            return "n/a" if fl.get(key) is None else f"{fl[key]:.4g}"

        print(f"  floor ({s['mode']}): downrange floor std {num('downrange_floor_std_km')} km, "
              f"max |.| {num('downrange_floor_max_abs_km')} km, {fl['unreachable']} of "
              f"{fl['count']} draws cannot reach the target; error std / floor std "
              f"{num('downrange_std_over_floor_std')}; reachable draws' std "
              f"{num('reachable_downrange_std_km')} km")
    print("wrote " + ", ".join(str(f) for f in res.files))
    # the verdict last: how many runs failed; exit 1 when none succeeded
    if s["runs"] != s["runs_requested"]:
        print(f"entry-cosim mc: INCOMPLETE: {s['runs']} of {s['runs_requested']} runs on disk; "
              "--resume flies the others")
        return EXIT_FAILED
    if s["ok"] == 0:
        first = next((r["error"] for r in res.rows if r.get("error")), "")
        print(f"entry-cosim mc: FAILED: all {s['runs']} runs failed"
              + (f" (run {res.rows[0]['run']}: {first[:160]})" if first else ""))
        return EXIT_FAILED
    print(f"entry-cosim mc: {s['runs']} of {s['runs_requested']} runs, {s['failed']} failed"
          + (" (their reasons: the error column of runs.csv)" if s["failed"] else ""))
    return EXIT_OK


def cmd_sweep(args) -> int:
    from . import sweep as sw  # noqa: PLC0415
    from .experiment import EntryExperiment  # noqa: PLC0415
    from .loop import COMPONENTS  # noqa: PLC0415

    axes = []
    for name in ("controller_period", "comm_step", "scheme", "drag_rate", "latency",
                 "latency_fraction", "jitter", "jitter_seed", "accelerometer"):
        text = getattr(args, name)
        if text is not None:
            axes.append(sw.parse_axis(name, text))
    for text in args.set:
        key, sep, values = text.partition("=")
        comp, dot, var = key.strip().partition(".")
        if not sep or not dot or not var or comp not in COMPONENTS or not values.strip():
            raise ConfigurationError(f"--set {text!r}: expected COMPONENT.VARIABLE=V1,V2,... "
                                     f"with COMPONENT one of {', '.join(COMPONENTS)}")
        axes.append(sw.parse_axis(key.strip(), values))
    base = EntryExperiment(plant_fmu=args.plant, controller_fmu=args.controller,
                           fmu_dir=args.fmu_dir, stop_time=args.stop_time,
                           ssp=_ssp_argument(args), fmus=args.fmus, **_me_options(args),
                           **_mappings(args))
    res = sw.run_sweep(base, axes, args.out, workers=args.workers, scheduler=args.scheduler,
                       progress=not args.no_progress, plots=not args.no_plot)
    names = [a.name for a in axes]
    print(f"entry-cosim sweep: {len(res.rows)} points in {res.wall_time_s:.1f} s, "
          f"{sum(r['status'] != 'ok' for r in res.rows)} failed")
    head = names + ["downrange_error_km", "drag_rate_estimate_error_rms", "observer_stable",
                    "status"]
    print("  " + "  ".join(f"{h.split('.')[-1]:>14}" for h in head))
    for r in res.rows:
        cells = [r[h] if r[h] not in (None, "") else "-" for h in head]
        print("  " + "  ".join(f"{c:>14.6g}" if isinstance(c, float) else f"{str(c):>14}"
                               for c in cells))
    print("wrote " + ", ".join(str(f) for f in res.files))
    failed = sum(r["status"] != "ok" for r in res.rows)
    if failed == len(res.rows):
        print(f"entry-cosim sweep: FAILED: all {failed} points failed")
        return EXIT_FAILED
    return EXIT_OK


def cmd_reference(args) -> int:
    from .controller.reference_design import ReferenceDesignError, make_reference  # noqa
    from .controller.reference import DATA_FILE  # noqa: PLC0415

    out = args.out or DATA_FILE
    if out.is_dir():
        raise ConfigurationError(f"--out {out}: is a folder; give the file to write")
    try:
        ref = make_reference(out)
    except ReferenceDesignError as exc:
        print(f"entry-cosim reference: error: {exc}", file=sys.stderr)
        return EXIT_FAILED
    except OSError as exc:
        raise ConfigurationError(f"--out {out}: cannot be written: {exc.strerror}") from None
    print(json.dumps(ref.meta, indent=2))
    print(f"wrote {out}")
    return EXIT_OK


def run_cli(argv=None) -> int:
    """Parse and run; returns the exit code (no os._exit: usable from tests)."""
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse already printed its message
        return EXIT_USAGE if exc.code else EXIT_OK
    handler = {"build": cmd_build, "run": cmd_run, "mc": cmd_mc, "sweep": cmd_sweep,
               "reference": cmd_reference, "export-ssp": interop_cli.cmd_export_ssp,
               "check": interop_cli.cmd_check, "export-fmu": loop_fmu.cmd_export_fmu}[args.command]
    try:
        return handler(args)
    except (ConfigurationError, FmuLoadError) as exc:
        print(f"entry-cosim {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_USAGE
    except EntryCosimError as exc:
        print(f"entry-cosim {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_FAILED
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except OSError as exc:  # a file the command reads or writes, named by the OS
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"entry-cosim {args.command}: error: {where}{exc.strerror or exc}",
              file=sys.stderr)
        return EXIT_USAGE if exc.filename else EXIT_FAILED
    except Exception as exc:  # a bug: one line, the traceback on request
        if os.environ.get("ENTRY_COSIM_DEBUG") == "1":
            raise
        text = str(exc).replace("\n", " | ")[:300]
        print(f"entry-cosim {args.command}: internal error: {type(exc).__name__}: {text} "
              "(please report it; ENTRY_COSIM_DEBUG=1 shows the traceback)", file=sys.stderr)
        return EXIT_FAILED


def main(argv=None) -> None:
    try:
        code = run_cli(argv)
    except BrokenPipeError:  # e.g. piped into head: the reader has gone, not an error
        code = EXIT_OK
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except BrokenPipeError:
            pass
    os._exit(code)


if __name__ == "__main__":
    main()
