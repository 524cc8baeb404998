"""Quantities of interest from the sweep reader interface."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import sweep

from uqdrill.uq import PooledChannel, ScalarDerived, StickDurations, SyntheticSweep, propagate
from uqdrill.uq.qoi import RPM_PER_RAD_S, from_rpm, to_rpm


def test_rpm_helpers():
    assert float(to_rpm(2 * np.pi)) == pytest.approx(60.0)
    np.testing.assert_allclose(from_rpm(to_rpm([0.5, 10.47])), [0.5, 10.47])
    assert RPM_PER_RAD_S == pytest.approx(9.5493, rel=1e-4)


def test_pooled_channel_window_and_atoms():
    db = sweep(11)
    laws = PooledChannel().conditional(db)
    stick = db.a1 < db.a1_star
    counts = np.array([v.size for v in laws.values])
    total = counts + np.round(laws.atom_probs.sum(axis=1) * 991).astype(int)
    np.testing.assert_array_equal(total, 991)  # t = 1:0.1:100
    np.testing.assert_allclose(laws.atom_values, [0.0, db.omega])
    np.testing.assert_array_equal(laws.atom_probs[~stick, 1], 1.0)  # steady: all at omega
    assert np.all(laws.atom_probs[stick, 0] > 0.1)  # stuck bit: speed exactly 0
    assert laws.unit == "rad/s"


def test_pooled_channel_exact_conditional_law():
    db = SyntheticSweep([2e-3])
    (values,) = PooledChannel().conditional(db).values
    amp = float(db.amplitude(2e-3))
    k = np.arange(991)
    expected = db.omega * np.maximum(0.0, 1.0 + amp * np.sin(2 * np.pi * (k + 0.5) / 991))
    np.testing.assert_allclose(values, np.sort(expected[expected > 0.0]))


def test_pooled_channel_off_grid_interpolates_and_bounds():
    db = sweep(3)
    fine = PooledChannel(t_start=1.05, t_end=2.05, step=0.1).conditional(db)
    # off-grid times: the channel interpolated linearly between its stored samples
    times = 1.05 + 0.1 * np.arange(11)
    speed = db.channel("bit_speed")
    for i, values in enumerate(fine.values):
        expected = np.interp(times, db.t, speed[i])
        atoms = [v for v, p in zip(fine.atom_values, fine.atom_probs[i], strict=True) if p > 0]
        np.testing.assert_allclose(np.sort(expected[~np.isin(expected, atoms)]), values)
    with pytest.raises(ValueError, match="not inside the stored time range"):
        PooledChannel(t_end=150.0).conditional(db)


def test_stick_durations_atom_and_weights():
    db = sweep(9)
    laws = StickDurations().conditional(db)
    no_stick = db.a1 >= db.a1_star
    np.testing.assert_array_equal(laws.atom_probs[:, 0], no_stick.astype(float))
    assert laws.atom_labels == ("no stick phase",)
    values, weights, _, probs = laws.mixture(np.full(db.a1.size, 1 / db.a1.size))
    assert weights.sum() + probs.sum() == pytest.approx(1.0)


def test_scalar_derived_and_stick_slip_probability(paper_lognormal):
    db = sweep(150)
    law = propagate(db, paper_lognormal, "stick_slip", "reweight")
    p_stick = float(paper_lognormal.cdf(db.a1_star))
    assert {v for v, _ in law.atoms} == {0.0, 1.0}
    assert law.atom_probability(1.0) == pytest.approx(p_stick, abs=0.01)
    ssi = ScalarDerived("ssi").conditional(db)
    assert ssi.scalar and ssi.atom_values.tolist() == [0.0]
    msd = ScalarDerived("mean_stick_duration").conditional(db)
    assert msd.atom_labels == ("no stick phase",)
    with pytest.raises(ValueError, match="unknown derived quantity"):
        ScalarDerived("energy")


def test_from_results_matches_database():
    db = sweep(7)
    results = [db.simulate(a) for a in db.a1]
    for qoi in (PooledChannel(), StickDurations(), ScalarDerived("ssi")):
        a = qoi.conditional(db)
        b = qoi.conditional_from_results(db.a1, results)
        np.testing.assert_allclose(a.atom_probs, b.atom_probs)
        for x, y in zip(a.values, b.values, strict=True):
            np.testing.assert_allclose(x, y)


def test_gp_needs_scalar(paper_lognormal):
    """The one-axis GP baseline of the accuracy report regresses scalars only."""
    from uqdrill.uq._base import as_qoi
    from uqdrill.uq._report import make_estimator

    with pytest.raises(ValueError, match="scalar QoI"):
        make_estimator("gp").fit(sweep(40), paper_lognormal, as_qoi("bit_speed"))
    with pytest.raises(ValueError, match="unknown method"):
        propagate(sweep(40), paper_lognormal, "bit_speed", "kriging")


def test_infinite_ssi_is_refused_with_a_clear_message():
    from uqdrill.uq import ScalarDerived

    with pytest.raises(ValueError, match="undefined when the mean bit speed"):
        ScalarDerived("ssi")._build(np.array([1e-3, 2e-3]), np.array([0.5, np.inf]))
