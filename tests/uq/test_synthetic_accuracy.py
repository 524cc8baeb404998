"""Surrogate accuracy on synthetic sweeps whose output law is known exactly."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import A1_RANGE, TOL, sweep

from uqdrill.uq import PooledChannel, StickDurations, ks_distance, propagate, validate
from uqdrill.uq._base import as_qoi
from uqdrill.uq._report import make_estimator
from uqdrill.uq._threshold import detect_thresholds
from uqdrill.uq._validate import w1_distance

QOIS = ("bit_speed", "stick_duration", "ssi")
GOOD_METHODS = ("reweight", "interpolate", "pce_piecewise")


@pytest.fixture(scope="module")
def errors(paper_lognormal, reference):
    """KS and W1 of every method and QoI at 50, 100 and 200 sweep points."""
    out = {}
    for n in (50, 100, 200):
        db = sweep(n)
        for qoi in QOIS:
            methods = (*GOOD_METHODS, "pce") + (("gp",) if qoi == "ssi" else ())
            for method in methods:
                if method in GOOD_METHODS:
                    law = propagate(db, paper_lognormal, qoi, method)
                else:  # the accuracy report's one-axis baselines, not methods of propagate
                    opts = {"random_state": 0} if method == "gp" else {}
                    estimator = make_estimator(method, **opts)
                    law = estimator.fit(db, paper_lognormal, as_qoi(qoi)).distribution_
                ref = reference(qoi)
                out[n, qoi, method] = (ks_distance(law, ref), w1_distance(law, ref), law)
    return out


def test_reference_matches_closed_form(paper_lognormal, reference):
    db = sweep(2)
    ref = reference("stick_duration")
    y = np.union1d(ref.support, np.linspace(-1.0, 7.0, 801))
    exact = db.exact_stick_duration_cdf(paper_lognormal, y)
    assert np.max(np.abs(ref.cdf(y) - exact)) < 2.0 / 8000  # quadrature error ~1/n_nodes
    p_no_stick = 1.0 - float(paper_lognormal.cdf(db.a1_star))
    assert ref.atom_probability(0.0) == pytest.approx(p_no_stick, rel=1e-3)


@pytest.mark.slow
@pytest.mark.parametrize("qoi", QOIS)
@pytest.mark.parametrize("method", GOOD_METHODS)
def test_error_bounds_at_200(errors, qoi, method):
    ks, w1, _ = errors[200, qoi, method]
    assert ks < TOL["ks_200"]


@pytest.mark.slow
@pytest.mark.parametrize("qoi", ("stick_duration", "ssi"))
@pytest.mark.parametrize("method", GOOD_METHODS)
def test_errors_shrink_with_refinement(errors, qoi, method):
    ks = [errors[n, qoi, method][0] for n in (50, 100, 200)]
    w1 = [errors[n, qoi, method][1] for n in (50, 100, 200)]
    assert ks[2] < 0.5 * ks[0]
    assert w1[2] < 0.5 * w1[0]


@pytest.mark.slow
def test_interpolation_converges_first_order(errors):
    # The threshold cell dominates: KS ~ h p(a1*), halving with each refinement.
    ks = [errors[n, "stick_duration", "interpolate"][0] for n in (50, 100, 200)]
    assert ks[0] > ks[1] > ks[2]
    assert ks[2] < 0.35 * ks[0]


@pytest.mark.slow
def test_bit_speed_mean(errors, reference):
    exact = reference("bit_speed").mean
    for method in GOOD_METHODS:
        law = errors[200, "bit_speed", method][2]
        assert abs(law.mean - exact) < TOL["mean_rel_200"] * exact


@pytest.mark.slow
def test_global_pce_fails_at_threshold(errors):
    """The global expansion cannot represent the jump: it does not converge as the sweep is
    refined, while the piecewise one does (shown, not hidden)."""
    for qoi in ("stick_duration", "ssi"):
        glob = [errors[n, qoi, "pce"][0] for n in (50, 100, 200)]
        piece = [errors[n, qoi, "pce_piecewise"][0] for n in (50, 100, 200)]
        assert glob[2] > 0.7 * glob[0]  # no convergence
        assert glob[2] > 5.0 * piece[2]
        assert glob[2] < TOL["ks_200_any"]
    # the atom "no stick" and the mean of the pooled speed are biased by the Gibbs overshoot
    g = errors[200, "bit_speed", "pce"][2]
    p = errors[200, "bit_speed", "pce_piecewise"][2]
    omega = g.atoms[-1][0]
    exact_steady = errors[200, "bit_speed", "reweight"][2].atom_probability(omega)
    assert abs(g.atom_probability(omega) - exact_steady) > 5 * abs(
        p.atom_probability(omega) - exact_steady
    )


@pytest.mark.slow
def test_atoms_preserved(errors, reference):
    for method in (*GOOD_METHODS, "pce"):
        law = errors[200, "bit_speed", method][2]
        ref = reference("bit_speed")
        assert [v for v, _ in law.atoms] == [v for v, _ in ref.atoms]  # 0 (stick), omega
        law = errors[200, "stick_duration", method][2]
        assert law.atom_labels[0.0] == "no stick phase"
        assert law.pdf(0.0) == 0.0 or law.pdf(0.0) < 1.0 / law.continuous_mass
        tol = 0.02 if method == "pce" else 0.005
        assert law.atom_probability(0.0) == pytest.approx(
            reference("stick_duration").atom_probability(0.0), abs=tol
        )


def test_threshold_detected():
    db = sweep(101)
    (split,) = detect_thresholds(db)
    h = db.a1[1] - db.a1[0]
    assert abs(split - db.a1_star) <= h
    laws = StickDurations().conditional(db)
    (split2,) = detect_thresholds(laws)
    assert split2 == pytest.approx(split)


def test_mass_outside_error_and_truncate(paper_lognormal):
    narrow = sweep(2).at(np.linspace(2.5e-3, 5.0e-3, 60))
    with pytest.raises(ValueError, match=r"probability 0\.\d+ outside the sweep range"):
        propagate(narrow, paper_lognormal, "stick_duration")
    law = propagate(narrow, paper_lognormal, "stick_duration", truncate=True)
    outside = float(paper_lognormal.cdf(2.5e-3) + 1 - paper_lognormal.cdf(5.0e-3))
    assert law.mass_outside == pytest.approx(outside, rel=1e-9)
    # truncation conditions the input law on the range: no stick phase iff a1 >= a1*, so
    # P(no stick) = P(a1 >= a1* | range), up to the threshold cell (h p(a1*) ~ 0.01 here)
    cdf = paper_lognormal.cdf
    inside = float(cdf(5.0e-3) - cdf(2.5e-3))
    exact = float(cdf(5.0e-3) - cdf(narrow.a1_star)) / inside
    assert law.atom_probability(0.0) == pytest.approx(exact, abs=0.01)
    # ... which the unconditioned probability would miss by more than the tolerance
    assert exact - float(cdf(5.0e-3) - cdf(narrow.a1_star)) > 0.03
    # below the tolerance: no error, amount still reported
    wide = sweep(60)
    law = propagate(wide, paper_lognormal, "stick_duration")
    assert 0.0 < law.mass_outside < 1e-3


def test_validate_against_direct_monte_carlo(paper_lognormal):
    from uqdrill.uq import direct_monte_carlo

    db = sweep(200)
    rng = np.random.default_rng(12345)
    mc = direct_monte_carlo(db.simulate, paper_lognormal, 400, rng, PooledChannel())
    law = propagate(db, paper_lognormal, "bit_speed", "interpolate", truncate=True)
    report = validate(law, mc, random_state=1)
    assert report.n_reference == 400
    assert report.ks_noise_method.startswith("bootstrap over runs")
    # the pooled reference's noise comes from its 400 runs, not its 400 x 991 time samples,
    # and is far below 0.87/sqrt(n) since a run's pooled law varies smoothly with a1
    assert 1e-3 < report.ks_noise < 0.5 * 0.87 / np.sqrt(400)
    assert report.ks < 3.0 * report.ks_noise
    for level, error in report.quantile_errors.items():
        p = float(level)
        assert error == law.quantile(p) - mc.distribution.quantile(p)


def test_range_is_what_conftest_says():
    assert tuple(sweep(3).a1[[0, -1]]) == A1_RANGE
