"""The cache of fitted surrogates (`uqdrill._cache`): identity by content, invalidation,
concurrent writers, damaged entries, and the same numbers from a cached and a fresh fit."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import textwrap
import warnings

import chaospy
import h5py
import numpy as np
import pytest
from _nd_standin import SPACE, StandInND
from scipy import stats
from tolerances import CACHED_VS_FRESH_RTOL

from uqdrill import _cache
from uqdrill.space import qmc
from uqdrill.uq._joint import JointLaw

LAW = JointLaw({"a1": chaospy.LogNormal(np.log(3.3e-3), 0.25), "wob": stats.uniform(9e4, 2e4)})


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("UQDRILL_CACHE", str(folder))
    return folder


def _sweep_file(path, values=(1.0, 2.0, 3.0), t=(0.0, 1.0)):
    """A small HDF5 file laid out as a version-1 sweep (no row checksums)."""
    with h5py.File(path, "w") as f:
        f.attrs["format"] = "uqdrill-sweep"
        f.attrs["created"] = "2026-12-21T10:00:00+00:00"
        f["samples/a1"] = np.asarray(values)
        f["derived/ssi"] = np.asarray(values) * 2
        f["t"] = np.asarray(t)
    return path


class _Counter:
    def __init__(self, value):
        self.calls = 0
        self.value = value

    def __call__(self):
        self.calls += 1
        return self.value


# ------------------------------------------------------------------ identity


def test_identity_is_the_content_not_the_path_or_time(tmp_path, cache):
    a = _sweep_file(tmp_path / "a.h5")
    b = tmp_path / "elsewhere" / "b.h5"
    b.parent.mkdir()
    shutil.copyfile(a, b)
    db_a, db_b = type("R", (), {"path": a})(), type("R", (), {"path": b})()
    ident = _cache.database_identity(db_a)
    assert ident is not None and len(ident) == 64
    assert _cache.database_identity(db_b) == ident  # the same content under another path
    os.utime(b, (1e9, 1e9))  # another modification time, same content
    assert _cache.database_identity(db_b) == ident
    with h5py.File(b, "r+") as f:
        f["derived/ssi"][1] = 99.0  # one value changed
    assert _cache.database_identity(db_b) != ident
    with h5py.File(a, "r+") as f:
        f.attrs["created"] = "another day"  # provenance is not content
    assert _cache.database_identity(db_a) == ident


def test_a_row_checksummed_file_is_identified_by_its_checksums(tmp_path):
    path = tmp_path / "v2.h5"
    with h5py.File(path, "w") as f:
        f["samples/checksum"] = np.array([b"a" * 64, b"b" * 64])
        f["samples/a1"] = np.array([1.0, 2.0])
        f["t"] = np.array([0.0, 1.0])
    first = _cache.file_content_hash(path)
    with h5py.File(path, "r+") as f:
        f["samples/checksum"][1] = b"c" * 64  # a row changed (its checksum with it)
    assert _cache.file_content_hash(path) != first
    with h5py.File(path, "r+") as f:
        f["t"][1] = 2.0  # the file-level time grid is not in the rows: hashed itself
    assert len({first, _cache.file_content_hash(path)}) == 2


def test_a_database_with_the_stores_journal_folder_is_identified(tmp_path, cache):
    """The store keeps its journal (a folder of committed rows) beside a finished database:
    the content hash reads its files (it read the folder as a file and gave no identity, so a
    database built by `uqdrill sweep` was never cached); a new committed row changes it, a
    killed writer's temporary file does not."""
    path = _sweep_file(tmp_path / "db.h5")
    journal = tmp_path / "db.h5.journal"
    journal.mkdir()
    (journal / "header.json").write_text("{}")
    (journal / "000000000.npz").write_bytes(b"row 0")
    db = type("R", (), {"path": path})()
    ident = _cache.database_identity(db)
    assert ident is not None and len(ident) == 64
    (journal / ".000000001.npz.tmp").write_bytes(b"half a row")
    assert _cache.file_content_hash(path) == ident
    (journal / "000000001.npz").write_bytes(b"row 1")
    assert _cache.database_identity(db) != ident


