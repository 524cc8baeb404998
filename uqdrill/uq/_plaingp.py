"""A fitted Gaussian process as plain arrays: scikit-learn's predictions without scikit-learn.

A fitted ``GaussianProcessRegressor`` is evaluated from its training points, ``alpha_``, the
Cholesky factor ``L_``, the normalisation of ``y`` and its kernel's hyper-parameters; nothing
else of it is used after the fit. `PlainGP` keeps exactly those (numpy arrays and floats) and
repeats scikit-learn's ``predict`` (version 1.x, ``_gpr.py``) operation by operation, with
the same scipy calls (``cdist``, ``solve_triangular``), so its numbers are scikit-learn's bit
for bit (``tests/uq/test_plain_gp.py`` checks it on every kernel shape the package fits).
What it saves: reading a cached surrogate back no longer imports scikit-learn (with pandas,
joblib and scipy.stats behind it, ~0.6-1 s of every command) nor rebuilds its estimators.

The kernel is a tree of the scikit-learn kernels the package uses (`Sum`, `Product`,
`ConstantKernel`, `Matern` with ``nu`` in 0.5, 1.5, 2.5, inf, `RBF`, `WhiteKernel`), held as
nested tuples; another kernel is left as scikit-learn's (`plain_gp` returns the estimator
unchanged). ``kernel_`` rebuilds the scikit-learn kernel on demand (an import of
scikit-learn, for a refit conditioned on it), from the same floats.

`plainify` replaces, in place, every fitted GP reachable from a surrogate object (its
attributes, lists, tuples and dicts) by its `PlainGP`, and every scikit-learn kernel it was
given to condition on by a `KernelRef` (`as_sklearn_kernel` gives it back for a refit).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["KernelRef", "PlainGP", "as_sklearn_kernel", "plain_gp", "plainify"]

# kernel tree nodes: ("sum", a, b) | ("prod", a, b) | ("const", value, bounds)
# | ("matern", length_scale, bounds, nu) | ("rbf", length_scale, bounds)
# | ("white", noise, bounds)


def _kernel_tree(kernel: Any) -> tuple[Any, ...] | None:
    """The kernel as nested tuples of floats and arrays, None for a shape not handled."""
    from sklearn.gaussian_process import kernels as k

    t = type(kernel)
    if t is k.Sum or t is k.Product:
        a, b = _kernel_tree(kernel.k1), _kernel_tree(kernel.k2)
        if a is None or b is None:
            return None
        return ("sum" if t is k.Sum else "prod", a, b)
    if t is k.ConstantKernel:
        return ("const", kernel.constant_value, kernel.constant_value_bounds)
    if t is k.Matern:
        if kernel.nu not in (0.5, 1.5, 2.5, np.inf):
            return None
        return ("matern", kernel.length_scale, kernel.length_scale_bounds, float(kernel.nu))
    if t is k.RBF:
        return ("rbf", kernel.length_scale, kernel.length_scale_bounds)
    if t is k.WhiteKernel:
        return ("white", kernel.noise_level, kernel.noise_level_bounds)
    return None


def _sklearn_kernel(tree: tuple[Any, ...]) -> Any:
    from sklearn.gaussian_process import kernels as k

    kind = tree[0]
    if kind == "sum":
        return k.Sum(_sklearn_kernel(tree[1]), _sklearn_kernel(tree[2]))
    if kind == "prod":
        return k.Product(_sklearn_kernel(tree[1]), _sklearn_kernel(tree[2]))
    if kind == "const":
        return k.ConstantKernel(tree[1], tree[2])
    if kind == "matern":
        return k.Matern(length_scale=tree[1], length_scale_bounds=tree[2], nu=tree[3])
    if kind == "rbf":
        return k.RBF(length_scale=tree[1], length_scale_bounds=tree[2])
    return k.WhiteKernel(tree[1], tree[2])


def _length_scale(x: NDArray[np.float64], ls: Any) -> Any:
    # scikit-learn's _check_length_scale
    out = np.squeeze(ls).astype(float)
    if np.ndim(out) == 1 and x.shape[1] != out.shape[0]:
        raise ValueError(
            f"Anisotropic kernel must have the same number of dimensions as data "
            f"({out.shape[0]}!={x.shape[1]})"
        )
    return out


def _k(tree: tuple[Any, ...], x: NDArray[np.float64], y: NDArray[np.float64]) -> Any:
    """``k(x, y)`` as scikit-learn's ``kernel(X, Y)`` computes it (``y`` given)."""
    kind = tree[0]
    if kind == "sum":
        return _k(tree[1], x, y) + _k(tree[2], x, y)
    if kind == "prod":
        return _k(tree[1], x, y) * _k(tree[2], x, y)
    if kind == "const":
        value = tree[1]
        return np.full((x.shape[0], y.shape[0]), value, dtype=np.array(value).dtype)
    if kind == "white":
        return np.zeros((x.shape[0], y.shape[0]))
    from scipy.spatial.distance import cdist

    x = np.atleast_2d(x)
    ls = _length_scale(x, tree[1])
    if kind == "rbf":
        d2 = cdist(x / ls, y / ls, metric="sqeuclidean")
        return np.exp(-0.5 * d2)
    nu = tree[3]
    dists = cdist(x / ls, y / ls, metric="euclidean")
    if nu == 0.5:
        return np.exp(-dists)
    if nu == 1.5:
        kk = dists * math.sqrt(3)
        return (1.0 + kk) * np.exp(-kk)
    if nu == 2.5:
        kk = dists * math.sqrt(5)
        return (1.0 + kk + kk**2 / 3.0) * np.exp(-kk)
    return np.exp(-(dists**2) / 2.0)


