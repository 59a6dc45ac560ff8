"""The Dask engine of the campaigns (cosim/studies/engine.py) on a real LocalCluster."""

from __future__ import annotations

import time

import pytest

from entry_cosim.studies.engine import local_cluster, run_tasks


def _held_keys(dask_worker) -> list[str]:
    return [str(k) for k in dask_worker.data]


@pytest.mark.slow
def test_workers_free_each_result_once_it_is_recorded(tmp_path):
    """A worker keeps a task's result while the client holds its future: run_tasks lets go
    of each future as it records it, so a campaign's rows do not pile up on its workers
    (kept, 10⁵ runs grew each worker from ~125 to ~175 MB)."""
    plant, controller = tmp_path / "p.fmu", tmp_path / "c.fmu"
    plant.write_bytes(b"plant")  # the worker plugin only copies the files
    controller.write_bytes(b"controller")
    cluster, client = local_cluster(1)
    held, rows = [], []

    def record(row):
        rows.append(row)
        time.sleep(0.2)  # a release reaches the worker a moment after the client lets go
        keys = {k for ks in client.run(_held_keys).values() for k in ks}
        held.append(sorted(i for i in rows if any(k.startswith(f"engine-test-{i}-")
                                                   for k in keys)))

    try:  # a task of one run: list((i,)) -> its one row, i
        run_tasks(list, lambda runs: (runs,), range(12), record, lambda i, exc: None, plant,
                  controller, key="engine-test", client=client)
    finally:
        client.close()
        cluster.close()
    assert sorted(rows) == list(range(12))
    # the results of the tasks already recorded: none left on the worker (kept, they were
    # all there: [0], [0, 1], ... [0, ..., 11])
    assert held == [[]] * 12, held


def _tasks_known(dask_scheduler) -> int:
    return sum(1 for k in dask_scheduler.tasks if str(k).startswith("engine-ahead-"))


def test_tasks_are_submitted_a_few_ahead_not_all_at_once(tmp_path):
    """A campaign of many tasks keeps only a few per worker thread submitted ahead (the
    client held every task's future, key and runs, and the scheduler its graph, for the
    whole campaign: ~140 bytes a run at 10^5 runs); every run is still flown exactly once,
    in batches as asked, each batch's rows together."""
    from entry_cosim.studies import engine

    plant, controller = tmp_path / "p.fmu", tmp_path / "c.fmu"
    plant.write_bytes(b"plant")
    controller.write_bytes(b"controller")
    cluster, client = local_cluster(1)
    rows, known = [], []

    def record(row):
        rows.append(row)
        known.append(client.run_on_scheduler(_tasks_known))

    runs = 3 * engine.MIN_TASKS_AHEAD * 2 + 1  # batches of 2: 97 tasks, the last of one run
    try:
        run_tasks(list, lambda batch: (batch,), range(runs), record, lambda i, exc: None,
                  plant, controller, key="engine-ahead", batch=2, client=client)
    finally:
        client.close()
        cluster.close()
    assert sorted(rows) == list(range(runs)) and len(rows) == runs
    at = {r: k for k, r in enumerate(rows)}
    assert all(at[r + 1] == at[r] + 1 for r in range(0, runs - 1, 2))  # each batch together
    # never more tasks at the scheduler than submitted ahead (all at once: 97 at the start)
    assert max(known) <= engine.MIN_TASKS_AHEAD, max(known)


CHILD = r"""
import atexit, sys, types
from pathlib import Path
atexit.register(print, "finalizers ran")  # registered first: runs after the plugin's hook
from entry_cosim.studies.engine import EntryFmuPlugin
plugin = EntryFmuPlugin(Path(sys.argv[1]), Path(sys.argv[2]))
plugin.setup(types.SimpleNamespace(local_directory=sys.argv[3]))
print("set up", flush=True)
"""


@pytest.mark.fmu
@pytest.mark.parametrize("pair", ["python", "native"])
def test_a_worker_with_pythonfmu_fmus_ends_without_finalizers(pair, plant_fmu, controller_fmu,
                                                               native_plant_fmu,
                                                               native_guidance_fmu, tmp_path):
    """pythonfmu's interpreter finalizer can abort a process at exit (glibc's 'free():
    corrupted unsorted chunks' closed 1 of 4 two-worker campaigns of the pythonfmu pair):
    the worker plugin makes a worker that holds pythonfmu FMUs end with os._exit, first of
    its exit handlers, so none registered before it runs; a worker with native FMUs exits
    as Python does."""
    import subprocess
    import sys

    fmus = (plant_fmu, controller_fmu) if pair == "python" else (native_plant_fmu,
                                                                  native_guidance_fmu)
    out = subprocess.run([sys.executable, "-c", CHILD, *map(str, fmus), str(tmp_path)],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "set up" in out.stdout
    assert ("finalizers ran" in out.stdout) is (pair == "native"), out.stdout
