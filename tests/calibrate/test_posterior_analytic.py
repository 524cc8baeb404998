"""The posterior of a linear-Gaussian stand-in matches the analytic posterior.

A surrogate ``mu_s(theta) = a_s + b_s theta`` with a constant error ``e_s``, Gaussian noise
``sigma_s`` and a uniform prior much wider than the likelihood give the Gaussian posterior of
precision ``sum b_s^2 / (sigma_s^2 + e_s^2)`` and mean ``sum b_s (y_s - a_s) / v_s`` / precision.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from tolerances import CALIBRATE_GRID_RTOL, CALIBRATE_MCMC_SD_TOL

from uqdrill.calibrate import Prior, calibrate
from uqdrill.calibrate._likelihood import GaussianSummaryLikelihood, NoiseModel
from uqdrill.calibrate._posterior import grid_posterior, sample_posterior, split_rhat
from uqdrill.calibrate._stats import SummaryStatistics


class LinearStandIn:
    """Summary surrogate protocol: two statistics linear in one parameter."""

    names = ("torque_mean", "speed_std")
    param_names = ("a1",)

    def __init__(self, a, b, err, bounds=(0.0, 1.0)):
        self.a, self.b, self.err = np.asarray(a), np.asarray(b), np.asarray(err)
        self.bounds = np.array([bounds])
        self.range_ = np.array([[-1e9, 1e9], [-1e9, 1e9]])

    def predict(self, theta):
        t = np.asarray(theta, dtype=float).reshape(-1, 1)
        return self.a + self.b * t, np.broadcast_to(self.err, (t.shape[0], 2)).copy()

    def regime(self, theta):
        return np.asarray(theta).reshape(-1) > 0.5


def _analytic(a, b, var, y):
    precision = np.sum(b**2 / var)
    mean = np.sum(b * (y - a) / var) / precision
    return mean, 1.0 / math.sqrt(precision)


@pytest.mark.slow
@pytest.mark.parametrize("err", [0.0, 0.8])
def test_grid_and_emcee_match_the_analytic_posterior(err):
    a, b = np.array([2.0, -1.0]), np.array([40.0, 16.0])
    sigma = np.array([0.5, 0.3])
    truth = 0.4
    y = a + b * truth + np.array([0.2, -0.1])
    sur = LinearStandIn(a, b, np.array([err, err]))
    noise = NoiseModel(relative={}, absolute={"torque_mean": sigma[0], "speed_std": sigma[1]})
    obs = SummaryStatistics({"torque_mean": y[0], "speed_std": y[1]})
    like = GaussianSummaryLikelihood(sur, obs, noise)
    prior = Prior(sur.bounds)
    mean, sd = _analytic(a, b, sigma**2 + err**2, y)
    assert 10 * sd < min(mean, 1 - mean), "the prior bounds must not cut the likelihood"

    def log_post(theta):
        return prior.logpdf(theta) + like(theta)

    grid = grid_posterior(log_post, 0.0, 1.0).summary()
    assert abs(grid["mean"] - mean) < CALIBRATE_GRID_RTOL * sd
    assert abs(grid["sd"] - sd) < CALIBRATE_GRID_RTOL * sd
    z90 = 1.6448536269514722
    assert grid["ci90"] == pytest.approx([mean - z90 * sd, mean + z90 * sd], abs=0.01 * sd)

    post = sample_posterior(log_post, prior, n_walkers=32, n_steps=1500, rng=3)
    assert abs(post.samples.mean() - mean) < CALIBRATE_MCMC_SD_TOL * sd
    assert abs(post.samples.std() - sd) < CALIBRATE_MCMC_SD_TOL * sd
    assert 0.2 < post.acceptance < 0.95
    assert post.rhat[0] < 1.05
    assert post.ess[0] > 500


@pytest.mark.slow
def test_the_surrogate_error_widens_the_posterior():
    a, b = np.array([0.0, 0.0]), np.array([10.0, 4.0])
    obs = SummaryStatistics({"torque_mean": 4.0, "speed_std": 1.6})
    noise = NoiseModel(relative={}, absolute={"torque_mean": 0.5, "speed_std": 0.3})
    sds = []
    for err in (0.0, 1.0):
        sur = LinearStandIn(a, b, np.array([err, err]))
        res = calibrate(None, obs, noise=noise, surrogate=sur, n_steps=600, random_state=1)
        sds.append(res.grid.summary()["sd"])
        assert res.summary()["diagnostics"]["rhat"][0] < 1.1
    assert sds[1] > 1.5 * sds[0]


@pytest.mark.slow
def test_the_stick_slip_flag_selects_the_regime():
    """Flat statistics: the flag alone decides; the posterior mass follows it."""
    sur = LinearStandIn(np.array([1.0, 1.0]), np.array([0.0, 0.0]), np.array([0.0, 0.0]))
    noise = NoiseModel(relative={}, absolute={"torque_mean": 1.0, "speed_std": 1.0})
    for flag, side in ((True, 1), (False, -1)):
        obs = SummaryStatistics({"torque_mean": 1.0, "speed_std": 1.0}, stick_slip=flag)
        res = calibrate(None, obs, noise=noise, surrogate=sur, n_steps=400, random_state=2)
        mass_high = float(np.mean(res.samples[:, 0] > 0.5))
        assert side * (mass_high - 0.5) > 0.4  # 0.98 of the mass on the flagged side


def test_split_rhat_detects_chains_that_disagree():
    rng = np.random.default_rng(0)
    same = rng.normal(size=(500, 8, 1))
    apart = same + np.arange(8)[None, :, None]
    assert split_rhat(same)[0] < 1.02
    assert split_rhat(apart)[0] > 1.5
