"""N-D calibration: a linear-Gaussian stand-in against the analytic posterior, conditioning on
fixed axes, refusals of records outside the database's box, and the fast GP evaluation.

The stand-in: statistics linear in two inferred parameters and one conditioned axis,
``mu = a + B theta + c w``, noise ``sigma``, a flat prior much wider than the likelihood. The
posterior of ``theta`` is Gaussian with precision ``B^T V^-1 B`` (``V`` the noise plus the
surrogate variance) and mean ``P^-1 B^T V^-1 (y - a - c w)``.
"""

from __future__ import annotations

import numpy as np
import pytest
from tolerances import CALIBRATE_ND_COV_RTOL, CALIBRATE_ND_MEAN_TOL

from uqdrill.calibrate import Prior, RecordError, RecordOutsideDatabase, calibrate, resolve_roles
from uqdrill.calibrate._likelihood import NoiseModel
from uqdrill.calibrate._nd import NdSummarySurrogate
from uqdrill.calibrate._stats import SummaryStatistics
from uqdrill.space import Axis, ParameterSpace

NAMES = ("torque_mean", "torque_std", "speed_std")
A = np.array([1000.0, 200.0, 1.0])
B = np.array([[4.0e5, 2.0], [1.0e5, -1.0], [500.0, 0.0]])  # d mu / d (a1, a5)
C = np.array([0.01, 0.0, 0.0])  # d mu / d wob
SIGMA = np.array([30.0, 25.0, 0.05])


def _space():
    return ParameterSpace(
        (
            Axis(name="a1", path="bit_torque.a1", lo=1e-3, hi=8e-3, units="m/s"),
            Axis(name="a5", path="bit_torque.a5", lo=1300.0, hi=1650.0, units="N*m"),
            Axis(name="wob", path="bit_torque.wob", lo=8e4, hi=1.2e5, units="N"),
        )
    )


def _mu(points):
    p = np.atleast_2d(points)
    return A + p[:, :2] @ B.T + np.outer(p[:, 2], C)


def _analytic(y, wob, extra_var=0.0):
    v = SIGMA**2 + extra_var
    precision = B.T @ (B / v[:, None])
    cov = np.linalg.inv(precision)
    mean = cov @ (B.T @ ((y - A - C * wob) / v))
    return mean, cov


class LinearStandIn:
    """Summary surrogate protocol, two parameters, the third axis fixed."""

    names = NAMES
    param_names = ("a1", "a5")

    def __init__(self, wob, err=0.0):
        self.wob, self.err = wob, err
        self.bounds = np.array([[1e-3, 8e-3], [1300.0, 1650.0]])
        self.range_ = np.array([[-1e9, 1e9]] * 3)

    def predict(self, theta):
        t = np.atleast_2d(theta)
        full = np.column_stack([t, np.full(t.shape[0], self.wob)])
        return _mu(full), np.full((t.shape[0], 3), self.err)

    def regime(self, theta):
        return np.zeros(np.atleast_2d(theta).shape[0], bool)


def _check(samples, mean, cov):
    sd = np.sqrt(np.diag(cov))
    assert np.all(np.abs(samples.mean(0) - mean) < CALIBRATE_ND_MEAN_TOL * sd)
    np.testing.assert_allclose(samples.std(0), sd, rtol=CALIBRATE_ND_COV_RTOL)
    rho = cov[0, 1] / (sd[0] * sd[1])
    assert abs(np.corrcoef(samples.T)[0, 1] - rho) < CALIBRATE_ND_COV_RTOL


