"""Figures of a stability map (matplotlib, Agg): risk contours, the classic boundary, the window,
the error band; and the map's sensitivity to the input law's variance."""

from __future__ import annotations

import math
import textwrap
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

import uqdrill._cache as _cache
from uqdrill._figures import (
    COLORS,
    DIVERGING,
    SEQUENTIAL,
    axis_label,
    display_unit,
    figure_png,
    format_quantity,
    new_figure,
    ramp,
    save_figure,
)
from uqdrill.maps._map import (
    FIELD_LABELS,
    FIELD_UNITS,
    MAP_OUTPUT_FORMAT,
    WINDOW_SIGMAS,
    MapError,
    StabilityMap,
)

__all__ = ["display_units", "plot_map", "plot_variance_sensitivity"]

#: Iso-lines of a probability field.
ISO_LEVELS = (0.05, 0.5, 0.95)


def display_units(values: Any, units: str, name: str) -> tuple[NDArray, str]:
    """Values and label in the units drillers read: N -> kN, rad/s -> rpm, m/s -> mm/s
    (`uqdrill._figures.display_unit`)."""
    values = np.asarray(values, dtype=float)
    label = AXIS_NAMES.get(name, name)
    finite = np.abs(values[np.isfinite(values)])
    shown, factor = display_unit(units, float(np.median(finite)) if finite.size else None)
    return values * factor, axis_label(label, shown)


#: Names of the grid axes on a figure.
AXIS_NAMES = {"wob": "WOB", "omega_target": "top-drive speed"}


def _axes_values(m: StabilityMap) -> tuple[NDArray, str, NDArray, str]:
    x, xl = display_units(m.x, m.x_units, m.x_axis)
    y, yl = display_units(m.y, m.y_units, m.y_axis)
    return x, xl, y, yl


def _percent(v: float) -> str:
    return f"{100 * v:.3g} %"


def _nominal_text(m: StabilityMap) -> str:
    units = m.info.get("units", {})
    parts = []
    for k, v in m.nominal.items():
        unit = units.get(k, _NOMINAL_UNITS.get(k, ""))
        name = _NOMINAL_NAMES.get(k, k.replace("_", " "))
        if unit == "rad":  # an angle (a well's inclination) reads in degrees
            parts.append(f"{name} = {math.degrees(v):.4g}°")
        else:
            parts.append(f"{name} = {format_quantity(v, unit)}")
    return ", ".join(parts)


#: SI units of the uncertain axes a map's nominal point usually holds (a map read back from a
#: file may not keep its space).
_NOMINAL_UNITS = {"a1": "m/s", "a5": "N m", "wob": "N", "tangent_inclination": "rad"}
#: Their names in a legend (an axis name not here reads with spaces for underscores).
_NOMINAL_NAMES = {"a1": "a1", "a5": "a5", "wob": "WOB", "tangent_inclination": "inclination"}


def _label_line(ax: Any, cs: Any, text: str, size: float = 7.5) -> None:
    """Label every piece of a one-level contour with ``text`` (inline, on the line)."""
    if any(len(seg) for seg in cs.allsegs):
        ax.clabel(cs, fmt={cs.levels[0]: text}, fontsize=size, inline=True, inline_spacing=2)


