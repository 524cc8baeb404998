"""The sweep database: the solver run over the points of a parameter space, cached in HDF5.

`run_sweep` computes the samples missing from a database, over ``a1`` values (1-D) or the points
of a `uqdrill.space.ParameterSpace` (N-D): resumable, parallel on local processes, threads or a
Dask cluster, one writer, every finished sample committed to a journal at once and the HDF5 file
rewritten atomically, so a kill at any instant loses only the samples in flight.
`refine_sweep` adds ``a1`` samples where the response changes character; `SweepDatabase` reads a
database (checksums verified), samples sorted by point. The layout and the commit protocol are
documented in `uqdrill.sweep._schema`.
"""

from uqdrill.sweep._database import SweepDatabase
from uqdrill.sweep._errors import (
    ParameterMismatchError,
    SweepError,
    SweepLockedError,
    SweepRecoveryWarning,
)
from uqdrill.sweep._lock import SweepLock
from uqdrill.sweep._refine import (
    DERIVED_TOL,
    MASS_TOL,
    default_refine_law,
    interval_mass,
    refine_sweep,
    refinement_points,
)
from uqdrill.sweep._runner import run_sweep
from uqdrill.sweep._summary import FailedSample, SweepSummary
from uqdrill.sweep._threshold import Threshold

__all__ = [
    "DERIVED_TOL",
    "FailedSample",
    "MASS_TOL",
    "ParameterMismatchError",
    "SweepDatabase",
    "SweepError",
    "SweepLock",
    "SweepLockedError",
    "SweepRecoveryWarning",
    "SweepSummary",
    "Threshold",
    "default_refine_law",
    "interval_mass",
    "refine_sweep",
    "refinement_points",
    "run_sweep",
]
