"""Fast evaluation of the fitted Gaussian processes of `uqdrill.uq._nd` on many points.

A stability map evaluates every surrogate on (design grid) x (law nodes), tens of thousands of
points, and the regime classifier's K-fold models too. All those GPs share one kernel shape
(``ConstantKernel * Matern(nu=2.5) + WhiteKernel``, `uqdrill.uq._nd._gp_kernel`); when the
fold models are conditioned on the full fit's kernel (``RegimeClassifier(kernel=...)``) their
cross-covariance with the query points is a column subset of the full model's, so one kernel
evaluation serves all of them. The cross-covariance is computed in float32 in chunks (the
means are sums of ~1e3 terms of order one: float32 keeps 1e-5 of their scale). Every
evaluation is checked against scikit-learn's own ``predict`` on a few points; a mismatch falls
back to ``predict``.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

#: Query points per chunk of the cross-covariance.
CHUNK = 8192
#: Relative agreement with scikit-learn's ``predict`` required of the fast path.
CHECK_RTOL = 1e-3


def _kernel_parts(kernel: Any) -> tuple[float, NDArray[np.float64]] | None:
    """``(constant, length_scales)`` of ``C * Matern(nu=2.5) + White``, None for another shape
    (``kernel`` a scikit-learn kernel or a `uqdrill.uq._plaingp.PlainGP`)."""
    from uqdrill.uq._plaingp import PlainGP

    if isinstance(kernel, PlainGP):
        return kernel.matern52_parts()
    from sklearn.gaussian_process.kernels import ConstantKernel, Matern, Product, Sum, WhiteKernel

    if not isinstance(kernel, Sum) or not isinstance(kernel.k2, WhiteKernel):
        return None
    prod = kernel.k1
    if not isinstance(prod, Product):
        return None
    c, m = prod.k1, prod.k2
    if not isinstance(c, ConstantKernel) or not isinstance(m, Matern) or m.nu != 2.5:
        return None
    return float(c.constant_value), np.atleast_1d(np.asarray(m.length_scale, dtype=float))


def cross_covariance(
    kernel: Any, u: NDArray[np.float64], x: NDArray[np.float64], dtype: Any = np.float32
) -> NDArray[np.floating[Any]] | None:
    """``(m, n)`` ``k(u, x)`` in ``dtype`` for the kernel shape above (None for another)."""
    parts = _kernel_parts(kernel)
    if parts is None:
        return None
    c, ls = parts
    xs = (x / ls).astype(dtype)
    x2 = np.einsum("ij,ij->i", xs, xs)
    out = np.empty((u.shape[0], x.shape[0]), dtype=dtype)
    root5 = dtype(math.sqrt(5.0))
    for i in range(0, u.shape[0], CHUNK):
        q = (u[i : i + CHUNK] / ls).astype(dtype)
        d2 = np.einsum("ij,ij->i", q, q)[:, None] + x2[None, :] - 2.0 * (q @ xs.T)
        np.maximum(d2, 0.0, out=d2)
        d = np.sqrt(d2) * root5
        out[i : i + CHUNK] = dtype(c) * (1.0 + d + d * d / 3.0) * np.exp(-d)
    return out


def _kernel_of(gp: Any) -> Any:
    """What `cross_covariance` reads the kernel from: a `PlainGP` itself (no scikit-learn),
    else the estimator's fitted kernel."""
    from uqdrill.uq._plaingp import PlainGP

    return gp if isinstance(gp, PlainGP) else gp.kernel_


def _same_kernel(gp: Any, base: Any) -> bool:
    from uqdrill.uq._plaingp import PlainGP

    if isinstance(gp, PlainGP) or isinstance(base, PlainGP):
        return isinstance(gp, PlainGP) and gp.same_kernel(base)
    return bool(gp.kernel_ == base.kernel_)


def _y_scale(gp: Any) -> tuple[float, float]:
    """``(mean, std)`` that ``normalize_y`` removed (``(0, 1)`` without it)."""
    if not getattr(gp, "normalize_y", False):
        return 0.0, 1.0
    return float(np.ravel(gp._y_train_mean)[0]), float(np.ravel(gp._y_train_std)[0])


def gp_means(models: list[Any], u: NDArray[np.float64]) -> list[NDArray[np.float64]]:
    """Posterior means of fitted ``GaussianProcessRegressor`` objects at ``(m, d)`` points.

    Models whose training points are subsets of the first one's and that share its kernel
    reuse its cross-covariance.
    """
    u = np.asarray(u, dtype=float)
    if not models:
        return []
    base = models[0]
    xb = np.asarray(base.X_train_, dtype=float)
    kb = cross_covariance(_kernel_of(base), u, xb)
    out = []
    for gp in models:
        shared = kb if _same_kernel(gp, base) else None
        mean = _fast_mean(gp, u, shared, xb)
        out.append(mean if mean is not None else np.asarray(gp.predict(u), dtype=float))
    return out


def _fast_mean(
    gp: Any,
    u: NDArray[np.float64],
    kb: NDArray[np.floating[Any]] | None,
    xb: NDArray[np.float64],
) -> NDArray[np.float64] | None:
    """The posterior mean from the shared float32 cross-covariance (or its own), checked
    against ``predict`` on a few points; a float64 evaluation when float32 cancels (a kernel
    much wider than the box gives large weights of both signs); None when neither agrees."""
    x = np.asarray(gp.X_train_, dtype=float)
    k = None
    if kb is not None:
        cols = _subset_columns(x, xb)
        if cols is not None:
            k = kb[:, cols]
    if k is None:
        k = cross_covariance(_kernel_of(gp), u, x)
        if k is None:
            return None
    alpha: NDArray[np.float64] = np.asarray(gp.alpha_, dtype=float).reshape(-1)
    y_mean, y_std = _y_scale(gp)
    probe = slice(0, min(8, u.shape[0]))
    ref = np.asarray(gp.predict(u[probe]), dtype=float)
    scale = max(float(np.max(np.abs(ref))), y_std, 1e-12)
    mean: NDArray[np.float64] = (k @ alpha.astype(k.dtype)).astype(float) * y_std + y_mean
    if np.max(np.abs(ref - mean[probe])) <= CHECK_RTOL * scale:
        return mean
    k64 = cross_covariance(_kernel_of(gp), u, x, np.float64)
    assert k64 is not None  # the kernel's shape passed above
    mean = (k64 @ alpha) * y_std + y_mean
    if np.max(np.abs(ref - mean[probe])) <= CHECK_RTOL * scale:
        return mean
    return None


def _subset_columns(x: NDArray[np.float64], xb: NDArray[np.float64]) -> NDArray[np.int64] | None:
    """Indices of the rows of ``x`` in ``xb`` (exact), None when some are missing."""
    if x.shape[1] != xb.shape[1]:
        return None
    lookup = {row.tobytes(): i for i, row in enumerate(np.ascontiguousarray(xb))}
    cols = [lookup.get(row.tobytes()) for row in np.ascontiguousarray(x)]
    if any(c is None for c in cols):
        return None
    return np.asarray(cols, dtype=np.int64)


def gp_mean_std(gp: Any, u: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Posterior mean and standard deviation of one fitted GP at ``(m, d)`` points
    (scikit-learn's ``predict``: its triangular solve dominates, nothing to share)."""
    mean, std = gp.predict(np.asarray(u, dtype=float), return_std=True)
    return np.asarray(mean, float), np.asarray(std, float)
