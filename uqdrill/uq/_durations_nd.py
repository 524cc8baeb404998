"""The law of a stick phase's duration over an N-D parameter space.

A drill string's stick-slip limit cycle has branches: on the paper case a stick phase lasts
0.2-2.4 s near the stick-slip threshold and 4.7-9 s below it, with nothing in between, and
which branch a point is on flips between neighbouring samples in a band of the space. A single
regression of the per-sample quantile functions across the branches smears them into durations
no run has (that is what gave KS 0.13 against direct runs on the paper case). So
`DurationSurrogate`:

1. groups the samples with stick phases into *duration classes*: the sorted median
   log-durations of the samples are split at every gap wider than ``log(gap)`` (a factor
   `DURATION_GAP` by default) that leaves at least ``min_class`` samples on each side; then,
   as the 1-D pipeline's regimes by the number of stick phases, each class is split into the
   samples with fewer stick phases than its median count and the others (`phase_split`): on
   the paper case the samples right at the stick-slip threshold, where stick-slip starts late
   and its phases are short;
2. gives each point the probability of each class, hierarchically: ``1 - p_stick`` for "no
   stick phase" (a `RegimeClassifier`); then stick-breaking label GPs
   ``q_c = P(duration class c | class >= c)`` in increasing duration, each fitted on the
   samples of class ``>= c`` only; then, in a split class, a label GP of "fewer phases"
   fitted on that class's samples;
3. within each class, a GP trend of the samples' median *log*-duration plus the K-fold
   residuals of the neighbouring samples, pooled by kernel weights (`_PooledLaw`): where the
   durations vary erratically between neighbours the law is the mixture of the neighbours'
   laws, not their average.

The output law at draws ``u`` of the input law is the mixture over draws and classes, with
"no stick phase" as an atom at 0 s. Its error (`DurationSurrogate.errors`) is the delete-d
jackknife of the output CDF over the K folds, every part refitted without the fold (kernels
kept): how much the law moves when a fifth of the samples is left out, as a standard error of
the CDF at its worst point (``ks_error``); ``resolved`` says whether it is at most
`RESOLVED_KS`. Also reported: the K-fold check of the whole pipeline on the held-out samples
(``cv_mixture_ks``: the mixture of the held-out predictions against the held-out samples' own
laws; a check at the design's points, which a boundary-refined design puts where the law is
hardest, so no estimate of the error under the input law) and ``cv_ks``, one held-out sample's
law.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uqdrill.uq._nd import _CV_FOLDS, RegimeClassifier

__all__ = ["DURATION_GAP", "RESOLVED_KS", "DurationSurrogate"]

#: Ratio of consecutive sorted median durations above which samples are in different classes.
DURATION_GAP = 1.6
#: Fewest samples of a duration class (a gap leaving fewer on one side does not split).
MIN_CLASS = 4
#: ``ks_error`` at or below which the law is reported ``resolved``.
RESOLVED_KS = 0.05


def duration_classes(
    durations: list[NDArray[np.float64]], gap: float = DURATION_GAP, min_class: int = MIN_CLASS
) -> tuple[NDArray[np.int_], NDArray[np.float64]]:
    """``(classes, edges)``: the class of each sample (-1 without stick phase, else 0, 1, ...
    in increasing duration) and the median durations (s) between the classes."""
    if not (isinstance(gap, float | int) and gap > 1.0):
        raise ValueError(f"gap must be a ratio > 1, got {gap!r}")
    med = np.array([np.median(d) if len(d) else np.nan for d in durations])
    has = np.isfinite(med)
    cls = np.full(med.size, -1)
    if not has.any():
        return cls, np.empty(0)
    logm = np.log(np.maximum(med[has], 1e-12))
    order = np.sort(logm)
    cuts = []
    last = 0
    for k in range(1, order.size):
        if order[k] - order[k - 1] > math.log(gap) and k - last >= min_class:
            if order.size - k >= min_class:
                cuts.append(0.5 * (order[k] + order[k - 1]))
                last = k
    edges = np.exp(np.array(cuts))
    cls[has] = np.searchsorted(np.array(cuts), logm)
    return cls, edges


def phase_split(
    durations: list[NDArray[np.float64]], classes: NDArray[np.int_], min_class: int = MIN_CLASS
) -> tuple[NDArray[np.bool_], list[bool]]:
    """Split each duration class by its number of stick phases, as the 1-D pipeline's regimes:
    the samples with fewer phases than the class's median count (a late onset of stick-slip
    right at the threshold, or a period too long for the window) form a sub-class when both
    parts keep ``min_class`` samples. Returns which samples have fewer phases than their
    class's median and, per duration class, whether it is split."""
    count = np.array([len(d) for d in durations])
    few = np.zeros(classes.size, bool)
    split = []
    for c in range(int(classes.max()) + 1):
        sel = classes == c
        typical = int(np.median(count[sel]))
        f = sel & (count < typical)
        ok = bool(f.sum() >= min_class and (sel & ~f).sum() >= min_class)
        split.append(ok)
        if ok:
            few |= f
    return few, split