def _diag(tree: tuple[Any, ...], x: NDArray[np.float64]) -> Any:
    """``diag(k(x, x))`` as scikit-learn's ``kernel.diag(X)`` computes it."""
    kind = tree[0]
    if kind == "sum":
        return _diag(tree[1], x) + _diag(tree[2], x)
    if kind == "prod":
        return _diag(tree[1], x) * _diag(tree[2], x)
    if kind == "const":
        value = tree[1]
        return np.full(x.shape[0], value, dtype=np.array(value).dtype)
    if kind == "white":
        return tree[1] * np.ones(x.shape[0])
    return np.ones(np.asarray(x).shape[0])


def _same_tree(a: Any, b: Any) -> bool:
    if isinstance(a, tuple) and isinstance(b, tuple):
        return len(a) == len(b) and all(_same_tree(x, y) for x, y in zip(a, b, strict=True))
    if isinstance(a, str) or isinstance(b, str):
        return bool(a == b)
    return bool(np.array_equal(np.asarray(a, dtype=object), np.asarray(b, dtype=object)))


class KernelRef:
    """A fitted scikit-learn kernel kept as its tree (a surrogate's ``kernel``/``kernels``
    setting, read only when fitting again): `as_sklearn_kernel` rebuilds it."""

    def __init__(self, tree: tuple[Any, ...]) -> None:
        self.tree = tree

    def __repr__(self) -> str:
        return f"KernelRef({self.tree!r})"


def as_sklearn_kernel(kernel: Any) -> Any:
    """scikit-learn's kernel of a `KernelRef` (the same floats); anything else unchanged."""
    return _sklearn_kernel(kernel.tree) if isinstance(kernel, KernelRef) else kernel


