"""The result of one simulation: channels on the output grid, derived quantities, cost."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from uqdrill._errors import UqdrillError
from uqdrill.simulation._derived import StickStats

__all__ = ["CHANNELS", "SimulationError", "SimulationResult"]

#: Output channels: name -> (unit, description). ``lateral_x``/``lateral_y`` have one column
#: per monitor depth; every other channel is a plain time series.
CHANNELS: dict[str, tuple[str, str]] = {
    "bit_speed": ("rad/s", "angular speed of the bit about its axis"),
    "top_speed": ("rad/s", "angular speed of the top drive"),
    "bit_angle": ("rad", "rotation angle of the bit about the vertical"),
    "top_angle": ("rad", "rotation angle of the top drive"),
    "top_torque": ("N m", "torque of the top-drive PI controller (paper eq. 8)"),
    "tob": ("N m", "Tucker-Wang torque on bit (paper eq. 9)"),
    "bit_force": ("N", "rock contact force on the bit (dynamic weight on bit)"),
    "rop": ("m/s", "Tucker-Wang rate of penetration (reported, not integrated)"),
    "bit_z": ("m", "depth of the bit (z down, top drive at 0 in the static state)"),
    "top_z": ("m", "depth of the top drive"),
    "wall_contact_force": ("N", "sum of the borehole-wall normal contact forces"),
    "max_radial_offset": ("m", "largest radial offset of the axis along the string"),
    "kinetic_energy": ("J", "kinetic energy of string, top drive and bit"),
    "potential_energy": ("J", "elastic, gravity, contact and hook-load potential energy"),
    "external_work": ("J", "work done by the top-drive torque and the bit torque since t = 0"),
    "dissipated_energy": ("J", "energy dissipated by viscous damping and wall friction"),
    "lateral_x": ("m", "x offset of the axis at the monitor depths (n_t, n_monitor)"),
    "lateral_y": ("m", "y offset of the axis at the monitor depths (n_t, n_monitor)"),
}


class SimulationError(UqdrillError, RuntimeError):
    """A simulation diverged or produced non-finite values; nothing is returned.

    Attributes
    ----------
    status : int
        Solver status code (negative).
    time : float
        Simulated time (s) at which the failure was detected.
    location : str
        Where along the string it happened (node or element index and depth), if known.
    """

    def __init__(self, message: str, *, status: int, time: float, location: str = "") -> None:
        super().__init__(message)
        self.status = status
        self.time = time
        self.location = location


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Outputs of one simulation on the output grid (SI units).

    Attributes
    ----------
    t : ndarray, shape (n_t,)
        Output times (s).
    channels : mapping of str to ndarray
        Channel name -> values, shape (n_t,) or (n_t, n_monitor); see :data:`CHANNELS`.
    monitor_depths : ndarray, shape (n_monitor,)
        Arc length from the top of the lateral monitor points (m).
    a1 : float
        Tucker-Wang parameter a1 of this run (m/s).
    stick : StickStats
        Stick phases and stick-slip severity of the bit speed over the analysis window.
    status, message :
        0 and "success" for a completed run.
    n_steps, n_rejected, n_newton, n_jacobian, n_residual : int
        Cost counters: accepted and rejected steps, Newton iterations, Newton-matrix
        evaluations and residual evaluations.
    wall_time : float
        Wall-clock time of the integration (s).
    max_penetration : float
        Largest penetration of the string into the borehole wall (m).
    """

    t: NDArray[np.float64]
    channels: Mapping[str, NDArray[np.float64]]
    monitor_depths: NDArray[np.float64]
    a1: float
    stick: StickStats
    status: int = 0
    message: str = "success"
    n_steps: int = 0
    n_rejected: int = 0
    n_newton: int = 0
    n_jacobian: int = 0
    n_residual: int = 0
    wall_time: float = 0.0
    max_penetration: float = 0.0
    integrator: str = "generalized_alpha"
    extras: Mapping[str, float] = field(default_factory=dict)

    @property
    def success(self) -> bool:
        return self.status == 0

    def __getitem__(self, name: str) -> NDArray[np.float64]:
        return self.channels[name]

    def rpm(self, name: str) -> NDArray[np.float64]:
        """A speed channel converted from rad/s to rpm."""
        if CHANNELS[name][0] != "rad/s":
            raise ValueError(f"channel {name!r} is in {CHANNELS[name][0]}, not a speed in rad/s")
        return np.asarray(self.channels[name]) * (30.0 / np.pi)
