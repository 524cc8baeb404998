"""Soft-string torque and drag (Johancsik, Friesen & Dawson, SPE-11380) along a well path.

The string is a cable lying on the wall of the curved hole: no bending stiffness, contact all
along, the axial force carried along the centreline. An element of length ``dL`` between MDs
``a`` (top) and ``b`` (bottom), with unit tangents ``t_a`` and ``t_b``, buoyed weight ``W = w dL``
and axial force ``F_b`` at its bottom (tension positive), presses on the wall with

    N = | F_b (t_b - t_a) + W (e_z - (e_z . t) t) |,   t = (t_a + t_b) / |t_a + t_b|,

the vector form of Johancsik's ``N = sqrt((F dphi sin a)^2 + (F da - W sin a)^2)``
(``da``, ``dphi``: the element's increase of inclination and azimuth downhole; tension pulls the
string to the inside of a bend, its weight to the low side, so the two in-plane terms
subtract in a build). The force at its top and the torque there are then

    F_a = F_b + W cos(a) + s mu N,   M_a = M_b + mu r N (rotating),

with ``s = +1`` picking up (the string moves up, friction acts down), ``-1`` slacking off, and
``0`` rotating (the friction is all circumferential: the contact point slides round the pipe
much faster than along it). The recurrence runs from the bit to the surface; it is first order
in the element length (``F_b`` stands for the element's force).

Mode ``"moving"`` splits the friction by the direction of the contact point's sliding velocity
when the string moves along the hole at ``v`` (positive down) and turns at ``omega``: with the
sliding speed ``u = sqrt(v^2 + (omega r)^2)`` and the law's regularisation speed ``e``
(``|f| = mu N u / sqrt(u^2 + e^2)``, the core's; 0 for Coulomb),

    F_a = F_b + W cos(a) - mu N v / sqrt(u^2 + e^2) - c v dL,
    M_a = M_b + mu r N omega r / sqrt(u^2 + e^2),

``c`` a viscous drag per unit length (the core's translational damping). With
``lateral_friction`` the circumferential friction takes its share of the lateral load (the pipe
climbs the wall): ``N = |n| / sqrt(1 + (mu omega r / sqrt(u^2 + e^2))^2)`` instead of Johancsik's
``N = |n|``. At ``omega = 0`` and ``e = c = 0`` it is ``"pick_up"`` / ``"slack_off"`` exactly.

The tests hold an independent reimplementation (the differential form integrated by an ODE
solver) and the closed forms: a vertical well has no wall friction, a straight inclined section
gives ``F = F0 + w L (cos a +- mu sin a)``, a weightless arc the capstan ``F = F0 exp(mu theta)``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from uqdrill.params._model import DrillStringParams
from uqdrill.params._units import ImplausibleParameterError, implausible_allowed
from uqdrill.params._well import WellPath, WellPathError

__all__ = [
    "DEVIATED_PENETRATION_LIMIT",
    "DEVIATED_PENETRATION_TARGET",
    "SoftStringResult",
    "check_wall_stiffness",
    "soft_string",
    "soft_string_of",
    "static_side_force",
    "wall_stiffness_for",
]

#: A deviated well's static wall penetration ``q_max / wall_stiffness`` (the soft string's
#: largest side force per unit length over the penalty stiffness) allowed, as a fraction of the
#: clearance: above it `check_wall_stiffness` refuses the run (the result's own warning,
#: ``uqdrill.simulation._result.PENETRATION_LIMIT``, flags the same fraction reached in motion).
DEVIATED_PENETRATION_LIMIT = 0.25
#: The fraction of the clearance `wall_stiffness_for` aims at (data/wall_friction_study.json:
#: at it the torsional QoIs of the 3 000 m J well agree with ten times the stiffness).
DEVIATED_PENETRATION_TARGET = 0.05

_MODES = ("rotating", "pick_up", "slack_off", "moving")
_SIGN = {"rotating": 0.0, "pick_up": 1.0, "slack_off": -1.0, "moving": 0.0}

#: A quantity along the string: a constant, or a function of MD (m) returning one value per MD.
AlongString = float | Callable[[NDArray[np.float64]], NDArray[np.float64]]


@dataclass(frozen=True)
class SoftStringResult:
    """Axial force, torque and wall contact of a soft-string model.

    Attributes
    ----------
    md : ndarray, shape (m + 1,)
        Ends of the elements (m), from the surface (``md[0]``) to the bit (``md[-1]``).
    tension : ndarray, shape (m + 1,)
        Axial force at the element ends (N), tension positive.
    torque : ndarray, shape (m + 1,)
        Torque in the string at the element ends (N m).
    normal_force : ndarray, shape (m,)
        Wall contact force of each element (N): per unit length, divide by ``diff(md)``.
    mode : {"rotating", "pick_up", "slack_off", "moving"}
        What the string does.
    friction : float
        The Coulomb coefficient used.
    """

    md: NDArray[np.float64]
    tension: NDArray[np.float64]
    torque: NDArray[np.float64]
    normal_force: NDArray[np.float64]
    mode: str
    friction: float

    @property
    def hook_load(self) -> float:
        """Axial force at the surface (N): the hook load less the travelling block's weight."""
        return float(self.tension[0])

    @property
    def surface_torque(self) -> float:
        """Torque at the surface (N m)."""
        return float(self.torque[0])


