"""`reproduce` writes a self-contained report that checks each of the paper's statements."""

from __future__ import annotations

import numpy as np
import pytest

from uqdrill.cli import main as cli_main
from uqdrill.report import STUDIES, reproduce
from uqdrill.uq import SyntheticSweep

STATEMENT_IDS = (
    "nominal_stick_slip",
    "stribeck_off",
    "distribution_type",
    "variance_100rpm",
    "variance_stick_duration",
)


@pytest.fixture(scope="module")
def summary(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    db = SyntheticSweep(np.linspace(1.0e-3, 9.0e-3, 50))
    return reproduce(out, db, small=True, accuracy_report=out / "missing.json")


def test_report_written(summary):
    text = summary.report_path.read_text()
    assert summary.report_path.name == "report.md"
    for s in summary.statements:
        assert s["statement"] in text
        assert s["verdict"] in {"agrees", "partly", "disagrees"}
        if s["verdict"] != "agrees":
            assert "Our model disagrees with the paper here, because" in s["disagreement"]
    assert [s["id"] for s in summary.statements] == list(STATEMENT_IDS)
    assert "not the paper's sweep" in text  # a synthetic reader is flagged
    assert "Not available" in text  # the missing accuracy report is said, not hidden


def test_figures_next_to_report(summary):
    text = summary.report_path.read_text()
    for name in STUDIES:
        for fig in summary.results[name]["figures"]:
            assert (summary.out_dir / fig).exists()
            assert f"]({fig})" in text


def test_summary_table(summary):
    laws = [row["law"] for row in summary.table]
    assert any(law.startswith("uniform") for law in laws)
    assert any(law.startswith("gamma") for law in laws)
    for row in summary.table:
        assert 0.0 <= row["p_stick_slip"] <= 1.0
        assert row["mass_outside"] >= 0.0
        assert row["modes_rpm"]
    text = summary.format_table()
    assert "mass outside sweep" in text and "P(stick-slip)" in text


def test_missing_database_is_clear(tmp_path, capsys):
    code = cli_main(["reproduce", "--out", str(tmp_path), "--db", str(tmp_path / "none.h5")])
    assert code == 2
    assert "no sweep database" in capsys.readouterr().err
