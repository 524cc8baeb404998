"""Helpers shared by the studies: open a database, read its analysis settings, write CDFs."""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar, overload

import numpy as np

from uqdrill._data import default_database_path
from uqdrill._io import write_csv
from uqdrill._types import FullSweepReader, SweepReader

__all__ = [
    "DatabaseArg",
    "analysis_window",
    "open_database",
    "stick_threshold",
    "write_bit_speed_cdfs",
]

if TYPE_CHECKING:
    from uqdrill.sweep import SweepDatabase

#: What a study takes as its database: a reader, a path, or None (the shipped database).
DatabaseArg = FullSweepReader | str | os.PathLike[str] | None
_Reader = TypeVar("_Reader", bound=FullSweepReader)


@overload
def open_database(db: str | os.PathLike[str] | None = None) -> SweepDatabase: ...
@overload
def open_database(db: _Reader) -> _Reader: ...
def open_database(db: DatabaseArg = None) -> FullSweepReader:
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


def analysis_window(db: SweepReader) -> tuple[float, float]:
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
    own = getattr(db, "window", None)  # optional: the synthetic sweep's
    if own is not None:
        return float(own[0]), float(own[1])
    t = np.asarray(db.t, dtype=float)
    params = getattr(db, "params", None)
    if params is not None:
        return float(params.analysis.analysis_start), float(t[-1])
    return float(t[0]), float(t[-1])


def stick_threshold(db: SweepReader) -> float:
    """The stick threshold (rad/s) of a database's derived quantities."""
    try:
        values = np.asarray(db.derived("stick_threshold"), dtype=float)
        if values.size:
            return float(values[0])
    except (KeyError, ValueError):
        pass
    own = getattr(db, "stick_threshold", None)  # optional: the synthetic sweep's
    if own is not None:
        return float(own)

    params = getattr(db, "params", None)
    if params is not None:
        return float(params.analysis.stick_threshold)
    from uqdrill.params import AnalysisParams

    return float(AnalysisParams().stick_threshold)


def write_bit_speed_cdfs(
    path: str | os.PathLike[str], columns: Sequence[str], laws: Iterable[Any]
) -> Path:
    """The pooled bit-speed CDFs of several output laws on 0:1:300 rpm, one column each
    (``laws``: objects with a ``bit_speed_rpm`` law, in the order of ``columns``)."""
    grid = np.linspace(0.0, 300.0, 301)
    cdfs = [law.bit_speed_rpm.cdf(grid).tolist() for law in laws]
    return write_csv(path, ["bit_speed_rpm", *columns], zip(grid.tolist(), *cdfs, strict=True))
