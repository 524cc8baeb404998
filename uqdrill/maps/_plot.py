"""Figures of a stability map (matplotlib, Agg): risk contours, the classic boundary, the window,
the error band; and the map's sensitivity to the input law's variance."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from uqdrill.maps._map import FIELD_LABELS, MapError, StabilityMap

__all__ = ["display_units", "plot_map", "plot_variance_sensitivity"]

#: Iso-lines of a probability field.
ISO_LEVELS = (0.05, 0.5, 0.95)


def display_units(values: Any, units: str, name: str) -> tuple[NDArray, str]:
    """Values and label in the units drillers read: N -> kN, rad/s -> rpm."""
    values = np.asarray(values, dtype=float)
    label = {"wob": "WOB", "omega_target": "top-drive speed"}.get(name, name)
    if units == "N":
        return values / 1e3, f"{label} [kN]"
    if units == "rad/s":
        return values * 60.0 / (2.0 * math.pi), f"{label} [rpm]"
    return values, f"{label} [{units}]" if units else label


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _axes_values(m: StabilityMap) -> tuple[NDArray, str, NDArray, str]:
    x, xl = display_units(m.x, m.x_units, m.x_axis)
    y, yl = display_units(m.y, m.y_units, m.y_axis)
    return x, xl, y, yl


def _overlay(ax: Any, m: StabilityMap, x: NDArray, y: NDArray, risk: float, field: str) -> None:
    """Iso-lines, the deterministic boundary and the recommended window."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Rectangle

    handles = []
    if field.startswith("p_"):
        cs = ax.contour(
            x, y, m.fields[field].T, levels=list(ISO_LEVELS), colors="k", linewidths=0.9
        )
        ax.clabel(cs, fmt=lambda v: f"{100 * v:.0f} %", fontsize=7)
        handles.append(Line2D([], [], color="k", lw=0.9, label="iso-lines 5/50/95 %"))
    if np.any(m.nominal_latent > 0) and np.any(m.nominal_latent <= 0):
        ax.contour(
            x,
            y,
            m.nominal_latent.T,
            levels=[0.0],
            colors="magenta",
            linewidths=2.0,
            linestyles="--",
        )
        nom = ", ".join(f"{k} = {v:.4g}" for k, v in m.nominal.items())
        handles.append(
            Line2D([], [], color="magenta", lw=2, ls="--", label=f"deterministic boundary ({nom})")
        )
    win = m.window(risk, field="p_sustained")
    if win.x_range is not None and win.y_range is not None:
        (x0, x1), (y0, y1) = win.x_range, win.y_range
        fx = display_units(np.array([x0, x1]), m.x_units, m.x_axis)[0]
        fy = display_units(np.array([y0, y1]), m.y_units, m.y_axis)[0]
        ax.add_patch(
            Rectangle((fx[0], fy[0]), fx[1] - fx[0], fy[1] - fy[0], fill=False, ec="lime", lw=2.2)
        )
        handles.append(
            Line2D([], [], color="lime", lw=2.2, label=f"window: P + 2 s.e. <= {100 * risk:g} %")
        )
    ax.legend(handles=handles, loc="upper left", fontsize=7, framealpha=0.85)


