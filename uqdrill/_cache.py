"""The cache of fitted surrogates: fitted once per database content, kept in the user's cache.

A fitted surrogate (regime classifier, Gaussian process, PCE, quantile or duration model, with
its cross-validation) is stored once per

- database *content*: `database_identity`, a hash of the sample data (never the path or the
  modification time: the same file under another path hits, an edited one misses);
- what was fitted: the QoI, the method and the settings the caller puts in the key;
- code version: the package version and the caller's fitting rule (``format``).

Entries live in the user's cache folder (`cache_dir`: ``$UQDRILL_CACHE`` if set, ``off``
switches the cache off; else the platform's user cache folder, ``~/.cache/uqdrill`` on Linux),
never beside a database the user may not own. The folder is bounded (`max_bytes`: 4 GiB, or
``$UQDRILL_CACHE_MAX``): after each store the least recently used entries (by modification
time, which a read refreshes) are deleted until the entries fit.

Safe under concurrent use: an entry is written to a temporary file in the same folder and
renamed over the entry (`os.replace`), so a reader sees a whole old entry, a whole new one or
none; two processes fitting the same entry both write a valid one and the last rename wins.
An entry holds a sha256 of its payload, verified before the payload is unpickled: a damaged
entry (truncated, garbled, of another layout, or whose object fails the caller's check) is
refitted with a `CacheWarning`, never trusted. The payload is a pickle of the fitted object;
its Gaussian processes are held as plain arrays (`uqdrill.uq._plaingp.PlainGP`: training
points, ``alpha_``, Cholesky factor, kernel hyper-parameters, evaluated exactly as
scikit-learn does), so reading an entry back imports neither scikit-learn nor the estimators'
state. The checksum protects against damage, not against someone who can write to the user's
own cache folder.

Answers that are deterministic functions of their inputs are kept the same way, "fitted once,
answered many times" (`fitted` for objects, `produced` for the bytes of an output file): a
stability map's fields, figures and netCDF; a calibration's MCMC chain, its figures and
posterior predictive; an advice and its page; pint's factor of a record's unit. Each key
holds a content hash of every input (database content, law, grid, record, settings, an
integer seed) and `source_digest` of the code that computes it; ``uqdrill cache`` lists them.

The content hash of a database file costs a read of its data (about 0.8 s on the shipped
version-1 database); it is itself cached under the file's (path, size, modification time,
inode), a shortcut to the identity, never the identity.
"""

from __future__ import annotations

import hashlib
import json
import os
import pickle
import tempfile
import time
import warnings
from collections.abc import Callable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

__all__ = [
    "CacheInfo",
    "CacheWarning",
    "cache_dir",
    "cache_disabled",
    "cache_info",
    "clear_cache",
    "database_identity",
    "file_content_hash",
    "fitted",
    "max_bytes",
    "produced",
    "source_digest",
    "update_file_hash",
]

T = TypeVar("T")

#: Layout of an entry file (its first line).
MAGIC = b"uqdrill-cache 1\n"
#: Names of the entries and shortcuts this module writes (the only files `clear_cache` deletes).
ENTRY_PREFIX = "fit-"
HASH_PREFIX = "hash-"
#: Files of earlier versions of the cache in the same folder (deleted by `clear_cache` too).
LEGACY_PREFIXES = ("surrogate-",)
_TMP_SUFFIX = ".tmp"
#: Root attributes of a sweep file that are provenance, not content.
_PROVENANCE_ATTRS = frozenset(
    {"created", "command", "data_created", "solver_build", "uqdrill_version"}
)
#: Datasets that are provenance, not content.
_PROVENANCE_DATASETS = frozenset({"history"})
#: Per-sample groups whose rows a version-2 file checksums (``samples/checksum``).
_ROW_GROUPS = ("samples/", "derived/", "channels/", "quantiles/", "stick/")

