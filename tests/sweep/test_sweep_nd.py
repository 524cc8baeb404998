"""N-D sweeps: points of a parameter space, the space in the file, compact storage."""

from __future__ import annotations

import signal
import subprocess
import sys
import time

import h5py
import numpy as np
import pytest
from _standin import (
    A1_STAR,
    NDStandin,
    StandinSolver,
    nd_result,
    nd_space,
    standin_params,
    standin_result,
    subprocess_env,
)
from _v1_writer import write_v1

from uqdrill.space import Axis, ParameterSpace, grid, qmc
from uqdrill.sweep import SweepDatabase, SweepError, run_sweep
from uqdrill.sweep._points import lexsort_points

PARAMS = standin_params()


def _nd(path, points, **kwargs):
    kwargs.setdefault("executor", "serial")
    return run_sweep(
        PARAMS, nd_space(), points, path, progress=False, simulate=NDStandin(), **kwargs
    )


def test_an_nd_sweep_stores_its_space_and_points(tmp_path):
    path = tmp_path / "nd.h5"
    space = nd_space()
    points = qmc(space, 16, kind="sobol", seed=3)
    summary = _nd(path, points, executor="thread", workers=2)
    assert summary.n_done == 16 and summary.threshold is None
    db = SweepDatabase(path)
    assert db.space == space
    np.testing.assert_array_equal(db.points, points[lexsort_points(points)])
    np.testing.assert_array_equal(db.a1, db.points[:, 0])
    with h5py.File(path, "r") as f:
        assert ParameterSpace.from_json(f.attrs["space"]) == space
        assert f["samples/point"].shape == (16, 2)
    for i, (a1, wob) in enumerate(db.points):
        ref = nd_result(space.apply(PARAMS, [a1, wob]))
        np.testing.assert_array_equal(db.channel("bit_force")[i], ref.channels["bit_force"])
        np.testing.assert_array_equal(db.stick_durations[i], ref.stick.durations)
        assert db.derived("stick_slip")[i] == (a1 < A1_STAR * wob / 1e5)
    assert "space (a1, wob)" in repr(db)


def test_nd_resume_skips_done_points_and_widens_the_space(tmp_path):
    path = tmp_path / "nd.h5"
    space = nd_space()
    points = grid(space, [3, 3])
    _nd(path, points[:4])
    solver = NDStandin(log=str(tmp_path / "calls.log"))
    run_sweep(PARAMS, space, points, path, executor="serial", progress=False, simulate=solver)
    calls = (tmp_path / "calls.log").read_text().splitlines()
    assert len(calls) == 5
    wider = ParameterSpace(
        [a if a.name != "wob" else Axis(**{**a.to_dict(), "hi": 1.5e5}) for a in space.axes]
    )
    run_sweep(
        PARAMS,
        wider,
        [[2e-3, 1.4e5]],
        path,
        executor="serial",
        progress=False,
        simulate=NDStandin(),
    )
    db = SweepDatabase(path)
    assert len(db) == 10 and db.space.axis("wob").hi == 1.5e5


def test_nd_refusals(tmp_path):
    path = tmp_path / "nd.h5"
    _nd(path, grid(nd_space(), [2, 2]))
    other = ParameterSpace([Axis(name="a1", path="bit_torque.a1", lo=1e-3, hi=8e-3, units="m/s")])
    with pytest.raises(SweepError, match="axes .* must agree"):
        run_sweep(
            PARAMS, other, [[2e-3]], path, executor="serial", progress=False, simulate=NDStandin()
        )
    with pytest.raises(SweepError, match="axes .* must agree"):  # a 1-D call on an N-D file
        run_sweep(PARAMS, [2e-3], path, executor="serial", progress=False, simulate=StandinSolver())
    with pytest.raises(SweepError, match="outside the space's bounds"):
        _nd(tmp_path / "b.h5", [[2e-3, 5e5]])
    with pytest.raises(SweepError, match="path is missing"):
        run_sweep(PARAMS, nd_space(), [[2e-3, 1e5]], progress=False)
    with pytest.raises(SweepError, match="takes three arguments"):
        run_sweep(PARAMS, [2e-3], tmp_path / "c.h5", tmp_path / "d.h5", progress=False)


