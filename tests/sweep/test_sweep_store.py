"""The commit protocol: journal, atomic consolidation, checksums, recovery, worker processes."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time

import h5py
import numpy as np
import pytest
from _standin import (
    CrashingSolver,
    StandinSolver,
    assert_same_arrays,
    database_arrays,
    standin_params,
    standin_result,
    subprocess_env,
    uniform_grid,
)

from uqdrill.sweep import SweepDatabase, SweepError, SweepRecoveryWarning, run_sweep
from uqdrill.sweep._journal import Journal, journal_dir
from uqdrill.sweep._schema import sustained_stick_slip

GRID = uniform_grid(6)


def _sweep(path, grid=GRID, solver=None, **kwargs):
    kwargs.setdefault("executor", "serial")
    return run_sweep(
        standin_params(),
        grid,
        path,
        progress=False,
        simulate=solver or StandinSolver(),
        **kwargs,
    )


def test_every_sample_is_journaled_and_the_file_is_replaced_not_modified(tmp_path):
    path = tmp_path / "s.h5"
    _sweep(path)
    journal = Journal(path)
    assert sorted(journal.entries()) == list(range(GRID.size))
    assert [r["n_todo"] for r in journal.runs()] == [GRID.size]
    inode = path.stat().st_ino
    _sweep(path, [7e-3])
    assert path.stat().st_ino != inode  # a new file, atomically renamed over the old one
    assert len(journal.entries()) == GRID.size + 1
    assert not [p for p in tmp_path.iterdir() if ".tmp" in p.name]


def test_a_run_with_nothing_to_do_leaves_the_file_untouched(tmp_path):
    path = tmp_path / "s.h5"
    _sweep(path)
    stat = path.stat()
    _sweep(path)
    assert (path.stat().st_ino, path.stat().st_mtime_ns) == (stat.st_ino, stat.st_mtime_ns)


@pytest.mark.slow
def test_the_reader_sees_journaled_samples_not_yet_consolidated(tmp_path):
    """A writer killed before it rewrote the file: its committed samples are read from the
    journal, and the next run consolidates them without recomputing."""
    path, reference = tmp_path / "s.h5", tmp_path / "ref.h5"
    _sweep(path, GRID[:2])
    _sweep(reference, GRID)
    saved = path.read_bytes()
    _sweep(path, GRID[2:])
    path.write_bytes(saved)  # as if killed before the final consolidation
    db = SweepDatabase(path)
    np.testing.assert_array_equal(db.a1, GRID)
    assert len(db.history) == 2
    assert_same_arrays(database_arrays(path), database_arrays(reference))
    again = StandinSolver()
    summary = _sweep(path, GRID, again)
    assert again.calls == [] and summary.n_skipped == GRID.size
    with h5py.File(path, "r") as f:
        assert f["samples/a1"].shape == (GRID.size,)


def test_a_missing_file_is_rebuilt_from_its_journal(tmp_path):
    path, reference = tmp_path / "s.h5", tmp_path / "ref.h5"
    _sweep(path, solver=StandinSolver(fail_at=(GRID[3],)))
    _sweep(reference, solver=StandinSolver(fail_at=(GRID[3],)))
    path.unlink()
    assert_same_arrays(database_arrays(path), database_arrays(reference))
    assert [f.a1 for f in SweepDatabase(path).failed] == [GRID[3]]


def test_a_tampered_row_is_recovered_from_the_journal(tmp_path):
    path, reference = tmp_path / "s.h5", tmp_path / "ref.h5"
    _sweep(path)
    _sweep(reference)
    with h5py.File(path, "r+") as f:  # silent damage: values change, HDF5 reads fine
        f["channels/bit_speed"][2, 10:20] = 0.0
        seq = int(f["samples/seq"][2])
    with pytest.warns(SweepRecoveryWarning, match=f"seq={seq} .*recovered from the journal"):
        db = SweepDatabase(path)
    assert len(db.recovered) == 1
    with pytest.warns(SweepRecoveryWarning):
        assert_same_arrays(database_arrays(path), database_arrays(reference))
    with pytest.warns(SweepRecoveryWarning):
        summary = _sweep(path, [7e-3])  # the writer repairs the file as it consolidates
    assert summary.recovered
    SweepDatabase(path)  # no warning: sound again (warnings are errors here)


def test_a_version_2_file_relabelled_version_1_is_not_read_unverified(tmp_path):
    """A version-1 file is read without checksums: a checksummed file that claims version 1
    is not trusted (rebuilt from its journal, refused without one), so a damaged row is
    never served."""
    import shutil

    path, reference = tmp_path / "s.h5", tmp_path / "ref.h5"
    _sweep(path)
    _sweep(reference)
    with h5py.File(path, "r+") as f:
        f.attrs["format_version"] = 1
        f["derived/ssi"][2] = 1e6
    with pytest.warns(SweepRecoveryWarning, match="contradict its version"):
        assert_same_arrays(database_arrays(path), database_arrays(reference))
    shutil.rmtree(journal_dir(path))
    with pytest.raises(SweepError, match="contradict its version"):
        SweepDatabase(path)


def test_a_damaged_row_without_journal_is_named_and_recomputed(tmp_path):
    path = tmp_path / "s.h5"
    _sweep(path)
    journal = Journal(path)
    for entry in journal.entries().values():
        entry.unlink()
    with h5py.File(path, "r+") as f:
        f["derived/ssi"][4] = 123.0
        a1 = float(f["samples/a1"][4])
    with pytest.warns(SweepRecoveryWarning, match="no usable journal entry; left out"):
        db = SweepDatabase(path)
    assert len(db) == GRID.size - 1 and a1 not in db.a1
    solver = StandinSolver()
    with pytest.warns(SweepRecoveryWarning):
        _sweep(path, GRID, solver)
    assert solver.calls == [a1]
    db = SweepDatabase(path)
    np.testing.assert_array_equal(db.a1, GRID)
    assert db.derived("ssi")[4] == standin_result(standin_params(), a1).stick.ssi


def test_a_corrupt_chunk_is_recovered(tmp_path):
    """Bytes overwritten on disk inside a compressed channel chunk (HDF5 cannot read it)."""
    path, reference = tmp_path / "s.h5", tmp_path / "ref.h5"
    _sweep(path)
    _sweep(reference)
    with h5py.File(path, "r") as f:
        ds = f["channels/top_torque"]
        offset, size = ds.id.get_chunk_info(3).byte_offset, ds.id.get_chunk_info(3).size
    with open(path, "r+b") as f:
        f.seek(offset + size // 2)
        f.write(os.urandom(16))
    with pytest.warns(SweepRecoveryWarning, match="recovered from the journal"):
        assert_same_arrays(database_arrays(path), database_arrays(reference))


def test_stale_temporary_files_are_removed(tmp_path):
    path = tmp_path / "s.h5"
    _sweep(path, GRID[:3])
    stale = [tmp_path / ".s.h5.tmp-99999", journal_dir(path) / ".000000042.npz.tmp"]
    for p in stale:
        p.write_bytes(b"half written")
    assert len(SweepDatabase(path)) == 3  # readers ignore them
    summary = _sweep(path, GRID)
    assert sorted(summary.cleaned) == sorted(p.name for p in stale)
    assert not any(p.exists() for p in stale)


@pytest.mark.slow
def test_consolidation_happens_during_a_run(tmp_path):
    path = tmp_path / "s.h5"
    seen = []

    class Watching(StandinSolver):
        def __call__(self, params, a1):
            if path.exists():
                with h5py.File(path, "r", locking=False) as f:
                    seen.append(f["samples/a1"].shape[0] if "samples/a1" in f else 0)
            return super().__call__(params, a1)

    _sweep(path, uniform_grid(8), Watching(), consolidate_every=0.0)
    assert seen and max(seen) >= 6  # rewritten after each sample, not only at the end


@pytest.mark.slow
def test_a_worker_that_dies_has_its_sample_logged_as_a_failure(tmp_path):
    path = tmp_path / "s.h5"
    bad = GRID[2]
    summary = _sweep(path, solver=CrashingSolver(crash_at=(bad,)), executor="process", workers=2)
    assert (summary.n_done, summary.n_failed) == (GRID.size - 1, 1)
    (failure,) = summary.failures
    assert failure.a1 == bad and failure.error_type == "WorkerDied"
    assert "SIGSEGV" in failure.message
    assert [f.a1 for f in SweepDatabase(path).failed] == [bad]
    fixed = StandinSolver()
    summary = _sweep(path, solver=fixed, retry_failed=True)
    assert fixed.calls == [bad] and summary.n_done == 1
    assert SweepDatabase(path).failed == ()


def _children(pid):
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as f:
                    fields = f.read().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(entry))
    return out


def _alive(pid):
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


SCRIPT = """
import sys
from _standin import StandinSolver, standin_params, uniform_grid
from uqdrill.sweep import run_sweep

