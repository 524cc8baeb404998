"""Serial, thread, process and Dask executors write the same database."""

from __future__ import annotations

import pytest
from _standin import (
    StandinSolver,
    assert_same_arrays,
    database_arrays,
    standin_params,
    uniform_grid,
)

from uqdrill.sweep import SweepError, run_sweep

GRID = uniform_grid(8)


def _sweep(path, **kwargs):
    return run_sweep(
        standin_params(), GRID, path, progress=False, simulate=StandinSolver(), **kwargs
    )


def test_thread_and_process_pools_give_identical_data(tmp_path):
    summaries = {
        kind: _sweep(tmp_path / f"{kind}.h5", executor=kind, workers=2)
        for kind in ("serial", "thread", "process")
    }
    assert all(s.n_done == GRID.size for s in summaries.values())
    reference = database_arrays(tmp_path / "serial.h5")
    for kind in ("thread", "process"):
        assert_same_arrays(database_arrays(tmp_path / f"{kind}.h5"), reference)


@pytest.mark.slow
def test_dask_local_cluster(tmp_path):
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        summary = _sweep(
            tmp_path / "dask.h5", executor="dask", dask_address=client, retry_failed=False
        )
        failing = run_sweep(
            standin_params(),
            [GRID[0], 1.234e-3],
            tmp_path / "dask.h5",
            executor="dask",
            dask_address=cluster,
            progress=False,
            simulate=StandinSolver(fail_at=(1.234e-3,)),
        )
        assert client.status == "running"  # the caller's client is left open
    assert summary.n_done == GRID.size
    assert (failing.n_done, failing.n_failed, failing.n_skipped) == (0, 1, 1)
    _sweep(tmp_path / "serial.h5", executor="serial")
    dask_arrays = database_arrays(tmp_path / "dask.h5")
    assert_same_arrays(dask_arrays, database_arrays(tmp_path / "serial.h5"))


def test_unknown_executor_is_refused(tmp_path):
    with pytest.raises(SweepError, match="unknown executor"):
        _sweep(tmp_path / "s.h5", executor="mpi")
    with pytest.raises(SweepError, match="at least 1"):
        _sweep(tmp_path / "s.h5", executor="thread", workers=0)


@pytest.mark.slow
def test_dask_without_address_starts_and_closes_a_local_cluster(tmp_path):
    pytest.importorskip("distributed")
    summary = run_sweep(
        standin_params(),
        GRID[:3],
        tmp_path / "dask.h5",
        executor="dask",
        workers=1,
        progress=False,
        simulate=StandinSolver(),
    )
    assert summary.n_done == 3
