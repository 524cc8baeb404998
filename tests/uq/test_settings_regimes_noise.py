"""Settings validation, pooling window following the data, interpolation within a regime,
and the bootstrap noise of a pooled Monte Carlo reference."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from conftest import sweep

from uqdrill.uq import SyntheticSweep, propagate
from uqdrill.uq._interpolate import InterpolationPropagator
from uqdrill.uq._propagate import METHODS
from uqdrill.uq._validate import bootstrap_ks_noise
from uqdrill.uq.qoi import ConditionalLaws, PooledChannel, StickDurations

SHIPPED = Path(__file__).resolve().parents[2] / "data" / "paper_sweep.h5"

# --- settings -----------------------------------------------------------------------------


@pytest.mark.parametrize("method", sorted(METHODS))
@pytest.mark.parametrize("mass_tol", [math.nan, -1e-3, 1.5, math.inf, "0.001"])
def test_mass_tol_must_be_a_probability(method, mass_tol, paper_lognormal):
    qoi = "ssi" if method == "gp" else "stick_duration"
    with pytest.raises(ValueError, match=r"mass_tol=.* must be a finite number in \[0, 1\]"):
        propagate(sweep(20), paper_lognormal, qoi, method, mass_tol=mass_tol)


@pytest.mark.parametrize(
    ("method", "setting", "value"),
    [
        ("interpolate", "n_nodes", 0),
        ("interpolate", "n_nodes", 10.5),
        ("interpolate", "n_levels", 0),
        ("interpolate", "bins", -3),
        ("interpolate", "within_regime", "yes"),
        ("pce_piecewise", "order", -1),
        ("pce_piecewise", "max_levels", 0),
    ],
)
def test_every_setting_is_checked_at_fit(method, setting, value, paper_lognormal):
    qoi = "ssi" if method == "gp" else "stick_duration"
    with pytest.raises(ValueError, match=setting):
        propagate(sweep(20), paper_lognormal, qoi, method, truncate=True, **{setting: value})


@pytest.mark.parametrize("method", ["gp", "pce"])
def test_the_surrogate_methods_take_no_estimator_settings(method, paper_lognormal):
    with pytest.raises(TypeError, match="n_nodes"):
        propagate(sweep(20), paper_lognormal, "ssi", method, n_nodes=100)


def test_truncate_must_be_a_boolean(paper_lognormal):
    with pytest.raises(ValueError, match="truncate='no' must be True or False"):
        propagate(sweep(20), paper_lognormal, "stick_duration", "reweight", truncate="no")


@pytest.mark.parametrize(
    "kwargs",
    [
        {"t_end": math.nan},
        {"step": 0.0},
        {"step": -0.1},
        {"t_start": 5.0, "t_end": 2.0},
        {"atom_min_fraction": 0.0},
        {"t_start": "1"},
    ],
)
def test_pooled_channel_settings_are_checked(kwargs):
    with pytest.raises(ValueError, match="PooledChannel"):
        PooledChannel(**kwargs)


def test_pooling_window_follows_a_short_database(paper_lognormal):
    short = SyntheticSweep(np.linspace(1e-3, 9e-3, 40), t_grid=np.round(np.arange(501) * 0.1, 12))
    assert PooledChannel().window(short.t) == (1.0, 50.0, 0.1)
    pooled = PooledChannel()._pool(short.t, short.channel("bit_speed"))
    np.testing.assert_array_equal(pooled, short.channel("bit_speed")[:, 10:])  # 1:0.1:50
    law = propagate(short, paper_lognormal, "bit_speed", truncate=True)
    assert np.isfinite(law.mean)
    with pytest.raises(ValueError, match="not inside the stored time range"):
        PooledChannel(t_end=100.0).conditional(short)  # an explicit window is kept


def test_window_before_the_grid_end_is_refused():
    with pytest.raises(ValueError, match="t_start=1 s"):
        PooledChannel().window(np.array([0.0, 0.5, 1.0]))


# --- interpolation within a regime ----------------------------------------------------------


def _two_regimes():
    # 3 long stick phases at the left end, one short phase at the right end
    return ConditionalLaws.from_samples(
        [1e-3, 2e-3, 3e-3, 4e-3],
        [[10.0, 10.5, 11.0], [9.0, 9.5, 10.0], [1.0], [0.8]],
        [{}, {}, {}, {}],
        {},
        name="stick_duration",
        unit="s",
        regime=[3, 3, 1, 1],
    )


def test_no_phase_is_invented_across_a_change_of_the_number_of_phases(paper_lognormal):
    laws = _two_regimes()
    new = InterpolationPropagator(truncate=True).fit(laws, paper_lognormal, None)
    old = InterpolationPropagator(truncate=True, within_regime=False).fit(
        laws, paper_lognormal, None
    )
    _, q_old = old.conditional_at([2.4e-3])
    _, q_new = new.conditional_at([2.4e-3, 2.6e-3])
    assert 4.0 < q_old.max() < 9.0  # the blend makes phases that occur at neither end
    np.testing.assert_array_equal(q_new[0], new.quantiles_[1])  # nearer end: 3 phases
    np.testing.assert_array_equal(q_new[1], new.quantiles_[2])  # nearer end: 1 phase
    # within a regime, interpolation is unchanged
    _, a = new.conditional_at([1.5e-3, 3.5e-3])
    _, b = old.conditional_at([1.5e-3, 3.5e-3])
    np.testing.assert_allclose(a, b)
    (cell,) = new.unresolved_cells_
    assert (cell["a1_low"], cell["a1_high"], cell["regime_low"], cell["regime_high"]) == (
        2e-3,
        3e-3,
        3,
        1,
    )
    restricted = new.law_
    assert cell["mass"] == pytest.approx(float(np.diff(restricted.cdf(np.array([2e-3, 3e-3])))[0]))
    assert new.distribution_.info["unresolved_mass"] == pytest.approx(cell["mass"])


def test_stick_duration_regime_is_the_number_of_phases():
    laws = StickDurations().conditional(sweep(30))
    assert laws.regime.tolist() == [v.size for v in laws.values]


@pytest.mark.skipif(not SHIPPED.exists(), reason="needs the shipped sweep database")
def test_shipped_database_cells_named_in_the_audit(paper_lognormal):
    from uqdrill.sweep import SweepDatabase

    laws = StickDurations().conditional(SweepDatabase(SHIPPED))
    new = InterpolationPropagator(truncate=True).fit(laws, paper_lognormal, None)
    for a1 in (3.244e-3, 3.0125e-3, 3.84e-4):
        i = int(np.searchsorted(laws.a1, a1)) - 1
        assert laws.regime[i] != laws.regime[i + 1]  # the number of phases changes there
        nearer = i if a1 - laws.a1[i] < laws.a1[i + 1] - a1 else i + 1
        _, q = new.conditional_at([a1])
        own = laws.values[nearer]
        assert own.min() <= q.min() and q.max() <= own.max()  # only phases that occur
    assert len(new.unresolved_cells_) > 0
    assert 0.0 < new.distribution_.info["unresolved_mass"] < 0.2


# --- bootstrap noise ---------------------------------------------------------------------


def _runs(per_run_values):
    n = len(per_run_values)
    return ConditionalLaws.from_samples(
        np.arange(n, dtype=float), per_run_values, [{}] * n, {}, name="x", unit=""
    )


def test_bootstrap_noise_counts_runs_not_pooled_samples():
    rng = np.random.default_rng(5)
    centres = rng.normal(size=200)
    # every run pools 500 identical values: the reference has 200 independent draws
    constant = _runs([np.full(500, c) for c in centres])
    noise = bootstrap_ks_noise(constant, random_state=2)
    assert noise == pytest.approx(0.87 / np.sqrt(200), rel=0.15)
    # runs whose pooled laws are all alike: far less noise than 200 independent values
    alike = _runs([np.sort(rng.normal(size=500)) for _ in range(200)])
    assert bootstrap_ks_noise(alike, random_state=2) < 0.3 * noise


def test_bootstrap_noise_includes_atoms_and_checks_n_boot():
    laws = ConditionalLaws.from_samples(
        np.arange(100, dtype=float),
        [np.empty(0) if i % 2 else [1.0 + i] for i in range(100)],
        [{0.0: 1.0} if i % 2 else {} for i in range(100)],
        {0.0: "no stick phase"},
        name="d",
        unit="s",
    )
    # half the runs are the atom: its probability's bootstrap spread is sqrt(p(1-p)/n) = 0.05
    assert 0.03 < bootstrap_ks_noise(laws, random_state=0) < 0.12
    with pytest.raises(ValueError, match="n_boot"):
        bootstrap_ks_noise(laws, n_boot=0)