_switch = {"off": False}
#: Default bound of the cache folder's entries (bytes); ``$UQDRILL_CACHE_MAX`` overrides it.
DEFAULT_MAX_BYTES = 4 * 2**30
_UNITS = {"": 1, "k": 2**10, "m": 2**20, "g": 2**30, "t": 2**40}


class CacheWarning(UserWarning):
    """A cache entry could not be used (damaged, unreadable) or written: the model is refitted."""


def cache_dir() -> Path | None:
    """The folder of the cache: ``$UQDRILL_CACHE`` (``off``: None), else the user cache folder."""
    where = os.environ.get("UQDRILL_CACHE", "")
    if where.lower() == "off":
        return None
    if where:
        return Path(where)
    import platformdirs

    return Path(platformdirs.user_cache_dir("uqdrill", appauthor=False))


def enabled() -> bool:
    """Whether entries are read and written (off under `cache_disabled` or ``off``)."""
    return not _switch["off"] and cache_dir() is not None


@contextmanager
def cache_disabled() -> Iterator[None]:
    """Within the block, fit every surrogate afresh and store nothing (``--no-cache``)."""
    before = _switch["off"]
    _switch["off"] = True
    try:
        yield
    finally:
        _switch["off"] = before


def disable() -> None:
    """Switch the cache off for the rest of the process (the CLI's ``--no-cache``)."""
    _switch["off"] = True


# ------------------------------------------------------------------ database identity


def _update_dataset(h: Any, name: str, ds: Any) -> None:
    import numpy as np

    a = ds[()]
    h.update(f"{name}|{a.dtype.str}|{a.shape}|".encode())
    if a.dtype.kind == "O":
        h.update(repr([v.decode() if isinstance(v, bytes) else v for v in a.ravel()]).encode())
    else:
        h.update(np.ascontiguousarray(a).tobytes())


def file_content_hash(path: str | os.PathLike[str]) -> str:
    """sha256 of a sweep file's content: its non-provenance attributes and datasets.

    In a file whose rows carry checksums (``samples/checksum``, format version 2) the rows
    are represented by their checksums (each a sha256 of the row's every per-sample dataset),
    so only the checksums and the file-level datasets are read; otherwise every dataset is.
    A journal beside the file (a writer's committed rows not yet consolidated) is hashed too.
    """
    import h5py

    h = hashlib.sha256(b"uqdrill-sweep-content 1\n")
    with h5py.File(path, "r") as f:
        for key in sorted(f.attrs):
            if key not in _PROVENANCE_ATTRS:
                h.update(f"@{key}={f.attrs[key]!r}\n".encode())
        names: list[str] = []
        f.visititems(lambda n, o: names.append(n) if isinstance(o, h5py.Dataset) else None)
        checksummed = "samples/checksum" in names
        for name in sorted(names):
            if name in _PROVENANCE_DATASETS:
                continue
            per_row = name.startswith(_ROW_GROUPS) and name != "quantiles/levels"
            if checksummed and per_row and name != "samples/checksum":
                continue
            if checksummed and name.startswith("failures/") and name != "failures/checksum":
                continue
            _update_dataset(h, name, f[name])
    journal = Path(str(path) + ".journal")
    if journal.is_dir():  # the store's journal: a folder of committed rows and headers
        h.update(b"journal\n")
        for entry in sorted(journal.iterdir()):
            if entry.name.startswith(".") or not entry.is_file():
                continue  # a killed writer's temporary file is not a committed row
            h.update(f"{entry.name}\n".encode())
            update_file_hash(h, entry)
    elif journal.exists():
        h.update(b"journal\n")
        update_file_hash(h, journal)
    return h.hexdigest()


def update_file_hash(h: Any, path: Path) -> None:
    """Feed the bytes of the file at ``path`` to the hash ``h``, a block at a time."""
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)


