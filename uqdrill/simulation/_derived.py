"""Derived quantities of a sampled bit-speed signal: stick phases and stick-slip severity.

The sampled signal is read as the piecewise-linear function through its samples. On that
function the stick set ``{t in window : |omega(t)| < threshold}`` is a union of intervals
whose ends are computed exactly (linear interpolation of the crossing times), so phase
durations are not quantised to the sampling grid. A window that does not fall on samples is
handled the same way: the signal is interpolated at the window ends.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["StickStats", "analyse_bit_speed", "stick_phases", "stick_slip_severity"]


def _validate(
    t: ArrayLike, omega: ArrayLike, window: tuple[float, float] | None
) -> tuple[NDArray[np.float64], NDArray[np.float64], float, float]:
    t = np.asarray(t, dtype=float)
    omega = np.asarray(omega, dtype=float)
    if t.ndim != 1 or omega.shape != t.shape:
        raise ValueError(
            "t and omega must be 1-D arrays of equal shape, "
            f"got t {t.shape} and omega {omega.shape}"
        )
    if t.size < 2:
        raise ValueError(f"need at least 2 samples, got {t.size}")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(omega))):
        raise ValueError("t and omega must be finite (no nan or inf)")
    if not np.all(np.diff(t) > 0.0):
        raise ValueError("t must be strictly increasing")
    if window is None:
        t0, t1 = float(t[0]), float(t[-1])
    else:
        t0, t1 = (float(w) for w in window)
        if not (t[0] <= t0 < t1 <= t[-1]):
            raise ValueError(
                f"window={window!r} must satisfy t[0]={t[0]!r} <= t0 < t1 <= t[-1]={t[-1]!r}"
            )
    return t, omega, t0, t1


def _restrict(
    t: NDArray[np.float64], omega: NDArray[np.float64], t0: float, t1: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Samples of the piecewise-linear signal on [t0, t1], with interpolated end points."""
    inner = (t > t0) & (t < t1)
    t_w = np.concatenate(([t0], t[inner], [t1]))
    omega_w = np.concatenate(([np.interp(t0, t, omega)], omega[inner], [np.interp(t1, t, omega)]))
    return t_w, omega_w


def stick_phases(
    t: ArrayLike,
    omega: ArrayLike,
    threshold: float,
    *,
    window: tuple[float, float] | None = None,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.bool_]]:
    """Maximal intervals of the window where ``|omega| < threshold``.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times (s), strictly increasing.
    omega : array_like, shape (n,)
        Bit angular speed (rad/s) at ``t``; read as piecewise linear between samples.
    threshold : float
        Stick threshold (rad/s), > 0.
    window : (float, float), optional
        Analysis window ``(t0, t1)`` (s) inside ``[t[0], t[-1]]``; default the whole signal.

    Returns
    -------
    starts : ndarray, shape (k,)
        Start times of the stick phases (s), sorted.
    durations : ndarray, shape (k,)
        Their durations (s), > 0.
    censored : ndarray of bool, shape (k,)
        True when the phase touches the window start or end, so that its true duration is
        unknown (longer than or equal to the value given).

    Examples
    --------
    >>> starts, durations, censored = stick_phases([0.0, 1.0, 2.0, 3.0], [2.0, 0.0, 0.0, 2.0], 1.0)
    >>> starts.tolist(), durations.tolist(), censored.tolist()
    ([0.5], [2.0], [False])
    """
    threshold = float(threshold)
    if not (math.isfinite(threshold) and threshold > 0.0):
        raise ValueError(f"threshold={threshold!r} must be a finite speed > 0 (rad/s)")
    t, omega, t0, t1 = _validate(t, omega, window)
    t_w, w_w = _restrict(t, omega, t0, t1)
    inside = np.abs(w_w) < threshold  # at the samples, shape (m,)

    # Per segment [t_w[k], t_w[k+1]] the linear signal is inside on one interval
    # (s_lo, s_hi) of the local coordinate s in [0, 1] (possibly empty).
    wa, wb = w_w[:-1], w_w[1:]
    dw = wb - wa
    flat = dw == 0.0
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        s_plus = (threshold - wa) / dw
        s_minus = (-threshold - wa) / dw
    s_lo = np.where(flat, 0.0, np.clip(np.minimum(s_plus, s_minus), 0.0, 1.0))
    s_hi = np.where(flat, 1.0, np.clip(np.maximum(s_plus, s_minus), 0.0, 1.0))
    s_lo = np.where(inside[:-1], 0.0, s_lo)
    s_hi = np.where(inside[1:], 1.0, s_hi)
    # A segment with an end sample inside always holds an interval, even one that rounding
    # made empty, so that every phase gets exactly one start and one end.
    has = inside[:-1] | inside[1:] | (~flat & (s_lo < s_hi))

    ta, tb = t_w[:-1], t_w[1:]
    seg_start = np.where(inside[:-1], ta, ta + s_lo * (tb - ta))
    seg_end = np.where(inside[1:], tb, ta + s_hi * (tb - ta))

    # A phase continues across an interior sample that is itself inside.
    n_seg = ta.size
    continues_from_prev = np.zeros(n_seg, dtype=bool)
    continues_from_prev[1:] = inside[1:-1]
    continues_to_next = np.zeros(n_seg, dtype=bool)
    continues_to_next[:-1] = inside[1:-1]
    starts = seg_start[has & ~continues_from_prev]
    ends = seg_end[has & ~continues_to_next]
    durations = ends - starts
    censored = np.zeros(starts.size, dtype=bool)
    if starts.size:
        censored[0] |= bool(inside[0])
        censored[-1] |= bool(inside[-1])
    keep = durations > 0.0  # drop phases that rounding reduced to a point
    return starts[keep], durations[keep], censored[keep]


