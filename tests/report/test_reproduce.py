"""`reproduce` writes a self-contained report that checks each of the paper's statements:
report.md with its figures, and report.html, opened in headless Chromium."""

from __future__ import annotations

import html
import os
import re

import numpy as np
import pytest
from _browser import blank_fraction, check_page, chromium
from _figure_rules import problems_of, record_figures

from uqdrill.cli import main as cli_main
from uqdrill.report import reproduce
from uqdrill.studies import STUDIES
from uqdrill.uq import SyntheticSweep

STATEMENT_IDS = (
    "nominal_stick_slip",
    "stribeck_off",
    "distribution_type",
    "variance_100rpm",
    "variance_stick_duration",
)


def _n_figures(summary) -> int:
    """Every figure the report shows: the studies' and each section's."""
    n = sum(len(summary.results[name]["figures"]) for name in STUDIES)
    for section in (summary.beyond, summary.calibration, summary.advice):
        n += len(section.get("figures", []))
    return (
        n
        + len(summary.deviated.get("figures", []))
        + len(summary.deviated.get("study_figures", []))
    )


@pytest.fixture(scope="module")
def drawn(tmp_path_factory):
    """The report, and every matplotlib figure it saved (with its path)."""
    out = tmp_path_factory.mktemp("reproduce")
    db = SyntheticSweep(np.linspace(1.0e-3, 9.0e-3, 50))
    with record_figures() as saved:
        summary = reproduce(out, db, small=True, accuracy_report=out / "missing.json")
    return summary, saved


@pytest.fixture(scope="module")
def summary(drawn):
    return drawn[0]


@pytest.mark.slow
def test_every_figure_of_the_report_keeps_the_rules(drawn):
    """Each axis labelled, units in brackets, no internal names, colour-blind-safe colour maps
    (tests/_figure_rules.py), for every figure the report drew."""
    summary, saved = drawn
    shown = {p.name for p, _ in saved}
    n_figures = _n_figures(summary)
    assert len(shown) >= n_figures > 0
    assert problems_of(saved) == {}


@pytest.mark.slow
def test_the_report_has_the_deviated_well_sections(summary):
    """The J-well database's map, safe edge and Sobol indices, and the shortcut study."""
    dev = summary.deviated
    assert dev["available"], dev.get("message")
    assert set(dev["figures"]) == {"jwell_map.png", "jwell_sobol.png"}
    assert len(dev["study_figures"]) >= 3
    text = summary.report_path.read_text()
    assert "Deviated wells: stick-slip risk in a J well" in text
    assert "Where 3-D matters" in text
    for fig in dev["figures"] + dev["study_figures"]:
        assert (summary.out_dir / fig).is_file() and f"]({fig})" in text
    assert "bit-rock friction a1" in text  # the drivers' sentence


@pytest.mark.slow
def test_the_report_advises_on_the_shipped_twin_record(summary):
    """The advise section: the sentence, its maps, the page, the shipped twin experiments."""
    a = summary.advice
    assert a["available"] and a["sentence"].startswith("at 100 kN / 100 rpm: ")
    assert (summary.out_dir / "advise" / "advice.html").is_file()
    text = summary.report_path.read_text()
    assert "From a rig record to a setpoint" in text and a["sentence"] in text
    assert "advised setpoints truly free of sustained stick-slip" in text
    lo, hi = a["posterior"]["a1"]["ci90"]
    assert lo <= 2e-3 <= hi  # the record's hidden friction


@pytest.mark.slow
def test_report_has_a_table_of_contents_of_its_sections(summary):
    text = summary.report_path.read_text()
    sections = re.findall(r"^## (.+)$", text, re.M)
    assert "Beyond the paper: stochastic stability map" in sections
    contents = text.split("**Contents**", 1)[1].split("\n## ", 1)[0]
    for section in sections:
        assert f"[{section.replace('**', '')}](#" in contents, section
    page = summary.html_path.read_text(encoding="utf-8")
    anchors = re.findall(r'<nav id="contents">.*?</nav>', page, re.S)[0]
    for href in re.findall(r'href="#([^"]+)"', anchors):
        assert f'id="{href}"' in page, href