def _stat_key(path: Path) -> str | None:
    try:
        st = os.stat(path)
    except OSError:
        return None
    journal = Path(str(path) + ".journal")
    js = os.stat(journal) if journal.exists() else None
    parts = (
        str(path.resolve()),
        st.st_size,
        st.st_mtime_ns,
        st.st_ino,
        st.st_dev,
        None if js is None else (js.st_size, js.st_mtime_ns, js.st_ino),
    )
    return hashlib.sha256(repr(parts).encode()).hexdigest()[:32]


def database_identity(db: Any) -> str | None:
    """The content hash of a file-backed database (`file_content_hash`), or None.

    None for a reader without a file (``path``), or one that left out or replaced damaged
    rows (``recovered``): the file's checksums do not then describe the samples it serves.
    The hash is taken from the shortcut file of the path's (size, mtime, inode) when there is
    one, and written there when the cache is on.
    """
    path = getattr(db, "path", None)
    if path is None or tuple(getattr(db, "recovered", ())):
        return None
    path = Path(path)
    stat = _stat_key(path)
    if stat is None:
        return None
    root = cache_dir() if enabled() else None
    shortcut = None if root is None else root / f"{HASH_PREFIX}{stat}.json"
    if shortcut is not None:
        try:
            data = json.loads(shortcut.read_text())
            value = data.get("content")
            if isinstance(value, str) and len(value) == 64:
                return value
        except (OSError, ValueError, AttributeError):
            pass
    try:
        value = file_content_hash(path)
    except OSError:
        return None
    if shortcut is not None:
        record = {"path": str(path), "content": value, "written": time.time()}
        _atomic_write(shortcut, json.dumps(record).encode())
    return value


def max_bytes() -> int:
    """The bound of the entries' total size: ``$UQDRILL_CACHE_MAX`` (bytes, or with a binary
    suffix: ``500M``, ``2G``, ``2GiB``), else `DEFAULT_MAX_BYTES`. A value that is not a size
    warns and leaves the default."""
    text = os.environ.get("UQDRILL_CACHE_MAX", "").strip()
    if not text:
        return DEFAULT_MAX_BYTES
    t = text.lower().removesuffix("b").removesuffix("i")
    number, unit = (t[:-1], t[-1]) if t and t[-1] in "kmgt" else (t, "")
    try:
        value = float(number) * _UNITS[unit]
    except ValueError:
        value = -1.0
    if not value > 0 or value != value or value == float("inf"):
        warnings.warn(
            f"UQDRILL_CACHE_MAX={text!r} is not a size (write e.g. 500M or 2G); the cache is "
            f"bounded by {DEFAULT_MAX_BYTES // 2**30} GiB",
            CacheWarning,
            stacklevel=3,
        )
        return DEFAULT_MAX_BYTES
    return int(value)


def _trim(root: Path, keep: Path) -> int:
    """Delete the least recently used entries until the entries' total is within
    `max_bytes` (``keep``, the one just written, stays); the number deleted. An entry's
    modification time is its last use: `load` touches what it reads."""
    limit = max_bytes()
    entries = []
    for p in root.iterdir():
        if p.name.startswith(ENTRY_PREFIX) and not p.name.endswith(_TMP_SUFFIX):
            try:
                st = p.stat()
            except OSError:
                continue  # deleted by another process meanwhile
            entries.append((st.st_mtime_ns, st.st_size, p))
    total = sum(size for _, size, _ in entries)
    deleted = 0
    for _, size, p in sorted(entries, key=lambda e: (e[0], e[2].name)):
        if total <= limit:
            break
        if p == keep:
            continue
        p.unlink(missing_ok=True)
        total -= size
        deleted += 1
    return deleted


# ------------------------------------------------------------------ entries


def _digest(kind: str, key: Mapping[str, Any], fmt: str) -> str:
    from uqdrill._version import __version__

    text = json.dumps(
        {"kind": kind, "key": key, "format": fmt, "version": __version__},
        sort_keys=True,
        default=repr,
    )
    return hashlib.sha256(text.encode()).hexdigest()[:40]


