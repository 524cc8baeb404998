"""Surface records: read a rig's top-drive speed and torque, check them, resample them.

A record is a time series of the top-drive speed and torque, as a CSV file whose header names
the columns ``time``, ``top_speed``, ``top_torque`` with their units in brackets
(``time [s], top_speed [rpm], top_torque [kN m]``), optionally a ``stick_slip`` column (0/1,
from a downhole memory tool); or as an HDF5 file with one-dimensional datasets ``time``,
``top_speed`` and ``top_torque``, each with a ``units`` attribute (``"s"``, ``"rpm"``,
``"kN m"``), optionally a ``stick_slip`` dataset (0/1) or a boolean root attribute
``stick_slip``. Units may instead be given by the caller. Values are converted to
SI (s, rad/s, N m) with pint; unequal sampling and short gaps are handled by linear
interpolation onto a regular grid; long gaps, NaN, too few points, missing columns and units of
the wrong dimension, times out of order or repeated, and files that are not text are refused
with :class:`RecordError`, whose message says what to change.
"""

from __future__ import annotations

import csv
import functools
import math
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from uqdrill._errors import UqdrillError

__all__ = [
    "RECORD_COLUMNS",
    "RecordError",
    "SurfaceRecord",
    "read_record",
    "read_record_csv",
    "read_record_h5",
]

#: Column name -> SI unit of a surface record (pint notation).
RECORD_COLUMNS: Mapping[str, str] = {"time": "s", "top_speed": "rad/s", "top_torque": "N*m"}
#: Fewest samples a record may have after resampling.
MIN_SAMPLES = 32
_HEADER = re.compile(r"^\s*([A-Za-z_][\w]*)\s*(?:\[(.*)\])?\s*$")


class RecordError(UqdrillError, ValueError):
    """A surface record that cannot be used as given (the message says what to change)."""


def _refuse_nan(values: np.ndarray, what: str, kind: str, position: str, offset: int) -> None:
    """Refuse NaN values of a record's column or dataset, naming the first one's position."""
    if np.isnan(values).any():
        first = int(np.flatnonzero(np.isnan(values))[0])
        rows = "rows" if position == "row" else "samples"
        raise RecordError(
            f"{what} has {int(np.isnan(values).sum())} {kind} (the first at {position} "
            f"{first + offset}); remove those {rows} or fill them"
        )


@functools.cache
def _registry() -> Any:
    import pint

    return pint.UnitRegistry()


def to_si(values: NDArray[np.float64], unit: str, column: str) -> NDArray[np.float64]:
    """``values`` in ``unit`` converted to the SI unit of ``column`` (a record column)."""
    target = RECORD_COLUMNS[column]
    return np.asarray(values, dtype=float) * _factor(unit, target, column)


def _factor(unit: str, target: str, column: str) -> float:
    """pint's factor from ``unit`` to ``target``, kept in the user's cache (`uqdrill._cache`,
    by the unit, the target and pint's version): a later record in the same units does not
    import pint (half a second, with the dask it imports)."""
    import uqdrill._cache as _cache

    if not _cache.enabled():
        return _pint_factor(unit, target, column)
    from importlib.metadata import version

    key = {"unit": unit, "target": target, "pint": version("pint")}
    factor: float = _cache.fitted(
        "unit-factor",
        key,
        lambda: _pint_factor(unit, target, column),
        fmt="unit-factor-1",
        check=lambda f: isinstance(f, float),
    )
    return factor


def _pint_factor(unit: str, target: str, column: str) -> float:
    ureg = _registry()
    try:
        q = ureg.Quantity(1.0, unit)
    except Exception as exc:  # pint raises several types (undefined unit, syntax)
        raise RecordError(
            f"column {column!r}: unknown unit {unit!r} ({exc}); give a unit pint reads, "
            f"e.g. {_EXAMPLES[column]}"
        ) from None
    try:
        return float(q.to(target).magnitude)
    except Exception:
        raise RecordError(
            f"column {column!r}: unit {unit!r} is not a unit of {_WHAT[column]} "
            f"(expected something convertible to {target}, e.g. {_EXAMPLES[column]})"
        ) from None


