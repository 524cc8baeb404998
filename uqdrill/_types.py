"""The typed seams between the stages: structural protocols every stage may import.

A protocol names what one stage reads of another's objects, so that an analytic stand-in (e.g.
`uqdrill.uq.SyntheticSweep`) goes through the same code as the real thing and the type checker
sees every use. Classes do not inherit from these protocols: they conform by having the members
(``tests/test_conformance.py`` runs every implementation through the same checks). The module
imports no stage of uqdrill, not even for annotations (the layering contract counts those too);
the few types of higher stages it refers to are protocols of their own (`ParameterSpaceLike`)
or parameters (`QoI` is generic in the conditional laws it returns).

Readers of a sweep database (``DESIGN.md``, "Sweep database"):

- `SweepReader`: what every reader has: ``space``, ``points (n, d)``, ``a1 (n,)``, the runs'
  output time grid ``t``, ``derived(name) -> (n,)``, ``len()``.
- `StickReader`: and the stick phases of each sample (``stick_durations``).
- `FullSweepReader`: and the time series (``channels``, ``channel(name)``): a full store, a
  version-1 file, `uqdrill.uq.SyntheticSweep`.
- `CompactSweepReader`: and per-sample quantiles of the channels (``quantile_levels``,
  ``quantiles(name)``): a compact store.

Members a reader may lack, read with ``getattr(db, name, default)``: ``path`` (the file, None
for a stand-in), ``params`` (the parameter set it ran with; `ParamsReader` where it is needed),
``store`` (``"full"`` or ``"compact"``), ``stick_censored``, ``failed``, ``attrs``, ``window``
and ``stick_threshold``.

Laws: `Law` (a univariate marginal in scipy.stats's vocabulary: a frozen scipy.stats law, an
`uqdrill.uq.EmpiricalLaw`; a chaospy law is accepted where a marginal is, through an adapter),
`CdfLaw` (any of these, where only the CDF is read) and `JointLawLike` (`uqdrill.uq.JointLaw`).
QoIs: `QoI`. Surrogates over the unit cube of a space (`uqdrill.uq._nd`,
`uqdrill.uq._durations_nd`): `Surrogate`, the scikit-learn contract every one keeps
(``__init__`` stores its settings, ``fit`` returns the estimator, what it learns ends in
``_``), and one protocol per kind: `RegimeModel`, `ScalarModel`, `QuantileModel`,
`DurationModel`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Protocol, Self, TypeVar, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "AxisLike",
    "CdfLaw",
    "CompactSweepReader",
    "DurationModel",
    "FullSweepReader",
    "JointLawLike",
    "Law",
    "ParameterSpaceLike",
    "ParamsReader",
    "QoI",
    "QuantileModel",
    "RegimeModel",
    "ScalarModel",
    "StickReader",
    "Surrogate",
    "SweepReader",
]

LawsT_co = TypeVar("LawsT_co", covariant=True)


# --- parameter spaces ---------------------------------------------------------------------------


@runtime_checkable
class AxisLike(Protocol):
    """One axis of a parameter space (`uqdrill.space.Axis`)."""

    @property
    def name(self) -> str: ...
    @property
    def path(self) -> str: ...
    @property
    def lo(self) -> float: ...
    @property
    def hi(self) -> float: ...
    @property
    def units(self) -> str: ...
    @property
    def scale(self) -> str: ...
    @property
    def role(self) -> str: ...
    def to_unit(self, x: ArrayLike) -> NDArray[np.float64]: ...
    def from_unit(self, u: ArrayLike) -> NDArray[np.float64]: ...


@runtime_checkable
class ParameterSpaceLike(Protocol):
    """What is read of a database's parameter space (`uqdrill.space.ParameterSpace`)."""

    @property
    def axes(self) -> tuple[AxisLike, ...]: ...
    @property
    def names(self) -> tuple[str, ...]: ...
    @property
    def paths(self) -> tuple[str, ...]: ...
    @property
    def dim(self) -> int: ...
    @property
    def lower(self) -> NDArray[np.float64]: ...
    @property
    def upper(self) -> NDArray[np.float64]: ...
    @property
    def uncertain(self) -> tuple[str, ...]: ...
    @property
    def design(self) -> tuple[str, ...]: ...
    def axis(self, name: str) -> AxisLike: ...
    def index(self, name: str) -> int: ...
    def check_points(self, points: ArrayLike, *, rtol: float = ...) -> NDArray[np.float64]: ...
    def to_unit(self, points: ArrayLike) -> NDArray[np.float64]: ...
    def from_unit(self, u: ArrayLike) -> NDArray[np.float64]: ...
    # the parameter set is the params stage's `DrillStringParams`, typed there
    def apply(self, params: Any, point: Sequence[float] | NDArray[np.float64]) -> Any: ...
    def to_json(self) -> str: ...


