"""Run the compiled Cosserat rod core for a parameter set: `simulate` and `RodModel`.

This module is the orchestration layer around :mod:`uqdrill.simulation._core`: it maps the
validated parameter dataclasses to the core's configuration, prepares the seeded lateral
imperfection and the monitor points, runs the time loop in chunks (the GIL is released
inside each chunk, so several runs can proceed in threads) and turns the output buffer into
a :class:`SimulationResult`.

Safety limits of one simulation (all raise before or instead of hanging or exhausting memory):

- memory: the core's work arrays, its output buffer and the result's copy of it must fit in
  :data:`MAX_SIMULATION_BYTES` (2 GiB); the size is computed before anything is allocated;
- steps: at most ``numerics.max_steps`` step attempts (accepted + rejected); the default
  (``max_steps = 0``) is :func:`step_budget`, 20 times what a run at ``dt_max`` needs;
- wall clock: at most ``numerics.max_wall_time`` seconds (default: no limit);
- Ctrl-C interrupts a run within about 0.1 s (KeyboardInterrupt).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from uqdrill._limits import MemoryBudgetError, check_memory
from uqdrill.params import DrillStringParams, WellPathError, check_wall_stiffness, static_guess
from uqdrill.simulation import _core
from uqdrill.simulation._derived import analyse_bit_speed
from uqdrill.simulation._result import SimulationError, SimulationResult, penetration_warning

__all__ = [
    "MAX_SIMULATION_BYTES",
    "RodModel",
    "build_info",
    "check_simulation_memory",
    "imperfection",
    "memory_estimate",
    "simulate",
    "step_budget",
]

#: Largest memory one simulation may use (bytes): the core's work arrays and output buffer plus
#: the result's copy of the output. Larger requests are refused before allocating.
MAX_SIMULATION_BYTES = 2 * 1024**3

_SCALAR_NAMES: tuple[str, ...] = tuple(_core.scalar_channel_names())
_INTEGRATORS = {"generalized_alpha": 0, "explicit": 1}
_STATUS_TEXT = {
    _core.STATUS_NONFINITE: "a state value became non-finite (NaN or inf)",
    _core.STATUS_STEP_TOO_SMALL: "the implicit step fell below numerics.dt_min "
    "(Newton failed to converge or the error estimate stayed too large)",
    _core.STATUS_DIVERGED: "the state left the physical range (element stretch beyond 10 % "
    "or an axis offset beyond 10 clearances)",
}
_BUDGET_STATUS = (_core.STATUS_STEP_BUDGET, _core.STATUS_WALL_BUDGET)
_GIB = 1024**3


def step_budget(params: DrillStringParams) -> int:
    """Step attempts (accepted + rejected) one simulation of ``params`` may make.

    ``numerics.max_steps`` if it is set (> 0). Otherwise, for the implicit integrator,
    ``max(1000, ceil(20 * t_end / min(dt_max, 0.01 s)))``: twenty times the steps of a run at
    the largest step (the paper case needs about 1.0 times that), which stops a run whose steps
    have collapsed (stiff contact) long before it would take hours. For the explicit
    integrator, which takes fixed steps, the step count of the run plus 1 %.
    """
    num = params.numerics
    if num.max_steps > 0:
        return int(num.max_steps)
    if num.integrator == "explicit":
        return int(math.ceil(1.01 * num.t_end / num.explicit_dt)) + 100
    return max(1000, int(math.ceil(20.0 * num.t_end / min(num.dt_max, 0.01))))


def memory_estimate(params: DrillStringParams) -> int:
    """Bytes one simulation of ``params`` needs: core work arrays, output buffer, result copy.

    Computed from ``string.n_elements``, ``numerics.t_end / output_dt`` and the number of
    monitor depths without allocating anything.
    """
    num = params.numerics
    n_times = round(num.t_end / num.output_dt) + 1
    n_monitor = len(num.monitor_depths)
    core = _core.memory_bytes(params.string.n_elements, n_times, n_monitor)
    result = 8.0 * n_times * (len(_SCALAR_NAMES) + 2 * n_monitor + 1)
    return int(core + result)


def check_simulation_memory(params: DrillStringParams) -> None:
    """Refuse a run above :data:`MAX_SIMULATION_BYTES` or the memory budget
    (`uqdrill._limits.memory_budget`) before anything is allocated."""
    need = memory_estimate(params)
    num = params.numerics
    n_times = round(num.t_end / num.output_dt) + 1
    what = (
        f"this simulation (string.n_elements = {params.string.n_elements}, {n_times} output "
        f"times from numerics.t_end = {num.t_end:g} s / output_dt = {num.output_dt:g} s, "
        f"{len(num.monitor_depths)} monitor depths)"
    )
    change = "use fewer elements, a larger numerics.output_dt or a shorter t_end"
    if need > MAX_SIMULATION_BYTES:
        raise MemoryBudgetError(
            f"{what} would need {need / _GIB:.3g} GiB, more than the "
            f"{MAX_SIMULATION_BYTES / _GIB:g} GiB allowed per simulation",
            change,
        )
    check_memory(what, need, change)


def build_info() -> str:
    """Compiler and build type of the compiled solver core."""
    return str(_core.build_info())


#: Largest chord deviation of the centreline samples from their arcs, as a fraction of the
#: clearance (the core evaluates the exact arcs; this bounds its closest-point start).
_CHORD_FRACTION = 0.01

#: How far beyond the string's length the centreline reaches (the stretched string and a bit
#: drilling below its static depth stay on it).
_CENTRELINE_REACH = 1.1


#: Static relaxation of a deviated well's initial state: residual force relative to the
#: largest node weight, and the Newton iterations allowed (it takes 2-7 on the J wells).
_RELAX_TOL = 1e-9
_RELAX_ITERATIONS = 50

#: Stiffness of the top drive's height servo in ``axial_mode = "velocity"`` (N/m), critically
#: damped on the top node's mass in the core: 1e8 N/m lags 1 mm per 100 kN of hook load and
#: is three orders above the axial stiffness E A / L of a kilometres-long string, so the top
#: drive moves at the set speed; its period on the paper's top drive (50.8 t) is 0.14 s.
_TOP_SERVO_STIFFNESS = 1.0e8


def _core_centreline(params: DrillStringParams) -> NDArray[np.float64]:
    """The borehole centreline as the core takes it: (m, 10) arc samples, columns MD,
    position (3), unit tangent (3), principal normal (3), to ``_CENTRELINE_REACH`` times the
    string's length; a vertical hole is its two end samples along z (exactly)."""
    md_end = _CENTRELINE_REACH * params.string.length
    if params.well.is_vertical:
        cl = np.zeros((2, 10))
        cl[1, 0] = cl[1, 3] = md_end
        cl[:, 6] = 1.0
        return cl
    path = params.well.path_beyond(md_end)
    el = params.string.element_properties()["length"]
    spacing = 0.5 * float(np.min(el))
    kappa = float(np.max(path.dogleg_severity))
    if kappa > 0.0:
        clearance = float(np.min(params.node_wall_contact()[0]))
        spacing = min(spacing, math.sqrt(8.0 * _CHORD_FRACTION * clearance / kappa))
    smp = path.sample_uniform(spacing, md_end)
    cl = np.column_stack([smp.md, smp.position, smp.tangent, smp.normal])
    return np.ascontiguousarray(cl, dtype=float)


