"""The journal of a sweep database: one durable file per finished sample (the commit log).

Layout and protocol in `uqdrill.sweep._schema`. Every file is written under a temporary name
(starting with ``.``), ``fsync``-ed, renamed into place and the directory ``fsync``-ed: a file
with its final name is complete. Only the holder of the writer lock writes here.
"""

from __future__ import annotations

import json
import os
import re
import zipfile
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from uqdrill._errors import UqdrillError
from uqdrill.sweep import _schema

_ENTRY = re.compile(r"^(\d{9})\.npz$")
_RUN = re.compile(r"^run-(\d{6})\.json$")
HEADER = "header.json"


def journal_dir(path: str | os.PathLike[str]) -> Path:
    """The journal directory of the database at ``path``: ``path`` + ``".journal"``."""
    path = Path(path)
    return path.with_name(path.name + ".journal")


def fsync_dir(directory: Path) -> None:
    """Make a rename or an unlink in ``directory`` durable."""
    fd = os.open(directory, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def fsync_file(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _commit(directory: Path, name: str, write: Any) -> Path:
    """Write a file atomically: ``write(file object)`` to a temporary name, fsync, rename."""
    tmp = directory / f".{name}.tmp"
    with open(tmp, "wb") as f:
        write(f)
        f.flush()
        os.fsync(f.fileno())
    final = directory / name
    os.replace(tmp, final)
    fsync_dir(directory)
    return final


class Journal:
    """The journal directory of one database.

    Parameters
    ----------
    path
        The database file (the journal is ``path + ".journal"``).
    """

    def __init__(self, path: str | os.PathLike[str]) -> None:
        self.directory = journal_dir(path)

    @property
    def exists(self) -> bool:
        return (self.directory / HEADER).is_file()

    # --- writing (lock holder only) -------------------------------------------------------------

    def create(self, header: Mapping[str, Any]) -> None:
        """Create the directory and its header (the database's attributes)."""
        self.directory.mkdir(exist_ok=True)
        fsync_dir(self.directory.parent)
        text = json.dumps(dict(header), sort_keys=True).encode()
        _commit(self.directory, HEADER, lambda f: f.write(text))

    def clean(self) -> list[str]:
        """Remove the temporary files a killed writer left; return their names."""
        removed = []
        if self.directory.is_dir():
            for p in self.directory.iterdir():
                if p.name.startswith(".") and p.name.endswith(".tmp"):
                    p.unlink(missing_ok=True)
                    removed.append(p.name)
            if removed:
                fsync_dir(self.directory)
        return removed

    def commit(self, row: Mapping[str, np.ndarray]) -> Path:
        """Make one finished sample's row durable: the sample's commit point."""
        seq = _schema.row_seq(row)
        kind = "sample" if _schema.is_sample_row(row) else "failure"
        arrays = dict(row)
        arrays["kind"] = np.array(kind)
        arrays["checksum"] = np.array(_schema.stored_checksum(row))
        return _commit(self.directory, f"{seq:09d}.npz", lambda f: np.savez_compressed(f, **arrays))  # type: ignore[arg-type]

    def commit_run(self, entry: Mapping[str, Any]) -> int:
        """Record one run's provenance; returns its run number."""
        number = max(self.run_numbers(), default=0) + 1
        text = json.dumps({**entry, "journal_run": number}, sort_keys=True).encode()
        _commit(self.directory, f"run-{number:06d}.json", lambda f: f.write(text))
        return number

    # --- reading --------------------------------------------------------------------------------

    def header(self) -> dict[str, Any]:
        header: dict[str, Any] = json.loads((self.directory / HEADER).read_text())
        return header

    def entries(self) -> dict[int, Path]:
        """Committed entries: completion index -> file."""
        if not self.directory.is_dir():
            return {}
        out = {}
        for p in self.directory.iterdir():
            m = _ENTRY.match(p.name)
            if m:
                out[int(m.group(1))] = p
        return dict(sorted(out.items()))

    def run_numbers(self) -> list[int]:
        if not self.directory.is_dir():
            return []
        return sorted(
            int(m.group(1)) for p in self.directory.iterdir() if (m := _RUN.match(p.name))
        )

    def runs(self) -> list[dict[str, Any]]:
        """The run entries, oldest first."""
        out = []
        for number in self.run_numbers():
            try:
                out.append(json.loads((self.directory / f"run-{number:06d}.json").read_text()))
            except ValueError:
                continue  # damaged provenance is not data: skipped
        return out


class DamagedEntryError(UqdrillError, ValueError):
    """A journal entry cannot be read or fails its checksum."""


def read_entry(path: Path) -> _schema.Row:
    """One journal entry as a row; `DamagedEntryError` when unreadable or its checksum fails."""
    try:
        with np.load(path, allow_pickle=False) as npz:
            arrays = {key: npz[key] for key in npz.files}
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile) as exc:
        raise DamagedEntryError(f"journal entry {path.name} cannot be read ({exc})") from exc
    kind = str(arrays.pop("kind", ""))
    stored = str(arrays.pop("checksum", ""))
    if kind not in ("sample", "failure") or _schema.row_checksum(arrays) != stored:
        raise DamagedEntryError(f"journal entry {path.name} fails its checksum")
    if _schema.stored_checksum(arrays) != stored:
        raise DamagedEntryError(f"journal entry {path.name} has inconsistent checksums")
    return arrays
