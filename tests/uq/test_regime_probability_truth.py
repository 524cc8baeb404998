"""P(sustained stick-slip) at a point against the truth: the law's CDF at the bisected a1
threshold (``data/thresholds_bisected.json``, eleven operating points of the envelope
database, each threshold bracketed to 0.5 % by direct simulations)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from tolerances import THRESHOLD_TRUTH_BIAS, THRESHOLD_TRUTH_RMS, THRESHOLD_TRUTH_SIGMAS

from uqdrill.sweep import SweepDatabase
from uqdrill.uq import PAPER_MEAN, PAPER_VARIANCE, JointLaw, lognormal_from_moments, propagate

DATA = Path(__file__).resolve().parents[2] / "data"


@pytest.fixture(scope="module")
def answers():
    truth = json.loads((DATA / "thresholds_bisected.json").read_text())
    db = SweepDatabase(DATA / "envelope_sweep.h5")
    law = JointLaw({"a1": lognormal_from_moments(PAPER_MEAN, PAPER_VARIANCE)})
    out = []
    for point in truth["points"]:
        if point["status"] != "ok":
            continue
        at = {"wob": point["wob_N"], "omega_target": point["omega_rad_s"]}
        p = propagate(db, law, "sustained_stick_slip", design_point=at)
        out.append((point, p.info["probability"], p.info["probability_error"]))
    return out


@pytest.mark.slow
def test_at_least_six_operating_points_across_the_envelope(answers):
    wob = {point["wob_kN"] for point, _, _ in answers}
    rpm = {point["rpm"] for point, _, _ in answers}
    assert len(answers) >= 6 and min(wob) <= 80 and max(wob) >= 120
    assert min(rpm) <= 80 and max(rpm) >= 140


@pytest.mark.slow
def test_every_point_is_within_its_stated_error(answers):
    for point, p, err in answers:
        exact = point["p_sustained"]
        assert abs(p - exact) <= THRESHOLD_TRUTH_SIGMAS * err + 0.005, (point["wob_kN"], p, exact)


@pytest.mark.slow
def test_the_probability_is_unbiased_and_close_overall(answers):
    errors = np.array([p - point["p_sustained"] for point, p, _ in answers])
    assert abs(errors.mean()) <= THRESHOLD_TRUTH_BIAS
    assert np.sqrt(np.mean(errors**2)) <= THRESHOLD_TRUTH_RMS
