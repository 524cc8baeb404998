"""The cache folder's bound (`uqdrill._cache.max_bytes`): least recently used entries go first,
a read refreshes an entry, an entry larger than the bound is not kept, bad settings warn."""

from __future__ import annotations

import os

import pytest

from uqdrill import _cache


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("UQDRILL_CACHE", str(folder))
    monkeypatch.setitem(_cache._switch, "off", False)
    return folder


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("", _cache.DEFAULT_MAX_BYTES),
        ("1024", 1024),
        ("500M", 500 * 2**20),
        ("2G", 2 * 2**30),
        ("2GiB", 2 * 2**30),
        ("1.5k", 1536),
        ("3 MB", 3 * 2**20),
    ],
)
def test_the_bound_is_read_from_the_environment(monkeypatch, text, value):
    monkeypatch.setenv("UQDRILL_CACHE_MAX", text)
    assert _cache.max_bytes() == value


@pytest.mark.parametrize("text", ["lots", "0", "-5G", "nan", "inf", "5X"])
def test_a_bound_that_is_not_a_size_warns_and_leaves_the_default(monkeypatch, text):
    monkeypatch.setenv("UQDRILL_CACHE_MAX", text)
    with pytest.warns(_cache.CacheWarning, match="is not a size"):
        assert _cache.max_bytes() == _cache.DEFAULT_MAX_BYTES


def _entry(name):
    return _cache._entry_path("test", {"n": name}, "t-1")


def _store(name, when):
    assert _cache.store("test", {"n": name}, "t-1", bytes(1000) + name.encode())
    path = _entry(name)
    os.utime(path, (when, when))  # a deterministic order of use
    return path


def test_the_least_recently_used_entries_go_first(cache, monkeypatch):
    a = _store("a", 1e9)
    limit = 3 * a.stat().st_size + 50  # three entries fit, not four
    monkeypatch.setenv("UQDRILL_CACHE_MAX", str(limit))
    b, c = _store("b", 1e9 + 1), _store("c", 1e9 + 2)
    assert all(p.exists() for p in (a, b, c))
    assert _cache.load("test", {"n": "a"}, "t-1") == bytes(1000) + b"a"  # a used again
    d = _entry("d")
    assert _cache.store("test", {"n": "d"}, "t-1", bytes(1000) + b"d")
    assert not b.exists()  # the least recently used went
    assert a.exists() and c.exists() and d.exists()
    total = sum(p.stat().st_size for p in cache.iterdir() if p.name.startswith("fit-"))
    assert total <= limit


def test_the_entry_just_written_stays_and_one_larger_than_the_bound_is_not_kept(cache, monkeypatch):
    a = _store("a", 1e9)
    monkeypatch.setenv("UQDRILL_CACHE_MAX", str(int(1.5 * a.stat().st_size)))
    b = _store("b", 2e9)  # the new one stays, the old one goes
    assert b.exists() and not a.exists()
    assert not _cache.store("test", {"n": "big"}, "t-1", bytes(4000))
    assert not _entry("big").exists() and b.exists()