def _overlay(ax: Any, m: StabilityMap, x: NDArray, y: NDArray, risk: float, field: str) -> list:
    """Iso-lines, the risk contour and its band-inclusive twin, the deterministic boundary and
    the recommended window, each labelled on the figure; returns the legend handles."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Rectangle

    handles = []
    if field.startswith("p_"):
        value = m.fields[field]
        iso = [v for v in ISO_LEVELS if abs(v - risk) > 1e-9 and value.min() < v < value.max()]
        if iso:
            cs = ax.contour(x, y, value.T, levels=iso, colors=COLORS["grey"], linewidths=0.8)
            ax.clabel(cs, fmt=lambda v: f"P = {_percent(v)}", fontsize=7)
            handles.append(
                Line2D([], [], color=COLORS["grey"], lw=0.8, label="iso-lines of P, labelled")
            )
        band = WINDOW_SIGMAS * m.fields[field + "_error"]
        for level_field, style, text in (
            (value, "-", f"P = {_percent(risk)}"),
            (value + band, "--", f"P + {WINDOW_SIGMAS:g} s.e. = {_percent(risk)}"),
        ):
            if level_field.min() < risk < level_field.max():
                cs = ax.contour(
                    x,
                    y,
                    level_field.T,
                    levels=[risk],
                    colors=RISK_COLOR,
                    linewidths=2.0,
                    linestyles=style,
                )
                _label_line(ax, cs, text, 8)
            handles.append(
                Line2D([], [], color=RISK_COLOR, lw=2.0, ls=style, label=f"risk contour {text}")
            )
    if np.any(m.nominal_latent > 0) and np.any(m.nominal_latent <= 0):
        nom = _nominal_text(m)
        cs = ax.contour(
            x,
            y,
            m.nominal_latent.T,
            levels=[0.0],
            colors=BOUNDARY_COLOR,
            linewidths=2.0,
            linestyles="-.",
        )
        _label_line(ax, cs, f"deterministic, {nom}")
        handles.append(
            Line2D(
                [], [], color=BOUNDARY_COLOR, lw=2, ls="-.", label=f"deterministic boundary ({nom})"
            )
        )
    win = m.window(risk, field=field) if field.startswith("p_") else m.window(risk)
    if win.x_range is not None and win.y_range is not None:
        (x0, x1), (y0, y1) = win.x_range, win.y_range
        fx = display_units(np.array([x0, x1]), m.x_units, m.x_axis)[0]
        fy = display_units(np.array([y0, y1]), m.y_units, m.y_axis)[0]
        ax.add_patch(
            Rectangle(
                (fx[0], fy[0]), fx[1] - fx[0], fy[1] - fy[0], fill=False, ec=WINDOW_COLOR, lw=2.5
            )
        )
        ax.annotate(
            f"recommended window\nP + {WINDOW_SIGMAS:g} s.e. ≤ {_percent(risk)}",
            ((fx[0] + fx[1]) / 2, (fy[0] + fy[1]) / 2),
            ha="center",
            va="center",
            fontsize=7.5,
            color=WINDOW_COLOR,
            rotation=90 if (fx[1] - fx[0]) < 0.3 * (x[-1] - x[0]) else 0,
            fontweight="bold",
        )
        handles.append(
            Line2D(
                [],
                [],
                color=WINDOW_COLOR,
                lw=2.2,
                label=f"recommended window (P + {WINDOW_SIGMAS:g} s.e. ≤ {_percent(risk)})",
            )
        )
    return handles


#: Colours of the overlays (Okabe-Ito): the risk contours, the deterministic boundary, the
#: window.
RISK_COLOR = COLORS["vermillion"]
BOUNDARY_COLOR = COLORS["purple"]
WINDOW_COLOR = COLORS["sky"]


def plot_map(
    m: StabilityMap,
    path: str | Path,
    *,
    field: str = "p_sustained",
    risk: float = 0.05,
    title: str | None = None,
) -> Path:
    """Two panels: ``field`` as filled contours with, for a probability, its labelled
    iso-lines, the risk contour ``P = risk`` and its band-inclusive twin ``P + WINDOW_SIGMAS
    s.e. = risk`` (the safe region's edge), the deterministic boundary (with its nominal a1)
    and the recommended window; and the field's standard error."""
    if field not in m.fields or field.endswith("_error"):
        raise MapError(f"field must be one of the map's fields, got {field!r}")
    key = _figure_key(m, "plot_map", field=field, risk=risk, title=title)
    if key is None:
        return save_figure(_map_figure(m, field, risk, title), path, dpi=MAP_DPI)
    data = _cache.produced(
        "map-figure",
        key,
        lambda: figure_png(_map_figure(m, field, risk, title), dpi=MAP_DPI),
        fmt=MAP_OUTPUT_FORMAT,
    )
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data)
    return path


#: Resolution of the map figures (dots per inch).
MAP_DPI = 110


def _figure_key(m: StabilityMap, kind: str, **options: Any) -> dict[str, Any] | None:
    """The cache key of a figure of a map with a content key (None without one, or with the
    cache off): the map's key, the options, matplotlib's version and the drawing code."""
    if m._content_key is None or not _cache.enabled():
        return None
    from importlib.metadata import version

    return {
        "map": m._content_key,
        "figure": kind,
        "options": {k: repr(v) for k, v in sorted(options.items())},
        "matplotlib": version("matplotlib"),
        "code": _cache.source_digest("uqdrill.maps._plot", "uqdrill._figures"),
    }


