"""Where the shipped data live: the sweep databases, the accuracy report, their file names.

Shared plumbing below every stage (it imports nothing of the package).

They are package data: a wheel installs them as ``uqdrill/data/`` next to the code (the build
maps the repository's ``data/`` folder there), so ``uqdrill reproduce`` runs from an installed
package. In a source checkout (editable install) they are read from the repository's ``data/``.
"""

from __future__ import annotations

from pathlib import Path

__all__ = [
    "ACCURACY_REPORT_NAME",
    "DATABASE_NAMES",
    "data_dir",
    "default_accuracy_report_path",
    "default_database_path",
    "recompute_database_name",
    "repo_root",
]

#: File names of the shipped sweep database, in order of preference.
DATABASE_NAMES = ("paper_sweep.h5", "sweep_paper.h5")
#: File name of the shipped surrogate-accuracy report.
ACCURACY_REPORT_NAME = "accuracy_report.json"
#: The ``uqdrill`` package folder.
_PACKAGE = Path(__file__).resolve().parent


def repo_root() -> Path:
    """The folder holding the ``uqdrill`` package (the repository in a source checkout)."""
    return _PACKAGE.parent


def data_dir() -> Path:
    """The shipped data: ``uqdrill/data/`` of an installed wheel, else the checkout's ``data/``."""
    installed = _PACKAGE / "data"
    if installed.is_dir():
        return installed
    return repo_root() / "data"


def default_database_path() -> Path:
    """The shipped sweep database, ``paper_sweep.h5`` in :func:`data_dir`.

    Returns the first of :data:`DATABASE_NAMES` that exists, or the preferred name if none does
    (so that error messages name the expected file).
    """
    data = data_dir()
    for name in DATABASE_NAMES:
        if (data / name).exists():
            return data / name
    return data / DATABASE_NAMES[0]


def default_accuracy_report_path() -> Path:
    """The shipped surrogate-accuracy report, ``accuracy_report.json`` in :func:`data_dir`."""
    return data_dir() / ACCURACY_REPORT_NAME


def recompute_database_name(small: bool) -> str:
    """File name (inside the output folder) of a sweep recomputed by ``reproduce``."""
    return "sweep_small.h5" if small else DATABASE_NAMES[0]
