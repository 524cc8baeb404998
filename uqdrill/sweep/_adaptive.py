"""Adaptive refinement of an N-D sweep, the design step: propose points, simulate them, repeat.

`refine_adaptive` runs the rounds: it reads the database, asks a *proposer* for up to ``batch``
new points and the value of its criterion, stops on the budget or when the criterion falls below
its tolerance, else simulates the points into the same database with `run_sweep`. The proposer
is the caller's (a criterion on a surrogate of the database, e.g. AK-MCS's learning function in
``uqdrill.uq.refine_nd``): the sweep stage runs the solver, the stage above chooses where.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uqdrill.sweep._database import SweepDatabase
from uqdrill.sweep._runner import run_sweep

__all__ = ["Proposer", "RefinementReport", "refine_adaptive"]

#: ``propose(db, k) -> (points (<= k, d) in SI, criterion value)`` on a database reader.
Proposer = Callable[[SweepDatabase, int], tuple[NDArray[np.float64], float]]


@dataclass
class RefinementReport:
    """What `refine_adaptive` did.

    Attributes
    ----------
    criterion : str
    n_added : int
        Samples simulated.
    rounds : list of dict
        Per round: samples before, the criterion's value, points added.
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


def refine_adaptive(
    params: Any,
    path: str | os.PathLike[str],
    propose: Proposer,
    *,
    budget: int,
    batch: int = 16,
    tol: float = 0.005,
    criterion: str = "",
    **sweep_kwargs: Any,
) -> RefinementReport:
    """Add up to ``budget`` samples to the N-D database at ``path`` where ``propose`` says.

    Parameters
    ----------
    params
        The database's parameter set.
    path
        An existing N-D sweep database (its space is used).
    propose
        ``propose(db, k) -> (points, value)``: up to ``k`` new points (SI) and the criterion's
        value on the database as it is.
    budget, batch
        Samples to add at most, and per round.
    tol
        Stop when the criterion's value falls to it or below.
    criterion
        Name of the criterion, for the report.
    sweep_kwargs
        Passed to `run_sweep` (workers, executor, simulate, ...).
    """
    if isinstance(budget, bool) or not isinstance(budget, int) or budget < 1:
        raise ValueError(f"budget must be a positive integer, got {budget!r}")
    if isinstance(batch, bool) or not isinstance(batch, int) or batch < 1:
        raise ValueError(f"batch must be a positive integer, got {batch!r}")
    if not (math.isfinite(tol) and tol >= 0):
        raise ValueError(f"tol must be a finite number >= 0, got {tol!r}")
    report = RefinementReport(criterion)
    while True:
        db = SweepDatabase(path)
        left = budget - report.n_added
        points, value = propose(db, max(1, min(batch, left)))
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