def _core_config(params: DrillStringParams) -> _core.RodConfig:
    if not params.well.is_vertical:
        t0 = params.well_path().tangent(0.0)
        if not (t0[0] == 0.0 and t0[1] == 0.0):  # the top drive spins about z (DESIGN.md)
            inc = math.degrees(math.acos(float(t0[2])))
            raise WellPathError(
                "the solver core needs a well that starts vertical at the top drive; the "
                f"survey's first station has an inclination of {inc:.4g} deg (start the "
                "survey with a vertical tie-on station at md 0)"
            )
        check_wall_stiffness(params)  # the static side force's penetration, before any step
    s, td, bit, hole, tw, dmp, num = (
        params.string,
        params.top_drive,
        params.bit,
        params.borehole,
        params.bit_torque,
        params.damping,
        params.numerics,
    )
    c = _core.RodConfig()
    c.n_elements = s.n_elements
    c.gravity = s.gravity
    c.top_mass = td.mass
    c.top_inertia = td.rotary_inertia
    c.kp = td.kp
    c.ki = td.ki
    c.omega_target = td.omega_target
    c.top_axial_fixed = 1 if td.axial_mode == "fixed" else 0
    # velocity mode: the top drive follows its moving height on a stiff servo (TopDriveParams)
    c.top_axial_speed = td.axial_speed
    c.top_servo_stiffness = _TOP_SERVO_STIFFNESS if td.axial_mode == "velocity" else 0.0
    c.bit_mass = bit.mass
    c.bit_inertia = bit.rotary_inertia
    c.rock_stiffness = bit.rock_stiffness
    c.bit_pinned = 1 if bit.lateral == "pinned" else 0
    c.wall_stiffness = hole.wall_stiffness
    c.wall_friction = hole.wall_friction
    c.friction_regularisation = hole.friction_regularisation
    c.a1, c.a2, c.a3, c.a4, c.a5 = tw.a1, tw.a2, tw.a3, tw.a4, tw.a5
    c.epsilon = tw.epsilon
    c.wob = tw.wob
    c.force_from_contact = 1 if tw.force_source == "contact" else 0
    c.damping_translational = dmp.translational
    c.damping_rotational = dmp.rotational
    c.integrator = _INTEGRATORS[num.integrator]
    c.rho_inf = num.rho_inf
    c.rho_inf_lateral = num.rho_inf_lateral
    c.rtol = num.rtol
    c.atol_position = num.atol_position
    c.atol_rotation = num.atol_rotation
    c.dt_initial = num.dt_initial
    c.dt_min = num.dt_min
    c.dt_max = num.dt_max
    c.dt_explicit = num.explicit_dt
    c.max_newton_iterations = num.max_newton_iterations
    c.newton_tol = num.newton_tol
    # the analytic Newton matrix; 1 (finite differences) is for verification only, through
    # RodModel(core_overrides={"newton_matrix": 1})
    c.newton_matrix = 0
    return c


