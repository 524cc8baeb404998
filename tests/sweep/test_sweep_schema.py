"""The HDF5 layout, read back with plain h5py, and the reader built on it."""

from __future__ import annotations

import json

import h5py
import numpy as np
import pytest
from _standin import StandinSolver, standin_params, standin_result
from _v1_writer import write_v1

from uqdrill import __version__
from uqdrill.params import params_hash, to_toml_string
from uqdrill.simulation import CHANNELS
from uqdrill.sweep import SweepDatabase, run_sweep

A1 = np.array([6e-3, 0.0, 2e-3, 9e-3, 4e-3, 1e-3])  # unsorted on purpose


@pytest.fixture
def sweep_file(tmp_path):
    path = tmp_path / "sweep.h5"
    run_sweep(
        standin_params(),
        A1,
        path,
        executor="serial",
        progress=False,
        simulate=StandinSolver(),
        command="uqdrill sweep --a1 test --out sweep.h5",
    )
    return path


def test_file_attributes_hold_the_provenance(sweep_file):
    params = standin_params()
    with h5py.File(sweep_file, "r") as f:
        attrs = dict(f.attrs)
        history = [json.loads(s) for s in f["history"].asstr()[:]]
    assert attrs["format"] == "uqdrill-sweep"
    assert attrs["format_version"] == 2
    assert attrs["store"] == "full" and attrs["channel_dtype"] == "float64"
    assert json.loads(attrs["space"])["axes"][0]["path"] == "bit_torque.a1"
    assert attrs["params_toml"] == to_toml_string(params)
    assert attrs["params_hash"] == params_hash(params)
    assert attrs["uqdrill_version"] == __version__
    assert attrs["solver_build"] == "custom simulate _standin.StandinSolver"
    assert attrs["command"] == "uqdrill sweep --a1 test --out sweep.h5"
    assert attrs["created"].endswith("+00:00")
    assert [h["command"] for h in history] == [attrs["command"]]
    assert history[0]["n_requested"] == A1.size


def test_rows_are_in_completion_order_and_match_the_solver(sweep_file):
    params = standin_params()
    with h5py.File(sweep_file, "r") as f:
        a1 = f["samples/a1"][:]
        np.testing.assert_array_equal(a1, A1)  # serial executor: completion = request order
        np.testing.assert_array_equal(f["samples/seq"][:], np.arange(A1.size))
        expected = standin_result(params, 0.0)
        np.testing.assert_array_equal(f["t"][:], expected.t)
        np.testing.assert_array_equal(f["monitor_depths"][:], expected.monitor_depths)
        assert set(f["channels"]) == set(CHANNELS)
        for i, value in enumerate(a1):
            ref = standin_result(params, value)
            for name, ds in f["channels"].items():
                np.testing.assert_array_equal(ds[i], ref.channels[name], err_msg=name)
            assert f["derived/ssi"][i] == ref.stick.ssi
            assert f["derived/stick_fraction"][i] == ref.stick.fraction
            assert f["derived/stick_slip"][i] == ref.stick.stick_slip
            k = f["derived/n_stick_phases"][i]
            assert k == ref.stick.durations.size
            offset = f["stick/offset"][i]
            np.testing.assert_array_equal(
                f["stick/durations"][offset : offset + k], ref.stick.durations
            )
            np.testing.assert_array_equal(f["stick/starts"][offset : offset + k], ref.stick.starts)
            np.testing.assert_array_equal(
                f["stick/censored"][offset : offset + k], ref.stick.censored
            )
            assert f["samples/n_steps"][i] == ref.n_steps
            assert f["samples/status"][i] == 0
        assert f["failures/a1"].shape == (0,)


def test_channels_are_chunked_compressed_and_carry_units(sweep_file):
    with h5py.File(sweep_file, "r") as f:
        n_t = f["t"].size
        for name, ds in f["channels"].items():
            assert ds.compression == "gzip" and ds.shuffle
            assert ds.maxshape[0] is None
            assert ds.chunks[:2] == (1, n_t)
            assert ds.attrs["units"] == CHANNELS[name][0]
        assert f["channels/lateral_x"].shape == (A1.size, n_t, 4)
        assert f["channels/bit_speed"].shape == (A1.size, n_t)


