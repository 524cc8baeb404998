"""The N-D pooled bit-speed law against i.i.d. direct runs of a law no study uses, and its
stated error; the pooled law of an analytic stand-in with a gap between its stick atom and its
slip values.

The direct runs are committed per run (``data/pooled_law_direct.json``, written by
``python bench/pooled_law_check.py run``): no solver here.
"""

from __future__ import annotations

import math
import runpy
from pathlib import Path

import numpy as np
import pytest
from _nd_standin import OMEGA, SPACE, T_GRID, StandInND
from scipy.stats import qmc
from tolerances import (
    POOLED_DIRECT_KS_OVER_NOISE95,
    POOLED_GAP_MASS,
    POOLED_HONEST_FACTOR,
    POOLED_STANDIN_ATOM_ATOL,
    POOLED_STANDIN_KS,
)

from uqdrill.uq import PooledChannel
from uqdrill.uq._nd import QuantileSurrogate, RegimeClassifier, quantile_rows
from uqdrill.uq._propagate_nd import fit_surrogate, propagate_nd

ROOT = Path(__file__).resolve().parents[2]
DATABASE = ROOT / "data" / "nd_sweep_adaptive.h5"
DIRECT = ROOT / "data" / "pooled_law_direct.json"


@pytest.fixture(scope="module")
def check():
    return runpy.run_path(str(ROOT / "bench" / "pooled_law_check.py"), run_name="pooled_law_check")


@pytest.fixture(scope="module")
def comparison(check):
    """The surrogate fitted on the shipped database (a cold fit: about a minute) against the
    committed runs."""
    from uqdrill.sweep import SweepDatabase

    db = SweepDatabase(DATABASE)
    direct = check["load_direct"](DIRECT)
    rows = direct["quantiles"]
    grid = check["grid_of"](rows)
    law = check["check_law"]()
    dist = propagate_nd(db, law, PooledChannel("bit_speed"), random_state=1)
    model = fit_surrogate(db, PooledChannel("bit_speed"))
    u_law = db.space.to_unit(check["draw_points"](4000, db.space, seed=99))
    paired = check["_rows_cdf"](*model.predict(db.space.to_unit(direct["points"])), grid)
    full = check["pooled_cdf"](rows, grid)
    noise = check["bootstrap_noise"](rows, direct["stick_slip"], direct["ssi"], n_boot=300)
    return {
        "db": db,
        "law": law,
        "direct": direct,
        "noise": noise,
        "ks": float(np.max(np.abs(dist.cdf(grid) - full))),
        "ks_paired": float(np.max(np.abs(paired - full))),
        # the error propagate_nd states with the law, else the model's at i.i.d. draws
        "law_error": dist.info.get("ks_error", model.law_error(u_law)),
    }


def test_the_committed_direct_runs_are_iid_draws_of_the_check_law(check):
    direct = check["load_direct"](DIRECT)
    assert direct["quantiles"].shape == (200, 200)
    assert np.all(np.diff(direct["quantiles"], axis=1) >= 0)
    from uqdrill.sweep import SweepDatabase

    expected = check["draw_points"](200, SweepDatabase(DATABASE).space)
    np.testing.assert_allclose(direct["points"], expected, rtol=1e-12)


@pytest.mark.slow
def test_pooled_law_is_within_the_direct_runs_noise(comparison):
    # measured: KS 0.0125 against a 95 % noise quantile of 0.0238 (200 runs)
    assert comparison["ks"] <= POOLED_DIRECT_KS_OVER_NOISE95 * comparison["noise"]["ks_95"]


@pytest.mark.slow
def test_the_stated_error_of_the_pooled_law_is_honest(comparison):
    err, noise = comparison["law_error"], comparison["noise"]
    assert 0 < err < 0.05
    # against the runs: the surrogate's error and the runs' own noise
    assert comparison["ks"] <= POOLED_HONEST_FACTOR * (err + noise["ks_median"])
    # at the runs' own points (no noise of drawing the points): the surrogate's error alone
    assert comparison["ks_paired"] <= POOLED_HONEST_FACTOR * err


@pytest.mark.slow
def test_p_stick_slip_and_mean_ssi_agree_with_the_runs(comparison):
    db, law, direct, noise = (comparison[k] for k in ("db", "law", "direct", "noise"))
    p = propagate_nd(db, law, "stick_slip", n_draws=8000, random_state=1).info
    s = propagate_nd(db, law, "ssi", random_state=1).info
    band_p = 2 * math.hypot(p["probability_error"], noise["p_stick_slip_sd"])
    band_s = 2 * math.hypot(s["mean_error"], noise["mean_ssi_sd"])
    assert abs(p["probability"] - direct["stick_slip"].mean()) <= band_p
    assert abs(s["mean"] - direct["ssi"].mean()) <= band_s


# ---------------------------------------------------------------- analytic stand-in with a gap


def _gap_speed(points):
    """The stand-in's bit speed over t >= 1 s, with every speed below 0.3 Omega put at 0: each
    law has a stick atom (its mass varying with the point) and no value in (0, 0.3 Omega)."""
    w = StandInND(points).channel("bit_speed")[:, T_GRID >= 1.0 - 1e-9]
    return np.where(w < 0.3 * OMEGA, 0.0, w)


def test_the_pooled_law_puts_no_mass_in_a_gap_no_training_law_has():
    points = qmc.scale(qmc.LatinHypercube(d=2, seed=3).random(40), SPACE.lower, SPACE.upper)
    u = SPACE.to_unit(points)
    flags = StandInND(points).derived("stick_slip")
    # the classifier's folds conditioned on its kernel (as the database's surrogates are)
    kernel = RegimeClassifier(0).fit(u, flags, estimate_error=False).model_.kernel_
    clf = RegimeClassifier(0, kernel=kernel).fit(u, flags)
    model = QuantileSurrogate(0).fit(
        u, quantile_rows(_gap_speed(points), 100), flags, classifier=clf
    )
    x = qmc.scale(qmc.Sobol(2, seed=5).random(1024), SPACE.lower, SPACE.upper)
    rows, weights = model.predict(SPACE.to_unit(x))
    values, w = rows.ravel(), np.repeat(weights / weights.sum(), rows.shape[1]) / rows.shape[1]
    # old model (whole quantile rows regressed): 0.008 of the mass in the gap; now none
    assert w[(values > 0.0) & (values < 0.3 * OMEGA)].sum() <= POOLED_GAP_MASS
    exact = np.sort(_gap_speed(x).ravel())
    assert abs(w[values == 0.0].sum() - np.mean(exact == 0.0)) <= POOLED_STANDIN_ATOM_ATOL
    grid = np.linspace(0.0, 2.0 * OMEGA, 2001)
    order = np.argsort(values, kind="stable")
    cum = np.concatenate([[0.0], np.cumsum(w[order])])
    cdf = cum[np.searchsorted(values[order], grid, side="right")]
    ks = np.max(np.abs(cdf - np.searchsorted(exact, grid, side="right") / exact.size))
    assert ks <= POOLED_STANDIN_KS
    assert ks <= POOLED_HONEST_FACTOR * model.law_error(SPACE.to_unit(x))
