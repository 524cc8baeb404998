"""Propagate an input law of ``a1`` through a cached sweep, without new simulations."""

from __future__ import annotations

from typing import Any

import chaospy

from uqdrill.uq._base import as_qoi
from uqdrill.uq._gp import GPPropagator
from uqdrill.uq._interpolate import InterpolationPropagator
from uqdrill.uq._pce import PCEPropagator
from uqdrill.uq._propagated import PropagatedDistribution
from uqdrill.uq._reweight import ReweightPropagator

__all__ = ["METHODS", "make_propagator", "propagate"]

#: method name -> (class, fixed keyword settings)
METHODS: dict[str, tuple[type, dict[str, Any]]] = {
    "reweight": (ReweightPropagator, {}),
    "interpolate": (InterpolationPropagator, {}),
    "pce": (PCEPropagator, {"piecewise": False}),
    "pce_piecewise": (PCEPropagator, {"piecewise": True}),
    "gp": (GPPropagator, {}),
}


def make_propagator(method: str, **settings: Any) -> Any:
    """The (unfitted) estimator of ``method`` with ``settings``."""
    try:
        cls, fixed = METHODS[method]
    except KeyError:
        raise ValueError(f"unknown method {method!r}; choose one of {sorted(METHODS)}") from None
    return cls(**fixed, **settings)


def propagate(
    db: Any,
    dist: chaospy.Distribution,
    qoi: Any,
    method: str = "interpolate",
    *,
    truncate: bool = False,
    mass_tol: float = 1e-3,
    **opts: Any,
) -> PropagatedDistribution:
    """Output law of ``qoi`` when ``a1`` follows ``dist``, from a cached sweep.

    Parameters
    ----------
    db : sweep reader
        Anything with the ``SweepDatabase`` reader interface (``DESIGN.md``), e.g.
        :class:`uqdrill.uq.SyntheticSweep`; or :class:`ConditionalLaws` already extracted.
    dist : chaospy.Distribution
        Input law of ``a1`` (m/s), e.g. from :mod:`uqdrill.uq.distributions`.
    qoi : QoI object or str
        :class:`PooledChannel`, :class:`StickDurations`, :class:`ScalarDerived`, or a name
        (``"bit_speed"`` or any channel, ``"stick_duration"``, ``"ssi"``, ...).
    method : {"reweight", "interpolate", "pce", "pce_piecewise", "gp"}
        ``"interpolate"`` (default) interpolates conditional quantile functions in ``a1``;
        ``"reweight"`` weights the stored samples; ``"pce"`` / ``"pce_piecewise"`` are
        chaospy polynomial chaos, global or split at the detected threshold; ``"gp"`` is a
        Gaussian process for scalar QoIs.
    truncate : bool
        Condition the input law on the sweep range when more than ``mass_tol`` of its mass
        lies outside; otherwise that raises ``ValueError`` stating the amount. The mass outside
        is always reported as ``mass_outside``.
    mass_tol : float
    **opts
        Settings of the method's class (``n_nodes``, ``order``, ``weights``, ``bins``, ...).

    Returns
    -------
    PropagatedDistribution

    Examples
    --------
    >>> import numpy as np
    >>> from uqdrill.uq import SyntheticSweep, lognormal_from_moments
    >>> db = SyntheticSweep(np.linspace(1e-3, 9e-3, 150))
    >>> out = propagate(db, lognormal_from_moments(3.429e-3, 7.9474e-7), "stick_duration")
    >>> round(out.atom_probability(0.0), 2)  # P(no stick phase); exact P(a1 >= 4e-3) = 0.233
    0.24
    """
    estimator = make_propagator(method, truncate=truncate, mass_tol=mass_tol, **opts)
    return estimator.fit(db, dist, as_qoi(qoi)).distribution_