# --- sweep readers ------------------------------------------------------------------------------


@runtime_checkable
class SweepReader(Protocol):
    """What every reader of a sweep database has (successful samples only, rows in the order
    of `points`).

    ``points`` is ``(n, d)`` SI in the axis order of ``space`` (a store sorts it
    lexicographically; a one-axis reader ascending in ``a1``); ``a1`` is ``(n,)``, the
    Tucker-Wang ``a1`` of each sample (m/s); ``t (n_t,)`` the output time grid of the runs
    (s, ascending; a compact store keeps it too); ``derived(name)`` is ``(n,)`` for a per-sample
    scalar (``ssi``, ``stick_slip``, ``sustained_stick_slip``, ...; flags are bool) and
    ``(n, 2)`` for ``window``; it raises `KeyError` for a name it does not hold.
    """

    @property
    def space(self) -> ParameterSpaceLike: ...
    @property
    def points(self) -> NDArray[np.float64]: ...
    @property
    def a1(self) -> NDArray[np.float64]: ...
    @property
    def t(self) -> NDArray[np.float64]: ...
    def __len__(self) -> int: ...
    def derived(self, name: str) -> NDArray[Any]: ...


@runtime_checkable
class StickReader(SweepReader, Protocol):
    """A reader with each sample's stick phases: ``stick_durations`` is a list of ``n`` arrays
    ``(k_i,)`` in s (empty without a stick phase); ``stick_censored`` (optional, the same shapes,
    bool) says which phases a window end cuts."""

    @property
    def stick_durations(self) -> list[NDArray[np.float64]]: ...


@runtime_checkable
class FullSweepReader(StickReader, Protocol):
    """A reader with the time series: ``channels`` the stored names, ``channel(name)``
    ``(n, n_t)`` (or ``(n, n_t, n_monitor)`` for the lateral trajectories) on the grid ``t``,
    SI units; `KeyError` for a channel not stored."""

    @property
    def channels(self) -> tuple[str, ...]: ...
    def channel(self, name: str) -> NDArray[np.float64]: ...


@runtime_checkable
class ParamsReader(FullSweepReader, Protocol):
    """A full reader that knows the parameter set its runs used: ``params``, a
    `uqdrill.params.DrillStringParams` (typed in the params stage), with ``space.apply(params,
    point)`` the parameters of a sample (a store, a version-1 file; None for a stand-in)."""

    @property
    def params(self) -> Any: ...


@runtime_checkable
class CompactSweepReader(SweepReader, Protocol):
    """A reader with per-sample quantiles of the channels over the analysis window:
    ``quantile_levels (q,)`` ascending in [0, 1], ``quantiles(name)`` ``(n, q)`` (each row
    non-decreasing); `KeyError` for a channel without quantiles."""

    @property
    def quantile_levels(self) -> NDArray[np.float64]: ...
    def quantiles(self, name: str) -> NDArray[np.float64]: ...


# --- laws ---------------------------------------------------------------------------------------


@runtime_checkable
class CdfLaw(Protocol):
    """What the one-axis steps read of a law of ``a1``: its ``cdf`` (a `Law`, or a chaospy
    law)."""

    def cdf(self, x: ArrayLike) -> Any: ...


@runtime_checkable
class Law(CdfLaw, Protocol):
    """A univariate law in scipy.stats's vocabulary (a frozen scipy.stats law,
    `uqdrill.uq.EmpiricalLaw`): ``cdf``, ``ppf`` (its inverse on [0, 1]), ``pdf`` and
    ``support() -> (lo, hi)``."""

    def ppf(self, q: ArrayLike) -> Any: ...
    def pdf(self, x: ArrayLike) -> Any: ...
    def support(self) -> tuple[float, float]: ...