def test_the_hash_shortcut_is_keyed_by_path_size_mtime_and_inode(tmp_path, cache, monkeypatch):
    path = _sweep_file(tmp_path / "a.h5")
    db = type("R", (), {"path": path})()
    ident = _cache.database_identity(db)
    assert len(list(cache.glob("hash-*.json"))) == 1

    def boom(p):
        raise AssertionError("rehashed although the file did not change")

    monkeypatch.setattr(_cache, "file_content_hash", boom)
    assert _cache.database_identity(db) == ident  # from the shortcut
    os.utime(path, (2e9, 2e9))
    with pytest.raises(AssertionError, match="rehashed"):
        _cache.database_identity(db)  # another mtime: the shortcut no longer applies


def test_readers_without_a_file_or_with_recovered_rows_have_no_identity(tmp_path, cache):
    assert _cache.database_identity(StandInND(qmc(SPACE, 4, seed=0))) is None
    path = _sweep_file(tmp_path / "a.h5")
    damaged = type("R", (), {"path": path, "recovered": ("sample 3 left out",)})()
    assert _cache.database_identity(damaged) is None


# ------------------------------------------------------------------ entries


def test_an_entry_is_fitted_once_and_read_back(cache):
    fit = _Counter({"theta": [1.0, 2.0]})
    key = {"database": "d" * 64, "qoi": "ssi"}
    assert _cache.fitted("test", key, fit, fmt="f1") == {"theta": [1.0, 2.0]}
    assert _cache.fitted("test", key, fit, fmt="f1") == {"theta": [1.0, 2.0]}
    assert fit.calls == 1
    assert _cache.cache_info().by_kind == {"test": 1}


@pytest.mark.parametrize(
    "change",
    [{"key": {"database": "e" * 64, "qoi": "ssi"}}, {"key": {"database": "d" * 64, "qoi": "rop"}}],
)
def test_another_database_content_or_qoi_is_another_entry(cache, change):
    fit = _Counter(1)
    _cache.fitted("test", {"database": "d" * 64, "qoi": "ssi"}, fit, fmt="f1")
    _cache.fitted("test", change["key"], fit, fmt="f1")
    assert fit.calls == 2


def test_a_new_code_version_or_fitting_rule_refits(cache, monkeypatch):
    import uqdrill._version

    fit = _Counter(1)
    key = {"database": "d" * 64}
    _cache.fitted("test", key, fit, fmt="f1")
    _cache.fitted("test", key, fit, fmt="f2")  # another fitting rule
    assert fit.calls == 2
    monkeypatch.setattr(uqdrill._version, "__version__", "99.0.0")
    _cache.fitted("test", key, fit, fmt="f1")  # another package version
    assert fit.calls == 3


def test_no_cache_reads_and_writes_nothing(cache):
    fit = _Counter(1)
    key = {"database": "d" * 64}
    _cache.fitted("test", key, fit, fmt="f1")
    with _cache.cache_disabled():
        _cache.fitted("test", key, fit, fmt="f1")
        _cache.fitted("test", {"database": "x" * 64}, fit, fmt="f1")
    assert fit.calls == 3
    assert _cache.cache_info().entries == 1


def _entry(cache):
    (path,) = cache.glob("fit-*.pkl")
    return path


