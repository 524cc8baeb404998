"""The default time-integration numerics against the committed step study.

``data/step_study.json`` (``python pipelines/step_study.py --out data/step_study.json``) holds the
stick-slip thresholds in a1 of four strings (the paper's uniform pipe, the field string and
the field string with 30 and 300 kg m^2 bits), each bisected on direct 100-s runs under several
numerics, among them a converged reference (dt_max 0.0025 s) and today's defaults. These tests
check that the study is of the defaults, that the defaults locate every threshold within the
tolerance, and, by two live runs, that the defaults still give the field string's threshold the
study recorded.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import tolerances as tol

from uqdrill.params import NumericsParams, field_string_parameters
from uqdrill.simulation import simulate

STUDY = Path(__file__).resolve().parents[2] / "data" / "step_study.json"
REFERENCE = "reference (dt_max 0.0025 s, rho_inf 0.6, newton_tol 1e-9)"
DAMPED = "dt_max 0.04 s, rho_inf 0.6 on every component"
NUMERICS_KEYS = ("dt_max", "rho_inf", "rho_inf_lateral", "newton_tol")


@pytest.fixture(scope="module")
def study() -> dict:
    return json.loads(STUDY.read_text())


def _defaults_entry(by_numerics: dict) -> dict:
    defaults = NumericsParams()
    want = {k: getattr(defaults, k) for k in NUMERICS_KEYS}
    hits = [e for e in by_numerics.values() if e["numerics"] == want]
    assert len(hits) == 1, f"the study has no entry for the default numerics {want}"
    return hits[0]


def test_the_study_covers_the_defaults_against_a_converged_reference(study):
    defaults = NumericsParams()
    assert len(study["strings"]) == 4
    for by in study["strings"].values():
        ref = by[REFERENCE]["numerics"]
        assert ref["dt_max"] <= defaults.dt_max / 4
        assert ref["newton_tol"] <= defaults.newton_tol / 10
        entry = _defaults_entry(by)
        for e in (by[REFERENCE], entry):
            lo, hi = e["bracket"]
            assert lo < e["threshold_a1"] < hi
            assert hi - lo <= study["bisection_rtol"] * hi


def test_the_default_numerics_locate_every_studied_threshold(study):
    for name, by in study["strings"].items():
        ref = by[REFERENCE]["threshold_a1"]
        err = _defaults_entry(by)["threshold_a1"] / ref - 1.0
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


def test_the_defaults_still_bracket_the_field_strings_recorded_threshold(study):
    """Two live 100-s runs at the ends of the bracket the study recorded for the defaults:
    stick-slip below, none above. A change of the core or of the defaults that moves the
    field string's threshold out of that 0.2 % bracket fails here."""
    entry = _defaults_entry(study["strings"]["field string"])
    lo, hi = entry["bracket"]
    params = field_string_parameters()
    assert params.numerics.dt_max == NumericsParams().dt_max
    below = simulate(params.with_a1(lo))
    above = simulate(params.with_a1(hi))
    assert below.stick.stick_slip and not above.stick.stick_slip
