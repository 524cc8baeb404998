"""The format-1 writer of uqdrill 0.1 (written in place, ``a1`` as the commit record), kept
verbatim to make version-1 files for the compatibility tests; `write_v1` drives it."""

from __future__ import annotations

import datetime as _dt
import json
from collections.abc import Mapping
from typing import Any

import h5py
import numpy as np

from uqdrill.sweep._errors import SweepError

FORMAT = "uqdrill-sweep"
FORMAT_VERSION = 1

_STR = h5py.string_dtype()  # variable length: only ``/history``, written before any sample
#: Per-sample text is fixed-length UTF-8 (longer text is cut): no global-heap objects that a
#: writer killed inside a sample could leave dangling.
MESSAGE_BYTES = 512
ERROR_TYPE_BYTES = 64
_MESSAGE = h5py.string_dtype("utf-8", MESSAGE_BYTES)
_ERROR_TYPE = h5py.string_dtype("utf-8", ERROR_TYPE_BYTES)

#: ``/samples`` datasets other than ``a1``: name -> (dtype, units)
SAMPLE_FIELDS: dict[str, tuple[Any, str]] = {
    "seq": (np.int64, "1"),
    "finished_at": (np.float64, "s since 1970-01-01 UTC"),
    "status": (np.int32, "1"),
    "message": (_MESSAGE, ""),
    "n_steps": (np.int64, "1"),
    "n_rejected": (np.int64, "1"),
    "n_newton": (np.int64, "1"),
    "n_jacobian": (np.int64, "1"),
    "wall_time": (np.float64, "s"),
    "max_penetration": (np.float64, "m"),
}

#: ``/derived`` datasets: name -> (dtype, units)
DERIVED_FIELDS: dict[str, tuple[Any, str]] = {
    "ssi": (np.float64, "1"),
    "stick_fraction": (np.float64, "1"),
    "stick_slip": (np.bool_, "1"),
    "n_stick_phases": (np.int64, "1"),
    "mean_stick_duration": (np.float64, "s"),
    "stick_threshold": (np.float64, "rad/s"),
    "window": (np.float64, "s"),
}

#: ``/failures`` datasets other than ``a1``: name -> (dtype, units)
FAILURE_FIELDS: dict[str, tuple[Any, str]] = {
    "seq": (np.int64, "1"),
    "finished_at": (np.float64, "s since 1970-01-01 UTC"),
    "error_type": (_ERROR_TYPE, ""),
    "message": (_MESSAGE, ""),
    "wall_time": (np.float64, "s"),
}

_STICK_FLAT = {
    "starts": (np.float64, "s"),
    "durations": (np.float64, "s"),
    "censored": (np.bool_, "1"),
}

_CHUNK_1D = 1024
_CHUNK_TEXT = 32
_INIT_OBJECTS = ("history", "failures")
_DATA_OBJECTS = ("t", "monitor_depths", "samples", "derived", "stick", "channels")
_COMPRESSION = {"compression": "gzip", "compression_opts": 4, "shuffle": True}


#: Per-sample fields of ``/samples`` copied from the solver result (besides ``a1``, ``seq``
#: and ``finished_at``, which the writer sets).
SAMPLE_RESULT_FIELDS = (
    "status",
    "message",
    "n_steps",
    "n_rejected",
    "n_newton",
    "n_jacobian",
    "wall_time",
    "max_penetration",
)


def _resizable(
    group: h5py.Group,
    name: str,
    dtype: Any,
    units: str,
    row_shape: tuple[int, ...] = (),
    **kwargs: Any,
) -> h5py.Dataset:
    rows = _CHUNK_1D if np.dtype(dtype).itemsize <= 8 else _CHUNK_TEXT
    chunks = kwargs.pop("chunks", (rows, *row_shape))
    ds = group.create_dataset(
        name,
        shape=(0, *row_shape),
        maxshape=(None, *row_shape),
        dtype=dtype,
        chunks=chunks,
        **kwargs,
    )
    ds.attrs["units"] = units
    return ds


def _put(ds: h5py.Dataset, row: int, value: Any) -> None:
    ds.resize(row + 1, axis=0)
    if isinstance(value, str) and ds.dtype.kind == "S":
        value = _utf8_prefix(value, ds.dtype.itemsize)
    ds[row] = value