def _core_layout(
    params: DrillStringParams,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64], NDArray[np.float64]]:
    """The core's string layout: elements (n, 6), nodes (n + 1, 2), stabiliser nodes (m,) and
    stabilisers (m, 3), as documented in solver/src/bindings.cpp."""
    s = params.string
    el = s.element_properties()
    elements = np.column_stack(
        [el[k] for k in ("length", "area", "second_moment", "density")]
        + [el["youngs_modulus"], el["shear_modulus"]]
    )
    nodes = np.column_stack(params.node_wall_contact())
    stab_nodes = s.stabiliser_nodes.astype(np.int64)
    stabilisers = np.array(
        [[st.clearance, st.stiffness, params.hole_radius - st.clearance] for st in s.stabilisers],
        dtype=float,
    ).reshape(-1, 3)
    return (
        np.ascontiguousarray(elements, dtype=float),
        np.ascontiguousarray(nodes, dtype=float),
        np.ascontiguousarray(stab_nodes),
        np.ascontiguousarray(stabilisers),
    )


def imperfection(params: DrillStringParams) -> NDArray[np.float64]:
    """Seeded lateral imperfection of the nodes, shape (n_elements + 1, 2), in metres.

    A sum of the first five sine modes of the string (zero at both ends) with normally
    distributed coefficients decaying as 1/k, scaled so that the largest component equals
    ``numerics.imperfection_amplitude``. The same seed gives the same shape.
    """
    n = params.string.n_elements
    amp = params.numerics.imperfection_amplitude
    imp = np.zeros((n + 1, 2))
    if amp == 0.0:
        return imp
    rng = np.random.default_rng(params.numerics.imperfection_seed)
    if params.string.sections:
        s = params.string.node_depths / params.string.node_depths[-1]
    else:
        s = np.linspace(0.0, 1.0, n + 1)
    for k in range(1, 6):
        imp += np.outer(np.sin(k * np.pi * s), rng.normal(size=2)) / k
    peak = np.abs(imp).max()
    return imp * (amp / peak) if peak > 0 else imp


