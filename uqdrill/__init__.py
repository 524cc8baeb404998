"""uqdrill: surrogate-based uncertainty quantification for drill-string dynamics.

The data flows ``parameters -> solver -> sweep database -> surrogate -> propagated
distributions -> figures/reports``; each stage is a subpackage (``uqdrill.params``,
``uqdrill.simulation``, ``uqdrill.sweep``, ``uqdrill.uq``, ``uqdrill.report``) and its main
entry points are re-exported here.

Examples
--------
>>> import uqdrill
>>> p = uqdrill.paper_parameters()
>>> p.bit_torque.a1
0.003429
"""

from uqdrill._version import __version__
from uqdrill.params import DrillStringParams, load_toml, paper_parameters, save_toml
from uqdrill.simulation import SimulationError, SimulationResult, simulate
from uqdrill.sweep import SweepDatabase, refine_sweep, run_sweep
from uqdrill.uq import PropagatedDistribution, propagate, validate

__all__ = [
    "DrillStringParams",
    "PropagatedDistribution",
    "SimulationError",
    "SimulationResult",
    "SweepDatabase",
    "__version__",
    "load_toml",
    "paper_parameters",
    "propagate",
    "refine_sweep",
    "run_sweep",
    "save_toml",
    "simulate",
    "validate",
]
