"""The HDF5 layout of a sweep database, and the helpers that write and read it.

This docstring is the schema's one reference. Everything is readable with plain h5py; rows of
every per-sample dataset are in *completion order* (the order samples finished, over all the runs
that wrote the file), not sorted by ``a1``: sort with ``numpy.argsort(f["samples/a1"][:])``, as
`SweepDatabase` does. Units are SI and stored in each dataset's ``units`` attribute.

File attributes (``/``)
    ``format``          ``"uqdrill-sweep"``
    ``format_version``  ``1``
    ``params_toml``     the full parameter set, canonical TOML text
                        (`uqdrill.params.to_toml_string`)
    ``params_hash``     its sha256 (`uqdrill.params.params_hash`); a writer with another hash is
                        refused (`ParameterMismatchError`)
    ``uqdrill_version`` package version that created the file
    ``solver_build``    the solver's build information (``uqdrill.simulation.build_info()``) or
                        ``"unknown"``
    ``created``         creation time, ISO 8601 UTC
    ``command``         the command line that created the file (``""`` when not given)
    ``data_created``    True once the datasets below exist (written after them)

Provenance of every run
    ``/history``        ``(r,)`` str, one JSON object per run that wrote to the file: ``time``,
                        ``command``, ``uqdrill_version``, ``solver_build``, ``n_requested``,
                        ``n_todo``

Time grid and monitor depths (created with the first successful sample)
    ``/t``                  ``(n_t,)`` float64, s; every sample is on this grid
    ``/monitor_depths``     ``(n_monitor,)`` float64, m

Successful samples, ``n`` rows (``/samples/a1`` is the commit record: it is written last, so a
row exists only once its ``a1`` does; longer datasets left by a killed writer are truncated)
    ``/samples/a1``          ``(n,)`` float64, m/s
    ``/samples/seq``         ``(n,)`` int64, completion index, shared with ``/failures/seq``
    ``/samples/finished_at`` ``(n,)`` float64, Unix time the sample finished
    ``/samples/status``      ``(n,)`` int32, solver status (always 0: failures are not data)
    ``/samples/message``     ``(n,)`` fixed-length UTF-8 (512 bytes), solver message
    ``/samples/{n_steps, n_rejected, n_newton, n_jacobian}``  ``(n,)`` int64, cost counters
    ``/samples/wall_time``   ``(n,)`` float64, s, solver wall time
    ``/samples/max_penetration`` ``(n,)`` float64, m, largest borehole-wall penetration

Channels (SPEC §3), chunked one sample per chunk, gzip + shuffle
    ``/channels/<name>``  ``(n, n_t)`` float64 (float32 if the sweep asked so) for
                          ``bit_speed``, ``top_speed``, ``bit_angle``, ``top_angle``,
                          ``top_torque``, ``tob``, ``bit_force``, ``rop``, ``bit_z``,
                          ``top_z``, ``wall_contact_force``, ``max_radial_offset`` and the
                          solver's energy channels (every channel of the result is stored);
                          ``(n, n_t, n_monitor)`` for the axis trajectories ``lateral_x``,
                          ``lateral_y``. Attributes ``units``, ``description`` when known.

Derived quantities (from the solver's ``StickStats``)
    ``/derived/ssi``                 ``(n,)`` float64, stick-slip severity (max-min)/(2 mean)
    ``/derived/stick_fraction``      ``(n,)`` float64, time fraction in stick
    ``/derived/stick_slip``          ``(n,)`` bool, at least one stick phase in the window
    ``/derived/n_stick_phases``      ``(n,)`` int64
    ``/derived/mean_stick_duration`` ``(n,)`` float64, s, censored phases included; NaN if none
    ``/derived/stick_threshold``     ``(n,)`` float64, rad/s, the |omega| stick threshold
    ``/derived/window``              ``(n, 2)`` float64, s, analysis window (t0, t1)

Stick phases, a ragged array: sample ``i`` owns the flat rows
``offset[i] : offset[i] + n_stick_phases[i]``
    ``/stick/offset``     ``(n,)`` int64
    ``/stick/starts``     ``(m,)`` float64, s
    ``/stick/durations``  ``(m,)`` float64, s
    ``/stick/censored``   ``(m,)`` bool, the phase is cut by a window end

Failed samples, an append-only log (a later success at the same ``a1`` supersedes an entry;
``/failures/a1`` is the commit record)
    ``/failures/a1``           ``(k,)`` float64, m/s
    ``/failures/seq``          ``(k,)`` int64
    ``/failures/finished_at``  ``(k,)`` float64, Unix time
    ``/failures/error_type``   ``(k,)`` fixed-length UTF-8 (64 bytes), e.g. ``"SimulationError"``
    ``/failures/message``      ``(k,)`` fixed-length UTF-8 (512 bytes, longer messages cut)
    ``/failures/wall_time``    ``(k,)`` float64, s

Durability: every sample is written and ``flush``-ed before the next is taken, so a killed writer
loses at most the sample being written (HDF5 writes are not transactional; the commit-record
order above keeps the half-written one invisible).
"""