_EXAMPLES = {"time": "'s' or 'min'", "top_speed": "'rpm' or 'rad/s'", "top_torque": "'kN m'"}
_WHAT = {"time": "time", "top_speed": "rotational speed", "top_torque": "torque"}


@dataclass(frozen=True)
class SurfaceRecord:
    """A surface record on a regular time grid, in SI units.

    Attributes
    ----------
    t : ndarray (n,)
        Times (s), equally spaced, ascending.
    top_speed : ndarray (n,)
        Top-drive speed (rad/s).
    top_torque : ndarray (n,)
        Top-drive torque (N m).
    stick_slip : bool or None
        Whether a downhole tool saw stick-slip (a stick phase) in the record; ``None`` if
        unknown.
    source : str
        Where the record came from (file name or a description).
    """

    t: NDArray[np.float64]
    top_speed: NDArray[np.float64]
    top_torque: NDArray[np.float64]
    stick_slip: bool | None = None
    source: str = ""

    @property
    def dt(self) -> float:
        return float(self.t[1] - self.t[0])

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])

    @classmethod
    def from_arrays(
        cls,
        t: ArrayLike,
        top_speed: ArrayLike,
        top_torque: ArrayLike,
        *,
        dt: float | None = None,
        max_gap: float | None = None,
        stick_slip: bool | None = None,
        source: str = "",
    ) -> SurfaceRecord:
        """A record from samples in SI units, checked and resampled onto a regular grid.

        Parameters
        ----------
        t, top_speed, top_torque : array_like (n,)
            Times (s, strictly increasing, unequal spacing allowed), speed (rad/s), torque
            (N m); times out of order or repeated are refused.
        dt : float, optional
            Step of the regular grid (s); default: the median step of ``t``.
        max_gap : float, optional
            Longest gap between samples that is bridged by interpolation (s); default
            ``10 * dt``. A longer gap is refused: cut the record into pieces instead.
        """
        arrays = {}
        for name, values in (("time", t), ("top_speed", top_speed), ("top_torque", top_torque)):
            a = np.asarray(values, dtype=float).ravel()
            bad = ~np.isfinite(a)
            if bad.any():
                first = int(np.flatnonzero(bad)[0])
                raise RecordError(
                    f"column {name!r} has {int(bad.sum())} missing or non-finite values "
                    f"(NaN or inf; the first at row {first + 1}); remove those rows or fill them"
                )
            arrays[name] = a
        n = arrays["time"].size
        if arrays["top_speed"].size != n or arrays["top_torque"].size != n:
            raise RecordError("time, top_speed and top_torque must have the same length")
        if n < MIN_SAMPLES:
            raise RecordError(
                f"the record has {n} samples; at least {MIN_SAMPLES} are needed to estimate "
                "its oscillation (give a longer record)"
            )
        stamps, first_rows, counts = np.unique(
            arrays["time"], return_index=True, return_counts=True
        )
        if np.any(counts > 1):
            k = int(np.argmax(counts > 1))
            raise RecordError(
                f"the record has repeated time stamps (t = {stamps[k]:g} s appears "
                f"{int(counts[k])} times, first at row {int(first_rows[k]) + 1}); keep one row "
                "per time"
            )
        raw_steps = np.diff(arrays["time"])
        if np.any(raw_steps < 0.0):
            k = int(np.flatnonzero(raw_steps < 0.0)[0])
            what = "runs backwards" if np.all(raw_steps < 0.0) else "is out of order"
            raise RecordError(
                f"the record's time {what}: t = {arrays['time'][k + 1]:g} s at row {k + 2} comes "
                f"after t = {arrays['time'][k]:g} s at row {k + 1}; give the rows in increasing "
                "time (a record is not sorted silently: rows out of order usually mean columns "
                "or files mixed up)"
            )
        tt = arrays["time"]
        steps = np.diff(tt)
        step = float(np.median(steps)) if dt is None else float(dt)
        if not (math.isfinite(step) and step > 0.0):
            raise RecordError(f"invalid resampling step dt={dt!r}; give a positive step in s")
        gap_limit = 10.0 * step if max_gap is None else float(max_gap)
        if steps.max() > gap_limit:
            k = int(np.argmax(steps))
            raise RecordError(
                f"the record has a gap of {steps[k]:g} s after t = {tt[k]:g} s, longer than "
                f"max_gap = {gap_limit:g} s; cut the record at the gap or raise max_gap"
            )
        grid = tt[0] + step * np.arange(int(math.floor((tt[-1] - tt[0]) / step + 1e-9)) + 1)
        if grid.size < MIN_SAMPLES:
            raise RecordError(
                f"the record spans {tt[-1] - tt[0]:g} s, {grid.size} steps of {step:g} s; at "
                f"least {MIN_SAMPLES} are needed (give a longer record or a smaller dt)"
            )
        speed = np.interp(grid, tt, arrays["top_speed"])
        torque = np.interp(grid, tt, arrays["top_torque"])
        return cls(grid, speed, torque, stick_slip=stick_slip, source=source)

    def window(self, t0: float | None = None, t1: float | None = None) -> SurfaceRecord:
        """The part of the record with ``t0 <= t <= t1`` (s)."""
        lo = self.t[0] if t0 is None else t0
        hi = self.t[-1] if t1 is None else t1
        keep = (self.t >= lo - 1e-9) & (self.t <= hi + 1e-9)
        if keep.sum() < MIN_SAMPLES:
            raise RecordError(
                f"the window [{lo:g}, {hi:g}] s holds {int(keep.sum())} samples of the record "
                f"(which spans [{self.t[0]:g}, {self.t[-1]:g}] s); at least {MIN_SAMPLES} "
                "are needed"
            )
        return SurfaceRecord(
            self.t[keep], self.top_speed[keep], self.top_torque[keep], self.stick_slip, self.source
        )


