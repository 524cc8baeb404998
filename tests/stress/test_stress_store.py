"""CI-sized run of ``bench/stress_store.py``: 30 SIGKILLs of a stand-in sweep at random instants,
each followed by a resume; nothing committed may be lost or wrong, every file must resume."""

from __future__ import annotations

import runpy
from pathlib import Path

import pytest

SCRIPT = Path(__file__).resolve().parents[2] / "bench" / "stress_store.py"


@pytest.mark.slow
def test_thirty_kills_lose_nothing_committed(tmp_path, monkeypatch):
    monkeypatch.syspath_prepend(str(SCRIPT.parent))  # as `python bench/stress_store.py` does
    main = runpy.run_path(str(SCRIPT), run_name="stress_store")["main"]
    stats = main(
        ["--kills", "30", "--points", "24", "--seed", "1", "--out", str(tmp_path / "s.json")]
    )
    assert stats["kills"] >= 30
    for key in (
        "lost",
        "silently_wrong",
        "unreadable_after_kill",
        "recovery_warnings",
        "resume_failures",
        "final_mismatches",
        "leftover_processes",
    ):
        assert stats[key] == 0, (key, stats)
    assert stats["samples_seen_after_kills"] > 0  # the checks had something to check
    assert stats["kills_on_process_pool"] > 0
    assert stats["ok"]
