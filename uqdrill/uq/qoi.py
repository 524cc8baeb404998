"""Quantities of interest (QoIs) extracted from a sweep database or from simulation results.

A QoI turns each sweep sample (one value of ``a1``) into a *conditional law*: point masses
(atoms, e.g. "no stick phase at all" or an exactly steady bit speed) plus a continuous part given
by equally weighted values (the per-sample empirical distribution). The propagation methods of
:mod:`uqdrill.uq.propagate` mix these conditional laws over the input law of ``a1``.

The database is only used through its reader interface (``DESIGN.md``; the protocols of
`uqdrill._types`): ``.a1 (n,)`` ascending, ``.t (n_t,)``, ``.channel(name) -> (n, n_t)``,
``.derived(name) -> (n,)``, ``.stick_durations`` (list of ``(k_i,)``) and ``.stick_censored``.
Simulation results are used through ``.t``, ``.channels[name]`` and ``.stick`` (``durations``,
``censored``, ``fraction``, ``ssi``, ``stick_slip``).

Values are in SI units (speeds in rad/s); :func:`to_rpm` / :func:`from_rpm` convert for display.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uqdrill._types import FullSweepReader, QoI, StickReader, SweepReader

__all__ = [
    "CHANNEL_UNITS",
    "RPM_PER_RAD_S",
    "ConditionalLaws",
    "PooledChannel",
    "QuantityOfInterest",
    "ScalarDerived",
    "StickDurations",
    "from_rpm",
    "to_rpm",
]

#: rpm per rad/s (60 / 2 pi).
RPM_PER_RAD_S = 60.0 / (2.0 * math.pi)

#: SI unit of each stored channel (``DESIGN.md``).
CHANNEL_UNITS = {
    "bit_speed": "rad/s",
    "top_speed": "rad/s",
    "bit_angle": "rad",
    "top_angle": "rad",
    "top_torque": "N m",
    "tob": "N m",
    "bit_force": "N",
    "rop": "m/s",
    "bit_z": "m",
    "top_z": "m",
    "wall_contact_force": "N",
    "lateral_x": "m",
    "lateral_y": "m",
    "max_radial_offset": "m",
}

NO_STICK_LABEL = "no stick phase"


def to_rpm(omega: ArrayLike) -> NDArray[np.float64]:
    """Angular speed in rad/s -> rpm."""
    return np.asarray(omega, dtype=np.float64) * RPM_PER_RAD_S


def from_rpm(rpm: ArrayLike) -> NDArray[np.float64]:
    """Angular speed in rpm -> rad/s."""
    return np.asarray(rpm, dtype=np.float64) / RPM_PER_RAD_S


@dataclass(frozen=True)
class ConditionalLaws:
    """Per-sample conditional laws of a QoI.

    Attributes
    ----------
    a1 : ndarray, shape (n,)
        Ascending ``a1`` of the samples (m/s).
    values : tuple of ndarray
        ``values[i]`` (k_i,) sorted: the continuous part of sample ``i``, each point with
        probability ``continuous_mass[i] / k_i``.
    atom_values : ndarray, shape (n_atoms,)
        Point-mass locations shared by all samples.
    atom_probs : ndarray, shape (n, n_atoms)
        Probability of each atom in each sample.
    atom_labels : tuple of str
        Meaning of each atom.
    name, unit : str
        QoI name and SI unit.
    scalar : bool
        True when each sample has a single value (GP-able).
    regime : ndarray of int, shape (n,), optional
        A label of the sample's dynamic regime where the QoI's law is made of discrete
        events (the number of stick phases for :class:`StickDurations`). Surrogates that
        interpolate between samples do so only between samples of the same regime.
    """

    a1: NDArray[np.float64]
    values: tuple[NDArray[np.float64], ...]
    atom_values: NDArray[np.float64]
    atom_probs: NDArray[np.float64]
    atom_labels: tuple[str, ...]
    name: str
    unit: str
    scalar: bool = False
    regime: NDArray[np.int64] | None = None

    @property
    def n(self) -> int:
        return int(self.a1.size)

    @property
    def continuous_mass(self) -> NDArray[np.float64]:
        """``1 - sum of atom probabilities`` per sample, shape (n,)."""
        total: NDArray[np.float64] = self.atom_probs.sum(axis=1)
        return np.clip(1.0 - total, 0.0, 1.0)

    def quantile_matrix(self, n_levels: int | None = None) -> NDArray[np.float64]:
        """Quantile functions of the continuous parts at levels ``(k + 0.5) / K``.

        Returns ``(n, K)``; rows of samples without a continuous part are filled with the
        nearest sample's row (in ``a1``) so that surrogates see a continuous extension (their
        weight is zero). ``K`` defaults to the largest ``k_i``; with ``K == k_i`` the row is
        exactly the sorted values.
        """
        lengths = np.array([v.size for v in self.values])
        k_max = int(lengths.max()) if lengths.size else 0
        if k_max == 0:
            return np.zeros((self.n, 0))
        n_levels = k_max if n_levels is None else int(n_levels)
        levels = (np.arange(n_levels) + 0.5) / n_levels
        out = np.full((self.n, n_levels), np.nan)
        for i, v in enumerate(self.values):
            if v.size:
                out[i] = v[np.minimum((levels * v.size).astype(int), v.size - 1)]
        defined = np.flatnonzero(lengths > 0)
        missing = np.flatnonzero(lengths == 0)
        if missing.size:
            pos = np.clip(np.searchsorted(defined, missing), 0, defined.size - 1)
            left = np.clip(pos - 1, 0, defined.size - 1)
            nearer_left = np.abs(self.a1[defined[left]] - self.a1[missing]) <= np.abs(
                self.a1[defined[pos]] - self.a1[missing]
            )
            out[missing] = out[np.where(nearer_left, defined[left], defined[pos])]
        return out

    def mixture(
        self, weights: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """Mix the samples with ``weights`` (n,): ``(values, value_weights, atom_values,
        atom_probs)``, the input of :meth:`PropagatedDistribution.from_mixture`."""
        weights = np.asarray(weights, dtype=float)
        cont = weights * self.continuous_mass
        lengths = np.array([v.size for v in self.values])
        per_point = np.where(lengths > 0, cont / np.maximum(lengths, 1), 0.0)
        values = np.concatenate([*self.values, np.empty(0)])
        value_weights = np.repeat(per_point, lengths)
        return values, value_weights, self.atom_values, weights @ self.atom_probs

    @classmethod
    def from_samples(
        cls,
        a1: ArrayLike,
        continuous: Sequence[ArrayLike],
        atoms: Sequence[dict[float, float]],
        labels: dict[float, str],
        *,
        name: str,
        unit: str,
        scalar: bool = False,
        regime: ArrayLike | None = None,
    ) -> ConditionalLaws:
        """Assemble from per-sample continuous values and ``{atom value: probability}``."""
        a1 = np.asarray(a1, dtype=float)
        atom_values = np.array(sorted({v for d in atoms for v in d}), dtype=float)
        probs = np.zeros((a1.size, atom_values.size))
        for i, d in enumerate(atoms):
            for v, p in d.items():
                probs[i, np.searchsorted(atom_values, v)] = p
        vals = tuple(np.sort(np.asarray(v, dtype=float).ravel()) for v in continuous)
        return cls(
            a1=a1,
            values=vals,
            atom_values=atom_values,
            atom_probs=probs,
            atom_labels=tuple(labels.get(v, f"{name} = {v:g}") for v in atom_values),
            name=name,
            unit=unit,
            scalar=scalar,
            regime=None if regime is None else np.asarray(regime, dtype=np.int64),
        )

    def subset(self, index: ArrayLike) -> ConditionalLaws:
        """The laws of the samples ``index`` (e.g. a leave-one-out check)."""
        idx = np.asarray(index)
        return ConditionalLaws(
            a1=self.a1[idx],
            values=tuple(self.values[i] for i in np.arange(self.n)[idx]),
            atom_values=self.atom_values,
            atom_probs=self.atom_probs[idx],
            atom_labels=self.atom_labels,
            name=self.name,
            unit=self.unit,
            scalar=self.scalar,
            regime=None if self.regime is None else self.regime[idx],
        )


#: What a propagation method needs from a QoI (`uqdrill._types.QoI`, returning the conditional
#: laws of this module).
QuantityOfInterest = QoI[ConditionalLaws]


def _window_index(
    t: NDArray[np.float64], t_start: float, t_end: float, step: float
) -> tuple[NDArray[np.intp], NDArray[np.float64] | None]:
    """Indices and fractions to sample ``t_start:step:t_end`` from the grid ``t``."""
    n = int(math.floor((t_end - t_start) / step + 1e-9)) + 1
    wanted = t_start + step * np.arange(n)
    tol = 1e-6 * step
    if wanted[0] < t[0] - tol or wanted[-1] > t[-1] + tol:
        raise ValueError(
            f"the pooling window [{t_start:g}, {t_end:g}] s is not inside the stored time "
            f"range [{t[0]:g}, {t[-1]:g}] s"
        )
    idx = np.clip(np.searchsorted(t, wanted - tol), 0, t.size - 1)
    if np.all(np.abs(t[idx] - wanted) <= tol):
        return idx, None
    idx = np.clip(np.searchsorted(t, wanted, side="right") - 1, 0, t.size - 2)
    frac = np.clip((wanted - t[idx]) / (t[idx + 1] - t[idx]), 0.0, 1.0)
    return idx, frac


def _split_ties(
    row: NDArray[np.float64], min_count: int
) -> tuple[NDArray[np.float64], dict[float, float]]:
    """Split values repeated at least ``min_count`` times off as atoms."""
    values, counts = np.unique(row, return_counts=True)
    heavy = counts >= min_count
    if not heavy.any():
        return np.sort(row), {}
    atoms = {float(v): c / row.size for v, c in zip(values[heavy], counts[heavy], strict=True)}
    return np.sort(row[~np.isin(row, values[heavy])]), atoms


@dataclass(frozen=True)
class PooledChannel:
    """A channel pooled over the time samples ``t_start:step:t_end`` (paper Figs 5-6).

    Each sample's conditional law is the empirical distribution of its pooled values. Values
    that repeat exactly in at least ``atom_min_fraction`` of a sample's time points (an
    exactly steady or exactly stuck bit, in synthetic or idealised data) are reported as atoms.

    Parameters
    ----------
    name : str
        Channel name (``DESIGN.md``), SI units (rad/s for speeds).
    t_start : float
        Start of the pooling window (s); the paper's 1 s by default.
    t_end : float, optional
        End of the pooling window (s); by default the end of the stored time grid of the
        database (or of each simulation result), so the window follows the data: the
        paper's ``t = 1:0.1:100`` for a 100 s database, ``1:0.1:50`` for a 50 s one.
    step : float, optional
        Pooling step (s); by default the spacing of the stored grid (0.1 s in the paper).
        Times that are not on the stored grid are linearly interpolated.
    monitor : int, optional
        Monitor-depth index for the ``(n, n_t, n_monitor)`` channels (``lateral_x``, ...).
    atom_min_fraction : float
        Exact-repeat fraction above which a value is an atom.
    """

    name: str = "bit_speed"
    t_start: float = 1.0
    t_end: float | None = None
    step: float | None = None
    monitor: int | None = None
    atom_min_fraction: float = 0.01

    def __post_init__(self) -> None:
        for key in ("t_start", "t_end", "step"):
            value = getattr(self, key)
            if value is None and key != "t_start":
                continue
            if isinstance(value, bool) or not isinstance(value, int | float | np.floating):
                raise ValueError(f"PooledChannel.{key}={value!r} must be a number of seconds")
            if not math.isfinite(value):
                raise ValueError(f"PooledChannel.{key}={value!r} must be finite (s)")
        if self.step is not None and not self.step > 0.0:
            raise ValueError(f"PooledChannel.step={self.step!r} must be > 0 (s)")
        if self.t_end is not None and not self.t_end > self.t_start:
            raise ValueError(
                f"PooledChannel window [t_start={self.t_start!r}, t_end={self.t_end!r}] s is "
                "empty or reversed; t_end must be larger than t_start"
            )
        fraction = self.atom_min_fraction
        if not (isinstance(fraction, int | float) and 0.0 < fraction <= 1.0):
            raise ValueError(
                f"PooledChannel.atom_min_fraction={fraction!r} must be in (0, 1] (the fraction "
                "of exact repeats of a value that makes it an atom)"
            )

    def window(self, t: ArrayLike) -> tuple[float, float, float]:
        """``(t_start, t_end, step)`` (s) used on the stored time grid ``t``."""
        t = np.asarray(t, dtype=float)
        t_end = float(t[-1]) if self.t_end is None else float(self.t_end)
        if self.step is not None:
            step = float(self.step)
        else:
            # the mean spacing (t[-1] - t[0]) / (n - 1): exact on the uniform output grids
            step = float((t[-1] - t[0]) / (t.size - 1)) if t.size > 1 else 1.0
        if not t_end > self.t_start:
            raise ValueError(
                f"the stored time grid ends at {float(t[-1]):g} s, not after the pooling "
                f"window's start t_start={self.t_start:g} s; pass an earlier t_start"
            )
        return float(self.t_start), t_end, step

    @property
    def unit(self) -> str:
        return CHANNEL_UNITS.get(self.name, "")

    def _pool(self, t: NDArray[np.float64], data: NDArray[np.float64]) -> NDArray[np.float64]:
        if data.ndim == 3:
            if self.monitor is None:
                raise ValueError(f"channel {self.name!r} has monitor depths; pass monitor=")
            data = data[:, :, self.monitor]
        t = np.asarray(t, float)
        idx, frac = _window_index(t, *self.window(t))
        if frac is None:
            samples: NDArray[np.float64] = data[:, idx]
            return samples
        return data[:, idx] * (1.0 - frac) + data[:, idx + 1] * frac

    def _build(self, a1: NDArray[np.float64], pooled: NDArray[np.float64]) -> ConditionalLaws:
        min_count = max(2, math.ceil(self.atom_min_fraction * pooled.shape[1]))
        cont, atoms = zip(*(_split_ties(row, min_count) for row in pooled), strict=True)
        labels = {v: f"{self.name} = {v:g} {self.unit}" for d in atoms for v in d}
        return ConditionalLaws.from_samples(a1, cont, atoms, labels, name=self.name, unit=self.unit)

    def conditional(self, db: FullSweepReader) -> ConditionalLaws:
        pooled = self._pool(db.t, np.asarray(db.channel(self.name), dtype=float))
        return self._build(np.asarray(db.a1, dtype=float), pooled)

    def conditional_from_results(self, a1: ArrayLike, results: Sequence[Any]) -> ConditionalLaws:
        pooled = np.stack(
            [self._pool(r.t, np.asarray(r.channels[self.name], float)[None])[0] for r in results]
        )
        return self._build(np.asarray(a1, dtype=float), pooled)


@dataclass(frozen=True)
class StickDurations:
    """Stick-phase durations (paper Figs 9-10), with "no stick phase" as an atom at 0 s.

    Each sample with ``k_i > 0`` stick phases contributes its durations with probability
    ``1 / k_i`` each (the per-sample empirical law); a sample with no stick phase contributes a
    point mass at 0 s labelled ``"no stick phase"``, so ``atoms`` gives the probability of no
    stick-slip at all. Phases cut by the window ends (censored) are kept by default; with
    ``include_censored=False`` they are dropped, except in a sample whose phases are all
    censored (then they are kept, as lower bounds, rather than calling it "no stick").

    The regime of a sample (:attr:`ConditionalLaws.regime`) is its number of stick phases in
    the window: where it changes between neighbouring samples the durations do not vary
    continuously (a phase appears, splits or vanishes), so interpolation stops there.
    """

    include_censored: bool = True
    name: str = "stick_duration"
    unit: str = "s"

    def _build(
        self,
        a1: NDArray[np.float64],
        durations: Sequence[ArrayLike],
        censored: Sequence[ArrayLike | None],
    ) -> ConditionalLaws:
        cont, atoms, regime = [], [], []
        for d, c in zip(durations, censored, strict=True):
            d = np.asarray(d, dtype=float).ravel()
            regime.append(d.size)
            c = np.asarray(c, dtype=bool).ravel() if c is not None else np.zeros(d.size, bool)
            if not self.include_censored and (~c).any():
                d = d[~c]
            if d.size == 0:
                cont.append(np.empty(0))
                atoms.append({0.0: 1.0})
            else:
                cont.append(d)
                atoms.append({})
        return ConditionalLaws.from_samples(
            a1,
            cont,
            atoms,
            {0.0: NO_STICK_LABEL},
            name=self.name,
            unit=self.unit,
            regime=regime,
        )

    def conditional(self, db: StickReader) -> ConditionalLaws:
        censored = getattr(db, "stick_censored", None)
        durations = list(db.stick_durations)
        if censored is None:
            censored = [None] * len(durations)
        return self._build(np.asarray(db.a1, dtype=float), durations, list(censored))

    def conditional_from_results(self, a1: ArrayLike, results: Sequence[Any]) -> ConditionalLaws:
        return self._build(
            np.asarray(a1, dtype=float),
            [r.stick.durations for r in results],
            [getattr(r.stick, "censored", None) for r in results],
        )


_DERIVED_UNITS = {
    "ssi": "1",
    "stick_fraction": "1",
    "stick_slip": "1",
    "n_stick_phases": "1",
    "mean_stick_duration": "s",
}
_DISCRETE = {"stick_slip", "n_stick_phases"}


def _from_stick(stick: Any, name: str) -> float:
    if name == "ssi":
        return float(stick.ssi)
    if name == "stick_fraction":
        return float(stick.fraction)
    if name == "stick_slip":
        return float(bool(stick.stick_slip))
    durations = np.asarray(stick.durations, dtype=float)
    if name == "n_stick_phases":
        return float(durations.size)
    return float(durations.mean()) if durations.size else math.nan


@dataclass(frozen=True)
class ScalarDerived:
    """A per-sample scalar: ``ssi``, ``stick_fraction``, ``stick_slip`` (0/1), ``n_stick_phases``
    or ``mean_stick_duration``.

    ``stick_slip`` and ``n_stick_phases`` are discrete: every value is an atom, so the
    probability of stick-slip is ``atom_probability(1.0)``. For the others, a value taken
    exactly by at least a fraction ``atom_min_fraction`` of the samples (and by 2 at least;
    e.g. ``stick_fraction == 0`` or ``ssi == 0`` in steady rotation) is an atom; occasional
    ties of a few samples (``stick_fraction`` is a count over the window) are not.
    NaN (``mean_stick_duration`` without stick phase) becomes an atom at ``nan_value``
    labelled "no stick phase".
    """

    name: str
    atom_min_fraction: float = 0.05
    nan_value: float = 0.0

    def __post_init__(self) -> None:
        if self.name not in _DERIVED_UNITS:
            raise ValueError(
                f"unknown derived quantity {self.name!r}; choose one of {sorted(_DERIVED_UNITS)}"
            )

    @property
    def unit(self) -> str:
        return _DERIVED_UNITS[self.name]

    def _build(self, a1: NDArray[np.float64], values: NDArray[Any]) -> ConditionalLaws:
        values = np.asarray(values, dtype=float).ravel()
        infinite = np.isinf(values)
        if infinite.any():
            where = ", ".join(f"{x:.6g}" for x in np.asarray(a1, dtype=float).ravel()[infinite][:5])
            raise ValueError(
                f"{self.name} is infinite for the samples at a1 = {where} m/s (the SSI is "
                "undefined when the mean bit speed over the window is <= 0); propagate "
                "stick_fraction or the pooled bit speed instead, or restrict the sweep"
            )
        is_nan = np.isnan(values)
        finite = values[~is_nan]
        if self.name in _DISCRETE:
            atom_set = set(np.unique(finite).tolist())
        else:
            uniq, counts = np.unique(finite, return_counts=True)
            min_ties = max(2, math.ceil(self.atom_min_fraction * values.size))
            atom_set = set(uniq[counts >= min_ties].tolist())
        labels = {v: f"{self.name} = {v:g}" for v in atom_set}
        if is_nan.any():
            labels[self.nan_value] = NO_STICK_LABEL
        cont, atoms = [], []
        for v, nan in zip(values, is_nan, strict=True):
            if nan:
                cont.append(np.empty(0))
                atoms.append({self.nan_value: 1.0})
            elif v in atom_set:
                cont.append(np.empty(0))
                atoms.append({float(v): 1.0})
            else:
                cont.append(np.array([v]))
                atoms.append({})
        return ConditionalLaws.from_samples(
            a1, cont, atoms, labels, name=self.name, unit=self.unit, scalar=True
        )

    def conditional(self, db: SweepReader) -> ConditionalLaws:
        return self._build(np.asarray(db.a1, dtype=float), np.asarray(db.derived(self.name)))

    def conditional_from_results(self, a1: ArrayLike, results: Sequence[Any]) -> ConditionalLaws:
        values = np.array([_from_stick(r.stick, self.name) for r in results])
        return self._build(np.asarray(a1, dtype=float), values)
