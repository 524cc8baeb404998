"""Deterministic drill-string simulation: the compiled Cosserat rod core and its API."""

from uqdrill.simulation._derived import (
    StickStats,
    analyse_bit_speed,
    stick_phases,
    stick_slip_severity,
)
from uqdrill.simulation._result import CHANNELS, SimulationError, SimulationResult
from uqdrill.simulation._simulate import (
    MAX_SIMULATION_BYTES,
    RodModel,
    build_info,
    imperfection,
    memory_estimate,
    simulate,
    step_budget,
)
from uqdrill.simulation._tucker_wang import (
    rate_of_penetration,
    torque_reversal,
    torque_reversal_onset,
    torque_reversal_speeds,
    tucker_wang_torque,
)

__all__ = [
    "CHANNELS",
    "MAX_SIMULATION_BYTES",
    "RodModel",
    "SimulationError",
    "SimulationResult",
    "StickStats",
    "analyse_bit_speed",
    "build_info",
    "imperfection",
    "memory_estimate",
    "rate_of_penetration",
    "simulate",
    "stick_phases",
    "step_budget",
    "stick_slip_severity",
    "torque_reversal",
    "torque_reversal_onset",
    "torque_reversal_speeds",
    "tucker_wang_torque",
]
