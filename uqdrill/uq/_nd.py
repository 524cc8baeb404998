"""Regime-aware surrogates over an N-D parameter space, and propagation of joint laws.

Everything works in the space's unit cube (`uqdrill.space.ParameterSpace.to_unit`).

- `RegimeClassifier`: a Gaussian process of the regime label (AK-MCS's Kriging of the limit
  state, scikit-learn) with its probability ``p(x)`` of stick-slip and of being wrong: the
  surrogate of the stick-slip flags and the switch of the others.
- `ScalarSurrogate`: a scalar QoI (mean bit speed, SSI, mean stick duration, ROP) regressed by
  a Gaussian process or a sparse PCE *separately in each regime*, so the stick-slip boundary is
  not smeared; the prediction mixes the two by ``p(x)``.
- `QuantileSurrogate`: a distribution-valued QoI (the pooled bit speed): each sample's law as
  its quantile function on fixed levels, reduced by principal components, the component scores
  regressed by Gaussian processes per regime (exact atoms, e.g. a bit stuck at 0 rad/s, by
  their masses apart from the continuous part); the output law is the mixture of the
  predicted laws over draws of the input law, with its own error (`law_error`, a K-fold
  jackknife of the pooled CDF).

Each surrogate reports its own error: K-fold cross-validation (RMSE, misclassification rate,
per-sample KS) and the Gaussian-process predictive standard deviation.
"""

from __future__ import annotations

import contextlib
import math
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "FLAG_QOIS",
    "ND_METHODS",
    "SCALAR_QOIS",
    "QuantileSurrogate",
    "RegimeClassifier",
    "ScalarSurrogate",
]

ND_METHODS = ("gp", "pce")
#: Scalar QoIs of a sample (name -> unit); flags are probabilities once propagated.
SCALAR_QOIS = {
    "mean_bit_speed": "rad/s",
    "ssi": "1",
    "stick_fraction": "1",
    "mean_stick_duration": "s",
    "rop": "m/s",
    "peak_top_torque": "N m",
    "stick_slip": "1",
    "sustained_stick_slip": "1",
}
FLAG_QOIS = ("stick_slip", "sustained_stick_slip")
_CV_FOLDS = 5


def _gp_kernel(dim: int) -> Any:
    from sklearn.gaussian_process.kernels import ConstantKernel, Matern, WhiteKernel

    return ConstantKernel(1.0, (1e-3, 1e3)) * Matern(
        length_scale=np.full(dim, 0.3), length_scale_bounds=(1e-2, 1e2), nu=2.5
    ) + WhiteKernel(1e-6, (1e-10, 1e-1))


def _label_kernel(dim: int) -> Any:
    """Kernel of the regime-label GP: length scales above 0.05 of the cube (left free, a label
    GP interpolates label noise with vanishing length scales and says nothing between the
    samples) and a white-noise term up to the labels' own variance."""
    from sklearn.gaussian_process.kernels import ConstantKernel, Matern, WhiteKernel

    return ConstantKernel(1.0, (1e-2, 1e2)) * Matern(
        length_scale=np.full(dim, 0.3), length_scale_bounds=(0.05, 1e2), nu=2.5
    ) + WhiteKernel(1e-2, (1e-8, 1.0))


@contextlib.contextmanager
def _quiet() -> Iterator[None]:
    """Silence scikit-learn's optimiser notes (a kernel bound reached is not an error)."""
    from sklearn.exceptions import ConvergenceWarning

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ConvergenceWarning)
        yield


