"""The commands that fly: run (one guided entry), mc (a Monte Carlo campaign) and sweep (a grid
over FMU parameters and master settings), their options and what they print."""

from __future__ import annotations

import sys
from pathlib import Path

from . import interop as interop_cli
from .isolated import fly_in_child
from .options import EXIT_FAILED, EXIT_OK, number
from .options import FMU_DIR_HELP, model_exchange, opt, own, swap, timing
from .outcome import guarded
from ..errors import ConfigurationError, CosimulationError, FmuLoadError
from ..studies.guard import DEFAULT_RUN_TIMEOUT_S, DEFAULT_WORKER_MEMORY_GB, RUN_MEMORY_WARN_GB
from ..system.assignments import parse_assignments
from ..entry.experiment import EntryExperiment
from ..entry import fly as flight
from ..entry.checks import check
from ..entry.outputs import write_outputs
from ..studies.campaign.store import missing_parents, prepare_out_folder, remove_empty
from ..entry.plots import RUN_FIGURES, left_out, make_figures, not_drawn, remove_stale
from ..studies.campaign.config import CampaignConfig
from ..studies.campaign.dispersions import TABLE_2, load_dispersions
from ..entry.system import COMPONENTS
from ..entry.step_check import run_warning


def guards(command: str) -> list:
    """--run-timeout (run, mc, sweep), with --memory-warn and --in-process (run) or
    --worker-memory (mc, sweep): the bounds that keep a bad FMU to its own run."""
    out = [own("--run-timeout", type=number(0.0, low_open=True, what="a wall-clock bound",
                                            unit="s"),
               default=DEFAULT_RUN_TIMEOUT_S, metavar="SECONDS",
               help="wall-clock bound of one flight: past it the flight is stopped and "
                    "failed, 'timeout after N s at t = ... s' (default "
                    f"{DEFAULT_RUN_TIMEOUT_S:g}; healthy flights take seconds)")]
    if command == "run":
        return out + [
            own("--memory-warn", type=number(0.0, low_open=True, what="a memory bound",
                                             unit="GB"),
                default=RUN_MEMORY_WARN_GB, metavar="GB",
                help="warn once when the flight's resident memory passes this (default "
                     f"{RUN_MEMORY_WARN_GB:g} GB)"),
            own("--in-process", action="store_true",
                help="fly in this process, not in a child (a few ms faster; an FMU that "
                     "crashes or hangs then takes the command with it, and --run-timeout "
                     "and --memory-warn do not apply)")]
    return out + [own("--worker-memory", type=number(0.0, low_open=True,
                                                     what="a memory limit", unit="GB"),
                      default=DEFAULT_WORKER_MEMORY_GB, metavar="GB",
                      help="memory limit of each Dask worker of this machine: a run past 95 %% "
                           "of it fails, 'worker memory above N GB (the FMU may leak)' "
                           f"(default {DEFAULT_WORKER_MEMORY_GB:g})")]


def add_run(sub) -> None:
    sub.add_parser(
        "run", help="co-simulate one guided entry and write its results",
        description="Co-simulate one guided entry and write its results. The pair it flies "
                    "(--fmus) is built into --fmu-dir when missing or stale (this machine's "
                    "binaries; `entry-cosim build` makes all six FMUs with every platform's).",
        parents=[
            opt("--controller-period", "guidance sample period T_c [s], a whole multiple of "
                "--comm-step (default: the communication step); the plant keeps stepping "
                "every H with the command held"),
            opt("--comm-step"), *timing(), *model_exchange(),
            opt("--scheme", "coupling: gauss-seidel (zero-delay loop, default) or jacobi (one "
                "step of delay)"),
            opt("--drag-rate", "drag rate fed to the law: observer estimate (default) or the "
                "plant's true drag rate (the paper's state-feedback case)"),
            opt("--set", "set an FMU parameter, e.g. plant.density_factor=1.1 or "
                "controller.eps=0.3 (repeatable)"),
            opt("--plant", "use this plant FMU instead of the project's EntryPlant"),
            opt("--controller", "use this guidance FMU instead of the project's DragGuidance"),
            opt("--stop-time", "give up if the flight has not ended by then [s] (default 1000)"),
            opt("--out", "output folder (default results/run)", default=Path("results/run")),
            own("--plot", action="store_true", help="also write the paper's figures as PNG"),
            opt("--fmu-dir", FMU_DIR_HELP), opt("--fmus"), *swap(), opt("--interface"),
            *guards("run")])


