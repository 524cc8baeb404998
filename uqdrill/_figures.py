"""Figures without GUI state, in one house style: a matplotlib figure on the Agg canvas, the
colours every figure uses, the units a driller reads, and writing a figure as PNG.

Shared plumbing below every stage (imports nothing of the package); matplotlib is imported on
first use, so that importing a stage does not load it.

The style, written down once:

- lines and markers take the Okabe-Ito palette (`PALETTE`, `COLORS`), which stays apart for
  the common colour-vision deficiencies; no red against green;
- a field is drawn with a perceptually uniform colour map from `COLORMAPS` (`SEQUENTIAL` for a
  risk or an error, where more is worse);
- every axis names its quantity and unit, ``"WOB [kN]"``, and values shown in a title or a
  legend carry their unit in the unit a user reads (`display_quantity`: ``a1 = 3.429 mm/s``,
  not ``0.003429``).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

__all__ = [
    "COLORMAPS",
    "COLORS",
    "DIVERGING",
    "PALETTE",
    "SEQUENTIAL",
    "axis_label",
    "cycle_colors",
    "display_quantity",
    "display_unit",
    "empty_figure",
    "figure_png",
    "format_percent",
    "format_quantity",
    "new_figure",
    "plot_propagated_law",
    "quantity_name",
    "ramp",
    "save_figure",
]

#: Okabe & Ito (2008), "Color Universal Design": eight colours distinguishable under the common
#: colour-vision deficiencies (the order of the line cycle of every figure; black first).
PALETTE = (
    "#000000",  # black
    "#E69F00",  # orange
    "#56B4E9",  # sky blue
    "#009E73",  # bluish green
    "#0072B2",  # blue
    "#D55E00",  # vermillion
    "#CC79A7",  # reddish purple
    "#F0E442",  # yellow (light: for fills, not thin lines)
)
#: The palette by name, for lines that mean one thing in every figure.
COLORS = {
    "black": PALETTE[0],
    "orange": PALETTE[1],
    "sky": PALETTE[2],
    "green": PALETTE[3],
    "blue": PALETTE[4],
    "vermillion": PALETTE[5],
    "purple": PALETTE[6],
    "yellow": PALETTE[7],
    "grey": "#999999",
}
#: The line cycle of a new figure (yellow left out: too light for a thin line on white).
LINE_CYCLE = PALETTE[:7]
#: Colour maps a figure may use: perceptually uniform, readable under colour-vision deficiencies
#: and in grey scale.
COLORMAPS = frozenset(
    {"cividis", "viridis", "magma", "inferno", "plasma", "Greys", "gray", "binary"}
    | {f"{name}_r" for name in ("cividis", "viridis", "magma", "inferno", "plasma", "Greys")}
)
#: The colour map of a risk, a probability or an error (dark = low, light = high).
SEQUENTIAL = "cividis"
#: The colour map of a field whose high values are good (dark = low, light = high).
DIVERGING = "viridis"

# SI unit -> (unit shown, factor) by how the SI value is read; the first entry whose lower
# magnitude the value reaches is taken (a1 ~ 3e-3 m/s reads in mm/s).
_DISPLAY: dict[str, tuple[tuple[float, str, float], ...]] = {
    "m/s": ((1e-1, "m/s", 1.0), (1e-4, "mm/s", 1e3), (0.0, "µm/s", 1e6)),
    "N": ((1e3, "kN", 1e-3), (0.0, "N", 1.0)),
    "rad/s": ((0.0, "rpm", 30.0 / math.pi),),
    "N m": ((1e3, "kN·m", 1e-3), (0.0, "N·m", 1.0)),
    "N*m": ((1e3, "kN·m", 1e-3), (0.0, "N·m", 1.0)),
    "m": ((1e-1, "m", 1.0), (0.0, "mm", 1e3)),
    "s": ((0.0, "s", 1.0),),
    "kg m^2": ((0.0, "kg·m²", 1.0),),
}


def display_unit(unit: str, magnitude: float | None = None) -> tuple[str, float]:
    """``(unit shown, factor)`` of an SI ``unit``: the shown value is ``factor * value``.

    ``magnitude`` (a typical |value| in SI) picks the prefix where the unit has several
    (m/s: mm/s below 0.1 m/s); N -> kN, rad/s -> rpm, N m -> kN·m. Units without an entry are
    shown as they are (``"1"`` as no unit).
    """
    choices = _DISPLAY.get(unit.strip())
    if choices is None:
        return ("" if unit in ("1", "") else unit), 1.0
    size = abs(magnitude) if magnitude is not None and math.isfinite(magnitude) else None
    for least, shown, factor in choices:
        if size is None or size >= least:
            return shown, factor
    least, shown, factor = choices[-1]
    return shown, factor


def display_quantity(value: float, unit: str, magnitude: float | None = None) -> tuple[float, str]:
    """``(value shown, unit shown)`` of an SI value (see `display_unit`)."""
    shown, factor = display_unit(unit, value if magnitude is None else magnitude)
    return value * factor, shown


def format_quantity(
    value: float, unit: str, *, digits: int = 4, magnitude: float | None = None
) -> str:
    """An SI value as a user reads it: ``format_quantity(0.003429, "m/s") == "3.429 mm/s"``."""
    shown, u = display_quantity(float(value), unit, magnitude)
    text = f"{shown:.{digits}g}"
    return f"{text} {u}" if u else text


def format_percent(p: float) -> str:
    """A probability as a percentage a reader takes in at a glance: ``0.0123 -> "1.2 %"``,
    below 0.01 % ``"< 0.01 %"``, zero ``"0 %"``."""
    if p == 0.0:
        return "0 %"
    if abs(p) < 1e-4:
        return "< 0.01 %"
    return f"{100 * p:.2g} %"


def axis_label(quantity: str, unit: str) -> str:
    """``"quantity [unit]"`` (the quantity alone for a dimensionless one)."""
    return f"{quantity} [{unit}]" if unit and unit != "1" else quantity


def new_figure(
    nrows: int = 1,
    ncols: int = 1,
    *,
    sharex: bool = False,
    sharey: bool = False,
    gridspec_kw: dict[str, Any] | None = None,
    **kwargs: Any,
) -> tuple[Any, Any]:
    """A matplotlib figure on the Agg canvas (no GUI, no pyplot state): ``(fig, axes)``.

    ``axes`` is one Axes for a 1x1 grid, else an ``(nrows, ncols)`` array; every axes cycles
    through `LINE_CYCLE`; ``gridspec_kw`` goes to ``Figure.subplots``, ``kwargs`` to
    ``matplotlib.figure.Figure`` (``figsize``, ...).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    kwargs.setdefault("layout", "constrained")
    fig = Figure(**kwargs)
    FigureCanvasAgg(fig)
    axes = fig.subplots(
        nrows, ncols, squeeze=False, sharex=sharex, sharey=sharey, gridspec_kw=gridspec_kw
    )
    for ax in axes.ravel():
        ax.set_prop_cycle(color=list(LINE_CYCLE))
    return fig, axes if axes.size > 1 else axes[0, 0]


