"""Sparse polynomial chaos on the unit cube: orthonormal Legendre basis, least-angle fit.

The multi-indices of the candidate basis come from chaospy (``glexindex``: total order with
hyperbolic cross truncation); the basis is the tensor product of shifted Legendre polynomials
``sqrt(2k+1) P_k(2u-1)``, orthonormal for independent uniforms on [0, 1]; the sparse fit is
scikit-learn's cross-validated least-angle regression (``LarsCV``) or orthogonal matching
pursuit (``OrthogonalMatchingPursuitCV``). With an orthonormal basis the mean is the constant
coefficient, the variance the sum of the other squared coefficients, and the Sobol indices sums
of squared coefficients over the multi-indices that involve an input (Sudret 2008).
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["SparsePCE", "legendre_basis"]

SOLVERS = ("lars", "omp")


def legendre_basis(u: ArrayLike, indices: NDArray[np.int64]) -> NDArray[np.float64]:
    """``(n, p)`` values of the orthonormal shifted-Legendre products at ``(n, d)`` points.

    ``indices`` ``(p, d)`` are the polynomial degrees per input of each basis function.
    """
    u = np.atleast_2d(np.asarray(u, dtype=float))
    indices = np.asarray(indices, dtype=np.int64)
    top = int(indices.max(initial=0))
    x = 2.0 * u - 1.0
    # one-dimensional values by the three-term recurrence: vals[k][:, j] = P_k(x_j)
    vals = np.empty((top + 1, *x.shape))
    vals[0] = 1.0
    if top >= 1:
        vals[1] = x
    for k in range(1, top):
        vals[k + 1] = ((2 * k + 1) * x * vals[k] - k * vals[k - 1]) / (k + 1)
    vals *= np.sqrt(2.0 * np.arange(top + 1) + 1.0)[:, None, None]
    out = np.ones((u.shape[0], indices.shape[0]))
    for j in range(u.shape[1]):
        out *= vals[indices[:, j], :, j].T
    return out


class SparsePCE:
    """Sparse Legendre chaos of a scalar function of independent uniforms on [0, 1]^d.

    Follows scikit-learn's estimator contract: settings in ``__init__``, ``fit`` returns
    ``self``, learned state ends in ``_``.

    Parameters
    ----------
    order
        Total order of the candidate basis.
    q
        Hyperbolic truncation norm, ``0 < q <= 1`` (1 = full total order).
    solver
        ``"omp"`` (OrthogonalMatchingPursuitCV, default: as accurate here and ten times
        faster) or ``"lars"`` (LarsCV).
    cv
        Folds of the cross-validation that picks the sparsity and estimates the error.

    Attributes
    ----------
    indices_ : ndarray, shape (p, d)
        The kept multi-indices.
    coef_ : ndarray, shape (p,)
        Their coefficients.
    cv_rmse_ : float
        Root-mean-square K-fold prediction error of the whole fitting procedure.
    """

    def __init__(self, order: int = 6, *, q: float = 1.0, solver: str = "omp", cv: int = 5):
        self.order = order
        self.q = q
        self.solver = solver
        self.cv = cv

    def _model(self, n_samples: int, n_features: int) -> Any:
        from sklearn.linear_model import LarsCV, OrthogonalMatchingPursuitCV

        if self.solver == "lars":
            return LarsCV(fit_intercept=False, cv=self.cv, max_n_alphas=500)
        # the path may go as far as the training folds allow (sklearn's default stops at 10 %
        # of the candidates, too few for a multivariate expansion)
        longest = max(1, min(n_features, n_samples - n_samples // self.cv - 1))
        return OrthogonalMatchingPursuitCV(fit_intercept=False, cv=self.cv, max_iter=longest)

    def _candidates(self, dim: int) -> NDArray[np.int64]:
        import chaospy

        return np.asarray(
            chaospy.glexindex(0, self.order + 1, dim, cross_truncation=self.q), dtype=np.int64
        )

    def fit(self, u: ArrayLike, y: ArrayLike, *, estimate_error: bool = True) -> SparsePCE:
        """Fit on ``(n, d)`` unit-cube points and ``(n,)`` values."""
        if self.solver not in SOLVERS:
            raise ValueError(f"solver={self.solver!r} must be one of {SOLVERS}")
        if isinstance(self.order, bool) or not isinstance(self.order, int) or self.order < 0:
            raise ValueError(f"order must be a non-negative integer, got {self.order!r}")
        if not 0.0 < float(self.q) <= 1.0:
            raise ValueError(f"q must be in (0, 1], got {self.q!r}")
        u = np.atleast_2d(np.asarray(u, dtype=float))
        y = np.asarray(y, dtype=float).reshape(-1)
        if u.shape[0] != y.size:
            raise ValueError(f"{u.shape[0]} points but {y.size} values")
        if u.shape[0] < 2 * self.cv:
            raise ValueError(f"a sparse PCE needs at least {2 * self.cv} points, got {u.shape[0]}")
        if not (np.all(np.isfinite(u)) and np.all(np.isfinite(y))):
            raise ValueError("points and values must be finite")
        cand = self._candidates(u.shape[1])
        coef, keep = self._solve(legendre_basis(u, cand), y)
        self.indices_ = cand[keep]
        self.coef_ = coef[keep]
        self.dim_ = u.shape[1]
        self.cv_rmse_ = self._cv_rmse(u, y, cand) if estimate_error else float("nan")
        return self

    def _solve(
        self, a: NDArray[np.float64], y: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
        """Sparse support by the CV'd path, then an ordinary least-squares refit on it."""
        mean = y.mean()
        scale = y.std() or 1.0
        with warnings.catch_warnings():
            # OMP stops early, as it should, once the kept columns span the data exactly
            warnings.filterwarnings("ignore", "Orthogonal matching pursuit ended prematurely")
            model = self._model(*a.shape).fit(a, (y - mean) / scale)
        keep = np.abs(model.coef_) > 0
        keep[0] = True  # the mean
        coef = np.zeros(a.shape[1])
        coef[keep] = np.linalg.lstsq(a[:, keep], y, rcond=None)[0]
        return coef, keep

    def _cv_rmse(
        self, u: NDArray[np.float64], y: NDArray[np.float64], cand: NDArray[np.int64]
    ) -> float:
        from sklearn.model_selection import KFold

        err = np.empty_like(y)
        for train, test in KFold(self.cv, shuffle=True, random_state=0).split(u):
            coef, keep = self._solve(legendre_basis(u[train], cand), y[train])
            err[test] = legendre_basis(u[test], cand[keep]) @ coef[keep] - y[test]
        return float(np.sqrt(np.mean(err**2)))

    def predict(self, u: ArrayLike) -> NDArray[np.float64]:
        """Values at ``(m, d)`` unit-cube points."""
        return legendre_basis(u, self.indices_) @ self.coef_

    @property
    def mean_(self) -> float:
        zero = np.all(self.indices_ == 0, axis=1)
        return float(self.coef_[zero].sum())

    @property
    def variance_(self) -> float:
        zero = np.all(self.indices_ == 0, axis=1)
        return float(np.sum(self.coef_[~zero] ** 2))

    def sobol(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """First-order and total Sobol indices ``(d,)`` each, from the coefficients."""
        var = self.variance_
        if var <= 0.0:
            raise ValueError("the expansion is constant: its Sobol indices are undefined")
        sq = self.coef_**2
        active = self.indices_ > 0
        only = active & (active.sum(axis=1) == 1)[:, None]
        first = (sq[:, None] * only).sum(axis=0) / var
        total = (sq[:, None] * active).sum(axis=0) / var
        return first, total