def _atomic_write(path: Path, data: bytes) -> bool:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.name + ".", suffix=_TMP_SUFFIX)
        try:
            with os.fdopen(fd, "wb") as fh:
                fh.write(data)
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
    except OSError as exc:
        warnings.warn(
            f"cannot write the cache entry {path} ({exc}); the result is not kept",
            CacheWarning,
            stacklevel=3,
        )
        return False
    return True


def _encode(obj: Any, meta: Mapping[str, Any]) -> bytes:
    payload = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    head = json.dumps(dict(meta), default=repr).encode()
    return b"".join(
        [MAGIC, hashlib.sha256(payload).hexdigest().encode(), b"\n", head, b"\n", payload]
    )


class _Damaged(Exception):
    pass


def _decode(data: bytes) -> tuple[dict[str, Any], Any]:
    if not data.startswith(MAGIC):
        raise _Damaged("not a cache entry of this layout")
    rest = data[len(MAGIC) :]
    parts = rest.split(b"\n", 2)
    if len(parts) != 3:
        raise _Damaged("truncated")
    checksum, head, payload = parts
    if hashlib.sha256(payload).hexdigest().encode() != checksum:
        raise _Damaged("its checksum does not match (truncated or garbled)")
    try:
        meta = json.loads(head)
        obj = pickle.loads(payload)
    except Exception as exc:  # a verified payload that still fails: a class that changed
        raise _Damaged(f"cannot be read back ({type(exc).__name__}: {exc})") from None
    return meta, obj


def _entry_path(kind: str, key: Mapping[str, Any], fmt: str) -> Path | None:
    root = cache_dir()
    if root is None:
        return None
    return root / f"{ENTRY_PREFIX}{kind}-{_digest(kind, key, fmt)}.pkl"


def load(
    kind: str, key: Mapping[str, Any], fmt: str, check: Callable[[Any], bool] | None = None
) -> Any:
    """The stored object of ``(kind, key, fmt)``, or None (missing, damaged, cache off)."""
    if not enabled():
        return None
    path = _entry_path(kind, key, fmt)
    if path is None:
        return None
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        return None
    except OSError as exc:
        warnings.warn(f"cannot read the cache entry {path} ({exc}); refitting", CacheWarning, 3)
        return None
    try:
        _, obj = _decode(data)
        if check is not None and not check(obj):
            raise _Damaged("it does not hold the model asked for")
    except _Damaged as exc:
        warnings.warn(
            f"the cache entry {path} is damaged ({exc}); refitting it", CacheWarning, stacklevel=3
        )
        path.unlink(missing_ok=True)
        return None
    try:
        os.utime(path)  # its last use, for the bound (`_trim`: least recently used first)
    except OSError:
        pass  # read-only or deleted meanwhile: the entry was still read whole
    return obj


def store(kind: str, key: Mapping[str, Any], fmt: str, obj: Any) -> bool:
    """Store ``obj`` as the entry of ``(kind, key, fmt)`` (atomically); False if not kept."""
    if not enabled():
        return False
    path = _entry_path(kind, key, fmt)
    if path is None:
        return False
    meta = {"kind": kind, "key": dict(key), "format": fmt, "written": time.time()}
    try:
        data = _encode(obj, meta)
    except (pickle.PicklingError, TypeError, AttributeError) as exc:
        warnings.warn(f"cannot store a {kind} in the cache ({exc})", CacheWarning, stacklevel=2)
        return False
    if len(data) > max_bytes():
        return False  # larger than the whole cache may be: not kept
    if not _atomic_write(path, data):
        return False
    try:
        _trim(path.parent, path)
    except OSError:
        pass  # the folder cannot be listed: the bound is applied at the next store
    return True


