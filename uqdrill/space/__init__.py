"""Parameter spaces and designs: which model inputs vary, over what box, sampled where.

A `ParameterSpace` is a box of named `Axis` objects, each bound to a float field of the
parameter dataclasses by its dotted path (``"bit_torque.a1"``, ``"bit_torque.wob"``,
``"top_drive.omega_target"``, ``"damping.translational"``) with bounds in SI units, a linear or
log scale and a role: *uncertain* (propagated through input laws) or *design* (chosen by the
user, conditioned on). Designs (`grid`, `qmc`, `sparse_grid`) return points of a space for
`uqdrill.sweep.run_sweep`. This stage sits on `uqdrill.params` and below the sweep.
"""

from uqdrill.space._designs import grid, qmc, sparse_grid
from uqdrill.space._space import Axis, ParameterSpace, SpaceError

__all__ = [
    "Axis",
    "ParameterSpace",
    "SpaceError",
    "grid",
    "qmc",
    "sparse_grid",
]
