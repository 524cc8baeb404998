"""Distances of the validation report on laws with known answers."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from uqdrill.uq import PropagatedDistribution, validate


def test_identical_laws():
    law = PropagatedDistribution.from_samples(np.arange(5.0))
    report = validate(law, np.arange(5.0))
    assert report.ks == 0.0 and report.w1 == 0.0 and report.mean_error == 0.0


def test_point_masses():
    a = PropagatedDistribution.from_mixture([], [], [1.0], [1.0])
    report = validate(a, [3.0, 3.0])
    assert report.ks == 1.0
    assert report.w1 == pytest.approx(2.0)
    assert report.mean_error == pytest.approx(-2.0)
    assert report.atom_errors == {"1": 1.0}


def test_against_scipy():
    rng = np.random.default_rng(7)
    x, y = rng.normal(size=3000), rng.normal(0.3, 1.2, size=2000)
    report = validate(PropagatedDistribution.from_samples(x), y)
    assert report.ks == pytest.approx(stats.ks_2samp(x, y).statistic, abs=1e-12)
    assert report.w1 == pytest.approx(stats.wasserstein_distance(x, y), rel=1e-9)
    assert report.std_error == pytest.approx(x.std() - y.std(), abs=1e-12)
    assert report.quantile_errors["0.5"] == pytest.approx(
        np.quantile(x, 0.5, method="inverted_cdf") - np.quantile(y, 0.5, method="inverted_cdf")
    )
    # iid samples: the bootstrap noise is the Kolmogorov median 0.87/sqrt(n) (to ~10 %)
    assert report.ks_noise_method == "bootstrap over runs (500 resamples)"
    assert report.ks_noise == pytest.approx(0.87 / np.sqrt(2000), rel=0.15)
