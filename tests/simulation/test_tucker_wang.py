"""Tests of the NumPy reference of the Tucker–Wang bit-torque law (paper eq. 9)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import tolerances as tol
from hypothesis import given, settings
from hypothesis import strategies as st

from uqdrill.params import BitTorqueParams
from uqdrill.simulation._tucker_wang import rate_of_penetration, tucker_wang_torque

P = BitTorqueParams()
WOB = 1.0e5
RPM = 2.0 * math.pi / 60.0
A1_FLAT = P.a2 * WOB  # a1 at which the Stribeck term vanishes (5.672e-3 m/s)


def test_nominal_torque_hand_value():
    # hand value 4594 N m (to 0.1 %); exact evaluation gives 4592.13 N m
    assert float(tucker_wang_torque(100 * RPM, WOB, P)) == pytest.approx(4594.0, rel=1e-3)


def test_zero_speed():
    assert float(tucker_wang_torque(0.0, WOB, P)) == 0.0
    assert float(rate_of_penetration(0.0, WOB, P)) == 0.0


@settings(max_examples=200, deadline=None)
@given(
    omega=st.floats(min_value=-1e3, max_value=1e3),
    force=st.floats(min_value=0.0, max_value=1e6),
    a1=st.floats(min_value=0.0, max_value=1e-1),
)
def test_identity_with_rop_and_parity(omega, force, a1):
    tob = tucker_wang_torque(omega, force, P, a1=a1)
    rop = rate_of_penetration(omega, force, P, a1=a1)
    scale = P.a4 * (abs(a1) + P.a2 * force + P.a3 * abs(omega)) + P.a5
    # the law written directly on the signed speed (paper eq. 9), no symmetry assumed: the
    # implementation evaluates on |w| and signs afterwards, so its parity has to be checked
    # against an evaluation that does not
    for w in (omega, -omega):
        q = w * w + P.epsilon**2
        z = w / math.sqrt(q)
        stribeck = (-a1 + P.a2 * force) * P.a4 * w**3 / q**2
        direct_tob = stribeck + P.a3 * P.a4 * w**3 / q**1.5 + P.a5 * z
        direct_rop = z * z * (-a1 + P.a2 * force) + z * P.a3 * w
        assert float(tucker_wang_torque(w, force, P, a1=a1)) == pytest.approx(
            direct_tob, rel=tol.TOB_DIRECT_RTOL, abs=tol.TOB_DIRECT_RTOL * scale
        )
        assert float(rate_of_penetration(w, force, P, a1=a1)) == pytest.approx(
            direct_rop,
            rel=tol.TOB_DIRECT_RTOL,
            abs=tol.TOB_DIRECT_RTOL * (abs(a1) + P.a2 * force + P.a3 * abs(w)),
        )
    if omega != 0.0:
        z = omega / math.sqrt(omega**2 + P.epsilon**2)
        assert tob == pytest.approx(P.a4 * rop * z**2 / omega + P.a5 * z, abs=1e-12 * scale)


def test_vectorised_and_broadcast():
    omega = np.linspace(-20.0, 20.0, 41)
    force = np.array([[5e4], [1e5]])
    tob = tucker_wang_torque(omega, force, P)
    assert tob.shape == (2, 41)
    assert tob[1, 30] == tucker_wang_torque(omega[30], 1e5, P)
    assert rate_of_penetration(omega, force, P).shape == (2, 41)


def test_a1_override():
    other = BitTorqueParams(a1=1e-3)
    np.testing.assert_array_equal(
        tucker_wang_torque([1.0, 5.0], WOB, P, a1=1e-3), tucker_wang_torque([1.0, 5.0], WOB, other)
    )


def test_stribeck_stretch_at_nominal_a1():
    omega = np.linspace(0.0, 30.0, 30001)
    tob = tucker_wang_torque(omega, WOB, P)
    peak = omega[np.argmax(tob)]
    assert 3.5 < peak < 4.5  # the torque peaks near 4.1 rad/s ...
    on_stretch = (omega >= 4.2) & (omega <= 10.5)
    assert np.all(np.diff(tob)[on_stretch[:-1]] < 0.0)  # ... and falls up to 100 rpm and beyond
    assert np.all(np.diff(tob)[omega[:-1] < 4.0] > 0.0)


@pytest.mark.parametrize("a1", [A1_FLAT, 1.05 * A1_FLAT, 1.1 * A1_FLAT])
def test_no_stribeck_effect_near_flat_a1(a1):
    omega = np.linspace(0.0, 200.0, 200001)
    assert np.all(np.diff(tucker_wang_torque(omega, WOB, P, a1=a1)) > 0.0)


@pytest.mark.parametrize("a1", [A1_FLAT, 7.329e-3, 1e-2, 1e-1])
def test_increasing_above_sqrt3_epsilon_when_a1_exceeds_a2_f(a1):
    # With -a1 + a2 F <= 0 the first term, -c w^3/(w^2+e^2)^2, decreases only below sqrt(3) e;
    # the other two terms increase everywhere. (For a1 above about 1.15 a2 F the law dips, even
    # below zero, at low speed: it is not monotone on all of [0, inf).)
    omega = np.linspace(math.sqrt(3.0) * P.epsilon, 200.0, 100001)
    assert np.all(np.diff(tucker_wang_torque(omega, WOB, P, a1=a1)) > 0.0)


def test_rejects_wrong_params_type():
    with pytest.raises(TypeError, match="BitTorqueParams"):
        tucker_wang_torque(1.0, WOB, {"a1": 1.0})  # type: ignore[arg-type]
