"""Tests of uqdrill.simulation._derived against analytic signals and invariants."""

from __future__ import annotations

import math

import numpy as np
import pytest
import tolerances
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from uqdrill.simulation._derived import (
    StickStats,
    analyse_bit_speed,
    stick_phases,
    stick_slip_severity,
)

EXACT = 1e-9  # tolerance of results that are exact on piecewise-linear signals


def triangle(t, period):
    """Triangle wave in [0, 1], 0 at multiples of the period, 1 at half periods."""
    phase = np.mod(t / period, 1.0)
    return 1.0 - np.abs(2.0 * phase - 1.0)


def test_triangle_wave_exact_crossings():
    # omega = 20 * tri(t / 10): vertices on the grid, crossings of 1 rad/s between samples.
    t = np.round(np.arange(0, 1001) * 0.1, 12)
    omega = 20.0 * triangle(t, 10.0)
    threshold = 1.37  # crossings not on the grid
    starts, durations, censored = stick_phases(t, omega, threshold)
    half_width = threshold / 20.0 * 5.0  # time from a zero vertex to the crossing
    # zeros at 0, 10, ..., 100: the first and last phases are cut by the window.
    assert starts.size == 11
    np.testing.assert_allclose(starts[1:], np.arange(10, 101, 10) - half_width, atol=EXACT)
    assert starts[0] == 0.0
    np.testing.assert_allclose(durations[1:-1], 2 * half_width, atol=EXACT)
    np.testing.assert_allclose(durations[[0, -1]], half_width, atol=EXACT)
    assert censored.tolist() == [True] + [False] * 9 + [True]


def test_window_cuts_and_interpolates():
    t = np.round(np.arange(0, 1001) * 0.1, 12)
    omega = 20.0 * triangle(t, 10.0)
    stats = analyse_bit_speed(t, omega, threshold=2.0, window=(10.25, 45.0))
    # stick around 10 (cut: starts at 10.25), 20, 30, 40; the window ends before 49.5.
    assert stats.n_phases == 4
    assert stats.starts[0] == 10.25
    np.testing.assert_allclose(stats.durations, [0.25, 1.0, 1.0, 1.0], atol=EXACT)
    assert stats.censored.tolist() == [True, False, False, False]
    assert stats.fraction == pytest.approx(3.25 / 34.75, abs=EXACT)
    assert stats.mean_duration == pytest.approx(3.25 / 4, abs=EXACT)  # the cut phase counts
    assert stats.mean_complete_duration == pytest.approx(1.0, abs=EXACT)
    assert stats.window == (10.25, 45.0)
    assert stats.threshold == 2.0


def test_sine_durations_within_interpolation_bound():
    # omega = B sin(2 pi t / T): |omega| < thr around each zero, duration 2 asin(thr/B) T/(2pi).
    # A chord crosses the threshold within |f''| dt^2 / (8 |f'|) of the true crossing.
    b, period, thr = 10.0, 4.0, 3.0
    k = 2.0 * math.pi / period
    exact = 2.0 * math.asin(thr / b) / k
    f1 = b * k * math.cos(math.asin(thr / b))  # |f'| at the crossing
    f2 = k**2 * (thr + 0.1 * b)  # bound on |f''| near the crossing (covers dt <= 0.1 s)
    for n in (400, 700, 1600, 3000):
        dt = 40.0 / n
        t = np.linspace(0.0, 40.0, n + 1)
        omega = b * np.sin(k * t)
        _, durations, censored = stick_phases(t, omega, thr)
        assert durations.size == 21
        error = np.max(np.abs(durations[~censored] - exact))
        assert error <= 2.0 * f2 * dt**2 / (8.0 * f1)