@pytest.mark.parametrize(
    "damage",
    [
        lambda b: b[: len(b) // 2],  # truncated
        lambda b: b[:-10] + bytes([b[-10] ^ 0xFF]) + b[-9:],  # one byte garbled
        lambda b: b"",  # empty
        lambda b: b"not an entry at all",  # another layout
    ],
    ids=["truncated", "garbled", "empty", "foreign"],
)
def test_a_damaged_entry_is_refitted_with_a_warning(cache, damage):
    fit = _Counter(np.arange(1000.0))
    key = {"database": "d" * 64}
    _cache.fitted("test", key, fit, fmt="f1")
    path = _entry(cache)
    path.write_bytes(damage(path.read_bytes()))
    with pytest.warns(_cache.CacheWarning, match="damaged"):
        got = _cache.fitted("test", key, fit, fmt="f1")
    np.testing.assert_array_equal(got, np.arange(1000.0))
    assert fit.calls == 2
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _cache.fitted("test", key, fit, fmt="f1")  # the refit was stored whole again
    assert fit.calls == 2


def test_a_verified_payload_that_cannot_be_unpickled_is_refitted(cache):
    import hashlib

    fit = _Counter(1)
    key = {"database": "d" * 64}
    _cache.fitted("test", key, fit, fmt="f1")
    path = _entry(cache)
    payload = b"\x80\x05this is no pickle"
    checksum = hashlib.sha256(payload).hexdigest().encode()
    path.write_bytes(_cache.MAGIC + checksum + b"\n{}\n" + payload)
    with pytest.warns(_cache.CacheWarning, match="cannot be read back"):
        assert _cache.fitted("test", key, fit, fmt="f1") == 1
    assert fit.calls == 2


def test_an_entry_of_the_wrong_shape_is_refitted(cache):
    key = {"database": "d" * 64}
    _cache.fitted("test", key, lambda: np.zeros(3), fmt="f1")
    with pytest.warns(_cache.CacheWarning, match="does not hold the model"):
        got = _cache.fitted("test", key, lambda: np.zeros(5), fmt="f1", check=lambda a: a.size == 5)
    assert got.size == 5


_WRITER = textwrap.dedent(
    """
    import sys
    import numpy as np
    from uqdrill import _cache
    value = np.full(100_000, float(sys.argv[1]))  # an 0.8 MB payload: writes take a while
    for _ in range(int(sys.argv[2])):
        _cache.store("race", {"database": "d" * 64}, "f1", value)
    """
)


def test_two_processes_writing_one_entry_leave_readers_a_whole_one(cache):
    cache.mkdir()
    env = dict(os.environ, UQDRILL_CACHE=str(cache))
    writers = [
        subprocess.Popen([sys.executable, "-c", _WRITER, str(v), "20"], env=env) for v in (1.0, 2.0)
    ]
    seen = set()
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a partial entry would warn (and fail the test)
        while any(w.poll() is None for w in writers):
            got = _cache.load("race", {"database": "d" * 64}, "f1")
            if got is not None:
                assert got.shape == (100_000,) and np.unique(got).size == 1
                seen.add(float(got[0]))
    assert [w.returncode for w in writers] == [0, 0]
    final = _cache.load("race", {"database": "d" * 64}, "f1")
    assert final is not None and float(final[0]) in (1.0, 2.0)
    assert seen <= {1.0, 2.0}
    assert not list(cache.glob("*.tmp"))  # no temporary file left behind


def test_info_and_clear_count_only_the_cache_files(cache):
    _cache.fitted("test", {"database": "d" * 64}, lambda: 1, fmt="f1")
    (cache / "surrogate-0123.pkl").write_bytes(b"an entry of the earlier layout")
    (cache / "notes.txt").write_text("not ours")
    info = _cache.cache_info()
    assert (info.entries, info.legacy) == (1, 1)
    assert _cache.clear_cache() == 2
    assert sorted(p.name for p in cache.iterdir()) == ["notes.txt"]


def test_the_cache_is_off_with_uqdrill_cache_off(monkeypatch):
    monkeypatch.setenv("UQDRILL_CACHE", "off")
    assert _cache.cache_dir() is None and not _cache.enabled()
    fit = _Counter(1)
    _cache.fitted("test", {"database": "d" * 64}, fit, fmt="f1")
    _cache.fitted("test", {"database": "d" * 64}, fit, fmt="f1")
    assert fit.calls == 2


def test_the_default_folder_is_the_users_cache_folder(monkeypatch):
    import platformdirs

    monkeypatch.delenv("UQDRILL_CACHE", raising=False)
    assert str(_cache.cache_dir()) == platformdirs.user_cache_dir("uqdrill", appauthor=False)


# ------------------------------------------------------------------ the surrogates


@pytest.fixture(scope="module")
def standin_points():
    return qmc(SPACE, 64, seed=1)


def _db(points, path):
    db = StandInND(points)
    db.path = str(path)
    return db


@pytest.mark.slow
def test_fitted_surrogates_are_shared_by_content_and_give_the_same_numbers(
    tmp_path, cache, monkeypatch, standin_points
):
    from uqdrill.uq import _propagate_nd as nd

    db = _db(standin_points, _sweep_file(tmp_path / "db.h5"))
    nd._CACHE.clear()
    fresh = nd.propagate_nd(db, LAW, "ssi", truncate=True, n_draws=500)  # fitted and stored
    fresh_p = nd.propagate_nd(db, LAW, "stick_slip", truncate=True, n_draws=500)
    assert sorted(_cache.cache_info().by_kind) == ["surrogate-classifier", "surrogate-scalar"]
    copy = tmp_path / "copy" / "same.h5"
    copy.parent.mkdir()
    shutil.copyfile(db.path, copy)
    nd._CACHE.clear()
    monkeypatch.setattr(nd, "ScalarSurrogate", None)  # a refit would fail
    monkeypatch.setattr(nd, "fit_regime_classifier", None)
    other = _db(standin_points, copy)  # the same content under another path: a hit
    cached = nd.propagate_nd(other, LAW, "ssi", truncate=True, n_draws=500)
    cached_p = nd.propagate_nd(other, LAW, "stick_slip", truncate=True, n_draws=500)
    for a, b in ((fresh, cached), (fresh_p, cached_p)):
        for name in ("mean", "mean_error", "surrogate_error"):
            assert a.info[name] == pytest.approx(b.info[name], rel=CACHED_VS_FRESH_RTOL, abs=0)
    np.testing.assert_allclose(
        fresh.cdf(fresh.support), cached.cdf(fresh.support), rtol=CACHED_VS_FRESH_RTOL
    )
    with h5py.File(copy, "r+") as f:
        f["derived/ssi"][0] = -1.0  # the content changed: another identity, a refit
    nd._CACHE.clear()
    with pytest.raises(TypeError):
        nd.propagate_nd(other, LAW, "ssi", truncate=True, n_draws=500)


@pytest.mark.slow
def test_a_damaged_surrogate_entry_is_refitted_to_the_same_numbers(tmp_path, cache, standin_points):
    from uqdrill.uq import _propagate_nd as nd

    db = _db(standin_points, _sweep_file(tmp_path / "db.h5"))
    nd._CACHE.clear()
    first = nd.propagate_nd(db, LAW, "stick_slip", truncate=True, n_draws=500)
    for path in cache.glob("fit-*.pkl"):
        data = path.read_bytes()
        path.write_bytes(data[: len(data) - 100])  # every entry truncated
    nd._CACHE.clear()
    with pytest.warns(_cache.CacheWarning, match="damaged"):
        again = nd.propagate_nd(db, LAW, "stick_slip", truncate=True, n_draws=500)
    for name in ("probability", "probability_error"):
        assert again.info[name] == pytest.approx(first.info[name], rel=CACHED_VS_FRESH_RTOL)


# ------------------------------------------------------------------ the command line


def test_cache_command_shows_and_clears_the_cache(cache, capsys):
    from uqdrill.cli import main

    _cache.fitted("test", {"database": "d" * 64}, lambda: 1, fmt="f1")
    assert main(["cache", "info", "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["folder"] == str(cache) and info["entries"] == 1
    assert main(["cache", "clear"]) == 0
    assert "deleted 1 file" in capsys.readouterr().out
    assert _cache.cache_info().entries == 0
    assert main(["cache", "info", "--db", "x.h5"]) == 2
    assert "hint:" in capsys.readouterr().err


@pytest.mark.parametrize("command", ["propagate", "sensitivity", "map", "calibrate"])
def test_every_uq_command_takes_no_cache(command, monkeypatch):
    from uqdrill.cli import build_parser

    monkeypatch.setitem(_cache._switch, "off", False)
    parser = build_parser()
    words = {
        "propagate": ["propagate", "--db", "x.h5", "--law", "a1=uniform:lo=1e-3,hi=2e-3"],
        "sensitivity": ["sensitivity", "--db", "x.h5", "--qoi", "ssi"],
        "map": ["map", "--db", "x.h5", "--out", "o"],
        "calibrate": ["calibrate", "--db", "x.h5", "--stats", "s.json", "--out", "o"],
    }[command]
    args, _ = parser.parse_known_args([*words, "--no-cache"])
    assert args.no_cache is True and not _cache.enabled()


def test_cache_fit_needs_an_nd_database(cache, capsys):
    from uqdrill._data import data_dir
    from uqdrill.cli import main

    assert main(["cache", "fit"]) == 2
    assert "needs --db" in capsys.readouterr().err
    paper = data_dir() / "paper_sweep.h5"
    if paper.exists():  # a 1-D database: its surrogates are fitted by the command itself
        assert main(["cache", "fit", "--db", str(paper)]) == 1
        assert "hint:" in capsys.readouterr().err


def test_sweep_takes_fit_surrogates():
    from uqdrill.cli import build_parser

    args, _ = build_parser().parse_known_args(
        ["sweep", "--axis", "a1=1e-3:8e-3", "--design", "sobol:16", "--out", "s.h5"]
        + ["--fit-surrogates"]
    )
    assert args.fit_surrogates is True
