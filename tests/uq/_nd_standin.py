"""An analytic N-D stand-in for a sweep database: exactly known regimes and per-sample laws.

Axes ``a1`` (m/s) and ``wob`` (N). The stick-slip boundary is ``a1 = 3.3e-3 (wob / 1e5)``.
The bit speed is ``Omega max(0, 1 + A sin(2 pi t / T))``: in stick-slip ``A > 1`` grows as
``a1`` falls below the boundary (the bit sits still while the sine is below -1/A); in steady
rotation ``A`` is a small ripple growing away from the boundary.
"""

from __future__ import annotations

import numpy as np

from uqdrill.space import Axis, ParameterSpace

OMEGA = 100 * 2 * np.pi / 60
T_GRID = np.round(np.arange(0.0, 100.05, 0.1), 10)
WINDOW = (20.0, 100.0)
SPACE = ParameterSpace(
    [
        Axis(name="a1", path="bit_torque.a1", lo=1e-3, hi=8e-3, units="m/s"),
        Axis(name="wob", path="bit_torque.wob", lo=8e4, hi=1.2e5, units="N"),
    ]
)


def boundary(wob):
    return 3.3e-3 * np.asarray(wob) / 1e5


def amplitude(points):
    points = np.atleast_2d(points)
    a1, wob = points[:, 0], points[:, 1]
    x = (a1 - boundary(wob)) / boundary(wob)
    return np.where(x < 0, 1.2 + 1.5 * (-x), 0.02 + 0.1 * x)


def bit_speed(points, t=T_GRID):
    amp = amplitude(points)
    period = 6.0 + 2.0 * (np.atleast_2d(points)[:, 1] / 1e5)
    return OMEGA * np.maximum(0.0, 1.0 + amp[:, None] * np.sin(2 * np.pi * t / period[:, None]))


def stick_duration(points):
    """Length of each zero-speed phase, s (NaN in steady rotation): the sine below -1/A."""
    amp = amplitude(points)
    period = 6.0 + 2.0 * (np.atleast_2d(points)[:, 1] / 1e5)
    with np.errstate(invalid="ignore"):
        d = period * (np.pi - 2.0 * np.arcsin(1.0 / amp)) / (2.0 * np.pi)
    return np.where(amp > 1.0, d, np.nan)


class StandInND:
    """Reader interface of `uqdrill.sweep.SweepDatabase` over the analytic model."""

    path = None
    space = SPACE
    channels = ("bit_speed",)
    t = T_GRID

    def __init__(self, points):
        self.points = SPACE.check_points(points)
        self._w = bit_speed(self.points)

    def __len__(self):
        return self.points.shape[0]

    @property
    def a1(self):
        """The ``a1`` of each sample, m/s (axis 0 of the space)."""
        return self.points[:, 0]

    @property
    def stick_durations(self):
        d = stick_duration(self.points)
        n_phases = int(WINDOW[1] - WINDOW[0]) // 8  # about one phase per period
        return [np.full(n_phases, v) if np.isfinite(v) else np.empty(0) for v in d]

    def channel(self, name):
        if name != "bit_speed":
            raise KeyError(name)
        return self._w

    def derived(self, name):
        sel = (T_GRID >= WINDOW[0]) & (T_GRID <= WINDOW[1])
        w = self._w[:, sel]
        stick = self.points[:, 0] < boundary(self.points[:, 1])
        if name in ("stick_slip", "sustained_stick_slip"):
            return stick
        if name == "ssi":
            return (w.max(axis=1) - w.min(axis=1)) / (2 * w.mean(axis=1))
        if name == "window":
            return np.tile(WINDOW, (len(self), 1))
        raise KeyError(name)
