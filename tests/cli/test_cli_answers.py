"""Whole answers of the UQ commands kept in the cache (`uqdrill.cli._answers`): a replay is
the same bytes and files as the computation, any changed input, code or option is a miss,
a failed or ``--no-cache`` run keeps nothing, a damaged entry is recomputed, and a replay
imports none of the numerical stack."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import pytest

import uqdrill.cli._answers as answers
import uqdrill.cli._propagate as cli_propagate
from uqdrill import _cache
from uqdrill._data import data_dir
from uqdrill.cli import build_parser, main

DB = str(data_dir() / "paper_sweep.h5")
LAW = "a1=lognormal:mean=3.429e-3,variance=7.9474e-7"


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("UQDRILL_CACHE", str(folder))
    monkeypatch.setitem(_cache._switch, "off", False)  # a --no-cache run switches it off
    return folder


def _words(out, law=LAW):
    return ["propagate", "--db", DB, "--law", law, "--qoi", "ssi", "--json", "--out", str(out)]


def _entries(folder):
    return sorted(folder.glob(f"{_cache.ENTRY_PREFIX}answer-*.pkl")) if folder.is_dir() else []


def _forbid_computing(monkeypatch):
    def refuse(args):
        raise AssertionError("the command ran instead of its kept answer")

    monkeypatch.setattr(cli_propagate, "run", refuse)


def test_a_kept_answer_is_the_same_bytes_and_files(tmp_path, cache, capsys, monkeypatch):
    out = tmp_path / "law.csv"
    assert main(_words(out), answers=True) == 0
    printed, law, mode = capsys.readouterr().out, out.read_bytes(), out.stat().st_mode
    assert json.loads(printed)["qoi"] == "ssi" and law
    assert len(_entries(cache)) == 1
    out.unlink()  # the replay writes the file again
    _forbid_computing(monkeypatch)
    assert main(_words(out), answers=True) == 0
    assert capsys.readouterr().out == printed
    assert out.read_bytes() == law and out.stat().st_mode == mode
    assert [p.name for p in tmp_path.iterdir() if p.name != "cache"] == ["law.csv"]


def test_computed_and_replayed_answers_agree_with_an_uncached_run(tmp_path, cache, capsys):
    """One answer: the command without any cache prints what the kept answer prints."""
    out_a, out_b = tmp_path / "a.csv", tmp_path / "b.csv"
    assert main(_words(out_a), answers=True) == 0
    kept = capsys.readouterr().out
    assert main([*_words(out_b), "--no-cache"]) == 0
    fresh = capsys.readouterr().out
    assert fresh.replace(str(out_b), str(out_a)) == kept
    assert out_a.read_bytes() == out_b.read_bytes()


def test_another_law_code_or_setting_is_a_miss(tmp_path, cache, capsys, monkeypatch):
    out = tmp_path / "law.csv"
    assert main(_words(out), answers=True) == 0
    capsys.readouterr()
    other_law = "a1=lognormal:mean=3.5e-3,variance=7.9474e-7"
    assert main(_words(out, other_law), answers=True) == 0
    assert len(_entries(cache)) == 2
    monkeypatch.setattr(answers, "code_digest", lambda: "other code")
    assert main(_words(out), answers=True) == 0
    assert len(_entries(cache)) == 3
    monkeypatch.setenv("UQDRILL_MEMORY_LIMIT", "8GiB")  # a setting of the environment
    assert main(_words(out), answers=True) == 0
    assert len(_entries(cache)) == 4
    capsys.readouterr()


def test_the_key_holds_the_inputs_content_not_their_time(tmp_path, cache):
    stats = tmp_path / "stats.json"
    stats.write_text('{"statistics": {"mean_top_speed": 10.0}}')
    words = ["calibrate", "--db", DB, "--stats", str(stats), "--prior", "a1=uniform:lo=1e-3,"]
    words[-1] += "hi=8e-3"
    words += ["--out", str(tmp_path / "cal")]
    args = build_parser().parse_args(words)
    key = answers.answer_key(args, words)
    assert key is not None and set(key["inputs"]) == {f"db={DB}", f"stats={stats}"}
    os.utime(stats, (1e9, 1e9))
    assert answers.answer_key(args, words) == key  # another modification time, same content
    stats.write_text('{"statistics": {"mean_top_speed": 10.5}}')
    assert answers.answer_key(args, words) != key
    journal = tmp_path / "db.h5.journal"  # a journal beside a database is part of it
    db = tmp_path / "db.h5"
    db.write_bytes(b"x")
    before = answers.input_hash(db)
    journal.mkdir()
    (journal / "row-1").write_bytes(b"y")
    assert answers.input_hash(db) != before
    before = answers.input_hash(db)
    (tmp_path / "db.h5.map.json").write_text("{}")  # pre-fitted kernels beside it
    assert answers.input_hash(db) != before
    (tmp_path / "db.h5x").write_text("{}")  # another file, not beside this one by name
    (tmp_path / "other.h5.map.json").write_text("{}")
    after = answers.input_hash(db)
    (tmp_path / "db.h5x").write_text("[]")
    assert answers.input_hash(db) == after


def test_an_advice_depends_on_its_default_database(tmp_path):
    words = ["advise", "--record", DB, "--wob", "100kN", "--rpm", "100rpm", "--out", "o"]
    args = build_parser().parse_args(words)
    assert answers.implicit_inputs(args) == [data_dir() / "envelope_sweep.h5"]


def test_a_failed_or_uncached_run_keeps_nothing(tmp_path, cache, capsys, monkeypatch):
    out = tmp_path / "law.csv"
    assert main(_words(out, "a1=lognormal:mean=-1,variance=1"), answers=True) != 0
    assert main([*_words(out), "--no-cache"], answers=True) == 0
    assert _entries(cache) == []
    _cache._switch["off"] = False  # --no-cache switched it off for the process
    assert main(_words(out), answers=True) == 0
    assert len(_entries(cache)) == 1
    capsys.readouterr()
    # --no-cache reads nothing either: the command runs although an answer is kept
    _forbid_computing(monkeypatch)
    with pytest.raises(AssertionError, match="the command ran"):
        main(["--traceback", *_words(out), "--no-cache"], answers=True)


def test_a_damaged_answer_is_recomputed(tmp_path, cache, capsys):
    out = tmp_path / "law.csv"
    assert main(_words(out), answers=True) == 0
    printed, law = capsys.readouterr().out, out.read_bytes()
    (entry,) = _entries(cache)
    data = entry.read_bytes()
    entry.write_bytes(data[:-40] + bytes(40))  # the payload no longer matches its checksum
    with pytest.warns(_cache.CacheWarning, match="damaged"):
        assert main(_words(out), answers=True) == 0
    assert capsys.readouterr().out == printed and out.read_bytes() == law
    (again,) = _entries(cache)  # recomputed and kept again: the same answer
    assert _cache._decode(again.read_bytes())[1] == _cache._decode(data)[1]


def test_calls_from_python_compute_unless_asked(tmp_path, cache, capsys):
    assert main(_words(tmp_path / "law.csv")) == 0
    assert _entries(cache) == []
    capsys.readouterr()


def test_a_replay_imports_none_of_the_numerical_stack(tmp_path, cache):
    out = tmp_path / "law.csv"
    script = textwrap.dedent(
        """
        import io, json, sys
        from contextlib import redirect_stdout
        from uqdrill.cli import main
        with redirect_stdout(io.StringIO()):
            code = main(json.loads(sys.argv[1]), answers=True)
        heavy = ("numpy", "scipy", "sklearn", "chaospy", "h5py", "SALib", "pint", "matplotlib")
        print(json.dumps([code, [m for m in heavy if m in sys.modules]]))
        """
    )
    env_words = json.dumps(_words(out))
    first = subprocess.run([sys.executable, "-c", script, env_words], capture_output=True)
    assert first.returncode == 0, first.stderr
    assert json.loads(first.stdout)[0] == 0
    second = subprocess.run([sys.executable, "-c", script, env_words], capture_output=True)
    assert second.returncode == 0, second.stderr
    assert json.loads(second.stdout) == [0, []]


def test_two_processes_keeping_the_same_answer_at_once(tmp_path, cache):
    """Both compute and keep it (atomic renames: the last wins); a third replays it."""
    words = _words(tmp_path / "law.csv")
    cmd = [sys.executable, "-m", "uqdrill.cli", *words]
    runs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE) for _ in "ab"]
    outs = [p.communicate() for p in runs]
    assert [p.returncode for p in runs] == [0, 0], [e for _, e in outs]
    assert outs[0][0] == outs[1][0]
    (entry,) = _entries(cache)
    assert not list(cache.glob("*.tmp"))  # no temporary file left behind
    third = subprocess.run(cmd, capture_output=True)
    assert third.returncode == 0 and third.stdout == outs[0][0]
    assert _entries(cache) == [entry]


def test_library_versions_are_what_importlib_metadata_says():
    from importlib import metadata

    for name, version in answers.library_versions().items():
        try:
            expected = metadata.version(name)
        except metadata.PackageNotFoundError:
            expected = "absent"
        assert version == expected, name
