"""The summary surrogate over an N-D sweep: regime-split Gaussian processes, conditioned.

Over a database with several axes (``uqdrill.space``), each summary statistic is regressed by
the N-D surrogate of ``uqdrill.uq`` (:class:`~uqdrill.uq._nd.ScalarSurrogate`: a Gaussian
process per stick-slip regime, Matern 5/2 in the space's unit cube, with one shared
:class:`~uqdrill.uq._nd.RegimeClassifier` giving the probability ``p`` of stick-slip). The
likelihood keeps the two regimes apart (a mixture weighted by ``p``) instead of smearing the
jump of the statistics at the threshold.

The surrogate's own error is the Gaussian process's predictive standard deviation, scaled by
a K-fold cross-validation: per statistic and regime, the held-out residuals divided by the
predicted standard deviations should have unit root-mean-square; when they are larger, the
standard deviation is multiplied by that factor (never by less than 1), so a surrogate that
is wrong by more than it says widens the posterior.

Axes are split into the parameters *inferred* (friction coefficients, by default) and the
ones *conditioned on* (fixed at values the record states, e.g. the weight on bit the driller
set): the surrogate is evaluated at ``(theta, fixed)``.

Prediction goes through :class:`_GPEval`, which evaluates a fitted scikit-learn Gaussian
process with the same formulas as ``GaussianProcessRegressor.predict`` (Rasmussen & Williams,
Alg. 2.1) but without its per-call checks: an MCMC step of 32 walkers costs well under a
millisecond instead of tens.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
from collections.abc import Iterator, Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import solve_triangular

import uqdrill._cache as _cache
from uqdrill._types import CompactSweepReader, FullSweepReader

__all__ = ["NdSummarySurrogate", "fit_nd_surrogate", "friction_axes"]

#: Folds of the cross-validation that scales the surrogate's standard deviation.
CV_FOLDS = 5
#: Version of the fitting rule in the cache keys (`uqdrill._cache`, with the package version).
FIT_FORMAT = "calibrate-nd-2"
#: Kind of this surrogate's entries in a database's shipped pre-fit (`uqdrill.uq._prefit`).
KIND = "calibrate-nd"
#: The modules whose code makes the surrogate's training data and fits its kernels: their
#: digest keys the pre-fit's entries.
FIT_MODULES = ("uqdrill.calibrate._nd", "uqdrill.calibrate._stats", "uqdrill.uq._nd")


def inside_axis(axis: Any, value: float) -> bool:
    """Whether ``value`` lies in the axis's range (to round-off of its span)."""
    span = axis.hi - axis.lo
    return math.isfinite(value) and axis.lo - 1e-9 * span <= value <= axis.hi + 1e-9 * span


def friction_axes(space: Any) -> tuple[str, ...]:
    """The axes of ``space`` that are friction-law coefficients (``bit_torque.a1`` .. ``a5``)."""
    return tuple(
        a.name for a in space.axes if a.path.startswith("bit_torque.a") and a.path[-1].isdigit()
    )


def _matern52(kernel: Any) -> tuple[float, NDArray[np.float64], float] | None:
    """``(variance, length scales, noise)`` of ``C * Matern(nu=2.5) + White``, else None."""
    from sklearn.gaussian_process.kernels import (
        ConstantKernel,
        Matern,
        Product,
        Sum,
        WhiteKernel,
    )

    if not (isinstance(kernel, Sum) and isinstance(kernel.k2, WhiteKernel)):
        return None
    prod = kernel.k1
    if not (
        isinstance(prod, Product)
        and isinstance(prod.k1, ConstantKernel)
        and isinstance(prod.k2, Matern)
        and prod.k2.nu == 2.5
    ):
        return None
    return (
        float(prod.k1.constant_value),
        np.atleast_1d(np.asarray(prod.k2.length_scale, dtype=float)),
        float(kernel.k2.noise_level),
    )


#: Points up to which `NdSummarySurrogate.predict_regimes` runs on one BLAS thread: the
#: products of an MCMC step (32 walkers against ~200 training samples) take a third of the
#: time on one thread as on two (thread hand-over costs more than the work).
SMALL_BATCH = 256
_BLAS: list[Any] = []


