"""Tests of the torque-reversal flag of the Tucker–Wang law (negative TOB at low speed)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uqdrill.params import allow_implausible, paper_parameters
from uqdrill.simulation import torque_reversal, torque_reversal_onset, tucker_wang_torque
from uqdrill.simulation._tucker_wang import torque_reversal_speeds

P = paper_parameters()
OMEGA = P.top_drive.omega_target


def _grid_negative_speeds(params, a1):
    """Bit speeds of a dense grid on (0, omega_target] where the law's torque is < 0."""
    w = np.geomspace(1e-6, params.top_drive.omega_target, 400_001)
    tob = tucker_wang_torque(w, params.bit_torque.wob, params.bit_torque, a1=a1)
    return w[tob < 0.0]


def test_paper_law_has_no_reversal_at_its_own_a1():
    assert torque_reversal(P) is False
    assert torque_reversal_speeds(P) is None


@pytest.mark.slow
def test_onset_of_paper_law_matches_a_grid_search():
    onset = torque_reversal_onset(P)
    # bisection of "the grid has a negative torque" in a1: independent of the closed form
    lo, hi = P.bit_torque.a2 * P.bit_torque.wob, 0.05
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if _grid_negative_speeds(P, mid).size else (mid, hi)
    assert onset == pytest.approx(hi, rel=1e-5)
    assert 6.9e-3 < onset < 6.95e-3
    assert not torque_reversal(P, a1=onset * (1 - 1e-9))
    assert torque_reversal(P, a1=onset * (1 + 1e-9))


@pytest.mark.parametrize("a1", [7e-3, 8e-3, 1.1e-2, 2e-2])
def test_speeds_bracket_the_grid(a1):
    low, high = torque_reversal_speeds(P, a1=a1)
    negative = _grid_negative_speeds(P, a1)
    assert negative.size > 0
    assert negative.min() == pytest.approx(low, rel=1e-4)
    assert negative.max() == pytest.approx(high, rel=1e-4)
    assert 0.0 < low < high <= OMEGA
    law = P.bit_torque
    assert tucker_wang_torque(math.sqrt(low * high), law.wob, law, a1=a1) < 0.0
    assert tucker_wang_torque(0.5 * low, law.wob, law, a1=a1) > 0.0


def test_reversal_up_to_the_target_speed_is_clipped():
    # at a1 = 0.02 the torque is negative at the target speed itself
    law = P.bit_torque
    assert tucker_wang_torque(OMEGA, law.wob, law, a1=0.02) < 0.0
    assert torque_reversal_speeds(P, a1=0.02)[1] == OMEGA


def test_no_reversal_while_stribeck_term_is_positive():
    flat = P.bit_torque.a2 * P.bit_torque.wob
    assert torque_reversal_speeds(P, a1=0.999 * flat) is None
    assert torque_reversal_speeds(P, a1=0.0) is None


def test_rejects_a_section_instead_of_the_whole_set():
    with pytest.raises(TypeError, match="DrillStringParams"):
        torque_reversal(P.bit_torque)


@settings(max_examples=40, deadline=None)
@given(
    a1=st.floats(min_value=0.0, max_value=0.05),
    a3_scale=st.floats(min_value=0.0, max_value=3.0),
    a5_scale=st.floats(min_value=0.0, max_value=3.0),
    wob=st.floats(min_value=2e4, max_value=3e5),
)
def test_flag_and_onset_agree_with_the_grid(a1, a3_scale, a5_scale, wob):
    law = P.bit_torque
    with allow_implausible():  # the flag must hold for any law, drilling or not
        params = P.replace(
            bit_torque={"a3": law.a3 * a3_scale, "a5": law.a5 * a5_scale, "wob": wob, "a1": a1}
        )
    negative = _grid_negative_speeds(params, a1)
    onset = torque_reversal_onset(params)
    speeds = torque_reversal_speeds(params)
    if abs(a1 - onset) > 1e-6 * onset:  # away from the tangency the grid is conclusive
        assert torque_reversal(params) == bool(negative.size) == (a1 > onset)
    if speeds is not None and negative.size > 10:
        assert negative.min() == pytest.approx(speeds[0], rel=1e-3, abs=1e-5)
        assert negative.max() == pytest.approx(speeds[1], rel=1e-3)
