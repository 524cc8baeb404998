"""Accuracy of a propagated law against direct Monte Carlo (or any reference law)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import chaospy
import numpy as np
from numpy.typing import ArrayLike

from uqdrill.uq._base import as_qoi
from uqdrill.uq._propagated import PropagatedDistribution
from uqdrill.uq.qoi import ConditionalLaws

__all__ = [
    "MonteCarloResult",
    "bootstrap_ks_noise",
    "ValidationReport",
    "direct_monte_carlo",
    "ks_distance",
    "monte_carlo_from_results",
    "validate",
    "w1_distance",
]


@dataclass(frozen=True)
class ValidationReport:
    """Distances and errors of a propagated law against a reference law.

    Attributes
    ----------
    ks : float
        Kolmogorov-Smirnov distance ``sup_y |F(y) - G(y)|`` (atoms included).
    w1 : float
        Wasserstein-1 distance ``int |F(y) - G(y)| dy`` (unit of the QoI).
    mean_error, std_error : float
        Propagated minus reference (unit of the QoI).
    quantile_errors : dict
        Level -> propagated minus reference quantile.
    atom_errors : dict
        Atom value -> propagated minus reference probability (atoms of either law).
    n_reference : int
        Number of reference samples (simulations for Monte Carlo).
    ks_noise : float
        Monte Carlo noise of the reference, a scale below which KS differences are noise:
        the median KS between the reference law and its bootstrap replicates over whole runs
        (:func:`bootstrap_ks_noise`). A run pools many correlated time samples, so this is
        far below the ``0.87 / sqrt(n)`` of ``n`` independent values (used only when the
        per-run laws are not available, see ``ks_noise_method``).
    ks_noise_method : str
        How ``ks_noise`` was obtained: ``"bootstrap over runs (B resamples)"`` or
        ``"0.87/sqrt(n)"``.
    """

    ks: float
    w1: float
    mean_error: float
    std_error: float
    quantile_errors: dict[str, float]
    atom_errors: dict[str, float]
    n_reference: int
    ks_noise: float
    ks_noise_method: str = ""
    method: str = ""
    qoi: str = ""
    extra: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-serialisable data."""
        return asdict(self)


def _as_law(reference: Any) -> tuple[PropagatedDistribution, int, Any]:
    """The reference law, its number of runs and its per-run laws (or None)."""
    if isinstance(reference, MonteCarloResult):
        return reference.distribution, reference.n, reference.laws
    if isinstance(reference, PropagatedDistribution):
        return reference, int(reference.info.get("n_samples", reference.support.size)), None
    samples = np.asarray(reference, dtype=float).ravel()
    laws = ConditionalLaws.from_samples(
        np.arange(samples.size, dtype=float),
        [[v] for v in samples],
        [{} for _ in samples],
        {},
        name="",
        unit="",
        scalar=True,
    )
    return PropagatedDistribution.from_samples(samples), samples.size, laws


def _run_cdfs(laws: ConditionalLaws, y: np.ndarray) -> np.ndarray:
    """CDF of every run's conditional law at the points ``y``: shape ``(n_runs, len(y))``."""
    out = np.zeros((laws.n, y.size))
    cont = laws.continuous_mass
    for i, v in enumerate(laws.values):
        if v.size:
            out[i] = cont[i] * np.searchsorted(v, y, side="right") / v.size
    if laws.atom_values.size:
        below = laws.atom_values[None, :] <= y[:, None]  # (len(y), n_atoms)
        out += laws.atom_probs @ below.T
    return out


