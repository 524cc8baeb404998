"""Refusals: other parameters, a second writer, a file that is not a sweep database."""

from __future__ import annotations

import dataclasses
import shutil
import signal
import subprocess
import sys

import h5py
import numpy as np
import pytest
from _standin import StandinSolver, standin_params, subprocess_env, uniform_grid

from uqdrill.params import params_hash
from uqdrill.sweep import (
    ParameterMismatchError,
    SweepDatabase,
    SweepError,
    SweepLockedError,
    run_sweep,
)
from uqdrill.sweep._journal import journal_dir
from uqdrill.sweep._lock import SweepLock, lock_path


def _sweep(path, params=None, **kwargs):
    return run_sweep(
        params or standin_params(),
        uniform_grid(3),
        path,
        executor="serial",
        progress=False,
        simulate=StandinSolver(),
        **kwargs,
    )


def test_other_parameters_are_refused(tmp_path):
    path = tmp_path / "sweep.h5"
    _sweep(path)
    params = standin_params()
    other = dataclasses.replace(params, bit_torque=dataclasses.replace(params.bit_torque, wob=90e3))
    with pytest.raises(ParameterMismatchError) as info:
        _sweep(path, other)
    message = str(info.value)
    assert str(path) in message
    assert params_hash(params) in message and params_hash(other) in message
    assert "new path" in message
    assert "wob" in message  # the differing line is shown


def test_a_held_lock_is_refused(tmp_path):
    path = tmp_path / "sweep.h5"
    with SweepLock(path):
        with pytest.raises(SweepLockedError, match="being written by another sweep"):
            _sweep(path)
    _sweep(path)  # released
    assert not lock_path(path).exists()


def test_a_lock_held_by_another_process_is_refused_until_it_dies(tmp_path):
    path = tmp_path / "sweep.h5"
    proc = subprocess.Popen(
        [sys.executable, "-m", "_sweep_script", "lock", str(path)],
        env=subprocess_env(),
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert proc.stdout.readline().strip() == "locked"
        with pytest.raises(SweepLockedError, match=f"pid {proc.pid}"):
            _sweep(path)
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert _sweep(path).n_done == 3  # a killed holder leaves no stale lock


def test_an_open_hdf5_reader_does_not_block_a_writer_and_keeps_its_snapshot(tmp_path):
    """The writer never modifies the file in place: it replaces it, so a plain h5py reader
    (in this process or another) keeps reading the complete old file."""
    path = tmp_path / "sweep.h5"
    _sweep(path)
    with h5py.File(path, "r") as f:  # a plain h5py reader in this process
        before = f["channels/bit_speed"][...]
        run_sweep(
            standin_params(),
            [7e-3],
            path,
            executor="serial",
            progress=False,
            simulate=StandinSolver(),
        )
        np.testing.assert_array_equal(f["channels/bit_speed"][...], before)
        assert f["samples/a1"].shape == (3,)
    reader = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import sys, time, h5py; f = h5py.File(sys.argv[1], 'r'); "
            "print('open', flush=True); sys.stdin.readline(); "
            "print(f['samples/a1'].shape[0], flush=True)",
            str(path),
        ],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert reader.stdout.readline().strip() == "open"
        run_sweep(
            standin_params(),
            [8e-3],
            path,
            executor="serial",
            progress=False,
            simulate=StandinSolver(),
        )
        reader.stdin.write("\n")
        reader.stdin.flush()
        assert reader.stdout.readline().strip() == "4"
    finally:
        reader.kill()
        reader.communicate(timeout=10)
    assert len(SweepDatabase(path)) == 5


def test_the_reader_does_not_block_a_writer(tmp_path):
    path = tmp_path / "sweep.h5"
    _sweep(path)
    db = SweepDatabase(path)
    run_sweep(
        standin_params(), [7e-3], path, executor="serial", progress=False, simulate=StandinSolver()
    )
    assert len(db) == 3 and len(SweepDatabase(path)) == 4
    assert db.channel("bit_speed").shape[0] == 3  # a snapshot of the samples when opened


def test_a_foreign_hdf5_file_is_refused(tmp_path):
    path = tmp_path / "other.h5"
    with h5py.File(path, "w") as f:
        f["x"] = [1, 2, 3]
    with pytest.raises(SweepError, match="not a uqdrill sweep database"):
        _sweep(path)


def test_a_non_hdf5_file_is_refused(tmp_path):
    path = tmp_path / "notes.h5"
    path.write_text("not hdf5")
    with pytest.raises(SweepError, match="cannot open .*: it is not an HDF5 file"):
        _sweep(path)
    with pytest.raises(SweepError, match="it is not an HDF5 file"):
        SweepDatabase(path)


def test_a_truncated_file_is_reported_as_such_not_as_open_elsewhere(tmp_path):
    """HDF5's message for a truncated file mentions its "sblock"; it is not a lock."""
    path = tmp_path / "sweep.h5"
    _sweep(path)
    shutil.rmtree(journal_dir(path))  # nothing to rebuild it from
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 3])
    for action in (lambda: _sweep(path), lambda: SweepDatabase(path)):
        with pytest.raises(SweepError, match="truncated or damaged HDF5 file") as info:
            action()
        assert "open elsewhere" not in str(info.value)
        assert not isinstance(info.value, SweepLockedError)


def test_a_string_grid_is_refused(tmp_path):
    with pytest.raises(SweepError, match="string"):
        run_sweep(
            standin_params(),
            "0:0.01:5",
            tmp_path / "s.h5",
            progress=False,
            simulate=StandinSolver(),
        )
    assert not (tmp_path / "s.h5").exists()


def test_bad_a1_values_are_refused(tmp_path):
    with pytest.raises(SweepError, match="finite"):
        run_sweep(
            standin_params(),
            [0.0, float("nan")],
            tmp_path / "s.h5",
            progress=False,
            simulate=StandinSolver(),
        )
