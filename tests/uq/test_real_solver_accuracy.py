"""Surrogates on a real (reduced-size) solver sweep against direct simulations.

The solver runs at a coarse mesh and a short horizon so the whole test takes seconds. The
reference is direct simulation at stratified draws of a1 (the input law's quantiles at
(i + 1/2)/n), whose CDF error is far below plain Monte Carlo noise, so the KS distance measures
the surrogate, and it must shrink when the sweep is refined.
"""

from __future__ import annotations

import numpy as np
import pytest

from uqdrill.params import paper_parameters
from uqdrill.simulation import simulate
from uqdrill.sweep import SweepDatabase, run_sweep
from uqdrill.uq import (
    PooledChannel,
    direct_monte_carlo,
    lognormal_from_moments,
    propagate,
    validate,
)
from uqdrill.uq.distributions import uniform_maxent

PARAMS = paper_parameters().replace(
    string={"n_elements": 10},
    numerics={"t_end": 20.0},
    analysis={"analysis_start": 5.0},
)
QOI = PooledChannel("bit_speed", t_start=1.0, t_end=20.0, step=0.1)


def _sim(a1):
    return simulate(PARAMS, a1=a1)


@pytest.fixture(scope="module")
def sweeps(tmp_path_factory):
    out = {}
    for n in (13, 49):
        path = tmp_path_factory.mktemp("sweep") / f"s{n}.h5"
        run_sweep(
            PARAMS, np.linspace(0.0, 0.012, n), path, executor="thread", workers=2, progress=False
        )
        out[n] = SweepDatabase(path)
    return out


@pytest.mark.parametrize(
    "law",
    [uniform_maxent(1.0e-3, 7.0e-3), lognormal_from_moments(3.429e-3, 7.9474e-7)],
    ids=["uniform", "lognormal"],
)
@pytest.mark.slow
def test_interpolation_surrogate_matches_direct_simulation(sweeps, law):
    n_ref = 120
    u = (np.arange(n_ref) + 0.5) / n_ref
    a1 = np.asarray(law.inv(u), dtype=float).ravel()
    a1 = a1[a1 <= 0.012]  # the sweep's range; the mass above is reported, not extrapolated
    ref = direct_monte_carlo(_sim, law, a1.size, None, QOI, a1=a1)
    ks = {}
    for n, db in sweeps.items():
        out = propagate(db, law, QOI, method="interpolate", truncate=True)
        ks[n] = validate(out, ref).ks
    assert ks[49] < 0.035
    assert ks[49] < ks[13]
