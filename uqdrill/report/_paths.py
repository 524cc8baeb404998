"""Where the repository's studies, shipped database and accuracy report live."""

from __future__ import annotations

from pathlib import Path

import uqdrill

__all__ = [
    "ACCURACY_REPORT_NAME",
    "DATABASE_NAMES",
    "default_accuracy_report_path",
    "default_database_path",
    "repo_root",
    "studies_dir",
]

#: File names of the shipped sweep database in ``data/``, in order of preference.
DATABASE_NAMES = ("paper_sweep.h5", "sweep_paper.h5")
#: File name of the surrogate-accuracy report in ``data/``.
ACCURACY_REPORT_NAME = "accuracy_report.json"


def repo_root() -> Path:
    """The repository folder: the parent of the folder holding the ``uqdrill`` package."""
    return Path(uqdrill.__file__).resolve().parent.parent


def studies_dir() -> Path:
    """The repository's ``studies/`` folder.

    Raises
    ------
    FileNotFoundError
        When the package is installed without its repository (no ``studies/`` next to it).
    """
    path = repo_root() / "studies"
    if not path.is_dir():
        raise FileNotFoundError(
            f"the study scripts are not installed: expected them in {path}. The studies and "
            "`uqdrill reproduce` need a clone of the uqdrill repository installed with "
            "`pip install -e .` (they live outside the package)"
        )
    return path


def default_database_path() -> Path:
    """The shipped sweep database, ``data/paper_sweep.h5`` in the repository.

    Returns the first of :data:`DATABASE_NAMES` that exists, or the preferred name if none does
    (so that error messages name the expected file).
    """
    data = repo_root() / "data"
    for name in DATABASE_NAMES:
        if (data / name).exists():
            return data / name
    return data / DATABASE_NAMES[0]


def default_accuracy_report_path() -> Path:
    """The committed surrogate-accuracy report, ``data/accuracy_report.json``."""
    return repo_root() / "data" / ACCURACY_REPORT_NAME