def add_mc(sub) -> None:
    mc = sub.add_parser(
        "mc", help="Monte Carlo campaign of dispersed flights on Dask",
        description="Fly N dispersed entries (default: the paper's Table 2 dispersions and "
                    "Monte Carlo gains eps0=20, a=20, b=5, l1=2, l2=1, eps=0.45) and write "
                    "runs.csv, summary.json, figures.",
        epilog="exit codes: 0 every run on disk and at least one succeeded (the last line "
               "counts the failed ones); 1 none succeeded, or runs.csv could not be written "
               "mid-campaign (--resume completes it), or no run ended for longer than "
               "--run-timeout; 2 bad input or a folder --resume refuses (nothing changed); "
               "130 Ctrl-C, 143 SIGTERM or SIGHUP (the rows on disk kept: --resume)",
        parents=[
            own("--runs", type=int, default=1000, help="number of runs (default 1000)"),
            own("--seed", type=int, default=0, help="campaign seed (default 0); run i's "
                "dispersions depend only on (seed, i)"),
            own("--dispersions", type=Path, metavar="FILE.toml",
                help="dispersion file (default: the paper's Table 2)"),
            opt("--set", "fix an FMU parameter for every run (repeatable)"),
            opt("--controller-period", "guidance sample period [s] (default: the "
                "communication step)"),
            opt("--comm-step"), *timing(), *model_exchange(),
            opt("--scheme"), opt("--drag-rate"), opt("--stop-time"), opt("--plant"),
            opt("--controller"), *swap(), opt("--fmu-dir"), opt("--fmus"),
            opt("--workers", "Dask worker processes on this machine (default: number of "
                "cores; 0: fly in this process)"),
            opt("--scheduler", "run on an existing Dask cluster, e.g. tcp://10.0.0.5:8786"),
            *guards("mc"),
            own("--resume", action="store_true",
                help="continue the campaign in --out, flying only the missing runs"),
            own("--retry-failed", action="store_true",
                help="with --resume: fly the runs recorded as failed again too"),
            opt("--out", "output folder (default results/mc)", default=Path("results/mc")),
            opt("--no-progress", "no progress bar"), opt("--no-plot", "no figures")])
    mc.add_argument("--no-floor", action="store_true",
                    help="do not fly each draw's plant at full lift up and down (the floor "
                         "columns of runs.csv)")


def add_sweep(sub) -> None:
    sub.add_parser(
        "sweep", help="fly a grid over FMU parameters and master settings",
        description="Every option takes a comma-separated list; the grid is their product, "
                    "e.g. --controller-period 0.1,0.5,1 --set controller.eps=0.2,0.481",
        parents=[
            opt("--controller-period", "guidance sample periods [s]", axis="T1,T2,..."),
            opt("--comm-step", "plant communication steps [s] (default 0.1)", axis="H1,H2,..."),
            opt("--latency", "command latencies [s]", axis="L1,L2,..."),
            own("--latency-fraction", metavar="F1,F2,...",
                help="command latencies as fractions of each point's T_c (0 to 1)"),
            opt("--jitter", "sample-time jitters [s]", axis="J1,J2,..."),
            own("--accelerometer", metavar="A1,A2,...",
                help="instantaneous, average (an integrating accelerometer whose window is "
                     "each point's T_c) and/or average-told (the guidance told so too)"),
            opt("--jitter-seed", "jitter seeds", axis="S1,S2,..."),
            opt("--scheme", "gauss-seidel and/or jacobi", axis="S1,S2"),
            opt("--drag-rate", "observer and/or measured", axis="D1,D2"),
            opt("--set", "an FMU parameter axis, e.g. controller.observer_discretization="
                "exact,euler or plant.accel_noise_std=0,0.01 (repeatable)",
                metavar="COMPONENT.VARIABLE=V1,V2,..."),
            opt("--plant"), opt("--controller"), *swap(), opt("--fmu-dir"), opt("--fmus"),
            opt("--stop-time"), *model_exchange(),
            opt("--workers", "Dask worker processes (default: number of cores; 0: in this "
                "process)"),
            opt("--scheduler", "an existing Dask cluster"), *guards("sweep"),
            opt("--out", default=Path("results/sweep")), opt("--no-progress"), opt("--no-plot")])


