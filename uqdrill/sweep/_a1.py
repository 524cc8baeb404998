"""Sample identity: two ``a1`` values within a relative `A1_RTOL` are the same sample."""

from __future__ import annotations

import numpy as np

#: Two ``a1`` values closer than this (relative) are the same sample.
A1_RTOL = 1e-15


def contains(sorted_values: np.ndarray, a1: float) -> bool:
    """Whether ``a1`` equals (to `A1_RTOL`) an element of ascending ``sorted_values``."""
    if sorted_values.size == 0:
        return False
    i = int(np.searchsorted(sorted_values, a1))
    for j in (i - 1, i):
        if 0 <= j < sorted_values.size:
            other = float(sorted_values[j])
            if abs(other - a1) <= A1_RTOL * max(abs(other), abs(a1)):
                return True
    return False
