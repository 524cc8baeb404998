"""The committed N-D study (pipelines/nd_study.py): surrogates of the shipped N-D database against
300 direct simulations drawn i.i.d. from the joint law of (a1, a5, WOB)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from tolerances import ND_STUDY_DP, ND_STUDY_KS

from uqdrill.space import ParameterSpace
from uqdrill.sweep import SweepDatabase

DATA = Path(__file__).resolve().parents[2] / "data"
REPORT = json.loads((DATA / "nd_accuracy_report.json").read_text())


def _row(design, n):
    return next(r for r in REPORT["surrogates"] if r["design"] == design and r["n_samples"] == n)


def test_the_shipped_design_meets_the_targets():
    row = _row("adaptive", 128)
    assert row["ks_pooled_bit_speed"] <= ND_STUDY_KS
    assert row["abs_dp"] <= ND_STUDY_DP
    # the differences are within the Monte Carlo noise of 300 runs plus the stated error
    noise = REPORT["monte_carlo_noise"]
    assert row["abs_dp"] <= 3 * np.hypot(row["p_stated_error"], noise["p_stick_slip_sd"])
    assert row["ks_pooled_bit_speed"] <= 1.5 * noise["ks_pooled_bit_speed_95"]


def test_boundary_refinement_beats_the_plain_sobol_design_at_equal_cost():
    """Paired: the surrogates at the direct runs' own points (no point-sampling noise)."""
    ad = _row("adaptive", 128)["paired_at_the_direct_points"]
    so = _row("sobol", 128)["paired_at_the_direct_points"]
    assert abs(ad["p_stick_slip_error"]) < abs(so["p_stick_slip_error"])
    assert ad["ks_pooled_bit_speed"] < so["ks_pooled_bit_speed"]
    assert ad["regime_misclassified"] < so["regime_misclassified"]


def test_the_noise_is_a_bootstrap_and_smaller_than_the_formula():
    noise = REPORT["monte_carlo_noise"]
    assert "bootstrap" in noise["method"]
    assert noise["ks_pooled_bit_speed_median"] < noise["ks_formula_0.87_over_sqrt_n"] / 3


def test_the_shipped_database_is_the_one_reported():
    db = SweepDatabase(DATA / "nd_sweep_adaptive.h5", verify=False)
    assert len(db) == 128
    assert db.space == ParameterSpace.from_json(json.dumps(REPORT["space"]))
    assert db.space.names == ("a1", "a5", "wob")


@pytest.mark.parametrize("qoi", ["stick_slip", "mean_bit_speed", "ssi"])
def test_sobol_indices_are_consistent(qoi):
    idx = REPORT["sobol_indices_on_surrogate"][qoi]["indices"]
    assert idx["a1"]["first"] > 0.5  # a1 dominates every QoI of the paper case
    for v in idx.values():
        assert v["total"] >= v["first"] - 2 * v["first_conf"] - 0.01
