"""Conditional quantile functions interpolated in a1, integrated over the input law."""

from __future__ import annotations

from typing import Any

import chaospy
import numpy as np

from uqdrill.uq._base import bracket, check_settings, node_distribution, prepare

__all__ = ["InterpolationPropagator"]


class InterpolationPropagator:
    """Interpolate each sample's conditional law in ``a1``, then integrate over the input law.

    Between neighbouring sweep points the continuous part's quantile function is interpolated
    linearly at fixed levels (displacement interpolation, the Wasserstein geodesic between the
    two conditional laws) and the atom probabilities linearly. The result is integrated over
    the input law with ``n_nodes`` equal-probability nodes (inverse-CDF midpoint rule, robust
    to kinks of the input PDF). Error: ``O(h p(a1*))`` from the threshold cell, ``O(h^2)``
    elsewhere, plus ``O(1/n_nodes)``.

    Parameters
    ----------
    n_nodes : int
        Quadrature nodes in ``a1``.
    n_levels : int, optional
        Quantile levels per conditional law (default: the largest number of values per
        sample, capped at ``max_levels``).
    max_levels : int
    truncate, mass_tol : see :func:`uqdrill.uq.propagate`.
    bins : int, optional

    Attributes
    ----------
    laws_, law_, nodes_ (N,), node_weights_ (N,), quantiles_ (n, K), distribution_
    """

    def __init__(
        self,
        *,
        n_nodes: int = 1000,
        n_levels: int | None = None,
        max_levels: int = 1024,
        truncate: bool = False,
        mass_tol: float = 1e-3,
        bins: int | None = None,
    ) -> None:
        self.n_nodes = n_nodes
        self.n_levels = n_levels
        self.max_levels = max_levels
        self.truncate = truncate
        self.mass_tol = mass_tol
        self.bins = bins

    def fit(self, db: Any, dist: chaospy.Distribution, qoi: Any) -> InterpolationPropagator:
        check_settings(self)
        laws, law = prepare(db, dist, qoi, truncate=self.truncate, mass_tol=self.mass_tol)
        self.laws_, self.law_ = laws, law
        n_levels = self.n_levels
        if n_levels is None:
            n_levels = min(max((v.size for v in laws.values), default=0), self.max_levels)
        self.quantiles_ = laws.quantile_matrix(n_levels) if n_levels else np.zeros((laws.n, 0))
        self.nodes_, self.node_weights_ = law.nodes(self.n_nodes)
        idx, theta = bracket(laws.a1, self.nodes_)
        t = theta[:, None]
        atom_probs = (1.0 - t) * laws.atom_probs[idx] + t * laws.atom_probs[idx + 1]
        quantiles = (1.0 - t) * self.quantiles_[idx] + t * self.quantiles_[idx + 1]
        self.distribution_ = node_distribution(
            self.node_weights_,
            atom_probs,
            quantiles,
            laws,
            law,
            method="interpolate",
            bins=self.bins,
            info={"n_nodes": int(self.n_nodes), "n_levels": int(quantiles.shape[1])},
        )
        return self
