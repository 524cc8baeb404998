"""Adaptive refinement of an N-D sweep where the input law needs it (in the spirit of AK-MCS).

Candidates are drawn from the input law itself (design axes uniformly over their range), so no
budget goes where the law has no mass. Two criteria:

- ``"boundary"``: AK-MCS's learning function ``U = |mu| / sigma`` of the regime classifier
  (`uqdrill.uq._nd.RegimeClassifier`): the candidates it is least sure about are simulated;
- ``"variance:<qoi>"``: the Gaussian-process predictive standard deviation of a scalar QoI.

Each round picks a batch spread out in the unit cube (a greedy minimum distance), runs it
through `uqdrill.sweep.run_sweep` into the same database, refits, and stops on the budget or
when the criterion falls below its tolerance; the report says which.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uqdrill.uq._joint import JointLaw
from uqdrill.uq._nd import RegimeClassifier, ScalarSurrogate

__all__ = ["RefinementReport", "propose", "refine_nd", "select_batch"]


@dataclass
class RefinementReport:
    """What `refine_nd` did.

    Attributes
    ----------
    criterion : str
    n_added : int
        Samples simulated.
    rounds : list of dict
        Per round: samples before, the criterion's value (ambiguous law mass for
        ``"boundary"``, largest law-weighted std for ``"variance:..."``), points added.
    stopped : str
        ``"budget"`` or ``"tolerance"`` (with the value reached).
    """

    criterion: str
    n_added: int = 0
    rounds: list[dict[str, Any]] = field(default_factory=list)
    stopped: str = ""

    def to_dict(self) -> dict[str, Any]:
        return {
            "criterion": self.criterion,
            "n_added": self.n_added,
            "rounds": self.rounds,
            "stopped": self.stopped,
        }


#: Candidates in the law's thinnest tails (this fraction of them, by density) are dropped: a
#: sample there cannot change a propagated quantity by more than that mass.
TAIL_FRACTION = 0.01


def _candidates(space: Any, law: JointLaw, n: int, rng: np.random.Generator) -> NDArray:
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
    from uqdrill.sweep import SweepDatabase, run_sweep

    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 1:
        raise ValueError(f"budget must be a positive integer, got {budget!r}")
    if isinstance(batch, bool) or not isinstance(batch, int) or batch < 1:
        raise ValueError(f"batch must be a positive integer, got {batch!r}")
    if not (criterion == "boundary" or criterion.startswith("variance:")):
        raise ValueError(f"criterion={criterion!r} must be 'boundary' or 'variance:<qoi>'")
    if not (math.isfinite(tol) and tol >= 0):
        raise ValueError(f"tol must be a finite number >= 0, got {tol!r}")
    rng = np.random.default_rng(random_state)
    report = RefinementReport(criterion)
    while True:
        db = SweepDatabase(path)
        left = budget - report.n_added
        points, value = propose(
            db,
            law,
            max(1, min(batch, left)),
            criterion=criterion,
            rng=rng,
            n_candidates=n_candidates,
            regime=regime,
            random_state=random_state,
        )
        entry = {"n_samples": len(db), "criterion_value": value}
        if value <= tol:
            report.rounds.append({**entry, "added": 0})
            report.stopped = f"tolerance ({value:.3g} <= {tol:g})"
            return report
        if left <= 0:
            report.rounds.append({**entry, "added": 0})
            report.stopped = f"budget ({budget} samples; criterion {value:.3g} > {tol:g})"
            return report
        if points.shape[0] == 0:
            report.rounds.append({**entry, "added": 0})
            report.stopped = "no candidate far enough from the existing samples"
            return report
        run_sweep(params, db.space, points, path, **sweep_kwargs)
        report.n_added += int(points.shape[0])
        report.rounds.append({**entry, "added": int(points.shape[0])})


def propose(
    db: Any,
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
