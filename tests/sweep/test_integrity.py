"""Store integrity (issue 19): links and the writer lock, recovery that restores what it says,
workers that import what the parent imported, worker counts, and the shipped databases'
checksum manifests."""

from __future__ import annotations

import re

import h5py
import numpy as np
import pytest
from _standin import StandinSolver, standin_params, uniform_grid

from uqdrill.sweep import SweepDatabase, SweepError, SweepLockedError, run_sweep
from uqdrill.sweep._lock import SweepLock

GRID = uniform_grid(6)


def _sweep(path, grid=GRID, solver=None, **kwargs):
    kwargs.setdefault("executor", "serial")
    return run_sweep(
        standin_params(), grid, path, progress=False, simulate=solver or StandinSolver(), **kwargs
    )


# --- links and the writer lock -----------------------------------------------------------------


def test_a_link_and_its_file_share_one_writer_lock_and_the_link_is_written_through(tmp_path):
    real, link = tmp_path / "real.h5", tmp_path / "link.h5"
    _sweep(real, GRID[:3])
    link.symlink_to(real.name)
    with SweepLock(real):  # a writer on real.h5: a writer on link.h5 must wait for it
        with pytest.raises(SweepLockedError, match="being written by another sweep"):
            _sweep(link, GRID)
    with SweepLock(link):
        with pytest.raises(SweepLockedError):
            SweepLock(real).acquire()
    summary = _sweep(link, GRID)
    assert summary.n_done == GRID.size - 3
    assert link.is_symlink() and link.resolve() == real.resolve()
    assert not (tmp_path / "link.h5.journal").exists()
    np.testing.assert_array_equal(SweepDatabase(real).a1, GRID)  # one database, not two
    np.testing.assert_array_equal(SweepDatabase(link).a1, GRID)


# --- worker counts -----------------------------------------------------------------------------


class _ThreadNames(StandinSolver):
    """The stand-in, noting the name of every thread it runs on."""

    def __call__(self, params, a1):
        import threading

        _THREADS.add(threading.current_thread().name)
        return super().__call__(params, a1)


_THREADS: set[str] = set()


def test_workers_are_capped_at_the_cores_and_the_run_says_so(tmp_path, monkeypatch):
    monkeypatch.setattr("uqdrill.sweep._executors.default_workers", lambda: 2)
    _THREADS.clear()
    summary = _sweep(tmp_path / "s.h5", solver=_ThreadNames(), executor="thread", workers=100000)
    assert summary.n_done == GRID.size
    assert len(_THREADS) <= 2  # not one per task
    (note,) = summary.notes
    assert "workers=100000 asked, 2 started: 2 cores available" in note
    assert f"note: {note}" in str(summary)
    summary = _sweep(tmp_path / "t.h5", executor="thread", workers=2)
    assert summary.notes == ()  # as many as the cores: nothing to say


def test_workers_are_at_most_the_tasks():
    from uqdrill.sweep._executors import plan_workers

    assert plan_workers("process", None, 1)[0] == 1
    assert plan_workers("process", 64, 3)[0] <= 3
    assert plan_workers("serial", 64, 3) == (1, None)
    assert plan_workers("dask", 64, 3, "tcp://remote:8786") == (64, None)  # its own workers


@pytest.mark.parametrize("workers", ["0", "-1"])
def test_a_bad_worker_count_gets_a_hint_about_workers(tmp_path, capsys, workers):
    from uqdrill.cli import main

    out = str(tmp_path / "s.h5")
    code = main(["sweep", "--a1", "0:0.01:2", "--out", out, "--workers", workers])
    err = capsys.readouterr().err
    assert code == 2
    assert "--workers" in err and "choose another --out" not in err
    with pytest.raises(SweepError, match="workers must be") as caught:
        _sweep(tmp_path / "s.h5", workers=int(workers))
    assert caught.value.option == "workers"  # what the command's hint is chosen by


# --- simulate --out over a database ------------------------------------------------------------


