"""Uncertainty quantification: input laws, QoIs, propagation through a cached sweep, Sobol
indices, and accuracy against direct Monte Carlo.

Pipeline stage ``sweep database -> surrogate -> propagated distributions``. A database is a
parameter space with samples (a 1-D sweep is a space of one axis); the UQ layer reads it only
through the reader interface of `uqdrill.sweep.SweepDatabase` (``DESIGN.md``), so the analytic
stand-in `SyntheticSweep` (exactly known output laws) goes through the same code.

- Laws: `JointLaw` (marginals and a Gaussian copula), written in one grammar
  (`parse_law`, `law_from_spec`, `load_law`: ``lognormal:mean=3.429e-3,variance=7.9474e-7``,
  ``normal:mean=100kN,std=5kN``, ``uniform:lo=2e-3,hi=5e-3``, ``samples:FILE.csv``).
- QoIs: a name (``"bit_speed"``, ``"stick_duration"``, ``"ssi"``, ``"stick_slip"``, ...),
  `PooledChannel`, `StickDurations`, `ScalarDerived`.
- `propagate` (one function, ``method=`` one of `METHODS`), `fit_surrogate` (the surrogate of a
  QoI over the database's space), `sobol`; every ``*_error`` is one standard error
  (`ERROR_CONVENTION`).
- `validate` and `direct_monte_carlo`: a propagated law against direct simulations.
"""

from uqdrill.uq._adaptive import refine_nd
from uqdrill.uq._grammar import (
    LAW_FAMILIES,
    LawSpecError,
    from_moments,
    law_from_spec,
    load_law,
    parse_law,
    parse_marginal,
)
from uqdrill.uq._joint import EmpiricalLaw, JointLaw, law_from_samples
from uqdrill.uq._propagate import ERROR_CONVENTION, METHODS, default_method, propagate
from uqdrill.uq._propagate_nd import fit_surrogate, sobol
from uqdrill.uq._propagated import PropagatedDistribution
from uqdrill.uq._sensitivity import SobolIndices
from uqdrill.uq._synthetic import SyntheticSweep
from uqdrill.uq._validate import (
    ValidationReport,
    bootstrap_ks_noise,
    direct_monte_carlo,
    ks_distance,
    validate,
)
from uqdrill.uq.distributions import (
    PAPER_MEAN,
    PAPER_VARIANCE,
    lognormal_from_moments,
    paper_distributions,
)
from uqdrill.uq.qoi import RPM_PER_RAD_S, PooledChannel, ScalarDerived, StickDurations

__all__ = [
    "ERROR_CONVENTION",
    "LAW_FAMILIES",
    "METHODS",
    "PAPER_MEAN",
    "PAPER_VARIANCE",
    "RPM_PER_RAD_S",
    "EmpiricalLaw",
    "JointLaw",
    "LawSpecError",
    "PooledChannel",
    "PropagatedDistribution",
    "ScalarDerived",
    "SobolIndices",
    "StickDurations",
    "SyntheticSweep",
    "ValidationReport",
    "bootstrap_ks_noise",
    "default_method",
    "direct_monte_carlo",
    "fit_surrogate",
    "from_moments",
    "ks_distance",
    "law_from_samples",
    "law_from_spec",
    "load_law",
    "lognormal_from_moments",
    "paper_distributions",
    "parse_law",
    "parse_marginal",
    "propagate",
    "refine_nd",
    "sobol",
    "validate",
]