def bootstrap_ks_noise(
    laws: ConditionalLaws,
    *,
    n_boot: int = 500,
    random_state: np.random.Generator | int | None = None,
    n_points: int = 4000,
) -> float:
    """Monte Carlo noise of a pooled reference law, by bootstrap over whole runs.

    The reference is the equal-weight mixture of the runs' conditional laws ``F_i``. Each
    replicate draws ``n`` runs with replacement (counts ``c_i``) and measures
    ``sup_y |sum_i (c_i / n - 1 / n) F_i(y)|``, the KS distance between the resampled and the
    full pooled law; the result is the median over replicates. Resampling whole runs keeps
    the correlation of the time samples pooled inside a run (a run is one draw of ``a1``).
    For a stratified design it is the noise a plain Monte Carlo reference of ``n`` runs
    would have, an upper bound of the stratified one.

    Parameters
    ----------
    laws : ConditionalLaws
        The runs' conditional laws (``MonteCarloResult.laws``).
    n_boot : int
        Bootstrap replicates.
    random_state : numpy Generator or seed, optional
    n_points : int
        The supremum is taken over the atoms and this many quantiles of the pooled law.

    Returns
    -------
    float

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> x = rng.normal(size=400)
    >>> _, _, laws = _as_law(x)
    >>> noise = bootstrap_ks_noise(laws, random_state=1)
    >>> bool(0.6 < noise * np.sqrt(400) < 1.1)  # iid values: about 0.87 / sqrt(n)
    True
    """
    if isinstance(n_boot, bool) or not isinstance(n_boot, int) or n_boot < 1:
        raise ValueError(f"n_boot={n_boot!r} must be an integer >= 1")
    rng = np.random.default_rng(random_state)
    n = laws.n
    pooled = np.concatenate([*laws.values, np.empty(0)])
    if pooled.size:
        levels = (np.arange(n_points) + 0.5) / n_points
        y = np.unique(np.concatenate([np.quantile(pooled, levels), laws.atom_values]))
    else:
        y = np.unique(laws.atom_values)
    if y.size == 0 or n < 2:
        return 0.0
    cdfs = _run_cdfs(laws, y)
    counts = rng.multinomial(n, np.full(n, 1.0 / n), size=n_boot)
    deviation = (counts / n - 1.0 / n) @ cdfs
    return float(np.median(np.max(np.abs(deviation), axis=1)))


def ks_distance(a: PropagatedDistribution, b: PropagatedDistribution) -> float:
    """Exact KS distance between two laws with step CDFs (both are constant between the union
    of their support points)."""
    y = np.union1d(a.support, b.support)
    return float(np.max(np.abs(a.cdf(y) - b.cdf(y)), initial=0.0))


def w1_distance(a: PropagatedDistribution, b: PropagatedDistribution) -> float:
    """Exact Wasserstein-1 distance ``int |F - G| dy`` between two step-CDF laws."""
    y = np.union1d(a.support, b.support)
    if y.size < 2:
        return 0.0
    return float(np.sum(np.abs(a.cdf(y[:-1]) - b.cdf(y[:-1])) * np.diff(y)))


def validate(
    propagated: PropagatedDistribution,
    mc_samples: Any,
    *,
    quantiles: Sequence[float] = (0.05, 0.25, 0.5, 0.75, 0.95),
    n_boot: int = 500,
    random_state: np.random.Generator | int | None = None,
) -> ValidationReport:
    """Compare ``propagated`` with a reference law.

    Parameters
    ----------
    propagated : PropagatedDistribution
    mc_samples : MonteCarloResult, PropagatedDistribution or array_like (n,)
        The reference: the output of :func:`direct_monte_carlo`, another law, or equally
        weighted samples of a scalar QoI.
    quantiles : sequence of float
        Levels at which quantile errors are reported.
    n_boot : int
        Bootstrap replicates of the reference's noise (:func:`bootstrap_ks_noise`).
    random_state : numpy Generator or seed, optional
        Draws of the bootstrap.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(1)
    >>> law = PropagatedDistribution.from_samples(rng.normal(size=4000))
    >>> report = validate(law, rng.normal(size=4000))
    >>> report.ks < 0.05
    True
    """
    ref, n_ref, runs = _as_law(mc_samples)
    if runs is not None:
        ks_noise = bootstrap_ks_noise(runs, n_boot=n_boot, random_state=random_state)
        noise_method = f"bootstrap over runs ({n_boot} resamples)"
    else:
        ks_noise = 0.87 / float(np.sqrt(max(n_ref, 1)))
        noise_method = "0.87/sqrt(n)"
    levels = np.asarray(quantiles, dtype=float)
    q_err = propagated.quantile(levels) - ref.quantile(levels)
    atom_values = sorted({v for v, _ in propagated.atoms} | {v for v, _ in ref.atoms})
    return ValidationReport(
        ks=ks_distance(propagated, ref),
        w1=w1_distance(propagated, ref),
        mean_error=propagated.mean - ref.mean,
        std_error=propagated.std - ref.std,
        quantile_errors={f"{p:g}": float(e) for p, e in zip(levels, q_err, strict=True)},
        atom_errors={
            f"{v:g}": propagated.atom_probability(v) - ref.atom_probability(v) for v in atom_values
        },
        n_reference=int(n_ref),
        ks_noise=ks_noise,
        ks_noise_method=noise_method,
        method=propagated.method,
        qoi=propagated.qoi,
    )


