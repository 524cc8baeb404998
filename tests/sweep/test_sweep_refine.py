"""Refinement brackets the stand-in's known stick-slip threshold within the tolerance."""

from __future__ import annotations

import numpy as np
import pytest
from _standin import A1_STAR, StandinSolver, standin_params, uniform_grid
from hypothesis import given
from hypothesis import strategies as st

from uqdrill.sweep import SweepDatabase, SweepError, Threshold, refine_sweep, run_sweep
from uqdrill.sweep._refine import MASS_TOL, default_refine_law, refinement_points

A1_TOL = 2e-6


def _coarse(path, a1):
    return run_sweep(
        standin_params(), a1, path, executor="serial", progress=False, simulate=StandinSolver()
    )


def _initial(path, n=11, **kwargs):
    return run_sweep(
        standin_params(),
        uniform_grid(n),
        path,
        executor="thread",
        workers=2,
        progress=False,
        simulate=StandinSolver(**kwargs),
    )


@pytest.mark.slow
def test_refinement_brackets_the_threshold(tmp_path):
    path = tmp_path / "sweep.h5"
    coarse = _initial(path)
    assert coarse.threshold == Threshold(4e-3, 5e-3)  # the grid's own bracket
    summary = refine_sweep(
        standin_params(),
        path,
        a1_tol=A1_TOL,
        derived_tol={},
        executor="thread",
        workers=2,
        progress=False,
        simulate=StandinSolver(),
    )
    threshold = summary.threshold
    assert threshold.lower < A1_STAR <= threshold.upper
    assert threshold.width < A1_TOL
    assert summary.transitions == (threshold,)
    # bisection: log2(1e-3 / A1_TOL) = 9 points, no more
    assert summary.n_refined == int(np.ceil(np.log2(1e-3 / A1_TOL)))
    db = SweepDatabase(path)
    assert db.derived("stick_slip")[db.a1 == threshold.lower][0]
    assert not db.derived("stick_slip")[db.a1 == threshold.upper][0]
    assert f"{threshold.estimate:.6e}" in str(summary)


@pytest.mark.slow
def test_refinement_is_resumable(tmp_path):
    path = tmp_path / "sweep.h5"
    _initial(path)
    first = refine_sweep(
        standin_params(),
        path,
        a1_tol=A1_TOL,
        max_new_points=4,
        derived_tol={},
        executor="serial",
        progress=False,
        simulate=StandinSolver(),
    )
    assert first.n_refined == 4 and first.threshold.width > A1_TOL
    rest = refine_sweep(
        standin_params(),
        path,
        a1_tol=A1_TOL,
        derived_tol={},
        executor="serial",
        progress=False,
        simulate=StandinSolver(),
    )
    assert rest.n_refined == 5 and rest.threshold.width < A1_TOL
    nothing = refine_sweep(
        standin_params(),
        path,
        a1_tol=A1_TOL,
        derived_tol={},
        executor="serial",
        progress=False,
        simulate=StandinSolver(),
    )
    assert nothing.n_refined == 0 and nothing.threshold == rest.threshold


def _refine_steep(path, max_new_points):
    return refine_sweep(
        standin_params(),
        path,
        a1_tol=A1_TOL,
        ssi_tol=np.inf,
        derived_tol={"stick_fraction": 0.02},
        derived_min_width=1e-4,
        max_new_points=max_new_points,
        law=None,
        executor="thread",
        workers=2,
        progress=False,
        simulate=StandinSolver(),
    )


@pytest.mark.slow
def test_steep_derived_quantities_are_refined_until_within_tolerance(tmp_path):
    path = tmp_path / "sweep.h5"
    _initial(path, n=5)  # 2.5e-3 spacing: the stick fraction changes by ~0.1 between neighbours
    summary = _refine_steep(path, max_new_points=200)
    assert 0 < summary.n_refined < 200
    db = SweepDatabase(path)
    fraction, flags = db.derived("stick_fraction"), db.derived("stick_slip")
    same_character = flags[1:] == flags[:-1]
    steep = np.abs(np.diff(fraction)) > 0.02
    wide = np.diff(db.a1) > 1e-4
    assert not np.any(same_character & steep & wide)


def test_refinement_stops_at_the_cap(tmp_path):
    path = tmp_path / "sweep.h5"
    _initial(path, n=5)
    assert _refine_steep(path, max_new_points=6).n_refined == 6
    assert len(SweepDatabase(path)) == 5 + 6


def test_a_failing_midpoint_stops_its_bracket(tmp_path):
    path = tmp_path / "sweep.h5"
    _initial(path)
    summary = refine_sweep(
        standin_params(),
        path,
        a1_tol=A1_TOL,
        derived_tol={},
        executor="serial",
        progress=False,
        simulate=StandinSolver(fail_at=(4.5e-3,)),
    )
    assert summary.n_refined == 1 and summary.n_failed == 1
    assert summary.threshold == Threshold(4e-3, 5e-3)


