"""Stability maps on an analytic stand-in with a known boundary (tests/maps/_map_standin.py)."""

from __future__ import annotations

import numpy as np
import pytest
from _map_standin import (
    OMEGA0,
    RPM,
    SPACE,
    boundary,
    mean_low_quantile_true,
    p_sustained_true,
    pooled_low_quantile_true,
)
from conftest import lognormal
from tolerances import (
    MAP_BAND_COVERAGE,
    MAP_BOUNDARY_RPM,
    MAP_P_ATOL,
    MAP_QUANTILE_REL,
    MAP_QUANTILE_SHARE,
)

from uqdrill.maps import MapError, stability_map
from uqdrill.maps._map import largest_rectangle
from uqdrill.uq import PAPER_MEAN
from uqdrill.uq._joint import JointLaw
from uqdrill.uq._quadrature import positive_mass as _positive_mass


def _truth(m, law):
    w, o = np.meshgrid(m.x, m.y, indexing="ij")
    return p_sustained_true(law, w, o)


@pytest.mark.slow
def test_map_recovers_the_probability_of_sustained_stick_slip(paper_map):
    m = paper_map
    assert m.p_sustained.shape == (60, 60)
    err = np.abs(m.p_sustained - _truth(m, lognormal()))
    assert err.max() <= MAP_P_ATOL
    # the stated band (two standard errors) covers the exact value at its rate
    assert np.mean(err <= m.p_sustained_error) >= MAP_BAND_COVERAGE


@pytest.mark.slow
def test_map_band_is_not_vacuous(paper_map):
    """A band that covers by being wide would make the coverage test meaningless."""
    assert np.median(paper_map.p_sustained_error) < 0.1


@pytest.mark.slow
def test_deterministic_boundary_matches_the_analytic_one(paper_map):
    a1 = paper_map.nominal["a1"]
    assert a1 == pytest.approx(PAPER_MEAN, rel=1e-4)
    for wob in (7e4, 8.5e4, 1e5, 1.15e5):
        # boundary(wob, omega) = a1  <=>  omega = OMEGA0 (3.3e-3 wob / 1e5 / a1)^(1 / 0.7)
        exact = OMEGA0 * (3.3e-3 * wob / 1e5 / a1) ** (1 / 0.7)
        if not SPACE.axis("omega_target").lo < exact < SPACE.axis("omega_target").hi:
            continue
        got = paper_map.deterministic_boundary_at("wob", wob)
        assert got is not None
        assert abs(got - exact) / RPM <= MAP_BOUNDARY_RPM


@pytest.mark.slow
def test_window_is_safe_and_maximal(paper_map):
    win = paper_map.window(0.05)
    assert win.x_range is not None and win.n_cells > 0
    m = paper_map
    ix = (m.x >= win.x_range[0]) & (m.x <= win.x_range[1])
    iy = (m.y >= win.y_range[0]) & (m.y <= win.y_range[1])
    assert ix.sum() * iy.sum() == win.n_cells
    truth = _truth(m, lognormal())[np.ix_(ix, iy)]
    assert truth.max() <= 0.05 + 1e-9  # conservative: P + band <= r, so the truth is <= r too
    relaxed = paper_map.window(0.05, conservative=False)
    assert relaxed.n_cells >= win.n_cells
    assert paper_map.window(0.0).n_cells <= win.n_cells


@pytest.mark.slow
def test_other_fields_are_consistent(paper_map):
    m = paper_map
    for name in ("p_stick", "p_in_band"):
        assert np.all((m.fields[name] >= 0) & (m.fields[name] <= 1))
    # any stick phase is at least as likely as a sustained one (boundary 5 % higher in a1)
    assert np.mean(m.p_stick >= m.p_sustained - 0.03) > 0.97
    # the bit sticks more where stick-slip is likely: the low quantile of its speed falls
    assert np.corrcoef(m.p_sustained.ravel(), m.low_bit_speed.ravel())[0, 1] < -0.5
    assert np.corrcoef(m.p_sustained.ravel(), m.mean_ssi.ravel())[0, 1] > 0.5
    for name in ("mean_ssi", "low_bit_speed", "p_in_band", "p_stick"):
        assert np.all(m.fields[name + "_error"] >= 0)


@pytest.mark.slow
def test_low_bit_speed_is_the_quantile_of_the_pooled_law(paper_map):
    """The 5 % quantile of the mixture over the law of a1 (exact on the stand-in), not the
    law's average of each sample's 5 % quantile, which is far higher where the regime is mixed
    (the atom of a stuck bit at zero speed dominates the pooled law's low tail)."""
    m, law = paper_map, lognormal()
    idx = np.arange(0, 60, 5)
    rel, covered, far_from_mean = [], [], 0
    for i in idx:
        for j in idx:
            exact = pooled_low_quantile_true(law, m.x[i], m.y[j])
            err = abs(m.low_bit_speed[i, j] - exact)
            rel.append(err / m.y[j])
            covered.append(err <= m.low_bit_speed_error[i, j])
            averaged = mean_low_quantile_true(law, m.x[i], m.y[j])
            if abs(averaged - exact) > 0.2 * m.y[j]:  # the two definitions differ here
                far_from_mean += 1
                assert abs(m.low_bit_speed[i, j] - exact) < abs(m.low_bit_speed[i, j] - averaged)
    assert far_from_mean >= 10
    assert np.mean(np.array(rel) <= MAP_QUANTILE_REL) >= MAP_QUANTILE_SHARE
    assert np.mean(covered) >= MAP_BAND_COVERAGE
    assert np.median(m.low_bit_speed_error / m.y[None, :]) < 0.05  # the band is not vacuous


