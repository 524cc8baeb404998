"""An analytic stand-in for an envelope sweep database: a known stability boundary.

Axes ``a1`` (uncertain, log scale), ``wob`` and ``omega_target`` (design). Sustained
stick-slip where ``a1 < boundary(wob, omega)``, any stick phase where ``a1 < 1.05 boundary``;
``boundary = 3.3e-3 (wob / 1e5) (omega_0 / omega)^0.7`` with ``omega_0`` = 100 rpm. The bit
speed is ``omega max(0, 1 + A sin(2 pi t / T))`` with the amplitude of `tests/uq/_nd_standin`:
``A > 1`` (the bit sticks) below the boundary, a small ripple above it.
"""

from __future__ import annotations

import math

import numpy as np

from uqdrill.space import Axis, ParameterSpace

RPM = 2 * math.pi / 60
OMEGA0 = 100 * RPM
SPACE = ParameterSpace(
    [
        Axis(name="a1", path="bit_torque.a1", lo=1e-3, hi=1.2e-2, units="m/s", scale="log"),
        Axis(name="wob", path="bit_torque.wob", lo=6e4, hi=1.4e5, units="N", role="design"),
        Axis(
            name="omega_target",
            path="top_drive.omega_target",
            lo=60 * RPM,
            hi=160 * RPM,
            units="rad/s",
            role="design",
        ),
    ]
)
LEVELS = np.linspace(0.0, 1.0, 201)
T_GRID = np.round(np.arange(0.0, 100.05, 0.1), 10)  # output grid of the runs (window 20-100 s)
_PHASE = (np.arange(4000) + 0.5) / 4000


def boundary(wob, omega):
    return 3.3e-3 * (np.asarray(wob) / 1e5) * (OMEGA0 / np.asarray(omega)) ** 0.7


def amplitude(points):
    p = np.atleast_2d(points)
    b = boundary(p[:, 1], p[:, 2])
    x = (p[:, 0] - b) / b
    return np.where(x < 0, 1.2 + 1.5 * (-x), 0.02 + 0.1 * x)


class StandInMap:
    """Reader interface of a compact `uqdrill.sweep.SweepDatabase` over the analytic model."""

    path = None
    space = SPACE
    channels = ()
    t = T_GRID

    def __init__(self, points):
        self.points = SPACE.check_points(points)
        amp = amplitude(self.points)
        omega = self.points[:, 2]
        speed = omega[:, None] * np.maximum(0.0, 1 + amp[:, None] * np.sin(2 * np.pi * _PHASE))
        self._q = np.quantile(speed, LEVELS, axis=1).T
        self._speed = speed

    def __len__(self):
        return self.points.shape[0]

    @property
    def a1(self):
        """The ``a1`` of each sample, m/s (axis 0 of the space)."""
        return self.points[:, 0]

    @property
    def quantile_levels(self):
        return LEVELS

    def quantiles(self, name):
        if name != "bit_speed":
            raise KeyError(name)
        return self._q

    def derived(self, name):
        p = self.points
        b = boundary(p[:, 1], p[:, 2])
        if name == "sustained_stick_slip":
            return p[:, 0] < b
        if name == "stick_slip":
            return p[:, 0] < 1.05 * b
        if name == "ssi":
            s = self._speed
            return (s.max(axis=1) - s.min(axis=1)) / (2 * s.mean(axis=1))
        if name == "window":
            return np.tile([20.0, 100.0], (len(self), 1))
        raise KeyError(name)


def p_sustained_true(law, wob, omega):
    """Exact P(a1 < boundary) under a univariate law truncated to the a1 box."""
    lo, hi = SPACE.axis("a1").lo, SPACE.axis("a1").hi
    b = np.clip(boundary(wob, omega), lo, hi)
    c_lo, c_hi = law.cdf(lo), law.cdf(hi)
    return (law.cdf(b) - c_lo) / (c_hi - c_lo)


def _a1_nodes(law, n=4000):
    lo, hi = SPACE.axis("a1").lo, SPACE.axis("a1").hi
    c_lo, c_hi = law.cdf(lo), law.cdf(hi)
    return law.ppf(c_lo + (c_hi - c_lo) * (np.arange(n) + 0.5) / n)


def _speed_cdf(x, omega, amp):
    """P(omega max(0, 1 + A sin(phase)) <= x), phase uniform: exact, ``x >= 0``."""
    return 0.5 + np.arcsin(np.clip((x / omega - 1.0) / amp, -1.0, 1.0)) / np.pi


def pooled_low_quantile_true(law, wob, omega, level=0.05):
    """Exact ``level`` quantile of the pooled bit-speed law at (wob, omega): the mixture over
    the (box-truncated) law of a1 of the sinusoid's speed laws."""
    from scipy.optimize import brentq

    a1 = _a1_nodes(law)
    amp = amplitude(np.column_stack([a1, np.full_like(a1, wob), np.full_like(a1, omega)]))

    def cdf(x):
        return float(np.mean(_speed_cdf(x, omega, amp)))

    if cdf(0.0) >= level:
        return 0.0
    return brentq(lambda x: cdf(x) - level, 0.0, 3.0 * omega, xtol=1e-10)


def mean_low_quantile_true(law, wob, omega, level=0.05):
    """Exact law average of each sample's ``level`` quantile (the field the map does *not*
    give: the average of the quantiles, not the quantile of the mixture)."""
    a1 = _a1_nodes(law)
    amp = amplitude(np.column_stack([a1, np.full_like(a1, wob), np.full_like(a1, omega)]))
    # inverse of _speed_cdf at `level`, floored at the atom at zero
    q = omega * (1.0 + amp * np.sin(np.pi * (level - 0.5)))
    return float(np.mean(np.maximum(q, 0.0)))
