"""Gaussian-process regression (scikit-learn) of a scalar QoI in a1."""

from __future__ import annotations

import warnings
from typing import Any

import chaospy
import numpy as np

from uqdrill.uq._base import (
    QoIArg,
    SweepOrLaws,
    bracket,
    check_settings,
    node_distribution,
    prepare,
)

__all__ = ["GPPropagator"]


class GPPropagator:
    """Gaussian process of a scalar QoI's value in ``a1`` (continuous part only).

    Only for scalar QoIs (:class:`~uqdrill.uq.qoi.ScalarDerived`). The GP
    (:class:`sklearn.gaussian_process.GaussianProcessRegressor`, constant x RBF kernel on
    the standardised ``a1``, a small nugget ``alpha`` since the data are noise-free,
    normalised targets) is fitted to the samples whose value is not an
    atom; the atom probabilities (e.g. ``ssi == 0`` in steady rotation) are interpolated
    linearly in ``a1`` as in :class:`InterpolationPropagator`, so a jump at the threshold is
    not smoothed by the GP. The posterior mean is integrated over the input law with
    ``n_nodes`` equal-probability nodes.

    Parameters
    ----------
    kernel : sklearn kernel, optional
    alpha : float
        Nugget added to the kernel diagonal.
    n_restarts_optimizer : int
    random_state : int or numpy Generator, optional
        Seeds the optimizer restarts.
    n_nodes, truncate, mass_tol, bins : see :class:`InterpolationPropagator`.

    Attributes
    ----------
    laws_, law_, gp_ (fitted regressor or None), convergence_warnings_ (list of str),
    distribution_
    """

    def __init__(
        self,
        *,
        kernel: Any = None,
        alpha: float = 1e-8,
        n_restarts_optimizer: int = 2,
        random_state: Any = None,
        n_nodes: int = 1000,
        truncate: bool = False,
        mass_tol: float = 1e-3,
        bins: int | None = None,
    ) -> None:
        self.kernel = kernel
        self.alpha = alpha
        self.n_restarts_optimizer = n_restarts_optimizer
        self.random_state = random_state
        self.n_nodes = n_nodes
        self.truncate = truncate
        self.mass_tol = mass_tol
        self.bins = bins

    def fit(self, db: SweepOrLaws, dist: chaospy.Distribution, qoi: QoIArg) -> GPPropagator:
        check_settings(self)
        from sklearn.exceptions import ConvergenceWarning
        from sklearn.gaussian_process import GaussianProcessRegressor
        from sklearn.gaussian_process.kernels import RBF, ConstantKernel

        laws, law = prepare(db, dist, qoi, truncate=self.truncate, mass_tol=self.mass_tol)
        if not laws.scalar:
            raise ValueError(
                f"the 'gp' method needs a scalar QoI (ScalarDerived); {laws.name!r} has a "
                "distribution per sample: use 'interpolate', 'reweight' or a PCE method"
            )
        self.laws_, self.law_ = laws, law
        a1 = laws.a1
        mid, half = 0.5 * (a1[0] + a1[-1]), 0.5 * (a1[-1] - a1[0])
        has_value = np.array([v.size > 0 for v in laws.values])
        nodes, node_w = law.nodes(self.n_nodes)
        idx, theta = bracket(a1, nodes)
        t = theta[:, None]
        atom_probs = (1.0 - t) * laws.atom_probs[idx] + t * laws.atom_probs[idx + 1]
        self.gp_ = None
        self.convergence_warnings_: list[str] = []
        if has_value.sum() >= 2:
            x = ((a1[has_value] - mid) / half)[:, None]
            y = np.array([v[0] for v in laws.values if v.size])
            kernel = self.kernel
            if kernel is None:
                kernel = ConstantKernel(1.0, (1e-3, 1e4)) * RBF(0.5, (1e-2, 1e1))
            seed = self.random_state
            if isinstance(seed, np.random.Generator):
                seed = int(seed.integers(2**31 - 1))
            gp = GaussianProcessRegressor(
                kernel=kernel,
                alpha=self.alpha,
                normalize_y=True,
                n_restarts_optimizer=self.n_restarts_optimizer,
                random_state=seed,
            )
            # On noise-free data L-BFGS often stops with "ABNORMAL" on a flat likelihood; the
            # best hyperparameters found are still used, and the messages are kept in ``info``.
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", ConvergenceWarning)
                self.gp_ = gp.fit(x, y)
            self.convergence_warnings_ = [
                str(w.message).splitlines()[0]
                for w in caught
                if issubclass(w.category, ConvergenceWarning)
            ]
            values = self.gp_.predict(((nodes - mid) / half)[:, None])[:, None]
        elif has_value.sum() == 1:
            values = np.full((nodes.size, 1), laws.values[int(np.argmax(has_value))][0])
        else:
            values = np.zeros((nodes.size, 0))
        self.distribution_ = node_distribution(
            node_w,
            atom_probs,
            values,
            laws,
            law,
            method="gp",
            bins=self.bins,
            info={
                "kernel": str(self.gp_.kernel_) if self.gp_ is not None else None,
                "convergence_warnings": self.convergence_warnings_,
            },
        )
        return self
