"""Helpers shared by the study scripts: open a database, figures, numbers on disk."""

from __future__ import annotations

import csv
import json
import math
import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from uqdrill.report._paths import default_database_path

__all__ = [
    "analysis_window",
    "jsonable",
    "new_figure",
    "open_database",
    "save_figure",
    "stick_threshold",
    "write_csv",
    "write_json",
]


def open_database(db: Any = None) -> Any:
    """A sweep reader from ``db``: ``None`` (the shipped database), a path, or a reader.

    Any object with the ``SweepDatabase`` reader interface (``.a1``, ``.t``, ``.channel``,
    ``.derived``, ``.stick_durations``) is returned as it is, e.g.
    :class:`uqdrill.uq.SyntheticSweep`.
    """
    if db is not None and not isinstance(db, (str, os.PathLike)):
        return db
    from uqdrill.sweep import SweepDatabase

    path = Path(db) if db is not None else default_database_path()
    if not path.exists():
        raise FileNotFoundError(
            f"no sweep database at {path}. Pass one with --db, or compute the paper's sweep "
            "with `uqdrill reproduce --recompute` (see data/README.md)"
        )
    return SweepDatabase(path)


def analysis_window(db: Any) -> tuple[float, float]:
    """The window (s) over which a database's derived quantities are computed.

    Read from the database (``derived("window")``), else from the synthetic sweep's
    ``window``, else from its parameters' ``analysis_start``, else the whole time grid.
    """
    try:
        window = np.asarray(db.derived("window"), dtype=float)
        if window.size:
            return float(window[0, 0]), float(window[0, 1])
    except (KeyError, ValueError):
        pass
    if getattr(db, "window", None) is not None:
        return float(db.window[0]), float(db.window[1])
    t = np.asarray(db.t, dtype=float)
    params = getattr(db, "params", None)
    if params is not None:
        return float(params.analysis.analysis_start), float(t[-1])
    return float(t[0]), float(t[-1])


def stick_threshold(db: Any) -> float:
    """The stick threshold (rad/s) of a database's derived quantities."""
    try:
        values = np.asarray(db.derived("stick_threshold"), dtype=float)
        if values.size:
            return float(values[0])
    except (KeyError, ValueError):
        pass
    if getattr(db, "stick_threshold", None) is not None:
        return float(db.stick_threshold)
    params = getattr(db, "params", None)
    if params is not None:
        return float(params.analysis.stick_threshold)
    from uqdrill.params import AnalysisParams

    return float(AnalysisParams().stick_threshold)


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


def jsonable(obj: Any) -> Any:
    """``obj`` with numpy scalars/arrays, paths and tuples turned into JSON types (NaN -> None)."""
    if isinstance(obj, Mapping):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.generic):
        return jsonable(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, os.PathLike):
        return str(obj)
    return obj


def write_json(data: Mapping[str, Any], path: str | os.PathLike[str]) -> Path:
    """Write ``data`` as indented JSON (see :func:`jsonable`)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(jsonable(data), indent=2) + "\n")
    return path


def write_bit_speed_cdfs(
    path: str | os.PathLike[str], columns: Sequence[str], laws: Iterable[Any]
) -> Path:
    """The pooled bit-speed CDFs of several output laws on 0:1:300 rpm, one column each
    (``laws``: objects with a ``bit_speed_rpm`` law, in the order of ``columns``)."""
    grid = np.linspace(0.0, 300.0, 301)
    cdfs = [law.bit_speed_rpm.cdf(grid).tolist() for law in laws]
    return write_csv(path, ["bit_speed_rpm", *columns], zip(grid.tolist(), *cdfs, strict=True))


def write_csv(
    path: str | os.PathLike[str], header: Sequence[str], rows: Iterable[Sequence[Any]]
) -> Path:
    """Write a CSV table with a header row."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(header)
        for row in rows:
            writer.writerow([f"{v:.6g}" if isinstance(v, float) else v for v in row])
    return path
