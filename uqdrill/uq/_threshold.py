"""Detection of the stick-slip threshold in a sweep."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from uqdrill._types import SweepReader
from uqdrill.sweep import find_transitions
from uqdrill.uq.qoi import ConditionalLaws

__all__ = ["detect_thresholds"]


def _largest_jump(a1: NDArray[np.float64], jump: NDArray[np.float64], factor: float) -> list[float]:
    if jump.size == 0 or not np.any(jump > 0.0):
        return []
    i = int(np.argmax(jump))
    rest = np.delete(jump, i)
    typical = float(np.median(rest)) if rest.size else 0.0
    if jump[i] <= factor * typical:
        return []
    return [0.5 * (a1[i] + a1[i + 1])]


def detect_thresholds(
    db: SweepReader | ConditionalLaws, *, max_splits: int = 1, jump_factor: float = 10.0
) -> list[float]:
    """Split points in ``a1`` (m/s) where the response changes character.

    From a sweep reader: the midpoints between neighbours whose ``stick_slip`` flag differs
    (the sweep's brackets, `uqdrill.sweep.find_transitions`);
    if there are more than ``max_splits`` such changes (a flag flickering near the threshold),
    the ones with the largest SSI jump are kept. Without flag changes, the largest jump of SSI
    between neighbours is used when it exceeds ``jump_factor`` times the median jump. From
    :class:`ConditionalLaws` (no flags), the largest jump of the conditional law between
    neighbours (total change of atom probabilities plus change of the continuous part's
    median, relative to its range) is used the same way.

    Returns
    -------
    list of float
        Ascending split points (possibly empty).
    """
    if isinstance(db, ConditionalLaws):
        return _detect_from_laws(db, jump_factor)
    a1 = np.asarray(db.a1, dtype=float)
    try:
        flags = np.asarray(db.derived("stick_slip"), dtype=bool)
    except (KeyError, ValueError):
        flags = None
    try:
        ssi = np.asarray(db.derived("ssi"), dtype=float)
    except (KeyError, ValueError):
        ssi = None
    if flags is not None:
        brackets = find_transitions(a1, flags)
        changes = np.searchsorted(a1, [b.lower for b in brackets])
        if changes.size:
            if changes.size > max_splits:
                if ssi is not None:
                    jumps = np.abs(np.nan_to_num(ssi[changes + 1] - ssi[changes]))
                    changes = changes[np.argsort(-jumps, kind="stable")[:max_splits]]
                else:
                    changes = changes[:max_splits]
            return sorted(float(0.5 * (a1[i] + a1[i + 1])) for i in changes)
    if ssi is not None:
        return _largest_jump(a1, np.abs(np.diff(np.nan_to_num(ssi))), jump_factor)
    return []


def _detect_from_laws(laws: ConditionalLaws, jump_factor: float) -> list[float]:
    jump = np.abs(np.diff(laws.atom_probs, axis=0)).sum(axis=1)
    q = laws.quantile_matrix(1)
    if q.shape[1]:
        median = q[:, 0]
        span = float(np.ptp(median)) or 1.0
        jump = jump + np.abs(np.diff(median)) / span
    return _largest_jump(laws.a1, jump, jump_factor)
