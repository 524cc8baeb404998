"""Data audit of the committed bisection of the strings' stick-slip thresholds
(pipelines/field_string_threshold.py): against the shipped sweep, and as the model-sensitivity
study reports it."""

from __future__ import annotations

import json
from pathlib import Path

from uqdrill.studies.model_sensitivity import _thresholds

DATA = Path(__file__).resolve().parents[2] / "data"


def test_uniform_threshold_agrees_with_the_shipped_sweep():
    from uqdrill.sweep import SweepDatabase
    from uqdrill.sweep._threshold import located_threshold

    data = json.loads((DATA / "field_string_threshold.json").read_text())
    uniform = data["paper uniform pipe"]
    db = SweepDatabase(DATA / "paper_sweep.h5")
    thr = located_threshold(db.a1, db.derived("stick_slip"))
    lo, hi = uniform["bracket"]
    # direct bisection and the sweep's located threshold bracket the same edge
    assert thr.lower <= hi and lo <= thr.upper


def test_the_field_string_sticks_up_to_a_higher_a1():
    t = _thresholds()
    field = next(v for k, v in t.items() if k.startswith("field string"))
    uniform = t["paper uniform pipe"]
    assert field["threshold_a1"] > 1.3 * uniform["threshold_a1"]
    assert field["bracket"][1] - field["bracket"][0] < 2e-3 * field["threshold_a1"]
