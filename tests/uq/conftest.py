"""Shared fixtures and tolerances of the UQ tests (tolerances defined here, in one place)."""

from __future__ import annotations

import functools

import numpy as np
import pytest

from uqdrill.uq import (
    PAPER_MEAN,
    PAPER_VARIANCE,
    SyntheticSweep,
    lognormal_from_moments,
)

#: Sweep range of the synthetic tests (m/s): the paper's laws put < 1e-3 of mass outside.
A1_RANGE = (1.0e-3, 9.0e-3)

TOL = {
    # moments of constructed laws (relative)
    "moment_rel": 1e-6,
    # KS of the best methods against the exact law at 200 sweep points
    "ks_200": 0.012,
    # KS of every method (global PCE included) at 200 sweep points
    "ks_200_any": 0.04,
    # relative error of the mean at 200 sweep points (pooled bit speed, non-PCE)
    "mean_rel_200": 2e-3,
}


def sweep(n: int) -> SyntheticSweep:
    return SyntheticSweep(np.linspace(*A1_RANGE, n))


@pytest.fixture(scope="session")
def paper_lognormal():
    return lognormal_from_moments(PAPER_MEAN, PAPER_VARIANCE)


@pytest.fixture(scope="session")
def reference():
    """``reference(qoi_name)``: exact law of a QoI under the paper's lognormal (cached)."""
    from uqdrill.uq._base import as_qoi

    dist = lognormal_from_moments(PAPER_MEAN, PAPER_VARIANCE)
    model = sweep(2)

    @functools.cache
    def get(name: str):
        n_nodes = 2000 if name == "bit_speed" else 8000
        return model.reference(as_qoi(name), dist, n_nodes=n_nodes)

    return get
