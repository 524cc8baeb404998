"""The studies behind the paper's figures, one module per figure or check.

Every study module has ``main(out_dir, db=None, *, small=False) -> dict``: it reads a sweep
database (default: the shipped one; any object with the ``SweepDatabase`` reader interface,
e.g. :class:`uqdrill.uq.SyntheticSweep`), writes its figures (PNG) and the numbers behind them
(CSV, JSON) into ``out_dir`` and returns those numbers; ``small=True`` uses quick settings.
:func:`uqdrill.report.reproduce` runs them all. The scripts in the repository's ``studies/``
folder are command-line entry points to the same functions.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from typing import Any

from uqdrill.studies._common import open_database

__all__ = ["STUDIES", "load_study", "open_database"]

#: The study modules, in report order.
STUDIES = (
    "friction_curves",
    "time_histories",
    "distribution_type",
    "lognormal_variance",
    "stick_duration",
    "trajectories",
    "model_sensitivity",
    "surrogate_accuracy",
)


def load_study(name: str) -> Callable[..., dict[str, Any]]:
    """The ``main`` function of the study ``name`` (one of :data:`STUDIES`).

    Examples
    --------
    >>> load_study("friction_curves").__module__
    'uqdrill.studies.friction_curves'
    """
    if name not in STUDIES:
        raise ValueError(f"unknown study {name!r}; choose one of {list(STUDIES)}")
    return importlib.import_module(f"uqdrill.studies.{name}").main