@pytest.mark.slow
def test_summary_probabilities_carry_their_errors_and_no_placeholder_is_empty(summary):
    text = summary.report_path.read_text()
    rows = [line for line in text.splitlines() if line.startswith("| uniform")]
    assert rows and " ± " in rows[0]  # P(stick-slip) ± its standard error
    for row in summary.table:
        assert row["p_stick_slip_error"] is not None and 0 <= row["p_stick_slip_error"] < 0.1
    assert "sweep flags" not in text  # not a study: no heading with nothing under it
    assert "Largest safe WOB at each speed" in text
    assert " m/s" not in text.replace("mm/s", "")  # a1 in one unit, mm/s


@pytest.mark.slow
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
    nominal = summary.statements[0]["evidence"]
    assert "bracketed by the samples [" in nominal and "located threshold a1* = " in nominal


@pytest.mark.slow
def test_figures_next_to_report(summary):
    text = summary.report_path.read_text()
    for name in STUDIES:
        for fig in summary.results[name]["figures"]:
            assert (summary.out_dir / fig).exists()
            assert f"]({fig})" in text


@pytest.mark.slow
def test_calibration_section_from_the_shipped_twins(summary):
    text = summary.report_path.read_text()
    assert "calibrating the friction law on surface records" in text
    cal = summary.calibration
    assert cal["available"] and "calibration_coverage.png" in cal["figures"]
    for fig in cal["figures"]:
        assert (summary.out_dir / fig).stat().st_size > 1000 and f"]({fig})" in text
    one = cal["one_d"]
    assert 0.8 <= one["coverage_90"] <= 1.0 and one["n_twins"] >= 20
    assert f"{one['coverage_90']:.0%} of {one['n_twins']} twins" in text
    assert summary.wall_times["calibration (shipped twins)"] < 10.0
    if "nd" in cal:
        for p, q in cal["nd"]["cases"]["nominal"]["per_parameter"].items():
            assert 0.8 <= q["coverage_90"] <= 1.0, p


@pytest.mark.slow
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


@pytest.mark.slow
def test_html_report_is_self_contained(summary):
    page = summary.html_path.read_text(encoding="utf-8")
    assert summary.html_path.name == "report.html"
    # everything but the table of contents' in-page anchors (which fetch nothing)
    sources = [s for s in re.findall(r'(?:src|href)="([^"]*)"', page) if not s.startswith("#")]
    n_figures = _n_figures(summary)
    assert len(sources) == n_figures > 0
    assert all(s.startswith("data:image/png;base64,") for s in sources), "nothing fetched"
    for s in summary.statements:
        assert html.escape(s["statement"]) in page
    assert "<table>" in page and "P(stick-slip)" in page
    assert "<script" not in page


def _require_browser():
    if chromium() is None:
        if os.environ.get("UQDRILL_REQUIRE_BROWSER"):
            pytest.fail("no chromium on PATH (.ci/run installs it)")
        pytest.skip("no chromium on PATH (.ci/run installs it)")


@pytest.mark.slow
def test_html_report_renders_in_a_browser(summary, tmp_path):
    _require_browser()
    check = check_page(summary.html_path, tmp_path)
    n_figures = _n_figures(summary)
    assert len(check.images) == n_figures
    for img in check.images:
        assert img["complete"] and img["width"] > 100 and img["height"] > 100, img
    # the table of contents: every section linked, every link lands on its heading
    sections = re.findall(r"^## (.+)$", summary.report_path.read_text(), re.M)
    assert len([t for t in check.toc if t["href"].startswith("#")]) >= len(sections) > 3
    assert all(t["target"] for t in check.toc), [t for t in check.toc if not t["target"]]
    assert check.errors == []
    assert check.console == []
    assert blank_fraction(check.screenshot) < 0.97, "the screenshot is (nearly) blank"


def test_browser_check_sees_a_broken_page(tmp_path):
    """The check itself can fail: a broken image and a console error are reported."""
    _require_browser()
    page = tmp_path / "broken.html"
    page.write_text(
        "<!DOCTYPE html><html><head><title>x</title></head><body>"
        '<img alt="broken" src="data:image/png;base64,AAAA">'
        '<img alt="missing" src="nowhere.png">'
        '<script>console.error("boom")</script></body></html>'
    )
    check = check_page(page, tmp_path / "work", height=400)
    assert [img["width"] for img in check.images] == [0, 0]
    assert any("boom" in e for e in check.errors)
    assert any("nowhere.png" in e for e in check.errors)
    assert blank_fraction(check.screenshot) > 0.97  # nothing but the white page
