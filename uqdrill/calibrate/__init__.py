"""Calibration: infer the friction law from surface measurements, then predict with it.

Pipeline stage above ``uq`` and below ``report``: a surface record (top-drive speed and torque,
CSV or HDF5) is reduced to summary statistics; a surrogate of the same statistics over the
cached sweep, with its own error, gives a Gaussian likelihood; emcee samples the posterior; the
posterior goes through the existing propagation for the posterior predictive. No new
simulation is needed.

- 1-D database (``a1``): a regime-wise PCHIP surrogate with leave-one-out errors; the posterior
  is also computed on a grid.
- N-D database (``uqdrill.space``): several friction parameters inferred jointly, every other
  axis conditioned on the value the record was taken at (:func:`resolve_roles`); regime-split
  Gaussian processes whose standard deviation is scaled by a K-fold check
  (:class:`NdSummarySurrogate`), a likelihood that mixes the two regimes by the probability of
  stick-slip, and the posterior predictive through ``propagate_nd``.

Examples
--------
>>> import numpy as np
>>> from uqdrill.calibrate import SurfaceRecord, record_statistics
>>> t = np.arange(0.0, 60.0, 0.1)
>>> rec = SurfaceRecord.from_arrays(t, 10.0 + np.sin(2 * np.pi * t / 4.0), np.full(t.size, 5e3))
>>> s = record_statistics(rec)
>>> round(s.values["period"], 1), round(s.values["torque_mean"])
(4.0, 5000)
"""

from uqdrill.calibrate._calibrate import (
    CalibrationResult,
    RecordOutsideDatabase,
    calibrate,
    posterior_joint_law,
    predictive,
    predictive_key,
    resolve_roles,
)
from uqdrill.calibrate._likelihood import parse_noise
from uqdrill.calibrate._nd import fit_nd_surrogate
from uqdrill.calibrate._plots import plot_coverage as plot_coverage_figure
from uqdrill.calibrate._plots import plot_coverage_nd as plot_coverage_nd_figure
from uqdrill.calibrate._posterior import Prior, check_sampler_memory
from uqdrill.calibrate._record import RecordError, SurfaceRecord, read_record, to_si
from uqdrill.calibrate._stats import (
    DEFAULT_STATISTICS,
    check_statistics,
    database_window,
    read_statistics_json,
    record_statistics,
)
from uqdrill.calibrate._surrogate import fit_database_surrogate
from uqdrill.calibrate._twin import (
    TwinNoise,
    coverage_experiment,
    coverage_experiment_nd,
    simulate_surface,
    twin_record,
)

__all__ = [
    "DEFAULT_STATISTICS",
    "CalibrationResult",
    "Prior",
    "RecordError",
    "RecordOutsideDatabase",
    "SurfaceRecord",
    "TwinNoise",
    "calibrate",
    "check_sampler_memory",
    "check_statistics",
    "coverage_experiment",
    "coverage_experiment_nd",
    "database_window",
    "fit_database_surrogate",
    "fit_nd_surrogate",
    "parse_noise",
    "plot_coverage_figure",
    "plot_coverage_nd_figure",
    "posterior_joint_law",
    "predictive",
    "predictive_key",
    "read_record",
    "read_statistics_json",
    "record_statistics",
    "resolve_roles",
    "simulate_surface",
    "to_si",
    "twin_record",
]
