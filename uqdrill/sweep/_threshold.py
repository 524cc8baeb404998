"""The stick-slip threshold: where the stick-slip flag changes between neighbouring samples."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Threshold:
    """A stick-slip threshold bracketed by two sampled ``a1`` values (m/s).

    ``lower`` is the largest sampled ``a1`` with stick-slip below the change of character,
    ``upper`` the smallest sampled ``a1`` without it above.
    """

    lower: float
    upper: float

    @property
    def estimate(self) -> float:
        """Midpoint of the bracket, m/s."""
        return 0.5 * (self.lower + self.upper)

    @property
    def width(self) -> float:
        """Bracket width, m/s."""
        return self.upper - self.lower

    def __str__(self) -> str:
        return (
            f"a1* = {self.estimate:.6e} m/s, bracket [{self.lower:.6e}, {self.upper:.6e}] "
            f"(width {self.width:.1e})"
        )


def find_transitions(a1: np.ndarray, stick_slip: np.ndarray) -> tuple[Threshold, ...]:
    """Brackets ``(a1[i], a1[i+1])`` where the flag differs between neighbours.

    Parameters
    ----------
    a1
        ``(n,)`` sampled values, ascending, m/s.
    stick_slip
        ``(n,)`` bool, the stick-slip flag of each sample.
    """
    flags = np.asarray(stick_slip, dtype=bool)
    change = np.flatnonzero(flags[1:] != flags[:-1])
    return tuple(Threshold(float(a1[i]), float(a1[i + 1])) for i in change)


def located_threshold(a1: np.ndarray, stick_slip: np.ndarray) -> Threshold | None:
    """The onset of steady rotation: the highest bracket where stick-slip (below) stops (above).

    None when the flag never goes from True to False with increasing ``a1``.
    """
    flags = np.asarray(stick_slip, dtype=bool)
    stops = np.flatnonzero(flags[:-1] & ~flags[1:])
    if stops.size == 0:
        return None
    i = int(stops[-1])
    return Threshold(float(a1[i]), float(a1[i + 1]))
