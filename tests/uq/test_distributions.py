"""Input laws: each constructor meets the constraint stated in its docstring."""

from __future__ import annotations

import math

import chaospy
import numpy as np
import pytest
from conftest import TOL
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import integrate

from uqdrill.uq import PAPER_MEAN, PAPER_VARIANCE, lognormal_from_moments, paper_distributions
from uqdrill.uq.distributions import (
    gamma_from_moments,
    gamma_maxent,
    lognormal_maxent,
    truncnorm_maxent,
    uniform_from_moments,
    uniform_maxent,
)

MOMENT_MATCHED = [uniform_from_moments, gamma_from_moments, lognormal_from_moments]


def quad_expect(dist, fn, lower=0.0, upper=np.inf):
    """E[fn(X)] by adaptive quadrature of the density (independent of chaospy's moments)."""
    lo = max(lower, float(dist.lower[0]))
    hi = min(upper, float(dist.upper[0])) if np.isfinite(upper) else float(dist.upper[0])
    mean = float(dist.mom(1))
    points = [p for p in (mean,) if lo < p < hi]
    val, _ = integrate.quad(
        lambda x: fn(x) * float(dist.pdf(x)),
        lo,
        hi,
        points=points,
        limit=200,
        epsabs=0.0,
        epsrel=1e-10,
    )
    return val


def test_paper_second_moment_is_a_variance():
    # "E(X^2)" of the paper is below E(X)^2: impossible as a second moment, since read as
    # one it gives a negative variance, which the constructors refuse ...
    assert PAPER_VARIANCE < PAPER_MEAN**2
    with pytest.raises(ValueError, match="variance must be > 0"):
        lognormal_from_moments(PAPER_MEAN, PAPER_VARIANCE - PAPER_MEAN**2)
    # ... so the paper's laws take it as the variance
    for dist in paper_distributions().values():
        assert float(dist.mom(2)) - float(dist.mom(1)) ** 2 == pytest.approx(
            PAPER_VARIANCE, rel=1e-6
        )


@pytest.mark.parametrize("make", MOMENT_MATCHED)
def test_moment_matched_paper(make):
    dist = make(PAPER_MEAN, PAPER_VARIANCE)
    mean = quad_expect(dist, lambda x: x)
    var = quad_expect(dist, lambda x: (x - mean) ** 2)
    assert mean == pytest.approx(PAPER_MEAN, rel=TOL["moment_rel"])
    assert var == pytest.approx(PAPER_VARIANCE, rel=TOL["moment_rel"])
    assert float(dist.mom(1)) == pytest.approx(PAPER_MEAN, rel=TOL["moment_rel"])


def test_paper_distributions():
    dists = paper_distributions()
    assert set(dists) == {"uniform", "gamma", "lognormal"}
    for dist in dists.values():
        var = float(dist.mom(2) - dist.mom(1) ** 2)
        assert var == pytest.approx(PAPER_VARIANCE, rel=1e-6)


@pytest.mark.slow
@settings(max_examples=30, deadline=None)
@given(mean=st.floats(1e-4, 10.0), cv=st.floats(0.01, 0.55))
def test_moment_matched_property(mean, cv):
    variance = (cv * mean) ** 2
    for make in MOMENT_MATCHED:
        dist = make(mean, variance)
        assert float(dist.mom(1)) == pytest.approx(mean, rel=1e-6)
        assert float(dist.mom(2) - dist.mom(1) ** 2) == pytest.approx(variance, rel=1e-5)


@pytest.mark.parametrize("make", [*MOMENT_MATCHED, truncnorm_maxent])
@pytest.mark.parametrize(
    ("mean", "variance", "match"),
    [
        (1.0, 0.0, "variance must be > 0"),
        (1.0, -1.0, "variance must be > 0"),
        (0.0, 1.0, "mean must be > 0"),
        (-1.0, 1.0, "mean must be > 0"),
        (math.nan, 1.0, "finite"),
        (1.0, math.inf, "finite"),
    ],
)
def test_moment_inputs_rejected(make, mean, variance, match):
    with pytest.raises(ValueError, match=match):
        make(mean, variance)


