"""How the studies fly their tasks: on Dask worker processes that hold both FMUs (written
there by a worker plugin, so no shared file system is needed), with a progress bar."""

from __future__ import annotations

import hashlib
import os
from dataclasses import replace
from pathlib import Path

import dask
from distributed import Client, LocalCluster, as_completed, get_worker
from distributed.diagnostics.plugin import WorkerPlugin

from ..entry import experiment as ex
from ..errors import ConfigurationError
from .worker_cache import close_all
import io
import zipfile
import logging
import sys
import socket
import atexit
from tqdm import tqdm

SCHEDULER_TIMEOUT_S = 5.0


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

    def __init__(self, plant: Path, controller: Path):
        self.blobs = {"plant": plant.read_bytes(), "controller": controller.read_bytes()}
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


def run_tasks(fn, tasks: dict, record, failed, plant_fmu: Path, controller_fmu: Path, *,
              key: str, workers=None, scheduler=None, client=None) -> None:
    """Run fn(*tasks[i]) for every i on Dask and call record(row) as each finishes.

    The worker processes get both FMUs through EntryFmuPlugin. A task that raises, or that
    kills its worker twice (it is rescheduled once), becomes the row failed(i, exc).
    workers: processes of a LocalCluster on this machine (default: one per core);
    scheduler: the address of an existing cluster; client: an existing Client.
    """
    plugin = EntryFmuPlugin(Path(plant_fmu), Path(controller_fmu))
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
                cluster, client = local_cluster(workers)
                own_client = client
        client.register_plugin(plugin)
        futures = {client.submit(fn, *args, key=f"{key}-{i}", pure=False): i
                   for i, args in tasks.items()}
        for fut in as_completed(futures):
            # popped: the last reference to a recorded task goes, so its worker frees the
            # result (kept, the workers would hold every row until the campaign ends)
            i = futures.pop(fut)
            try:
                row = fut.result()
            except Exception as exc:  # KilledWorker or an unexpected task failure
                row = failed(i, exc)
            del fut
            record(row)
    finally:
        if own_client is not None:
            own_client.close()
        if cluster is not None:
            cluster.close()


def local_cluster(workers: int | None = None):
    """(cluster, client) of a Dask LocalCluster on this machine as campaigns start it:
    `workers` single-threaded worker processes (default: one per core).

    Its scheduler is configured for campaigns: allowed-failures 1 (a task that kills its
    worker is rescheduled once, then reported as KilledWorker) and worker-saturation 1.0
    (a worker holds only the task it is running, so when it dies no innocent task queued
    behind it is counted as a suspect). A scheduler given by address keeps its own."""
    n = workers if workers else (os.cpu_count() or 1)
    with dask.config.set({"distributed.scheduler.allowed-failures": 1,
                          "distributed.scheduler.worker-saturation": 1.0}):
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                               dashboard_address=None)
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


__all__ = ["EntryFmuPlugin", "ProgressBar", "SCHEDULER_TIMEOUT_S", "check_scheduler",
           "local_cluster", "on_worker", "run_tasks"]