def _map_figure(m: StabilityMap, field: str, risk: float, title: str | None) -> Any:
    x, xl, y, yl = _axes_values(m)
    value = m.fields[field]
    err = m.fields[field + "_error"]
    shown, unit = value, FIELD_UNITS.get(field, "1")
    if unit != "1":
        shown, shown_unit = display_quantity_array(value, unit)
        err = display_quantity_array(err, unit, float(np.nanmedian(np.abs(value))))[0]
    else:
        shown_unit = ""
    fig, grid = new_figure(1, 2, figsize=(13.5, 6.2))
    axes = grid.ravel()
    prob = field.startswith("p_")
    levels = np.linspace(0, 1, 21) if prob else 20
    good_high = field in ("p_in_band", "low_bit_speed")  # light where the drilling is smooth
    cmap = DIVERGING if good_high else SEQUENTIAL
    cf = axes[0].contourf(x, y, shown.T, levels=levels, cmap=cmap)
    fig.colorbar(cf, ax=axes[0], label=axis_label(FIELD_LABELS[field], shown_unit))
    handles = _overlay(axes[0], m, x, y, risk, field)
    axes[0].set_title(FIELD_LABELS[field], fontsize=10)
    cf2 = axes[1].contourf(x, y, err.T, levels=20, cmap="magma_r")
    fig.colorbar(
        cf2,
        ax=axes[1],
        label=axis_label(f"one standard error of {FIELD_LABELS[field]}", shown_unit),
    )
    if prob:
        cs = axes[1].contour(
            x, y, value.T, levels=list(ISO_LEVELS), colors=COLORS["black"], linewidths=0.7
        )
        axes[1].clabel(cs, fmt=lambda v: f"P = {_percent(v)}", fontsize=7)
    axes[1].set_title(
        "one standard error: surrogate (jackknife / GP) + finite quadrature", fontsize=10
    )
    for ax in axes:
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
    if handles:
        fig.legend(
            handles=handles,
            loc="outside lower center",
            ncols=min(3, len(handles)),
            fontsize=8,
            frameon=False,
        )
    # a law over several inputs makes a long title: wrapped to the figure's width
    fig.suptitle(textwrap.fill(title or _default_title(m), 150), fontsize=10)
    return fig


def display_quantity_array(
    values: NDArray, unit: str, magnitude: float | None = None
) -> tuple[NDArray, str]:
    """Values of a field in the unit a user reads (rad/s -> rpm, ...)."""
    finite = np.abs(values[np.isfinite(values)])
    if magnitude is None:
        magnitude = float(np.median(finite)) if finite.size else None
    shown, factor = display_unit(unit, magnitude)
    return values * factor, shown


def _default_title(m: StabilityMap) -> str:
    law = m.info.get("law", "")
    n = m.info.get("n_samples", "?")
    return f"Stochastic stability map under {law} ({n} sweep samples)"


def plot_variance_sensitivity(
    maps: Sequence[tuple[str, StabilityMap]], path: str | Path, *, risk: float = 0.05
) -> Path:
    """The ``risk`` iso-line of P(sustained stick-slip) for each labelled map (e.g. the law's
    variance scaled 0.25x ... 4x), each line labelled, over the deterministic boundary; and
    the share of the envelope each keeps safe."""
    if not maps:
        raise MapError("give at least one (label, map) pair")
    from matplotlib.lines import Line2D

    fig, grid = new_figure(1, 2, figsize=(13.0, 5.4), gridspec_kw={"width_ratios": [3, 2]})
    axes = grid.ravel()
    colours = ramp(len(maps), "viridis")
    handles = []
    m0 = maps[0][1]
    x, xl, y, yl = _axes_values(m0)
    for c, (label, m) in zip(colours, maps, strict=True):
        p = m.fields["p_sustained"]
        if p.min() <= risk <= p.max():
            cs = axes[0].contour(x, y, p.T, levels=[risk], colors=[c], linewidths=1.8)
            _label_line(axes[0], cs, label)
        handles.append(Line2D([], [], color=c, lw=1.8, label=label))
    if np.any(m0.nominal_latent > 0) and np.any(m0.nominal_latent <= 0):
        nom = _nominal_text(m0)
        cs = axes[0].contour(
            x,
            y,
            m0.nominal_latent.T,
            levels=[0.0],
            colors=BOUNDARY_COLOR,
            linestyles="-.",
            linewidths=2.0,
        )
        _label_line(axes[0], cs, f"deterministic, {nom}")
        handles.append(
            Line2D([], [], color=BOUNDARY_COLOR, ls="-.", lw=2, label=f"deterministic ({nom})")
        )
    # high WOB at low speed is past every line: the legend covers no data there
    axes[0].legend(handles=handles, fontsize=8, loc="lower right")
    axes[0].set_xlabel(xl)
    axes[0].set_ylabel(yl)
    axes[0].set_title(f"where P(sustained stick-slip) = {_percent(risk)}", fontsize=10)
    labels = [lab for lab, _ in maps]
    frac = [100 * m.window(risk).fraction for _, m in maps]
    safe = [100 * float(np.mean(m.fields["p_sustained"] <= risk)) for _, m in maps]
    pos = np.arange(len(maps))
    axes[1].bar(pos - 0.2, safe, 0.4, color=COLORS["blue"], label=f"map with P ≤ {_percent(risk)}")
    axes[1].bar(
        pos + 0.2,
        frac,
        0.4,
        color=COLORS["orange"],
        label=f"recommended window (P + {WINDOW_SIGMAS:g} s.e. ≤ {_percent(risk)})",
    )
    axes[1].set_xticks(pos, labels, rotation=30, ha="right", fontsize=8)
    axes[1].set_xlabel("input law")
    axes[1].set_ylabel("share of the operating envelope [%]")
    axes[1].legend(fontsize=8, loc="best")
    return save_figure(fig, path, dpi=110)
