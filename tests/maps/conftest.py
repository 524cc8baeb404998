"""The stand-in database of the map tests: fitted once per session (the GP fits dominate)."""

from __future__ import annotations

import numpy as np
import pytest
from _map_standin import SPACE, StandInMap
from scipy import stats

from uqdrill.space import qmc
from uqdrill.uq import PAPER_MEAN, PAPER_VARIANCE


def lognormal(factor: float = 1.0):
    """The paper's lognormal law of a1 with ``factor`` times its variance (scipy.stats)."""
    s2 = np.log1p(factor * PAPER_VARIANCE / PAPER_MEAN**2)
    return stats.lognorm(
        s=np.sqrt(s2), scale=PAPER_MEAN / np.sqrt(1 + factor * PAPER_VARIANCE / PAPER_MEAN**2)
    )


def design(seed: int = 1, rounds: int = 6, batch: int = 32) -> np.ndarray:
    """128 Sobol points, then ``rounds`` x ``batch`` chosen by the boundary refinement of the
    shipped database (`uqdrill.uq._adaptive.propose`: AK-MCS's U of the sustained stick-slip
    classifier, candidates from the a1 law with 4x the paper's variance)."""
    from uqdrill.uq._adaptive import propose
    from uqdrill.uq._joint import JointLaw

    pts = qmc(SPACE, 128, seed=seed)
    rng = np.random.default_rng(seed)
    law = JointLaw({"a1": lognormal(4.0)})
    for _ in range(rounds):
        new, _ = propose(
            StandInMap(pts), law, batch, rng=rng, regime="sustained_stick_slip", n_candidates=4000
        )
        pts = np.vstack([pts, new])
    return pts


@pytest.fixture(scope="session")
def standin_db():
    return StandInMap(design())


@pytest.fixture(scope="session")
def hyper_file(tmp_path_factory, standin_db):
    """Kernels fitted once and kept in a file (later maps condition on them)."""
    from uqdrill.maps._models import fit_map_models

    path = tmp_path_factory.mktemp("hyper") / "standin.map.json"
    fit_map_models(standin_db, hyperparameters=path)
    return path


@pytest.fixture(scope="session")
def paper_map(standin_db, hyper_file):
    from uqdrill.maps import stability_map

    return stability_map(standin_db, {"a1": lognormal()}, hyperparameters=hyper_file)