summary = run_sweep(standin_params(), uniform_grid(6), sys.argv[1], executor="process",
                    workers=2, progress=False, simulate=StandinSolver(sleep={sleep}))
print(summary.n_done, flush=True)
"""


def test_workers_exit_when_the_writer_is_killed(tmp_path):
    script = tmp_path / "no_guard.py"
    script.write_text(textwrap.dedent(SCRIPT.format(sleep=30.0)))
    proc = subprocess.Popen(
        [sys.executable, str(script), str(tmp_path / "s.h5")],
        env=subprocess_env(),
        stdout=subprocess.PIPE,
    )
    try:
        deadline = time.monotonic() + 60
        while len(_children(proc.pid)) < 2 and time.monotonic() < deadline:
            time.sleep(0.1)
        workers = _children(proc.pid)
        assert len(workers) == 2, "the workers did not start"
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=10)
        deadline = time.monotonic() + 10
        while any(_alive(w) for w in workers) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not any(_alive(w) for w in workers)
    finally:
        proc.kill()
        proc.communicate()


@pytest.mark.slow
def test_the_process_pool_needs_no_main_guard(tmp_path):
    """A script calling run_sweep at top level (no ``if __name__ == "__main__"``) works."""
    script = tmp_path / "no_guard.py"
    script.write_text(textwrap.dedent(SCRIPT.format(sleep=0.0)))
    done = subprocess.run(
        [sys.executable, str(script), str(tmp_path / "s.h5")],
        env=subprocess_env(),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "6"


def test_a_simulate_defined_in_the_script_is_refused_with_the_reason(tmp_path):
    script = tmp_path / "main_simulate.py"
    script.write_text(
        textwrap.dedent(
            """
            import sys
            from _standin import standin_params, standin_result
            from uqdrill.sweep import SweepError, run_sweep

            def simulate(params, a1):
                return standin_result(params, a1)

            try:
                run_sweep(standin_params(), [1e-3], sys.argv[1], executor="process",
                          progress=False, simulate=simulate)
            except SweepError as exc:
                print(exc)
            """
        )
    )
    done = subprocess.run(
        [sys.executable, str(script), str(tmp_path / "s.h5")],
        env=subprocess_env(),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert "defined in the script being run (__main__)" in done.stdout, done.stderr
    assert "executor='thread'" in done.stdout


@pytest.mark.slow
def test_netcdf_round_trip_with_plain_open_dataset(tmp_path):
    xr = pytest.importorskip("xarray")
    path = tmp_path / "s.h5"
    _sweep(path)
    db = SweepDatabase(path)
    out = tmp_path / "s.nc"
    db.to_xarray().to_netcdf(out)
    with xr.open_dataset(out) as back:
        np.testing.assert_array_equal(back["a1"].values, db.a1)
        np.testing.assert_array_equal(back["bit_speed"].values, db.channel("bit_speed"))
        assert back["finished_at"].dtype.kind == "M"
        assert back.attrs["params_hash"] == db.params_hash


def test_sustained_stick_slip_flag():
    window = (20.0, 100.0)  # last quarter from 80 s
    assert not sustained_stick_slip(np.array([21.0, 50.0]), np.array([2.0, 3.0]), window)
    assert sustained_stick_slip(np.array([21.0, 79.0]), np.array([2.0, 1.5]), window)
    assert not sustained_stick_slip(np.array([]), np.array([]), window)
    stuck_at_end = standin_result(standin_params(), 1e-3).stick
    assert sustained_stick_slip(stuck_at_end.starts, stuck_at_end.durations, stuck_at_end.window)


def test_bad_options_are_refused(tmp_path):
    for kwargs, match in (
        ({"store": "tiny"}, "store must be"),
        ({"n_quantiles": 1}, "n_quantiles"),
        ({"consolidate_every": -1.0}, "consolidate_every"),
        ({"dtype": "int8"}, "dtype"),
    ):
        with pytest.raises(SweepError, match=match):
            _sweep(tmp_path / "s.h5", **kwargs)
    assert not (tmp_path / "s.h5").exists()
