"""Vectorised NumPy reference of the Tucker–Wang bit-torque law (paper eq. 9).

With ``Z = w / sqrt(w^2 + e^2)`` the regularised rate of penetration is
``ROP = Z^2 (-a1 + a2 F) + Z a3 w`` and the torque on bit

``TOB = (-a1 + a2 F) a4 w^3/(w^2+e^2)^2 + a3 a4 w^3/(w^2+e^2)^(3/2) + a5 w/(w^2+e^2)^(1/2)``,

which equals ``a4 ROP Z^2 / w + a5 Z``. TOB is odd in ``w``, so backward rotation is
handled; ROP as written is even in ``w``. Both vanish at ``w = 0``. The compiled solver
implements the same law; this module is its reference for tests and plots.

Torque reversal. When ``a1`` exceeds ``a2 F`` the Stribeck term is negative, and beyond a
second bound (:func:`torque_reversal_onset`, 6.92e-3 m/s for the paper's law at 100 kN and
100 rpm) the law's torque is negative on a range of low forward speeds: the rock would drive
the bit forwards instead of resisting it. The law stays a valid input of the model there, but
the results are outside the regime the law was fitted for, so :func:`torque_reversal` flags
it and :func:`torque_reversal_speeds` gives the range.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uqdrill.params import BitTorqueParams, DrillStringParams

__all__ = [
    "rate_of_penetration",
    "torque_reversal",
    "torque_reversal_onset",
    "torque_reversal_speeds",
    "tucker_wang_torque",
]


def _inputs(
    omega: ArrayLike, force: ArrayLike, params: BitTorqueParams, a1: float | None
) -> tuple[NDArray[np.float64], NDArray[np.float64], float]:
    if not isinstance(params, BitTorqueParams):
        raise TypeError(f"params must be a BitTorqueParams, got {type(params).__name__}")
    a1_value = params.a1 if a1 is None else float(a1)
    return np.asarray(omega, dtype=float), np.asarray(force, dtype=float), a1_value


def tucker_wang_torque(
    omega: ArrayLike, force: ArrayLike, params: BitTorqueParams, *, a1: float | None = None
) -> NDArray[np.float64]:
    """Torque on bit of the Tucker–Wang law (paper eq. 9).

    Parameters
    ----------
    omega : array_like
        Bit angular speed w (rad/s).
    force : array_like
        Bit force F (N), broadcast against ``omega``.
    params : BitTorqueParams
        Law parameters ``a1..a5`` and ``epsilon``.
    a1 : float, optional
        Replaces ``params.a1`` (m/s).

    Returns
    -------
    ndarray
        TOB (N m), the broadcast shape of ``omega`` and ``force``.

    Examples
    --------
    >>> import math
    >>> from uqdrill.params import BitTorqueParams
    >>> round(float(tucker_wang_torque(100 * 2 * math.pi / 60, 1e5, BitTorqueParams())))
    4592
    """
    w, f, a1_value = _inputs(omega, force, params, a1)
    p = params
    # evaluated on |w| and signed afterwards, so that the result is exactly odd in w
    w_abs = np.abs(w)
    q = w_abs * w_abs + p.epsilon**2
    w3 = w_abs * w_abs * w_abs
    magnitude = (
        (-a1_value + p.a2 * f) * p.a4 * w3 / q**2
        + p.a3 * p.a4 * w3 / q**1.5
        + p.a5 * w_abs / np.sqrt(q)
    )
    return np.sign(w) * magnitude


def rate_of_penetration(
    omega: ArrayLike, force: ArrayLike, params: BitTorqueParams, *, a1: float | None = None
) -> NDArray[np.float64]:
    """Regularised rate of penetration ``ROP = Z^2 (-a1 + a2 F) + Z a3 w`` of the law.

    Parameters
    ----------
    omega : array_like
        Bit angular speed w (rad/s).
    force : array_like
        Bit force F (N), broadcast against ``omega``.
    params : BitTorqueParams
        Law parameters.
    a1 : float, optional
        Replaces ``params.a1`` (m/s).

    Returns
    -------
    ndarray
        ROP (m/s), with ``Z = w / sqrt(w^2 + epsilon^2)``; even in ``w`` (both terms are).
    """
    w, f, a1_value = _inputs(omega, force, params, a1)
    w_abs = np.abs(w)  # both terms are even in w
    z = w_abs / np.sqrt(w_abs * w_abs + params.epsilon**2)
    return z * z * (-a1_value + params.a2 * f) + z * params.a3 * w_abs


# --- torque reversal at the static WOB ------------------------------------------------------
#
# For w > 0 write x = Z^2 = w^2/(w^2 + e^2) in (0, 1). Then
#     TOB = Z h(x),  h(x) = A x sqrt(1 - x) + B x + a5,
#     A = (a2 F - a1) a4 / e,  B = a3 a4,
# so the sign of TOB is the sign of h. h >= a5 >= 0 when A >= 0; for A < 0, x sqrt(1 - x) is
# concave, h is convex and its negative set is one interval (x_lo, x_hi), whose ends are real
# roots in (0, 1) of the cubic obtained by squaring A x sqrt(1 - x) = -(B x + a5):
#     A^2 x^3 + (B^2 - A^2) x^2 + 2 B a5 x + a5^2 = 0.


def _check_params(params: object) -> DrillStringParams:
    if not isinstance(params, DrillStringParams):
        raise TypeError(f"params must be a DrillStringParams, got {type(params).__name__}")
    return params


def _x_of_speed(omega: float, epsilon: float) -> float:
    return omega * omega / (omega * omega + epsilon * epsilon)


def _speed_of_x(x: float, epsilon: float) -> float:
    return math.inf if x >= 1.0 else epsilon * math.sqrt(x / (1.0 - x))


def torque_reversal_speeds(
    params: DrillStringParams, *, a1: float | None = None
) -> tuple[float, float] | None:
    """Forward bit speeds at which the Tucker–Wang torque is negative at the static WOB.

    The law is evaluated with ``F = bit_torque.wob`` (the static bit force) on the bit
    speeds ``(0, top_drive.omega_target]``.

    Parameters
    ----------
    params : DrillStringParams
        The parameter set (law, WOB and target speed).
    a1 : float, optional
        Replaces ``params.bit_torque.a1`` (m/s).

    Returns
    -------
    tuple of float or None
        ``(omega_low, omega_high)`` (rad/s): TOB < 0 for every bit speed strictly between
        them (the set is a single interval because the law's sign is governed by a convex
        function of ``w^2/(w^2 + e^2)``); ``omega_high`` is clipped to ``omega_target``.
        ``None`` when the torque is >= 0 on the whole range.

    Examples
    --------
    >>> from uqdrill.params import paper_parameters
    >>> p = paper_parameters()
    >>> torque_reversal_speeds(p) is None
    True
    >>> low, high = torque_reversal_speeds(p, a1=8e-3)
    >>> round(low, 3), round(high, 3)
    (0.896, 7.41)
    """
    p = _check_params(params)
    law = p.bit_torque
    a1_value = law.a1 if a1 is None else float(a1)
    omega_max = p.top_drive.omega_target
    if not omega_max > 0.0:
        return None
    e = law.epsilon
    amp = (law.a2 * law.wob - a1_value) * law.a4 / e
    slope = law.a3 * law.a4
    if not amp < 0.0:
        return None

    def h(x: float) -> float:
        return amp * x * math.sqrt(max(1.0 - x, 0.0)) + slope * x + law.a5

    x_max = _x_of_speed(omega_max, e)
    roots = np.roots([amp * amp, slope * slope - amp * amp, 2.0 * slope * law.a5, law.a5**2])
    cuts = sorted(
        {0.0, x_max} | {float(r.real) for r in roots if abs(r.imag) < 1e-12 and 0 < r.real < x_max}
    )
    negative = [
        (lo, hi) for lo, hi in zip(cuts[:-1], cuts[1:], strict=True) if h(0.5 * (lo + hi)) < 0
    ]
    if not negative:
        return None
    x_lo, x_hi = negative[0][0], negative[-1][1]
    high = omega_max if x_hi == x_max else min(_speed_of_x(x_hi, e), omega_max)
    return _speed_of_x(x_lo, e), high


def torque_reversal(params: DrillStringParams, *, a1: float | None = None) -> bool:
    """Whether the Tucker–Wang torque is negative at some bit speed in ``(0, omega_target]``.

    Evaluated at the static WOB (``F = bit_torque.wob``); see :func:`torque_reversal_speeds`
    for the range of speeds and :func:`torque_reversal_onset` for the smallest such ``a1``.

    Parameters
    ----------
    params : DrillStringParams
        The parameter set.
    a1 : float, optional
        Replaces ``params.bit_torque.a1`` (m/s).

    Returns
    -------
    bool

    Examples
    --------
    >>> from uqdrill.params import paper_parameters
    >>> p = paper_parameters()
    >>> torque_reversal(p), torque_reversal(p, a1=0.01)
    (False, True)
    """
    return torque_reversal_speeds(params, a1=a1) is not None


def torque_reversal_onset(params: DrillStringParams) -> float:
    """Smallest ``a1`` (m/s) from which the law's torque turns negative at low speed.

    ``a1 > onset`` if and only if :func:`torque_reversal` is true, all other parameters being
    those of ``params``. From ``h(x) < 0`` (see the module notes),
    ``onset = a2 F + (e / a4) min over x in (0, x_max] of (a3 a4 x + a5) / (x sqrt(1 - x))``
    with ``F = wob`` and ``x_max = W^2/(W^2 + e^2)``, ``W = omega_target``; the minimum is
    at the positive root of ``a3 a4 x^2 + 3 a5 x - 2 a5 = 0`` (or at ``x_max`` if smaller).

    Parameters
    ----------
    params : DrillStringParams
        The parameter set (its ``a1`` is not used).

    Returns
    -------
    float
        The onset (m/s); ``inf`` when ``a4 = 0`` (no Stribeck term, the torque never reverses).

    Examples
    --------
    >>> from uqdrill.params import paper_parameters
    >>> f"{torque_reversal_onset(paper_parameters()):.4e}"
    '6.9186e-03'
    """
    p = _check_params(params)
    law = p.bit_torque
    if law.a4 == 0.0 or not p.top_drive.omega_target > 0.0:
        return math.inf
    e = law.epsilon
    x_max = _x_of_speed(p.top_drive.omega_target, e)
    slope = law.a3 * law.a4

    def ratio(x: float) -> float:
        return (slope * x + law.a5) / (x * math.sqrt(1.0 - x))

    # ratio is unimodal on (0, 1); its derivative vanishes where B x^2 + 3 a5 x - 2 a5 = 0
    # (root written in the form that does not cancel when a3 a4 << a5)
    if law.a5 == 0.0:
        x_star = 1e-300  # ratio = B / sqrt(1 - x) increases: the infimum is at x -> 0
    else:
        x_star = 4.0 * law.a5 / (3.0 * law.a5 + math.sqrt(9.0 * law.a5**2 + 8.0 * slope * law.a5))
    value = ratio(min(x_star, x_max))
    return law.a2 * law.wob + e / law.a4 * value
