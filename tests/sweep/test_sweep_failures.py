"""Failed samples are recorded with their error, never stored as data, and retried on request."""

from __future__ import annotations

import dataclasses

import h5py
import numpy as np
from _standin import StandinSolver, standin_params, standin_result, uniform_grid
from _v1_writer import write_v1

from uqdrill.sweep import SweepDatabase, run_sweep

GRID = uniform_grid(6)
BAD = (GRID[1], GRID[4])


def _sweep(path, solver, **kwargs):
    return run_sweep(
        standin_params(),
        GRID,
        path,
        executor="thread",
        workers=2,
        progress=False,
        simulate=solver,
        **kwargs,
    )


def test_failures_are_logged_not_stored(tmp_path):
    path = tmp_path / "sweep.h5"
    summary = _sweep(path, StandinSolver(fail_at=BAD))
    assert (summary.n_done, summary.n_failed) == (4, 2)
    assert sorted(f.a1 for f in summary.failures) == sorted(BAD)
    assert all(f.error_type == "SimulationError" for f in summary.failures)
    assert "stand-in diverged" in summary.failures[0].message
    db = SweepDatabase(path)
    np.testing.assert_array_equal(db.a1, np.delete(GRID, [1, 4]))
    assert [f.a1 for f in db.failed] == sorted(BAD)
    with h5py.File(path, "r") as f:
        np.testing.assert_array_equal(np.sort(f["failures/a1"][:]), np.sort(BAD))
        assert set(f["failures/error_type"].asstr()[:]) == {"SimulationError"}
        assert f["channels/bit_speed"].shape[0] == 4


def test_failed_samples_are_skipped_unless_retried(tmp_path):
    path = tmp_path / "sweep.h5"
    _sweep(path, StandinSolver(fail_at=BAD))
    again = StandinSolver()
    summary = _sweep(path, again)
    assert again.calls == [] and summary.n_skipped == GRID.size

    fixed = StandinSolver()
    summary = _sweep(path, fixed, retry_failed=True)
    assert sorted(fixed.calls) == sorted(BAD)
    assert (summary.n_done, summary.n_failed) == (2, 0)
    db = SweepDatabase(path)
    np.testing.assert_array_equal(db.a1, GRID)
    assert db.failed == ()  # superseded by the successes; the log keeps the history
    with h5py.File(path, "r") as f:
        assert f["failures/a1"].shape == (2,)


def test_a_sample_that_fails_again_is_logged_again(tmp_path):
    path = tmp_path / "sweep.h5"
    _sweep(path, StandinSolver(fail_at=BAD))
    summary = _sweep(path, StandinSolver(fail_at=BAD[:1]), retry_failed=True)
    assert (summary.n_done, summary.n_failed) == (1, 1)
    assert [f.a1 for f in SweepDatabase(path).failed] == [BAD[0]]


@dataclasses.dataclass(frozen=True)
class NonFinite:
    """Returns NaN in one channel, and a non-zero status at another a1."""

    def __call__(self, params, a1):
        result = standin_result(params, a1)
        if a1 == GRID[2]:
            return dataclasses.replace(result, status=-1, message="did not converge")
        if a1 == GRID[3]:
            channels = dict(result.channels, rop=np.full_like(result.t, np.nan))
            return dataclasses.replace(result, channels=channels)
        return result


def test_non_finite_output_and_bad_status_are_failures(tmp_path):
    path = tmp_path / "sweep.h5"
    summary = _sweep(path, NonFinite())
    failures = {f.a1: f for f in summary.failures}
    assert set(failures) == {GRID[2], GRID[3]}
    assert "status -1" in failures[GRID[2]].message
    assert "non-finite" in failures[GRID[3]].message
    assert len(SweepDatabase(path)) == 4


def test_reader_ignores_a_half_logged_failure_of_a_version_1_file(tmp_path):
    """uqdrill 0.1 killed inside the failure log left rows beyond the commit record
    (failures/a1): the reader ignores them, it does not refuse the file."""
    path = tmp_path / "s.h5"
    params = standin_params()
    write_v1(
        path,
        params,
        [(a, standin_result(params, a)) for a in (2e-3, 5e-3)],
        failures=[(3e-3, "stand-in diverged")],
    )
    with h5py.File(path, "a", libver="earliest") as f:
        for name in ("seq", "finished_at", "error_type", "message", "wall_time"):
            ds = f["failures"][name]
            ds.resize(ds.shape[0] + 1, axis=0)
    db = SweepDatabase(path)
    assert len(db.a1) == 2
    assert [round(x.a1, 6) for x in db.failed] == [3e-3]
    assert db.attrs["format_version"] == 1