def _monitor_points(params: DrillStringParams) -> tuple[NDArray[np.int32], NDArray[np.float64]]:
    n = params.string.n_elements
    depths = np.asarray(params.numerics.monitor_depths, dtype=float)
    if not params.string.sections:
        pos = depths / params.string.element_length
        nodes = np.minimum(np.floor(pos).astype(np.int32), n - 1)
        return nodes.astype(np.int32), (pos - nodes).astype(float)
    s = params.string.node_depths
    nodes = np.clip(np.searchsorted(s, depths, side="right") - 1, 0, n - 1)
    weights = np.clip((depths - s[nodes]) / (s[nodes + 1] - s[nodes]), 0.0, 1.0)
    return nodes.astype(np.int32), weights.astype(float)


class RodModel:
    """One drill-string model instance: compiled core, state and output buffer.

    Most users call :func:`simulate`. The model object is for verification and
    experiments: it exposes the state arrays: node positions ``x`` (n+1, 3) and velocities
    ``v`` (n+1, 3); unit quaternions ``q`` (n+1, 4) and spatial angular velocities ``w``
    (n+1, 3) of the rotating links (0: top drive, e+1: element e, which carries the bit
    for e = n-1).

    Parameters
    ----------
    params : DrillStringParams
        Validated parameter set; ``numerics.t_end`` and ``output_dt`` define the grid.
    core_overrides : mapping, optional
        Raw fields of the compiled core's configuration to override after the mapping from
        ``params`` (for verification set-ups the parameter classes deliberately reject,
        such as a top drive clamped by a huge inertia). Not checked by the parameter
        classes; the core still refuses NaN, non-positive steps, tolerances or geometry and
        inconsistent step ranges (``ValueError`` naming the field).
    """

    def __init__(
        self, params: DrillStringParams, *, core_overrides: dict[str, float] | None = None
    ) -> None:
        check_simulation_memory(params)
        self.params = params
        config = _core_config(params)
        for name, value in (core_overrides or {}).items():
            if name not in _core.CONFIG_FIELDS:
                raise ValueError(f"unknown core configuration field {name!r}")
            if name == "n_elements":
                raise ValueError(
                    f"core_overrides cannot change {name!r}: the buffers follow "
                    "params.string; change the parameters instead"
                )
            setattr(config, name, value)
        self._rod = _core.Rod(config, *_core_layout(params), _core_centreline(params))
        self._rod.init_static(np.ascontiguousarray(imperfection(params)))
        if not params.well.is_vertical:
            # the string lying in its curved hole: the frictionless soft-string guess
            guess = static_guess(params)
            self._rod.init_state(
                np.ascontiguousarray(guess.x), np.ascontiguousarray(guess.q), guess.hook_load
            )
            # relaxed to equilibrium with the bending stiffness (friction off); a guess that
            # does not converge is kept as it is (the run then starts with a small transient)
            self._rod.relax_static(_RELAX_TOL, _RELAX_ITERATIONS)
        self.t = np.ascontiguousarray(params.numerics.output_times, dtype=float)
        self._nodes, self._weights = _monitor_points(params)
        self._rod.set_output(self.t, self._nodes, self._weights)

    @property
    def core(self) -> _core.Rod:
        """The compiled rod object (advance, state access, counters).

        It keeps no reference to caller memory: it checks and copies what it is given
        (float64, C order, exact shapes, else ``ValueError``), returns new arrays, and owns its
        output buffer (``core.output``, a read-only view that stays valid on its own). A call
        while another thread advances the same rod raises ``RuntimeError``.
        """
        return self._rod

    def get_state(self) -> dict[str, NDArray[np.float64]]:
        """Copies of the state arrays ``x``, ``v``, ``q``, ``w`` (shapes in the class doc)."""
        x, v, q, w = self._rod.get_state()
        return {"x": x, "v": v, "q": q, "w": w}

    def set_state(
        self,
        *,
        x: NDArray[np.float64] | None = None,
        v: NDArray[np.float64] | None = None,
        q: NDArray[np.float64] | None = None,
        w: NDArray[np.float64] | None = None,
    ) -> None:
        """Replace parts of the state; accelerations are made consistent with it."""
        cur = self.get_state()
        new = {
            k: np.ascontiguousarray(val if val is not None else cur[k], dtype=float)
            for k, val in (("x", x), ("v", v), ("q", q), ("w", w))
        }
        for k in new:
            if new[k].shape != cur[k].shape:
                raise ValueError(f"state array {k!r} must have shape {cur[k].shape}")
        self._rod.set_state(new["x"], new["v"], new["q"], new["w"])

    def run(
        self,
        t_end: float | None = None,
        *,
        progress: Callable[[float, float], None] | None = None,
        chunk: float | None = None,
    ) -> int:
        """Integrate up to ``t_end`` (default: the end of the output grid); returns status.

        The run stops with ``_core.STATUS_STEP_BUDGET`` once the rod has made
        :func:`step_budget` step attempts since it was built, and with
        ``_core.STATUS_WALL_BUDGET`` after ``numerics.max_wall_time`` seconds in this call.
        Ctrl-C raises ``KeyboardInterrupt`` within about 0.1 s; the rod stays usable.
        """
        t_final = float(self.t[-1]) if t_end is None else min(float(t_end), float(self.t[-1]))
        step = chunk if chunk is not None else max(t_final / 100.0, 0.1)
        max_steps = step_budget(self.params)
        max_wall = self.params.numerics.max_wall_time
        start = time.perf_counter()
        status = _core.STATUS_RUNNING
        t_stop = self._rod.time
        while status == _core.STATUS_RUNNING and self._rod.time < t_final - 1e-12:
            t_stop = min(t_stop + step, t_final)
            wall_left = max_wall - (time.perf_counter() - start)
            if wall_left <= 0.0:
                return int(_core.STATUS_WALL_BUDGET)
            status = self._rod.advance(
                t_stop, max_steps, wall_left if math.isfinite(wall_left) else -1.0
            )
            if progress is not None:
                progress(min(self._rod.time, t_final), t_final)
        return int(status) if status != _core.STATUS_RUNNING else _core.STATUS_OK

    def channels(self) -> dict[str, NDArray[np.float64]]:
        """Output buffer split into named channels (rows not yet reached are NaN)."""
        out = self._rod.output
        assert out is not None  # set in __init__
        ns = len(_SCALAR_NAMES)
        ch = {name: out[:, i].copy() for i, name in enumerate(_SCALAR_NAMES)}
        ch["lateral_x"] = out[:, ns::2].copy()
        ch["lateral_y"] = out[:, ns + 1 :: 2].copy()
        return ch

    def failure_location(self) -> str:
        i = self._rod.failure_index
        if i < 0:
            return "no location (global step-size failure)"
        depth = self.params.string.node_depths[min(i, self.params.string.n_elements)]
        return f"node/element {i} (about {depth:.0f} m below the top drive)"