def test_simulate_refuses_to_overwrite_a_sweep_database_without_force(tmp_path, capsys):
    from uqdrill.cli import main
    from uqdrill.simulation import OverwriteError, check_result_path

    db = tmp_path / "db.h5"
    _sweep(db, GRID[:2])
    before = db.read_bytes()
    code = main(["simulate", "--out", str(db), "--t-end", "5", "--analysis-start", "1"])
    err = capsys.readouterr().err
    assert code == 2 and "is a uqdrill sweep database" in err and "--force" in err
    assert db.read_bytes() == before  # refused before the simulation, nothing written
    assert len(SweepDatabase(db)) == 2
    (tmp_path / "db.h5.journal").rename(tmp_path / "elsewhere")
    with pytest.raises(OverwriteError, match="sweep database"):
        check_result_path(db)  # the file itself says so, journal or not
    check_result_path(db, force=True)
    (tmp_path / "elsewhere").rename(tmp_path / "db.h5.journal")
    db.unlink()
    with pytest.raises(OverwriteError, match="its journal"):
        check_result_path(db)  # the journal of a database whose file is missing
    other = tmp_path / "notes.h5"
    other.write_text("my notes")
    with pytest.raises(OverwriteError, match="not an HDF5 file"):
        check_result_path(other)
    check_result_path(tmp_path / "new.h5")  # nothing there: fine


def test_simulate_may_overwrite_an_earlier_result(tmp_path):
    from uqdrill.simulation import check_result_path

    out = tmp_path / "run.h5"
    with h5py.File(out, "w") as f:
        f.attrs["format"] = "uqdrill.simulation_result"  # what write_result_h5 writes
    check_result_path(out)  # an earlier simulation result is replaced without --force
    with h5py.File(out, "w") as f:
        f.attrs["format"] = "someone-else"
    with pytest.raises(OSError, match="HDF5 file of another kind"):
        check_result_path(out)


# --- workers import what the writer imported ---------------------------------------------------


@pytest.mark.parametrize(
    "executor",
    ["serial", "thread", pytest.param("process", marks=pytest.mark.slow)],  # 3.8 s loaded
)
def test_an_import_error_in_the_workers_stops_the_run_instead_of_failing_every_sample(
    tmp_path, executor
):
    from _standin import BrokenCoreSolver

    from uqdrill.sweep import WorkerEnvironmentError

    path = tmp_path / "s.h5"
    _sweep(path, GRID[:2])
    with pytest.raises(WorkerEnvironmentError, match="cannot import name '_core'") as caught:
        _sweep(path, GRID, BrokenCoreSolver(), executor=executor, workers=2)
    assert "\n" not in str(caught.value) and "the run stops" in str(caught.value)
    db = SweepDatabase(path)
    assert len(db) == 2 and db.failed == ()  # nothing recorded against the samples


def test_uqdrill_sweep_stops_on_an_environment_error_with_one_sentence(
    tmp_path, capsys, monkeypatch
):
    from _standin import BrokenCoreSolver

    from uqdrill.cli import main

    monkeypatch.setattr("uqdrill.sweep._runner.solver_simulate", BrokenCoreSolver())
    out = str(tmp_path / "s.h5")
    code = main(["sweep", "--a1", "0:0.01:3", "--out", out, "--executor", "serial"])
    err = capsys.readouterr().err
    assert code != 0 and len(err.strip().splitlines()) == 2
    assert "cannot import name '_core'" in err and "hint: check the installation" in err
    assert SweepDatabase(out).failed == ()


def test_a_worker_that_cannot_import_uqdrill_stops_the_run(tmp_path, monkeypatch):
    """The worker gets the writer's sys.path before it imports anything of uqdrill; when
    uqdrill.sweep cannot be imported with it, the run stops with one sentence."""
    from uqdrill.sweep import WorkerEnvironmentError, _executors

    shadow = tmp_path / "checkout"
    (shadow / "uqdrill").mkdir(parents=True)
    (shadow / "uqdrill" / "__init__.py").write_text('raise ImportError("no compiled core here")')
    path = [str(shadow), *_executors._worker_sys_path()]  # a checkout first, as `python -m`
    monkeypatch.setattr(_executors, "_worker_sys_path", lambda: path)
    monkeypatch.setattr(_executors, "_interpreter_flags", lambda: ["-S"])  # no site: the path
    with pytest.raises(WorkerEnvironmentError, match="no compiled core here"):
        _sweep(tmp_path / "s.h5", executor="process", workers=2)
    assert SweepDatabase(tmp_path / "s.h5").failed == ()


