"""Surrogates of the summary statistics over the sweep's parameter space.

A *summary surrogate* is any object with

- ``names``: the statistics it predicts (``k`` of them), ``param_names``: its parameters
  (``d``), ``bounds``: ``(d, 2)`` box it was fitted on, ``range_``: ``(k, 2)`` smallest and
  largest value any database sample produced;
- ``predict(theta) -> (mean, std)`` for ``theta (m, d)``, both ``(m, k)``: the predicted
  statistics and the surrogate's own error (standard deviation) there;
- ``regime(theta) -> (m,) bool``: whether stick-slip is predicted at ``theta``.

The likelihood (:mod:`uqdrill.calibrate._likelihood`) uses only that, so an N-D surrogate can
take the place of the 1-D one here. :class:`RegimeInterpolant` is the 1-D one: the statistics
jump where stick-slip sets in, so it interpolates (PCHIP) within each run of samples of one
regime only, never across the threshold, and its error is the leave-one-out residual, averaged
locally over neighbouring samples (a resolved surrogate has a small error, an unresolved one a
large error that widens the posterior).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import PchipInterpolator

from uqdrill._types import CompactSweepReader, FullSweepReader
from uqdrill.calibrate._stats import DEFAULT_STATISTICS, database_statistics

__all__ = ["RegimeInterpolant", "SummarySurrogate", "fit_database_surrogate"]


class SummarySurrogate(Protocol):
    names: tuple[str, ...]
    param_names: tuple[str, ...]
    bounds: NDArray[np.float64]
    range_: NDArray[np.float64]

    def predict(self, theta: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...

    def regime(self, theta: ArrayLike) -> NDArray[np.bool_]: ...


def _interp(x: NDArray[np.float64], y: NDArray[np.float64]) -> Any:
    """Interpolant of ``y(x)`` (PCHIP; linear for 2 points, constant for 1)."""
    if x.size >= 3:
        return PchipInterpolator(x, y, extrapolate=True)
    if x.size == 2:
        return lambda q: np.interp(q, x, y)
    value = float(y[0])
    return lambda q: np.full(np.shape(q), value)


class RegimeInterpolant:
    """1-D surrogate of summary statistics, interpolated within each stick-slip regime.

    Parameters
    ----------
    n_local : int
        Half-width (samples) of the window over which the squared leave-one-out residuals are
        averaged to give the surrogate error at a sample.
    param_name : str
        Name of the parameter (``"a1"``).
    """

    def __init__(self, *, n_local: int = 3, param_name: str = "a1") -> None:
        self.n_local = n_local
        self.param_name = param_name

    def fit(
        self,
        x: ArrayLike,
        values: ArrayLike,
        regimes: ArrayLike,
        names: Sequence[str],
    ) -> RegimeInterpolant:
        """Fit on samples ``x (n,)``, statistics ``values (n, k)``, ``regimes (n,)`` (bool).

        A statistic that is ``nan`` at a sample (a period not measurable) is interpolated
        from the other samples of its regime.
        """
        x = np.asarray(x, dtype=float).ravel()
        values = np.asarray(values, dtype=float).reshape(x.size, -1)
        regimes = np.asarray(regimes, dtype=bool).ravel()
        if x.size < 2:
            raise ValueError("a surrogate needs at least 2 samples")
        order = np.argsort(x)
        x, values, regimes = x[order], values[order], regimes[order]
        self.names: tuple[str, ...] = tuple(names)
        self.param_names: tuple[str, ...] = (self.param_name,)
        self.bounds = np.array([[x[0], x[-1]]])
        with np.errstate(all="ignore"):
            self.range_ = np.column_stack([np.nanmin(values, 0), np.nanmax(values, 0)])
        cuts = np.flatnonzero(np.diff(regimes.astype(int))) + 1
        starts = np.concatenate([[0], cuts])
        stops = np.concatenate([cuts, [x.size]])
        #: (boundaries between segments, per segment: regime, interpolants, error interpolants)
        self.edges_ = 0.5 * (x[cuts - 1] + x[cuts]) if cuts.size else np.empty(0)
        self.segments_ = []
        for a, b in zip(starts, stops, strict=True):
            xs, ys = x[a:b], values[a:b]
            means, errors = [], []
            for j in range(ys.shape[1]):
                ok = np.isfinite(ys[:, j])
                if not ok.any():
                    means.append(_interp(xs[:1], np.array([np.nan])))
                    errors.append(_interp(xs[:1], np.array([np.nan])))
                    continue
                xj, yj = xs[ok], ys[ok, j]
                means.append(_interp(xj, yj))
                errors.append(_interp(xj, self._loo_error(xj, yj)))
            self.segments_.append((bool(regimes[a]), means, errors))
        self.x_ = x
        self.values_ = values
        self.regimes_ = regimes
        return self

    def _loo_error(self, x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.float64]:
        """Local RMS of the leave-one-out residuals at each sample (same units as ``y``)."""
        n = x.size
        if n < 3:  # nothing to leave out: the spread of the run is the error
            spread = float(np.ptp(y)) if n == 2 else abs(float(y[0]))
            return np.full(n, max(spread, 1e-300))
        resid = np.empty(n)
        for i in range(n):
            keep = np.arange(n) != i
            resid[i] = float(_interp(x[keep], y[keep])(x[i])) - y[i]
        sq = resid**2
        h = self.n_local
        local = np.array([sq[max(0, i - h) : i + h + 1].mean() for i in range(n)])
        return np.sqrt(local)

    def _segment(self, theta: NDArray[np.float64]) -> NDArray[np.intp]:
        return np.searchsorted(self.edges_, theta, side="right")

    def predict(self, theta: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Predicted statistics and surrogate errors at ``theta (m, 1)``: two ``(m, k)``."""
        t = np.asarray(theta, dtype=float).reshape(-1)
        seg = self._segment(t)
        mean = np.empty((t.size, len(self.names)))
        std = np.empty_like(mean)
        for s, (_, means, errors) in enumerate(self.segments_):
            sel = seg == s
            if not sel.any():
                continue
            for j in range(len(self.names)):
                mean[sel, j] = means[j](t[sel])
                std[sel, j] = np.abs(errors[j](t[sel]))
        return mean, std

    def regime(self, theta: ArrayLike) -> NDArray[np.bool_]:
        """Whether stick-slip is predicted at ``theta (m, 1)``: ``(m,)`` bool."""
        t = np.asarray(theta, dtype=float).reshape(-1)
        flags = np.array([s[0] for s in self.segments_], dtype=bool)
        return flags[self._segment(t)]