class RegimeClassifier:
    """The stick-slip regime over the unit cube, as in AK-MCS: a Gaussian process of the
    regime label (+1 stick-slip, -1 not), the "least-squares classifier" of Rasmussen &
    Williams (sect. 6.5).

    The GP (Matern 5/2, anisotropic, with a white-noise term: near the threshold the label of
    a real drill-string flips between neighbouring samples) estimates the regression function
    ``mu(x) = E[label | x] = 2 p(x) - 1``, so ``p(x) = (mu + 1) / 2`` (clipped to [0, 1]) is the
    probability of stick-slip at ``x``: 0 or 1 away from the boundary, in between where the
    regime is mixed. Its noise-free standard deviation ``sigma`` gives AK-MCS's learning
    function ``U = |mu| / sigma`` and ``Phi(-U)``, the probability that the sign of ``mu`` is
    wrong. It costs a fraction of a Laplace-approximated GP classifier.

    Parameters
    ----------
    random_state
        Seed of the optimiser.
    kernel
        A fitted scikit-learn kernel (e.g. ``model_.kernel_`` of an earlier fit) used as it is:
        the GP is conditioned on the data without optimising its hyperparameters (the K-fold
        models too), which costs a Cholesky factorisation instead of an optimisation. Default
        None: hyperparameters fitted by maximum likelihood.

    Attributes
    ----------
    constant_ : float or None
        The probability when every training sample is in one regime (0 or 1), else None.
    cv_error_ : float
        K-fold misclassification rate.
    cv_wrong_ : ndarray of bool, shape (n,)
        Which training samples the K-fold fits misclassify.
    """

    def __init__(self, random_state: int = 0, *, kernel: Any = None) -> None:
        self.random_state = random_state
        self.kernel = kernel

    def _fit(self, u: NDArray[np.float64], flag: NDArray[np.bool_]) -> Any:
        from sklearn.gaussian_process import GaussianProcessRegressor

        from uqdrill.uq._plaingp import as_sklearn_kernel

        fixed = self.kernel is not None
        with _quiet():
            return GaussianProcessRegressor(
                as_sklearn_kernel(self.kernel) if fixed else _label_kernel(u.shape[1]),
                normalize_y=False,
                optimizer=None if fixed else "fmin_l_bfgs_b",
                random_state=self.random_state,
            ).fit(u, np.where(flag, 1.0, -1.0))

    def fit(
        self, u: ArrayLike, flag: ArrayLike, *, estimate_error: bool = True
    ) -> RegimeClassifier:
        u = np.atleast_2d(np.asarray(u, dtype=float))
        flag = np.asarray(flag, dtype=bool).reshape(-1)
        if u.shape[0] != flag.size:
            raise ValueError(f"{u.shape[0]} points but {flag.size} regime flags")
        self.constant_ = None
        self.cv_wrong_ = np.zeros(flag.size, bool)
        if flag.all() or not flag.any():
            self.constant_ = float(flag.all())
            self.model_ = None
            self.cv_error_ = 0.0
            return self
        self.model_ = self._fit(u, flag)
        self.cv_error_ = self._cv(u, flag) if estimate_error else float("nan")
        return self

    def _cv(self, u: NDArray[np.float64], flag: NDArray[np.bool_]) -> float:
        from sklearn.model_selection import StratifiedKFold

        folds = min(_CV_FOLDS, int(flag.sum()), int((~flag).sum()))
        if folds < 2:
            return float("nan")
        wrong = np.zeros(flag.size, bool)
        self.fold_models_ = []
        for tr, te in StratifiedKFold(folds, shuffle=True, random_state=0).split(u, flag):
            model = self._fit(u[tr], flag[tr])
            wrong[te] = (model.predict(u[te]) > 0) != flag[te]
            self.fold_models_.append(model)
        self.cv_wrong_ = wrong
        return float(wrong.mean())

    def probability_error(self, u: ArrayLike) -> float:
        """Standard error of ``mean(predict_proba(u))`` (the probability of stick-slip over
        the points ``u``, e.g. draws of an input law) owed to the training set.

        The delete-d jackknife over the K folds of the cross-validation (each fit leaves out
        ``n / K`` samples): ``sqrt((K - 1) / K * sum_k (P_k - P_mean)^2)``. It sees how far
        the boundary moves when samples are left out. (The GP's own misclassified mass
        ``mean(Phi(-|mu| / sigma))`` is no error estimate: it underrates a sharp boundary
        resolved by few samples and overrates one resolved by clustered samples; it is the
        fallback only when there are no folds.)
        """
        u = np.atleast_2d(np.asarray(u, dtype=float))
        folds = getattr(self, "fold_models_", [])
        if self.constant_ is not None:
            return 0.0
        if len(folds) < 2:
            return float(np.mean(self.misclassification(u)))
        p = np.array([np.mean(np.clip(0.5 * (_latent(m, u)[0] + 1), 0, 1)) for m in folds])
        k = len(folds)
        return float(np.sqrt((k - 1) / k * np.sum((p - p.mean()) ** 2)))

    def latent(self, u: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(mu, sigma)`` of the GP at ``(m, d)`` unit points, ``sigma`` without the label
        noise (the uncertainty of ``mu`` itself)."""
        u = np.atleast_2d(np.asarray(u, dtype=float))
        if self.constant_ is not None:
            sign = 1.0 if self.constant_ else -1.0
            return np.full(u.shape[0], sign), np.full(u.shape[0], 1e-12)
        return _latent(self.model_, u)

    def predict(self, u: ArrayLike) -> NDArray[np.bool_]:
        """``(m,)`` predicted regime (True: stick-slip)."""
        return self.latent(u)[0] > 0

    def predict_proba(self, u: ArrayLike) -> NDArray[np.float64]:
        """``(m,)`` probability of stick-slip, ``(mu + 1) / 2`` clipped to [0, 1]."""
        return np.clip(0.5 * (self.latent(u)[0] + 1.0), 0.0, 1.0)

    def misclassification(self, u: ArrayLike) -> NDArray[np.float64]:
        """``(m,)`` probability that `predict` is wrong, ``Phi(-|mu| / sigma)``."""
        from scipy.special import ndtr

        mu, sigma = self.latent(u)
        wrong: NDArray[np.float64] = ndtr(-np.abs(mu) / sigma)
        return wrong


def _noise_level(model: Any) -> float:
    """``kernel_.k2.noise_level`` of a label GP (a `PlainGP` says it without scikit-learn)."""
    level = getattr(model, "noise_level", None)
    if isinstance(level, float):
        return level
    return float(model.kernel_.k2.noise_level)


def _latent(model: Any, u: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Mean and noise-free standard deviation of a label GP (its white-noise level removed)."""
    mu, sigma = model.predict(u, return_std=True)
    noise = _noise_level(model)
    var = np.maximum(np.asarray(sigma, float) ** 2 - noise, 1e-24)
    return np.asarray(mu, float), np.sqrt(var)


class _Regressor:
    """GP or sparse PCE of one regime's values; constant when too few samples."""

    def __init__(self, method: str, pce_order: int, random_state: int, kernel: Any = None) -> None:
        self.method = method
        self.pce_order = pce_order
        self.random_state = random_state
        self.kernel = kernel  # a fitted kernel: conditioned on, not optimised (GP only)

    def fit(self, u: NDArray[np.float64], y: NDArray[np.float64]) -> _Regressor:
        self.n_ = y.size
        self.const_ = None
        if y.size < max(8, 2 * u.shape[1] + 2) or np.ptp(y) == 0:
            self.const_ = (float(np.mean(y)) if y.size else 0.0, float(np.std(y)))
            return self
        if self.method == "gp":
            from sklearn.gaussian_process import GaussianProcessRegressor

            from uqdrill.uq._plaingp import as_sklearn_kernel

            fixed = self.kernel is not None
            with _quiet():
                self.model_ = GaussianProcessRegressor(
                    as_sklearn_kernel(self.kernel) if fixed else _gp_kernel(u.shape[1]),
                    normalize_y=True,
                    optimizer=None if fixed else "fmin_l_bfgs_b",
                    n_restarts_optimizer=0,
                    random_state=self.random_state,
                ).fit(u, y)
        else:
            from uqdrill.uq._sparse_pce import SparsePCE

            self.model_ = SparsePCE(self.pce_order).fit(u, y)
        return self

    def predict(self, u: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        if self.const_ is not None:
            return np.full(u.shape[0], self.const_[0]), np.full(u.shape[0], self.const_[1])
        if self.method == "gp":
            mean, std = self.model_.predict(u, return_std=True)
            return np.asarray(mean, float), np.asarray(std, float)
        return self.model_.predict(u), np.full(u.shape[0], self.model_.cv_rmse_)


class ScalarSurrogate:
    """A scalar QoI over the unit cube, one regressor per regime.

    Parameters
    ----------
    method
        ``"gp"`` (Gaussian process, Matern 5/2, anisotropic) or ``"pce"`` (sparse Legendre
        chaos, `uqdrill.uq._sparse_pce.SparsePCE`).
    split
        Fit the two regimes separately (default); False fits one regressor on all samples
        (the smeared baseline).
    pce_order
        Total order of the PCE candidates.
    random_state
        Seed.
    kernels
        ``{True: kernel, False: kernel}``: fitted scikit-learn kernels of the two regimes'
        GPs (``parts_[g].model_.kernel_`` of an earlier fit), used without optimisation (as
        `RegimeClassifier`'s ``kernel``); default None.

    Attributes
    ----------
    classifier_ : RegimeClassifier
    cv_rmse_ : float
        K-fold root-mean-square prediction error of the regressors (the regime classifier
        fitted on all samples; its own K-fold error is ``classifier_.cv_error_``), in the
        QoI's unit.
    """

    def __init__(
        self,
        method: str = "gp",
        *,
        split: bool = True,
        pce_order: int = 4,
        random_state: int = 0,
        kernels: dict[Any, Any] | None = None,
    ) -> None:
        self.method = method
        self.split = split
        self.pce_order = pce_order
        self.random_state = random_state
        self.kernels = kernels

    def fit(
        self,
        u: ArrayLike,
        y: ArrayLike,
        regime: ArrayLike,
        *,
        classifier: RegimeClassifier | None = None,
        estimate_error: bool = True,
    ) -> ScalarSurrogate:
        """Fit on ``(n, d)`` unit points, ``(n,)`` values (NaN where the QoI is undefined, e.g.
        a mean stick duration without stick phases) and ``(n,)`` regime flags."""
        if self.method not in ND_METHODS:
            raise ValueError(f"method={self.method!r} must be one of {ND_METHODS}")
        u = np.atleast_2d(np.asarray(u, dtype=float))
        y = np.asarray(y, dtype=float).reshape(-1)
        regime = np.asarray(regime, dtype=bool).reshape(-1)
        if not (u.shape[0] == y.size == regime.size):
            raise ValueError(f"{u.shape[0]} points, {y.size} values, {regime.size} flags")
        self.classifier_ = classifier or RegimeClassifier(self.random_state).fit(
            u, regime, estimate_error=estimate_error
        )
        defined = np.isfinite(y)
        self.parts_: dict[bool | None, _Regressor] = {}
        groups = (True, False) if self.split else (None,)
        for g in groups:
            sel = defined & (regime == g) if g is not None else defined
            kernel = (self.kernels or {}).get(g)
            self.parts_[g] = _Regressor(self.method, self.pce_order, self.random_state, kernel).fit(
                u[sel], y[sel]
            )
        self.cv_rmse_ = self._cv(u, y, regime) if estimate_error else float("nan")
        return self

    def _cv(
        self, u: NDArray[np.float64], y: NDArray[np.float64], regime: NDArray[np.bool_]
    ) -> float:
        from sklearn.model_selection import KFold

        err = np.full(y.size, np.nan)
        for tr, te in KFold(_CV_FOLDS, shuffle=True, random_state=0).split(u):
            # the classifier's own error is measured by its K-fold check; here the regressors
            # (the folds condition on the full fit's kernels: a Cholesky each, no optimisation)
            part = ScalarSurrogate(
                self.method, split=self.split, pce_order=self.pce_order, kernels=self._kernels()
            ).fit(u[tr], y[tr], regime[tr], classifier=self.classifier_, estimate_error=False)
            err[te] = part.predict(u[te])[0] - y[te]
        return float(np.sqrt(np.nanmean(err**2)))

    def _kernels(self) -> dict[Any, Any] | None:
        """The fitted kernels of the regimes' GPs (None for PCE regressors)."""
        if self.kernels is not None or self.method != "gp":
            return self.kernels
        return self.fitted_kernels()

    def fitted_kernels(self) -> dict[Any, Any]:
        """``{regime: kernel}`` of the regimes' fitted GPs (the ``kernels`` a refit conditions
        on; empty for PCE regressors)."""
        if self.method != "gp":
            return {}
        return {g: part.model_.kernel_ for g, part in self.parts_.items() if part.const_ is None}

    def predict(self, u: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(mean, std)`` at ``(m, d)`` unit points; std combines each regressor's own
        uncertainty and the regime uncertainty ``p (1 - p) (m1 - m0)^2``."""
        u = np.atleast_2d(np.asarray(u, dtype=float))
        if not self.split:
            return self.parts_[None].predict(u)
        p = self.classifier_.predict_proba(u)
        return self.mixture(p, self.parts_[True].predict(u), self.parts_[False].predict(u))

    def mixture(
        self,
        p: NDArray[np.float64],
        stick: tuple[NDArray[np.float64], NDArray[np.float64]],
        steady: tuple[NDArray[np.float64], NDArray[np.float64]],
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Mean and standard deviation of the regime mixture: the stick-slip part's (mean,
        sd) with probability ``p``, the steady part's otherwise; a regime without samples
        takes the other's prediction."""
        (m1, s1), (m0, s0) = stick, steady
        if self.parts_[True].n_ == 0:
            m1, s1 = m0, s0
        if self.parts_[False].n_ == 0:
            m0, s0 = m1, s1
        mean = p * m1 + (1 - p) * m0
        var = p * s1**2 + (1 - p) * s0**2 + p * (1 - p) * (m1 - m0) ** 2
        return mean, np.sqrt(var)


@dataclass(frozen=True)
class _PCA:
    mean: NDArray[np.float64]
    components: NDArray[np.float64]  # (k, m)

    @classmethod
    def fit(cls, q: NDArray[np.float64], keep: float = 0.9999, most: int = 12) -> _PCA:
        mean = q.mean(axis=0)
        if q.shape[0] < 2:
            return cls(mean, np.zeros((0, q.shape[1])))
        _, s, vt = np.linalg.svd(q - mean, full_matrices=False)
        energy = np.cumsum(s**2) / max(np.sum(s**2), 1e-300)
        k = min(most, int(np.searchsorted(energy, keep)) + 1, int(vt.shape[0]))
        return cls(mean, vt[:k])

    def scores(self, q: NDArray[np.float64]) -> NDArray[np.float64]:
        return (q - self.mean) @ self.components.T

    def rows(self, scores: NDArray[np.float64]) -> NDArray[np.float64]:
        return self.mean + scores @ self.components


class QuantileSurrogate:
    """A per-sample law over the unit cube, as quantile functions regressed per regime.

    Each training sample's law (its quantile row) splits into its *atoms* (values that repeat
    exactly in at least 1 % of all the training values, e.g. an exactly stuck bit at 0 rad/s)
    and its *continuous part* (the other values, as a quantile row on the same levels). Per
    regime, the continuous rows are reduced by principal components and the scores regressed
    by Gaussian processes; each atom's mass is a Gaussian process of its own. A predicted law
    is the mixture of the atoms (at their masses) and the predicted continuous part, so it
    puts no mass between an atom and the continuous values, wherever the atom masses of the
    training laws differ (regressing whole quantile rows would: at the levels between two
    samples' atom masses it averages the atom with slip values). Without atoms (a real
    drill-string never sits exactly still) the model is the quantile-row regression itself:
    on the shipped N-D database, against the 200 direct runs of `bench/pooled_law_check.py`,
    it was sharper than regressing the CDFs on a grid or splitting the rows at the stick
    threshold (KS of the pooled law at the runs' own points 0.006, against 0.012 and 0.013).

    Parameters
    ----------
    random_state
        Seed.
    kernels
        ``{(regime, j): kernel}`` for the continuous part's component ``j`` and
        ``{(regime, "atom<k>"): kernel}`` for atom ``k``'s mass: fitted kernels used as they
        are (no optimisation).

    Attributes
    ----------
    levels_ : ndarray, shape (m,)
        Probability levels of the quantile functions.
    atoms_ : ndarray, shape (a,)
        The atoms' values (empty without atoms).
    cv_ks_ : float
        K-fold mean KS distance between a held-out sample's law and its prediction (the error
        of one conditional law; the output law of a mixture errs less, see `law_error`).
    fold_models_ : list of QuantileSurrogate
        The K-fold fits (same folds as the regime classifier's when it was fitted on the same
        samples and flags), for `law_error`.
    """

    #: Version of the fitted state (a cached fit of another version is refitted).
    FORMAT = 2

    def __init__(
        self, random_state: int = 0, *, kernels: dict[tuple[bool, Any], Any] | None = None
    ) -> None:
        self.random_state = random_state
        self.kernels = kernels  # {(regime, component or "atom<k>"): fitted kernel}

    def _kernel(self, g: bool, j: int | str) -> Any:
        return (self.kernels or {}).get((g, j))

    def fit(
        self,
        u: ArrayLike,
        quantiles: ArrayLike,
        regime: ArrayLike,
        *,
        classifier: RegimeClassifier | None = None,
        estimate_error: bool = True,
    ) -> QuantileSurrogate:
        """Fit on ``(n, d)`` unit points, ``(n, m)`` quantile rows (ascending, at levels
        ``(k + 0.5) / m``) and ``(n,)`` regime flags."""
        u = np.atleast_2d(np.asarray(u, dtype=float))
        q = np.asarray(quantiles, dtype=float)
        regime = np.asarray(regime, dtype=bool).reshape(-1)
        if q.ndim != 2 or q.shape[0] != u.shape[0] or regime.size != u.shape[0]:
            raise ValueError(f"shapes do not match: points {u.shape}, quantiles {q.shape}")
        m = q.shape[1]
        self.levels_ = (np.arange(m) + 0.5) / m
        self.classifier_ = classifier or RegimeClassifier(self.random_state).fit(
            u, regime, estimate_error=estimate_error
        )
        values, counts = np.unique(q, return_counts=True)
        self.atoms_ = values[counts >= 0.01 * q.size]
        mass, cont = _split_atoms(q, self.atoms_)
        finite = np.isfinite(cont[:, 0])
        self.range_ = (
            (float(q[~np.isin(q, self.atoms_)].min()), float(q[~np.isin(q, self.atoms_)].max()))
            if finite.any()
            else (float(q.min()), float(q.max()))
        )
        self.parts_: dict[bool, tuple[_PCA, list[_Regressor]]] = {}
        self.atom_parts_: dict[bool, list[_Regressor]] = {}
        for g in (True, False):
            sel = regime == g
            if not sel.any():
                continue
            # a regime whose samples are all atoms borrows the other regime's continuous part
            cs = sel & finite if (sel & finite).any() else finite
            if cs.any():
                pca = _PCA.fit(cont[cs])
                scores = pca.scores(cont[cs])
                regs = [
                    _Regressor("gp", 0, self.random_state, self._kernel(g, j)).fit(
                        u[cs], scores[:, j]
                    )
                    for j in range(scores.shape[1])
                ]
            else:
                pca, regs = _PCA(np.zeros(m), np.zeros((0, m))), []
            self.parts_[g] = (pca, regs)
            self.atom_parts_[g] = [
                _Regressor("gp", 0, self.random_state, self._kernel(g, f"atom{k}")).fit(
                    u[sel], mass[sel, k]
                )
                for k in range(self.atoms_.size)
            ]
        self.has_continuous_ = bool(finite.any())
        self.fold_models_: list[QuantileSurrogate] = []
        self.cv_ks_ = self._cv(u, q, regime) if estimate_error else float("nan")
        return self

    def fitted_kernels(self) -> dict[tuple[bool, int | str], Any]:
        """``{(regime, component or "atom<k>"): kernel}`` of the fitted GPs (the ``kernels``
        a refit conditions on)."""
        kernels: dict[tuple[bool, int | str], Any] = {
            (g, j): r.model_.kernel_
            for g, (_, regs) in self.parts_.items()
            for j, r in enumerate(regs)
            if r.const_ is None
        }
        kernels.update(
            {
                (g, f"atom{k}"): r.model_.kernel_
                for g, regs in self.atom_parts_.items()
                for k, r in enumerate(regs)
                if r.const_ is None
            }
        )
        return kernels

    def _rows(self, g: bool, u: NDArray[np.float64]) -> NDArray[np.float64]:
        pca, regs = self.parts_[g]
        scores = np.column_stack([r.predict(u)[0] for r in regs]) if regs else np.zeros((len(u), 0))
        # never beyond the continuous values observed
        cont = np.sort(np.clip(pca.rows(scores), *self.range_), axis=1)
        if self.atoms_.size == 0:
            return cont
        mass = np.column_stack([np.clip(r.predict(u)[0], 0.0, 1.0) for r in self.atom_parts_[g]])
        total = mass.sum(axis=1, keepdims=True)
        if self.has_continuous_:
            mass = mass / np.maximum(total, 1.0)
        else:  # every training value is an atom
            mass = np.where(total > 0, mass / np.where(total > 0, total, 1.0), 1.0 / mass.shape[1])
        return _mixture_rows(self.atoms_, mass, cont, self.levels_)

    def predict(self, u: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(rows, weights)``: ``(m_points * r, m)`` predicted quantile rows and the weight of
        each row (``p`` for the stick-slip regime's row, ``1 - p`` for the other), so that
        ``sum(weights) = m_points``."""
        u = np.atleast_2d(np.asarray(u, dtype=float))
        return self._predict(u, self.classifier_.predict_proba(u))

    def _predict(
        self, u: NDArray[np.float64], p: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        rows, weights = [], []
        for g, w in ((True, p), (False, 1.0 - p)):
            if g in self.parts_:
                rows.append(self._rows(g, u))
                weights.append(w if len(self.parts_) == 2 else np.ones_like(w))
        return np.vstack(rows), np.concatenate(weights)

    def law_error(
        self, u: ArrayLike, weights: ArrayLike | None = None, *, max_points: int = 1000
    ) -> float:
        """One standard error of the pooled law's CDF at its worst point, owed to the training
        set: ``sup_x SE(F(x))`` of the mixture of the predicted laws at the points ``u``
        (e.g. draws or quadrature nodes of an input law, with their ``weights``; default
        equal), the law `uqdrill.uq.propagate_nd` returns.

        The delete-d jackknife over the K folds of the cross-validation (each fold's fit
        leaves out ``n / K`` samples, its regime probabilities from the classifier's fit on
        the same fold when it has one): ``SE(x)^2 = (K - 1) / K sum_k (F_k(x) - F_mean(x))^2``,
        as `RegimeClassifier.probability_error` does for a probability. The finite number of
        draws is not in it (the caller's sampling error). At most ``max_points`` of the
        points, evenly spaced, are used. NaN when fitted without error estimate.
        """
        return self.errors(u, weights, max_points=max_points)[0]

    def mean_error(
        self, u: ArrayLike, weights: ArrayLike | None = None, *, max_points: int = 1000
    ) -> float:
        """One standard error of the pooled law's mean, owed to the training set: the same
        K-fold jackknife as `law_error`, of the mean instead of the CDF. NaN when fitted
        without error estimate."""
        return self.errors(u, weights, max_points=max_points)[1]

    def errors(
        self, u: ArrayLike, weights: ArrayLike | None = None, *, max_points: int = 1000
    ) -> tuple[float, float]:
        """``(law_error, mean_error)`` from one pass over the K-fold models."""
        u = np.atleast_2d(np.asarray(u, dtype=float))
        w = np.ones(u.shape[0]) if weights is None else np.asarray(weights, float).reshape(-1)
        if w.size != u.shape[0]:
            raise ValueError(f"{u.shape[0]} points but {w.size} weights")
        folds = getattr(self, "fold_models_", [])  # none in a fit of an earlier FORMAT
        if len(folds) < 2:
            return float("nan"), float("nan")
        step = max(1, math.ceil(u.shape[0] / max_points))
        u, w = u[::step], w[::step]
        mixtures = self._fold_mixtures(u, w)
        pooled_rows = np.concatenate([r.ravel() for r, _ in mixtures])
        grid = np.unique(np.quantile(pooled_rows, np.linspace(0.0, 1.0, 1001)))
        f = np.array([_pooled_cdf(r, rw, grid) for r, rw in mixtures])
        means = np.array([float(r.mean(axis=1) @ rw / rw.sum()) for r, rw in mixtures])
        k = f.shape[0]
        cdf_se = np.sqrt((k - 1) / k * np.sum((f - f.mean(axis=0)) ** 2, axis=0))
        mean_se = np.sqrt((k - 1) / k * np.sum((means - means.mean()) ** 2))
        return float(cdf_se.max()), float(mean_se)

    def _fold_mixtures(
        self, u: NDArray[np.float64], w: NDArray[np.float64]
    ) -> list[tuple[NDArray[np.float64], NDArray[np.float64]]]:
        """Per K-fold model: the predicted rows at ``u`` and their weights (the points'
        ``w`` times the regime probabilities of the classifier's fit on the same fold)."""
        clf_folds = self._classifier_folds()
        out = []
        for k, part in enumerate(self.fold_models_):
            if clf_folds is not None:
                p = np.clip(0.5 * (_latent(clf_folds[k], u)[0] + 1.0), 0.0, 1.0)
            else:
                p = self.classifier_.predict_proba(u)
            rows, row_w = part._predict(u, p)
            out.append((rows, row_w * np.tile(w, row_w.size // w.size)))
        return out

    def _classifier_folds(self) -> list[Any] | None:
        """The classifier's K-fold GPs when they left out the same samples as ours."""
        clf_folds = getattr(self.classifier_, "fold_models_", [])
        if getattr(self, "folds_aligned_", False) and len(clf_folds) == len(self.fold_models_):
            return list(clf_folds)
        return None

    def _cv(
        self, u: NDArray[np.float64], q: NDArray[np.float64], regime: NDArray[np.bool_]
    ) -> float:
        from sklearn.model_selection import KFold, StratifiedKFold

        # the folds condition on the full fit's kernels (a Cholesky each, no optimisation)
        kernels = self.fitted_kernels()
        # the regime classifier's own folds (`RegimeClassifier._cv`), so that a fold of the
        # laws and a fold of the regime probability leave out the same samples
        n_folds = min(_CV_FOLDS, int(regime.sum()), int((~regime).sum()))
        self.folds_aligned_ = n_folds >= 2 and self._same_training_set(u, regime)
        splits = (
            StratifiedKFold(n_folds, shuffle=True, random_state=0).split(u, regime)
            if n_folds >= 2
            else KFold(_CV_FOLDS, shuffle=True, random_state=0).split(u)
        )
        ks = []
        for tr, te in splits:
            part = QuantileSurrogate(self.random_state, kernels=kernels).fit(
                u[tr], q[tr], regime[tr], classifier=self.classifier_, estimate_error=False
            )
            self.fold_models_.append(part)
            g_pred = self.classifier_.predict_proba(u[te]) >= 0.5
            regime_of = [
                bool(g) if bool(g) in part.parts_ else next(iter(part.parts_)) for g in g_pred
            ]
            rows = np.empty((te.size, q.shape[1]))
            for g in set(regime_of):  # the held-out samples of one regime in one call
                sel = np.array([r == g for r in regime_of])
                rows[sel] = part._rows(g, u[te[sel]])
            ks += [_ks_quantiles(rows[k], q[i]) for k, i in enumerate(te)]
        return float(np.mean(ks))

    def _same_training_set(self, u: NDArray[np.float64], regime: NDArray[np.bool_]) -> bool:
        model = getattr(self.classifier_, "model_", None)
        if model is None:
            return False
        x, y = np.asarray(model.X_train_), np.asarray(model.y_train_).reshape(-1)
        return x.shape == u.shape and np.array_equal(x, u) and np.array_equal(y > 0, regime)


def _split_atoms(
    q: NDArray[np.float64], atoms: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(mass (n, a), continuous (n, m))``: each row's fraction at each atom and the quantile
    row (same levels) of its other values (NaN where a row is all atoms)."""
    if atoms.size == 0:
        return np.zeros((q.shape[0], 0)), q
    mass = np.stack([np.mean(q == a, axis=1) for a in atoms], axis=1)
    cont = np.full(q.shape, np.nan)
    levels = (np.arange(q.shape[1]) + 0.5) / q.shape[1]
    for i, row in enumerate(q):
        rest = row[~np.isin(row, atoms)]
        if rest.size:
            cont[i] = np.quantile(rest, levels, method="inverted_cdf")
    return mass, cont


def _mixture_rows(
    atoms: NDArray[np.float64],
    mass: NDArray[np.float64],
    cont: NDArray[np.float64],
    levels: NDArray[np.float64],
) -> NDArray[np.float64]:
    """Quantile rows at ``levels`` of the mixtures ``sum_k mass_k delta(atoms_k) + (1 -
    sum_k mass_k) cont`` (``cont`` a quantile row on ``levels``), inverted CDF."""
    n, m = cont.shape
    values = np.hstack([np.broadcast_to(atoms, (n, atoms.size)), cont])
    weights = np.hstack([mass, np.repeat((1.0 - mass.sum(axis=1, keepdims=True)) / m, m, axis=1)])
    order = np.argsort(values, axis=1, kind="stable")
    values = np.take_along_axis(values, order, axis=1)
    cum = np.cumsum(np.take_along_axis(weights, order, axis=1), axis=1)
    # one search for all rows: row i's CDF (values in [0, 1]) shifted by 2 i stays sorted
    width = cum.shape[1]
    shift = 2.0 * np.arange(n)[:, None]
    k = np.searchsorted((cum + shift).ravel(), (levels[None, :] - 1e-12 + shift).ravel())
    k = np.minimum(k.reshape(n, levels.size) - width * np.arange(n)[:, None], width - 1)
    return np.take_along_axis(values, k, axis=1)


def _pooled_cdf(
    rows: NDArray[np.float64], weights: NDArray[np.float64], grid: NDArray[np.float64]
) -> NDArray[np.float64]:
    """CDF on ``grid`` of the mixture of quantile rows (each row's law weighted by
    ``weights``), the pooled law `uqdrill.uq.propagate_nd` returns."""
    values = rows.ravel()
    w = np.repeat(weights / weights.sum(), rows.shape[1]) / rows.shape[1]
    order = np.argsort(values, kind="stable")
    cum = np.concatenate([[0.0], np.cumsum(w[order])])
    return cum[np.searchsorted(values[order], grid, side="right")]


def _ks_quantiles(a: NDArray[np.float64], b: NDArray[np.float64]) -> float:
    """KS distance between the empirical laws of two equal-size sorted quantile rows."""
    grid = np.union1d(a, b)
    fa = np.searchsorted(a, grid, side="right") / a.size
    fb = np.searchsorted(b, grid, side="right") / b.size
    return float(np.max(np.abs(fa - fb)))


def quantile_rows(values: NDArray[np.float64], n_levels: int) -> NDArray[np.float64]:
    """``(n, n_levels)`` quantiles at levels ``(k + 0.5) / n_levels`` of each row of
    ``values`` ``(n, k)`` (empirical, inverted CDF)."""
    levels = (np.arange(n_levels) + 0.5) / n_levels
    return np.quantile(values, levels, axis=1, method="inverted_cdf").T


def sampling_error(values: NDArray[np.float64]) -> float:
    """Standard error of the mean of ``values`` (the finite-draw part of an error band)."""
    values = np.asarray(values, dtype=float)
    return float(np.std(values, ddof=1) / math.sqrt(values.size)) if values.size > 1 else 0.0
