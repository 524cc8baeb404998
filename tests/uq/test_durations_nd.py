"""The N-D stick-duration law on an analytic stand-in with two branches of the limit cycle.

In the unit square, no stick phase for ``x0 >= 0.6``; short phases (0.5-2.3 s) for
``0.3 <= x0 < 0.5`` and long ones (5-8 s) for ``x0 < 0.3``, four per sample, the first one
shorter (as the first phase after start-up on the real string); right at the threshold,
``0.5 <= x0 < 0.6``, stick-slip starts late: one short phase (0.3-0.5 s).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import qmc
from tolerances import ND_DURATION_KS, ND_ERROR_BAND_FACTOR

from uqdrill.uq._durations_nd import DurationSurrogate, _ks_cdf, duration_classes, phase_split


def _durations(u):
    out = []
    for x0, x1 in u:
        if x0 >= 0.6:
            out.append(np.empty(0))
            continue
        if x0 >= 0.5:
            out.append(np.array([0.3 + 0.2 * x1]))
            continue
        d = 5.0 + 3.0 * x1 if x0 < 0.3 else 0.5 + 1.0 * x1 + 0.5 * x0
        out.append(np.array([0.8 * d, d, d, d]))
    return out


GRID = np.linspace(0.0, 9.0, 3000)


def _exact():
    d = _durations(qmc.Sobol(2, seed=7).random(4096))
    v = np.concatenate([x for x in d if x.size])
    w = np.concatenate([np.full(x.size, 1.0 / x.size) for x in d if x.size]) / len(d)
    return _ks_cdf(GRID, v, w, float(np.mean([x.size == 0 for x in d])))


def _fit(n):
    u = qmc.Sobol(2, seed=1).random(n)
    model = DurationSurrogate().fit(u, _durations(u))
    draws = qmc.Sobol(2, seed=3).random(1024)
    ks = float(np.max(np.abs(_ks_cdf(GRID, *model.law(draws)) - _exact())))
    return model, ks, model.errors(draws)


@pytest.mark.slow
def test_the_branches_are_separate_classes_and_the_law_is_resolved():
    model, ks, err = _fit(64)
    # short (typical phase count), short with fewer phases (the late onset), long
    assert [(c["duration_class"], c["stick_phases"]) for c in model.class_info_] == [
        (0, "typical"),
        (0, "fewer than typical"),
        (1, "any"),
    ]
    assert 2.3 < model.edges_[0] < 5.0  # between the branches
    p = model.class_proba(qmc.Sobol(2, seed=3).random(1024)).mean(axis=0)
    np.testing.assert_allclose(p, [0.4, 0.2, 0.1, 0.3], atol=0.05)
    assert ks <= ND_DURATION_KS
    assert err["resolved"] and ks <= ND_ERROR_BAND_FACTOR * err["ks_error"]


@pytest.mark.slow
def test_too_few_samples_are_reported_unresolved():
    _, ks, err = _fit(16)
    assert not err["resolved"]
    assert ks <= ND_ERROR_BAND_FACTOR * err["ks_error"]


def test_classes_split_only_at_wide_gaps_with_enough_samples():
    short = [np.array([1.0 + 0.01 * k]) for k in range(6)]
    cls, edges = duration_classes([*short, *[np.array([5.0])] * 6, np.empty(0)])
    assert cls.tolist() == [0] * 6 + [1] * 6 + [-1] and 1.05 < edges[0] < 5.0
    cls, _ = duration_classes([*short, np.array([5.0])])  # one outlier: no class of its own
    assert set(cls.tolist()) == {0}
    few, split = phase_split([np.ones(4)] * 5 + [np.ones(1)] * 4, np.zeros(9, int))
    assert split == [True] and few.tolist() == [False] * 5 + [True] * 4
    few, split = phase_split([np.ones(4)] * 5 + [np.ones(1)] * 3, np.zeros(8, int))
    assert split == [False] and not few.any()  # 3 < MIN_CLASS samples: not split
    with pytest.raises(ValueError, match="ratio > 1"):
        duration_classes(short, gap=1.0)