def fit_database_surrogate(
    db: FullSweepReader | CompactSweepReader,
    names: Sequence[str] = DEFAULT_STATISTICS,
    *,
    exclude: Sequence[int] = (),
    statistics: NDArray[np.float64] | None = None,
    window: tuple[float, float] | None = None,
    **settings: Any,
) -> RegimeInterpolant:
    """The :class:`RegimeInterpolant` of ``names`` over a 1-D sweep database.

    ``exclude`` leaves samples out (indices into ``db.a1``, e.g. a twin experiment's truth);
    ``statistics (n, len(names))`` may be passed when already computed with
    :func:`database_statistics`; ``window`` (s) is the part of the runs they are computed over
    (default the analysis window, see :func:`database_window`). The regime of a sample is the
    database's ``stick_slip``.
    """
    points = np.asarray(getattr(db, "points", np.asarray(db.a1)[:, None]), dtype=float)
    if points.ndim == 2 and points.shape[1] != 1:
        raise ValueError(
            f"the database has {points.shape[1]} parameters; this surrogate is 1-D (a1 only)"
        )
    x = np.asarray(db.a1, dtype=float)
    values = (
        database_statistics(db, names, window=window)
        if statistics is None
        else np.asarray(statistics)
    )
    regimes = np.asarray(db.derived("stick_slip"), dtype=bool)
    keep = np.ones(x.size, dtype=bool)
    keep[list(exclude)] = False
    return RegimeInterpolant(**settings).fit(x[keep], values[keep], regimes[keep], names)
