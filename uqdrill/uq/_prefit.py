"""Shipped pre-fits: the fitted kernels of a database's surrogates, ``<database>.fit.json``.

Most of a first (cold) command's time is the maximum-likelihood fit of its Gaussian processes'
hyperparameters; conditioning a GP on given hyperparameters is one Cholesky factorisation. A
database may ship a *pre-fit* next to it, ``<database>.fit.json`` (written by
``pipelines/prefit.py``): for each surrogate the commands fit, the fitted kernels (every
hyperparameter as the exact float the optimiser left, bounds included). A fit that finds its
entry conditions on those kernels instead of optimising them; as scikit-learn recomputes a
fitted GP's Cholesky factor and weights from its final kernel, the result is the same
surrogate, bit for bit, as a fresh fit (``tests/uq/test_prefit.py``).

An entry is used only when it is the database's and the code's:

- the file's ``content`` is the database's content hash (`uqdrill._cache.database_identity`)
  and its ``n_samples`` the database's;
- the entry is for the same fit: its ``kind`` and ``what`` (the QoI, method, regime, seed;
  for a calibration surrogate the statistics, window and roles of the axes) are the caller's;
- its ``code`` is `uqdrill._cache.source_digest` of the modules that compute the training
  data and fit the kernels (`FIT_MODULES` of the caller): any edit of them makes the entry
  stale, and the fit is then a normal one (``tests/audit/test_audit_prefit.py`` says so).

Anything else (no file, another database, a damaged file) is a normal fit. The file is read,
never written, next to a database; `recording` collects what the fits of a block chose, for
`write_prefit` (the pipeline).
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

import uqdrill._cache as _cache

__all__ = ["FORMAT", "prefit_path", "recording", "note", "stored_kernels", "write_prefit"]

FORMAT = "uqdrill-prefit-1"
_SUFFIX = ".fit.json"
#: Loaded files by path: (stat, data).
_FILES: dict[str, tuple[Any, dict[str, Any] | None]] = {}
#: The entries noted within `recording` blocks (innermost last), and whether stored ones are
#: ignored there.
_RECORDS: list[dict[str, Any]] = []


def prefit_path(db: Any) -> Path | None:
    """``<database>.fit.json`` of a file-backed database, None for a reader without a file."""
    path = getattr(db, "path", None)
    return None if path is None else Path(str(path) + _SUFFIX)


# ------------------------------------------------------------------ exact JSON of kernels


def _enc(obj: Any) -> Any:
    """A kernel (scikit-learn's, or `KernelRef`), or a nesting of them, as exact JSON: floats
    keep every digit (``json`` writes ``repr``), tuples and arrays are tagged."""
    from uqdrill.uq._plaingp import KernelRef, _kernel_tree

    if isinstance(obj, KernelRef):
        return {"kernel": _enc(obj.tree)}
    if type(obj).__module__ == "sklearn.gaussian_process.kernels":
        tree = _kernel_tree(obj)
        if tree is None:
            raise TypeError(f"kernel {obj!r} has no plain form")
        return {"kernel": _enc(tree)}
    if isinstance(obj, np.ndarray):
        return {"array": [float(v) for v in obj.ravel()], "shape": list(obj.shape)}
    if isinstance(obj, bool | str) or obj is None:
        return obj
    if isinstance(obj, int | np.integer):
        return int(obj)
    if isinstance(obj, float | np.floating):
        return float(obj)
    if isinstance(obj, tuple):
        return {"tuple": [_enc(v) for v in obj]}
    if isinstance(obj, list):
        return [_enc(v) for v in obj]
    if isinstance(obj, dict):
        return {"dict": [[_enc(k), _enc(v)] for k, v in obj.items()]}
    raise TypeError(f"cannot store {type(obj).__name__} in a pre-fit")


def _dec(obj: Any) -> Any:
    """The inverse of `_enc`: kernels come back as `KernelRef` (the same floats)."""
    from uqdrill.uq._plaingp import KernelRef

    if isinstance(obj, list):
        return [_dec(v) for v in obj]
    if not isinstance(obj, dict):
        return obj
    if "kernel" in obj:
        return KernelRef(_dec(obj["kernel"]))
    if "array" in obj:
        return np.asarray(obj["array"], dtype=float).reshape(obj["shape"])
    if "tuple" in obj:
        return tuple(_dec(v) for v in obj["tuple"])
    if "dict" in obj:
        return {_dec(k): _dec(v) for k, v in obj["dict"]}
    raise ValueError(f"not a pre-fit value: {obj!r}")


# ------------------------------------------------------------------ entries


def _canonical(what: Mapping[str, Any]) -> str:
    return json.dumps(what, sort_keys=True, default=repr)


def _entry_id(kind: str, what: Mapping[str, Any]) -> str:
    return hashlib.sha256(f"{kind}|{_canonical(what)}".encode()).hexdigest()[:32]


def _load(path: Path) -> dict[str, Any] | None:
    try:
        st = path.stat()
    except OSError:
        return None
    stat = (st.st_size, st.st_mtime_ns, st.st_ino)
    known = _FILES.get(str(path))
    if known is not None and known[0] == stat:
        return known[1]
    try:
        data = json.loads(path.read_text())
    except (OSError, ValueError):
        data = None
    if not (isinstance(data, dict) and data.get("format") == FORMAT):
        data = None
    elif not isinstance(data.get("fits"), dict):
        data = None
    _FILES[str(path)] = (stat, data)
    return data if isinstance(data, dict) else None


def stored_kernels(
    db: Any, kind: str, what: Mapping[str, Any], modules: tuple[str, ...]
) -> Any | None:
    """The kernels the pre-fit of ``db`` holds for the fit ``(kind, what)``, decoded (scikit-
    learn kernels as `KernelRef`, in the nesting they were noted in), or None when there is
    no such entry for this database and this code (see the module docstring)."""
    if _RECORDS and _RECORDS[-1]["ignore_stored"]:
        return None
    path = prefit_path(db)
    if path is None:
        return None
    data = _load(path)
    if data is None:
        return None
    entry = data["fits"].get(_entry_id(kind, what))
    if not isinstance(entry, dict) or entry.get("code") != _cache.source_digest(*modules):
        return None
    if entry.get("kind") != kind or entry.get("what") != json.loads(_canonical(what)):
        return None
    if data.get("n_samples") != len(db) or data.get("content") != _cache.database_identity(db):
        return None
    try:
        return _dec(entry["kernels"])
    except (KeyError, TypeError, ValueError):
        return None


def note(
    db: Any, kind: str, what: Mapping[str, Any], modules: tuple[str, ...], kernels: Any
) -> None:
    """Keep the kernels a fit chose, inside a `recording` block (else nothing)."""
    if not _RECORDS:
        return
    entry = {
        "kind": kind,
        "what": json.loads(_canonical(what)),
        "code": _cache.source_digest(*modules),
        "modules": list(modules),
        "kernels": _enc(kernels),
    }
    _RECORDS[-1]["entries"].setdefault(str(getattr(db, "path", "")), {})[_entry_id(kind, what)] = (
        entry
    )


@contextmanager
def recording(*, ignore_stored: bool = True) -> Iterator[dict[str, dict[str, Any]]]:
    """Collect, within the block, the kernels every pre-fit-aware fit chose: yields ``{database
    path: {entry id: entry}}``, filled as the fits run. ``ignore_stored``: fit afresh even
    where a pre-fit has the entry (what a pipeline rebuilding the file wants)."""
    record: dict[str, Any] = {"entries": {}, "ignore_stored": ignore_stored}
    _RECORDS.append(record)
    try:
        yield record["entries"]
    finally:
        _RECORDS.remove(record)


def write_prefit(
    db: Any, entries: Mapping[str, Any], path: str | os.PathLike[str] | None = None
) -> Path:
    """Write the pre-fit of ``db`` (``<database>.fit.json`` unless ``path``) from the entries
    `recording` collected for it."""
    out = Path(path) if path is not None else prefit_path(db)
    if out is None:
        raise ValueError("the database has no file: give the pre-fit's path")
    content = _cache.database_identity(db)
    if content is None:
        raise ValueError("the database has no content identity (a damaged or recovered file?)")
    data = {
        "format": FORMAT,
        "description": "fitted kernels (every hyperparameter, exact) of the surrogates of a "
        "database; an entry is used only for the database whose content hash it gives and the "
        "code whose digest it gives (uqdrill.uq._prefit)",
        "content": content,
        "n_samples": len(db),
        "fits": dict(sorted(entries.items())),
    }
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=1) + "\n")
    os.replace(tmp, out)
    _FILES.pop(str(out), None)
    return out
