"""The output law of a quantity of interest: point masses plus a continuous part."""

from __future__ import annotations

import csv
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["PropagatedDistribution"]


def _merge(
    values: NDArray[np.float64], weights: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Sorted unique values with summed weights (zero weights dropped)."""
    keep = weights > 0.0
    values, weights = values[keep], weights[keep]
    order = np.argsort(values, kind="stable")
    values, weights = values[order], weights[order]
    if values.size == 0:
        return values, weights
    starts = np.flatnonzero(np.concatenate([[True], values[1:] != values[:-1]]))
    return values[starts], np.add.reduceat(weights, starts)


class PropagatedDistribution:
    """Output law of a quantity of interest under an input law of ``a1``.

    The law is a mixture of point masses (:attr:`atoms`, e.g. "no stick phase at all") and a
    continuous part represented by a fine weighted point set (the surrogate's discretisation).
    :meth:`cdf` and :meth:`quantile` are those of the whole law, atoms included; :meth:`pdf`
    is the density of the continuous part only (a histogram of it, integrating to
    ``1 - sum of atom probabilities``): atoms are never smeared.

    Build one with :meth:`from_mixture` (or :meth:`from_samples`); the surrogates in
    :func:`uqdrill.uq.propagate` do.

    Attributes
    ----------
    atoms : tuple of (value, probability)
        Point masses, ascending in value.
    atom_labels : dict
        value -> human-readable meaning (e.g. ``"no stick phase"``).
    mass_outside : float
        Input probability mass outside the sweep range (renormalised away).
    method, qoi, unit : str
        Provenance and unit of the values (SI: rad/s, s, ...).
    info : dict
        Method-specific diagnostics (threshold, PCE order, ...).
    """

    def __init__(
        self,
        continuous_values: NDArray[np.float64],
        continuous_weights: NDArray[np.float64],
        atoms: tuple[tuple[float, float], ...],
        *,
        atom_labels: Mapping[float, str] | None = None,
        mass_outside: float = 0.0,
        method: str = "",
        qoi: str = "",
        unit: str = "",
        bins: int | None = None,
        info: Mapping[str, Any] | None = None,
    ) -> None:
        self._xc = np.asarray(continuous_values, dtype=float)
        self._wc = np.asarray(continuous_weights, dtype=float)
        self.atoms = tuple((float(v), float(p)) for v, p in atoms)
        self.atom_labels = dict(atom_labels or {})
        self.mass_outside = float(mass_outside)
        self.method = method
        self.qoi = qoi
        self.unit = unit
        self.bins = bins
        self.info = dict(info or {})
        atom_v = np.array([v for v, _ in self.atoms], dtype=float)
        atom_p = np.array([p for _, p in self.atoms], dtype=float)
        self._x, w = _merge(np.concatenate([self._xc, atom_v]), np.concatenate([self._wc, atom_p]))
        self._cum = np.cumsum(w)
        if self._cum.size:
            self._cum /= self._cum[-1]
        self._hist: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_mixture(
        cls,
        values: ArrayLike,
        weights: ArrayLike,
        atom_values: ArrayLike = (),
        atom_probs: ArrayLike = (),
        **kwargs: Any,
    ) -> PropagatedDistribution:
        """Build from weighted continuous-part points and atom probabilities.

        Parameters
        ----------
        values, weights : array_like, shape (m,)
            Points of the continuous part and their (non-negative) probabilities.
        atom_values, atom_probs : array_like, shape (k,)
            Point masses. Total probability is renormalised to 1.
        **kwargs
            Passed to the constructor (``atom_labels``, ``mass_outside``, ``method``, ...).
        """
        xs = np.asarray(values, dtype=float).ravel()
        ws = np.asarray(weights, dtype=float).ravel()
        avs = np.asarray(atom_values, dtype=float).ravel()
        aps = np.clip(np.asarray(atom_probs, dtype=float).ravel(), 0.0, None)
        if xs.shape != ws.shape or avs.shape != aps.shape:
            raise ValueError("values/weights and atom_values/atom_probs must match in shape")
        if np.any(ws < 0.0) or not np.all(np.isfinite(ws)):
            raise ValueError("weights must be finite and non-negative")
        if not np.all(np.isfinite(xs)) or not np.all(np.isfinite(avs)):
            raise ValueError("values must be finite")
        total = ws.sum() + aps.sum()
        if total <= 0.0:
            raise ValueError("the mixture has no probability mass")
        xc, wc = _merge(xs, ws / total)
        av, ap = _merge(avs, aps / total)
        return cls(xc, wc, tuple(zip(av.tolist(), ap.tolist(), strict=True)), **kwargs)

    @classmethod
    def from_samples(
        cls,
        samples: ArrayLike,
        *,
        weights: ArrayLike | None = None,
        atom_values: Sequence[float] = (),
        **kwargs: Any,
    ) -> PropagatedDistribution:
        """Empirical law of ``samples`` (n,), optionally weighted; exact occurrences of the
        given ``atom_values`` are reported as atoms."""
        samples = np.asarray(samples, dtype=float).ravel()
        w = np.ones(samples.size) if weights is None else np.asarray(weights, float).ravel()
        is_atom = np.isin(samples, np.asarray(atom_values, dtype=float))
        av = np.asarray(atom_values, dtype=float)
        ap = np.array([w[samples == v].sum() for v in av])
        return cls.from_mixture(samples[~is_atom], w[~is_atom], av, ap, **kwargs)

    # ------------------------------------------------------------------ the law
    @property
    def support(self) -> NDArray[np.float64]:
        """Sorted support points (continuous-part points and atoms), shape (m,)."""
        return self._x

    @property
    def probabilities(self) -> NDArray[np.float64]:
        """Probability of each support point, shape (m,)."""
        return np.diff(self._cum, prepend=0.0)

    @property
    def continuous_mass(self) -> float:
        """Probability of the continuous part, ``1 - sum of atom probabilities``."""
        return float(max(0.0, 1.0 - sum(p for _, p in self.atoms)))

    def atom_probability(self, value: float) -> float:
        """Probability of the atom at ``value`` (0 if there is none)."""
        return float(sum(p for v, p in self.atoms if v == value))

    def cdf(self, y: ArrayLike) -> NDArray[np.float64]:
        """``P(Y <= y)``, atoms included; right-continuous, non-decreasing, in [0, 1]."""
        y = np.asarray(y, dtype=float)
        idx = np.searchsorted(self._x, y, side="right")
        cum = np.concatenate([[0.0], self._cum])
        return cum[idx]

    def quantile(self, p: ArrayLike) -> NDArray[np.float64]:
        """Generalised inverse ``inf {y : cdf(y) >= p}`` for ``p`` in [0, 1]."""
        p = np.asarray(p, dtype=float)
        if np.any((p < 0.0) | (p > 1.0)) or np.any(np.isnan(p)):
            raise ValueError("quantile levels must lie in [0, 1]")
        idx = np.searchsorted(self._cum, p, side="left")
        return self._x[np.clip(idx, 0, self._x.size - 1)]

    def moments(self, k: int | Sequence[int]) -> NDArray[np.float64] | float:
        """Raw moments ``E[Y**k]`` (scalar ``k`` gives a float)."""
        w = self.probabilities
        ks = np.atleast_1d(np.asarray(k, dtype=int))
        out = np.array([float(np.sum(w * self._x**kk)) for kk in ks])
        return float(out[0]) if np.ndim(k) == 0 else out

    @property
    def mean(self) -> float:
        return float(np.sum(self.probabilities * self._x))

    @property
    def var(self) -> float:
        return float(np.sum(self.probabilities * (self._x - self.mean) ** 2))

    @property
    def std(self) -> float:
        return float(np.sqrt(self.var))

    def sample(self, n: int, rng: np.random.Generator | int | None = None) -> NDArray[np.float64]:
        """``n`` independent draws (inverse-transform sampling), atoms included."""
        rng = np.random.default_rng(rng)
        return self.quantile(rng.random(n))

    # ------------------------------------------------------------------ density
    def histogram(
        self, bins: int | ArrayLike | None = None
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Histogram density of the continuous part: ``(edges (b+1,), density (b,))``.

        The density integrates to :attr:`continuous_mass`. The default number of bins is
        ``self.bins`` or, if unset, ``sqrt`` of the continuous part's effective number of points
        clipped to [10, 200].
        """
        if bins is None and self._hist is not None:
            return self._hist
        xc, wc = self._xc, self._wc
        if xc.size == 0 or not np.any(wc > 0):  # no continuous part (all mass in atoms)
            out = np.array([0.0, 1.0]), np.zeros(1)
        else:
            chosen = bins if bins is not None else self.bins
            if chosen is None:
                w = wc / wc.max()  # scaled so that tiny weights do not underflow to 0/0
                n_eff = w.sum() ** 2 / np.sum(w**2)
                chosen = int(np.clip(np.sqrt(n_eff), 10, 200))
            lo, hi = xc[0], xc[-1]
            if hi <= lo:
                lo, hi = lo - 0.5, hi + 0.5
            counts, edges = np.histogram(xc, bins=chosen, range=(lo, hi), weights=wc)
            out = edges, counts / np.diff(edges)
        if bins is None:
            self._hist = out
        return out

    def pdf(self, y: ArrayLike) -> NDArray[np.float64]:
        """Density of the continuous part at ``y`` (histogram; atoms excluded)."""
        edges, density = self.histogram()
        y = np.asarray(y, dtype=float)
        idx = np.searchsorted(edges, y, side="right") - 1
        idx = np.where(y == edges[-1], density.size - 1, idx)
        inside = (idx >= 0) & (idx < density.size)
        return np.where(inside, density[np.clip(idx, 0, density.size - 1)], 0.0)

    # ------------------------------------------------------------------ display
    def scaled(self, factor: float, unit: str) -> PropagatedDistribution:
        """The law of ``factor * Y`` (e.g. rad/s -> rpm for display), ``factor > 0``."""
        if not factor > 0.0:
            raise ValueError("factor must be > 0")
        return PropagatedDistribution(
            self._xc * factor,
            self._wc,
            tuple((v * factor, p) for v, p in self.atoms),
            atom_labels={v * factor: s for v, s in self.atom_labels.items()},
            mass_outside=self.mass_outside,
            method=self.method,
            qoi=self.qoi,
            unit=unit,
            bins=self.bins,
            info=self.info,
        )

    def summary(self) -> dict[str, Any]:
        """Plain-data summary (JSON-serialisable)."""
        q = self.quantile([0.05, 0.25, 0.5, 0.75, 0.95])
        return {
            "qoi": self.qoi,
            "method": self.method,
            "unit": self.unit,
            "mean": self.mean,
            "std": self.std,
            "quantiles": {"0.05": q[0], "0.25": q[1], "0.5": q[2], "0.75": q[3], "0.95": q[4]},
            "atoms": [
                {"value": v, "probability": p, "label": self.atom_labels.get(v, "")}
                for v, p in self.atoms
            ],
            "mass_outside": self.mass_outside,
        }

    # ------------------------------------------------------------------ export
    def _table(
        self,
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_], list[str]]:
        """Support points with their probability, CDF, atom flag and label."""
        probs = self.probabilities
        atom_values = {v for v, _ in self.atoms}
        is_atom = np.array([v in atom_values for v in self._x.tolist()], dtype=bool)
        labels = [
            self.atom_labels.get(v, "") if a else "" for v, a in zip(self._x, is_atom, strict=True)
        ]
        return probs, self._cum.copy(), is_atom, labels

    def to_xarray(self) -> Any:
        """The law as an ``xarray.Dataset`` (needs xarray), netCDF-ready.

        Dimension ``point`` (the support, ascending; coordinate ``value`` in :attr:`unit`):
        ``probability`` (of each point), ``cdf`` (``P(Y <= value)``), ``is_atom`` (0/1) and
        ``label`` (the atom's meaning, empty for continuous-part points). Dimension ``bin``:
        the continuous part's histogram ``density`` (1/unit, integrating to
        :attr:`continuous_mass`) between ``bin_lower`` and ``bin_upper``. Attributes: ``qoi``,
        ``method``, ``unit``, ``mass_outside``, ``continuous_mass``.

        Examples
        --------
        >>> law = PropagatedDistribution.from_mixture([1.0, 2.0], [0.25, 0.25], [0.0], [0.5])
        >>> ds = law.to_xarray()
        >>> ds["cdf"].values.tolist()
        [0.5, 0.75, 1.0]
        """
        try:
            import xarray as xr
        except ImportError:
            raise ImportError(
                "PropagatedDistribution.to_xarray needs xarray: pip install 'uqdrill[xarray]'"
            ) from None
        probs, cdf, is_atom, labels = self._table()
        edges, density = self.histogram()
        return xr.Dataset(
            {
                "probability": ("point", probs, {"long_name": "probability of the point"}),
                "cdf": ("point", cdf, {"long_name": "P(Y <= value)"}),
                "is_atom": ("point", is_atom.astype(np.int8), {"long_name": "1 for a point mass"}),
                "label": ("point", np.array(labels, dtype=str), {"long_name": "atom meaning"}),
                "density": (
                    "bin",
                    density,
                    {"long_name": "density of the continuous part", "units": f"1/({self.unit})"},
                ),
                "bin_lower": ("bin", edges[:-1], {"units": self.unit}),
                "bin_upper": ("bin", edges[1:], {"units": self.unit}),
            },
            coords={"value": ("point", self._x.copy(), {"units": self.unit})},
            attrs={
                "qoi": self.qoi,
                "method": self.method,
                "unit": self.unit,
                "mass_outside": self.mass_outside,
                "continuous_mass": self.continuous_mass,
            },
        )

    #: Columns of :meth:`to_csv`.
    CSV_COLUMNS = ("value", "probability", "cdf", "kind", "label", "qoi", "unit", "method")

    def to_csv(self, path: str | os.PathLike[str]) -> Path:
        """Write the law as CSV, one row per support point (ascending), plain header row.

        Columns :data:`CSV_COLUMNS`: ``value`` (in ``unit``), ``probability`` of the point,
        ``cdf`` (``P(Y <= value)``), ``kind`` (``atom`` or ``continuous``), ``label`` (the
        atom's meaning), and the law's ``qoi``, ``unit`` and ``method`` repeated on every row,
        so that any CSV reader (spreadsheet, ``pandas.read_csv``, ``numpy.genfromtxt`` with
        ``names=True``) gets a self-describing table. The probabilities sum to 1; the input
        mass outside the sweep (:attr:`mass_outside`) is in :meth:`to_xarray` and
        :meth:`summary`. :meth:`from_mixture` rebuilds the law from the atom and continuous
        rows.
        """
        probs, cdf, is_atom, labels = self._table()
        path = Path(path)
        with path.open("w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(self.CSV_COLUMNS)
            for v, p, c, a, lab in zip(self._x, probs, cdf, is_atom, labels, strict=True):
                writer.writerow(
                    [
                        repr(float(v)),
                        repr(float(p)),
                        repr(float(c)),
                        "atom" if a else "continuous",
                        lab,
                        self.qoi,
                        self.unit,
                        self.method,
                    ]
                )
        return path

    def __repr__(self) -> str:
        atoms = ", ".join(f"{v:g}: {p:.3g}" for v, p in self.atoms)
        return (
            f"PropagatedDistribution(qoi={self.qoi!r}, method={self.method!r}, "
            f"mean={self.mean:.4g} {self.unit}, std={self.std:.4g}, atoms={{{atoms}}}, "
            f"mass_outside={self.mass_outside:.3g})"
        )