def _experiment(args):

    params = parse_assignments(args.set)
    if "drag_rate_source" in params["controller"]:
        args.drag_rate = params["controller"].pop("drag_rate_source")
    return EntryExperiment(
        plant_fmu=args.plant, controller_fmu=args.controller, fmu_dir=args.fmu_dir,
        comm_step=args.comm_step, scheme=args.scheme, drag_rate=args.drag_rate,
        plant_parameters=params["plant"], controller_parameters=params["controller"],
        stop_time=args.stop_time, controller_period=args.controller_period,
        latency=args.latency, jitter=args.jitter, jitter_seed=args.jitter_seed,
        ssp=_ssp_argument(args), fmus=args.fmus, **_me_options(args), **_mappings(args))


def _me_options(args) -> dict:
    return {k: getattr(args, k) for k in ("me_rtol", "me_method", "plant_interface")}


def _mappings(args) -> dict:
    """--plant-mapping / --controller-mapping: each needs the FMU it maps."""
    out = {}
    for role in ("plant", "controller"):
        path = getattr(args, f"{role}_mapping")
        if path is None:
            continue
        if getattr(args, role) is None:
            raise ConfigurationError(f"--{role}-mapping needs --{role} (the FMU it maps)"
                                     + ("; an SSP carries its own" if args.ssp else ""))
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
    ssp = args.ssp
    if ssp is not None and (args.plant or args.controller):
        raise ConfigurationError("--ssp describes the whole system: give it without --plant "
                                 "or --controller")
    if ssp is not None and not Path(ssp).exists():
        raise FmuLoadError(f"--ssp {ssp}: no such file")
    return ssp


