"""`SweepDatabase`: read a sweep database, samples sorted by ``a1``."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from uqdrill.sweep import _schema
from uqdrill.sweep._a1 import contains
from uqdrill.sweep._errors import SweepError
from uqdrill.sweep._summary import FailedSample

#: Names accepted by `SweepDatabase.derived`.
DERIVED = tuple(_schema.DERIVED_FIELDS)
#: Names accepted by `SweepDatabase.info` (per-sample solver status and cost).
INFO = ("seq", "finished_at", *_schema.SAMPLE_RESULT_FIELDS)


class SweepDatabase:
    """A sweep database opened for reading; successful samples only, ascending ``a1``.

    The file is not held open: metadata, derived quantities and stick phases are read when the
    object is made, channels on each `channel` call. Reading a file that a sweep is still
    writing gives the samples flushed when the object was made.

    Parameters
    ----------
    path
        The HDF5 file written by `run_sweep`.

    Attributes
    ----------
    a1 : ndarray, shape (n,)
        Sampled ``a1``, m/s, ascending.
    t : ndarray, shape (n_t,)
        Output time grid, s.
    monitor_depths : ndarray, shape (n_monitor,)
        Depths of the lateral-trajectory monitors, m.
    channels : tuple of str
        Stored channel names.
    attrs : dict
        File attributes (parameter TOML and hash, versions, creation time, command).
    history : list of dict
        Provenance of every run that wrote to the file (time, command, versions), oldest first.
    failed : tuple of FailedSample
        Samples whose latest attempt failed and that have no successful sample, ascending ``a1``.

    Examples
    --------
    >>> db = SweepDatabase("sweep.h5")  # doctest: +SKIP
    >>> db.channel("bit_speed").shape   # doctest: +SKIP
    (201, 1001)
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.path = Path(path)
        with _open_for_reading(self.path) as f:
            _schema.check_format(f, str(self.path))
            self.attrs: dict[str, Any] = {key: _plain(value) for key, value in f.attrs.items()}
            a1 = _schema.successful_a1(f)
            self._n_rows = a1.size
            self._order = np.argsort(a1, kind="stable")
            self.a1 = _readonly(a1[self._order])
            if _schema.has_data(f):
                self.t = _readonly(f["t"][:])
                self.monitor_depths = _readonly(f["monitor_depths"][:])
                self.channels = tuple(sorted(f["channels"]))
                self._derived = {name: self._sorted(f["derived"][name]) for name in DERIVED}
                self._info = {
                    name: self._sorted(f["samples"][name]) for name in INFO if name != "message"
                }
                messages = _schema.read_strings(f["samples/message"])[: a1.size]
                self._messages = [messages[i] for i in self._order]
                self._stick = self._read_stick(f)
            else:
                self.t = _readonly(np.empty(0))
                self.monitor_depths = _readonly(np.empty(0))
                self.channels = ()
                self._derived = {name: np.empty(0) for name in DERIVED}
                self._info = {name: np.empty(0) for name in INFO if name != "message"}
                self._messages = []
                self._stick = {"starts": [], "durations": [], "censored": []}
            self.failed = self._read_failed(f)
            self.history = _schema.read_history(f)

    @staticmethod
    def derived_names() -> tuple[str, ...]:
        """Names accepted by `derived`."""
        return DERIVED

    # --- what the UQ layer uses -----------------------------------------------------------------

    def __len__(self) -> int:
        return int(self.a1.size)

    def __repr__(self) -> str:
        span = f"a1 in [{self.a1[0]:.4e}, {self.a1[-1]:.4e}] m/s" if len(self) else "empty"
        return (
            f"SweepDatabase({str(self.path)!r}: {len(self)} samples, {span}, "
            f"{self.t.size} time points, {len(self.failed)} failed)"
        )

    def channel(self, name: str) -> np.ndarray:
        """One output channel of every sample.

        Returns
        -------
        ndarray, shape (n, n_t), or (n, n_t, n_monitor) for ``lateral_x``, ``lateral_y``
            Rows follow `a1`; SI units (``units`` in the dataset attributes).
        """
        if name not in self.channels:
            raise KeyError(
                f"no channel {name!r} in {self.path}; stored: {', '.join(self.channels)}"
            )
        with _open_for_reading(self.path) as f:
            return self._sorted(f["channels"][name])

    def derived(self, name: str) -> np.ndarray:
        """A per-sample derived quantity, shape (n,) following `a1`.

        ``ssi``, ``stick_fraction``, ``stick_slip`` (bool), ``n_stick_phases``,
        ``mean_stick_duration`` (s, NaN without stick phases), ``stick_threshold`` (rad/s), and
        ``window`` (shape (n, 2), s).
        """
        if name not in self._derived:
            raise KeyError(f"no derived quantity {name!r}; choose one of {', '.join(DERIVED)}")
        return self._derived[name]

    def info(self, name: str) -> np.ndarray | list[str]:
        """Per-sample solver status and cost: ``status``, ``message`` (list of str),
        ``n_steps``, ``n_rejected``, ``n_newton``, ``n_jacobian``, ``wall_time`` (s),
        ``max_penetration`` (m), ``seq`` (completion index), ``finished_at`` (Unix time)."""
        if name == "message":
            return list(self._messages)
        if name not in self._info:
            raise KeyError(f"no sample field {name!r}; choose one of {', '.join(INFO)}")
        return self._info[name]

    @property
    def stick_durations(self) -> list[np.ndarray]:
        """Stick-phase durations of each sample, s: a list of n arrays of shape (k_i,)."""
        return self._stick["durations"]

    @property
    def stick_starts(self) -> list[np.ndarray]:
        """Stick-phase start times of each sample, s: a list of n arrays of shape (k_i,)."""
        return self._stick["starts"]

    @property
    def stick_censored(self) -> list[np.ndarray]:
        """Whether each stick phase is cut by a window end: a list of n bool arrays (k_i,)."""
        return self._stick["censored"]

    @property
    def params_toml(self) -> str:
        """The parameter set the sweep was run with, TOML text."""
        return str(self.attrs["params_toml"])

    @property
    def params_hash(self) -> str:
        """sha256 of `params_toml` (`uqdrill.params.params_hash`)."""
        return str(self.attrs["params_hash"])

    @property
    def params(self) -> Any:
        """The parameter set the sweep was run with (`uqdrill.params.DrillStringParams`)."""
        from uqdrill.params import from_toml_string

        return from_toml_string(self.params_toml)

    def to_xarray(self) -> Any:
        """All samples as an ``xarray.Dataset`` with dimensions ``a1``, ``t``, ``monitor``.

        Channels become ``(a1, t)`` / ``(a1, t, monitor)`` variables, derived quantities and
        solver counters ``(a1,)`` variables; the file attributes are the dataset's attributes.
        The ragged stick phases are not included (use `stick_durations`).
        """
        try:
            import xarray as xr
        except ImportError as exc:
            raise ImportError("to_xarray needs xarray: pip install 'uqdrill[xarray]'") from exc
        coords = {
            "a1": ("a1", self.a1, {"units": "m/s"}),
            "t": ("t", self.t, {"units": "s"}),
            "monitor_depth": ("monitor", self.monitor_depths, {"units": "m"}),
        }
        data_vars: dict[str, Any] = {}
        with _open_for_reading(self.path) as f:
            for name in self.channels:
                ds = f["channels"][name]
                dims = ("a1", "t", "monitor")[: ds.ndim]
                data_vars[name] = (dims, self._sorted(ds), _plain_attrs(ds.attrs))
        for name, values in self._derived.items():
            if name == "window":
                data_vars["window_start"] = ("a1", values[:, 0], {"units": "s"})
                data_vars["window_end"] = ("a1", values[:, 1], {"units": "s"})
            else:
                data_vars[name] = ("a1", values, {"units": _schema.DERIVED_FIELDS[name][1]})
        for name, values in self._info.items():
            data_vars[name] = ("a1", values, {"units": _schema.SAMPLE_FIELDS[name][1]})
        return xr.Dataset(data_vars, coords=coords, attrs=dict(self.attrs))

    # --- internals ------------------------------------------------------------------------------

    def _sorted(self, ds: h5py.Dataset) -> np.ndarray:
        return _readonly(ds[: self._n_rows][self._order])

    def _read_stick(self, f: h5py.File) -> dict[str, list[np.ndarray]]:
        offsets = f["stick/offset"][: self._n_rows]
        counts = f["derived/n_stick_phases"][: self._n_rows]
        flat = {name: f["stick"][name][:] for name in ("starts", "durations", "censored")}
        return {
            name: [
                _readonly(values[offsets[i] : offsets[i] + counts[i]].copy()) for i in self._order
            ]
            for name, values in flat.items()
        }

    def _read_failed(self, f: h5py.File) -> tuple[FailedSample, ...]:
        a1, error_type, message = _schema.failure_log(f)
        done = self.a1
        latest: dict[float, FailedSample] = {}
        for a, kind, text in zip(a1, error_type, message, strict=True):
            if contains(done, float(a)):
                continue
            latest[float(a)] = FailedSample(float(a), kind, text)
        return tuple(latest[a] for a in sorted(latest))


def _open_for_reading(path: Path) -> h5py.File:
    if not path.exists():
        raise FileNotFoundError(f"no sweep database at {path}")
    try:
        return h5py.File(path, "r", locking=False)  # readable while a sweep writes it
    except OSError as exc:
        raise SweepError(f"cannot open {path} as an HDF5 file: {exc}") from exc


def _readonly(values: np.ndarray) -> np.ndarray:
    values.flags.writeable = False
    return values


def _plain(value: Any) -> Any:
    if isinstance(value, bytes):
        return value.decode()
    if isinstance(value, np.generic):
        return value.item()
    return value


def _plain_attrs(attrs: h5py.AttributeManager) -> dict[str, Any]:
    return {key: _plain(value) for key, value in attrs.items()}
