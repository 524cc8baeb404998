"""Nothing lost: a sweep killed with SIGKILL resumes with only the missing samples."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from _standin import (
    StandinSolver,
    as_set,
    assert_same_arrays,
    database_arrays,
    read_log,
    standin_params,
    subprocess_env,
    uniform_grid,
)

from uqdrill.sweep import SweepDatabase, run_sweep

N = 12
KILL_AFTER = 4  # samples computed before the kill


def _wait_for_lines(path, n, proc, timeout=30.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise AssertionError(f"sweep subprocess exited early: {proc.communicate()}")
        if path.exists() and len(read_log(path)) >= n:
            return
        time.sleep(0.02)
    raise AssertionError(f"no {n} samples within {timeout} s")


@pytest.mark.slow
def test_sigkill_then_rerun_computes_only_the_missing_samples(tmp_path):
    path, log = tmp_path / "sweep.h5", tmp_path / "calls.log"
    command = [sys.executable, "-m", "_sweep_script", "sweep", str(path), str(log), str(N), "0.25"]
    proc = subprocess.Popen(
        command, env=subprocess_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    )
    try:
        _wait_for_lines(log, KILL_AFTER, proc)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == -signal.SIGKILL

    computed_before = read_log(log)
    stored = SweepDatabase(path).a1
    # Every flushed sample survives; at most the one in flight is lost.
    assert KILL_AFTER - 1 <= stored.size <= len(computed_before) < N
    assert as_set(stored) <= as_set(computed_before)

    log.unlink()
    resumed = StandinSolver(log=str(log))
    summary = run_sweep(
        standin_params(),
        uniform_grid(N),
        path,
        executor="thread",
        workers=2,
        progress=False,
        simulate=resumed,
    )
    missing = as_set(uniform_grid(N)) - as_set(stored)
    assert as_set(read_log(log)) == missing
    assert len(read_log(log)) == len(missing)
    assert summary.n_done == len(missing)
    assert summary.n_skipped == stored.size

    reference = tmp_path / "uninterrupted.h5"
    run_sweep(
        standin_params(),
        uniform_grid(N),
        reference,
        executor="serial",
        progress=False,
        simulate=StandinSolver(),
    )
    assert_same_arrays(database_arrays(path), database_arrays(reference))


def test_rerunning_a_complete_sweep_computes_nothing(tmp_path):
    path = tmp_path / "sweep.h5"
    grid = uniform_grid(5)
    run_sweep(
        standin_params(), grid, path, executor="serial", progress=False, simulate=StandinSolver()
    )
    again = StandinSolver()
    nudged = grid * (1 + 4e-16)  # the same samples to 1e-15 relative
    summary = run_sweep(
        standin_params(),
        np.concatenate([nudged, grid]),
        path,
        executor="serial",
        progress=False,
        simulate=again,
    )
    assert again.calls == []
    assert (summary.n_requested, summary.n_done, summary.n_skipped) == (5, 0, 5)
    assert len(SweepDatabase(path)) == 5


def test_samples_can_be_appended_in_any_order(tmp_path):
    path, reference = tmp_path / "pieces.h5", tmp_path / "whole.h5"
    grid = uniform_grid(9)
    for piece in (grid[5:], grid[::-4], grid):
        run_sweep(
            standin_params(),
            piece,
            path,
            executor="thread",
            workers=3,
            progress=False,
            simulate=StandinSolver(),
        )
    run_sweep(
        standin_params(),
        grid,
        reference,
        executor="serial",
        progress=False,
        simulate=StandinSolver(),
    )
    assert_same_arrays(database_arrays(path), database_arrays(reference))
    assert len(SweepDatabase(path).history) == 3