def _utf8_prefix(text: str, n_bytes: int) -> bytes:
    """``text`` encoded as UTF-8 and cut to at most ``n_bytes`` on a character boundary."""
    return text.encode()[:n_bytes].decode(errors="ignore").encode()


def now_iso() -> str:
    """Current UTC time, ISO 8601 to the second."""
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")


# --- file identity -----------------------------------------------------------------------------


def is_initialised(f: h5py.File) -> bool:
    """Whether ``f`` already holds a sweep database (of any parameters)."""
    return "format" in f.attrs


def initialise(
    f: h5py.File,
    *,
    params_toml: str,
    params_hash: str,
    command: str,
    uqdrill_version: str,
    solver_build: str,
) -> None:
    """Write the file attributes and the empty logs of a new database (``format`` last)."""
    for name in _INIT_OBJECTS:  # left by a writer killed while initialising
        if name in f:
            del f[name]
    _resizable(f, "history", _STR, "", chunks=(64,))
    failures = f.create_group("failures")
    _resizable(failures, "a1", np.float64, "m/s")
    for name, (dtype, units) in FAILURE_FIELDS.items():
        _resizable(failures, name, dtype, units)
    f.attrs["format_version"] = FORMAT_VERSION
    f.attrs["params_toml"] = params_toml
    f.attrs["params_hash"] = params_hash
    f.attrs["uqdrill_version"] = uqdrill_version
    f.attrs["solver_build"] = solver_build
    f.attrs["created"] = now_iso()
    f.attrs["command"] = command
    f.attrs["format"] = FORMAT


def is_blank(f: h5py.File) -> bool:
    """Whether ``f`` is empty, or holds only what an interrupted `initialise` leaves."""
    return set(f) <= set(_INIT_OBJECTS) and "format" not in f.attrs


def check_format(f: h5py.File, path: str) -> None:
    """Raise `SweepError` unless ``f`` is a sweep database this version can extend."""
    if f.attrs.get("format") != FORMAT:
        raise SweepError(
            f"{path} is not a uqdrill sweep database (no format={FORMAT!r} attribute); "
            "choose another output path"
        )
    version = int(f.attrs["format_version"])
    if version != FORMAT_VERSION:
        raise SweepError(
            f"{path} has sweep format version {version}, this uqdrill writes version "
            f"{FORMAT_VERSION}; write to a new path"
        )


def append_history(f: h5py.File, entry: Mapping[str, Any]) -> None:
    """Append one run's provenance to ``/history``."""
    _put(f["history"], f["history"].shape[0], json.dumps(dict(entry), sort_keys=True))


def has_data(f: h5py.File) -> bool:
    """Whether the per-sample data datasets exist (created with the first success)."""
    return bool(f.attrs.get("data_created", False))


def create_data(f: h5py.File, sample: Any, channel_dtype: Any = np.float64) -> None:
    """Create the time grid and all per-sample datasets, shaped after ``sample``; channels are
    stored as ``channel_dtype`` (float64, or float32 to halve the file)."""
    for name in _DATA_OBJECTS:  # left by a writer killed while creating them
        if name in f:
            del f[name]
    f.create_dataset("t", data=sample.t).attrs["units"] = "s"
    f.create_dataset("monitor_depths", data=sample.monitor_depths).attrs["units"] = "m"
    samples = f.create_group("samples")
    _resizable(samples, "a1", np.float64, "m/s")
    for name, (dtype, units) in SAMPLE_FIELDS.items():
        _resizable(samples, name, dtype, units)
    derived = f.create_group("derived")
    for name, (dtype, units) in DERIVED_FIELDS.items():
        row_shape = (2,) if name == "window" else ()
        _resizable(derived, name, dtype, units, row_shape)
    stick = f.create_group("stick")
    _resizable(stick, "offset", np.int64, "1")
    for name, (dtype, units) in _STICK_FLAT.items():
        _resizable(stick, name, dtype, units)
    channels = f.create_group("channels")
    info = _channel_info()
    for name, values in sample.channels.items():
        row_shape = values.shape
        ds = _resizable(
            channels,
            name,
            channel_dtype,
            info.get(name, ("", ""))[0],
            row_shape,
            chunks=(1, *row_shape),
            **_COMPRESSION,
        )
        if name in info:
            ds.attrs["description"] = info[name][1]
    f.attrs["data_created"] = True


