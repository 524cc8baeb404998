"""The sweep database: a dense ``a1`` sweep of the solver, cached in HDF5.

`run_sweep` computes the samples missing from a database (resumable, parallel on local processes,
threads or a Dask cluster, one writer, every sample flushed as it finishes); `refine_sweep` adds
samples where the response changes character; `SweepDatabase` reads a database, samples sorted by
``a1``. The HDF5 layout is documented in `uqdrill.sweep._schema`.
"""

from uqdrill.sweep._database import SweepDatabase
from uqdrill.sweep._errors import ParameterMismatchError, SweepError, SweepLockedError
from uqdrill.sweep._lock import SweepLock
from uqdrill.sweep._refine import DERIVED_TOL, refine_sweep, refinement_points
from uqdrill.sweep._runner import run_sweep
from uqdrill.sweep._summary import FailedSample, SweepSummary
from uqdrill.sweep._threshold import Threshold

__all__ = [
    "DERIVED_TOL",
    "FailedSample",
    "ParameterMismatchError",
    "SweepDatabase",
    "SweepError",
    "SweepLock",
    "SweepLockedError",
    "SweepSummary",
    "Threshold",
    "refine_sweep",
    "refinement_points",
    "run_sweep",
]