def _parse_header(header: list[str]) -> dict[str, tuple[int, str | None]]:
    out: dict[str, tuple[int, str | None]] = {}
    for i, cell in enumerate(header):
        m = _HEADER.match(cell)
        if m is None:
            raise RecordError(
                f"cannot read the header cell {cell!r}; write it as 'name [unit]', e.g. "
                "'top_torque [kN m]'"
            )
        out[m.group(1).lower()] = (i, (m.group(2) or "").strip() or None)
    return out


def _own_names(
    columns: Mapping[str, str] | None, found: list[str], path: Any, kind: str
) -> dict[str, str]:
    """``{record name: the file's own name}`` of ``columns`` (``{"top_speed": "RPM"}``),
    each own name checked against the names ``found`` in the file (lower-case for a CSV
    header)."""
    own = dict(columns or {})
    names = (*RECORD_COLUMNS, "stick_slip")
    for name, given in own.items():
        if name not in names:
            raise RecordError(
                f"a {kind} name given for unknown {kind} {name!r}; the {kind}s are {list(names)}"
            )
        if given not in found:
            raise RecordError(f"{path}: no {kind} {given!r} (given for {name}); it has {found}")
    return own


def _command_line_units(units: Mapping[str, str] | None, kind: str) -> dict[str, str]:
    """The units given on the command line, refusing a name that is not a record column."""
    units = dict(units or {})
    for name in units:
        if name not in RECORD_COLUMNS:
            raise RecordError(
                f"unit given for unknown {kind} {name!r}; the {kind}s are {list(RECORD_COLUMNS)}"
            )
    return units


def _record(
    data: Mapping[str, NDArray[np.float64]],
    flag: bool | None,
    dt: float | None,
    max_gap: float | None,
    path: str | os.PathLike[str],
) -> SurfaceRecord:
    return SurfaceRecord.from_arrays(
        data["time"],
        data["top_speed"],
        data["top_torque"],
        dt=dt,
        max_gap=max_gap,
        stick_slip=flag,
        source=str(path),
    )


