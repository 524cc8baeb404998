"""Data audit of data/deviated_study.json (pipelines/deviated_study.py): the bisections hold
their thresholds, the runs agree with the flags, the summary is the data's, and the vertical
row (no wall contact) has the two models within the agreement the torsional tests state."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
import tolerances as tol

DATA = Path(__file__).resolve().parents[2] / "data"


@pytest.fixture(scope="module")
def study():
    return json.loads((DATA / "deviated_study.json").read_text())


def _cases(study):
    s = study["setup"]
    return [f"inc{i:g}_mu{m:g}" for i in s["inclinations_deg"] for m in s["frictions"]]


def test_every_case_is_bisected_and_its_bracket_holds_the_threshold(study):
    for model in ("cosserat", "shortcut"):
        th = study["thresholds"][model]
        assert sorted(th) == sorted(_cases(study))
        for key, c in th.items():
            assert c["bracket_holds_flip"], (model, key)
            lo, hi = c["bracket"]
            assert lo < c["threshold"] < hi
            assert c["threshold"] == pytest.approx(math.sqrt(lo * hi), rel=1e-12)
            by_a1 = {r["a1"]: r["sustained"] for r in c["runs"]}
            assert by_a1[lo] is True and by_a1[hi] is False, (model, key)
            # monotone: every run below the bracket sticks, every one above does not
            assert all(f for a, f in by_a1.items() if a <= lo), (model, key)
            assert not any(f for a, f in by_a1.items() if a >= hi), (model, key)


def test_brackets_are_narrow(study):
    for c in study["thresholds"]["cosserat"].values():
        lo, hi = c["bracket"]
        assert hi / lo - 1.0 <= tol.DEVIATED_COSSERAT_BRACKET_RTOL
    for c in study["thresholds"]["shortcut"].values():
        lo, hi = c["bracket"]
        assert hi / lo - 1.0 <= 3e-3  # 10 steps in log over a factor 16: 0.27 %


def test_the_summary_is_the_data(study):
    s = study["summary"]
    th_c, th_s = study["thresholds"]["cosserat"], study["thresholds"]["shortcut"]
    assert s["thresholds_compared"] == len(th_c)
    for row in s["thresholds"]:
        k = row["case"]
        assert row["relative_difference"] == pytest.approx(
            th_s[k]["threshold"] / th_c[k]["threshold"] - 1.0, rel=1e-12
        )
    within = sum(abs(r["relative_difference"]) <= s["agreement"] for r in s["thresholds"])
    assert s["thresholds_within"] == within


def test_the_vertical_row_agrees(study):
    """0 deg: no wall contact (the soft string's N is 0, the Cosserat runs' contact force 0),
    so the models differ by the torsional tests' agreement only."""
    for key, c in study["thresholds"]["cosserat"].items():
        if c["inclination_deg"] != 0.0:
            continue
        assert study["soft_string"][key]["contact_force"] == 0.0
        assert max(r["mean_wall_contact_force"] for r in c["runs"]) == 0.0
        s = study["thresholds"]["shortcut"][key]
        assert abs(s["threshold"] / c["threshold"] - 1.0) <= tol.DEVIATED_VERTICAL_THRESHOLD_RTOL


def test_the_shortcut_step_error_is_below_the_agreement(study):
    half = study["thresholds"]["shortcut_half_step"]
    assert half
    for key, h in half.items():
        full = study["thresholds"]["shortcut"][key]["threshold"]
        assert abs(h["threshold"] / full - 1.0) <= tol.DEVIATED_SHORTCUT_STEP_RTOL


def test_the_laws_statistics_are_their_runs(study):
    import numpy as np

    assert study["laws"]
    for lc in study["laws"].values():
        for model in ("cosserat", "shortcut"):
            runs = lc[model]
            assert [r["a1"] for r in runs] == pytest.approx(lc["a1"], rel=1e-12)
            for name in ("mean_top_torque", "mean_bit_speed_rpm"):
                v = np.array([r[name] for r in runs if "failed" not in r])
                st = lc[f"{model}_{name}"]
                assert st["mean"]["value"] == pytest.approx(v.mean(), rel=1e-12)
                assert st["q50"]["value"] == pytest.approx(np.median(v), rel=1e-12)
                assert st["q10"]["value"] <= st["q50"]["value"] <= st["q90"]["value"]
                assert st["mean"]["error"] > 0.0