def test_square_wave_with_ramps():
    # 10 rad/s for 2 s, 0 for 3 s, one-sample ramps; crossings of 1 rad/s at 10% of a ramp.
    dt = 0.1
    t = np.round(np.arange(0, 201) * dt, 12)
    omega = np.where(np.mod(t, 5.0) < 2.0 - 1e-9, 10.0, 0.0)
    starts, durations, censored = stick_phases(t, omega, 1.0)
    n_periods = 4
    np.testing.assert_allclose(starts, 1.9 + 0.09 + 5.0 * np.arange(n_periods), atol=EXACT)
    # ramp up from 0 at 4.9 to 10 at 5.0: crossing at 4.91
    np.testing.assert_allclose(durations, [4.91 - 1.99] * n_periods, atol=EXACT)
    assert not censored.any()


def test_sign_change_within_one_segment():
    starts, durations, censored = stick_phases([0.0, 1.0], [5.0, -5.0], 1.0)
    np.testing.assert_allclose(starts, [0.4], atol=EXACT)
    np.testing.assert_allclose(durations, [0.2], atol=EXACT)
    assert censored.tolist() == [False]


def test_touching_threshold_splits_phases():
    starts, durations, _ = stick_phases([0.0, 1.0, 2.0, 3.0, 4.0], [2.0, 0.0, 1.0, 0.0, 2.0], 1.0)
    np.testing.assert_allclose(starts, [0.5, 2.0], atol=EXACT)
    np.testing.assert_allclose(durations, [1.5, 1.5], atol=EXACT)
    assert stick_phases([0.0, 1.0, 2.0], [2.0, 1.0, 2.0], 1.0)[0].size == 0


def test_no_stick():
    t = np.linspace(0.0, 10.0, 101)
    omega = 10.0 + np.sin(t)
    stats = analyse_bit_speed(t, omega, threshold=1.0, window=None)
    assert stats.starts.shape == stats.durations.shape == stats.censored.shape == (0,)
    assert stats.starts.dtype == float and stats.censored.dtype == bool
    assert stats.fraction == 0.0
    assert stats.stick_slip is False
    assert stats.n_phases == 0
    assert math.isnan(stats.mean_duration)
    assert math.isnan(stats.mean_complete_duration)


def test_all_stick():
    t = np.linspace(0.0, 10.0, 101)
    stats = analyse_bit_speed(t, 0.5 * np.cos(t), threshold=1.0, window=(2.0, 9.0))
    assert stats.n_phases == 1
    assert stats.starts.tolist() == [2.0]
    assert stats.durations[0] == pytest.approx(7.0, abs=EXACT)
    assert stats.censored.tolist() == [True]
    assert stats.fraction == 1.0
    assert stats.stick_slip is True
    assert stats.mean_duration == pytest.approx(7.0, abs=EXACT)  # the observed part
    assert math.isnan(stats.mean_complete_duration)  # no phase seen whole


def test_backward_rotation_is_not_stick():
    starts, _, _ = stick_phases([0.0, 1.0, 2.0], [-5.0, -5.0, -5.0], 1.0)
    assert starts.size == 0


def test_ssi_values():
    t = np.linspace(0.0, 10.0, 4001)  # 10 whole periods, peaks on the grid
    omega = 8.0 + 3.0 * np.sin(2.0 * math.pi * t)
    assert stick_slip_severity(t, omega) == pytest.approx(3.0 / 8.0, rel=1e-9)
    assert stick_slip_severity(t, np.full_like(t, 5.0)) == 0.0
    assert stick_slip_severity(t, np.zeros_like(t)) == math.inf
    assert stick_slip_severity(t, -1.0 - t) == math.inf
    # window average of the piecewise-linear signal
    assert stick_slip_severity([0.0, 1.0, 2.0], [0.0, 2.0, 4.0], window=(1.0, 2.0)) == (
        pytest.approx(2.0 / 6.0, rel=1e-12)
    )


def test_stats_frozen_and_read_only():
    stats = analyse_bit_speed([0.0, 1.0, 2.0], [2.0, 0.0, 2.0], threshold=1.0, window=None)
    assert isinstance(stats, StickStats)
    with pytest.raises(AttributeError):
        stats.fraction = 0.0  # type: ignore[misc]
    with pytest.raises(ValueError):
        stats.durations[0] = 1.0


