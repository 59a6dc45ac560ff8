"""The Dask engine of the campaigns (cosim/engine.py) on a real LocalCluster."""

from __future__ import annotations

import pytest

from entry_cosim.engine import local_cluster, run_tasks


def _held_results(dask_worker) -> int:
    return len(dask_worker.data)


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
        held.append(sum(client.run(_held_results).values()))

    try:
        run_tasks(abs, {i: (-i,) for i in range(12)}, record, lambda i, exc: None, plant,
                  controller, key="engine-test", client=client)
    finally:
        client.close()
        cluster.close()
    assert sorted(rows) == list(range(12))
    # a release reaches the worker a moment after its record (measured: 1 to 3 results
    # held at any record with the futures let go; 12 at the end when they were kept)
    assert max(held[len(held) // 2:]) <= 4, held
