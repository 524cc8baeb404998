"""Reading propagated laws for the report: modes, interval probabilities, plotting."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from scipy import signal

if TYPE_CHECKING:
    from uqdrill.uq import PropagatedDistribution

__all__ = ["find_modes", "plot_law", "probability_between"]


def find_modes(
    law: PropagatedDistribution,
    *,
    bin_width: float,
    min_prominence: float = 0.15,
    min_atom: float = 0.01,
) -> list[dict[str, Any]]:
    """Modes of a propagated law: peaks of its continuous density, and its atoms.

    Parameters
    ----------
    law : PropagatedDistribution
        The law, in the unit the modes are wanted in (e.g. scaled to rpm).
    bin_width : float
        Histogram bin width of the density (the law's unit), e.g. 2 rpm.
    min_prominence : float
        A density peak counts when its prominence is at least this fraction of the highest
        density value (after a 3-bin moving average).
    min_atom : float
        Atoms with at least this probability count as modes.

    Returns
    -------
    list of dict
        ``{"value", "kind": "density" | "atom", "height"}`` sorted by value; ``height`` is the
        density (1/unit) for density peaks and the probability for atoms.
    """
    modes: list[dict[str, Any]] = []
    support = law.support
    cont = law.continuous_mass
    if cont > 1e-12 and support.size > 1:
        lo, hi = float(support[0]), float(support[-1])
        n_bins = max(3, int(np.ceil((hi - lo) / bin_width)))
        edges, density = law.histogram(np.linspace(lo, lo + n_bins * bin_width, n_bins + 1))
        smooth = np.convolve(np.pad(density, 1, mode="edge"), np.ones(3) / 3.0, mode="valid")
        top = float(smooth.max())
        if top > 0.0:
            padded = np.concatenate([[0.0], smooth, [0.0]])
            peaks, _ = signal.find_peaks(padded, prominence=min_prominence * top)
            centres = 0.5 * (edges[1:] + edges[:-1])
            for p in peaks - 1:
                modes.append(
                    {"value": float(centres[p]), "kind": "density", "height": float(smooth[p])}
                )
    for value, prob in law.atoms:
        if prob >= min_atom:
            modes.append({"value": float(value), "kind": "atom", "height": float(prob)})
    return sorted(modes, key=lambda m: m["value"])


def probability_between(law: PropagatedDistribution, lo: float, hi: float) -> float:
    """``P(lo < Y <= hi)`` (atoms included)."""
    return float(law.cdf(hi) - law.cdf(lo))


def plot_law(
    ax_pdf: Any,
    ax_cdf: Any,
    law: PropagatedDistribution,
    *,
    label: str,
    color: Any,
    bins: Any = None,
    atom_offset: int = 0,
) -> None:
    """Draw a law's continuous density (a step line) with its atoms as stems, and its CDF.

    Atoms are drawn as vertical stems on a secondary scale-free marker and annotated with their
    probability (they have no density); the CDF shows them as jumps.
    """
    edges, density = law.histogram(bins)
    ax_pdf.stairs(density, edges, color=color, label=label, lw=1.4)
    ymax = float(density.max()) if density.size else 1.0
    for value, prob in law.atoms:
        if prob <= 0.0:
            continue
        ax_pdf.axvline(value, color=color, ls=":", lw=1.2)
        ax_pdf.annotate(
            f"atom {prob:.3f}",
            (value, ymax * (0.92 - 0.08 * atom_offset)),
            xytext=(3, 0),
            textcoords="offset points",
            color=color,
            fontsize=7,
        )
    x = law.support
    if x.size:
        pad = 0.02 * (x[-1] - x[0] + 1e-12)
        y = np.concatenate([[x[0] - pad], x, [x[-1] + pad]])
        ax_cdf.step(y, law.cdf(y), where="post", color=color, label=label, lw=1.4)