@pytest.mark.slow
def test_nd_sweep_killed_and_resumed_equals_an_uninterrupted_one(tmp_path):
    """Write, SIGKILL, resume, read: the N-D round trip, on the process pool."""
    path, log = tmp_path / "nd.h5", tmp_path / "calls.log"
    proc = subprocess.Popen(
        [sys.executable, "-m", "_sweep_script", "nd", str(path), str(log), "0.3"],
        env=subprocess_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if log.exists() and len(log.read_text().splitlines()) >= 5:
                break
            assert proc.poll() is None, proc.communicate()
            time.sleep(0.05)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.communicate()
    before = SweepDatabase(path)  # from the journal: nothing consolidated yet
    assert 3 <= len(before) < 12
    log.unlink()
    space = nd_space()
    points = grid(space, [4, 3])
    run_sweep(
        PARAMS,
        space,
        points,
        path,
        executor="process",
        workers=2,
        progress=False,
        simulate=NDStandin(log=str(log)),
    )
    assert len(log.read_text().splitlines()) == 12 - len(before)
    reference = tmp_path / "ref.h5"
    run_sweep(
        PARAMS, space, points, reference, executor="serial", progress=False, simulate=NDStandin()
    )
    a, b = SweepDatabase(path), SweepDatabase(reference)
    np.testing.assert_array_equal(a.points, b.points)
    for name in a.channels:
        np.testing.assert_array_equal(a.channel(name), b.channel(name))
    for name in a.derived_names():
        np.testing.assert_array_equal(a.derived(name), b.derived(name))


@pytest.mark.slow
def test_dask_runs_nd_sweeps(tmp_path):
    distributed = pytest.importorskip("distributed")
    with (
        distributed.LocalCluster(
            n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        summary = _nd(
            tmp_path / "dask.h5", grid(nd_space(), [2, 2]), executor="dask", dask_address=client
        )
    assert summary.n_done == 4
    _nd(tmp_path / "serial.h5", grid(nd_space(), [2, 2]))
    a, b = SweepDatabase(tmp_path / "dask.h5"), SweepDatabase(tmp_path / "serial.h5")
    np.testing.assert_array_equal(a.channel("bit_speed"), b.channel("bit_speed"))


def _data_bytes(path, group):
    with h5py.File(path, "r") as f:
        return sum(ds.id.get_storage_size() for ds in f[group].values())


def test_compact_store_keeps_quantiles_not_series(tmp_path):
    full, compact = tmp_path / "full.h5", tmp_path / "compact.h5"
    points = grid(nd_space(), [3, 2])
    _nd(full, points)
    _nd(compact, points, store="compact", n_quantiles=21)
    f, c = SweepDatabase(full), SweepDatabase(compact)
    assert c.store == "compact" and c.channels == ()
    with pytest.raises(KeyError, match="quantiles"):
        c.channel("bit_speed")
    levels = c.quantile_levels
    np.testing.assert_array_equal(levels, np.linspace(0, 1, 21))
    t0, t1 = f.derived("window")[0]
    inside = (f.t >= t0) & (f.t <= t1)
    expected = np.quantile(f.channel("bit_speed")[:, inside], levels, axis=1).T
    np.testing.assert_allclose(c.quantiles("bit_speed"), expected, rtol=1e-15, atol=0)
    for name in f.derived_names():
        np.testing.assert_array_equal(c.derived(name), f.derived(name))
    for x, y in zip(c.stick_durations, f.stick_durations, strict=True):
        np.testing.assert_array_equal(x, y)
    assert _data_bytes(compact, "quantiles") < _data_bytes(full, "channels") / 4
    with pytest.raises(SweepError, match="stores 'compact'"):
        _nd(compact, points, store="full")
    _nd(compact, grid(nd_space(), [4, 2]))  # the file's mode by default
    assert len(SweepDatabase(compact)) == 10  # 3 x 2 and 4 x 2 grids share their corners
    xr = pytest.importorskip("xarray")
    ds = c.to_xarray()
    assert ds["bit_speed_quantiles"].dims == ("sample", "level")
    ds.to_netcdf(tmp_path / "c.nc")
    with xr.open_dataset(tmp_path / "c.nc") as back:
        np.testing.assert_array_equal(back["wob"].values, c.points[:, 1])


def test_a_version_1_file_reads_as_a_one_axis_space_and_extends(tmp_path):
    path = tmp_path / "v1.h5"
    a1 = [4e-3, 1e-3, 6e-3]
    write_v1(path, PARAMS, [(a, standin_result(PARAMS, a)) for a in a1], channel_dtype=np.float32)
    db = SweepDatabase(path)
    assert db.attrs["format_version"] == 1
    assert db.space == ParameterSpace.a1_only(1e-3, 6e-3)
    np.testing.assert_array_equal(db.points[:, 0], np.sort(a1))
    sustained = [standin_result(PARAMS, a).stick for a in np.sort(a1)]
    from uqdrill.sweep._schema import sustained_stick_slip

    np.testing.assert_array_equal(
        db.derived("sustained_stick_slip"),
        [sustained_stick_slip(s.starts, s.durations, s.window) for s in sustained],
    )
    solver = StandinSolver()
    run_sweep(PARAMS, [*a1, 9e-3], path, executor="serial", progress=False, simulate=solver)
    assert solver.calls == [9e-3]
    db = SweepDatabase(path)
    assert db.attrs["format_version"] == 2 and db.attrs["channel_dtype"] == "float32"
    assert db.space.axis("a1").hi == 9e-3
    np.testing.assert_array_equal(db.a1, [1e-3, 4e-3, 6e-3, 9e-3])
    path.unlink()  # the journal holds the old rows too
    np.testing.assert_array_equal(SweepDatabase(path).a1, [1e-3, 4e-3, 6e-3, 9e-3])


def test_an_interrupted_upgrade_of_a_version_1_file_still_journals_every_row(tmp_path, monkeypatch):
    path = tmp_path / "v1.h5"
    a1 = [4e-3, 1e-3, 6e-3]
    write_v1(path, PARAMS, [(a, standin_result(PARAMS, a)) for a in a1])
    from uqdrill.sweep._journal import Journal

    real_commit, calls = Journal.commit, []

    def dying_commit(self, row):
        if calls:
            raise KeyboardInterrupt  # killed while journaling the old rows
        calls.append(row)
        return real_commit(self, row)

    monkeypatch.setattr(Journal, "commit", dying_commit)
    with pytest.raises(KeyboardInterrupt):
        run_sweep(PARAMS, [9e-3], path, executor="serial", progress=False, simulate=StandinSolver())
    monkeypatch.setattr(Journal, "commit", real_commit)
    assert SweepDatabase(path).attrs["format_version"] == 1  # untouched
    run_sweep(PARAMS, [9e-3], path, executor="serial", progress=False, simulate=StandinSolver())
    path.unlink()
    np.testing.assert_array_equal(SweepDatabase(path).a1, [1e-3, 4e-3, 6e-3, 9e-3])


def test_torque_reversal_is_flagged_per_sample_of_the_shipped_database():
    """Samples where the Tucker-Wang torque turns negative at low speed are flagged, not
    silently mixed in: on the paper sweep exactly those at or above the onset a1."""
    from pathlib import Path

    from uqdrill.params import paper_parameters
    from uqdrill.simulation import torque_reversal_onset
    from uqdrill.sweep import SweepDatabase

    db = SweepDatabase(Path(__file__).resolve().parents[2] / "data" / "paper_sweep.h5")
    flags = db.derived("torque_reversal")
    onset = torque_reversal_onset(paper_parameters())
    assert flags.dtype == bool and flags.shape == db.a1.shape
    np.testing.assert_array_equal(flags, db.a1 >= onset)
    assert 0 < flags.sum() < flags.size
    assert "torque_reversal" in db.derived_names()
