"""Data audit of the benchmark results: every committed result file carries its provenance,
and bench/README.md's figures table is the one ``python bench/table.py`` makes from them."""

from __future__ import annotations

import json
import runpy
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[2] / "bench"
PROVENANCE_KEYS = {"git_commit", "date", "command"}


@pytest.fixture
def bench_scripts(monkeypatch):
    monkeypatch.syspath_prepend(str(BENCH))  # as `python bench/table.py` does


def test_every_result_file_is_a_benchmark_with_its_provenance(bench_scripts):
    benchmarks = runpy.run_path(str(BENCH / "run.py"), run_name="run")["BENCHMARKS"]
    files = {p.name for p in BENCH.glob("results_*.json")}
    written = {f"results_{name}.json" for name in benchmarks}
    assert files == written, "each result file is written by one benchmark of bench/run.py"
    for name in files:
        prov = json.loads((BENCH / name).read_text())["provenance"]
        assert PROVENANCE_KEYS <= prov.keys(), name
        assert len(prov["git_commit"]) == 40, name


def test_the_readme_table_is_generated_from_the_result_files(bench_scripts):
    table = runpy.run_path(str(BENCH / "table.py"), run_name="table")
    text = table["README"].read_text()
    assert table["updated"](text) == text, "bench/README.md is out of date: python bench/table.py"