@dataclass(frozen=True)
class MonteCarloResult:
    """Direct Monte Carlo: the sampled ``a1`` (n,), the per-run conditional laws and the
    output law (each run weighted ``1/n``)."""

    a1: np.ndarray
    laws: Any
    distribution: PropagatedDistribution
    results: list[Any] = field(repr=False)

    @property
    def n(self) -> int:
        return int(self.a1.size)


def direct_monte_carlo(
    simulate_fn: Callable[[float], Any],
    dist: chaospy.Distribution,
    n: int,
    rng: np.random.Generator | int | None,
    qoi: Any,
    *,
    a1: ArrayLike | None = None,
    keep_results: bool = False,
) -> MonteCarloResult:
    """Run ``n`` new simulations at ``a1`` drawn from ``dist`` and pool the QoI.

    Parameters
    ----------
    simulate_fn : callable
        ``simulate_fn(a1) -> result`` with the ``SimulationResult`` fields the QoI reads
        (``t``, ``channels``, ``stick``), e.g.
        ``lambda a: uqdrill.simulation.simulate(params, a1=a)`` or
        :meth:`SyntheticSweep.simulate`.
    dist : chaospy.Distribution
        Input law of ``a1`` (m/s); sampled by inverse transform of ``rng`` uniforms.
    n : int
        Number of simulations.
    rng : numpy Generator or seed
    qoi : QoI object or name
    a1 : array_like, optional
        Use these ``a1`` instead of sampling (e.g. to share draws between QoIs).
    keep_results : bool
        Keep the simulation results (memory!) in the returned object.

    Returns
    -------
    MonteCarloResult
        Its ``distribution`` is the reference for :func:`validate`; in it each run has
        probability ``1/n``, split as in the QoI's conditional law (atoms kept).
    """
    qoi = as_qoi(qoi)
    if a1 is None:
        rng = np.random.default_rng(rng)
        a1 = np.asarray(dist.inv(rng.random(int(n))), dtype=float).ravel()
    else:
        a1 = np.asarray(a1, dtype=float).ravel()
    results = [simulate_fn(float(a)) for a in a1]
    out = monte_carlo_from_results(a1, results, qoi)
    if not keep_results:
        out = MonteCarloResult(a1=out.a1, laws=out.laws, distribution=out.distribution, results=[])
    return out


def monte_carlo_from_results(a1: ArrayLike, results: Sequence[Any], qoi: Any) -> MonteCarloResult:
    """Pool the QoI of already-run simulations (one per ``a1``, each with weight ``1/n``)."""
    qoi = as_qoi(qoi)
    a1 = np.asarray(a1, dtype=float).ravel()
    laws = qoi.conditional_from_results(a1, results)
    values, vw, av, ap = laws.mixture(np.full(a1.size, 1.0 / a1.size))
    law = PropagatedDistribution.from_mixture(
        values,
        vw,
        av,
        ap,
        atom_labels=dict(zip(laws.atom_values.tolist(), laws.atom_labels, strict=True)),
        method="direct_monte_carlo",
        qoi=laws.name,
        unit=laws.unit,
        info={"n_samples": int(a1.size)},
    )
    return MonteCarloResult(a1=a1, laws=laws, distribution=law, results=list(results))