def stick_slip_severity(
    t: ArrayLike, omega: ArrayLike, *, window: tuple[float, float] | None = None
) -> float:
    """Stick-slip severity ``SSI = (max - min) / (2 mean)`` of ``omega`` over the window.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times (s), strictly increasing.
    omega : array_like, shape (n,)
        Bit angular speed (rad/s) at ``t``; read as piecewise linear between samples.
    window : (float, float), optional
        Window ``(t0, t1)`` (s) inside ``[t[0], t[-1]]``; default the whole signal.

    Returns
    -------
    float
        The SSI (-): 0 for steady rotation, about 1 for full stick-slip. ``mean`` is the
        time average of the piecewise-linear signal over the window (trapezoid rule), and
        ``max``/``min`` its extremes there. When ``mean <= 0`` (the bit does not rotate
        forwards on average) the index is meaningless and ``inf`` is returned.

    Examples
    --------
    >>> stick_slip_severity([0.0, 1.0, 2.0], [0.0, 2.0, 0.0])
    1.0
    """
    t, omega, t0, t1 = _validate(t, omega, window)
    t_w, w_w = _restrict(t, omega, t0, t1)
    mean = float(np.sum(0.5 * (w_w[1:] + w_w[:-1]) * np.diff(t_w)) / (t1 - t0))
    if mean <= 0.0:
        return math.inf
    return float((w_w.max() - w_w.min()) / (2.0 * mean))


@dataclass(frozen=True, eq=False)
class StickStats:
    """Stick phases and stick-slip measures of a bit-speed signal over an analysis window.

    ``eq=False``: the fields hold arrays, for which field-wise ``==`` is not a boolean.
    The arrays are read-only.

    Attributes
    ----------
    starts : ndarray, shape (k,)
        Start times of the stick phases (s), sorted.
    durations : ndarray, shape (k,)
        Durations of the stick phases (s).
    censored : ndarray of bool, shape (k,)
        True for a phase cut by a window end (its true duration is unknown).
    fraction : float
        Time fraction of the window with ``|omega| < threshold`` (-), in [0, 1].
    ssi : float
        Stick-slip severity ``(max - min) / (2 mean)`` of the bit speed over the window
        (``inf`` when the mean is <= 0).
    stick_slip : bool
        At least one stick phase in the window.
    threshold : float
        Stick threshold (rad/s).
    window : (float, float)
        Analysis window ``(t0, t1)`` (s).
    """

    starts: NDArray[np.float64]
    durations: NDArray[np.float64]
    censored: NDArray[np.bool_]
    fraction: float
    ssi: float
    stick_slip: bool
    threshold: float
    window: tuple[float, float]

    def __post_init__(self) -> None:
        for name, dtype in (("starts", float), ("durations", float), ("censored", bool)):
            array = np.array(getattr(self, name), dtype=dtype)
            array.setflags(write=False)
            object.__setattr__(self, name, array)

    @property
    def n_phases(self) -> int:
        """Number of stick phases in the window."""
        return int(self.starts.size)

    @property
    def mean_duration(self) -> float:
        """Mean duration of the stick phases in the window (s); nan when there is none.

        Phases cut by the window ends count with the part inside the window, as in the sweep
        database's ``mean_stick_duration`` and the stick-duration law of ``uqdrill.uq``.
        """
        return float(self.durations.mean()) if self.durations.size else math.nan

    @property
    def mean_complete_duration(self) -> float:
        """Mean duration of the stick phases not cut by the window ends (s); nan if none."""
        complete = self.durations[~self.censored]
        return float(complete.mean()) if complete.size else math.nan


def analyse_bit_speed(
    t: ArrayLike, omega: ArrayLike, *, threshold: float, window: tuple[float, float] | None
) -> StickStats:
    """Stick phases, stick fraction, SSI and stick-slip flag of a bit-speed signal.

    Parameters
    ----------
    t : array_like, shape (n,)
        Sample times (s), strictly increasing.
    omega : array_like, shape (n,)
        Bit angular speed (rad/s).
    threshold : float
        Stick threshold (rad/s), > 0.
    window : (float, float) or None
        Analysis window ``(t0, t1)`` (s) inside ``[t[0], t[-1]]``; None for the whole signal.

    Returns
    -------
    StickStats

    Examples
    --------
    >>> s = analyse_bit_speed([0.0, 1.0, 2.0, 3.0], [2.0, 0.0, 0.0, 2.0], threshold=1.0,
    ...                       window=None)
    >>> s.n_phases, s.fraction, s.stick_slip, s.mean_duration
    (1, 0.6666666666666666, True, 2.0)
    """
    t_arr, omega_arr, t0, t1 = _validate(t, omega, window)
    starts, durations, censored = stick_phases(t_arr, omega_arr, threshold, window=(t0, t1))
    fraction = min(1.0, float(durations.sum()) / (t1 - t0))
    return StickStats(
        starts=starts,
        durations=durations,
        censored=censored,
        fraction=fraction,
        ssi=stick_slip_severity(t_arr, omega_arr, window=(t0, t1)),
        stick_slip=bool(starts.size > 0),
        threshold=float(threshold),
        window=(t0, t1),
    )