def test_uniform_below_zero_rejected():
    with pytest.raises(ValueError, match="below 0"):
        uniform_from_moments(1.0, 0.5)  # half-width sqrt(1.5) > 1
    with pytest.raises(ValueError, match="below 0"):
        uniform_maxent(-1e-3, 1e-3)
    with pytest.raises(ValueError, match="must exceed"):
        uniform_maxent(2e-3, 1e-3)


def test_uniform_maxent_support():
    dist = uniform_maxent(1e-3, 5e-3)
    assert float(dist.lower[0]) == 1e-3 and float(dist.upper[0]) == 5e-3
    assert quad_expect(dist, lambda x: 1.0) == pytest.approx(1.0, rel=1e-10)


@settings(max_examples=25, deadline=None)
@given(mean=st.floats(1e-3, 10.0), gap=st.floats(1e-4, 3.0))
def test_gamma_maxent_constraint(mean, gap):
    mean_log = math.log(mean) - gap
    dist = gamma_maxent(mean, mean_log)
    assert float(dist.mom(1)) == pytest.approx(mean, rel=1e-9)
    # E[ln X] of a gamma law: digamma(k) + ln(theta)
    shape = mean**2 / float(dist.mom(2) - dist.mom(1) ** 2)
    from scipy.special import digamma

    assert digamma(shape) + math.log(mean / shape) == pytest.approx(mean_log, abs=1e-6)


def test_gamma_maxent_quadrature():
    dist = gamma_maxent(PAPER_MEAN, math.log(PAPER_MEAN) - 0.035)
    assert quad_expect(dist, lambda x: x) == pytest.approx(PAPER_MEAN, rel=1e-8)
    assert quad_expect(dist, np.log) == pytest.approx(math.log(PAPER_MEAN) - 0.035, rel=1e-8)


def test_gamma_maxent_infeasible():
    with pytest.raises(ValueError, match="Jensen"):
        gamma_maxent(2.0, math.log(2.0))
    with pytest.raises(ValueError, match="Jensen"):
        gamma_maxent(2.0, 1.0)  # ln 2 = 0.69 < 1


def test_lognormal_maxent_constraint():
    m, s2 = -5.7, 0.066
    dist = lognormal_maxent(m, s2 + m**2)
    assert quad_expect(dist, np.log) == pytest.approx(m, rel=1e-8)
    assert quad_expect(dist, lambda x: np.log(x) ** 2) == pytest.approx(s2 + m**2, rel=1e-8)
    with pytest.raises(ValueError, match="variance of ln X"):
        lognormal_maxent(m, m**2)


@pytest.mark.slow
@settings(max_examples=30, deadline=None)
@given(mean=st.floats(1e-4, 1e3), cv=st.floats(0.01, 0.97))
def test_truncnorm_maxent_constraint(mean, cv):
    variance = (cv * mean) ** 2
    dist = truncnorm_maxent(mean, variance)
    assert float(dist.cdf(0.0)) == 0.0  # support (0, inf)
    # independent check: adaptive quadrature of the density on (0, inf)
    got_mean = quad_expect(dist, lambda x: x)
    assert got_mean == pytest.approx(mean, rel=1e-6)
    assert quad_expect(dist, lambda x: (x - got_mean) ** 2) == pytest.approx(variance, rel=1e-5)


def test_truncnorm_maxent_paper_and_infeasible():
    dist = truncnorm_maxent(PAPER_MEAN, PAPER_VARIANCE)
    mean = quad_expect(dist, lambda x: x)
    assert mean == pytest.approx(PAPER_MEAN, rel=1e-7)
    assert quad_expect(dist, lambda x: (x - mean) ** 2) == pytest.approx(PAPER_VARIANCE, rel=1e-6)
    with pytest.raises(ValueError, match="coefficient of variation"):
        truncnorm_maxent(1.0, 1.0)  # CV = 1: the exponential limit
    with pytest.raises(ValueError, match="coefficient of variation"):
        truncnorm_maxent(1.0, 4.0)


def test_from_moments():
    from uqdrill.uq import LawSpecError, from_moments

    assert isinstance(from_moments("gamma", 1.0, 0.1), chaospy.Gamma)
    assert isinstance(from_moments("truncnorm", 1.0, 0.1), chaospy.TruncNormal)
    with pytest.raises(LawSpecError, match="truncnorm"):
        from_moments("truncnormal", 1.0, 0.1)
    with pytest.raises(ValueError, match="unknown family"):
        from_moments("weibull", 1.0, 0.1)
