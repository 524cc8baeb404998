"""The edge of a map's safe region: the largest safe value of one grid axis at each value of
the other (e.g. the largest safe WOB at each top-drive speed), with its error and bracket.

At each value ``y`` of the other axis the safe set is ``{x : P(x, y) + k e(x, y) <= risk}``
(``k`` = `uqdrill.maps._map.WINDOW_SIGMAS` standard errors ``e`` when the band is included, as
in the recommended window; ``k = 0`` without it). Its edge is the first crossing of
``risk`` by ``P + k e`` going up from the grid's lowest ``x``, located linearly between the two
grid points that bracket it. The edge's own error is the delta-method standard error of the
``P = risk`` crossing, ``e / |dP/dx|`` at the crossing (the slope from centred differences on
the grid, interpolated to the crossing): how far the line moves for one standard error of
``P``, at most the grid's extent in ``x`` (where ``P`` is flat at the crossing the formula
has no slope to divide by, and the band rather than ``P`` places the edge).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ["SafeEdge", "largest_safe"]

#: ``status`` of a row: the edge lies inside the grid, the whole line is safe, none of it is.
EDGE, ALL_SAFE, NONE_SAFE = "edge", "whole line safe", "no safe point"


@dataclass(frozen=True)
class SafeEdge:
    """The largest safe value of ``axis`` at each value of ``along`` (SI throughout).

    Attributes
    ----------
    axis, along : str
        The scanned grid axis (e.g. ``wob``) and the other one (e.g. ``omega_target``).
    axis_units, along_units : str
    risk : float
    sigmas : float
        Standard errors added to the probability (0 without the band).
    values : ndarray (n,)
        The other axis's grid values.
    largest : ndarray (n,)
        The largest safe value of ``axis`` (NaN where no point of the line is safe; the grid's
        top where all of it is).
    error : ndarray (n,)
        One standard error of the ``P = risk`` crossing (NaN where there is none).
    bracket_lo, bracket_hi : ndarray (n,)
        The grid values either side of the edge (equal at the grid's ends).
    p_at_edge, p_error_at_edge : ndarray (n,)
        The probability and its standard error where the edge lies.
    status : tuple of str
        `EDGE`, `ALL_SAFE` or `NONE_SAFE` per row.
    """

    axis: str
    along: str
    axis_units: str
    along_units: str
    risk: float
    sigmas: float
    values: NDArray[np.float64]
    largest: NDArray[np.float64]
    error: NDArray[np.float64]
    bracket_lo: NDArray[np.float64]
    bracket_hi: NDArray[np.float64]
    p_at_edge: NDArray[np.float64]
    p_error_at_edge: NDArray[np.float64]
    status: tuple[str, ...]

    @property
    def criterion(self) -> str:
        """The safety rule as text, e.g. ``"P + 2 s.e. <= 0.1"``."""
        band = f" + {self.sigmas:g} s.e." if self.sigmas else ""
        return f"P{band} <= {self.risk:g}"

    def rows(self) -> list[dict[str, Any]]:
        """One dict per row in the units a driller reads (kN, rpm; `uqdrill._figures`)."""
        from uqdrill._figures import display_unit

        ax_u, ax_f = display_unit(self.axis_units, _magnitude(self.bracket_hi))
        al_u, al_f = display_unit(self.along_units, _magnitude(self.values))
        name, along = _column(self.axis, ax_u), _column(self.along, al_u)
        out = []
        for k in range(self.values.size):
            out.append(
                {
                    along: _round(self.values[k] * al_f),
                    f"largest_safe_{name}": _round(self.largest[k] * ax_f),
                    f"error_{name}": _round(self.error[k] * ax_f),
                    f"bracket_lo_{name}": _round(self.bracket_lo[k] * ax_f),
                    f"bracket_hi_{name}": _round(self.bracket_hi[k] * ax_f),
                    "p_at_edge": _round(self.p_at_edge[k]),
                    "p_error_at_edge": _round(self.p_error_at_edge[k]),
                    "status": self.status[k],
                }
            )
        return out

    def to_csv(self, path: str | Path) -> Path:
        """Write `rows` as CSV (a first comment line states the rule and the error)."""
        path = Path(path)
        rows = self.rows()
        with path.open("w", newline="") as fh:
            fh.write(
                f"# largest safe {_NAMES.get(self.axis, self.axis)} at each "
                f"{_NAMES.get(self.along, self.along)}: {self.criterion}; error = one "
                f"standard error of the P = {self.risk:g} crossing; bracket = the grid points "
                "either side of the edge\n"
            )
            writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
            writer.writeheader()
            writer.writerows(rows)
        return path

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the rule and the rows."""
        return {
            "axis": self.axis,
            "along": self.along,
            "risk": self.risk,
            "sigmas": self.sigmas,
            "criterion": self.criterion,
            "rows": self.rows(),
        }


#: The axes as the table's comment line names them.
_NAMES = {"wob": "WOB", "omega_target": "top-drive speed"}


def _magnitude(values: NDArray) -> float | None:
    finite = np.abs(values[np.isfinite(values)])
    return float(np.median(finite)) if finite.size else None


def _column(name: str, unit: str) -> str:
    label = {"omega_target": "rpm" if unit == "rpm" else "speed"}.get(name, name)
    return label if label == unit else f"{label}_{unit}".replace("·", "").replace("/", "_per_")


def _round(v: float) -> float | None:
    return None if not math.isfinite(float(v)) else float(f"{float(v):.6g}")


def largest_safe(
    x: NDArray,
    y: NDArray,
    p: NDArray,
    p_error: NDArray,
    risk: float,
    sigmas: float,
    *,
    along_first: bool,
) -> tuple[NDArray, NDArray, NDArray, NDArray, NDArray, NDArray, tuple[str, ...]]:
    """``(largest, error, bracket_lo, bracket_hi, p_at_edge, p_error_at_edge, status)`` of the
    edge along the grid axis ``x`` at each value of ``y``; ``p`` and ``p_error`` are ``(n_x,
    n_y)`` when ``along_first`` is False (``x`` is the first index), else ``(n_y, n_x)``."""
    p = np.asarray(p, dtype=float)
    e = np.asarray(p_error, dtype=float)
    if along_first:
        p, e = p.T, e.T
    n = y.size
    dp = np.gradient(p, x, axis=0) if x.size > 2 else np.diff(p, axis=0).repeat(2, 0) / np.ptp(x)
    largest = np.full(n, np.nan)
    error = np.full(n, np.nan)
    lo = np.full(n, np.nan)
    hi = np.full(n, np.nan)
    p_edge = np.full(n, np.nan)
    e_edge = np.full(n, np.nan)
    status: list[str] = []
    for j in range(n):
        pj, ej = p[:, j], e[:, j]
        g = pj + sigmas * ej - risk  # <= 0 is safe
        if g[0] > 0:
            status.append(NONE_SAFE)
            continue
        bad = np.flatnonzero(g > 0)
        if bad.size == 0:
            largest[j] = lo[j] = hi[j] = x[-1]
            p_edge[j], e_edge[j] = pj[-1], ej[-1]
            status.append(ALL_SAFE)
            continue
        k = int(bad[0])  # g[k - 1] <= 0 < g[k]
        t = g[k - 1] / (g[k - 1] - g[k])
        largest[j] = x[k - 1] + t * (x[k] - x[k - 1])
        lo[j], hi[j] = x[k - 1], x[k]
        p_edge[j] = pj[k - 1] + t * (pj[k] - pj[k - 1])
        e_edge[j] = ej[k - 1] + t * (ej[k] - ej[k - 1])
        slope = (1 - t) * dp[k - 1, j] + t * dp[k, j]  # dP/dx, second order on the grid
        # where P is (nearly) flat at the crossing the delta method has no slope to divide
        # by: the band, not P, sets the edge there, and its error is bounded by the grid
        span = float(np.ptp(x))
        error[j] = min(e_edge[j] / abs(slope), span) if slope != 0 else span
        status.append(EDGE)
    return largest, error, lo, hi, p_edge, e_edge, tuple(status)
