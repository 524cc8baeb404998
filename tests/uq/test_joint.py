"""Joint input laws: marginals kept, copula correlation recovered, densities normalised,
laws from samples bounded and fitted."""

from __future__ import annotations

import chaospy
import numpy as np
import pytest
from scipy import stats

from uqdrill.uq._joint import EmpiricalLaw, JointLaw, law_from_samples

A1 = chaospy.LogNormal(np.log(3.3e-3), 0.25)
WOB = stats.norm(1e5, 5e3)


def test_marginals_survive_the_copula():
    law = JointLaw({"a1": A1, "wob": WOB}, correlation=[[1.0, 0.6], [0.6, 1.0]])
    x = law.rvs(4000, random_state=2)
    # each column is a sample of its marginal (KS test at a level that fails for a wrong law)
    assert stats.kstest(x[:, 0], lambda v: A1.cdf(v)).pvalue > 1e-3
    assert stats.kstest(x[:, 1], WOB.cdf).pvalue > 1e-3
    assert stats.kstest(x[:, 1], stats.norm(1.02e5, 5e3).cdf).pvalue < 1e-3


def test_spearman_correlation_is_reproduced():
    law = JointLaw(
        {"a1": A1, "wob": WOB}, correlation=[[1.0, -0.5], [-0.5, 1.0]], correlation_kind="spearman"
    )
    x = law.rvs(20000, random_state=3)
    rho = stats.spearmanr(x[:, 0], x[:, 1]).statistic
    assert rho == pytest.approx(-0.5, abs=0.02)
    assert JointLaw({"a1": A1, "wob": WOB}).rvs(10, random_state=0).shape == (10, 2)


def test_density_integrates_to_one_and_matches_the_sample():
    law = JointLaw(
        {"u": chaospy.Uniform(0, 1), "v": chaospy.Beta(2, 3)},
        correlation=[[1.0, 0.7], [0.7, 1.0]],
    )
    g = (np.arange(400) + 0.5) / 400
    uu, vv = np.meshgrid(g, g, indexing="ij")
    pdf = law.pdf(np.column_stack([uu.ravel(), vv.ravel()]))
    assert pdf.sum() / 400**2 == pytest.approx(1.0, abs=2e-3)
    # the box mass by the copula CDF equals the fraction of draws in the box
    x = law.rvs(200000, random_state=4)
    inside = np.mean((x[:, 0] < 0.5) & (x[:, 1] > 0.2) & (x[:, 1] < 0.6))
    assert law.box_mass([0.0, 0.2], [0.5, 0.6]) == pytest.approx(inside, abs=4e-3)


def test_independent_box_mass_is_the_product():
    law = JointLaw({"a1": A1, "wob": WOB})
    lo, hi = [2e-3, 9e4], [5e-3, 1.1e5]
    expect = (A1.cdf(5e-3) - A1.cdf(2e-3)) * (WOB.cdf(1.1e5) - WOB.cdf(9e4))
    assert law.box_mass(lo, hi) == pytest.approx(float(expect), rel=1e-12)


@pytest.mark.parametrize(
    ("corr", "match"),
    [
        ([[1.0, 0.5]], "must be"),
        ([[1.0, 0.5], [0.4, 1.0]], "symmetric"),
        ([[2.0, 0.0], [0.0, 1.0]], "unit diagonal"),
        ([[1.0, 1.0], [1.0, 1.0]], "positive definite"),
    ],
)
def test_bad_correlations_are_refused(corr, match):
    with pytest.raises(ValueError, match=match):
        JointLaw({"a1": A1, "wob": WOB}, correlation=corr)


def test_bad_marginals_are_refused():
    with pytest.raises(TypeError, match="chaospy law, a frozen scipy.stats law"):
        JointLaw({"a1": "lognormal"})
    with pytest.raises(ValueError, match="at least 5"):
        JointLaw({"a1": [1e-3, 2e-3]})
    with pytest.raises(ValueError, match="fixed value"):
        law_from_samples(np.full(10, 3e-3))
    with pytest.raises(ValueError, match="finite"):
        law_from_samples([1.0, 2.0, np.nan, 3.0, 4.0, 5.0])


def test_empirical_law_is_bounded_and_consistent():
    rng = np.random.default_rng(7)
    data = rng.exponential(1e-3, 300)  # mass piles up at 0: reflection must keep it >= 0
    law = EmpiricalLaw.from_samples(data)
    assert law.lower == 0.0
    assert float(law.cdf(0.0)) == 0.0 and float(law.cdf(law.upper)) == pytest.approx(1.0)
    x = np.quantile(data, [0.1, 0.5, 0.9])
    np.testing.assert_allclose(law.ppf(law.cdf(x)), x, rtol=1e-3)
    assert law.mean() == pytest.approx(data.mean(), rel=0.05)
    draws = law.rvs(5000, random_state=1)
    assert draws.min() >= 0.0
    assert stats.ks_2samp(draws, data).pvalue > 1e-3
    joint = JointLaw({"a1": data})  # samples become an EmpiricalLaw
    assert isinstance(joint.marginal("a1"), EmpiricalLaw)


def test_fitted_family_is_the_right_one():
    rng = np.random.default_rng(11)
    normal = law_from_samples(rng.normal(-1.0, 2.0, 500), method="fit")
    assert normal.fit_report.family == "norm"
    gamma = law_from_samples(rng.gamma(6.0, 5e-4, 800), method="fit")
    assert gamma.fit_report.family in ("gamma", "lognorm", "weibull_min", "truncnorm")
    assert gamma.mean() == pytest.approx(3e-3, rel=0.05)
    assert set(gamma.fit_report.table) >= {"gamma", "lognorm", "norm"}
