"""The engineer's torsional shortcut of a deviated well: a 1-D torsional string with the wall
friction lumped from the soft-string contact forces.

The string is the chain of rotational degrees of freedom of the Cosserat core, about the hole's
axis only: the top drive (inertia ``J_top``, the PI speed controller), one link per element
(inertia ``rho Ip L_e``; the last carries the bit's ``J_bit``) and the joints between them with
the core's torsional stiffness (``G Ip / l`` of the pieces of elements in series, joints
summing to the string length, so that the end-to-end compliance is the continuum's). The loads
are the core's torsional ones:

- top drive: ``T = kp (Omega - w_top) + ki (Omega t - phi_top)`` (solver/src/loads.cpp);
- mud damping ``c_rot L_e w`` on every element link (``damping.rotational``);
- bit: the Tucker-Wang torque of the bit speed at ``F = WOB`` (the Cosserat runs it is
  compared with use ``force_source = "wob"``);
- wall: on element ``e`` the Coulomb torque ``mu N_e r_e v / sqrt(v^2 + v_reg^2)``, ``v = r_e w``
  the pipe's surface speed and ``v_reg`` the core's regularisation speed
  (``borehole.friction_regularisation``), ``N_e`` the soft string's wall contact force on the
  element's MD interval (:func:`uqdrill.params.soft_string_of`, on bottom at the WOB).

Time stepping: generalized-alpha (Chung & Hulbert) at a fixed step with the core's spectral
radius ``numerics.rho_inf``, Newton on the tridiagonal matrix of the chain. Several strings of
one mesh run together as one block-diagonal system (:func:`simulate_torsional_batch`), which is
how the study bisects many cases at the cost of one. The run starts, as the core's, from rest
with no twist at ``t = 0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.linalg.lapack import dgtsv as _gtsv

import uqdrill.params as _params
import uqdrill.simulation as _simulation

__all__ = [
    "TorsionalResult",
    "TorsionalString",
    "natural_frequencies",
    "simulate_torsional",
    "simulate_torsional_batch",
    "sustained",
    "torsional_string",
]

#: Fixed time step of the shortcut (s): the study's runs; ``dt`` and ``dt / 2`` agree to the
#: figures stated in the tests.
DEFAULT_DT = 0.02


@dataclass(frozen=True)
class TorsionalString:
    """The torsional chain of one parameter set (arrays top to bottom, ``n + 1`` links).

    Attributes
    ----------
    inertia : ndarray, shape (n + 1,)
        Rotary inertia of the links (kg m^2): top drive, elements (the last with the bit's).
    stiffness : ndarray, shape (n,)
        Torsional stiffness of the joints between links k and k + 1 (N m/rad).
    damping : ndarray, shape (n + 1,)
        Viscous torque per angular speed of every link (N m s/rad).
    wall_torque : ndarray, shape (n + 1,)
        Coulomb wall-friction torque of every link (N m): ``mu N_e r_e`` (0 on the top drive).
    reg_speed : ndarray, shape (n + 1,)
        Angular speed of the friction's regularisation per link (rad/s): ``v_reg / r_e``.
    kp, ki, omega_target : float
        The top drive's PI law (N m s/rad, N m/rad, rad/s).
    bit : BitTorqueParams
        The Tucker-Wang law; evaluated at ``F = bit.wob``.
    normal_force : ndarray, shape (n,)
        The soft string's wall contact force of every element (N).
    """

    inertia: NDArray[np.float64]
    stiffness: NDArray[np.float64]
    damping: NDArray[np.float64]
    wall_torque: NDArray[np.float64]
    reg_speed: NDArray[np.float64]
    kp: float
    ki: float
    omega_target: float
    bit: Any
    normal_force: NDArray[np.float64] = field(repr=False)

    @property
    def n_links(self) -> int:
        return int(self.inertia.size)

    def stiffness_matrix(self) -> NDArray[np.float64]:
        """The chain's stiffness matrix (dense, ``(n + 1, n + 1)``; for modal checks)."""
        m = self.n_links
        k = np.zeros((m, m))
        for j, s in enumerate(self.stiffness):
            k[j, j] += s
            k[j + 1, j + 1] += s
            k[j, j + 1] -= s
            k[j + 1, j] -= s
        return k


def _joint_stiffness(length: NDArray[np.float64], gip: NDArray[np.float64]) -> NDArray[np.float64]:
    """The core's joint stiffness (solver/src/rod.cpp): joint k spans half of element k - 1
    and half of element k (the first: half of element 0; the last: half of element n - 2 and
    all of element n - 1), its compliance that of the pieces in series."""
    n = length.size
    out = np.empty(n)
    for k in range(n):
        first = k - 1 if k > 0 else k
        lo = 0.5 * length[k - 1] if k > 0 else 0.0
        hi = length[k] if k == n - 1 else 0.5 * length[k]
        compliance = lo / gip[first] + hi / gip[k]
        out[k] = 1.0 / compliance
    return out


def element_normal_forces(params: Any, *, element_length: float = 1.0) -> NDArray[np.float64]:
    """The soft string's wall contact force on every element's MD interval (N), on bottom at
    the WOB: its cumulative normal force interpolated at the element ends."""
    props = params.string.element_properties()
    ends = np.concatenate([[0.0], np.cumsum(props["length"])])
    if params.well.is_vertical:
        return np.zeros(ends.size - 1)
    ss = _params.soft_string_of(params, on_bottom=True, element_length=element_length)
    cum = np.concatenate([[0.0], np.cumsum(ss.normal_force)])
    at_ends = np.interp(ends, ss.md, cum)
    out: NDArray[np.float64] = np.diff(at_ends)
    return out


def torsional_string(params: Any, *, wall: bool = True) -> TorsionalString:
    """The torsional shortcut of ``params`` (a `uqdrill.params.DrillStringParams`).

    ``wall=False`` leaves the wall friction out (the vertical paper case has none anyway).
    """
    props = params.string.element_properties()
    length = props["length"]
    gip = props["shear_modulus"] * 2.0 * props["second_moment"]
    inertia = np.concatenate(
        [
            [params.top_drive.rotary_inertia],
            props["density"] * 2.0 * props["second_moment"] * length,
        ]
    )
    inertia[-1] += params.bit.rotary_inertia
    damping = np.concatenate([[0.0], params.damping.rotational * length])
    mu = float(params.borehole.wall_friction)
    normal = element_normal_forces(params) if wall and mu > 0.0 else np.zeros(length.size)
    r = props["r_ext"]
    wall_torque = np.concatenate([[0.0], mu * normal * r])
    reg_speed = np.concatenate([[1.0], params.borehole.friction_regularisation / r])
    td = params.top_drive
    return TorsionalString(
        inertia=inertia,
        stiffness=_joint_stiffness(length, gip),
        damping=damping,
        wall_torque=wall_torque,
        reg_speed=reg_speed,
        kp=float(td.kp),
        ki=float(td.ki),
        omega_target=float(td.omega_target),
        bit=params.bit_torque,
        normal_force=normal,
    )


def natural_frequencies(string: TorsionalString, count: int = 3) -> NDArray[np.float64]:
    """The lowest ``count`` non-zero natural frequencies (Hz) of the free chain (controller
    and every load off): the generalized eigenvalues of its stiffness and inertia."""
    from scipy.linalg import eigh

    k = string.stiffness_matrix()
    lam = eigh(k, np.diag(string.inertia), eigvals_only=True)
    lam = np.sort(lam)[1 : count + 1]  # the rigid rotation first
    out: NDArray[np.float64] = np.sqrt(np.maximum(lam, 0.0)) / (2.0 * math.pi)
    return out


@dataclass(frozen=True)
class TorsionalResult:
    """A run of the torsional shortcut.

    Attributes
    ----------
    t : ndarray, shape (n_t,)
        Output times (s).
    channels : dict of ndarray
        ``bit_speed``, ``top_speed`` (rad/s), ``top_torque`` (the controller's torque, N m),
        ``tob`` (N m), ``wall_torque`` (sum of the wall torques, N m), each ``(n_t,)``.
    a1 : float
        The law's a1 (m/s).
    stick : uqdrill.simulation.StickStats
        Stick statistics of ``bit_speed`` on the analysis window (the core's helper).
    n_steps, n_newton : int
        Time steps and Newton iterations (of the whole batch).
    """

    t: NDArray[np.float64]
    channels: dict[str, NDArray[np.float64]]
    a1: float
    stick: Any
    n_steps: int
    n_newton: int

    def __getitem__(self, name: str) -> NDArray[np.float64]:
        return self.channels[name]

    @property
    def sustained(self) -> bool:
        """A stick phase reaching into the last quarter of the analysis window."""
        return sustained(self.stick)


def sustained(stick: Any) -> bool:
    """Sustained stick-slip of a `StickStats`: a stick phase ending after ``t0 + 0.75 (t1 -
    t0)`` of its window (the sweep store's ``derived/sustained_stick_slip``)."""
    t0, t1 = stick.window
    ends = np.asarray(stick.starts, dtype=float) + np.asarray(stick.durations, dtype=float)
    return bool(np.any(ends > t0 + 0.75 * (t1 - t0)))


class _Batch:
    """``B`` chains of one mesh as one block-diagonal system of ``B (n + 1)`` unknowns."""

    def __init__(self, strings: list[TorsionalString], a1: NDArray[np.float64]) -> None:
        m = strings[0].n_links
        if any(s.n_links != m for s in strings):
            raise ValueError("the strings of one batch must have one mesh (equal link counts)")
        self.b, self.m = len(strings), m
        stack = lambda name: np.stack([getattr(s, name) for s in strings])  # noqa: E731
        self.inertia = stack("inertia")
        self.stiff = stack("stiffness")
        self.damping = stack("damping")
        self.wall = stack("wall_torque")
        self.reg = stack("reg_speed")
        col = lambda f: np.array([f(s) for s in strings], dtype=float)  # noqa: E731
        self.kp, self.ki = col(lambda s: s.kp), col(lambda s: s.ki)
        self.omega = col(lambda s: s.omega_target)
        self.a1 = np.asarray(a1, dtype=float)
        self.a2 = col(lambda s: s.bit.a2)
        self.a3 = col(lambda s: s.bit.a3)
        self.a4 = col(lambda s: s.bit.a4)
        self.a5 = col(lambda s: s.bit.a5)
        self.eps = col(lambda s: s.bit.epsilon)
        self.wob = col(lambda s: s.bit.wob)

    def tob(self, w: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Tucker-Wang torque at F = WOB and its derivative in the bit speed (the core's)."""
        e2 = self.eps**2
        s2 = w * w + e2
        s = np.sqrt(s2)
        lin = -self.a1 + self.a2 * self.wob
        w2 = w * w
        w3 = w2 * w
        s4 = s2 * s2
        t = lin * self.a4 * w3 / s4 + self.a3 * self.a4 * w3 / (s2 * s) + self.a5 * w / s
        dt = (
            lin * self.a4 * w2 * (3.0 * s2 - 4.0 * w2) / (s4 * s2)
            + 3.0 * self.a3 * self.a4 * w2 * e2 / (s4 * s)
            + self.a5 * e2 / (s2 * s)
        )
        return t, dt

    def forces(
        self, t: float, d: NDArray[np.float64], v: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], dict[str, Any]]:
        """Internal + external generalized force ``g(d, v)`` such that ``M a = -g``, and its
        diagonal derivatives in ``v`` and ``d`` (the stiffness's off-diagonals are constant)."""
        g = np.zeros_like(d)
        dv = np.zeros_like(d)
        dd = np.zeros_like(d)
        # joints
        tw = self.stiff * (d[:, :-1] - d[:, 1:])
        g[:, :-1] += tw
        g[:, 1:] -= tw
        # damping
        g += self.damping * v
        dv += self.damping
        # wall friction (regularised Coulomb, the core's law on the surface speed)
        root = np.sqrt(v * v + self.reg * self.reg)
        g += self.wall * v / root
        dv += self.wall * self.reg * self.reg / root**3
        # top drive
        top = self.kp * (self.omega - v[:, 0]) + self.ki * (self.omega * t - d[:, 0])
        g[:, 0] -= top
        dv[:, 0] += self.kp
        dd[:, 0] += self.ki
        # bit
        tob, dtob = self.tob(v[:, -1])
        g[:, -1] += tob
        dv[:, -1] += dtob
        wall = np.sum(self.wall * v / root, axis=1)
        return g, dv, dd, {"top_torque": top, "tob": tob, "wall_torque": wall}


def simulate_torsional_batch(
    strings: list[TorsionalString],
    a1: Any,
    *,
    t_end: float = 100.0,
    dt: float = DEFAULT_DT,
    output_dt: float = 0.1,
    rho_inf: float = 0.9,
    analysis_start: float = 20.0,
    stick_threshold: float = 3.5,
    newton_tol: float = 1e-9,
    max_newton: int = 25,
) -> list[TorsionalResult]:
    """Run ``len(strings)`` chains together (one ``a1`` each) from rest to ``t_end``.

    Parameters
    ----------
    strings : list of TorsionalString
        The chains, all of one mesh (:func:`torsional_string`).
    a1 : array_like, shape (len(strings),)
        The law's a1 of every run (m/s).
    t_end, dt, output_dt : float
        Simulated time, fixed step and output interval (s); ``output_dt`` a multiple of ``dt``.
    rho_inf : float
        Generalized-alpha's spectral radius at infinite frequency (the core's ``rho_inf``).
    analysis_start, stick_threshold : float
        The stick statistics' window start (s) and threshold (rad/s), as
        ``params.analysis``.
    newton_tol : float
        Newton stops when the largest angle correction is below it (rad).

    Returns
    -------
    list of TorsionalResult

    Raises
    ------
    RuntimeError
        When Newton fails even after the step is split 64 times.
    """
    a1 = np.broadcast_to(np.asarray(a1, dtype=float), (len(strings),)).copy()
    bt = _Batch(strings, a1)
    b, m = bt.b, bt.m
    per_out = round(output_dt / dt)
    if per_out < 1 or abs(per_out * dt - output_dt) > 1e-9 * output_dt:
        raise ValueError(f"output_dt={output_dt!r} must be a multiple of dt={dt!r}")
    n_out = round(t_end / output_dt)
    am = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0)
    af = rho_inf / (rho_inf + 1.0)
    gamma = 0.5 - am + af
    beta = 0.25 * (1.0 - am + af) ** 2
    d = np.zeros((b, m))
    v = np.zeros((b, m))
    g, _, _, info = bt.forces(0.0, d, v)
    a = -g / bt.inertia
    out = {k: np.empty((b, n_out + 1)) for k in ("bit_speed", "top_speed", *info)}

    def record(j: int, v: NDArray[np.float64], info: dict[str, Any]) -> None:
        out["bit_speed"][:, j] = v[:, -1]
        out["top_speed"][:, j] = v[:, 0]
        for k, val in info.items():
            out[k][:, j] = val

    record(0, v, info)
    counters = {"steps": 0, "newton": 0}

    def step(t: float, h: float, state: tuple[Any, ...]) -> tuple[Any, ...] | None:
        d, v, a, g_n, _ = state
        a_new = a.copy()
        ck, cv = (1.0 - af) * beta * h * h, (1.0 - af) * gamma * h
        lower = np.zeros((b, m))
        lower[:, :-1] = -ck * bt.stiff  # the joints' constant off-diagonals
        lower = lower.ravel()[:-1]
        base = (1.0 - am) * bt.inertia
        base[:, :-1] += ck * bt.stiff
        base[:, 1:] += ck * bt.stiff
        for _ in range(max_newton):
            counters["newton"] += 1
            d1 = d + h * v + h * h * ((0.5 - beta) * a + beta * a_new)
            v1 = v + h * ((1.0 - gamma) * a + gamma * a_new)
            g1, dv, dd, info = bt.forces(t + h, d1, v1)
            res = bt.inertia * ((1.0 - am) * a_new + am * a) + (1.0 - af) * g1 + af * g_n
            diag = base + cv * dv + ck * dd
            _, _, _, delta, ok = _gtsv(lower, diag.ravel(), lower, -res.ravel())
            if ok != 0 or not np.all(np.isfinite(delta)):
                return None
            a_new = a_new + delta.reshape(b, m)
            if float(np.max(np.abs(delta))) * beta * h * h < newton_tol:
                # the state of the converged increment; its forces are those of the last
                # iterate (they differ by less than the stiffness times newton_tol)
                d1 = d + h * v + h * h * ((0.5 - beta) * a + beta * a_new)
                v1 = v + h * ((1.0 - gamma) * a + gamma * a_new)
                return d1, v1, a_new, g1, info
        return None

    def advance(t: float, h: float, state: tuple[Any, ...], depth: int = 0) -> tuple[Any, ...]:
        got = step(t, h, state)
        if got is not None:
            counters["steps"] += 1
            return got
        if depth >= 6:
            raise RuntimeError(f"torsional shortcut: Newton failed at t = {t:.4f} s")
        half = advance(t, 0.5 * h, state, depth + 1)
        return advance(t + 0.5 * h, 0.5 * h, half, depth + 1)

    state: tuple[Any, ...] = (d, v, a, g, info)
    t = 0.0
    n_steps = n_out * per_out
    for k in range(1, n_steps + 1):
        state = advance(t, dt, state)
        t = k * dt
        if k % per_out == 0:
            record(k // per_out, state[1], state[4])
    times = np.round(np.arange(n_out + 1) * output_dt, 12)
    results = []
    for i in range(b):
        ch = {name: values[i].copy() for name, values in out.items()}
        stick = _simulation.analyse_bit_speed(
            times, ch["bit_speed"], threshold=stick_threshold, window=(analysis_start, t_end)
        )
        results.append(
            TorsionalResult(
                t=times,
                channels=ch,
                a1=float(a1[i]),
                stick=stick,
                n_steps=counters["steps"],
                n_newton=counters["newton"],
            )
        )
    return results


def simulate_torsional(
    params: Any,
    *,
    a1: float | None = None,
    t_end: float | None = None,
    dt: float = DEFAULT_DT,
    wall: bool = True,
) -> TorsionalResult:
    """One run of the torsional shortcut of ``params`` (its numerics' ``rho_inf``,
    ``output_dt``, ``t_end`` and its analysis window and stick threshold)."""
    a1_value = params.bit_torque.a1 if a1 is None else float(a1)
    num, an = params.numerics, params.analysis
    return simulate_torsional_batch(
        [torsional_string(params, wall=wall)],
        [a1_value],
        t_end=num.t_end if t_end is None else float(t_end),
        dt=dt,
        output_dt=num.output_dt,
        rho_inf=num.rho_inf,
        analysis_start=an.analysis_start,
        stick_threshold=an.stick_threshold,
    )[0]
