"""The report's deviated-well study section (uqdrill/report/_deviated_study.py) on the
committed data/deviated_study.json: its figures keep the house rules and its sentences carry
the study's numbers."""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import numpy as np
import pytest
import tolerances as tol

sys.path.insert(0, str(Path(__file__).parents[1]))
from _figure_rules import problems_of, record_figures  # noqa: E402

from uqdrill.report._deviated_study import DEVIATED_STUDY, deviated_study_blocks  # noqa: E402

DATA = Path(__file__).parents[2] / "data"


@pytest.fixture(scope="module")
def section(tmp_path_factory):
    out = tmp_path_factory.mktemp("deviated_study")
    with record_figures() as saved:
        blocks, figures = deviated_study_blocks(DATA, out)
    return blocks, figures, saved, out


@pytest.mark.slow
def test_figures_keep_the_rules_and_exist(section):
    blocks, figures, saved, tmp_path = section
    assert set(figures) == {
        "deviated_thresholds.png",
        "deviated_threshold_difference.png",
        "deviated_laws.png",
        "deviated_contact.png",
    }
    assert problems_of(saved) == {}
    for fig in figures:
        assert (tmp_path / fig).stat().st_size > 10_000
    shown = [b[1] for b in blocks if b[0] == "figure"]
    assert sorted(shown) == sorted(figures)


@pytest.mark.slow
def test_sentences_carry_the_numbers(section):
    blocks = section[0]
    data = json.loads((DATA / DEVIATED_STUDY).read_text())
    text = " ".join(b[1] for b in blocks if b[0] == "p")
    th_c, th_s = data["thresholds"]["cosserat"], data["thresholds"]["shortcut"]
    diffs = {
        k: th_s[k]["threshold"] / c["threshold"] - 1.0
        for k, c in th_c.items()
        if c["threshold"] is not None and th_s[k]["threshold"] is not None
    }
    agreement = data["summary"]["agreement"]
    within = sum(abs(d) <= agreement for d in diffs.values())
    assert f"within {100 * agreement:g} % of the Cosserat model in {within} of {len(diffs)}" in text
    for k, d in diffs.items():
        if abs(d) > agreement:  # every miss is named with its difference
            inc, mu = re.fullmatch(r"inc([\d.]+)_mu([\d.]+)", k).groups()
            assert f"{float(inc):g}° / {float(mu):g} ({100 * d:+.1f} %)" in text
    # the threshold table holds every case's numbers
    table = next(b for b in blocks if b[0] == "table" and "Cosserat threshold [mm/s]" in b[1])
    assert len(table[2]) == len(diffs)
    for row in table[2]:
        key = f"inc{row[0]}_mu{row[1]}"
        assert row[2] == f"{1e3 * th_c[key]['threshold']:.3f}"
        assert row[4] == f"{1e3 * th_s[key]['threshold']:.3f}"
    # the laws: the mean surface torque's differences
    for lc in data["laws"].values():
        d = (
            lc["shortcut_mean_top_torque"]["mean"]["value"]
            / lc["cosserat_mean_top_torque"]["mean"]["value"]
            - 1.0
        )
        assert f"{lc['inclination_deg']:g}° / {lc['wall_friction']:g} ({100 * d:+.1f} %)" in text
    # the torque difference explained by the Cosserat runs' own contact force
    gaps = []
    for key, lc in data["laws"].items():
        soft = data["soft_string"][key]
        if soft["contact_force"] == 0.0:
            continue
        c = np.mean([r["mean_wall_contact_force"] for r in lc["cosserat"]]) / soft["contact_force"]
        t_c = lc["cosserat_mean_top_torque"]["mean"]["value"]
        t_s = lc["shortcut_mean_top_torque"]["mean"]["value"]
        gaps.append(abs((t_s / t_c - 1.0) - soft["wall_torque"] * (1.0 - c) / t_c))
    assert f"to {100 * max(gaps):.2f} percentage points" in text
    assert max(gaps) <= tol.DEVIATED_TORQUE_EXPLAINED  # the redistribution explains it
    assert "Why." in text and "sqrt(1 + mu²)" in text


def test_a_missing_file_leaves_the_section_out(tmp_path):
    blocks, figures = deviated_study_blocks(tmp_path, tmp_path / "out")
    assert figures == [] and blocks[-1][0] == "p" and "Left out" in blocks[-1][1]