def _along(value: AlongString, md: NDArray[np.float64], name: str) -> NDArray[np.float64]:
    if callable(value):
        out = np.asarray(value(md), dtype=float)
        if out.shape != md.shape:
            raise ValueError(f"{name}(md) must return one value per MD, shape {md.shape}")
    else:
        out = np.full(md.shape, float(value))
    if not np.all(np.isfinite(out)):
        raise ValueError(f"{name} must be finite along the string")
    return out


def soft_string(
    path: WellPath,
    *,
    md_bit: float,
    weight: AlongString,
    friction: float,
    radius: AlongString = 0.0,
    mode: Literal["rotating", "pick_up", "slack_off", "moving"] = "rotating",
    bit_force: float = 0.0,
    bit_torque: float = 0.0,
    element_length: float = 1.0,
    axial_speed: float = 0.0,
    rotary_speed: float = 0.0,
    regularisation: float = 0.0,
    drag: float = 0.0,
    lateral_friction: bool = False,
) -> SoftStringResult:
    """Torque and drag of a soft string from the bit at ``md_bit`` to the surface.

    Parameters
    ----------
    path : WellPath
        The hole's centreline; it must reach ``md_bit`` and start at the surface (MD 0 or its
        first station).
    md_bit : float
        Measured depth of the bit (m).
    weight : float or callable
        Buoyed weight per unit length (N/m), a constant or ``weight(md)`` (e.g. a stepped
        string's ``rho A g (1 - rho_mud / rho)``).
    friction : float
        Coulomb coefficient mu of string on wall, >= 0.
    radius : float or callable
        Lever arm of the wall friction (m): the outer radius of the pipe (or of its tool
        joints) in contact.
    mode : {"rotating", "pick_up", "slack_off"}
        Rotating (off or on bottom: torque, no axial drag), picking up or slacking off
        (drag, no torque).
    bit_force : float
        Axial force at the bit (N), tension positive: 0 off bottom, ``-WOB`` on bottom.
    bit_torque : float
        Torque at the bit (N m).
    element_length : float
        Largest element length (m); the stations of the path are element ends.
    axial_speed, rotary_speed : float
        Mode ``"moving"`` only: the string's speed along the hole (m/s, positive down:
        slacking off) and its rotary speed (rad/s).
    regularisation : float
        Mode ``"moving"`` only: the friction law's regularisation speed (m/s, >= 0).
    drag : float
        Mode ``"moving"`` only: viscous drag per unit length (N s/m^2, >= 0), an axial force
        ``drag * axial_speed`` per metre against the motion.
    lateral_friction : bool
        Mode ``"moving"`` only: the circumferential friction carries part of the lateral load
        (module docstring).

    Returns
    -------
    SoftStringResult

    Examples
    --------
    A straight hole at 60 degrees: the hook load picking up is ``w L (cos a + mu sin a)``.

    >>> path = WellPath([0.0, 1000.0], [math.pi / 3] * 2, [0.0, 0.0])
    >>> r = soft_string(path, md_bit=1000.0, weight=300.0, friction=0.2, mode="pick_up")
    >>> round(r.hook_load, 6) == round(300e3 * (0.5 + 0.2 * math.sqrt(3) / 2), 6)
    True
    """
    if mode not in _MODES:
        raise ValueError(f"soft-string mode {mode!r} is not one of {', '.join(_MODES)}")
    if not (math.isfinite(friction) and friction >= 0.0):
        raise ValueError(f"friction must be a Coulomb coefficient >= 0, got {friction!r}")
    if not element_length > 0.0:
        raise ValueError(f"element_length must be > 0 m, got {element_length!r}")
    for name, value in (("regularisation", regularisation), ("drag", drag)):
        if not (math.isfinite(value) and value >= 0.0):
            raise ValueError(f"{name} must be finite and >= 0, got {value!r}")
    for name, value in (("axial_speed", axial_speed), ("rotary_speed", rotary_speed)):
        if not math.isfinite(value):
            raise ValueError(f"{name} must be finite, got {value!r}")
    moving = mode == "moving"
    if moving and axial_speed == 0.0 and rotary_speed == 0.0 and regularisation == 0.0:
        raise ValueError(
            "mode 'moving' needs a sliding direction: a non-zero axial_speed or rotary_speed "
            "(or a regularisation > 0, with which a string at rest has no friction)"
        )
    top = path.md_start
    if not top < md_bit <= path.md_end * (1.0 + 1e-12):
        raise WellPathError(
            f"the bit at md {md_bit!r} m is not on the well path [{top:g}, {path.md_end:g}] m"
        )
    n = max(1, math.ceil((md_bit - top) / element_length))
    inner = path.md[(path.md > top) & (path.md < md_bit)]
    md = np.unique(np.concatenate([np.linspace(top, md_bit, n + 1), inner]))
    t = np.atleast_2d(path.tangent(np.minimum(md, path.md_end)))
    mid = 0.5 * (md[1:] + md[:-1])
    dl = np.diff(md)
    w = _along(weight, mid, "weight") * dl
    r = _along(radius, mid, "radius")
    t_mean = t[:-1] + t[1:]
    t_mean /= np.linalg.norm(t_mean, axis=1)[:, None]
    cos_a = t_mean[:, 2]
    g_perp = np.column_stack([-cos_a * t_mean[:, 0], -cos_a * t_mean[:, 1], 1.0 - cos_a**2])
    turn = t[1:] - t[:-1]
    sign = _SIGN[mode]
    m = len(dl)
    tension = np.empty(m + 1)
    torque = np.empty(m + 1)
    normal = np.empty(m)
    tension[m], torque[m] = float(bit_force), float(bit_torque)
    if moving:
        # friction per unit normal force, along the hole (positive: against a downward
        # motion, i.e. it pulls up) and round the pipe
        slide = np.sqrt(axial_speed**2 + (rotary_speed * r) ** 2 + regularisation**2)
        mu_axial = friction * axial_speed / slide
        mu_round = friction * rotary_speed * r / slide
        climb = np.sqrt(1.0 + mu_round**2) if lateral_friction else np.ones(len(dl))
        viscous = drag * axial_speed * dl
    for j in range(m - 1, -1, -1):
        f_b = tension[j + 1]
        nv = f_b * turn[j] + w[j] * g_perp[j]
        if moving:
            normal[j] = math.sqrt(float(nv @ nv)) / climb[j]
            tension[j] = f_b + w[j] * cos_a[j] - mu_axial[j] * normal[j] - viscous[j]
            torque[j] = torque[j + 1] + mu_round[j] * r[j] * normal[j]
            continue
        normal[j] = math.sqrt(float(nv @ nv))
        tension[j] = f_b + w[j] * cos_a[j] + sign * friction * normal[j]
        torque[j] = torque[j + 1] + (friction * r[j] * normal[j] if sign == 0.0 else 0.0)
    return SoftStringResult(
        md=md, tension=tension, torque=torque, normal_force=normal, mode=mode, friction=friction
    )