def fitted(
    kind: str,
    key: Mapping[str, Any] | None,
    fit: Callable[[], T],
    *,
    fmt: str,
    check: Callable[[Any], bool] | None = None,
) -> T:
    """The object of ``(kind, key, fmt)`` from the cache, else ``fit()``, stored.

    ``key`` holds the database's `database_identity` and whatever else selects the fit (QoI,
    method, settings), JSON-able or with a deterministic ``repr``; None (a database without
    content identity) fits without the cache. ``check(obj)`` says whether a read-back object
    is the model asked for (its type and shapes); one that is not is refitted.
    """
    if key is None or not enabled():
        return fit()
    obj = load(kind, key, fmt, check)
    if obj is not None:
        return obj
    obj = fit()
    store(kind, key, fmt, obj)
    return obj


def produced(
    kind: str, key: Mapping[str, Any] | None, make: Callable[[], bytes], *, fmt: str
) -> bytes:
    """The bytes of an output file (a figure, a dataset) of ``(kind, key, fmt)`` from the
    cache, else ``make()``, stored: a deterministic output of the same inputs is produced once.
    ``key`` must hold every input of it (a result's content key, the options, `source_digest`
    of the code that draws it); None produces it without the cache."""
    out = fitted(kind, key, make, fmt=fmt, check=lambda b: isinstance(b, bytes))
    return out


def source_digest(*modules: str) -> str:
    """sha256 (first 16 hex digits) of the source files of the named modules: in a cache key,
    so that an entry computed by other code (an edit without a new version) is recomputed."""
    import sys

    h = hashlib.sha256()
    for name in modules:
        mod = sys.modules.get(name)
        path = getattr(mod, "__file__", None)
        if mod is None:  # not imported: its file, without importing it
            import importlib.util

            spec = importlib.util.find_spec(name)
            path = None if spec is None else spec.origin
        h.update(name.encode() + b"|")
        if path is not None:
            try:
                h.update(Path(path).read_bytes())
            except OSError:
                h.update(b"unreadable")
    return h.hexdigest()[:16]


# ------------------------------------------------------------------ info and clear


@dataclass(frozen=True)
class CacheInfo:
    """What the cache folder holds."""

    folder: Path | None
    entries: int
    bytes: int
    by_kind: dict[str, int]
    hashes: int
    legacy: int


def _ours(p: Path) -> bool:
    name = p.name
    return name.startswith((ENTRY_PREFIX, HASH_PREFIX, *LEGACY_PREFIXES)) and p.is_file()


def cache_info() -> CacheInfo:
    """The folder, the number and total size of its entries, entries per kind."""
    root = cache_dir()
    if root is None or not root.is_dir():
        return CacheInfo(root, 0, 0, {}, 0, 0)
    entries, size, hashes, legacy = 0, 0, 0, 0
    by_kind: dict[str, int] = {}
    for p in root.iterdir():
        if not _ours(p):
            continue
        size += p.stat().st_size
        if p.name.startswith(HASH_PREFIX):
            hashes += 1
        elif p.name.startswith(ENTRY_PREFIX) and not p.name.endswith(_TMP_SUFFIX):
            entries += 1
            kind = p.name[len(ENTRY_PREFIX) :].rsplit("-", 1)[0]
            by_kind[kind] = by_kind.get(kind, 0) + 1
        elif p.name.startswith(LEGACY_PREFIXES):
            legacy += 1
    return CacheInfo(root, entries, size, dict(sorted(by_kind.items())), hashes, legacy)


def clear_cache() -> int:
    """Delete every file of the cache (entries, hash shortcuts, earlier layouts); their count.

    Only files this module names are deleted, so a ``$UQDRILL_CACHE`` shared with other
    files keeps them."""
    root = cache_dir()
    if root is None or not root.is_dir():
        return 0
    n = 0
    for p in root.iterdir():
        if _ours(p):
            p.unlink(missing_ok=True)
            n += 1
    return n