def _budget_error(model: RodModel, status: int, wall: float) -> SimulationError:
    rod, num = model.core, model.params.numerics
    cnt = rod.counters
    done = cnt["steps"] + cnt["rejected"]
    t = float(rod.time)
    head = (
        f"simulation stopped at t = {t:.4f} s of {float(model.t[-1]):g} s (a1 = "
        f"{model.params.bit_torque.a1:.6g} m/s): "
    )
    cost = (
        f"{cnt['steps']} steps and {cnt['rejected']} rejected attempts in {wall:.1f} s of wall "
        f"time, last step {rod.dt:.3g} s"
    )
    if status == _core.STATUS_STEP_BUDGET:
        what = (
            f"the step budget of {step_budget(model.params)} step attempts is used up "
            f"({'numerics.max_steps' if num.max_steps > 0 else 'the default budget'}; {cost}). "
            "Raise numerics.max_steps if the run is meant to take that many steps"
        )
    else:
        what = (
            f"the wall-clock budget numerics.max_wall_time = {num.max_wall_time:g} s is used up "
            f"({done} step attempts; {cost}). Raise numerics.max_wall_time"
        )
    return SimulationError(
        head + what + "; steps that small usually mean a contact too stiff for the time "
        "integration (borehole.wall_stiffness, borehole.clearance, bit.rock_stiffness) or "
        "tolerances tighter than needed.",
        status=status,
        time=t,
        location="",
    )


