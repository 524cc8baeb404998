"""uqdrill: surrogate-based uncertainty quantification for drill-string dynamics.

The data flows ``parameters -> solver -> sweep database -> surrogate -> propagated
distributions -> figures/reports``; each stage is a subpackage (``uqdrill.params``,
``uqdrill.simulation``, ``uqdrill.sweep``, ``uqdrill.uq``, ``uqdrill.report``) and its main
entry points are re-exported here. They are imported on first use, so that a sweep worker
or ``uqdrill --help`` does not pay for loading the UQ stack (chaospy, scikit-learn).

Examples
--------
>>> import uqdrill
>>> p = uqdrill.paper_parameters()
>>> p.bit_torque.a1
0.003429
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from uqdrill._version import __version__

_EXPORTS = {
    "DrillStringParams": "uqdrill.params",
    "load_toml": "uqdrill.params",
    "paper_parameters": "uqdrill.params",
    "save_toml": "uqdrill.params",
    "SimulationError": "uqdrill.simulation",
    "SimulationResult": "uqdrill.simulation",
    "simulate": "uqdrill.simulation",
    "Axis": "uqdrill.space",
    "ParameterSpace": "uqdrill.space",
    "SweepDatabase": "uqdrill.sweep",
    "run_sweep": "uqdrill.sweep",
    "JointLaw": "uqdrill.uq",
    "UqdrillError": "uqdrill._errors",
    "parse_law": "uqdrill.uq",
    "PropagatedDistribution": "uqdrill.uq",
    "propagate": "uqdrill.uq",
    "sobol": "uqdrill.uq",
    "stability_map": "uqdrill.maps",
    "validate": "uqdrill.uq",
}

if TYPE_CHECKING:
    from uqdrill._errors import UqdrillError
    from uqdrill.params import DrillStringParams, load_toml, paper_parameters, save_toml
    from uqdrill.simulation import SimulationError, SimulationResult, simulate
    from uqdrill.space import Axis, ParameterSpace
    from uqdrill.sweep import SweepDatabase, run_sweep
    from uqdrill.uq import (
        JointLaw,
        PropagatedDistribution,
        parse_law,
        propagate,
        sobol,
        validate,
    )


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'uqdrill' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)


__all__ = [
    "Axis",
    "DrillStringParams",
    "JointLaw",
    "ParameterSpace",
    "PropagatedDistribution",
    "SimulationError",
    "SimulationResult",
    "SweepDatabase",
    "UqdrillError",
    "__version__",
    "load_toml",
    "paper_parameters",
    "parse_law",
    "propagate",
    "run_sweep",
    "save_toml",
    "simulate",
    "sobol",
    "stability_map",
    "validate",
]
