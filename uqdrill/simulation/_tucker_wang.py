"""Vectorised NumPy reference of the Tucker–Wang bit-torque law (paper eq. 9).

With ``Z = w / sqrt(w^2 + e^2)`` the regularised rate of penetration is
``ROP = Z^2 (-a1 + a2 F) + Z a3 w`` and the torque on bit

``TOB = (-a1 + a2 F) a4 w^3/(w^2+e^2)^2 + a3 a4 w^3/(w^2+e^2)^(3/2) + a5 w/(w^2+e^2)^(1/2)``,

which equals ``a4 ROP Z^2 / w + a5 Z``. TOB is odd in ``w``, so backward rotation is
handled; ROP as written is even in ``w``. Both vanish at ``w = 0``. The compiled solver
implements the same law; this module is its reference for tests and plots.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uqdrill.params import BitTorqueParams

__all__ = ["rate_of_penetration", "tucker_wang_torque"]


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