def test_refinement_needs_two_samples_and_known_names(tmp_path):
    path = tmp_path / "sweep.h5"
    run_sweep(
        standin_params(), [1e-3], path, executor="serial", progress=False, simulate=StandinSolver()
    )
    with pytest.raises(SweepError, match="needs two"):
        refine_sweep(standin_params(), path, progress=False, simulate=StandinSolver())
    with pytest.raises(SweepError, match="cannot refine on"):
        refine_sweep(standin_params(), path, derived_tol={"colour": 1.0}, progress=False)


@given(
    st.lists(st.floats(0.0, 1e-2), min_size=2, max_size=30, unique=True),
    st.lists(st.booleans(), min_size=30, max_size=30),
    st.floats(1e-9, 1e-3),
)
def test_proposed_points_split_neighbour_pairs(a1, flags, a1_tol):
    a1 = np.sort(np.array(a1))
    n = a1.size
    rng = np.random.default_rng(n)
    ssi = rng.uniform(0, 2, n)
    fraction = rng.uniform(0, 1, n)
    character, steep = refinement_points(
        a1,
        np.array(flags[:n]),
        ssi,
        {"stick_fraction": fraction},
        a1_tol=a1_tol,
        ssi_tol=0.5,
        derived_tol={"stick_fraction": 0.1},
        derived_min_width=10 * a1_tol,
    )
    assert not set(character) & set(steep)
    for point in character + steep:
        i = np.searchsorted(a1, point)
        assert 0 < i < n and a1[i - 1] < point < a1[i]
        assert a1[i] - a1[i - 1] > a1_tol
    expected = sum(
        (flags[i] != flags[i + 1] or abs(ssi[i + 1] - ssi[i]) > 0.5) and a1[i + 1] - a1[i] > a1_tol
        for i in range(n - 1)
    )
    assert len(character) == expected


def test_the_default_law_is_the_papers_lognormal():
    from uqdrill.uq.distributions import PAPER_MEAN, PAPER_VARIANCE

    law = default_refine_law()
    assert law.mean() == pytest.approx(PAPER_MEAN, rel=1e-12)
    assert law.var() == pytest.approx(PAPER_VARIANCE, rel=1e-12)


@pytest.mark.slow
def test_refinement_is_weighted_by_the_input_law(tmp_path):
    """No sample is spent where the law has (almost) no mass; the threshold is still bracketed."""
    path = tmp_path / "s.h5"
    _coarse(path, np.linspace(0.0, 0.02, 11))
    law = default_refine_law()
    db = SweepDatabase(path)
    before = set(db.a1)
    summary = refine_sweep(
        standin_params(),
        path,
        a1_tol=A1_TOL,
        ssi_tol=np.inf,
        derived_tol={"ssi": 0.005},
        derived_min_width=1e-4,
        max_new_points=40,
        executor="thread",
        workers=2,
        progress=False,
        simulate=StandinSolver(),
    )
    threshold = summary.threshold  # narrowed from the grid's 2e-3, first in every round
    assert threshold.lower < A1_STAR <= threshold.upper and threshold.width < 1e-4
    db = SweepDatabase(path)
    new = np.array(sorted(set(db.a1) - before))
    assert new.size
    seq = db.info("seq")
    for a, s in zip(db.a1, seq, strict=True):  # each split interval held MASS_TOL or more,
        if a not in new:  # or was the threshold's
            continue
        earlier = np.sort(db.a1[seq < s])
        i = np.searchsorted(earlier, a)
        lo, hi = earlier[i - 1], earlier[i]
        in_threshold = summary.threshold.lower - 1e-3 <= a <= summary.threshold.upper + 1e-3
        assert in_threshold or law.cdf(hi) - law.cdf(lo) >= MASS_TOL
    assert not np.any((new > 0.0) & (new < 1e-3))  # steep there, but without mass
    unweighted = refinement_points(
        db.a1,
        db.derived("stick_slip"),
        db.derived("ssi"),
        {"ssi": db.derived("ssi")},
        a1_tol=A1_TOL,
        ssi_tol=np.inf,
        derived_tol={"ssi": 0.005},
        derived_min_width=1e-4,
    )[1]
    assert any(a < 1e-3 for a in unweighted)  # what weighting saved


def test_a_user_law_moves_the_refinement_and_the_cap_goes_to_the_mass(tmp_path):
    from scipy import stats

    path = tmp_path / "s.h5"
    _coarse(path, np.linspace(0.0, 0.01, 11))
    law = stats.uniform(loc=1e-3, scale=1e-3)
    before = set(SweepDatabase(path).a1)
    refine_sweep(
        standin_params(),
        path,
        a1_tol=2e-3,  # the threshold's 1e-3 bracket is narrow enough: steep refinement only
        ssi_tol=np.inf,
        derived_tol={"ssi": 0.0},
        derived_min_width=2e-4,
        max_new_points=3,
        law=law,
        executor="serial",
        progress=False,
        simulate=StandinSolver(),
    )
    new = sorted(set(SweepDatabase(path).a1) - before)
    assert len(new) == 3 and all(1e-3 < a < 2e-3 for a in new)
    with pytest.raises(SweepError, match="mass_tol"):
        refine_sweep(standin_params(), path, mass_tol=1.5, progress=False)