def test_a_worker_with_another_uqdrill_than_the_writer_says_so():
    import uqdrill
    from uqdrill.sweep._worker import other_uqdrill

    assert other_uqdrill(uqdrill.__file__) is None
    text = other_uqdrill("/elsewhere/uqdrill/__init__.py")
    assert text is not None and "the writer from /elsewhere/uqdrill/__init__.py" in text


# --- recovery restores what it says it recovered ------------------------------------------------


def test_a_deleted_channel_is_restored_from_the_journal_not_reported_recovered_without_it(
    tmp_path,
):
    import shutil

    from _standin import assert_same_arrays, database_arrays

    from uqdrill.sweep import SweepRecoveryWarning
    from uqdrill.sweep._journal import journal_dir

    path, reference = tmp_path / "s.h5", tmp_path / "ref.h5"
    _sweep(path)
    _sweep(reference)
    with h5py.File(path, "r+") as f:
        del f["channels/bit_speed"]
    with pytest.warns(SweepRecoveryWarning, match="missing: channels/bit_speed.*rebuilt from"):
        db = SweepDatabase(path)
    assert "bit_speed" in db.channels
    with pytest.warns(SweepRecoveryWarning):
        assert_same_arrays(database_arrays(path), database_arrays(reference))
    with pytest.warns(SweepRecoveryWarning):
        summary = _sweep(path, GRID)  # the writer rewrites the file, channel included
    assert summary.recovered and summary.n_done == 0
    with h5py.File(path, "r") as f:
        assert f["channels/bit_speed"].shape[0] == GRID.size
    SweepDatabase(path)  # sound again: no warning (warnings are errors here)
    with h5py.File(path, "r+") as f:
        del f["channels/bit_speed"]
    shutil.rmtree(journal_dir(path))
    with pytest.warns(SweepRecoveryWarning, match="no usable journal entry; left out"):
        db = SweepDatabase(path)  # without a journal: nothing served, nothing "recovered"
    assert len(db) == 0 and not any("recovered" in m for m in db.recovered)


# --- a file whose datasets contradict its version -----------------------------------------------


@pytest.mark.parametrize(
    "relabel",
    ["version 1", "version 1, failures only", "version 1, space attribute", "no data"],
)
def test_a_file_contradicting_its_version_is_refused_by_the_reader_and_a_resumed_sweep(
    tmp_path, capsys, relabel
):
    import shutil

    from uqdrill.cli import main
    from uqdrill.sweep import SweepRecoveryWarning
    from uqdrill.sweep._journal import journal_dir

    path = tmp_path / "s.h5"
    _sweep(path, GRID[:3], solver=StandinSolver(fail_at=(GRID[1],)))
    with h5py.File(path, "r+") as f:
        f["derived/ssi"][0] = 1e6  # the damage a relabelled file would serve unchecked
        if relabel == "no data":
            f.attrs["data_created"] = False
        else:
            f.attrs["format_version"] = 1
        if relabel == "version 1, failures only":
            for name in ("samples/point", "samples/checksum"):
                del f[name]
        if relabel == "version 1, space attribute":
            for name in ("samples", "failures"):
                for key in ("point", "checksum"):
                    del f[f"{name}/{key}"]
            del f["derived/sustained_stick_slip"]
    with pytest.warns(SweepRecoveryWarning, match="contradict its version.*rebuilt from"):
        db = SweepDatabase(path)  # rebuilt from the journal: the damage is not served
    assert len(db) == 2 and db.derived("ssi").max() < 1e3
    shutil.rmtree(journal_dir(path))
    with pytest.raises(SweepError, match="contradict its version"):
        SweepDatabase(path)
    with pytest.raises(SweepError, match="contradict its version"):
        _sweep(path, GRID)  # a resumed sweep does not report success on it
    out = str(path)
    args = ["sweep", "--a1", "0:0.01:6", "--out", out, "--executor", "serial", "--no-progress"]
    assert main(args) == 2
    assert "contradict its version" in capsys.readouterr().err


# --- the shipped databases' checksum manifests --------------------------------------------------


def _shipped_names() -> tuple[str, ...]:
    """Every database in the data folder (a new one fails here until it has a manifest)."""
    from uqdrill._data import data_dir

    return tuple(sorted(p.name for p in data_dir().glob("*.h5")))


SHIPPED = _shipped_names()
#: The sweep databases among them (``nd_direct_mc.h5`` holds direct runs, not a sweep).
SHIPPED_SWEEPS = tuple(n for n in SHIPPED if n != "nd_direct_mc.h5")