def empty_figure(**kwargs: Any) -> Any:
    """A figure on the Agg canvas without axes (for a layout of its own: ``add_gridspec``)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    kwargs.setdefault("layout", "constrained")
    fig = Figure(**kwargs)
    FigureCanvasAgg(fig)
    return fig


def cycle_colors(n: int) -> list[str]:
    """``n`` line colours of the palette, repeating when ``n`` exceeds it."""
    return [LINE_CYCLE[k % len(LINE_CYCLE)] for k in range(n)]


def ramp(n: int, cmap: str = "viridis", span: Sequence[float] = (0.0, 0.85)) -> list[Any]:
    """``n`` colours along an allowed colour map (an ordered family: variances, factors)."""
    from matplotlib import colormaps

    if cmap not in COLORMAPS:
        raise ValueError(f"colour map {cmap!r} is not one of {sorted(COLORMAPS)}")
    lo, hi = span
    return [colormaps[cmap](lo + (hi - lo) * k / max(1, n - 1)) for k in range(n)]


def save_figure(fig: Any, path: str | os.PathLike[str], dpi: int = 120) -> Path:
    """Write ``fig`` as PNG and return the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    return path


def figure_png(fig: Any, dpi: int = 120) -> bytes:
    """The PNG bytes of ``fig``, the same bytes `save_figure` writes (for a cache of figures)."""
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


#: Names of the quantities of interest on a figure (the QoI's name -> what a user reads).
QUANTITY_NAMES = {
    "bit_speed": "bit speed",
    "stick_duration": "stick-phase duration",
    "stick_slip": "stick-slip (1 = yes)",
    "ssi": "stick-slip index SSI",
    "time_in_band": "time within the band",
}


def quantity_name(qoi: str) -> str:
    """The quantity as a user reads it: ``bit_speed`` -> ``bit speed``."""
    return QUANTITY_NAMES.get(qoi, qoi.replace("_", " "))


