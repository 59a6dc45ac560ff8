"""How the studies fly their tasks: on Dask worker processes that hold both FMUs (written
there by a worker plugin, so no shared file system is needed), with a progress bar."""

from __future__ import annotations

import asyncio
import concurrent.futures
import hashlib
import itertools
import os
import shutil
import threading
import time
from dataclasses import replace
from pathlib import Path

import dask
from distributed import Client, LocalCluster, get_worker
from distributed.diagnostics.plugin import WorkerPlugin

from ..components import scratch
from ..entry import experiment as ex
from ..errors import ConfigurationError, EntryCosimError
from .guard import DEFAULT_RUN_TIMEOUT_S, DEFAULT_WORKER_MEMORY_GB, DeathWatch, WorkerGuard
from .worker_cache import close_all
import io
import zipfile
import logging
import sys
import socket
import atexit
from tqdm import tqdm

SCHEDULER_TIMEOUT_S = 5.0
STALL_GRACE_S = 30.0  # at most, past run_timeout: a worker's restart, a batch's last runs
# tasks submitted ahead of the ones running: at least this many, and this many a worker
# thread (a worker finishing one finds the next at the scheduler)
MIN_TASKS_AHEAD, TASKS_AHEAD_PER_THREAD = 16, 4


def on_worker(exp: ex.EntryExperiment) -> ex.EntryExperiment:
    """The experiment with its FMU (or SSP) files replaced by this worker's copies."""
    plant, controller = _worker_fmus()
    if exp.ssp is not None:
        return replace(exp, ssp=Path(plant))
    return replace(exp, plant_fmu=Path(plant), controller_fmu=Path(controller))


def _worker_fmus() -> tuple[str, str]:
    paths = getattr(get_worker(), "entry_cosim_fmus", None)
    if paths is None:
        raise RuntimeError("no FMUs on this worker: the campaign's worker plugin did not run")
    return paths




class EntryFmuPlugin(WorkerPlugin):
    """Writes both FMUs into each worker's local folder at setup (so a cluster without a
    shared file system works the same as this machine) and frees the worker's FMU
    instances at teardown."""

    def __init__(self, plant: Path, controller: Path, notes: Path | None = None,
                 run_timeout: float | None = None, memory_limit: float | None = None,
                 local: bool = False):
        self.blobs = {"plant": plant.read_bytes(), "controller": controller.read_bytes()}
        # the worker's guard (studies/guard.py): where its notes go, its bounds, and whether
        # the workers are this process's children (a LocalCluster: they end when it dies)
        self.guard = (str(notes) if notes else None, run_timeout, memory_limit, local)
        self.names = {"plant": plant.name, "controller": controller.name}
        digest = hashlib.sha256(self.blobs["plant"] + self.blobs["controller"]).hexdigest()
        self.name = f"entry-cosim-fmus-{digest[:12]}"
        # decided once here, not by every worker: it ends without finalizers if so
        self.pythonfmu = any(_is_pythonfmu(blob) for blob in self.blobs.values())

    def setup(self, worker):
        if self.pythonfmu:

            atexit.register(_exit_without_finalizers)
        folder = Path(worker.local_directory) / self.name
        paths = []
        for comp in ("plant", "controller"):
            target = folder / comp / self.names[comp]
            target.parent.mkdir(parents=True, exist_ok=True)
            if not target.exists():
                tmp = target.with_suffix(".part")
                tmp.write_bytes(self.blobs[comp])
                tmp.replace(target)
            paths.append(str(target))
        worker.entry_cosim_fmus = tuple(paths)
        notes, run_timeout, memory_limit, local = self.guard
        if notes is not None:
            try:
                WorkerGuard(notes, run_timeout, memory_limit, orphan_exit=local).start()
            except OSError:  # a worker of another machine: no notes, no guard
                pass

    def teardown(self, worker):
        close_all()


def _is_pythonfmu(blob: bytes) -> bool:
    """Whether the FMU (its bytes) was built by pythonfmu (resources/slavemodule.txt)."""

    try:
        with zipfile.ZipFile(io.BytesIO(blob)) as z:
            return "resources/slavemodule.txt" in z.namelist()
    except zipfile.BadZipFile:
        return False


def _exit_without_finalizers() -> None:
    """A worker that loaded a pythonfmu FMU ends here, first of its exit handlers: pythonfmu's
    interpreter finalizer can abort a process at exit after correct results (glibc printed
    'free(): corrupted unsorted chunks' at the end of 1 of 4 two-worker campaigns of the
    pythonfmu pair), so the worker flushes its output and logs and leaves with os._exit, as
    the command line does. Its work is done: every FMU was freed at the plugin's teardown."""

    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except Exception:
            pass
    logging.shutdown()
    scratch.remove_own()  # os._exit runs no other exit handler
    os._exit(0)


