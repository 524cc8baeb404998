"""Deterministic drill-string simulation: the compiled Cosserat rod core and its API."""

from uqdrill.simulation._io import read_result_h5, write_result_h5
from uqdrill.simulation._result import CHANNELS, SimulationError, SimulationResult
from uqdrill.simulation._simulate import build_info, simulate, step_budget
from uqdrill.simulation._tucker_wang import (
    torque_reversal,
    torque_reversal_onset,
    tucker_wang_torque,
)

__all__ = [
    "CHANNELS",
    "SimulationError",
    "SimulationResult",
    "build_info",
    "read_result_h5",
    "simulate",
    "step_budget",
    "torque_reversal",
    "torque_reversal_onset",
    "tucker_wang_torque",
    "write_result_h5",
]
