"""Data audit of the committed step study (``data/step_study.json``).

``python pipelines/step_study.py --out data/step_study.json`` bisected the stick-slip thresholds
in a1 of four strings (the paper's uniform pipe, the field string and the field string with 30
and 300 kg m^2 bits) on direct 100-s runs under several numerics, among them a converged
reference (dt_max 0.0025 s) and the defaults. These tests re-read the file: the study is of
the defaults, the defaults locate every threshold within the tolerance, and the same steps
with more numerical damping lose the light bits. The live check that the defaults still give
the field string's recorded threshold is ``tests/simulation/test_step_study.py``.
"""

from __future__ import annotations

import pytest
import tolerances as tol
from _step_study import defaults_entry, load_study

from uqdrill.params import NumericsParams

REFERENCE = "reference (dt_max 0.0025 s, rho_inf 0.6, newton_tol 1e-9)"
DAMPED = "dt_max 0.04 s, rho_inf 0.6 on every component"


@pytest.fixture(scope="module")
def study() -> dict:
    return load_study()


def test_the_study_covers_the_defaults_against_a_converged_reference(study):
    defaults = NumericsParams()
    assert len(study["strings"]) == 4
    for by in study["strings"].values():
        ref = by[REFERENCE]["numerics"]
        assert ref["dt_max"] <= defaults.dt_max / 4
        assert ref["newton_tol"] <= defaults.newton_tol / 10
        entry = defaults_entry(by)
        for e in (by[REFERENCE], entry):
            lo, hi = e["bracket"]
            assert lo < e["threshold_a1"] < hi
            assert hi - lo <= study["bisection_rtol"] * hi


def test_the_default_numerics_locate_every_studied_threshold(study):
    for name, by in study["strings"].items():
        ref = by[REFERENCE]["threshold_a1"]
        err = defaults_entry(by)["threshold_a1"] / ref - 1.0
        rtol = (
            tol.STEP_STUDY_PAPER_THRESHOLD_RTOL
            if name == "paper uniform pipe"
            else tol.STEP_STUDY_THRESHOLD_RTOL
        )
        assert abs(err) <= rtol, f"{name}: threshold {err:+.2%} from the converged run"


def test_the_same_steps_with_more_numerical_damping_lose_the_light_bits(study):
    """Why the default rho_inf (axial and torsional components) is 0.9: at large steps,
    rho_inf 0.6 on every component moves the thresholds of the light bits by more than twice
    the tolerance, and leaves the heavy ones alone."""
    strings = study["strings"]
    for name in ("field string", "field string, 30 kg m^2 bit"):
        by = strings[name]
        err = by[DAMPED]["threshold_a1"] / by[REFERENCE]["threshold_a1"] - 1.0
        assert err < -2 * tol.STEP_STUDY_THRESHOLD_RTOL
    for name in ("paper uniform pipe", "field string, 300 kg m^2 bit"):
        by = strings[name]
        err = by[DAMPED]["threshold_a1"] / by[REFERENCE]["threshold_a1"] - 1.0
        assert abs(err) <= tol.STEP_STUDY_PAPER_THRESHOLD_RTOL