def check_scheduler(address: str, timeout: float = SCHEDULER_TIMEOUT_S) -> None:
    """Fail fast (before any file is written) when a tcp:// Dask scheduler cannot be reached
    within timeout seconds; other protocols are left to Dask."""

    proto, sep, rest = str(address).partition("://")
    if not sep:
        proto, rest = "tcp", str(address)
    if proto != "tcp":
        return
    host, colon, port = rest.rpartition(":")
    host = host.strip("[]")
    if not colon or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise ConfigurationError(f"--scheduler {address}: expected tcp://HOST:PORT, e.g. "
                                 "tcp://10.0.0.5:8786")
    try:
        socket.create_connection((host, int(port)), timeout=timeout).close()
    except OSError as exc:
        why = "timed out" if isinstance(exc, TimeoutError) else (exc.strerror or str(exc))
        raise ConfigurationError(f"--scheduler {address}: cannot connect ({why} within "
                                 f"{timeout:g} s)") from None


class CampaignStalled(EntryCosimError):
    """No task of a campaign finished for longer than its bound: the campaign ends, the rows
    on disk are kept and --resume flies the others."""


def run_tasks(fn, args_of, ids, record, failed, plant_fmu: Path, controller_fmu: Path, *,
              key: str, batch: int = 1, workers=None, scheduler=None, client=None,
              run_timeout: float | None = DEFAULT_RUN_TIMEOUT_S,
              worker_memory_gb: float | None = DEFAULT_WORKER_MEMORY_GB) -> None:
    """Fly the runs `ids` on Dask, `batch` runs per task: fn(*args_of(runs)) returns their
    rows, in order; record(row) is called as each task ends.

    A task whose worker died (a crash inside an FMU, or the worker's guard ending it: a run
    past run_timeout seconds, memory past 95 % of worker_memory_gb) fails only the run it was
    flying, failed(i, reason) naming what happened; its other runs are flown again. Without a
    note of which run it was (a remote cluster), the task's runs are split in halves until
    the run that kills is alone, flown once more and then failed. When no task ends for
    longer than run_timeout + min(30 s, max(5 s, run_timeout)) (no worker left, a scheduler
    gone), the campaign ends with CampaignStalled.

    workers: processes of a LocalCluster on this machine (default: one per core), each with
    worker_memory_gb of memory (Dask's memory_limit); scheduler: the address of an existing
    cluster; client: an existing Client.
    """
    memory = worker_memory_gb * 1e9 if worker_memory_gb else None
    notes = scratch.fast_folder() / f"campaign-{key}-{os.getpid()}"
    local = client is None and not scheduler  # a LocalCluster of this run's own
    # the guard's memory bound only on our own workers: a cluster given keeps its own limits
    plugin = EntryFmuPlugin(Path(plant_fmu), Path(controller_fmu), notes, run_timeout,
                            memory if local else None, local)
    watch = DeathWatch(notes, memory if local else None)
    cluster = own_client = None
    try:
        if client is None:
            if scheduler:
                try:
                    client = own_client = Client(scheduler, timeout=SCHEDULER_TIMEOUT_S)
                except OSError as exc:
                    raise ConfigurationError(f"--scheduler {scheduler}: cannot connect "
                                             f"({exc})") from None
            else:
                cluster, client = local_cluster(workers, memory)
                own_client = client
        client.register_plugin(plugin)
        counter = itertools.count()
        pending: dict = {}
        alone: set = set()  # runs that already killed a worker flying alone

        # a task's end wakes the loop below (distributed.wait(FIRST_COMPLETED) would leave
        # an asyncio task behind for every future still pending at every call: 12 000 alive
        # for 300 futures, ~500 MB of the client's memory over a 10^5-run campaign)
        ended = threading.Event()

        def submit(runs):
            fut = client.submit(fn, *args_of(tuple(runs)), key=f"{key}-{runs[0]}-"
                                f"{next(counter)}", pure=False)
            pending[fut] = tuple(runs)
            fut.add_done_callback(lambda _: ended.set())

        def fly_again(runs, twice: str):
            """Runs whose task died with nothing found against them: a batch is split, a run
            alone flies once more, then is recorded failed with `twice`."""
            if len(runs) > 1:
                half = len(runs) // 2
                submit(runs[:half])
                submit(runs[half:])
            elif runs[0] not in alone:
                alone.add(runs[0])
                submit(runs)
            else:
                record(failed(runs[0], twice))

        # the batches submitted as tasks end, a few per worker thread ahead: every task
        # submitted at once kept its future, key and runs on the client (~45 bytes a run)
        # and its graph on the scheduler for the whole campaign
        ids = ids if isinstance(ids, (range, list, tuple)) else list(ids)
        batches = (ids[k:k + batch] for k in range(0, len(ids), batch))
        ahead = max(MIN_TASKS_AHEAD, TASKS_AHEAD_PER_THREAD * sum(client.nthreads().values()))

        def top_up():
            while len(pending) < ahead:
                runs = next(batches, None)
                if runs is None:
                    return
                submit(runs)

        top_up()
        bound = run_timeout or DEFAULT_RUN_TIMEOUT_S
        stall = bound + min(STALL_GRACE_S, max(5.0, bound))
        last = time.monotonic()
        while pending:
            ended.wait(timeout=1.0)
            ended.clear()  # before the scan: a task that ends after it sets it again
            done = [f for f in pending if f.status != "pending"]
            if not done:
                if time.monotonic() - last > stall:
                    raise CampaignStalled(
                        f"no run ended for {stall:g} s ({len(pending)} task(s) of "
                        f"{sum(map(len, pending.values()))} runs waiting: no worker to fly "
                        "them?); the rows on disk are kept: --resume flies the others")
                continue
            last = time.monotonic()
            done = list(done)
            while done:  # popped from both: no reference left to a recorded task's future
                fut = done.pop()
                # popped: the last reference to a recorded task goes, so its worker frees
                # the result (kept, the workers would hold every row until the end)
                runs = pending.pop(fut)
                if fut.status == "finished":
                    rows = fut.result()
                    del fut
                    for row in rows:
                        record(row)
                    continue
                try:
                    exc = fut.exception()
                except (Exception, asyncio.CancelledError) as lost:  # cancelled: the cluster
                    exc = lost  # forgot it (below: its runs fly again)
                task = str(fut.key)
                del fut
                if exc is None or isinstance(exc, (asyncio.CancelledError,
                                                   concurrent.futures.CancelledError)):
                    # the cluster lost the task (a worker's death raced its end) without
                    # saying why: nothing is known against its runs, so they fly again
                    fly_again(runs, "the cluster lost its task twice, saying nothing")
                    continue
                if type(exc).__name__ != "KilledWorker":  # a bug in the task: its runs fail
                    if len(runs) > 1:
                        half = len(runs) // 2
                        submit(runs[:half])
                        submit(runs[half:])
                    else:
                        record(failed(runs[0], f"{type(exc).__name__}: {exc}"))
                    continue
                found = watch.killer(task, runs)
                if found is not None:
                    i, reason = found
                    record(failed(i, reason))
                    rest = [r for r in runs if r != i]
                    if rest:
                        submit(rest)
                else:
                    fly_again(runs, "its worker died twice while flying it alone (the "
                                    "cluster's workers say no more)")
            top_up()
    finally:
        watch.close()
        if own_client is not None:
            own_client.close()
        if cluster is not None:
            cluster.close()
        shutil.rmtree(notes, ignore_errors=True)
        scratch.sweep_dead()  # the folders of workers that were killed