def simulate(
    params: DrillStringParams,
    *,
    a1: float | None = None,
    t_end: float | None = None,
    progress: Callable[[float, float], None] | None = None,
    core_overrides: dict[str, float] | None = None,
) -> SimulationResult:
    """Simulate the drill-string from static equilibrium; return channels on the output grid.

    Parameters
    ----------
    params : DrillStringParams
        The model and numerics (e.g. :func:`uqdrill.params.paper_parameters`).
    a1 : float, optional
        Overrides ``params.bit_torque.a1`` (m/s), the Tucker-Wang Stribeck parameter.
    t_end : float, optional
        Overrides ``params.numerics.t_end`` (s); must be a multiple of ``output_dt``.
    progress : callable, optional
        Called as ``progress(t_done, t_end)`` about a hundred times during the run.
    core_overrides : mapping, optional
        Raw fields of the compiled core's configuration, as in :class:`RodModel` (for
        verification, e.g. ``{"newton_matrix": 1}``: the Newton matrix by finite differences).

    Returns
    -------
    SimulationResult
        A run whose contact penetration exceeds
        `uqdrill.simulation._result.PENETRATION_LIMIT` of ``borehole.clearance`` completes
        flagged: ``warnings`` (and ``message``) say so.

    Raises
    ------
    SimulationError
        If the run diverges or produces non-finite values (says when and where), or uses up
        its step budget (:func:`step_budget`, ``numerics.max_steps``) or its wall-clock
        budget (``numerics.max_wall_time``); ``status`` says which.
    uqdrill._limits.MemoryBudgetError
        A ``ValueError``: the run would need more than :data:`MAX_SIMULATION_BYTES` or the
        memory budget (checked before allocating; the message gives the size, the hint what
        to change).
    KeyboardInterrupt
        On Ctrl-C, within about 0.1 s.

    Examples
    --------
    >>> import dataclasses
    >>> from uqdrill.params import paper_parameters
    >>> p = paper_parameters()
    >>> p = dataclasses.replace(p, string=dataclasses.replace(p.string, n_elements=10),
    ...     analysis=dataclasses.replace(p.analysis, analysis_start=0.0))
    >>> r = simulate(p, t_end=2.0)
    >>> r.t.shape, r.success
    ((21,), True)
    """
    if a1 is not None:
        params = params.with_a1(float(a1))
    if t_end is not None:
        params = dataclasses.replace(
            params, numerics=dataclasses.replace(params.numerics, t_end=float(t_end))
        )
    model = RodModel(params, core_overrides=core_overrides)
    start = time.perf_counter()
    status = model.run(progress=progress)
    wall = time.perf_counter() - start
    rod = model.core
    if status in _BUDGET_STATUS:
        raise _budget_error(model, status, wall)
    if status != _core.STATUS_OK:
        text = _STATUS_TEXT.get(status, f"status {status}")
        where = model.failure_location()
        raise SimulationError(
            f"simulation failed at t = {rod.failure_time:.4f} s (a1 = "
            f"{params.bit_torque.a1:.6g} m/s): {text}; at {where}. Try a smaller "
            "numerics.dt_max or tighter tolerances, or check the parameters.",
            status=status,
            time=float(rod.failure_time),
            location=where,
        )
    ch = model.channels()
    for name, values in ch.items():
        if not np.all(np.isfinite(values)):
            raise SimulationError(
                f"channel {name!r} holds non-finite values after a run reported as complete",
                status=_core.STATUS_NONFINITE,
                time=float(rod.time),
            )
    an = params.analysis
    stick = analyse_bit_speed(
        model.t,
        ch["bit_speed"],
        threshold=an.stick_threshold,
        window=(an.analysis_start, float(model.t[-1])),
    )
    cnt = rod.counters
    clearance = float(params.borehole.clearance)
    flag = penetration_warning(float(rod.max_penetration), clearance)
    flags = (flag,) if flag else ()
    return SimulationResult(
        t=model.t.copy(),
        channels=ch,
        monitor_depths=np.asarray(params.numerics.monitor_depths, dtype=float),
        a1=float(params.bit_torque.a1),
        stick=stick,
        status=0,
        message="success" + "".join(f"; warning: {w}" for w in flags),
        n_steps=int(cnt["steps"]),
        n_rejected=int(cnt["rejected"]),
        n_newton=int(cnt["newton_iterations"]),
        n_jacobian=int(cnt["jacobians"]),
        n_residual=int(cnt["residuals"]),
        wall_time=wall,
        max_penetration=float(rod.max_penetration),
        integrator=params.numerics.integrator,
        extras={"hook_load": float(rod.hook_load), "rock_depth": float(rod.rock_depth)},
        clearance=clearance,
        warnings=flags,
    )
