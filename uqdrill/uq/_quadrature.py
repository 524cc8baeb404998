"""The quadrature of an input law over a database's box, and the probability of a regime.

One rule serves `uqdrill.uq.propagate` at a point and every cell of `uqdrill.maps.stability_map`:

- `law_nodes`: ``K`` nodes of the law inside the database's box with equal weights: for one
  uncertain axis the midpoints ``(k + 1/2) / K`` of its quantile function conditioned on the
  box, for several a scrambled Sobol set mapped through the law (points outside the box
  dropped);
- `positive_mass`: the law's mass where a classifier's latent mean is positive (the regime
  predicted, as AK-MCS estimates a failure probability); for one uncertain axis the latent is
  taken linear in probability between nodes, so the zero crossing is located between nodes
  instead of counted in steps of ``1/K``;
- `regime_probability`: that mass with its two errors, one standard error each: the surrogate's
  (the delete-d jackknife over the classifier's K-fold models) and the quadrature's (the
  change with every other node, at least the mass ``1 / (2 K)`` of each tail beyond the outer
  nodes of one uncertain axis).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uqdrill._types import JointLawLike, ParameterSpaceLike

__all__ = [
    "classifier_latents",
    "half_nodes",
    "law_nodes",
    "positive_mass",
    "regime_probability",
]


def _box_text(names: Sequence[str], lo: NDArray[np.float64], hi: NDArray[np.float64]) -> str:
    return ", ".join(f"{n} in [{a:g}, {b:g}]" for n, a, b in zip(names, lo, hi, strict=True))


def law_nodes(
    space: ParameterSpaceLike,
    law: JointLawLike,
    n: int,
    *,
    mass_tol: float,
    truncate: bool,
    seed: int = 0,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64] | None, float]:
    """``(nodes (K, law.dim) in law.names order, weights (K,), levels (K,) or None, mass
    outside the box)``; raises ValueError when more than ``mass_tol`` of the law lies outside
    the box and ``truncate`` is false."""
    lo = np.array([space.axis(nm).lo for nm in law.names])
    hi = np.array([space.axis(nm).hi for nm in law.names])
    with np.errstate(all="ignore"):  # a law's CDF at -inf (chaospy's lognormal warns)
        inside = law.box_mass(lo, hi)
        c_lo = law.box_mass(np.full(law.dim, -np.inf), lo) if law.dim == 1 else 0.0
        c_hi = law.box_mass(np.full(law.dim, -np.inf), hi) if law.dim == 1 else 1.0
    outside = float(max(0.0, 1.0 - inside))
    if outside > mass_tol and not truncate:
        raise ValueError(
            f"the input law puts probability {outside:.3g} outside the database's box "
            f"({_box_text(law.names, lo, hi)}), more than mass_tol={mass_tol:g}; narrow the "
            "law, extend the sweep, or truncate it to the box (the amount is reported as "
            "mass_outside)"
        )
    if inside <= 1e-12:
        raise ValueError(
            f"the input law puts no probability inside the database's box "
            f"({_box_text(law.names, lo, hi)}): move the law into the sweep, or extend the sweep"
        )
    if law.dim == 1:
        levels = (np.arange(n) + 0.5) / n
        x = law.ppf((c_lo + (c_hi - c_lo) * levels)[:, None])
        return np.clip(x, lo, hi), np.full(n, 1.0 / n), levels, outside
    from scipy.stats import qmc

    m = int(math.ceil(math.log2(max(n, 2))))
    u = qmc.Sobol(law.dim, scramble=True, seed=seed).random_base2(m)[:n]
    x = law.ppf(u)
    keep = np.all((x >= lo) & (x <= hi), axis=1)
    if not keep.any():
        raise ValueError(
            "the input law puts no probability inside the database's box (no quadrature node "
            f"of the law falls in {_box_text(law.names, lo, hi)}): move the law into the sweep"
        )
    x = x[keep]
    return x, np.full(x.shape[0], 1.0 / x.shape[0]), None, outside


def positive_mass(
    mu: NDArray[np.float64], levels: NDArray[np.float64] | None, w: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Law mass where ``mu > 0``, ``mu`` ``(..., K)`` at the nodes. With probability
    ``levels`` (one uncertain axis) ``mu`` is taken linear in probability between nodes and
    constant beyond the outer ones; otherwise the weighted count."""
    if levels is None:
        counted: NDArray[np.float64] = (mu > 0).astype(float) @ w
        return counted
    a, b = mu[..., :-1], mu[..., 1:]
    span = np.diff(levels)
    with np.errstate(divide="ignore", invalid="ignore"):
        cross: NDArray[np.float64] = np.where(
            (a > 0) == (b > 0), (a > 0).astype(float), np.maximum(a, b) / np.abs(a - b)
        )
    inner = cross @ span
    ends: NDArray[np.float64] = (mu[..., 0] > 0) * levels[0] + (mu[..., -1] > 0) * (
        1.0 - levels[-1]
    )
    return np.clip(inner + ends, 0.0, 1.0)


def half_nodes(
    levels: NDArray[np.float64] | None, w: NDArray[np.float64]
) -> tuple[slice, NDArray[np.float64] | None, NDArray[np.float64]]:
    """Every other node: the coarser quadrature of the finite-node error."""
    sl = slice(0, None, 2)
    wh = w[sl] / w[sl].sum()
    return sl, None if levels is None else levels[sl], wh


def regime_probability(
    latents: Sequence[NDArray[np.float64]],
    levels: NDArray[np.float64] | None,
    w: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """``(p, surrogate_error, node_error)`` from the latent means ``(..., K)`` of a classifier
    (first) and of its K-fold models (the rest), at the nodes of the law."""
    p = positive_mass(latents[0], levels, w)
    sl, half_levels, half_w = half_nodes(levels, w)
    node_error = np.abs(p - positive_mass(latents[0][..., sl], half_levels, half_w))
    if levels is not None:  # the tails beyond the outer nodes are not resolved
        node_error = np.maximum(node_error, levels[0])
    if len(latents) > 2:
        pf = np.stack([positive_mass(m, levels, w) for m in latents[1:]])
        k = pf.shape[0]
        sur = np.sqrt((k - 1) / k * np.sum((pf - pf.mean(axis=0)) ** 2, axis=0))
    else:
        sur = np.zeros_like(p)
    return p, sur, node_error


def classifier_latents(clf: Any, u: NDArray[np.float64]) -> list[NDArray[np.float64]]:
    """Latent means of a `uqdrill.uq._nd.RegimeClassifier` and of its K-fold models at
    ``(m, d)`` unit points (the first is the full fit's), by one shared kernel evaluation
    (`uqdrill.uq._fastgp.gp_means`)."""
    from uqdrill.uq._fastgp import gp_means

    if clf.constant_ is not None:
        sign = 1.0 if clf.constant_ else -1.0
        return [np.full(u.shape[0], sign)]
    return gp_means([clf.model_, *getattr(clf, "fold_models_", [])], u)