from __future__ import annotations

import datetime as _dt
import json
from collections.abc import Mapping
from typing import Any

import h5py
import numpy as np

from uqdrill.sweep._errors import SweepError
from uqdrill.sweep._sample import Failure, Sample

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


def read_history(f: h5py.File) -> list[dict[str, Any]]:
    """The provenance entries of ``/history``, oldest first."""
    return [json.loads(text) for text in read_strings(f["history"])]


# --- writing samples ---------------------------------------------------------------------------


def has_data(f: h5py.File) -> bool:
    """Whether the per-sample data datasets exist (created with the first success)."""
    return bool(f.attrs.get("data_created", False))


def create_data(f: h5py.File, sample: Sample, channel_dtype: Any = np.float64) -> None:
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


def _check_compatible(f: h5py.File, sample: Sample) -> None:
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


def append_sample(f: h5py.File, sample: Sample, seq: int, channel_dtype: Any = np.float64) -> None:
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


def append_failure(f: h5py.File, failure: Failure, seq: int) -> None:
    """Append one failed sample to the failure log (the caller flushes)."""
    failures = f["failures"]
    row = failures["a1"].shape[0]
    _put(failures["seq"], row, seq)
    _put(failures["finished_at"], row, failure.finished_at)
    _put(failures["error_type"], row, failure.error_type)
    _put(failures["message"], row, failure.message)
    _put(failures["wall_time"], row, failure.wall_time)
    _put(failures["a1"], row, failure.a1)  # the commit record, last


def repair(f: h5py.File) -> int:
    """Drop rows a killed writer left half-written; return how many datasets were truncated."""
    truncated = 0

    def cut(ds: h5py.Dataset, n: int) -> None:
        nonlocal truncated
        if ds.shape[0] > n:
            ds.resize(n, axis=0)
            truncated += 1
        elif ds.shape[0] < n:
            raise SweepError(f"{f.filename}: dataset {ds.name} is shorter than its commit record")

    failures = f["failures"]
    k = failures["a1"].shape[0]
    for name in FAILURE_FIELDS:
        cut(failures[name], k)
    if not has_data(f):
        return truncated
    n = f["samples/a1"].shape[0]
    for group in ("samples", "derived", "channels"):
        for ds in f[group].values():
            cut(ds, n)
    stick = f["stick"]
    cut(stick["offset"], n)
    m = int(stick["offset"][n - 1] + f["derived/n_stick_phases"][n - 1]) if n else 0
    for name in _STICK_FLAT:
        cut(stick[name], m)
    return truncated


def next_seq(f: h5py.File) -> int:
    """The completion index the next finished sample gets."""
    last = -1
    for group in ("samples", "failures"):
        if group in f and f[group]["seq"].shape[0]:
            last = max(last, int(np.max(f[group]["seq"][:])))
    return last + 1


# --- reading -----------------------------------------------------------------------------------


def read_strings(ds: h5py.Dataset) -> list[str]:
    """A string dataset as a list of ``str``."""
    return [str(s) for s in ds.asstr()[...]] if ds.shape[0] else []


def successful_a1(f: h5py.File) -> np.ndarray:
    """``a1`` of the successful samples, completion order."""
    return f["samples/a1"][:] if has_data(f) else np.empty(0)


def failure_log(f: h5py.File) -> tuple[np.ndarray, list[str], list[str]]:
    """``(a1, error_type, message)`` of every logged failure, completion order.

    ``failures/a1`` is written last and is the commit record: rows of the other datasets
    beyond its length belong to a failure whose logging was interrupted and are ignored.
    """
    failures = f["failures"]
    a1 = failures["a1"][:]
    n = a1.size
    return (
        a1,
        read_strings(failures["error_type"])[:n],
        read_strings(failures["message"])[:n],
    )