class PlainGP:
    """A fitted ``GaussianProcessRegressor`` as arrays (see the module docstring).

    Attributes (scikit-learn's names): ``X_train_``, ``y_train_``, ``alpha_``, ``L_``,
    ``_y_train_mean``, ``_y_train_std``, ``normalize_y``; ``kernel_`` is scikit-learn's
    fitted kernel, rebuilt on first use.
    """

    def __init__(self, gp: Any, tree: tuple[Any, ...]) -> None:
        self.tree = tree
        self.X_train_ = np.asarray(gp.X_train_)
        self.y_train_ = np.asarray(gp.y_train_)
        self.alpha_ = np.asarray(gp.alpha_)
        self.L_ = np.asarray(gp.L_)
        self._y_train_mean = gp._y_train_mean
        self._y_train_std = gp._y_train_std
        self.normalize_y = bool(gp.normalize_y)

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state.pop("_kernel", None)  # rebuilt from the tree
        return state

    @property
    def kernel_(self) -> Any:
        kern = self.__dict__.get("_kernel")
        if kern is None:
            kern = self.__dict__["_kernel"] = _sklearn_kernel(self.tree)
        return kern

    @property
    def noise_level(self) -> float:
        """``kernel_.k2.noise_level``: the white-noise level of a kernel ``K + White``."""
        tree = self.tree
        if tree[0] == "sum" and tree[2][0] == "white":
            return float(tree[2][1])
        return float(self.kernel_.k2.noise_level)

    def matern52_parts(self) -> tuple[float, NDArray[np.float64]] | None:
        """``(constant, length scales)`` of ``C * Matern(nu=2.5) + White``, else None."""
        t = self.tree
        if t[0] != "sum" or t[2][0] != "white" or t[1][0] != "prod":
            return None
        c, m = t[1][1], t[1][2]
        if c[0] != "const" or m[0] != "matern" or m[3] != 2.5:
            return None
        return float(c[1]), np.atleast_1d(np.asarray(m[1], dtype=float))

    def same_kernel(self, other: Any) -> bool:
        """Whether ``other`` (a `PlainGP`) has the same fitted kernel (scikit-learn's ``==``:
        the same hyper-parameters and bounds)."""
        return isinstance(other, PlainGP) and _same_tree(self.tree, other.tree)

    def predict(self, X: Any, return_std: bool = False) -> Any:
        """scikit-learn's ``predict(X, return_std)`` of the posterior (no ``return_cov``)."""
        x = np.asarray(X, dtype=np.float64)
        if x.ndim == 1:
            x = x.reshape(1, -1) if x.size == self.X_train_.shape[1] else x.reshape(-1, 1)
        k_trans = _k(self.tree, x, self.X_train_)
        y_mean = k_trans @ self.alpha_
        y_mean = self._y_train_std * y_mean + self._y_train_mean
        if y_mean.ndim > 1 and y_mean.shape[1] == 1:
            y_mean = np.squeeze(y_mean, axis=1)
        if not return_std:
            return y_mean
        from scipy.linalg import solve_triangular

        v = solve_triangular(self.L_, k_trans.T, lower=True, check_finite=False)
        y_var = _diag(self.tree, x).copy()
        y_var -= np.einsum("ij,ji->i", v.T, v)
        negative = y_var < 0
        if np.any(negative):
            y_var[negative] = 0.0
        y_var = np.outer(y_var, self._y_train_std**2).reshape(*y_var.shape, -1)
        if y_var.shape[1] == 1:
            y_var = np.squeeze(y_var, axis=1)
        return y_mean, np.sqrt(y_var)


def plain_gp(gp: Any) -> Any:
    """The `PlainGP` of a fitted ``GaussianProcessRegressor``; anything else unchanged."""
    if type(gp).__name__ != "GaussianProcessRegressor" or not hasattr(gp, "alpha_"):
        return gp
    tree = _kernel_tree(gp.kernel_)
    if tree is None:
        return gp
    return PlainGP(gp, tree)


def plainify(obj: Any, _seen: set[int] | None = None) -> Any:
    """``obj`` with every fitted GP reachable from it replaced by its `PlainGP` (in place for
    the package's objects, lists and dicts; a tuple is rebuilt); returns the object."""
    seen = set() if _seen is None else _seen
    if id(obj) in seen:
        return obj
    if type(obj).__name__ == "GaussianProcessRegressor":
        return plain_gp(obj)
    if type(obj).__module__ == "sklearn.gaussian_process.kernels":
        tree = _kernel_tree(obj)
        return obj if tree is None else KernelRef(tree)
    if isinstance(obj, list):
        seen.add(id(obj))
        for i, v in enumerate(obj):
            obj[i] = plainify(v, seen)
        return obj
    if isinstance(obj, tuple):
        return type(obj)(plainify(v, seen) for v in obj) if type(obj) is tuple else obj
    if isinstance(obj, dict):
        seen.add(id(obj))
        for key, v in list(obj.items()):
            obj[key] = plainify(v, seen)
        return obj
    if type(obj).__module__.startswith("uqdrill.") and hasattr(obj, "__dict__"):
        seen.add(id(obj))
        for name, v in list(vars(obj).items()):
            new = plainify(v, seen)
            if new is not v:
                object.__setattr__(obj, name, new)
        return obj
    return obj