def _channel_info() -> dict[str, tuple[str, str]]:
    try:
        from uqdrill.simulation import CHANNELS
    except ImportError:
        return {}
    return {name: (str(unit), str(text)) for name, (unit, text) in CHANNELS.items()}


def _check_compatible(f: h5py.File, sample: Any) -> None:
    t = f["t"][:]
    if t.shape != sample.t.shape or not np.allclose(t, sample.t, rtol=1e-12, atol=0.0):
        raise SweepError(
            f"sample a1={sample.a1!r} is on a different time grid ({sample.t.size} points, "
            f"t_end={sample.t[-1] if sample.t.size else None}) from the database ({t.size} "
            f"points, t_end={t[-1] if t.size else None}); write to a new path"
        )
    channels = f["channels"]
    if set(channels) != set(sample.channels):
        raise SweepError(
            f"sample a1={sample.a1!r} has channels {sorted(sample.channels)}, the database "
            f"has {sorted(channels)}"
        )
    for name, values in sample.channels.items():
        if channels[name].shape[1:] != values.shape:
            raise SweepError(
                f"channel {name!r} of sample a1={sample.a1!r} has shape {values.shape}, the "
                f"database stores {channels[name].shape[1:]}"
            )


def append_sample(f: h5py.File, sample: Any, seq: int, channel_dtype: Any = np.float64) -> None:
    """Append one successful sample (the caller flushes); ``channel_dtype`` is used when the
    sample is the file's first (see `create_data`)."""
    if not has_data(f):
        create_data(f, sample, channel_dtype)
    else:
        _check_compatible(f, sample)
    samples, derived, stick = f["samples"], f["derived"], f["stick"]
    row = samples["a1"].shape[0]
    for name, values in sample.channels.items():
        _put(f["channels"][name], row, values)
    _put(samples["seq"], row, seq)
    _put(samples["finished_at"], row, sample.finished_at)
    for name in SAMPLE_RESULT_FIELDS:
        _put(samples[name], row, getattr(sample, name))
    k = sample.stick_durations.size
    _put(derived["ssi"], row, sample.ssi)
    _put(derived["stick_fraction"], row, sample.stick_fraction)
    _put(derived["stick_slip"], row, sample.stick_slip)
    _put(derived["n_stick_phases"], row, k)
    _put(derived["mean_stick_duration"], row, sample.mean_stick_duration)
    _put(derived["stick_threshold"], row, sample.stick_threshold)
    _put(derived["window"], row, sample.window)
    start = stick["durations"].shape[0]
    for name, values in (
        ("starts", sample.stick_starts),
        ("durations", sample.stick_durations),
        ("censored", sample.stick_censored),
    ):
        stick[name].resize(start + k, axis=0)
        stick[name][start:] = values
    _put(stick["offset"], row, start)
    _put(samples["a1"], row, sample.a1)  # the commit record, last


def append_failure(f: h5py.File, failure: Any, seq: int) -> None:
    """Append one failed sample to the failure log (the caller flushes)."""
    failures = f["failures"]
    row = failures["a1"].shape[0]
    _put(failures["seq"], row, seq)
    _put(failures["finished_at"], row, failure.finished_at)
    _put(failures["error_type"], row, failure.error_type)
    _put(failures["message"], row, failure.message)
    _put(failures["wall_time"], row, failure.wall_time)
    _put(failures["a1"], row, failure.a1)  # the commit record, last


def write_v1(path, params, results, failures=(), channel_dtype=np.float64, command=""):
    """A version-1 database of stand-in ``results`` (``(a1, ResultLike)``) and ``failures``
    (``(a1, message)``), written by the 0.1 writer."""
    from uqdrill.params import params_hash, to_toml_string
    from uqdrill.sweep._sample import Failure, to_sample

    with h5py.File(path, "a", libver="earliest") as f:
        initialise(
            f,
            params_toml=to_toml_string(params),
            params_hash=params_hash(params),
            command=command,
            uqdrill_version="0.1.0",
            solver_build="stand-in",
        )
        append_history(f, {"time": now_iso(), "command": command, "n_requested": len(results)})
        seq = 0
        for a1, result in results:
            append_sample(f, to_sample(result, a1), seq, channel_dtype)
            seq += 1
        for a1, message in failures:
            append_failure(
                f,
                Failure(
                    point=(a1,), a1=a1, error_type="SimulationError", message=message, wall_time=0.1
                ),
                seq,
            )
            seq += 1
