"""Figures without GUI state: a matplotlib figure on the Agg canvas, and writing it as PNG.

Shared plumbing below every stage (imports nothing of the package); matplotlib is imported on
first use, so that importing a stage does not load it.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

__all__ = ["new_figure", "save_figure"]


def new_figure(
    nrows: int = 1, ncols: int = 1, *, sharex: bool = False, sharey: bool = False, **kwargs: Any
) -> tuple[Any, Any]:
    """A matplotlib figure on the Agg canvas (no GUI, no pyplot state): ``(fig, axes)``.

    ``axes`` is one Axes for a 1x1 grid, else an ``(nrows, ncols)`` array; ``kwargs`` go to
    ``matplotlib.figure.Figure`` (``figsize``, ...).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    kwargs.setdefault("layout", "constrained")
    fig = Figure(**kwargs)
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False, sharex=sharex, sharey=sharey)
    return fig, axes if axes.size > 1 else axes[0, 0]


def save_figure(fig: Any, path: str | os.PathLike[str], dpi: int = 120) -> Path:
    """Write ``fig`` as PNG and return the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    return path
