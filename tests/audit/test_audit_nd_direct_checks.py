"""The committed direct-simulation checks of the N-D study (pipelines/nd_study.py): the Saltelli
design run on the solver (data/nd_sobol_direct.json) and the stick-duration law of the shipped
database against the 300 direct runs (data/nd_accuracy_report.json)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest
from tolerances import ND_DURATION_STUDY_KS, ND_ERROR_BAND_FACTOR

ROOT = Path(__file__).resolve().parents[2]
SOBOL = json.loads((ROOT / "data" / "nd_sobol_direct.json").read_text())
REPORT = json.loads((ROOT / "data" / "nd_accuracy_report.json").read_text())


@pytest.fixture(scope="module")
def study():
    sys.path.insert(0, str(ROOT / "pipelines"))
    try:
        import nd_study
    finally:
        sys.path.remove(str(ROOT / "pipelines"))
    return nd_study


def test_the_runs_are_the_saltelli_design_in_order(study):
    n, names = SOBOL["base_n"], SOBOL["names"]
    assert SOBOL["n_runs"] == len(SOBOL["runs"]) == n * (len(names) + 2)
    _, x = study.saltelli_points(n)
    pts = np.array([r["point"] for r in SOBOL["runs"]])
    np.testing.assert_allclose(pts, x, rtol=1e-12)
    flags = np.array([r["stick_slip"] for r in SOBOL["runs"]])
    assert set(np.unique(flags)) <= {0.0, 1.0} and 0.2 < flags.mean() < 0.8


@pytest.mark.parametrize("qoi", ["stick_slip", "sustained_stick_slip", "ssi", "mean_bit_speed"])
def test_the_direct_indices_follow_from_the_stored_runs(study, qoi):
    y = np.array([r[qoi] for r in SOBOL["runs"]])
    again = study._salib(y)
    stored = SOBOL["comparison"]["indices"][qoi]["direct"]
    for name in SOBOL["names"]:
        for key in ("first", "total", "first_conf", "total_conf"):
            assert again[name][key] == pytest.approx(stored[name][key], abs=1e-12)


def test_the_surrogate_indices_agree_with_the_direct_ones():
    comp = SOBOL["comparison"]
    counts = comp["agreeing_indices_of_6"]["agreement_mean_function_same_design"]
    assert all(c == 6 for c in counts.values())
    for q, entry in comp["indices"].items():
        for key, ok in entry["agreement_mean_function_same_design"].items():
            name, kind = key.split(".")
            d = (
                entry["direct"][name][kind]
                - entry["surrogate_mean_function_same_design"][name][kind]
            )
            assert ok["agree"] == (abs(d) <= ok["half_width"]), (q, key)


def test_the_stick_duration_law_is_near_the_direct_runs_noise_and_says_how_sure_it_is():
    from uqdrill.uq._durations_nd import RESOLVED_KS

    dur = REPORT["stick_durations"]
    assert dur["ks_whole_law"] <= ND_DURATION_STUDY_KS
    assert dur["ks_whole_law"] <= 1.1 * dur["direct_ks_noise_95"]
    assert dur["ks_whole_law"] < 0.6 * dur["previous_method"]["ks_whole_law"]
    own = dur["self_reported"]
    # the stated error covers the surrogate's own error (paired: without the runs' noise)
    assert dur["ks_whole_law_paired_at_the_direct_points"] <= ND_ERROR_BAND_FACTOR * own["ks_error"]
    assert own["resolved"] == (own["ks_error"] <= RESOLVED_KS)
    dp = dur["surrogate_p_no_stick_phase"] - dur["direct_p_no_stick_phase"]
    assert abs(dp) <= 3 * dur["p_no_stick_phase_bootstrap_sd"]
    total = sum(c["surrogate_probability"] for c in dur["classes"])
    assert total + dur["surrogate_p_no_stick_phase"] == pytest.approx(1.0, abs=1e-9)