class _PooledLaw:
    """One duration class over the unit cube: a GP trend of the samples' median log-duration
    plus the pooled residuals of the neighbouring samples.

    Sample ``i`` (durations ``d_ij``) leaves residuals ``r_ij = log d_ij - m_-i(u_i)``, with
    ``m_-i`` the trend fitted without ``i``'s fold (so the residuals keep the scatter between
    samples that the trend does not explain). The law at ``u`` puts mass ``w_i(u) / k_i`` on
    each ``exp(m(u) + r_ij)``: Gaussian kernel weights in the unit cube scaled by the trend's
    length scales (an axis the durations do not depend on is ignored), the bandwidth the
    distance to the ``k``-th nearest sample (``k = max(3, sqrt(n))``). Where the durations vary
    erratically between neighbours the law is the mixture of the neighbours' laws, not their
    average, which a regression of quantile functions would give.
    """

    def __init__(self, random_state: int, kernel: Any = None) -> None:
        self.random_state = random_state
        self.kernel = kernel

    def fit(self, u: NDArray[np.float64], durations: list[NDArray[np.float64]]) -> _PooledLaw:
        from sklearn.model_selection import KFold

        from uqdrill.uq._nd import _Regressor

        logs = [np.log(np.maximum(d, 1e-9)) for d in durations]
        y = np.array([np.median(v) for v in logs])
        self.trend_ = _Regressor("gp", 0, self.random_state, self.kernel).fit(u, y)
        scale = np.ones(u.shape[1])
        if self.trend_.const_ is None:
            ls = np.atleast_1d(self.trend_.model_.kernel_.k1.k2.length_scale)
            scale = 1.0 / np.asarray(ls, float)
        loo = np.array(y, dtype=float)
        if y.size >= 2 * _CV_FOLDS:
            kern = self.trend_.model_.kernel_ if self.trend_.const_ is None else None
            for tr, te in KFold(_CV_FOLDS, shuffle=True, random_state=0).split(u):
                part = _Regressor("gp", 0, self.random_state, kern).fit(u[tr], y[tr])
                loo[te] = part.predict(u[te])[0]
        else:
            loo[:] = np.mean(y)
        self.u_ = u * scale
        self.scale_ = scale
        self.k_ = max(1, min(y.size, max(3, round(math.sqrt(y.size)))))
        self.res_ = np.concatenate([v - loo[i] for i, v in enumerate(logs)])
        self.owner_ = np.concatenate([np.full(v.size, i) for i, v in enumerate(logs)])
        self.share_ = np.concatenate([np.full(v.size, 1.0 / v.size) for v in logs])
        self.range_ = (float(min(v.min() for v in logs)), float(max(v.max() for v in logs)))
        return self

    def weights(self, u: NDArray[np.float64]) -> NDArray[np.float64]:
        """``(m, n)`` kernel weights of the class's samples at unit points (rows sum to 1)."""
        d2 = np.sum((u[:, None, :] * self.scale_ - self.u_[None, :, :]) ** 2, axis=2)
        h2 = np.partition(d2, self.k_ - 1, axis=1)[:, self.k_ - 1 : self.k_]
        w: NDArray[np.float64] = np.exp(-0.5 * d2 / np.maximum(h2, 1e-12))
        total: NDArray[np.float64] = w.sum(axis=1, keepdims=True)
        return w / total

    def law(self, u: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(values, weights)``: ``(m, r)`` durations (s) and their weights (rows sum to 1)."""
        m = self.trend_.predict(u)[0]
        logv = np.clip(m[:, None] + self.res_[None, :], self.range_[0] - 1.0, self.range_[1] + 1.0)
        w = self.weights(u)[:, self.owner_] * self.share_[None, :]
        return np.exp(logv), w


def _ks_cdf(
    grid: NDArray[np.float64],
    values: NDArray[np.float64],
    weights: NDArray[np.float64],
    atom: float,
) -> NDArray[np.float64]:
    """CDF on ``grid`` (>= 0) of an atom at 0 of mass ``atom`` plus weighted values."""
    order = np.argsort(values)
    cum = np.concatenate([[0.0], np.cumsum(weights[order])])
    idx = np.searchsorted(values[order], grid, side="right")
    cdf: NDArray[np.float64] = atom + cum[idx]
    return cdf


class DurationSurrogate:
    """Stick-phase durations over the unit cube, by duration class (see the module).

    Parameters
    ----------
    random_state
        Seed of the optimisers.
    gap, min_class
        How samples are split into duration classes (`duration_classes`).

    Attributes
    ----------
    classes_ : ndarray of int
        Each training sample's class (-1: no stick phase; then per duration class, in
        increasing duration, its typical phase count and, when split, its fewer phases).
    edges_ : ndarray
        Median durations (s) between the duration classes (before `phase_split`).
    class_info_ : list of dict
        Per class: its duration class, its stick-phase counts and its number of samples.
    """

    #: Version of the fitted model (part of the surrogate cache's key).
    FORMAT = 3

    def __init__(
        self,
        random_state: int = 0,
        *,
        gap: float = DURATION_GAP,
        min_class: int = MIN_CLASS,
    ) -> None:
        self.random_state = random_state
        self.gap = gap
        self.min_class = min_class

    def fit(
        self,
        u: ArrayLike,
        durations: Sequence[ArrayLike],
        *,
        has_classifier: RegimeClassifier | None = None,
        estimate_error: bool = True,
        _kernels: dict[str | tuple[str, int], Any] | None = None,
        _classes: tuple[NDArray[np.int_], NDArray[np.bool_], list[bool]] | None = None,
    ) -> DurationSurrogate:
        """Fit on ``(n, d)`` unit points and each sample's stick-phase durations (s; empty
        without stick phase). ``has_classifier``: a fitted classifier of "any stick phase"."""
        u = np.atleast_2d(np.asarray(u, dtype=float))
        durs = [np.asarray(d, dtype=float).ravel() for d in durations]
        if len(durs) != u.shape[0]:
            raise ValueError(f"{u.shape[0]} points but {len(durs)} duration arrays")
        has = np.array([d.size > 0 for d in durs])
        if has.sum() < 2:
            raise ValueError("fewer than 2 samples have stick phases: no duration law to fit")
        self.u_, self.durations_ = u, durs
        kern = _kernels or {}
        if _classes is None:
            self.gap_classes_, self.edges_ = duration_classes(durs, self.gap, self.min_class)
            self.few_, self.split_ = phase_split(durs, self.gap_classes_, self.min_class)
        else:  # a fold of the K-fold checks keeps the full fit's classes
            self.gap_classes_, self.few_, self.split_ = _classes
            self.edges_ = np.empty(0)
        n_gap = len(self.split_)
        # final classes: per duration class its samples with the typical phase count, then
        # (when split) those with fewer
        self.class_info_: list[dict[str, Any]] = []
        self.classes_ = np.full(len(durs), -1)
        for c in range(n_gap):
            for few in (False, True) if self.split_[c] else (None,):
                member = self.gap_classes_ == c
                if few is not None:
                    member &= self.few_ == few
                self.classes_[member] = len(self.class_info_)
                phases = "any" if few is None else ("fewer than typical" if few else "typical")
                self.class_info_.append(
                    {"duration_class": c, "stick_phases": phases, "n_samples": int(member.sum())}
                )
        self.n_classes_ = len(self.class_info_)
        self.has_clf_ = has_classifier or RegimeClassifier(
            self.random_state, kernel=kern.get("has")
        ).fit(u, has, estimate_error=estimate_error)
        # P(duration class c | class >= c, stick), in increasing duration, then
        # P(fewer phases | duration class c) where the class is split
        self.break_clf_: list[RegimeClassifier] = []
        for c in range(n_gap - 1):
            above = self.gap_classes_ >= c
            self.break_clf_.append(
                RegimeClassifier(self.random_state, kernel=kern.get(("break", c))).fit(
                    u[above], self.gap_classes_[above] == c, estimate_error=False
                )
            )
        self.few_clf_: dict[int, RegimeClassifier] = {}
        for c in range(n_gap):
            if self.split_[c]:
                member = self.gap_classes_ == c
                self.few_clf_[c] = RegimeClassifier(
                    self.random_state, kernel=kern.get(("few", c))
                ).fit(u[member], self.few_[member], estimate_error=False)
        self.parts_: list[_PooledLaw | None] = []
        for c in range(self.n_classes_):
            sel = np.flatnonzero(self.classes_ == c)
            if sel.size == 0:
                self.parts_.append(None)
                continue
            self.parts_.append(
                _PooledLaw(self.random_state, kern.get(("part", c))).fit(
                    u[sel], [durs[i] for i in sel]
                )
            )
        if estimate_error:  # the K-fold refits of `errors`, kernels kept (kept with the model)
            self.fold_models_ = [
                (self._fold_model(tr), te)
                for tr, te in self._folds()
                if sum(durs[i].size > 0 for i in tr) >= 2
            ]
        return self

    def _fitted_kernels(self) -> dict[str | tuple[str, int], Any]:
        out: dict[str | tuple[str, int], Any] = {}
        if self.has_clf_.model_ is not None:
            out["has"] = self.has_clf_.model_.kernel_
        for c, clf in enumerate(self.break_clf_):
            if clf.model_ is not None:
                out[("break", c)] = clf.model_.kernel_
        for c, clf in self.few_clf_.items():
            if clf.model_ is not None:
                out[("few", c)] = clf.model_.kernel_
        for c, part in enumerate(self.parts_):
            if part is not None and part.trend_.const_ is None:
                out[("part", c)] = part.trend_.model_.kernel_
        return out

    def class_proba(self, u: ArrayLike) -> NDArray[np.float64]:
        """``(m, 1 + n_classes)``: P(no stick phase), then P(class c), at unit points."""
        u = np.atleast_2d(np.asarray(u, dtype=float))
        p_stick = self.has_clf_.predict_proba(u)
        out = np.empty((u.shape[0], 1 + self.n_classes_))
        out[:, 0] = 1.0 - p_stick
        rest = p_stick.copy()
        n_gap = len(self.split_)
        k = 1
        for c in range(n_gap):
            q = self.break_clf_[c].predict_proba(u) if c < n_gap - 1 else 1.0
            p_c = rest * q
            rest = rest * (1.0 - q)
            if self.split_[c]:
                f = self.few_clf_[c].predict_proba(u)
                out[:, k], out[:, k + 1] = p_c * (1.0 - f), p_c * f
                k += 2
            else:
                out[:, k] = p_c
                k += 1
        return out

    def law(self, u: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
        """``(values, weights, p_none)``: the mixture over the points ``u`` (equal weight each)
        of their predicted duration laws (values in s, weights summing to ``1 - p_none``) and
        the probability of no stick phase."""
        u = np.atleast_2d(np.asarray(u, dtype=float))
        probs = self.class_proba(u)
        values, weights = [], []
        for c, part in enumerate(self.parts_):
            if part is None:
                continue
            v, w = part.law(u)
            values.append(v.ravel())
            weights.append((w * (probs[:, 1 + c] / u.shape[0])[:, None]).ravel())
        w = np.concatenate(weights)
        p_none = float(np.mean(probs[:, 0]))
        # classes without a part (a fold that lost them) hand their mass to the others
        total = w.sum()
        if total > 0:
            w *= (1.0 - p_none) / total
        return np.concatenate(values), w, p_none

    def _folds(self) -> list[tuple[NDArray[np.intp], NDArray[np.intp]]]:
        from sklearn.model_selection import KFold

        n = self.u_.shape[0]
        return list(KFold(_CV_FOLDS, shuffle=True, random_state=0).split(np.arange(n)))

    def _fold_model(self, train: NDArray[np.intp]) -> DurationSurrogate:
        sub = DurationSurrogate(self.random_state, gap=self.gap, min_class=self.min_class)
        return sub.fit(
            self.u_[train],
            [self.durations_[i] for i in train],
            estimate_error=False,
            _kernels=self._fitted_kernels(),
            _classes=(self.gap_classes_[train], self.few_[train], self.split_),
        )

    def errors(self, u: ArrayLike, grid: ArrayLike | None = None) -> dict[str, Any]:
        """The law's own error at the input-law draws ``u`` (module docstring): the K-fold
        jackknife's largest standard error of the output CDF (``jackknife_cdf_se``, also
        ``ks_error``) and ``resolved``; the K-fold pipeline check (``cv_mixture_ks``); also
        ``cv_ks``, the mean K-fold KS of one held-out sample's law (which is near 1 for the
        nearly degenerate law of one run, whatever the mixture's accuracy)."""
        u = np.atleast_2d(np.asarray(u, dtype=float))
        vals_all = np.concatenate([d for d in self.durations_ if d.size])
        if grid is None:
            grid = np.concatenate([[0.0], np.geomspace(vals_all.min() * 0.5, vals_all.max(), 400)])
        grid = np.asarray(grid, dtype=float)
        cdfs, held_pred, held_obs, one = [], [], [], []
        for m, te in getattr(self, "fold_models_", []):
            v, w, p0 = m.law(u)
            cdfs.append(_ks_cdf(grid, v, w, p0))
            v, w, p0 = m.law(self.u_[te])
            held_pred.append((v, w * te.size, p0 * te.size))
            for i in te:
                d = self.durations_[i]
                obs = (d, np.full(d.size, 1.0 / max(d.size, 1)), float(d.size == 0))
                held_obs.append(obs)
                one.append(
                    np.max(np.abs(_ks_cdf(grid, *m.law(self.u_[i : i + 1])) - _ks_cdf(grid, *obs)))
                )
        k = len(cdfs)
        if k < 2:
            nan = float("nan")
            return {
                "jackknife_cdf_se": nan,
                "cv_mixture_ks": nan,
                "cv_ks": nan,
                "ks_error": nan,
                "resolved": False,
            }
        arr = np.array(cdfs)
        se = float(np.max(np.sqrt((k - 1) / k * np.sum((arr - arr.mean(axis=0)) ** 2, axis=0))))
        n_held = len(held_obs)

        def mix(
            parts: list[tuple[NDArray[np.float64], NDArray[np.float64], float]],
        ) -> NDArray[np.float64]:
            v = np.concatenate([p[0] for p in parts])
            w = np.concatenate([p[1] for p in parts]) / n_held
            return _ks_cdf(grid, v, w, sum(p[2] for p in parts) / n_held)

        cv = float(np.max(np.abs(mix(held_pred) - mix(held_obs))))
        err = se
        return {
            "jackknife_cdf_se": se,
            "cv_mixture_ks": cv,
            "cv_ks": float(np.mean(one)),
            "ks_error": err,
            "resolved": bool(err <= RESOLVED_KS),
        }


class _Always(RegimeClassifier):
    """A classifier that puts every point in the stick-slip regime (one class's samples)."""

    def __init__(self) -> None:
        super().__init__(0)
        self.constant_ = 1.0
        self.model_ = None
        self.cv_error_ = 0.0
        self.cv_wrong_ = np.zeros(0, bool)


_ALWAYS = _Always()