@pytest.mark.slow
def test_variance_moves_the_risk_away_from_the_boundary(standin_db, hyper_file):
    """A wider law spreads the risk: more cells are neither safe nor certain."""
    grid = {"wob": 30, "omega_target": 30}
    kw = {"grid": grid, "hyperparameters": hyper_file, "truncate": True}
    narrow = stability_map(standin_db, {"a1": lognormal(0.25)}, **kw)
    wide = stability_map(standin_db, {"a1": lognormal(4.0)}, **kw)
    mid = lambda m: np.mean((m.p_sustained > 0.05) & (m.p_sustained < 0.95))  # noqa: E731
    assert mid(wide) > mid(narrow)
    err = np.abs(wide.p_sustained - _truth(wide, lognormal(4.0)))
    assert err.max() <= MAP_P_ATOL


@pytest.mark.slow
def test_kernels_file_gives_the_same_map(standin_db, hyper_file, paper_map):
    from uqdrill.maps._models import _CACHE

    _CACHE.clear()
    again = stability_map(standin_db, {"a1": lognormal()}, hyperparameters=hyper_file)
    assert again.info["kernels_from"] == "file"
    np.testing.assert_allclose(again.p_sustained, paper_map.p_sustained, atol=1e-9)


def test_positive_mass_is_exact_for_a_linear_latent():
    levels = (np.arange(32) + 0.5) / 32
    w = np.full(32, 1 / 32)
    for root in (0.02, 0.3, 0.71, 0.97):
        mu = root - levels  # positive below the root
        assert _positive_mass(mu, levels, w) == pytest.approx(root, abs=1e-12)
    # beyond the outer nodes the latent is taken constant: off by at most half a node's mass
    for root in (0.005, 0.995):
        assert abs(_positive_mass(root - levels, levels, w) - root) <= 0.5 / 32


def test_largest_rectangle_against_brute_force():
    rng = np.random.default_rng(0)
    for _ in range(30):
        mask = rng.random((7, 9)) < 0.7
        (i0, i1, j0, j1), n = largest_rectangle(mask)
        best = 0
        for a in range(7):
            for b in range(a, 7):
                for c in range(9):
                    for d in range(c, 9):
                        if mask[a : b + 1, c : d + 1].all():
                            best = max(best, (b - a + 1) * (d - c + 1))
        assert n == best
        if n:
            assert mask[i0 : i1 + 1, j0 : j1 + 1].all() and (i1 - i0 + 1) * (j1 - j0 + 1) == n


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"grid": {"wob": 10}}, "exactly two axis"),
        ({"grid": {"wob": 10, "kp": 10}}, "not an axis"),
        ({"grid": {"wob": (5e4, 1.4e5, 10), "omega_target": 10}}, "not extrapolated"),
        ({"grid": {"wob": [1e5, 9e4], "omega_target": 10}}, "strictly increasing"),
        ({"grid": {"wob": 1, "omega_target": 10}}, "at least 2"),
        ({"grid": {"wob": "many", "omega_target": 10}}, "count"),
        ({"grid": {"a1": 10, "wob": 10}}, "both on the grid and drawn"),
        ({"qoi": "p_everything"}, "unknown map field"),
        ({"n_nodes": 2}, "n_nodes"),
        ({"band": 1.5}, "band"),
        ({"nominal": {"a1": 1.0}}, "outside"),
        ({"design_point": {"wob": 1e5}}, "already on the grid"),
    ],
)
@pytest.mark.slow
def test_bad_grids_and_options_get_clear_errors(standin_db, hyper_file, kwargs, match):
    with pytest.raises(MapError, match=match):
        stability_map(standin_db, {"a1": lognormal()}, hyperparameters=hyper_file, **kwargs)


@pytest.mark.slow
def test_bad_laws_get_clear_errors(standin_db, hyper_file):
    from scipy import stats

    kw = {"hyperparameters": hyper_file, "grid": {"wob": 8, "omega_target": 8}}
    with pytest.raises(MapError, match="truncate it to the box"):
        stability_map(standin_db, {"a1": stats.norm(3e-3, 3e-3)}, **kw)
    with pytest.raises(MapError, match="not an axis"):
        stability_map(standin_db, {"a5": stats.norm(1475, 10)}, **kw)
    with pytest.raises(MapError, match="design axis"):
        stability_map(standin_db, JointLaw({"wob": stats.norm(1e5, 5e3)}), **kw)
    with pytest.raises(MapError, match="JointLaw"):
        stability_map(standin_db, 3.4e-3, **kw)
    # truncated on request: the mass outside is reported
    m = stability_map(standin_db, {"a1": stats.norm(3e-3, 3e-3)}, truncate=True, **kw)
    assert m.info["mass_outside"] > 0.1 and m.info["truncated"]