def soft_string_of(
    params: DrillStringParams,
    *,
    mode: Literal["rotating", "pick_up", "slack_off", "moving"] = "rotating",
    on_bottom: bool = False,
    bit_torque: float = 0.0,
    mud_density: float = 0.0,
    element_length: float = 1.0,
    rotary_speed: float | None = None,
    lateral_friction: bool = False,
) -> SoftStringResult:
    """:func:`soft_string` of a parameter set: its well path, string and wall friction.

    The weight per unit length is each section's ``rho A g (1 - mud_density / rho)`` (the
    Cosserat model has no mud: ``mud_density = 0``, the default, is its weight), the friction
    lever arm each section's ``r_ext``, the friction ``borehole.wall_friction``, and the bit at
    MD ``string.length``: off bottom (no axial force) or on bottom at ``bit_torque.wob``.
    ``bit_torque`` is the torque at the bit (N m; e.g. the Tucker-Wang torque at the target
    speed).

    Mode ``"moving"`` is the core's steady motion: the string moves at
    ``top_drive.axial_speed`` and turns at ``rotary_speed`` (default
    ``top_drive.omega_target``; 0 for a string that does not turn), with the core's
    ``borehole.friction_regularisation`` and its translational damping as the viscous drag.
    """
    props = params.string.element_properties()
    ends = np.concatenate([[0.0], np.cumsum(props["length"])])
    weight_elem = props["density"] * props["area"] * params.string.gravity
    weight_elem = weight_elem * (1.0 - mud_density / props["density"])

    def per_md(values: NDArray[np.float64]) -> Callable[[NDArray[np.float64]], NDArray[np.float64]]:
        def at(md: NDArray[np.float64]) -> NDArray[np.float64]:
            k = np.clip(np.searchsorted(ends, md, side="right") - 1, 0, len(values) - 1)
            out: NDArray[np.float64] = values[k]
            return out

        return at

    moving: dict[str, Any] = {}
    if mode == "moving":
        moving = {
            "axial_speed": params.top_drive.axial_speed,
            "rotary_speed": params.top_drive.omega_target if rotary_speed is None else rotary_speed,
            "regularisation": params.borehole.friction_regularisation,
            "drag": params.damping.translational,
            "lateral_friction": lateral_friction,
        }
    return soft_string(
        params.well_path(),
        md_bit=params.string.length,
        weight=per_md(weight_elem),
        friction=params.borehole.wall_friction,
        radius=per_md(props["r_ext"]),
        mode=mode,
        bit_force=-params.bit_torque.wob if on_bottom else 0.0,
        bit_torque=bit_torque,
        element_length=element_length,
        **moving,
    )