def test_reader_sorts_by_a1(sweep_file):
    db = SweepDatabase(sweep_file)
    order = np.argsort(A1)
    np.testing.assert_array_equal(db.a1, A1[order])
    params = standin_params()
    for i, value in enumerate(db.a1):
        ref = standin_result(params, value)
        np.testing.assert_array_equal(db.channel("bit_speed")[i], ref.channels["bit_speed"])
        np.testing.assert_array_equal(db.channel("lateral_y")[i], ref.channels["lateral_y"])
        np.testing.assert_array_equal(db.stick_durations[i], ref.stick.durations)
        assert db.derived("stick_slip")[i] == ref.stick.stick_slip
        expected_mean = ref.stick.durations.mean() if ref.stick.durations.size else np.nan
        np.testing.assert_equal(db.derived("mean_stick_duration")[i], expected_mean)
    assert db.derived("window").shape == (A1.size, 2)
    assert db.params == params
    assert db.params_hash == params_hash(params)
    assert db.failed == ()
    assert "6 samples" in repr(db)


def test_to_xarray(sweep_file):
    pytest.importorskip("xarray")
    db = SweepDatabase(sweep_file)
    ds = db.to_xarray()
    assert ds["bit_speed"].dims == ("a1", "t")
    assert ds["lateral_x"].dims == ("a1", "t", "monitor")
    np.testing.assert_array_equal(ds["a1"].values, db.a1)
    np.testing.assert_array_equal(ds["ssi"].values, db.derived("ssi"))
    assert ds.attrs["params_hash"] == db.params_hash
    assert ds["bit_speed"].attrs["units"] == "rad/s"


def test_half_written_rows_of_a_version_1_file_are_dropped_on_resume(tmp_path):
    """uqdrill 0.1 wrote in place: a writer killed inside a sample left datasets longer than the
    commit record. Resuming drops them and rewrites the file as version 2."""
    path = tmp_path / "v1.h5"
    params = standin_params()
    write_v1(path, params, [(a, standin_result(params, a)) for a in A1])
    with h5py.File(path, "a") as f:
        for name in ("channels/bit_speed", "samples/n_steps", "derived/ssi", "stick/durations"):
            ds = f[name]
            ds.resize(ds.shape[0] + 1, axis=0)
    run_sweep(params, [5e-3], path, executor="serial", progress=False, simulate=StandinSolver())
    with h5py.File(path, "r") as f:
        assert f.attrs["format_version"] == 2
        n = f["samples/a1"].shape[0]
        assert n == A1.size + 1
        for group in ("samples", "derived", "channels"):
            for ds in f[group].values():
                assert ds.shape[0] == n, ds.name
        last = n - 1
        m = f["stick/offset"][last] + f["derived/n_stick_phases"][last]
        assert f["stick/durations"].shape == (m,)
    db = SweepDatabase(path)
    for i, value in enumerate(db.a1):
        ref = standin_result(params, value)
        np.testing.assert_array_equal(db.channel("bit_speed")[i], ref.channels["bit_speed"])
        np.testing.assert_array_equal(db.stick_durations[i], ref.stick.durations)


def test_a_file_with_failures_only_is_readable(tmp_path):
    path = tmp_path / "failed.h5"
    run_sweep(
        standin_params(),
        [1e-3],
        path,
        executor="serial",
        progress=False,
        simulate=StandinSolver(fail_at=(1e-3,)),
    )
    db = SweepDatabase(path)
    assert len(db) == 0 and db.channels == ()
    assert [f.a1 for f in db.failed] == [1e-3]
    with h5py.File(path, "r") as f:
        assert not f.attrs["data_created"] and "channels" not in f


def test_float32_channels_halve_the_storage(tmp_path):
    path = tmp_path / "f32.h5"
    run_sweep(
        standin_params(),
        A1,
        path,
        executor="serial",
        progress=False,
        simulate=StandinSolver(),
        dtype="float32",
    )
    run_sweep(
        standin_params(), [5e-3], path, executor="serial", progress=False, simulate=StandinSolver()
    )  # an existing file keeps its type
    with h5py.File(path, "r") as f:
        assert all(ds.dtype == np.float32 for ds in f["channels"].values())
        assert f["t"].dtype == np.float64
    db = SweepDatabase(path)
    ref = standin_result(standin_params(), db.a1[0])
    np.testing.assert_allclose(db.channel("bit_speed")[0], ref.channels["bit_speed"], rtol=1e-6)
