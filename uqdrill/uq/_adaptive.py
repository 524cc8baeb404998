"""Adaptive refinement of an N-D sweep where the input law needs it (in the spirit of AK-MCS).

Candidates are drawn from the input law itself (design axes uniformly over their range), so no
budget goes where the law has no mass. Two criteria:

- ``"boundary"``: AK-MCS's learning function ``U = |mu| / sigma`` of the regime classifier
  (`uqdrill.uq._nd.RegimeClassifier`): the candidates it is least sure about are simulated;
- ``"variance:<qoi>"``: the Gaussian-process predictive standard deviation of a scalar QoI.

Each round picks a batch spread out in the unit cube (a greedy minimum distance); the rounds
themselves (simulate the batch into the same database, refit, stop on the budget or when the
criterion falls below its tolerance) are the sweep stage's `uqdrill.sweep.refine_adaptive`,
with `propose` as its proposer.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from uqdrill._types import ParameterSpaceLike, SweepReader
from uqdrill.sweep import RefinementReport, refine_adaptive
from uqdrill.uq._joint import JointLaw
from uqdrill.uq._nd import RegimeClassifier, ScalarSurrogate

__all__ = ["RefinementReport", "propose", "refine_nd", "select_batch"]


#: Candidates in the law's thinnest tails (this fraction of them, by density) are dropped: a
#: sample there cannot change a propagated quantity by more than that mass.
TAIL_FRACTION = 0.01


def _candidates(
    space: ParameterSpaceLike, law: JointLaw, n: int, rng: np.random.Generator
) -> NDArray[np.float64]:
    """``(n', d)`` unit-cube candidates: law draws inside the box (design axes uniform),
    without the `TAIL_FRACTION` of lowest law density."""
    names = space.names
    lo, hi = space.lower, space.upper
    cols = [names.index(nm) for nm in law.names]
    out = np.empty((0, space.dim))
    while out.shape[0] < n:
        x = law.rvs(2 * n, rng)
        pts = lo + rng.random((2 * n, space.dim)) * (hi - lo)
        pts[:, cols] = x
        inside = np.all((pts >= lo) & (pts <= hi), axis=1)
        out = np.vstack([out, pts[inside]])
    out = out[:n]
    logpdf = law.logpdf(out[:, cols])
    out = out[logpdf >= np.quantile(logpdf, TAIL_FRACTION)]
    return space.to_unit(out)


def select_batch(
    score: NDArray[np.float64],
    cand: NDArray[np.float64],
    existing: NDArray[np.float64],
    k: int,
    min_dist: float,
) -> NDArray[np.int64]:
    """Indices of up to ``k`` candidates, lowest ``score`` first, each at least ``min_dist``
    (unit cube) from the chosen ones and ``min_dist / 2`` from ``existing`` samples."""
    chosen: list[int] = []
    for i in np.argsort(score, kind="stable"):
        x = cand[i]
        if existing.size and np.min(np.linalg.norm(existing - x, axis=1)) < 0.5 * min_dist:
            continue
        if chosen and np.min(np.linalg.norm(cand[chosen] - x, axis=1)) < min_dist:
            continue
        chosen.append(int(i))
        if len(chosen) == k:
            break
    return np.array(chosen, dtype=np.int64)


def refine_nd(
    params: Any,
    path: Any,
    law: JointLaw,
    *,
    budget: int,
    batch: int = 16,
    criterion: str = "boundary",
    tol: float = 0.005,
    n_candidates: int = 20000,
    random_state: int = 0,
    regime: str = "stick_slip",
    **sweep_kwargs: Any,
) -> RefinementReport:
    """Add up to ``budget`` samples to the N-D database at ``path`` where the law needs them.

    Parameters
    ----------
    params
        The database's parameter set.
    path
        An existing N-D sweep database (its space is used).
    law
        `JointLaw` over (some of) its uncertain axes; other axes are sampled uniformly.
    budget, batch
        Samples to add at most, and per round.
    criterion
        ``"boundary"`` or ``"variance:<scalar QoI>"`` (e.g. ``"variance:ssi"``).
    tol
        Stop when the criterion falls below it: the law's expected mass where the predicted
        regime is wrong, ``E[Phi(-U)]`` (``"boundary"``), or the largest GP standard deviation
        relative to the QoI's spread (``"variance:..."``).
    sweep_kwargs
        Passed to `uqdrill.sweep.run_sweep` (workers, executor, simulate, ...).
    """
    if not (criterion == "boundary" or criterion.startswith("variance:")):
        raise ValueError(f"criterion={criterion!r} must be 'boundary' or 'variance:<qoi>'")
    rng = np.random.default_rng(random_state)

    def proposer(db: SweepReader, k: int) -> tuple[NDArray[np.float64], float]:
        return propose(
            db,
            law,
            k,
            criterion=criterion,
            rng=rng,
            n_candidates=n_candidates,
            regime=regime,
            random_state=random_state,
        )

    return refine_adaptive(
        params,
        path,
        proposer,
        budget=budget,
        batch=batch,
        tol=tol,
        criterion=criterion,
        **sweep_kwargs,
    )


def propose(
    db: SweepReader,
    law: JointLaw,
    k: int,
    *,
    criterion: str = "boundary",
    rng: Any = None,
    n_candidates: int = 20000,
    regime: str = "stick_slip",
    random_state: int = 0,
) -> tuple[NDArray[np.float64], float]:
    """One round of refinement on a database reader: ``(points (<= k, d), criterion value)``.

    See `refine_nd` for the criteria; the points are in SI, spread at least half the
    design's typical spacing apart.
    """
    qoi = criterion.split(":", 1)[1] if criterion.startswith("variance:") else None
    if qoi is None and criterion != "boundary":
        raise ValueError(f"criterion={criterion!r} must be 'boundary' or 'variance:<qoi>'")
    rng = np.random.default_rng(rng)
    space = db.space
    u_train = space.to_unit(db.points)
    flags = np.asarray(db.derived(regime), dtype=bool)
    cand = _candidates(space, law, n_candidates, rng)
    if qoi is None:
        clf = RegimeClassifier(random_state).fit(u_train, flags, estimate_error=False)
        mu, sigma = clf.latent(cand)
        score = np.abs(mu) / sigma  # AK-MCS's U: small where the regime is least sure
        value = float(np.mean(clf.misclassification(cand)))
    else:
        from uqdrill.uq._propagate_nd import _scalar_values

        y = _scalar_values(db, qoi)
        sur = ScalarSurrogate("gp", random_state=random_state).fit(
            u_train, y, flags, estimate_error=False
        )
        std = sur.predict(cand)[1]
        spread = float(np.nanstd(y)) or 1.0
        score = -std
        value = float(std.max() / spread)
    min_dist = 0.5 * (len(db) + k) ** (-1.0 / space.dim)
    idx = select_batch(score, cand, u_train, k, min_dist)
    return space.from_unit(cand[idx]), value