def _print_summary(summary: dict) -> None:
    lateral = ("bank_reversals",) if summary.get("bank_reversals") is not None else ()
    keys = ("termination", "downrange_error_km", "altitude_error_km", "crossrange_km",
            "miss_km", *lateral, "final_time_s", "final_velocity_mps", "drag_error_rms",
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
    elif summary.get("end_located_by") == "state-event":
        print(f"  the end was located by the master's integrator as a state event of the Model "
              f"Exchange plant ({summary['stop']}), the final state the event's")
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


def cmd_run(args) -> int:
    """One flight, in a child process unless --in-process (cli/isolated.py): an FMU that
    crashes or hangs ends it with one line, exit 1 and the trajectory so far."""
    if args.ssp is not None and Path(args.ssp).exists() and not (
            args.plant or args.controller) and not interop_cli.is_entry_ssp(args.ssp):
        return interop_cli.cmd_run_generic_ssp(args, _print_summary)
    if args.interface:
        raise ConfigurationError("--interface: chooses an interface per component of a generic "
                                 "SSP; the entry pair's plant takes --plant-interface")
    exp = _experiment(args)
    check(exp)  # before anything is built or loaded
    _require_fmu_files(exp)

    created = missing_parents(args.out)
    prepare_out_folder(args.out)  # a folder that cannot be written: said before the flight
    if args.in_process:
        return _fly_and_write(args, exp, created)
    code = fly_in_child(lambda: guarded("run", _fly_and_write, args, exp, created), args.out,
                        run_timeout=args.run_timeout, memory_warn=args.memory_warn * 1e9)
    out = Path(args.out)
    if code != EXIT_OK and out.is_dir() and not any(out.iterdir()):
        remove_empty(created)
    return code


def _fly_and_write(args, exp, created) -> int:
    """The flight and its files (in entry-cosim run's child, or here with --in-process)."""
    try:
        run_ = flight.run(exp)
        status = EXIT_OK
    except CosimulationError as err:
        run_ = getattr(err, "partial_run", None)
        print(f"error: {err}", file=sys.stderr)
        if run_ is None:
            remove_empty(created)
            return EXIT_FAILED
        status = EXIT_FAILED
    except BaseException:  # nothing was flown: leave no empty folder behind
        remove_empty(created)
        raise
    for w in run_.warnings:
        print(f"warning: {w}", file=sys.stderr)
    step_warning = run_warning(exp)  # a plant whose answer moves with its interface or h
    if step_warning:
        print(f"warning: {step_warning}", file=sys.stderr)
    try:
        files = write_outputs(run_, args.out)
    except OSError as exc:
        raise ConfigurationError(f"--out {args.out}: cannot be written ({exc.strerror})"
                                 ) from None
    if args.plot and run_.result.time.size > 1:
        files += make_figures(run_, args.out)
        for name, cols in left_out(run_).items():
            print(f"  figure {name} left out: the FMUs do not give {', '.join(cols)}")
        for name, cols in not_drawn(run_).items():
            print(f"  figure {name} drawn without {', '.join(cols)}: the FMUs do not give it")
    else:  # no figures of this run: none of an earlier one's may pass for them
        remove_stale(args.out, RUN_FIGURES, [])
    print(f"entry-cosim run: {'finished' if status == EXIT_OK else 'FAILED'}"
          + (f" ({exp.ssp})" if exp.ssp else ""))
    _print_summary(run_.summary)
    print("wrote " + ", ".join(str(f) for f in files))
    if run_.summary.get("status") == "no-termination" and status == EXIT_OK:
        print("warning: the flight did not end before --stop-time", file=sys.stderr)
        status = EXIT_FAILED
    return status


def cmd_mc(args) -> int:
    from ..studies.campaign import runner as mc  # start-up: Dask, 0.3-1 s of every command's


    base = _experiment(args)
    dispersions = load_dispersions(args.dispersions) if args.dispersions else TABLE_2
    config = CampaignConfig(runs=args.runs, seed=args.seed, dispersions=dispersions,
                            base=base, floor=not args.no_floor)
    _require_fmu_files(base)
    res = mc.run_campaign(config, args.out, workers=args.workers, scheduler=args.scheduler,
                          resume=args.resume, progress=not args.no_progress,
                          plots=not args.no_plot, retry_failed=args.retry_failed,
                          run_timeout=args.run_timeout, worker_memory_gb=args.worker_memory)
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
        # the first failed row on disk (not every row: a campaign's rows are not in memory)
        bad = next((r for r in res.iter_rows() if r.get("error")), None)
        print(f"entry-cosim mc: FAILED: all {s['runs']} runs failed"
              + (f" (run {bad['run']}: {bad['error'][:160]})" if bad else ""))
        return EXIT_FAILED
    print(f"entry-cosim mc: {s['runs']} of {s['runs_requested']} runs, {s['failed']} failed"
          + (" (their reasons: the error column of runs.csv)" if s["failed"] else ""))
    return EXIT_OK


def cmd_sweep(args) -> int:
    from ..studies.sweep import runner as sw  # start-up: Dask, as cmd_mc's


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
                       progress=not args.no_progress, plots=not args.no_plot,
                       run_timeout=args.run_timeout, worker_memory_gb=args.worker_memory)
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