def read_record_csv(
    path: str | os.PathLike[str],
    *,
    units: Mapping[str, str] | None = None,
    dt: float | None = None,
    max_gap: float | None = None,
    columns: Mapping[str, str] | None = None,
) -> SurfaceRecord:
    """Read a surface record from a CSV file (see the module docstring for the layout).

    Parameters
    ----------
    path : path
    units : mapping, optional
        Unit of a column (``{"top_torque": "kN m"}``), for a header without units or to
        override them. A column with no unit in either place is refused.
    columns : mapping, optional
        The file's own name of a column (``{"top_speed": "RPM", "top_torque": "TQ"}``), for a
        header that does not use ``time``, ``top_speed``, ``top_torque``.
    dt, max_gap : float, optional
        Resampling step and longest bridged gap (s), see :meth:`SurfaceRecord.from_arrays`.

    Raises
    ------
    RecordError
        Missing columns or units, units of the wrong dimension, text or NaN in the data,
        too few samples, long gaps.
    """
    units = _command_line_units(units, "column")
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = [r for r in csv.reader(fh) if r and not r[0].lstrip().startswith("#")]
    except (UnicodeDecodeError, csv.Error):
        raise RecordError(
            f"{path} is not a text CSV file (it holds bytes that are not UTF-8 text); give a "
            "CSV record with the header 'time [s], top_speed [rpm], top_torque [kN m]', or an "
            "HDF5 record named .h5"
        ) from None
    if not rows:
        raise RecordError(f"{path} is empty; a record needs a header and data rows")
    own = {name: given.lower() for name, given in (columns or {}).items()}  # as the header
    header = _parse_header(rows[0])
    for name, given in _own_names(own, list(header), path, "column").items():
        header[name] = header.pop(given)
    missing = [c for c in RECORD_COLUMNS if c not in header]
    if missing:
        raise RecordError(
            f"{path}: missing column(s) {missing}; the header has {list(header)} and must "
            "name 'time', 'top_speed' and 'top_torque' (with units, e.g. 'top_speed [rpm]')"
        )
    data: dict[str, NDArray[np.float64]] = {}
    body = rows[1:]
    for name in (*RECORD_COLUMNS, "stick_slip"):
        if name not in header:
            continue
        col, header_unit = header[name]
        values = np.full(len(body), np.nan)
        for r, row in enumerate(body):
            cell = row[col].strip() if col < len(row) else ""
            if cell == "":
                continue  # a NaN, refused below with its row
            try:
                values[r] = float(cell)
            except ValueError:
                raise RecordError(
                    f"{path}: row {r + 2}, column {name!r}: {cell!r} is not a number"
                ) from None
        if name == "stick_slip":
            data[name] = values
            continue
        unit = units.get(name, header_unit)
        if unit is None:
            raise RecordError(
                f"{path}: column {name!r} has no unit; write it in the header "
                f"('{name} [{RECORD_COLUMNS[name]}]') or give it on the command line"
            )
        _refuse_nan(values, f"{path}: column {name!r}", "empty or NaN values", "row", 2)
        data[name] = to_si(values, unit, name)
    flag: bool | None = None
    if "stick_slip" in data:
        flag = _stick_flag(data["stick_slip"], f"{path}: column")
    return _record(data, flag, dt, max_gap, path)


def _stick_flag(values: NDArray[np.float64], where: str) -> bool | None:
    seen = values[np.isfinite(values)]
    if seen.size and not np.all(np.isin(seen, (0.0, 1.0))):
        raise RecordError(f"{where}: 'stick_slip' must hold 0 or 1")
    return bool(seen.max() == 1.0) if seen.size else None