def local_cluster(workers: int | None = None, memory_limit: float | None = None):
    """(cluster, client) of a Dask LocalCluster on this machine as campaigns start it:
    `workers` single-threaded worker processes (default: one per core).

    Its scheduler is configured for campaigns: allowed-failures 0 (a task whose worker dies
    is reported as KilledWorker at once: run_tasks decides what is flown again) and
    worker-saturation 1.0 (a worker holds only the task it is running); the workers'
    statistical profiler off (a stack sample every 10 ms of the thread flying the runs, for
    a dashboard campaigns do not start). memory_limit: bytes
    per worker (Dask's memory_limit: its nanny restarts a worker past 95 % of it); default
    Dask's own (the machine's memory shared by the workers). A scheduler given by address
    keeps its own settings."""
    n = workers if workers else (os.cpu_count() or 1)
    with dask.config.set({"distributed.scheduler.allowed-failures": 0,
                          "distributed.scheduler.worker-saturation": 1.0,
                          "distributed.worker.profile.enabled": False}):
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                               dashboard_address=None,
                               memory_limit=int(memory_limit) if memory_limit else "auto")
        try:
            return cluster, Client(cluster)
        except BaseException:
            cluster.close()
            raise


class ProgressBar:
    """tqdm with runs done, failures and time left; silent when progress is off."""

    def __init__(self, total, initial, enabled):
        self.failures = 0
        self.bar = None
        if enabled:


            tty = sys.stderr.isatty()
            self.bar = tqdm(total=total + initial, initial=initial, unit="run",
                            desc="entry-cosim mc", dynamic_ncols=True,
                            mininterval=0.2 if tty else 15.0)

    def update(self, failed: bool):
        self.failures += failed
        if self.bar is not None:
            self.bar.update(1)
            self.bar.set_postfix(failed=self.failures, refresh=False)

    def close(self):
        if self.bar is not None:
            self.bar.close()


__all__ = ["CampaignStalled", "EntryFmuPlugin", "STALL_GRACE_S", "ProgressBar", "SCHEDULER_TIMEOUT_S", "check_scheduler",
           "local_cluster", "on_worker", "run_tasks"]
