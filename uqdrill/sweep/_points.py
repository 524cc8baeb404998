"""Sample identity, the one rule of every database (a 1-D one is a space of one axis): two
points whose coordinates all agree to a relative `POINT_RTOL` are the same sample."""

from __future__ import annotations

import numpy as np

#: Two coordinates closer than this (relative) are equal.
POINT_RTOL = 1e-15


class PointSet:
    """A set of ``(n, d)`` points with tolerant membership (`POINT_RTOL`)."""

    def __init__(self, points: np.ndarray, d: int) -> None:
        pts = np.asarray(points, dtype=float).reshape(-1, d)
        order = np.argsort(pts[:, 0], kind="stable")
        self._pts = pts[order]
        self._first = self._pts[:, 0]

    def __contains__(self, point: object) -> bool:
        p = np.asarray(point, dtype=float).reshape(-1)
        if self._first.size == 0:
            return False
        tol = POINT_RTOL * abs(p[0])
        lo = np.searchsorted(self._first, p[0] - 2 * tol - 1e-300, side="left")
        hi = np.searchsorted(self._first, p[0] + 2 * tol + 1e-300, side="right")
        if hi <= lo:
            return False
        cand = self._pts[lo:hi]
        scale = np.maximum(np.abs(cand), np.abs(p))
        return bool(np.any(np.all(np.abs(cand - p) <= POINT_RTOL * scale, axis=1)))

    def add(self, point: np.ndarray) -> None:
        p = np.asarray(point, dtype=float).reshape(1, -1)
        i = int(np.searchsorted(self._first, p[0, 0]))
        self._pts = np.insert(self._pts, i, p, axis=0)
        self._first = self._pts[:, 0]


def unique_points(points: np.ndarray) -> np.ndarray:
    """Distinct rows of ``(n, d)`` points (to `POINT_RTOL`), first occurrence kept, order kept."""
    pts = np.asarray(points, dtype=float)
    seen = PointSet(np.empty((0, pts.shape[1])), pts.shape[1])
    keep = []
    for i, p in enumerate(pts):
        if p not in seen:
            keep.append(i)
            seen.add(p)
    return pts[keep]


def lexsort_points(points: np.ndarray) -> np.ndarray:
    """Indices that sort ``(n, d)`` points lexicographically (first axis first), stable."""
    pts = np.asarray(points, dtype=float)
    if pts.shape[0] == 0:
        return np.empty(0, dtype=int)
    return np.lexsort(pts.T[::-1])
