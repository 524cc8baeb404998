"""The posterior as a chaospy law goes through the existing propagation; the study runs."""

from __future__ import annotations

import json

import chaospy
import numpy as np
import pytest

from uqdrill.calibrate import calibrate
from uqdrill.calibrate._calibrate import posterior_law
from uqdrill.calibrate._likelihood import NoiseModel
from uqdrill.calibrate._stats import SummaryStatistics
from uqdrill.uq import PooledChannel, SyntheticSweep, propagate
from uqdrill.uq._input import restrict


class LinearStandIn:
    names = ("torque_mean",)
    param_names = ("a1",)
    bounds = np.array([[1e-3, 9e-3]])
    range_ = np.array([[-1e9, 1e9]])

    def predict(self, theta):
        t = np.asarray(theta, dtype=float).reshape(-1, 1)
        return 1e6 * t, np.zeros_like(t)

    def regime(self, theta):
        return np.asarray(theta).reshape(-1) < 4e-3


@pytest.mark.slow
def test_posterior_law_propagates_the_pooled_bit_speed():
    obs = SummaryStatistics({"torque_mean": 5000.0})  # a1 = 5e-3 +- 2e-4
    noise = NoiseModel(relative={}, absolute={"torque_mean": 200.0})
    res = calibrate(None, obs, noise=noise, surrogate=LinearStandIn(), n_steps=400, random_state=0)
    law = posterior_law(res)
    assert isinstance(law, chaospy.Distribution)
    r = restrict(law, 1e-3, 9e-3, truncate=True)
    assert r.mass_outside < 1e-6
    assert float(r.inv(np.array(0.5))) == pytest.approx(5e-3, abs=3e-5)
    db = SyntheticSweep(np.linspace(1e-3, 9e-3, 60))
    out = propagate(db, law, PooledChannel("bit_speed"), method="interpolate", truncate=True)
    prior_out = propagate(
        db, chaospy.Uniform(1e-3, 9e-3), PooledChannel("bit_speed"), method="interpolate"
    )
    # the posterior sits where the synthetic sweep does not stick: no stuck bit, narrower law
    assert out.cdf(np.array([0.5]))[0] < prior_out.cdf(np.array([0.5]))[0]
    assert out.summary()["std"] < prior_out.summary()["std"]


@pytest.mark.slow
def test_calibration_study_runs_small(shipped_db, tmp_path):
    from uqdrill.studies.calibration import main

    result = main(tmp_path, shipped_db, small=True)
    data = json.loads((tmp_path / "calibration_coverage.json").read_text())
    assert data["n_twins"] == result["n_twins"] >= 5
    assert 0.0 <= data["coverage_90"] <= 1.0
    assert (tmp_path / "calibration_coverage.png").stat().st_size > 1000
    widths = {
        c["noise_factor"]: c["median_ci90_width"]
        for c in data["narrowing"]["cases"]
        if c["varied"] == "noise"
    }
    assert widths[0.5] < widths[2.0]