def test_the_manifest_pipeline_rewrites_every_shipped_database():
    import importlib.util
    from pathlib import Path

    script = Path(__file__).resolve().parents[2] / "pipelines" / "manifests.py"
    if not script.exists():
        pytest.skip("no pipelines/ beside the tests (an installed package)")
    spec = importlib.util.spec_from_file_location("manifests_pipeline", script)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    assert tuple(sorted(mod.SHIPPED)) == SHIPPED


def _shipped(name):
    from uqdrill._data import data_dir

    return data_dir() / name


@pytest.mark.parametrize("name", SHIPPED)
def test_every_shipped_database_matches_its_manifest(name):
    from uqdrill.sweep._manifest import manifest_path, read_manifest, verify_manifest

    path = _shipped(name)
    manifest = read_manifest(manifest_path(path))
    assert manifest.matches(path) and verify_manifest(path) == []
    if manifest.identity:
        assert len(manifest.samples) == len(SweepDatabase(path))


def _damage_bit_speed(path, row, factor=50.0, t_from=30.0):
    """Multiply row ``row``'s bit speed by ``factor`` from ``t_from`` on (HDF5 reads it fine)."""
    with h5py.File(path, "r+") as f:
        t = f["t"][...]
        values = f["channels/bit_speed"][row]
        values[t >= t_from] *= factor
        f["channels/bit_speed"][row] = values
        return int(f["samples/seq"][row]), float(f["samples/a1"][row])


@pytest.mark.slow
def test_a_damaged_row_of_a_copy_of_the_version_1_paper_sweep_is_left_out_and_named(tmp_path):
    """The paper sweep is version 1 (no checksums of its own): its shipped manifest catches a
    row's bit speed multiplied by 50 from t = 30 s, in a copy anywhere, before it is served."""
    import shutil

    from uqdrill.sweep import SweepRecoveryWarning
    from uqdrill.sweep._store import load

    copy = tmp_path / "paper_copy.h5"
    shutil.copyfile(_shipped("paper_sweep.h5"), copy)
    seq, a1 = _damage_bit_speed(copy, 17)
    match = f"seq={seq} .*differs from the checksum manifest .*paper_sweep.h5.sha256.json"
    with pytest.warns(SweepRecoveryWarning, match=match):
        db = SweepDatabase(copy)
    shipped = SweepDatabase(_shipped("paper_sweep.h5"))
    assert len(db) == len(shipped) - 1 and a1 not in db.a1
    assert db.channel("bit_speed").max() == shipped.channel("bit_speed").max()  # not propagated
    snap = load(copy, verify="full")  # the writer: it would not rewrite it into a version 2
    assert seq not in snap.samples["samples/seq"]
    assert any(re.search(match, m) for m in snap.messages)


def test_a_damaged_row_with_a_recomputed_checksum_is_caught_by_the_manifest(tmp_path):
    """A version-2 shipped file: a row changed and its own checksum recomputed passes the
    file's checks, not the manifest's."""
    import shutil

    from uqdrill.sweep import SweepRecoveryWarning
    from uqdrill.sweep._store import _row_digests, load

    copy = tmp_path / "nd_copy.h5"
    shutil.copyfile(_shipped("nd_sweep_adaptive.h5"), copy)
    n = len(SweepDatabase(copy))
    seq, _ = _damage_bit_speed(copy, 5)
    snap = load(copy, verify="none")
    with h5py.File(copy, "r+") as f:
        f["samples/checksum"][5] = _row_digests(snap, f, [5])[0].encode()
    assert load(copy, verify="none").samples["samples/seq"][5] == seq
    match = f"seq={seq} .*differs from the checksum manifest"
    with pytest.warns(SweepRecoveryWarning, match=match) as caught:
        damaged = SweepDatabase(copy)
    assert len(caught) == 1  # its own checksum passes: only the manifest catches it
    assert len(damaged) == n - 1


def test_a_shipped_database_opens_without_reading_its_rows_when_it_matches(monkeypatch):
    from uqdrill.sweep import _store

    def no_rows(*args, **kwargs):
        raise AssertionError("rows read although the file matches its manifest")

    monkeypatch.setattr(_store, "_row_digests", no_rows)
    for name in SHIPPED_SWEEPS:
        SweepDatabase(_shipped(name))