@pytest.mark.slow
@pytest.mark.parametrize("err", [0.0, 20.0])
def test_emcee_matches_the_analytic_two_parameter_posterior(err):
    truth, wob = np.array([4e-3, 1480.0]), 1e5
    y = _mu(np.r_[truth, wob])[0] + np.array([15.0, -10.0, 0.02])
    mean, cov = _analytic(y, wob, err**2)
    sd = np.sqrt(np.diag(cov))
    sur = LinearStandIn(wob, err)
    assert np.all(mean - 6 * sd > sur.bounds[:, 0]) and np.all(mean + 6 * sd < sur.bounds[:, 1])
    assert abs(cov[0, 1] / (sd[0] * sd[1])) > 0.3, "a correlated posterior tests more"
    noise = NoiseModel(relative={}, absolute=dict(zip(NAMES, SIGMA, strict=True)))
    res = calibrate(
        None,
        SummaryStatistics(dict(zip(NAMES, y, strict=True))),
        noise=noise,
        surrogate=sur,
        n_steps=1500,
        grid=False,
        random_state=4,
    )
    _check(res.samples, mean, cov)
    diag = res.summary()["diagnostics"]
    assert max(diag["rhat"]) < 1.05 and min(diag["ess"]) > 500
    assert 0.15 < diag["acceptance_fraction"] < 0.95


@pytest.mark.slow
def test_the_nd_gp_surrogate_recovers_the_analytic_posterior_conditioned_on_wob():
    """The real N-D machinery (regime-split GPs, CV-scaled error, mixture likelihood) on
    statistics that are linear in the space: the GP is exact to far below the noise, so the
    posterior is the analytic one at the conditioned WOB."""
    from scipy.stats import qmc

    space = _space()
    pts = np.asarray(space.from_unit(qmc.Sobol(3, seed=1).random(32)))
    regimes = pts[:, 0] > 5e-3  # two regimes with the same linear law: the mixture is exact
    sur = NdSummarySurrogate(space, infer=("a1", "a5"), fixed={"wob": 9e4})
    sur.fit(pts, _mu(pts), regimes, NAMES)
    truth = np.array([3e-3, 1500.0])
    y = _mu(np.r_[truth, 9e4])[0] + np.array([-20.0, 10.0, -0.03])
    p, mean_r, sd_r = sur.predict_regimes(truth[None, :])
    assert p[0] < 0.2
    np.testing.assert_allclose(mean_r[0, 0], _mu(np.r_[truth, 9e4])[0], rtol=1e-4)
    assert np.all(sd_r[0, 0] < 0.05 * SIGMA)
    noise = NoiseModel(relative={}, absolute=dict(zip(NAMES, SIGMA, strict=True)))
    obs = SummaryStatistics(dict(zip(NAMES, y, strict=True)))
    res = calibrate(None, obs, noise=noise, surrogate=sur, n_steps=1200, random_state=5)
    mean, cov = _analytic(y, 9e4)
    _check(res.samples, mean, cov)
    # conditioned elsewhere, the same fitted surrogate moves the posterior by the WOB term
    other = calibrate(
        None,
        obs,
        noise=noise,
        surrogate=sur.conditioned({"wob": 1.1e5}),
        n_steps=400,
        random_state=6,
    )
    mean2, _ = _analytic(y, 1.1e5)
    assert abs(other.samples[:, 0].mean() - mean2[0]) < 0.2 * np.sqrt(cov[0, 0])
    assert res.summary()["surrogate"]["conditioned_on"] == {"wob": 9e4}


