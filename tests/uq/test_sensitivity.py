"""Sobol indices against the Ishigami function's exact values; sparse PCE on known polynomials."""

from __future__ import annotations

import chaospy
import numpy as np
import pytest
from tolerances import SOBOL_ISHIGAMI_ATOL

from uqdrill.uq._joint import JointLaw
from uqdrill.uq._sensitivity import sobol_indices
from uqdrill.uq._sparse_pce import SparsePCE, legendre_basis

A, B = 7.0, 0.1


def ishigami(x):
    return np.sin(x[:, 0]) + A * np.sin(x[:, 1]) ** 2 + B * x[:, 2] ** 4 * np.sin(x[:, 0])


def ishigami_exact():
    d = A**2 / 8 + B * np.pi**4 / 5 + B**2 * np.pi**8 / 18 + 0.5
    v1 = 0.5 * (1 + B * np.pi**4 / 5) ** 2
    v2 = A**2 / 8
    v13 = B**2 * np.pi**8 * (1 / 18 - 1 / 50)
    return np.array([v1, v2, 0.0]) / d, np.array([v1 + v13, v2, v13]) / d


LAW = JointLaw({f"x{i}": chaospy.Uniform(-np.pi, np.pi) for i in (1, 2, 3)})


@pytest.mark.parametrize(
    ("method", "n"), [("saltelli", 8192), pytest.param("pce", 600, marks=pytest.mark.slow)]
)
def test_ishigami_indices(method, n):
    first, total = ishigami_exact()
    s = sobol_indices(ishigami, LAW, n=n, method=method, pce_order=10, num_resamples=100)
    np.testing.assert_allclose(s.first, first, atol=SOBOL_ISHIGAMI_ATOL)
    np.testing.assert_allclose(s.total, total, atol=SOBOL_ISHIGAMI_ATOL)
    assert np.all(s.first_conf >= 0) and np.all(s.total_conf >= 0)
    assert s.to_dict()["indices"]["x2"]["first"] == pytest.approx(s.first[1])


def test_saltelli_intervals_cover_the_exact_indices():
    first, total = ishigami_exact()
    s = sobol_indices(ishigami, LAW, n=2048, method="saltelli", random_state=5)
    # 95 % intervals: with 6 indices, all covered at 3 half-widths (a generous, failing-able check)
    assert np.all(np.abs(s.first - first) <= 3 * s.first_conf + 1e-3)
    assert np.all(np.abs(s.total - total) <= 3 * s.total_conf + 1e-3)


def test_saltelli_intervals_repeat_for_a_seed_whatever_numpys_global_state():
    runs = []
    for global_seed in (1, 2):
        np.random.seed(global_seed)  # noqa: NPY002 (SALib falls back on the global state)
        runs.append(sobol_indices(ishigami, LAW, n=256, random_state=0, num_resamples=50))
    np.testing.assert_array_equal(runs[0].first_conf, runs[1].first_conf)
    np.testing.assert_array_equal(runs[0].total_conf, runs[1].total_conf)


def test_indices_are_invariant_under_the_marginals():
    """Inputs with other marginals but the same function of their CDFs: same indices."""
    law = JointLaw({"a": chaospy.Uniform(0, 1), "b": chaospy.Normal(0, 1)})

    def f(x):
        from scipy.special import ndtr

        return x[:, 0] + 2.0 * ndtr(x[:, 1]) ** 2

    s = sobol_indices(f, law, n=400, method="pce", pce_order=4)
    # exact: Var(U) = 1/12, Var(2 U^2) = 4 (1/5 - 1/9) = 16/45
    v = np.array([1 / 12, 16 / 45])
    np.testing.assert_allclose(s.first, v / v.sum(), atol=1e-6)
    np.testing.assert_allclose(s.total, v / v.sum(), atol=1e-6)


def test_correlated_laws_and_bad_settings_are_refused():
    corr = JointLaw(
        {"a": chaospy.Uniform(0, 1), "b": chaospy.Uniform(0, 1)},
        correlation=[[1.0, 0.4], [0.4, 1.0]],
    )
    with pytest.raises(ValueError, match="independent inputs"):
        sobol_indices(lambda x: x[:, 0], corr)
    with pytest.raises(ValueError, match="power of two"):
        sobol_indices(ishigami, LAW, n=1000)
    with pytest.raises(ValueError, match="constant"):
        sobol_indices(lambda x: np.zeros(len(x)), LAW, n=256)
    with pytest.raises(ValueError, match="one value per point"):
        sobol_indices(lambda x: np.zeros(3), LAW, n=256)
    with pytest.raises(ValueError, match="method"):
        sobol_indices(ishigami, LAW, method="fast")


def test_legendre_basis_is_orthonormal():
    import itertools

    idx = np.array(list(itertools.product(range(4), range(3))))
    x, w = np.polynomial.legendre.leggauss(8)
    u1, w1 = 0.5 * (x + 1), 0.5 * w
    uu = np.array(list(itertools.product(u1, u1)))
    ww = np.array([a * b for a, b in itertools.product(w1, w1)])
    phi = legendre_basis(uu, idx)
    np.testing.assert_allclose(phi.T @ (phi * ww[:, None]), np.eye(len(idx)), atol=1e-12)


def test_sparse_pce_recovers_a_polynomial_and_reports_its_error():
    rng = np.random.default_rng(0)
    u = rng.random((200, 3))
    y = 1.0 + 3.0 * u[:, 0] - 2.0 * u[:, 1] * u[:, 2] ** 2
    pce = SparsePCE(4).fit(u, y)
    test = rng.random((50, 3))
    exact = 1.0 + 3.0 * test[:, 0] - 2.0 * test[:, 1] * test[:, 2] ** 2
    np.testing.assert_allclose(pce.predict(test), exact, atol=1e-10)
    assert pce.cv_rmse_ < 1e-8
    assert pce.mean_ == pytest.approx(1.0 + 1.5 - 2.0 * 0.5 / 3, abs=1e-10)
    noisy = SparsePCE(4).fit(u, y + rng.normal(0, 0.1, 200))
    assert 0.05 < noisy.cv_rmse_ < 0.2  # cross-validation sees the noise
