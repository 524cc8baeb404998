"""The default numerics still give the field string's threshold the step study recorded.

``data/step_study.json`` (``python pipelines/step_study.py --out data/step_study.json``) holds the
stick-slip thresholds in a1 of four strings bisected under several numerics, among them the
defaults; ``tests/audit/test_audit_step_study.py`` audits the file itself. Here two live runs
at the ends of the field string's recorded bracket check that the current core and defaults
still put the threshold inside it.
"""

from __future__ import annotations

import pytest
from _step_study import defaults_entry, load_study

from uqdrill.params import NumericsParams, field_string_parameters
from uqdrill.simulation import simulate


@pytest.fixture(scope="module")
def study() -> dict:
    return load_study()


@pytest.mark.slow
def test_the_defaults_still_bracket_the_field_strings_recorded_threshold(study):
    """Two live 100-s runs at the ends of the bracket the study recorded for the defaults:
    stick-slip below, none above. A change of the core or of the defaults that moves the
    field string's threshold out of that 0.2 % bracket fails here."""
    entry = defaults_entry(study["strings"]["field string"])
    lo, hi = entry["bracket"]
    params = field_string_parameters()
    assert params.numerics.dt_max == NumericsParams().dt_max
    below = simulate(params.with_a1(lo))
    above = simulate(params.with_a1(hi))
    assert below.stick.stick_slip and not above.stick.stick_slip
