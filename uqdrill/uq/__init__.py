"""Uncertainty quantification: input laws of ``a1``, QoIs, propagation through a cached sweep,
and accuracy against direct Monte Carlo.

Pipeline stage ``sweep database -> surrogate -> propagated distributions``. The sweep is used
only through the reader interface of ``uqdrill.sweep.SweepDatabase`` (``DESIGN.md``);
:class:`SyntheticSweep` is an analytic stand-in with exactly known output laws.
"""

from uqdrill.uq._adaptive import RefinementReport, refine_nd
from uqdrill.uq._gp import GPPropagator
from uqdrill.uq._input import RestrictedLaw, restrict
from uqdrill.uq._interpolate import InterpolationPropagator
from uqdrill.uq._joint import EmpiricalLaw, JointLaw, law_from_samples
from uqdrill.uq._pce import PCEPropagator
from uqdrill.uq._propagate_nd import propagate_nd, sobol
from uqdrill.uq._propagated import PropagatedDistribution
from uqdrill.uq._reweight import ReweightPropagator
from uqdrill.uq._sensitivity import SobolIndices, sobol_indices
from uqdrill.uq._synthetic import SyntheticResult, SyntheticStick, SyntheticSweep
from uqdrill.uq._threshold import detect_thresholds
from uqdrill.uq.distributions import (
    PAPER_MEAN,
    PAPER_VARIANCE,
    distribution_from_moments,
    gamma_from_moments,
    gamma_maxent,
    lognormal_from_moments,
    lognormal_maxent,
    paper_distributions,
    truncnorm_maxent,
    uniform_from_moments,
    uniform_maxent,
)
from uqdrill.uq.propagate import METHODS, make_propagator, propagate
from uqdrill.uq.qoi import (
    CHANNEL_UNITS,
    RPM_PER_RAD_S,
    ConditionalLaws,
    PooledChannel,
    ScalarDerived,
    StickDurations,
    from_rpm,
    to_rpm,
)
from uqdrill.uq.validate import (
    MonteCarloResult,
    ValidationReport,
    bootstrap_ks_noise,
    direct_monte_carlo,
    ks_distance,
    validate,
    w1_distance,
)

__all__ = [
    "CHANNEL_UNITS",
    "METHODS",
    "PAPER_MEAN",
    "PAPER_VARIANCE",
    "RPM_PER_RAD_S",
    "ConditionalLaws",
    "EmpiricalLaw",
    "GPPropagator",
    "InterpolationPropagator",
    "JointLaw",
    "MonteCarloResult",
    "PCEPropagator",
    "PooledChannel",
    "PropagatedDistribution",
    "RefinementReport",
    "RestrictedLaw",
    "ReweightPropagator",
    "ScalarDerived",
    "SobolIndices",
    "StickDurations",
    "SyntheticResult",
    "SyntheticStick",
    "SyntheticSweep",
    "ValidationReport",
    "bootstrap_ks_noise",
    "detect_thresholds",
    "direct_monte_carlo",
    "distribution_from_moments",
    "from_rpm",
    "gamma_from_moments",
    "gamma_maxent",
    "ks_distance",
    "law_from_samples",
    "lognormal_from_moments",
    "lognormal_maxent",
    "make_propagator",
    "paper_distributions",
    "propagate",
    "propagate_nd",
    "refine_nd",
    "restrict",
    "sobol",
    "sobol_indices",
    "to_rpm",
    "truncnorm_maxent",
    "uniform_from_moments",
    "uniform_maxent",
    "validate",
    "w1_distance",
]
