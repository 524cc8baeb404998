"""Deterministic drill-string simulation: the compiled Cosserat rod core and its API."""

from uqdrill.simulation._derived import StickStats, analyse_bit_speed
from uqdrill.simulation._io import (
    OverwriteError,
    check_result_path,
    read_result_h5,
    write_result_h5,
)
from uqdrill.simulation._result import CHANNELS, SimulationError, SimulationResult
from uqdrill.simulation._simulate import (
    build_info,
    check_simulation_memory,
    memory_estimate,
    simulate,
    step_budget,
)
from uqdrill.simulation._tucker_wang import (
    torque_reversal,
    torque_reversal_onset,
    tucker_wang_torque,
)

__all__ = [
    "CHANNELS",
    "OverwriteError",
    "SimulationError",
    "SimulationResult",
    "StickStats",
    "analyse_bit_speed",
    "build_info",
    "check_result_path",
    "check_simulation_memory",
    "memory_estimate",
    "read_result_h5",
    "simulate",
    "step_budget",
    "torque_reversal",
    "torque_reversal_onset",
    "tucker_wang_torque",
    "write_result_h5",
]