@pytest.mark.parametrize(
    ("t", "omega", "threshold", "window", "match"),
    [
        ([0.0, 1.0, 2.0], [1.0, 2.0], 1.0, None, "equal shape"),
        ([[0.0, 1.0]], [[1.0, 2.0]], 1.0, None, "1-D"),
        ([0.0], [1.0], 1.0, None, "at least 2"),
        ([0.0, 1.0, 1.0], [1.0, 2.0, 3.0], 1.0, None, "strictly increasing"),
        ([0.0, 2.0, 1.0], [1.0, 2.0, 3.0], 1.0, None, "strictly increasing"),
        ([0.0, 1.0], [1.0, math.nan], 1.0, None, "finite"),
        ([0.0, 1.0], [1.0, 2.0], 0.0, None, "threshold"),
        ([0.0, 1.0], [1.0, 2.0], -1.0, None, "threshold"),
        ([0.0, 1.0], [1.0, 2.0], 1.0, (-0.5, 1.0), "window"),
        ([0.0, 1.0], [1.0, 2.0], 1.0, (0.5, 0.5), "window"),
        ([0.0, 1.0], [1.0, 2.0], 1.0, (0.0, 1.5), "window"),
    ],
)
def test_input_validation(t, omega, threshold, window, match):
    with pytest.raises(ValueError, match=match):
        analyse_bit_speed(t, omega, threshold=threshold, window=window)


@st.composite
def signals(draw):
    n = draw(st.integers(min_value=2, max_value=60))
    steps = draw(hnp.arrays(float, n - 1, elements=st.floats(min_value=1e-3, max_value=10.0)))
    t = np.concatenate(([0.0], np.cumsum(steps)))
    omega = draw(hnp.arrays(float, n, elements=st.floats(min_value=-20.0, max_value=20.0)))
    threshold = draw(st.floats(min_value=1e-3, max_value=15.0))
    a, b = sorted(draw(st.lists(st.floats(0.0, 1.0), min_size=2, max_size=2)))
    t0, t1 = t[0] + a * (t[-1] - t[0]), t[0] + b * (t[-1] - t[0])
    window = (t0, t1) if t1 > t0 else None
    return t, omega, threshold, window


@pytest.mark.slow
@settings(max_examples=300, deadline=None)
@given(signals())
def test_invariants(signal):
    t, omega, threshold, window = signal
    stats = analyse_bit_speed(t, omega, threshold=threshold, window=window)
    t0, t1 = stats.window
    length = t1 - t0
    tol = 1e-9 * max(1.0, abs(t1))
    assert stats.durations.sum() <= length + tol
    assert np.all(np.diff(stats.starts) > 0.0)
    ends = stats.starts + stats.durations
    # every phase is stick: inside the threshold at its midpoint, and on the threshold at the
    # ends that are crossings rather than the window's edges
    mid = stats.starts + 0.5 * stats.durations
    assert np.all(np.abs(np.interp(mid, t, omega)) <= threshold * (1.0 + 1e-9))
    crossings = np.concatenate((stats.starts[stats.starts > t0 + tol], ends[ends < t1 - tol]))
    np.testing.assert_allclose(
        np.abs(np.interp(crossings, t, omega)),
        threshold,
        rtol=tolerances.STICK_CROSSING_RTOL,
        atol=1e-9,
    )
    assert np.all(stats.starts >= t0) and np.all(ends <= t1 + tol)
    assert np.all(stats.starts[1:] >= ends[:-1] - tol)  # disjoint
    if stats.n_phases > 2:
        assert not stats.censored[1:-1].any()
    assert stats.stick_slip == (stats.n_phases > 0)
    # fraction against a fine resampling of the piecewise-linear signal
    fine_t = np.linspace(t0, t1, 20001)
    fine = np.abs(np.interp(fine_t, t, omega)) < threshold
    # each sample interval holds at most one phase end pair, each end misplaced <= 1 fine step
    assert abs(fine.mean() - stats.fraction) <= 2.0 * (t.size + 2) / 20000 + 1e-12
