"""The posterior cache of `uqdrill.calibrate.calibrate`: the same log posterior (likelihood,
surrogate, observed statistics, noise, prior), sampler settings and integer seed give the same
chain, read back instead of sampled; any other input samples again; the convergence checks
and the output files are the same numbers and bytes as a fresh run's."""

from __future__ import annotations

import numpy as np
import pytest
from test_calibrate_nd import NAMES, SIGMA, LinearStandIn, _mu

from uqdrill import _cache
from uqdrill.calibrate import _calibrate, calibrate
from uqdrill.calibrate._likelihood import NoiseModel
from uqdrill.calibrate._stats import SummaryStatistics


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("UQDRILL_CACHE", str(folder))
    return folder


def _run(y_shift=0.0, seed=4, n_steps=600):
    wob = 1e5
    y = _mu(np.r_[4e-3, 1480.0, wob])[0] + np.array([15.0, -10.0, 0.02]) + y_shift
    noise = NoiseModel(relative={}, absolute=dict(zip(NAMES, SIGMA, strict=True)))
    return calibrate(
        None,
        SummaryStatistics(dict(zip(NAMES, y, strict=True))),
        noise=noise,
        surrogate=LinearStandIn(wob, 20.0),
        n_steps=n_steps,
        grid=False,
        random_state=seed,
    )


class _Counting:
    def __init__(self, monkeypatch):
        self.calls = 0
        real = _calibrate.sample_posterior

        def counted(*args, **kwargs):
            self.calls += 1
            return real(*args, **kwargs)

        monkeypatch.setattr(_calibrate, "sample_posterior", counted)


@pytest.mark.slow
def test_the_same_inputs_read_the_chain_back_and_other_inputs_sample_again(cache, monkeypatch):
    counter = _Counting(monkeypatch)
    first = _run()
    assert counter.calls == 1 and first.content_key is not None
    # the chain, with its log posterior values: the best sample is read from them
    assert _cache.cache_info().by_kind.get("calibrate-posterior") == 1
    assert first.mcmc.log_prob is not None and first.mcmc.log_prob.shape == (len(first.samples),)
    lp = first.prior.logpdf(first.samples) + first.likelihood(first.samples)
    np.testing.assert_allclose(first.mcmc.log_prob, lp, rtol=1e-12)  # the sampler's values
    np.testing.assert_array_equal(first.best, first.samples[np.argmax(lp)])
    again = _run()
    assert counter.calls == 1  # read back
    np.testing.assert_array_equal(again.samples, first.samples)
    for name in ("rhat", "ess", "tau"):
        np.testing.assert_array_equal(getattr(again.mcmc, name), getattr(first.mcmc, name))
    assert again.mcmc.problems == first.mcmc.problems
    np.testing.assert_array_equal(again.best, first.best)
    assert again.summary() == first.summary()
    assert again.content_key == first.content_key
    _run(seed=5)  # another seed
    _run(y_shift=1.0)  # other observed statistics: another log posterior
    _run(n_steps=700)  # other sampler settings
    assert counter.calls == 4
    with _cache.cache_disabled():
        fresh = _run()
    assert counter.calls == 5 and fresh.content_key is None
    np.testing.assert_array_equal(fresh.samples, first.samples)  # the cache changes nothing
    diag = fresh.summary()["diagnostics"]
    assert max(diag["rhat"]) < 1.05  # the checks ran on the chain, not on a shortcut


def test_a_seed_that_is_not_an_integer_is_never_cached(cache, monkeypatch):
    counter = _Counting(monkeypatch)
    wob = 1e5
    y = _mu(np.r_[4e-3, 1480.0, wob])[0]
    noise = NoiseModel(relative={}, absolute=dict(zip(NAMES, SIGMA, strict=True)))
    for _ in range(2):
        res = calibrate(
            None,
            SummaryStatistics(dict(zip(NAMES, y, strict=True))),
            noise=noise,
            surrogate=LinearStandIn(wob, 20.0),
            n_steps=300,
            max_steps=300,
            grid=False,
            random_state=np.random.default_rng(1),
        )
        assert res.content_key is None
    assert counter.calls == 2
    assert "calibrate-posterior" not in _cache.cache_info().by_kind


@pytest.mark.slow
def test_the_output_files_of_a_cached_result_are_the_fresh_bytes(cache, tmp_path, monkeypatch):
    first = _run()
    files = first.write(tmp_path / "a")
    with _cache.cache_disabled():
        plain = _run()
        plain_files = plain.write(tmp_path / "b")
    again = _run()
    monkeypatch.setattr("uqdrill.calibrate._plots.plot_prior_posterior", None)
    monkeypatch.setattr("uqdrill.calibrate._plots.plot_pairs", None)
    monkeypatch.setattr("uqdrill.calibrate._plots.plot_statistics", None)  # a drawing fails
    again_files = again.write(tmp_path / "c")
    for name in ("prior_posterior", "statistics", "samples"):
        data = open(files[name], "rb").read()
        assert data == open(plain_files[name], "rb").read()
        assert data == open(again_files[name], "rb").read()