def plot_map(
    m: StabilityMap,
    path: str | Path,
    *,
    field: str = "p_sustained",
    risk: float = 0.05,
    title: str | None = None,
) -> Path:
    """Two panels: ``field`` as filled contours (iso-lines at 5/50/95 % for probabilities, the
    deterministic boundary, the recommended window for ``risk``), and its error band."""
    if field not in m.fields or field.endswith("_error"):
        raise MapError(f"field must be one of the map's fields, got {field!r}")
    plt = _pyplot()
    x, xl, y, yl = _axes_values(m)
    value = m.fields[field]
    err = m.fields[field + "_error"]
    shown = value
    unit = ""
    if field == "low_bit_speed":
        shown, unit = value * 60 / (2 * math.pi), " [rpm]"
        err = err * 60 / (2 * math.pi)
    fig, axes = plt.subplots(1, 2, figsize=(12.5, 5.0), constrained_layout=True)
    prob = field.startswith("p_")
    levels = np.linspace(0, 1, 21) if prob else 20
    good_high = field in ("p_in_band", "low_bit_speed")  # green where the drilling is smooth
    cmap = ("RdYlGn" if good_high else "RdYlGn_r") if prob else "viridis"
    cf = axes[0].contourf(x, y, shown.T, levels=levels, cmap=cmap)
    fig.colorbar(cf, ax=axes[0], label=FIELD_LABELS[field] + unit)
    _overlay(axes[0], m, x, y, risk, field)
    axes[0].set_title(FIELD_LABELS[field])
    cf2 = axes[1].contourf(x, y, err.T, levels=20, cmap="magma_r")
    fig.colorbar(cf2, ax=axes[1], label="one standard error" + unit)
    if prob:
        axes[1].contour(x, y, value.T, levels=list(ISO_LEVELS), colors="w", linewidths=0.8)
    axes[1].set_title("one standard error: surrogate (jackknife / GP) + finite quadrature")
    for ax in axes:
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
    fig.suptitle(title or _default_title(m), fontsize=10)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _default_title(m: StabilityMap) -> str:
    law = m.info.get("law", "")
    n = m.info.get("n_samples", "?")
    return f"Stochastic stability map under {law} ({n} sweep samples)"


def plot_variance_sensitivity(
    maps: Sequence[tuple[str, StabilityMap]], path: str | Path, *, risk: float = 0.05
) -> Path:
    """The ``risk`` iso-line of P(sustained stick-slip) for each labelled map (e.g. the law's
    variance scaled 0.25x ... 4x), over the deterministic boundary, and the windows' areas."""
    if not maps:
        raise MapError("give at least one (label, map) pair")
    plt = _pyplot()
    fig, axes = plt.subplots(
        1, 2, figsize=(12.5, 5.0), constrained_layout=True, gridspec_kw={"width_ratios": [3, 2]}
    )
    cmap = plt.get_cmap("viridis")
    from matplotlib.lines import Line2D

    handles = []
    m0 = maps[0][1]
    x, xl, y, yl = _axes_values(m0)
    for k, (label, m) in enumerate(maps):
        c = cmap(k / max(1, len(maps) - 1))
        p = m.fields["p_sustained"]
        if p.min() <= risk <= p.max():
            axes[0].contour(x, y, p.T, levels=[risk], colors=[c], linewidths=1.8)
        handles.append(Line2D([], [], color=c, lw=1.8, label=label))
    if np.any(m0.nominal_latent > 0) and np.any(m0.nominal_latent <= 0):
        axes[0].contour(
            x,
            y,
            m0.nominal_latent.T,
            levels=[0.0],
            colors="magenta",
            linestyles="--",
            linewidths=2.0,
        )
        handles.append(Line2D([], [], color="magenta", ls="--", lw=2, label="deterministic"))
    axes[0].legend(handles=handles, fontsize=8, loc="upper left")
    axes[0].set_xlabel(xl)
    axes[0].set_ylabel(yl)
    axes[0].set_title(f"P(sustained stick-slip) = {100 * risk:g} % iso-line")
    labels = [lab for lab, _ in maps]
    frac = [m.window(risk).fraction for _, m in maps]
    safe = [float(np.mean(m.fields["p_sustained"] <= risk)) for _, m in maps]
    pos = np.arange(len(maps))
    axes[1].bar(pos - 0.2, safe, 0.4, label=f"share of the map with P <= {100 * risk:g} %")
    axes[1].bar(pos + 0.2, frac, 0.4, label="recommended window (P + 2 s.e.)")
    axes[1].set_xticks(pos, labels, rotation=30, fontsize=8)
    axes[1].set_ylabel("share of the operating envelope")
    axes[1].legend(fontsize=8)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