@runtime_checkable
class JointLawLike(Protocol):
    """The joint law of named parameters (`uqdrill.uq.JointLaw`): columns in the order of
    ``names``; ``ppf`` maps ``(n, dim)`` independent uniforms to draws; ``box_mass`` is the
    probability of the box ``lower <= X <= upper``."""

    @property
    def names(self) -> tuple[str, ...]: ...
    @property
    def dim(self) -> int: ...
    def rvs(self, size: int, random_state: Any = None) -> NDArray[np.float64]: ...
    def ppf(self, u: ArrayLike) -> NDArray[np.float64]: ...
    def pdf(self, x: ArrayLike) -> NDArray[np.float64]: ...
    def logpdf(self, x: ArrayLike) -> NDArray[np.float64]: ...
    def box_mass(self, lower: ArrayLike, upper: ArrayLike) -> float: ...


# --- quantities of interest ---------------------------------------------------------------------


@runtime_checkable
class QoI(Protocol[LawsT_co]):
    """What a propagation method needs from a quantity of interest: its ``name`` and SI
    ``unit``, and the conditional law of each sample, from a database (`conditional`) or
    from simulation results (`conditional_from_results`, ``.t``, ``.channels``, ``.stick``).
    Generic in the conditional laws' type (`uqdrill.uq.qoi.ConditionalLaws`, which lives in
    the uq stage: ``uqdrill.uq.qoi.QuantityOfInterest = QoI[ConditionalLaws]``)."""

    @property
    def name(self) -> str: ...
    @property
    def unit(self) -> str: ...
    def conditional(self, db: FullSweepReader) -> LawsT_co: ...
    def conditional_from_results(self, a1: ArrayLike, results: Sequence[Any]) -> LawsT_co: ...


# --- surrogates ---------------------------------------------------------------------------------


@runtime_checkable
class Surrogate(Protocol):
    """The estimator contract of every surrogate (scikit-learn's): ``__init__`` only stores
    its settings (``random_state`` among them), ``fit(...)`` learns from ``(n, d)`` points of
    the unit cube and returns the estimator itself, and what it learns ends in ``_``."""

    random_state: int

    def fit(self, *args: Any, **kwargs: Any) -> Self: ...


@runtime_checkable
class RegimeModel(Surrogate, Protocol):
    """A fitted classifier of a regime flag (`uqdrill.uq._nd.RegimeClassifier`): ``(m,)``
    predictions at ``(m, d)`` unit points, ``latent`` the GP's ``(mu, sigma)``,
    ``probability_error(u)`` one standard error of ``mean(predict_proba(u))``, ``cv_error_``
    the K-fold misclassification rate."""

    cv_error_: float

    def predict(self, u: ArrayLike) -> NDArray[np.bool_]: ...
    def predict_proba(self, u: ArrayLike) -> NDArray[np.float64]: ...
    def latent(self, u: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...
    def probability_error(self, u: ArrayLike) -> float: ...


@runtime_checkable
class ScalarModel(Surrogate, Protocol):
    """A fitted surrogate of a scalar QoI (`uqdrill.uq._nd.ScalarSurrogate`): ``predict(u)``
    is ``(mean, std)``, each ``(m,)``; ``cv_rmse_`` the K-fold RMSE in the QoI's unit."""

    cv_rmse_: float

    def predict(self, u: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...


@runtime_checkable
class QuantileModel(Surrogate, Protocol):
    """A fitted surrogate of a per-sample law (`uqdrill.uq._nd.QuantileSurrogate`):
    ``predict(u)`` is ``(rows, weights)``, quantile rows ``(m r, q)`` and their weights (summing
    to ``m``); ``law_error(u)`` one standard error of the pooled CDF; ``cv_ks_`` the K-fold
    mean KS distance of one sample's law."""

    cv_ks_: float

    def predict(self, u: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]: ...
    def law_error(self, u: ArrayLike, *, max_points: int = ...) -> float: ...


@runtime_checkable
class DurationModel(Surrogate, Protocol):
    """A fitted surrogate of the stick durations (`uqdrill.uq._durations_nd.DurationSurrogate`):
    ``law(u)`` is ``(values, weights, p_none)``, the pooled duration law at the points (weights
    summing to ``1 - p_none``); ``errors(u)`` its stated errors (``ks_error``, ``cv_ks``, ...)."""

    def law(self, u: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64], float]: ...
    def errors(self, u: ArrayLike, grid: ArrayLike | None = None) -> dict[str, Any]: ...