def read_record_h5(
    path: str | os.PathLike[str],
    *,
    units: Mapping[str, str] | None = None,
    dt: float | None = None,
    max_gap: float | None = None,
    group: str = "/",
    columns: Mapping[str, str] | None = None,
) -> SurfaceRecord:
    """Read a surface record from an HDF5 file (see the module docstring for the layout).

    Parameters
    ----------
    path : path
    units : mapping, optional
        Unit of a dataset, for one without a ``units`` attribute or to override it.
    dt, max_gap : float, optional
        Resampling step and longest bridged gap (s), see :meth:`SurfaceRecord.from_arrays`.
    group : str
        The group holding the datasets (default the root).
    columns : mapping, optional
        The file's own name of a dataset (``{"top_speed": "RPM"}``).

    Raises
    ------
    RecordError
        Not an HDF5 file, missing datasets or units, units of the wrong dimension, datasets
        that are not one-dimensional numbers, NaN, too few samples, long gaps.
    """
    import h5py

    units = _command_line_units(units, "dataset")
    try:
        fh = h5py.File(path, "r")
    except OSError as exc:
        raise RecordError(f"{path} is not a readable HDF5 file ({exc})") from None
    with fh:
        if group not in fh or not isinstance(fh[group], h5py.Group):
            raise RecordError(f"{path} has no group {group!r}")
        g = fh[group]
        present = [k for k in g if isinstance(g[k], h5py.Dataset)]
        own = _own_names(columns, present, path, "dataset")
        present = [next((n for n, o in own.items() if o == k), k) for k in present]
        missing = [c for c in RECORD_COLUMNS if c not in present]
        if missing:
            raise RecordError(
                f"{path}: missing dataset(s) {missing} in {group!r}; it has {present} and must "
                "hold 'time', 'top_speed' and 'top_torque' (1-D, each with a 'units' attribute, "
                "e.g. units='rpm')"
            )
        data: dict[str, NDArray[np.float64]] = {}
        for name in RECORD_COLUMNS:
            ds = g[own.get(name, name)]
            if ds.ndim != 1:
                raise RecordError(
                    f"{path}: dataset {name!r} has shape {ds.shape}; it must be one-dimensional"
                )
            if ds.dtype.kind not in "fiu":
                raise RecordError(
                    f"{path}: dataset {name!r} holds {ds.dtype}, not numbers; store floats"
                )
            unit = units.get(name)
            if unit is None:
                raw = ds.attrs.get("units")
                if isinstance(raw, bytes):
                    raw = raw.decode()
                unit = str(raw).strip() if raw is not None and str(raw).strip() else None
            if unit is None:
                raise RecordError(
                    f"{path}: dataset {name!r} has no 'units' attribute; set it (e.g. "
                    f"units='{RECORD_COLUMNS[name]}') or give the unit on the command line"
                )
            values = np.asarray(ds[()], dtype=float)
            _refuse_nan(values, f"{path}: dataset {name!r}", "NaN values", "index", 0)
            data[name] = to_si(values, unit, name)
        flag: bool | None = None
        if "stick_slip" in present:
            stick = g[own.get("stick_slip", "stick_slip")][()]
            flag = _stick_flag(np.asarray(stick, dtype=float).ravel(), str(path))
        elif "stick_slip" in g.attrs:
            raw_flag = g.attrs["stick_slip"]
            if not isinstance(raw_flag, bool | np.bool_ | int | np.integer) or int(
                raw_flag
            ) not in (0, 1):
                raise RecordError(f"{path}: attribute 'stick_slip' must be true or false")
            flag = bool(raw_flag)
    return _record(data, flag, dt, max_gap, path)


def read_record(
    path: str | os.PathLike[str],
    *,
    units: Mapping[str, str] | None = None,
    dt: float | None = None,
    max_gap: float | None = None,
    columns: Mapping[str, str] | None = None,
) -> SurfaceRecord:
    """A record from a CSV file or, for ``.h5``/``.hdf5``/``.he5``, an HDF5 file;
    ``columns`` maps ``time``, ``top_speed``, ``top_torque`` (and ``stick_slip``) to the
    file's own names of them."""
    if str(path).lower().endswith((".h5", ".hdf5", ".he5")):
        return read_record_h5(path, units=units, dt=dt, max_gap=max_gap, columns=columns)
    return read_record_csv(path, units=units, dt=dt, max_gap=max_gap, columns=columns)