def test_fast_gp_evaluation_matches_scikit_learn():
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import RBF, ConstantKernel, Matern, WhiteKernel

    from uqdrill.calibrate._nd import _GPEval

    rng = np.random.default_rng(0)
    x = rng.random((40, 3))
    y = np.sin(3 * x[:, 0]) + x[:, 1] ** 2
    q = rng.random((25, 3))
    for kernel in (
        ConstantKernel(2.0) * Matern([0.3, 0.5, 1.0], nu=2.5) + WhiteKernel(1e-3),
        ConstantKernel(2.0) * RBF([0.3, 0.5, 1.0]) + WhiteKernel(1e-3),  # via scikit-learn
    ):
        gp = GaussianProcessRegressor(kernel, normalize_y=True, optimizer=None).fit(x, y)
        m, s = gp.predict(q, return_std=True)
        fm, fs = _GPEval(gp)(q)
        np.testing.assert_allclose(fm, m, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(fs, s, rtol=1e-6, atol=1e-9)


def test_roles_are_checked_with_a_sentence():
    space = _space()
    assert resolve_roles(space, None, {"wob": 1e5}) == (("a1", "a5"), {"wob": 1e5})
    with pytest.raises(RecordError, match="operating conditions.*wob"):
        resolve_roles(space, None, None)
    assert resolve_roles(space, ["a1", "a5", "wob"], None)[0] == ("a1", "a5", "wob")
    with pytest.raises(RecordOutsideDatabase, match="outside the database's range"):
        resolve_roles(space, None, {"wob": 1.5e5})
    with pytest.raises(RecordError, match="no axis"):
        resolve_roles(space, ["a2"], {"wob": 1e5})
    with pytest.raises(RecordError, match="both inferred and fixed"):
        resolve_roles(space, ["a1", "wob"], {"wob": 1e5, "a5": 1400.0})


def test_a_record_outside_the_box_is_refused():
    """Statistics the box cannot produce: refused (or flagged); the edge is flagged."""
    wob = 1e5
    sur = LinearStandIn(wob)
    noise = NoiseModel(relative={}, absolute=dict(zip(NAMES, SIGMA, strict=True)))
    far = _mu(np.r_[1.2e-2, 1480.0, wob])[0]  # a1 = 0.012 m/s, beyond the box's 8e-3
    sur.range_ = np.column_stack([_mu(np.r_[1e-3, 1300, wob])[0], _mu(np.r_[8e-3, 1650, wob])[0]])
    sur.range_ = np.sort(sur.range_, axis=1)
    obs = SummaryStatistics(dict(zip(NAMES, far, strict=True)))
    with pytest.raises(RecordOutsideDatabase, match="outside what the database covers"):
        calibrate(None, obs, noise=noise, surrogate=sur, n_steps=200, random_state=0)
    res = calibrate(
        None, obs, noise=noise, surrogate=sur, n_steps=300, random_state=0, allow_outside=True
    )
    assert any("outer 2 %" in w and "a1" in w for w in res.warnings)


def test_product_prior_is_truncated_to_the_box_and_sampled_exactly():
    from scipy import stats

    bounds = np.array([[1e-3, 8e-3], [1300.0, 1650.0]])
    prior = Prior(bounds, [stats.norm(3e-3, 2e-3), None])
    assert prior.mass_outside == pytest.approx(
        1 - (stats.norm(3e-3, 2e-3).cdf(8e-3) - stats.norm(3e-3, 2e-3).cdf(1e-3))
    )
    draws = prior.sample(20000, np.random.default_rng(0))
    assert np.all(draws.min(0) >= bounds[:, 0])
    assert np.all(draws.max(0) <= bounds[:, 1])
    # the truncated normal's mean, and a uniform second marginal
    expect = stats.truncnorm((1e-3 - 3e-3) / 2e-3, (8e-3 - 3e-3) / 2e-3, 3e-3, 2e-3).mean()
    assert draws[:, 0].mean() == pytest.approx(expect, rel=0.02)
    assert draws[:, 1].mean() == pytest.approx(1475.0, rel=0.005)
    lp = prior.logpdf(np.array([[3e-3, 1400.0], [9e-3, 1400.0]]))
    assert np.isfinite(lp[0]) and lp[1] == -np.inf


def test_stated_parameters_other_than_the_swept_axes_are_checked():
    from uqdrill.calibrate._calibrate import check_params
    from uqdrill.params import paper_parameters

    db_params = paper_parameters()
    swept = ("bit_torque.a1", "bit_torque.a5", "bit_torque.wob")
    check_params(db_params, {"bit_torque": {"a5": 1400.0, "wob": 9.0e4}}, swept=swept)
    with pytest.raises(RecordOutsideDatabase, match=r"bit_torque.a2 = .*database"):
        check_params(db_params, {"bit_torque": {"a2": 6.0e-8, "wob": 9.0e4}}, swept=swept)
    with pytest.raises(RecordOutsideDatabase, match="bit_torque.wob"):
        check_params(db_params, {"bit_torque": {"wob": 9.0e4}})  # a 1-D database: wob fixed