@pytest.mark.slow
def test_a_univariate_law_is_accepted_for_one_uncertain_axis(standin_db, hyper_file, paper_map):
    m = stability_map(standin_db, lognormal(), hyperparameters=hyper_file)
    np.testing.assert_allclose(m.p_sustained, paper_map.p_sustained, atol=1e-12)


@pytest.mark.slow
def test_plots_are_written(tmp_path, paper_map):
    from uqdrill.maps import plot_map, plot_variance_sensitivity

    p = plot_map(paper_map, tmp_path / "m.png")
    q = plot_map(paper_map, tmp_path / "s.png", field="low_bit_speed")
    r = plot_variance_sensitivity([("1x", paper_map)], tmp_path / "v.png")
    for f in (p, q, r):
        assert f.stat().st_size > 10_000
    files = paper_map.save(tmp_path / "out")
    data = np.load(files["npz"])
    np.testing.assert_array_equal(data["p_sustained"], paper_map.p_sustained)
    with pytest.raises(MapError, match="field"):
        plot_map(paper_map, tmp_path / "x.png", field="nope")


@pytest.mark.slow
def test_fast_gp_means_agree_with_scikit_learn(standin_db, hyper_file):
    from uqdrill.maps._models import fit_map_models
    from uqdrill.uq._fastgp import gp_means

    models = fit_map_models(standin_db, hyperparameters=hyper_file)
    clf = models.sustained
    u = np.random.default_rng(1).random((500, 3))
    gps = [clf.model_, *clf.fold_models_]
    for fast, gp in zip(gp_means(gps, u), gps, strict=True):
        np.testing.assert_allclose(fast, gp.predict(u), atol=1e-3)


@pytest.mark.slow
def test_standin_design_is_valid(standin_db):
    db = standin_db
    assert len(db) == 128 + 6 * 32
    assert db.derived("sustained_stick_slip").mean() == pytest.approx(
        np.mean(db.points[:, 0] < boundary(db.points[:, 1], db.points[:, 2]))
    )


def test_find_slice_takes_only_a_designed_slice():
    from uqdrill.uq._samples import MIN_SLICE, find_slice

    rng = np.random.default_rng(0)
    pts = SPACE.from_unit(rng.random((64, 3)))
    mask, values, cols = find_slice(SPACE, pts)
    assert not mask.any() and values == {} and cols == [1, 2]  # draws never repeat exactly
    on = SPACE.from_unit(rng.random((MIN_SLICE, 3)))
    on[:, 0] = PAPER_MEAN
    mask, values, cols = find_slice(SPACE, np.vstack([pts, on]))
    assert mask.sum() == MIN_SLICE and not mask[:64].any()
    assert values == {"a1": PAPER_MEAN} and cols == [1, 2]
    mask, _, _ = find_slice(SPACE, np.vstack([pts, on[:-1]]))  # one too few: no slice
    assert not mask.any()


@pytest.mark.slow
def test_a_map_without_a_slice_says_where_its_boundary_comes_from(paper_map):
    assert paper_map.info["n_law_samples"] == paper_map.info["n_samples"]
    assert "law's samples" in paper_map.info["deterministic_boundary_from"]


@pytest.mark.slow
def test_a_designed_slice_gives_the_deterministic_boundary(tmp_path):
    """Samples at exactly the nominal a1 straddling the boundary: the map's deterministic
    boundary comes from their own classifier; the law's surrogates see every sample."""
    from _map_standin import StandInMap

    from uqdrill.space import qmc

    wob = np.linspace(7e4, 1.3e5, 8)
    exact = OMEGA0 * (3.3e-3 * wob / 1e5 / PAPER_MEAN) ** (1 / 0.7)
    on = [
        (PAPER_MEAN, w, o * f)
        for w, o in zip(wob, exact, strict=True)
        for f in (0.9, 0.97, 1.03, 1.1)
    ]
    on = np.array(
        [p for p in on if SPACE.axis("omega_target").lo <= p[2] <= SPACE.axis("omega_target").hi]
    )
    db = StandInMap(np.vstack([qmc(SPACE, 64, seed=3), on]))
    m = stability_map(
        db,
        {"a1": lognormal()},
        grid={"wob": 12, "omega_target": 12},
        nominal={"a1": PAPER_MEAN},
        hyperparameters=tmp_path / "k.json",
    )
    assert m.info["n_law_samples"] == len(db)  # the law's surrogates see the slice too
    assert "designed slice" in m.info["deterministic_boundary_from"]
    for w, o in zip(wob, exact, strict=True):
        if SPACE.axis("omega_target").lo < o < SPACE.axis("omega_target").hi:
            got = m.deterministic_boundary_at("wob", w)
            assert got is not None and abs(got - o) / RPM <= MAP_BOUNDARY_RPM