def _marginals(input_law: Any) -> list[tuple[str, Any]]:
    """``(name, marginal)`` of a `uqdrill.uq.JointLaw` or a mapping name -> law."""
    if input_law is None:
        return []
    if hasattr(input_law, "marginals") and hasattr(input_law, "names"):
        return [(n, input_law.marginals[n]) for n in input_law.names]
    return list(dict(input_law).items())


def _quantiles(law: Any, u: Any) -> Any:
    import numpy as np

    f = law.ppf if hasattr(law, "ppf") else law.inv
    return np.asarray(f(u), dtype=float).reshape(-1)


def plot_propagated_law(
    law: Any,
    path: str | os.PathLike[str],
    *,
    input_law: Any = None,
    units: Any = None,
    title: str | None = None,
) -> Path:
    """The input law beside the output law it propagates to: one panel per input marginal
    (its PDF), the output's PDF (atoms as stems with their probability) and its CDF, in the
    units a user reads (rad/s -> rpm, m/s -> mm/s; SI ``units`` of the input's parameters).

    ``law`` is a `uqdrill.uq.PropagatedDistribution`; ``input_law`` a `uqdrill.uq.JointLaw`
    (or a mapping name -> law); the title is the law as a user writes it
    (`uqdrill.uq.JointLaw.describe`) unless ``title`` is given.
    """
    import numpy as np

    units = dict(units or {})
    marginals = _marginals(input_law)
    n_in = len(marginals)
    fig, grid = new_figure(1, n_in + 2, figsize=(4.0 * (n_in + 2), 3.9))
    axes = np.atleast_1d(grid).ravel()
    for k, (ax, (name, marginal)) in enumerate(zip(axes[:n_in], marginals, strict=True)):
        u = np.linspace(1e-3, 1 - 1e-3, 400)
        x = np.unique(_quantiles(marginal, u))
        unit = units.get(name, "")
        shown, factor = display_unit(unit, float(np.median(np.abs(x))))
        dens = np.asarray(marginal.pdf(x), dtype=float).reshape(-1) / factor
        colour = cycle_colors(k + 2)[k + 1]  # orange first: the output is blue
        ax.plot(x * factor, dens, color=colour)
        ax.fill_between(x * factor, dens, alpha=0.25, color=colour)
        ax.set_xlabel(axis_label(f"input {name}", shown))
        ax.set_ylabel(axis_label("input PDF", f"1/({shown})" if "/" in shown else f"1/{shown}"))
        ax.set_title("input law (0.1–99.9 % quantiles)", fontsize=9)
    unit, factor = display_unit(law.unit or "", _typical(law))
    out = law.scaled(factor, unit) if factor != 1.0 else law
    name = quantity_name(law.qoi or "quantity")
    ax_pdf, ax_cdf = axes[n_in], axes[n_in + 1]
    edges, density = out.histogram()
    ax_pdf.stairs(
        density, edges, fill=True, alpha=0.5, color=COLORS["blue"], label="continuous part"
    )
    top = float(density.max()) if density.size and density.max() > 0 else 1.0
    for value, prob in out.atoms:
        ax_pdf.vlines(value, 0, top, color=COLORS["vermillion"], lw=1.5)
        ax_pdf.annotate(
            f"atom: P = {prob:.3f}",
            (value, top),
            xytext=(3, -12),
            textcoords="offset points",
            fontsize=8,
            color=COLORS["vermillion"],
        )
    y = out.support
    if y.size:
        pad = 0.02 * (y[-1] - y[0] + 1e-12)
        grid_y = np.linspace(y[0] - pad, y[-1] + pad, 2000)
        ax_cdf.step(grid_y, out.cdf(grid_y), where="post", color=COLORS["blue"])
    ax_pdf.set_xlabel(axis_label(name, unit))
    ax_pdf.set_ylabel(axis_label("PDF of the continuous part", f"1/{unit}" if unit else ""))
    ax_pdf.set_title("output law: density (atoms as stems)", fontsize=9)
    ax_cdf.set_xlabel(axis_label(name, unit))
    ax_cdf.set_ylabel(f"CDF, P({name} ≤ value)")
    ax_cdf.set_ylim(-0.02, 1.02)
    ax_cdf.set_title("output law: CDF (atoms as jumps)", fontsize=9)
    if title is None:
        described = input_law.describe(units) if hasattr(input_law, "describe") else ""
        title = f"{name} under {described}" if described else name
    method = getattr(law, "method", "")
    fig.suptitle(title + (f" (--method {method})" if method else ""), fontsize=10)
    return save_figure(fig, path)


def _typical(law: Any) -> float | None:
    import numpy as np

    y = np.asarray(law.support, dtype=float)
    y = y[np.isfinite(y)]
    return float(np.median(np.abs(y))) if y.size else None