@contextlib.contextmanager
def _one_blas_thread() -> Iterator[None]:
    """Limit BLAS to one thread within the block (threadpoolctl, scikit-learn's dependency;
    nothing when it is missing)."""
    if not _BLAS:
        try:
            from threadpoolctl import ThreadpoolController

            _BLAS.append(ThreadpoolController())
        except ImportError:
            _BLAS.append(None)
    if _BLAS[0] is None:
        yield
        return
    with _BLAS[0].limit(limits=1, user_api="blas"):
        yield


class _GPEval:
    """Mean and standard deviation of a fitted ``GaussianProcessRegressor`` (or a constant).

    The same numbers as ``predict(u, return_std=True)``; the usual kernel of ``uqdrill.uq``
    (constant times Matern 5/2 plus white noise) is evaluated directly, any other through
    scikit-learn.
    """

    def __init__(self, model: Any = None, constant: tuple[float, float] | None = None) -> None:
        self.constant = constant
        if model is None:
            return
        self.kernel = model.kernel_
        self.x = np.asarray(model.X_train_, dtype=float)
        self.alpha = np.asarray(model.alpha_, dtype=float).reshape(-1)
        self.l_inv_t = np.ascontiguousarray(
            solve_triangular(model.L_, np.eye(self.x.shape[0]), lower=True).T
        )
        self.y_mean = float(np.asarray(model._y_train_mean).reshape(-1)[0])
        self.y_std = float(np.asarray(model._y_train_std).reshape(-1)[0])
        self.matern = _matern52(self.kernel)
        if self.matern is not None:
            self.xs = self.x / self.matern[1]
            self.kernel = None  # not read again: a cached fit is read back without sklearn

    def _k(self, u: NDArray[np.float64]) -> NDArray[np.float64]:
        if self.matern is None:
            return np.asarray(self.kernel(u, self.x), dtype=float)
        from scipy.spatial.distance import cdist

        c, ls, _ = self.matern
        r = math.sqrt(5.0) * cdist(u / ls, self.xs)
        return c * (1.0 + r + r * r / 3.0) * np.exp(-r)

    def _diag(self, u: NDArray[np.float64]) -> NDArray[np.float64]:
        if self.matern is None:
            return np.asarray(self.kernel.diag(u), dtype=float)
        return np.full(u.shape[0], self.matern[0] + self.matern[2])

    def mean(self, u: NDArray[np.float64]) -> NDArray[np.float64]:
        if self.constant is not None:
            return np.full(u.shape[0], self.constant[0])
        return self.y_std * (self._k(u) @ self.alpha) + self.y_mean

    def __call__(self, u: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        if self.constant is not None:
            m, s = self.constant
            return np.full(u.shape[0], m), np.full(u.shape[0], s)
        k = self._k(u)
        mean = self.y_std * (k @ self.alpha) + self.y_mean
        v = k @ self.l_inv_t
        var = np.maximum(self._diag(u) - np.einsum("ij,ij->i", v, v), 0.0)
        return mean, self.y_std * np.sqrt(var)


class _GPStack:
    """The regressors of one regime that share their training points and the usual kernel,
    evaluated together: the same operations as each :class:`_GPEval` (its own ``cdist``),
    on stacked arrays, so the numbers are each one's (an MCMC step evaluates every statistic
    of both regimes on a few dozen walkers: the calls, not the arithmetic, cost the time)."""

    def __init__(self, parts: Sequence[_GPEval]) -> None:
        self.parts = list(parts)
        self.x = self.parts[0].x
        self.ls = [p.matern[1] for p in self.parts if p.matern is not None]
        self.xs = [p.xs for p in self.parts]
        self.c = np.array([p.matern[0] for p in self.parts if p.matern is not None])
        self.diag = np.array([p.matern[0] + p.matern[2] for p in self.parts if p.matern])
        self.alpha = np.stack([p.alpha for p in self.parts])[:, :, None]
        self.l_inv_t = np.stack([p.l_inv_t for p in self.parts])
        self.y_mean = np.array([p.y_mean for p in self.parts])
        self.y_std = np.array([p.y_std for p in self.parts])

    @staticmethod
    def fits(part: _GPEval) -> bool:
        return part.constant is None and part.matern is not None

    def __call__(self, u: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(mean (s, m), std (s, m))`` of the stacked regressors at ``(m, D)`` points."""
        from scipy.spatial.distance import cdist

        r = np.stack([cdist(u / ls, xs) for ls, xs in zip(self.ls, self.xs, strict=True)])
        r *= math.sqrt(5.0)
        k = self.c[:, None, None] * (1.0 + r + r * r / 3.0) * np.exp(-r)
        mean = self.y_std[:, None] * np.matmul(k, self.alpha)[:, :, 0] + self.y_mean[:, None]
        v = np.matmul(k, self.l_inv_t)
        var = np.maximum(self.diag[:, None] - np.einsum("sij,sij->si", v, v), 0.0)
        return mean, self.y_std[:, None] * np.sqrt(var)


def _part_eval(part: Any) -> _GPEval:
    """A :class:`_GPEval` of one regime's regressor of a ``ScalarSurrogate``."""
    if part.const_ is not None:
        return _GPEval(constant=(float(part.const_[0]), float(part.const_[1])))
    return _GPEval(part.model_)


class NdSummarySurrogate:
    """Summary statistics over an N-D space, per regime, evaluated at ``(theta, fixed)``.

    Parameters
    ----------
    space : uqdrill.space.ParameterSpace
        The database's space.
    infer : sequence of str
        Axes inferred (the posterior's parameters), in the order of ``theta``.
    fixed : mapping
        Every other axis -> its value (SI), conditioned on.
    random_state : int
        Seed of the Gaussian processes' optimiser.

    Attributes (after :meth:`fit`)
    -------------------------------
    names, param_names, bounds, range_ : see ``uqdrill.calibrate._surrogate``
    cv_scale_ : ndarray (2, k)
        Factor on the GP standard deviation per regime (row 0: no stick-slip, 1: stick-slip)
        and statistic, from the K-fold check (>= 1).
    cv_rmse_ : ndarray (2, k)
        K-fold root-mean-square error per regime and statistic (statistic's unit).
    classifier_error_ : float
        K-fold misclassification rate of the regime classifier (nan if not estimated).
    """

    #: A digest of what the fit is (`fit_nd_surrogate`'s cache key), when it came through the
    #: cache: a calibration's posterior is keyed by it.
    content_key: str | None = None

    def __init__(
        self,
        space: Any,
        *,
        infer: Sequence[str],
        fixed: Mapping[str, float] | None = None,
        random_state: int = 0,
    ) -> None:
        fixed = dict(fixed or {})
        names = list(space.names)
        unknown = [n for n in [*infer, *fixed] if n not in names]
        if unknown:
            raise ValueError(f"the database has no axis {unknown}; its axes are {names}")
        both = sorted(set(infer) & set(fixed))
        if both:
            raise ValueError(f"{both} are both inferred and fixed; give each axis one role")
        missing = [n for n in names if n not in infer and n not in fixed]
        if missing:
            raise ValueError(
                f"the database's axes {missing} are neither inferred nor fixed; infer them or "
                "give their values"
            )
        if not infer:
            raise ValueError("nothing to infer: name at least one parameter")
        for n, v in fixed.items():
            axis = space.axis(n)
            if not inside_axis(axis, v):
                raise ValueError(
                    f"{n} = {v:g} {axis.units} lies outside the database's range "
                    f"[{axis.lo:g}, {axis.hi:g}] {axis.units}"
                )
        self.space = space
        self.param_names: tuple[str, ...] = tuple(infer)
        self.fixed = {n: float(v) for n, v in fixed.items()}
        self.random_state = random_state
        self._cols = np.array([names.index(n) for n in self.param_names])
        self._base = np.zeros(len(names))
        for n, v in self.fixed.items():
            self._base[names.index(n)] = v
        self.bounds = np.array([[space.axis(n).lo, space.axis(n).hi] for n in self.param_names])

    def fit(
        self,
        points: ArrayLike,
        values: ArrayLike,
        regimes: ArrayLike,
        names: Sequence[str],
        *,
        classifier_error: bool = False,
        kernels: Mapping[str, Any] | None = None,
    ) -> NdSummarySurrogate:
        """Fit on the samples ``points (n, D)`` (SI), ``values (n, k)``, ``regimes (n,)``.

        ``kernels``: the fitted kernels of an earlier fit on the same samples
        (`fitted_kernels_`), conditioned on instead of optimised: the same surrogate (the
        classifier's kernel is not used with ``classifier_error``, whose K-fold fits optimise
        their own)."""
        from sklearn.model_selection import KFold

        from uqdrill.uq.surrogates import RegimeClassifier, ScalarSurrogate, plainify

        u = self.space.to_unit(self.space.check_points(points))
        values = np.asarray(values, dtype=float).reshape(u.shape[0], -1)
        regimes = np.asarray(regimes, dtype=bool).reshape(-1)
        self.names = tuple(names)
        with np.errstate(all="ignore"):
            self.range_ = np.column_stack([np.nanmin(values, 0), np.nanmax(values, 0)])
        given = dict(kernels) if kernels is not None else {}
        if len(given.get("statistics", ())) != len(self.names):
            given = {}
        clf_kernel = None if classifier_error else given.get("classifier")
        clf = RegimeClassifier(self.random_state, kernel=clf_kernel).fit(
            u, regimes, estimate_error=classifier_error
        )
        chosen: dict[str, Any] = {
            "classifier": None if clf.model_ is None else clf.model_.kernel_,
            "statistics": [],
        }
        self.classifier_error_ = float(clf.cv_error_)
        self._clf = None if clf.constant_ is not None else _GPEval(clf.model_)
        self._clf_constant = clf.constant_
        k = len(self.names)
        self._parts: list[list[_GPEval]] = [[], []]
        self.cv_scale_ = np.ones((2, k))
        self.cv_rmse_ = np.full((2, k), np.nan)
        folds = list(KFold(CV_FOLDS, shuffle=True, random_state=0).split(u))
        for j in range(k):
            stat_kernels = given["statistics"][j] if given else None
            sur = ScalarSurrogate("gp", random_state=self.random_state, kernels=stat_kernels).fit(
                u, values[:, j], regimes, classifier=clf, estimate_error=False
            )
            chosen["statistics"].append(sur.fitted_kernels())
            parts = {g: sur.parts_[g] for g in (False, True)}
            for g in (False, True):
                if parts[g].n_ == 0:  # no sample in that regime: the other one stands in
                    parts[g] = parts[not g]
            for g in (False, True):
                self._parts[int(g)].append(_part_eval(parts[g]))
            fold_kernels = {
                g: p.model_.kernel_ for g, p in sur.parts_.items() if p.const_ is None and p.n_
            }
            z: dict[bool, list[float]] = {False: [], True: []}
            r: dict[bool, list[float]] = {False: [], True: []}
            for tr, te in folds:
                part = ScalarSurrogate("gp", kernels=fold_kernels).fit(
                    u[tr], values[tr, j], regimes[tr], classifier=clf, estimate_error=False
                )
                for g in (False, True):
                    sel = te[(regimes[te] == g) & np.isfinite(values[te, j])]
                    fitted = part.parts_[g] if part.parts_[g].n_ else part.parts_[not g]
                    if sel.size == 0 or fitted.n_ == 0:
                        continue
                    m, s = _part_eval(fitted)(u[sel])
                    resid = values[sel, j] - m
                    r[g] += resid.tolist()
                    z[g] += (resid / np.maximum(s, 1e-12 * (np.abs(m) + 1.0))).tolist()
            for g in (False, True):
                if z[g]:
                    self.cv_scale_[int(g), j] = max(1.0, float(np.sqrt(np.mean(np.square(z[g])))))
                    self.cv_rmse_[int(g), j] = float(np.sqrt(np.mean(np.square(r[g]))))
        self.n_samples_ = int(u.shape[0])
        # kept as plain trees: a cached fit is read back without scikit-learn
        self.fitted_kernels_ = plainify(chosen)
        return self

    def conditioned(self, fixed: Mapping[str, float]) -> NdSummarySurrogate:
        """The same fitted surrogate conditioned on other values of the fixed axes (the
        regressions are over the whole space, so nothing is refitted)."""
        import copy

        if set(fixed) != set(self.fixed):
            raise ValueError(f"give values of {sorted(self.fixed)}, not {sorted(fixed)}")
        probe = NdSummarySurrogate(self.space, infer=self.param_names, fixed=fixed)
        out = copy.copy(self)
        out.fixed = probe.fixed
        out._base = probe._base
        return out

    def unit(self, theta: ArrayLike) -> NDArray[np.float64]:
        """The unit-cube points of ``(theta, fixed)``, ``(m, D)``."""
        t = np.asarray(theta, dtype=float).reshape(-1, len(self.param_names))
        full = np.tile(self._base, (t.shape[0], 1))
        full[:, self._cols] = t
        return np.asarray(self.space.to_unit(full), dtype=float)

    def probability(self, theta: ArrayLike) -> NDArray[np.float64]:
        """Probability of stick-slip at ``theta (m, d)``: ``(m,)``."""
        u = self.unit(theta)
        if self._clf is None:
            return np.full(u.shape[0], float(self._clf_constant or 0.0))
        return np.clip(0.5 * (self._clf.mean(u) + 1.0), 0.0, 1.0)

    def predict_regimes(
        self, theta: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """``(p (m,), mean (2, m, k), std (2, m, k))``: row 0 without, row 1 with stick-slip."""
        u = self.unit(theta)
        if u.shape[0] <= SMALL_BATCH:  # an MCMC step: the products are small
            with _one_blas_thread():
                return self._predict_regimes(u)
        return self._predict_regimes(u)

    def _predict_regimes(
        self, u: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        p = (
            np.full(u.shape[0], float(self._clf_constant or 0.0))
            if self._clf is None
            else np.clip(0.5 * (self._clf.mean(u) + 1.0), 0.0, 1.0)
        )
        k = len(self.names)
        mean = np.empty((2, u.shape[0], k))
        std = np.empty_like(mean)
        for g in (0, 1):
            stack, columns = self._stack(g)
            if stack is not None:
                m, s = stack(u)
                mean[g][:, columns] = m.T
                std[g][:, columns] = s.T * self.cv_scale_[g, columns]
            for j in range(k):
                if j in columns:
                    continue
                m, s = self._parts[g][j](u)
                mean[g, :, j] = m
                std[g, :, j] = s * self.cv_scale_[g, j]
        return p, mean, std

    def _stack(self, g: int) -> tuple[_GPStack | None, list[int]]:
        """The stacked evaluator of regime ``g``'s regressors that share the first such one's
        training points (built on first use, not kept in a pickle), and their columns."""
        stacks = self.__dict__.setdefault("_stacks", {})
        if g not in stacks:
            parts = self._parts[g]
            usable = [j for j, part in enumerate(parts) if _GPStack.fits(part)]
            columns = [j for j in usable if np.array_equal(parts[j].x, parts[usable[0]].x)]
            stacks[g] = (
                (_GPStack([parts[j] for j in columns]), columns) if len(columns) > 1 else (None, [])
            )
        return stacks[g]

    def __getstate__(self) -> dict[str, Any]:
        state = dict(self.__dict__)
        state.pop("_stacks", None)  # rebuilt from the parts
        return state

    def predict(self, theta: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Mixture mean and standard deviation over the two regimes, ``(m, k)`` each."""
        p, mean, std = self.predict_regimes(theta)
        w = p[:, None]
        mu = w * mean[1] + (1 - w) * mean[0]
        var = w * std[1] ** 2 + (1 - w) * std[0] ** 2 + w * (1 - w) * (mean[1] - mean[0]) ** 2
        return mu, np.sqrt(var)

    def regime(self, theta: ArrayLike) -> NDArray[np.bool_]:
        """Whether stick-slip is more likely than not at ``theta``: ``(m,)``."""
        return self.probability(theta) > 0.5

    def describe(self) -> dict[str, Any]:
        """The surrogate's settings and error estimates, JSON-able."""
        return {
            "kind": "regime-split Gaussian processes (uqdrill.uq ScalarSurrogate, Matern 5/2)",
            "inferred": list(self.param_names),
            "conditioned_on": dict(self.fixed),
            "n_samples": self.n_samples_,
            "classifier_cv_misclassification": self.classifier_error_,
            "cv_folds": CV_FOLDS,
            "cv_rmse": {
                n: {"no_stick_slip": self.cv_rmse_[0, j], "stick_slip": self.cv_rmse_[1, j]}
                for j, n in enumerate(self.names)
            },
            "cv_sd_scale": {
                n: {"no_stick_slip": self.cv_scale_[0, j], "stick_slip": self.cv_scale_[1, j]}
                for j, n in enumerate(self.names)
            },
        }


def fit_nd_surrogate(
    db: FullSweepReader | CompactSweepReader,
    names: Sequence[str],
    *,
    infer: Sequence[str],
    fixed: Mapping[str, float] | None = None,
    window: tuple[float, float] | None = None,
    statistics: NDArray[np.float64] | None = None,
    **settings: Any,
) -> NdSummarySurrogate:
    """The :class:`NdSummarySurrogate` of ``names`` over an N-D database with full store.

    ``statistics (n, len(names))`` may be passed when already computed
    (:func:`~uqdrill.calibrate.database_statistics` over ``window``); the regime of a sample
    is the database's ``stick_slip``. The fit of a database file is kept in the user's cache
    (`uqdrill._cache`: by its content hash, the statistics, the window, the roles of the axes,
    the settings and the code version), conditioned on ``fixed`` when read back.
    """
    from uqdrill.calibrate._stats import database_statistics
    from uqdrill.uq.surrogates import database_key, note_prefit, prefit_kernels

    probe = NdSummarySurrogate(db.space, infer=infer, fixed=fixed, **settings)  # checks roles
    what = {
        "statistics": list(names),
        "window": None if window is None else [float(w) for w in window],
        "infer": list(probe.param_names),
        "fixed_axes": sorted(probe.fixed),
        "settings": {k: repr(v) for k, v in sorted(settings.items())},
    }

    def fit() -> NdSummarySurrogate:
        values = database_statistics(db, names, window=window) if statistics is None else statistics
        regimes = np.asarray(db.derived("stick_slip"), dtype=bool)
        sur = NdSummarySurrogate(db.space, infer=infer, fixed=fixed, **settings)
        # the shipped pre-fit's kernels (`uqdrill.uq.surrogates.prefit_kernels`) when it has
        # this fit: conditioning on them gives the same surrogate as optimising them
        stored = None if statistics is not None else prefit_kernels(db, KIND, what, FIT_MODULES)
        sur.fit(np.asarray(db.points, dtype=float), values, regimes, names, kernels=stored)
        if stored is None and statistics is None:
            note_prefit(db, KIND, what, FIT_MODULES, sur.fitted_kernels_)
        return sur

    dbk = database_key(db)
    if dbk[0] != "content" or statistics is not None:
        return fit()
    key = {"database": dbk[1], **what}

    def check(obj: Any) -> bool:
        return (
            isinstance(obj, NdSummarySurrogate)
            and obj.n_samples_ == len(db)
            and obj.names == tuple(names)
            and obj.param_names == probe.param_names
        )

    sur = _cache.fitted("calibrate-nd", key, fit, fmt=FIT_FORMAT, check=check)
    out = sur if sur.fixed == probe.fixed else sur.conditioned(probe.fixed)
    # what the fit is, by content: the key of a calibration's posterior (a fresh fit and one
    # read back are the same surrogate, though their objects differ in cached state)
    out.content_key = hashlib.sha256(
        json.dumps({"fit": key, "format": FIT_FORMAT}, sort_keys=True).encode()
    ).hexdigest()
    return out
