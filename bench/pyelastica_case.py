"""PyElastica on uqdrill's paper drill-string case, timed for a side-by-side speed ratio.

:func:`run_pyelastica` builds the vertical string of :func:`uqdrill.params.paper_parameters`
as a PyElastica 1.0 Cosserat rod (explicit ``PositionVerlet``, fixed step) and measures the
wall time of ``t_sim`` simulated seconds; ``bench/solver.py`` runs it in the same session as
uqdrill's own solver to report the ratio measured on the same machine under the same load.

What is the same as uqdrill's model: the geometry, material and element count of the
string (hollow section: area, bending and polar second moments of the tube, shear stiffness
G A without a shear correction factor), gravity along the string (lab z downwards), the
top held in place with its spin driven by the PI controller of the top drive
(``T = kp (Omega - w) + ki (Omega t - phi)``, a torque, not a prescribed rotation) on the
top drive's rotary inertia, the bit's mass and rotary inertia, the bit pinned at the hole
axis, the Tucker-Wang bit torque of the bit's spin, viscous mud damping per unit length
(``AnalyticalLinearDamper``), an initial state in static axial equilibrium (the string
hangs stretched by its weight less the WOB) with a seeded lateral imperfection of
uqdrill's amplitude (1 mm; its shape is drawn here, not uqdrill's).

What differs: the bit force is the constant WOB applied as an upward force on the bit node
(uqdrill: the dynamic force of a stiff rock contact, which is also F in its bit-torque law;
here F = WOB); no borehole-wall contact; the top drive's and the bit's rotary inertias sit
on the end elements (PyElastica's rotations are per element) and about all three axes
(uqdrill: on the end nodes, about the hole axis), since a thin flywheel element is
gyroscopically unstable in the explicit scheme; the top element's tilt is free (only the
top node's position is held); and the integrator is explicit ``PositionVerlet`` with a fixed
step at its stability limit (uqdrill: implicit generalized-alpha with adaptive steps).

Run ``python bench/pyelastica_case.py --t-sim 0.5`` to print the result as JSON.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from importlib.metadata import version
from typing import Any

import numpy as np
from elastica import (
    AnalyticalLinearDamper,
    BaseSystemCollection,
    Constraints,
    CosseratRod,
    Damping,
    Forcing,
    GravityForces,
    NoForces,
    PositionVerlet,
)
from elastica.boundary_conditions import ConstraintBase

from uqdrill.params import DrillStringParams, paper_parameters

#: First step tried when none is given (s): the explicit stability limit of the shear
#: spectrum of the paper string; reduced by :data:`DT_FACTOR` until a probe run stays
#: bounded.
DT_START = 2.7e-5
#: Factor of each reduction of the step in the search (a finer search than halving, so that
#: PyElastica runs within 10 % of its largest stable step).
DT_FACTOR = 0.9
#: Simulated time of each stability probe (s).
PROBE_TIME = 0.1
#: Smallest step the search tries before giving up (s).
DT_FLOOR = 1e-7
#: A probe whose largest node speed exceeds this (m/s) counts as blown up.
SPEED_BOUND = 100.0

MODEL = (
    "Same: geometry, material and element count of the paper string (hollow-tube A, I, J; "
    "shear stiffness G A), gravity, top node's position fixed with its spin driven by "
    "uqdrill's PI controller (a torque, not a prescribed rotation) on the top-drive rotary "
    "inertia, bit mass and rotary inertia, bit pinned laterally, Tucker-Wang bit torque, "
    "viscous mud damping per unit length, static axial equilibrium with a 1 mm seeded "
    "lateral imperfection as initial state. Different: constant WOB as an upward bit force "
    "and as F in the bit-torque law (uqdrill: dynamic rock-contact force), no borehole-wall "
    "contact, end inertias on the end elements and about all three axes (uqdrill: end "
    "nodes, about the axis), top element's tilt free, explicit PositionVerlet at a fixed "
    "step near its stability limit (uqdrill: implicit generalized-alpha, adaptive steps)."
)


class _Simulator(BaseSystemCollection, Constraints, Forcing, Damping):  # type: ignore[misc]
    """A PyElastica system collection with constraints, forcing and damping."""


class _TopAndBitConstraint(ConstraintBase):  # type: ignore[misc]
    """Top node held in place (position only, its rotation is free); bit node held on the
    hole axis (x, y), free to move along it."""

    def __init__(self, top: np.ndarray, bit: np.ndarray, **kwargs: Any) -> None:
        # PyElastica passes copies of the constrained nodes' initial positions first.
        super().__init__(**kwargs)
        self._top = np.array(top, dtype=np.float64)
        self._bit_xy = np.array(bit[:2], dtype=np.float64)

    def constrain_values(self, system: Any, time: np.float64) -> None:
        system.position_collection[:, 0] = self._top
        system.position_collection[:2, -1] = self._bit_xy

    def constrain_rates(self, system: Any, time: np.float64) -> None:
        system.velocity_collection[:, 0] = 0.0
        system.velocity_collection[:2, -1] = 0.0


class _TopDrivePI(NoForces):  # type: ignore[misc]
    """PI speed controller of the top drive, ``kp (Omega - w) + ki (Omega t - phi)``, as a
    torque about the string axis on the first element.

    ``phi`` is the unwrapped angle of the first element's first director about the axis
    (lab z); ``w`` its spin about the axis (the rod's axis is d3 = z).
    """

    def __init__(self, omega_target: float, kp: float, ki: float) -> None:
        super().__init__()
        self.omega_target = omega_target
        self.kp = kp
        self.ki = ki
        self._angle = 0.0
        self._turns = 0.0

    def _phi(self, system: Any) -> float:
        d1 = system.director_collection[0, :, 0]
        angle = math.atan2(d1[1], d1[0])
        jump = angle - self._angle
        if jump > math.pi:
            self._turns -= 2.0 * math.pi
        elif jump < -math.pi:
            self._turns += 2.0 * math.pi
        self._angle = angle
        return angle + self._turns

    def apply_torques(self, system: Any, time: float = 0.0) -> None:
        omega = system.omega_collection[2, 0]
        torque = self.kp * (self.omega_target - omega) + self.ki * (
            self.omega_target * float(time) - self._phi(system)
        )
        system.external_torques[2, 0] += torque


def tucker_wang(
    w: float, force: float, a1: float, a2: float, a3: float, a4: float, a5: float, eps: float
) -> float:
    """Tucker-Wang bit torque (N m) at bit speed ``w`` (rad/s) and bit force ``force`` (N):
    ``(-a1 + a2 F) a4 w^3/s^4 + a3 a4 w^3/s^3 + a5 w/s``, ``s = sqrt(w^2 + eps^2)``."""
    s2 = w * w + eps * eps
    s = math.sqrt(s2)
    w3 = w * w * w
    return (-a1 + a2 * force) * a4 * w3 / (s2 * s2) + a3 * a4 * w3 / (s2 * s) + a5 * w / s


class _BitLoad(NoForces):  # type: ignore[misc]
    """Weight on bit as an upward force on the bit node and the Tucker-Wang torque of the
    bit's spin, resisting it, on the last element."""

    def __init__(self, wob: float, law: tuple[float, ...]) -> None:
        super().__init__()
        self.wob = wob
        self.law = law

    def apply_forces(self, system: Any, time: float = 0.0) -> None:
        system.external_forces[2, -1] -= self.wob

    def apply_torques(self, system: Any, time: float = 0.0) -> None:
        w = system.omega_collection[2, -1]
        system.external_torques[2, -1] -= tucker_wang(w, self.wob, *self.law)


def _build(params: DrillStringParams, dt: float) -> tuple[_Simulator, CosseratRod]:
    """The paper string as a finalized PyElastica simulator and its rod."""
    s = params.string
    if s.sections or s.stabilisers:
        raise ValueError(
            "run_pyelastica models a uniform string without stabilisers; pass a parameter "
            "set with string.sections == () and string.stabilisers == () (paper_parameters())"
        )
    n = s.n_elements
    le = s.element_length
    area, inertia = s.area, s.second_moment
    g = s.gravity
    bt = params.bit_torque

    direction = np.array([0.0, 0.0, 1.0])  # along the string, lab z downwards
    normal = np.array([1.0, 0.0, 0.0])
    rod = CosseratRod.straight_rod(
        n,
        np.zeros(3),
        direction,
        normal,
        s.length,
        s.r_ext,
        s.density,
        youngs_modulus=s.youngs_modulus,
        shear_modulus=s.shear_modulus,
    )

    # Initial state, set in place (a ``position`` given to straight_rod would become the
    # rest shape). Static axial equilibrium of the hanging string: the tension of element e
    # carries the (lumped) weight of the nodes below it and the bit, less the WOB.
    node_mass = np.full(n + 1, s.density * area * le)
    node_mass[[0, -1]] *= 0.5
    node_mass[-1] += params.bit.mass
    tension = g * np.cumsum(node_mass[::-1])[::-1][1:] - bt.wob
    # PyElastica's axial force is E A (e - 1) / e for the element dilatation e.
    dilatation = 1.0 / (1.0 - tension / (s.youngs_modulus * area))
    position = rod.position_collection
    position[2] = np.concatenate([[0.0], np.cumsum(le * dilatation)])
    # A seeded lateral imperfection of uqdrill's amplitude (ends on the axis), so that the
    # lateral (bending and shear) modes are present and the step must resolve them.
    amplitude = params.numerics.imperfection_amplitude
    if amplitude > 0.0:
        rng = np.random.default_rng(params.numerics.imperfection_seed)
        xi = np.linspace(0.0, 1.0, n + 1)
        for axis in (0, 1):
            weights = rng.standard_normal(4) / np.arange(1, 5)
            shape = sum(c * np.sin((k + 1) * np.pi * xi) for k, c in enumerate(weights))
            position[axis] = amplitude * shape / np.max(np.abs(shape))

    # PyElastica sizes a solid disc of radius r_ext; set the hollow tube's section in place
    # (before finalize() copies the arrays into its memory block).
    rest = rod.rest_lengths
    rod.volume[:] = area * rest
    rod.mass[:] = node_mass
    moi = s.density * rest * np.array([[inertia], [inertia], [2.0 * inertia]])
    # The top drive's and the bit's rotary inertias go on the end elements, about all three
    # axes: added about the spin axis only, an end element would be a thin flywheel
    # (J3 >> J1) whose gyroscopic coupling is unstable in the explicit scheme at any step.
    moi[:, 0] += params.top_drive.rotary_inertia
    moi[:, -1] += params.bit.rotary_inertia
    rod.mass_second_moment_of_inertia[:] = 0.0
    rod.inv_mass_second_moment_of_inertia[:] = 0.0
    for k in range(3):
        rod.mass_second_moment_of_inertia[k, k, :] = moi[k]
        rod.inv_mass_second_moment_of_inertia[k, k, :] = 1.0 / moi[k]
    rod.shear_matrix[:] = 0.0
    rod.shear_matrix[0, 0, :] = s.shear_modulus * area
    rod.shear_matrix[1, 1, :] = s.shear_modulus * area
    rod.shear_matrix[2, 2, :] = s.youngs_modulus * area
    rod.bend_matrix[:] = 0.0
    rod.bend_matrix[0, 0, :] = s.youngs_modulus * inertia
    rod.bend_matrix[1, 1, :] = s.youngs_modulus * inertia
    rod.bend_matrix[2, 2, :] = s.shear_modulus * 2.0 * inertia

    sim = _Simulator()
    sim.append(rod)
    sim.constrain(rod).using(
        _TopAndBitConstraint,
        constrained_position_idx=(0, n),
    )
    sim.add_forcing_to(rod).using(GravityForces, acc_gravity=np.array([0.0, 0.0, g]))
    td = params.top_drive
    sim.add_forcing_to(rod).using(_TopDrivePI, omega_target=td.omega_target, kp=td.kp, ki=td.ki)
    sim.add_forcing_to(rod).using(
        _BitLoad, wob=bt.wob, law=(bt.a1, bt.a2, bt.a3, bt.a4, bt.a5, bt.epsilon)
    )
    # Mud damping: force per unit length per unit velocity times each node's length.
    node_length = np.full(n + 1, le)
    node_length[[0, -1]] *= 0.5
    damp = params.damping
    sim.dampen(rod).using(
        AnalyticalLinearDamper,
        translational_damping_constant=damp.translational * node_length,
        rotational_damping_constant=damp.rotational * rest,
        time_step=dt,
    )
    sim.finalize()
    return sim, rod


def _integrate(sim: _Simulator, rod: CosseratRod, dt: float, n_steps: int) -> bool:
    """Advance ``n_steps`` steps of ``dt``; True if the state stayed finite and bounded."""
    stepper = PositionVerlet()
    t = np.float64(0.0)
    check = max(1, n_steps // 20)
    for i in range(n_steps):
        t = stepper.step(sim, t, dt)
        if (i + 1) % check == 0 and not _bounded(rod):
            return False
    return _bounded(rod)


def _bounded(rod: CosseratRod) -> bool:
    v = rod.velocity_collection
    return bool(np.all(np.isfinite(v)) and np.all(np.isfinite(rod.omega_collection))) and bool(
        np.max(np.abs(v)) < SPEED_BOUND
    )


def stable_dt(params: DrillStringParams, dt: float = DT_START) -> float:
    """Largest step ``dt DT_FACTOR^k`` whose probe run of :data:`PROBE_TIME` from the
    initial state stays finite with node speeds below :data:`SPEED_BOUND`."""
    while dt >= DT_FLOOR:
        sim, rod = _build(params, dt)
        if _integrate(sim, rod, dt, math.ceil(PROBE_TIME / dt)):
            return dt
        dt *= DT_FACTOR
    raise RuntimeError(f"no stable PyElastica step found down to {DT_FLOOR:g} s")


def run_pyelastica(params: DrillStringParams, t_sim: float = 0.5, dt: float | None = None) -> dict:
    """Time ``t_sim`` simulated seconds of the paper string in PyElastica.

    Parameters
    ----------
    params : DrillStringParams
        The case, ``uqdrill.params.paper_parameters()`` (a uniform string).
    t_sim : float
        Simulated time of the timed run (s), > 0.
    dt : float, optional
        Fixed step (s); None (default): :func:`stable_dt`, the largest of ``2.7e-5 0.9^k``
        s whose probe run stays bounded.

    Returns
    -------
    dict
        ``pyelastica_version``, ``dt`` (s), ``n_steps``, ``t_sim`` (s), ``wall_time_s`` (of
        the timed integration only: building the rod and the JIT warm-up, which the step
        search or a short run on a throwaway copy provides, are not counted), ``cpu_time_s``
        (the process CPU time of the same interval: below the wall time when the machine
        is shared),
        ``wall_per_simulated_second``, ``extrapolated_wall_time_100s``, ``build_time_s``,
        ``finite`` (the state stayed finite and bounded), ``omega_bit_end`` and
        ``omega_top_end`` (rad/s), ``model`` (what is and is not the same as uqdrill's).
    """
    if not (math.isfinite(t_sim) and t_sim > 0.0):
        raise ValueError(f"t_sim={t_sim!r} must be a simulated time > 0 (s)")
    if dt is None:
        dt = stable_dt(params)  # its probe runs compile the numba kernels
    else:
        if not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt={dt!r} must be a time step > 0 (s)")
        sim, rod = _build(params, dt)
        _integrate(sim, rod, dt, 200)  # JIT warm-up on a throwaway copy
    start = time.perf_counter()
    sim, rod = _build(params, dt)
    build_time = time.perf_counter() - start
    n_steps = math.ceil(t_sim / dt - 1e-9)
    start, cpu_start = time.perf_counter(), time.process_time()
    finite = _integrate(sim, rod, dt, n_steps)
    wall = time.perf_counter() - start
    cpu = time.process_time() - cpu_start
    simulated = n_steps * dt
    per_second = wall / simulated
    return {
        "pyelastica_version": version("pyelastica"),
        "dt": dt,
        "n_steps": n_steps,
        "t_sim": simulated,
        "n_elements": params.string.n_elements,
        "wall_time_s": wall,
        "cpu_time_s": cpu,
        "wall_per_simulated_second": per_second,
        "extrapolated_wall_time_100s": per_second * 100.0,
        "build_time_s": build_time,
        "finite": finite,
        "omega_bit_end": float(rod.omega_collection[2, -1]),
        "omega_top_end": float(rod.omega_collection[2, 0]),
        "model": MODEL,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--t-sim", type=float, default=0.5, help="simulated time (s)")
    parser.add_argument("--dt", type=float, default=None, help="fixed step (s); default: search")
    args = parser.parse_args()
    print(json.dumps(run_pyelastica(paper_parameters(), t_sim=args.t_sim, dt=args.dt), indent=2))


if __name__ == "__main__":
    main()