def static_side_force(params: DrillStringParams, *, element_length: float = 10.0) -> float:
    """The largest static side force per unit length (N/m) on the wall of a deviated well: the
    soft string's ``normal_force / dL`` (no friction), off bottom and on bottom at the WOB,
    whichever is larger (0 in a vertical well)."""
    if params.well.is_vertical:
        return 0.0
    worst = 0.0
    for on_bottom in (False, True):
        r = soft_string_of(params, on_bottom=on_bottom, element_length=element_length)
        worst = max(worst, float(np.max(r.normal_force / np.diff(r.md))))
    return worst


def wall_stiffness_for(
    params: DrillStringParams, fraction: float = DEVIATED_PENETRATION_TARGET
) -> float:
    """The wall stiffness (N/m^2) at which the static side force of `static_side_force`
    presses the string ``fraction`` of the clearance into the wall, rounded up to two
    significant digits (the smallest clearance of the nodes; 0 in a vertical well)."""
    if not 0.0 < fraction < 1.0:
        raise ValueError(f"fraction must lie in (0, 1), got {fraction!r}")
    q = static_side_force(params)
    if q == 0.0:
        return 0.0
    clearance = float(np.min(params.node_wall_contact()[0]))
    k = q / (fraction * clearance)
    digits = 10.0 ** (math.floor(math.log10(k)) - 1)
    return math.ceil(k / digits) * digits


def check_wall_stiffness(params: DrillStringParams) -> None:
    """Refuse a deviated well whose wall stiffness lets the static side force press the string
    more than `DEVIATED_PENETRATION_LIMIT` of the clearance into the wall
    (:class:`~uqdrill.params.ImplausibleParameterError`, naming the stiffness to use); vertical
    wells and sets built inside :func:`~uqdrill.params.allow_implausible` pass."""
    if params.well.is_vertical or getattr(params, "_implausible_allowed", False):
        return
    if implausible_allowed():
        return
    q = static_side_force(params)
    clearance = float(np.min(params.node_wall_contact()[0]))
    k = params.borehole.wall_stiffness
    if q / k <= DEVIATED_PENETRATION_LIMIT * clearance:
        return
    raise ImplausibleParameterError(
        f"BoreholeParams.wall_stiffness={k!r} N/m^2 lets the soft string's largest static side "
        f"force, {q:.4g} N/m, press the string {1e3 * q / k:.3g} mm into the wall, "
        f"{100 * q / (k * clearance):.0f} % of the clearance ({1e3 * clearance:.3g} mm; "
        f"refused above {100 * DEVIATED_PENETRATION_LIMIT:.0f} %): the wall contact would not "
        f"be resolved. Set borehole.wall_stiffness >= {wall_stiffness_for(params):.2g} N/m^2 "
        f"({100 * DEVIATED_PENETRATION_TARGET:.0f} % of the clearance; "
        "uqdrill.params.wall_stiffness_for(params))"
    )
