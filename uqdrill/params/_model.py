"""Parameter dataclasses of the drill-string model (SI units throughout).

Every section is a frozen, keyword-only dataclass validated at construction: a value
outside its allowed range raises :class:`ValueError` with a message that names the field,
its value and what is allowed. Real-valued fields accept any real number (``int``, numpy
scalars, ...) and are stored as ``float``; integer fields accept integers only.

The top-level object is :class:`DrillStringParams`; it also runs the checks that involve
more than one section (monitor depths inside the string, imperfection inside the
clearance, analysis window inside the simulated time, stick threshold below the target
speed).

Besides these hard checks, fields whose magnitude can be judged physically have a plausible
range for a real drill string (``uqdrill.params.plausible_range``); a value outside it raises
:class:`~uqdrill.params.ImplausibleParameterError` with the physical reason and the unit the
number was probably meant in. Deliberate non-drilling values (verification cases) are
built inside :func:`~uqdrill.params.allow_implausible`.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
import numbers
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from uqdrill.params._units import (
    _PLAUSIBLE,
    A1_MAX_OVER_A2_WOB,
    MIN_WINDOW_INTERVALS,
    ImplausibleParameterError,
    allow_implausible,
    implausible_allowed,
    implausible_message,
)
from uqdrill.params._well import DEG_PER_30M, SHAPES, WellPath, preset_stations, read_survey

__all__ = [
    "AnalysisParams",
    "BitParams",
    "BitTorqueParams",
    "BoreholeParams",
    "DampingParams",
    "DrillStringParams",
    "NumericsParams",
    "Stabiliser",
    "StringParams",
    "StringSection",
    "TopDriveParams",
    "WellParams",
]

# Relative tolerance for "t_end is an integer multiple of output_dt".
_GRID_RTOL = 1e-9


# --- validation helpers -------------------------------------------------------------------


#: Most elements a string may have: beyond it the solver's work arrays alone exceed the 2 GiB
#: one simulation may use (`uqdrill.simulation.MAX_SIMULATION_BYTES`).
MAX_ELEMENTS = 500_000


def _fail(obj: object, name: str, value: object, allowed: str) -> ValueError:
    return ValueError(f"{type(obj).__name__}.{name}={value!r} {allowed}")


def _real(obj: object, name: str) -> float:
    """Coerce field ``name`` of ``obj`` to a finite float, store it back and return it."""
    value = getattr(obj, name)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise _fail(obj, name, value, "must be a real number")
    value = float(value)
    if not math.isfinite(value):
        raise _fail(obj, name, value, "must be finite")
    object.__setattr__(obj, name, value)
    return value


def _integer(obj: object, name: str) -> int:
    """Check that field ``name`` of ``obj`` is an integer, store it as ``int`` and return it."""
    value = getattr(obj, name)
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise _fail(obj, name, value, "must be an integer")
    value = int(value)
    object.__setattr__(obj, name, value)
    return value


def _positive(obj: object, name: str, meaning: str = "") -> float:
    value = _real(obj, name)
    if not value > 0.0:
        raise _fail(obj, name, value, f"must be > 0{meaning}")
    return value


def _nonnegative(obj: object, name: str, meaning: str = "") -> float:
    value = _real(obj, name)
    if not value >= 0.0:
        raise _fail(obj, name, value, f"must be >= 0{meaning}")
    return value


#: TOML section of each section class (the field paths of the unit and plausibility tables).
_SECTION_NAMES = {
    "StringParams": "string",
    "StringSection": "string.sections",
    "Stabiliser": "string.stabilisers",
    "TopDriveParams": "top_drive",
    "BitParams": "bit",
    "BoreholeParams": "borehole",
    "BitTorqueParams": "bit_torque",
    "DampingParams": "damping",
    "NumericsParams": "numerics",
    "AnalysisParams": "analysis",
    "WellParams": "well",
}


def _check_plausible(
    obj: object,
    name: str,
    value: float,
    high: float | None = None,
    reason: str | None = None,
    owner: str | None = None,
) -> None:
    """Refuse ``value`` of field ``name`` of ``obj`` outside its plausible range.

    ``high`` and ``reason`` override the table's upper bound and reason (for bounds that
    depend on other fields); ``owner`` replaces the class name in the message.
    """
    if implausible_allowed():
        return
    field_path = f"{_SECTION_NAMES[type(obj).__name__]}.{name}"
    spec = _PLAUSIBLE[field_path]
    upper = spec.high if high is None else high
    if spec.low <= value <= upper:
        return
    raise ImplausibleParameterError(
        implausible_message(
            owner or type(obj).__name__,
            name,
            value,
            field_path,
            spec.low,
            upper,
            spec.reason if reason is None else reason,
            spec.suggest,
        )
    )


def _plausible_fields(obj: object) -> None:
    """Check every field of ``obj`` that has a plausible range."""
    section = _SECTION_NAMES[type(obj).__name__]
    for f in dataclasses.fields(obj):  # type: ignore[arg-type]
        if f"{section}.{f.name}" in _PLAUSIBLE:
            _check_plausible(obj, f.name, getattr(obj, f.name))


def _choice(obj: object, name: str, allowed: tuple[str, ...]) -> str:
    value = getattr(obj, name)
    if value not in allowed:
        options = ", ".join(repr(a) for a in allowed)
        raise _fail(obj, name, value, f"must be one of {options}")
    return str(value)


# --- sections -----------------------------------------------------------------------------

#: Fields of StringParams that describe the top section when the string has sections.
_TOP_SECTION_FIELDS = ("r_ext", "r_int", "density", "youngs_modulus", "shear_modulus")


def _tube_area(r_ext: float, r_int: float) -> float:
    """Area of a hollow circular section, m^2 (one formula for sections and the uniform pipe)."""
    return math.pi * (r_ext**2 - r_int**2)


def _tube_second_moment(r_ext: float, r_int: float) -> float:
    """Second moment of area of a hollow circular section about a diameter, m^4."""
    return math.pi / 4.0 * (r_ext**4 - r_int**4)


@dataclass(frozen=True, kw_only=True)
class StringSection:
    """One section of a stepped drill-string: a length of one pipe (drill pipe, heavy-weight
    drill pipe, drill collars, ...) with its own radii and material.

    Attributes
    ----------
    length : float
        Length of the section along the string (m), > 0.
    r_ext, r_int : float
        Outer and inner radius of its hollow circular cross-section (m), ``0 <= r_int < r_ext``.
    density : float
        Mass density of its material (kg/m^3), > 0.
    youngs_modulus, shear_modulus : float
        Young's and shear modulus of its material (Pa), > 0.
    n_elements : int
        Rod elements in the section, >= 0; 0 (default): from ``element_length``.
    element_length : float
        Target element length (m), >= 0: the section gets ``max(1, round(length /
        element_length))`` elements of equal length; 0 (default): ``n_elements`` is given.
        Exactly one of ``n_elements`` and ``element_length`` is set (> 0). Either way the
        section's ends are element boundaries.
    name : str
        What the section is, for the record (e.g. ``"5 in drill pipe"``).
    """

    length: float
    r_ext: float
    r_int: float
    density: float
    youngs_modulus: float
    shear_modulus: float
    n_elements: int = 0
    element_length: float = 0.0
    name: str = ""

    def __post_init__(self) -> None:
        _positive(self, "length")
        r_ext = _positive(self, "r_ext")
        r_int = _nonnegative(self, "r_int", " (the inner radius of the section)")
        if not r_int < r_ext:
            raise _fail(self, "r_int", r_int, f"must be smaller than r_ext={r_ext!r}")
        _positive(self, "density")
        _positive(self, "youngs_modulus")
        _positive(self, "shear_modulus")
        n = _integer(self, "n_elements")
        if n < 0:
            raise _fail(self, "n_elements", n, "must be >= 0 (0: from element_length)")
        target = _nonnegative(self, "element_length", " (0: n_elements is given)")
        if (n > 0) == (target > 0.0):
            raise ValueError(
                f"StringSection {self.name!r}: set exactly one of n_elements (got {n}) and "
                f"element_length (got {target!r} m), the other to 0"
            )
        if not isinstance(self.name, str):
            raise _fail(self, "name", self.name, "must be a string")
        _plausible_fields(self)

    @property
    def elements(self) -> int:
        """Number of elements of the section (from ``n_elements`` or ``element_length``)."""
        if self.n_elements > 0:
            return self.n_elements
        return max(1, round(self.length / self.element_length))

    @property
    def area(self) -> float:
        """Cross-section area pi (r_ext^2 - r_int^2) (m^2)."""
        return _tube_area(self.r_ext, self.r_int)

    @property
    def second_moment(self) -> float:
        """Second moment of area pi/4 (r_ext^4 - r_int^4) (m^4), about a diameter."""
        return _tube_second_moment(self.r_ext, self.r_int)


@dataclass(frozen=True, kw_only=True)
class Stabiliser:
    """A stabiliser: a ring contact with the borehole wall at one depth of the string.

    It acts on the node nearest its depth (:attr:`StringParams.stabiliser_nodes`; make the
    depth an element boundary to place it exactly) as a radial penalty spring of its own:
    ``stiffness (r - clearance)`` when the axis' radial offset ``r`` exceeds ``clearance``,
    with the wall's friction coefficient at the blade radius (hole radius - clearance).

    Attributes
    ----------
    depth : float
        Arc length from the top (m), ``0 < depth <= string.length``.
    clearance : float
        Radial clearance of the stabiliser blades to the wall (m), > 0, smaller than the
        wall clearance of the pipe there (checked by :class:`DrillStringParams`).
    stiffness : float
        Contact stiffness (N/m), > 0: a concentrated spring, not per unit length.
    """

    depth: float
    clearance: float
    stiffness: float

    def __post_init__(self) -> None:
        _positive(self, "depth", " (m below the top drive)")
        _positive(self, "clearance", " (the blades' radial gap to the wall)")
        _positive(self, "stiffness", " (N/m, concentrated contact spring)")
        _plausible_fields(self)


def _items(raw: Any, where: str, item_type: type) -> tuple[Any, ...]:
    """``raw`` as a tuple of ``item_type`` (mappings of fields are converted)."""
    if isinstance(raw, str | bytes | Mapping) or not hasattr(raw, "__iter__"):
        raise ValueError(f"{where}={raw!r} must be a sequence of {item_type.__name__}")
    items = []
    for item in raw:
        if isinstance(item, Mapping):
            item = item_type(**item)
        if not isinstance(item, item_type):
            raise ValueError(
                f"{where}={raw!r} must hold {item_type.__name__} objects (or mappings of "
                "their fields)"
            )
        items.append(item)
    return tuple(items)


def _as_items(obj: object, name: str, item_type: type) -> tuple[Any, ...]:
    """Field ``name`` of ``obj`` converted by :func:`_items` and stored back."""
    out = _items(getattr(obj, name), f"{type(obj).__name__}.{name}", item_type)
    object.__setattr__(obj, name, out)
    return out


@dataclass(frozen=True, kw_only=True)
class StringParams:
    """Geometry and material of the drill-string (paper Table 1).

    Attributes
    ----------
    n_elements : int
        Number of rod elements along the string, >= 2.
    length : float
        Length L of the string (m), > 0.
    density : float
        Mass density rho of the steel (kg/m^3), > 0.
    r_ext : float
        Outer radius of the hollow circular section (m), > 0.
    r_int : float
        Inner radius (m), ``0 <= r_int < r_ext``.
    youngs_modulus : float
        Young's modulus E (Pa), > 0.
    shear_modulus : float
        Shear modulus G (Pa), > 0. Used independently of E.
    poisson_ratio : float
        Poisson ratio nu (-), ``-1 < nu < 0.5``. Informational only: the model uses E and G
        as given and does not derive one from the other.
    gravity : float
        Gravitational acceleration g (m/s^2), >= 0, acting downwards along the string.
    sections : tuple of StringSection
        The string top to bottom when it is not one uniform pipe; empty (default): one
        uniform pipe of the fields above. With sections, ``length`` and ``n_elements`` must
        be their sums and ``r_ext``, ``r_int``, ``density``, ``youngs_modulus`` and
        ``shear_modulus`` those of the top section (``borehole.clearance`` is the top
        section's clearance); :meth:`from_sections` sets them.
    stabilisers : tuple of Stabiliser
        Ring contacts with the wall at given depths; empty (default): none.
    """

    n_elements: int = 150
    length: float = 3000.0
    density: float = 8.01e3
    r_ext: float = 6.35e-2
    r_int: float = 5.43e-2
    youngs_modulus: float = 2.07e11
    shear_modulus: float = 7.96e10
    poisson_ratio: float = 0.30
    gravity: float = 9.81
    sections: tuple[StringSection, ...] = ()
    stabilisers: tuple[Stabiliser, ...] = ()

    def __post_init__(self) -> None:
        n = _integer(self, "n_elements")
        if n < 2:
            raise _fail(self, "n_elements", n, "must be >= 2")
        if n > MAX_ELEMENTS:  # refused before any array of the mesh is built
            raise _fail(
                self,
                "n_elements",
                n,
                f"is more than {MAX_ELEMENTS} elements: the solver's work arrays alone (about "
                "4.8 kB per element) would exceed the 2 GiB one simulation may use; use fewer "
                "elements (150 in the paper's set)",
            )
        _positive(self, "length")
        _positive(self, "density")
        r_ext = _positive(self, "r_ext")
        r_int = _nonnegative(self, "r_int", " (the inner radius of the section)")
        if not r_int < r_ext:
            raise _fail(
                self,
                "r_int",
                r_int,
                f"must be smaller than r_ext={r_ext!r} (the section is hollow: 0 <= r_int < r_ext)",
            )
        _positive(self, "youngs_modulus")
        _positive(self, "shear_modulus")
        nu = _real(self, "poisson_ratio")
        if not -1.0 < nu < 0.5:
            raise _fail(self, "poisson_ratio", nu, "must satisfy -1 < poisson_ratio < 0.5")
        _nonnegative(self, "gravity")
        _plausible_fields(self)
        self._check_sections()
        for stabiliser in _as_items(self, "stabilisers", Stabiliser):
            if stabiliser.depth > self.length:
                raise ValueError(
                    f"Stabiliser.depth={stabiliser.depth!r} must lie in (0, string.length="
                    f"{self.length!r}] (m, arc length from the top); it is beyond the bit"
                )

    def _check_sections(self) -> None:
        sections = _as_items(self, "sections", StringSection)
        if not sections:
            return
        hint = (
            " when the string has sections; StringParams.from_sections(sections, ...) "
            "sets length, n_elements and the top section's radii and material"
        )
        total = math.fsum(s.length for s in sections)
        if not math.isclose(self.length, total, rel_tol=1e-12):
            raise _fail(
                self,
                "length",
                self.length,
                f"must be {total!r}, the sum of the section lengths,{hint}",
            )
        count = sum(s.elements for s in sections)
        if self.n_elements != count:
            raise _fail(
                self,
                "n_elements",
                self.n_elements,
                f"must be {count}, the sum of the sections' elements,{hint}",
            )
        for name in _TOP_SECTION_FIELDS:
            if getattr(self, name) != getattr(sections[0], name):
                raise _fail(
                    self,
                    name,
                    getattr(self, name),
                    f"must be {getattr(sections[0], name)!r}, that of the top section,{hint}",
                )

    @classmethod
    def from_sections(
        cls,
        sections: Any,
        *,
        stabilisers: Any = (),
        gravity: float = 9.81,
        poisson_ratio: float = 0.30,
    ) -> StringParams:
        """A stepped string of ``sections`` (top to bottom) with ``stabilisers``.

        ``length`` and ``n_elements`` are the sums over the sections; ``r_ext``, ``r_int``,
        ``density``, ``youngs_modulus`` and ``shear_modulus`` are the top section's.
        Sections and stabilisers may be given as objects or as mappings of their fields.
        """
        items = _items(sections, "StringParams.from_sections(sections)", StringSection)
        if not items:
            raise ValueError("StringParams.from_sections needs at least one StringSection")
        top = items[0]
        return cls(
            n_elements=sum(s.elements for s in items),
            length=math.fsum(s.length for s in items),
            gravity=gravity,
            poisson_ratio=poisson_ratio,
            sections=items,
            stabilisers=tuple(stabilisers),
            **{name: getattr(top, name) for name in _TOP_SECTION_FIELDS},
        )

    def element_properties(self) -> dict[str, NDArray[np.float64]]:
        """Per-element properties top to bottom, arrays of shape (n_elements,).

        Keys: ``length`` (undeformed element length, m), ``area`` (m^2), ``second_moment``
        (m^4), ``density`` (kg/m^3), ``youngs_modulus`` and ``shear_modulus`` (Pa),
        ``r_ext`` (m). The uniform string (no sections) has ``n_elements`` equal elements.
        """
        keys = ("area", "second_moment", "density", "youngs_modulus", "shear_modulus", "r_ext")
        if not self.sections:
            out = {"length": np.full(self.n_elements, self.length / self.n_elements)}
            out.update({k: np.full(self.n_elements, float(getattr(self, k))) for k in keys})
            return out
        counts = [s.elements for s in self.sections]
        out = {"length": np.repeat([s.length / s.elements for s in self.sections], counts)}
        out.update({k: np.repeat([getattr(s, k) for s in self.sections], counts) for k in keys})
        return out

    @property
    def node_depths(self) -> NDArray[np.float64]:
        """Undeformed arc length of the nodes from the top (m), shape (n_elements + 1,)."""
        if not self.sections:
            return np.arange(self.n_elements + 1, dtype=np.float64) * self.element_length
        return np.concatenate([[0.0], np.cumsum(self.element_properties()["length"])])

    @property
    def section_of_element(self) -> NDArray[np.int64]:
        """Index of the section of every element (all 0 for the uniform string)."""
        if not self.sections:
            return np.zeros(self.n_elements, dtype=np.int64)
        counts = [s.elements for s in self.sections]
        return np.repeat(np.arange(len(self.sections)), counts)

    @property
    def stabiliser_nodes(self) -> NDArray[np.int64]:
        """Node each stabiliser acts on: the node nearest its depth."""
        depths = self.node_depths
        return np.array(
            [int(np.argmin(np.abs(depths - s.depth))) for s in self.stabilisers], dtype=np.int64
        )

    @property
    def area(self) -> float:
        """Cross-section area A = pi (r_ext^2 - r_int^2) (m^2)."""
        return _tube_area(self.r_ext, self.r_int)

    @property
    def second_moment(self) -> float:
        """Second moment of area I = pi/4 (r_ext^4 - r_int^4) (m^4), about a diameter."""
        return _tube_second_moment(self.r_ext, self.r_int)

    @property
    def polar_moment(self) -> float:
        """Polar moment of area Ip = 2 I (m^4)."""
        return 2.0 * self.second_moment

    @property
    def element_length(self) -> float:
        """Undeformed element length L / n_elements (m); the mean one with sections."""
        return self.length / self.n_elements


@dataclass(frozen=True, kw_only=True)
class TopDriveParams:
    """Top drive: lumped body at the top node with the PI speed controller (paper eq. 8).

    The control torque is ``T_top = kp (omega_target - omega) + ki (omega_target t - phi)``.
    The top drive is laterally fixed.

    Attributes
    ----------
    mass : float
        Effective mass M_top (kg), > 0.
    rotary_inertia : float
        Effective rotary inertia J_top (kg m^2), > 0.
    kp : float
        Proportional gain (N m s/rad), >= 0.
    ki : float
        Integral gain (N m/rad), >= 0.
    omega_target : float
        Target speed Omega (rad/s), > 0; default 100 rpm = 100 * 2 pi / 60 rad/s. Plausible
        range 1 to 600 rpm.
    axial_mode : {"fixed", "hook_load", "velocity"}
        ``"fixed"`` (default): the top is held at a fixed height chosen so that the static bit
        force equals the WOB. ``"hook_load"``: the top hangs on a constant hook load computed
        so that the static bit force equals the WOB. ``"velocity"``: the top drive moves at
        the set ``axial_speed`` from its static height (pick-up and slack-off): a critically
        damped height servo (1e8 N/m on the top drive's mass, lag below a millimetre per 100 kN)
        pulls it along, and the ``hook_load`` channel is the servo's force.
    axial_speed : float
        Axial speed of the top drive in ``"velocity"`` mode (m/s), positive down: > 0 slacks
        off, < 0 picks up; must be 0 in the other modes. Plausible range -2 to 2 m/s
        (tripping speeds are below about 1 m/s).
    """

    mass: float = 5.08e4
    rotary_inertia: float = 5.00e2
    kp: float = 200.0
    ki: float = 100.0
    omega_target: float = 100.0 * 2.0 * math.pi / 60.0
    axial_mode: Literal["fixed", "hook_load", "velocity"] = "fixed"
    axial_speed: float = 0.0

    def __post_init__(self) -> None:
        _positive(self, "mass")
        _positive(self, "rotary_inertia")
        _nonnegative(self, "kp")
        _nonnegative(self, "ki")
        _positive(
            self,
            "omega_target",
            " (rad/s, the top drive turns the string forwards; 100 rpm = 10.47 rad/s)",
        )
        mode = _choice(self, "axial_mode", ("fixed", "hook_load", "velocity"))
        speed = _real(self, "axial_speed")
        if mode != "velocity" and speed != 0.0:
            raise _fail(
                self,
                "axial_speed",
                speed,
                f"must be 0 with axial_mode={mode!r} (the speed is that of axial_mode="
                "'velocity': set axial_mode = 'velocity' to move the top drive)",
            )
        _plausible_fields(self)


@dataclass(frozen=True, kw_only=True)
class BitParams:
    """Bit / bottom-hole assembly: lumped body at the bottom node (paper Table 1, §3.3).

    Attributes
    ----------
    mass : float
        Effective mass M_bit (kg), > 0.
    rotary_inertia : float
        Effective rotary inertia J_bit (kg m^2), > 0.
    rock_stiffness : float
        Stiffness of the Hooke axial contact with the rock (N/m), > 0.
    lateral : {"pinned", "free"}
        Lateral boundary condition: ``"pinned"`` (default) at the hole axis, or ``"free"``
        inside the borehole-wall contact.
    """

    mass: float = 5.00e2
    rotary_inertia: float = 3.94e2
    rock_stiffness: float = 1.0e8
    lateral: Literal["pinned", "free"] = "pinned"

    def __post_init__(self) -> None:
        _positive(self, "mass")
        _positive(self, "rotary_inertia")
        _positive(self, "rock_stiffness", " (Hooke axial contact with the rock)")
        _choice(self, "lateral", ("pinned", "free"))
        _plausible_fields(self)


@dataclass(frozen=True, kw_only=True)
class BoreholeParams:
    """Borehole wall: a vertical cylinder with a radial penalty contact (paper §3.3).

    Attributes
    ----------
    clearance : float
        Radial clearance between the string axis and the wall contact (m), > 0.
    wall_stiffness : float
        Penalty stiffness k_soil per unit length of string (N/m per m = N/m^2), > 0; acts
        when the axis' radial offset exceeds the clearance.
    wall_friction : float
        Coulomb friction coefficient at the wall (-), >= 0; default 0 (off, as in the paper).
    friction_regularisation : float
        Sliding speed below which the Coulomb law is regularised (m/s), > 0.
    """

    clearance: float = 0.01
    wall_stiffness: float = 1.0e5
    wall_friction: float = 0.0
    friction_regularisation: float = 1.0e-2

    def __post_init__(self) -> None:
        _positive(self, "clearance")
        _positive(self, "wall_stiffness")
        _nonnegative(self, "wall_friction", " (Coulomb coefficient; 0 switches friction off)")
        _positive(self, "friction_regularisation")
        _plausible_fields(self)


@dataclass(frozen=True, kw_only=True)
class BitTorqueParams:
    """Tucker–Wang bit-torque law (paper eq. 9 and Table 2).

    ``TOB = (-a1 + a2 F) a4 w^3/(w^2+e^2)^2 + a3 a4 w^3/(w^2+e^2)^(3/2) + a5 w/(w^2+e^2)^(1/2)``
    with ``w`` the bit speed and ``e = epsilon``.

    Attributes
    ----------
    a1 : float
        Model parameter 1 (m/s), finite and >= 0. The uncertain parameter of the study; the
        Stribeck effect vanishes when ``a1 >= a2 F``. ``a1 / a2`` is the bit force below
        which the law's rate of penetration vanishes at low speed, so ``a1`` is refused
        beyond ``10 a2 wob`` (a bit that never cuts; 5.67e-2 m/s for the paper's law).
        Between about ``a2 wob`` and that bound the torque can turn negative at low speed;
        :func:`uqdrill.simulation.torque_reversal` says where.
    a2 : float
        Model parameter 2 (m/(N s)), >= 0.
    a3 : float
        Model parameter 3 (m/rad), >= 0.
    a4 : float
        Model parameter 4 (N rad), >= 0.
    a5 : float
        Model parameter 5 (N m), >= 0.
    epsilon : float
        Regularisation speed e (rad/s), > 0.
    wob : float
        Weight on bit (N), > 0: the static bit force of the initial equilibrium, and F in the
        law when ``force_source == "wob"``. Plausible range 1 kN to 2 MN.
    force_source : {"contact", "wob"}
        F in the law: ``"contact"`` (default) the dynamic rock contact force of the bit, or
        ``"wob"`` the constant weight on bit.
    """

    a1: float = 3.429e-3
    a2: float = 5.672e-8
    a3: float = 1.374e-4
    a4: float = 9.537e6
    a5: float = 1.475e3
    epsilon: float = 2.0
    wob: float = 1.0e5
    force_source: Literal["contact", "wob"] = "contact"

    def __post_init__(self) -> None:
        for name in ("a1", "a2", "a3", "a4", "a5"):
            _nonnegative(self, name)
        _positive(self, "epsilon", " (regularisation speed, rad/s)")
        wob = _positive(self, "wob", " (weight on bit, N)")
        _choice(self, "force_source", ("contact", "wob"))
        _plausible_fields(self)
        if implausible_allowed():
            return
        a1_max = A1_MAX_OVER_A2_WOB * self.a2 * wob
        if self.a1 > a1_max:
            raise ImplausibleParameterError(
                implausible_message(
                    type(self).__name__,
                    "a1",
                    self.a1,
                    "bit_torque.a1",
                    0.0,
                    a1_max,
                    f"a1 / a2 is the bit force below which the law's rate of penetration "
                    f"vanishes at low speed; beyond {A1_MAX_OVER_A2_WOB:g} a2 wob = "
                    f"{a1_max:.4g} m/s it exceeds {A1_MAX_OVER_A2_WOB:g} times the weight on "
                    f"bit: the bit never cuts",
                    ("mm/s", "m/hr"),
                )
            )


@dataclass(frozen=True, kw_only=True)
class DampingParams:
    """Viscous damping per unit length of string (drilling mud).

    The paper names no damping; these are our documented choices. Zero is allowed.

    Attributes
    ----------
    translational : float
        Viscous force per unit length per unit velocity (N s/m^2), >= 0.
    rotational : float
        Viscous couple per unit length per unit angular velocity (N s), >= 0.
    """

    translational: float = 5.0
    rotational: float = 0.0

    def __post_init__(self) -> None:
        _nonnegative(self, "translational")
        _nonnegative(self, "rotational")


@dataclass(frozen=True, kw_only=True)
class NumericsParams:
    """Time integration, output grid and initial imperfection.

    Attributes
    ----------
    integrator : {"generalized_alpha", "explicit"}
        Time integrator: implicit generalized-alpha with adaptive steps (default) or the
        explicit fixed-step reference scheme.
    rho_inf : float
        Spectral radius at infinite frequency of generalized-alpha (-) on the axial and
        torsional components (axial displacement, rotation about the hole axis),
        ``0 <= rho_inf <= 1``: 1 keeps every mode undamped, smaller values damp the modes the
        steps do not resolve. The default 0.9 keeps the torsional and axial content a light
        bit excites at the default steps (with 0.6 the field string's stick-slip threshold
        moves by -8 % at dt_max 0.04 s).
    rho_inf_lateral : float
        The same on the lateral components (lateral displacements, bending rotations),
        ``0 <= rho_inf_lateral <= 1``. The default 0.6 damps the stiff wall-contact and
        fine-mesh bending modes: with 0.9 there, a 1e7 N/m^2 wall blows the run up at dt_max
        0.04 s and finer meshes cost more than linearly. Result files and databases written
        before this field existed used ``rho_inf`` on every component and are read so.
    rtol : float
        Relative tolerance of the step-size controller (-), > 0.
    atol_position : float
        Absolute tolerance on positions (m), > 0.
    atol_rotation : float
        Absolute tolerance on rotations (rad), > 0.
    dt_initial, dt_min, dt_max : float
        Initial, smallest and largest implicit step (s), ``0 < dt_min <= dt_initial <= dt_max``.
        The default ``dt_max = 0.03 s`` (with ``rho_inf = 0.9``, ``rho_inf_lateral = 0.6``
        and ``newton_tol = 1e-7``) runs the paper case in about 0.4 s, converged to about
        0.5 rpm in bit speed. Its stick-slip thresholds in a1 (``pipelines/step_study.py``,
        ``data/step_study.json``) are within 1 % of a converged run (dt_max 0.0025 s) for the
        paper's pipe, the field string and the field string with 30 and 300 kg m^2 bits
        (``DATABASE_NUMERICS``: up to 1.6 %, at 2.6 times the cost). The local error
        estimate does not limit the steps enough by itself: at dt_max 0.04 s the light bits'
        thresholds move by 2-9 % with any of the spectral radii studied. The lateral channels'
        fluctuations are not converged at the default steps (the paper case's 99 % quantile of
        the wall-contact force is 27-32 % low); for lateral loads use smaller steps. The shipped
        databases were computed with ``DATABASE_NUMERICS`` (dt_max 0.01 s, rho_inf 0.6 on
        every component, newton_tol 1e-8).
    explicit_dt : float
        Step of the explicit scheme (s), > 0.
    max_newton_iterations : int
        Newton iterations per step before the step is rejected, >= 1.
    newton_tol : float
        Newton convergence threshold, > 0: the largest component of the increment correction
        (m for positions, rad for rotations), or its estimated remaining error from the
        observed contraction rate, must fall below it.
    t_end : float
        Simulated time (s), > 0.
    output_dt : float
        Output sampling interval (s), ``0 < output_dt <= t_end``; ``t_end`` must be an
        integer multiple of it.
    monitor_depths : tuple of float
        Arc lengths from the top (m) where the lateral axis position is recorded; each in
        ``[0, string.length]`` (checked by :class:`DrillStringParams`). Lists are accepted
        and stored as a tuple of floats.
    imperfection_amplitude : float
        Amplitude of the seeded lateral imperfection of the initial state (m), >= 0 and
        smaller than the borehole clearance (checked by :class:`DrillStringParams`).
    imperfection_seed : int
        Seed of the imperfection's random shape, >= 0.
    max_steps : int
        Budget of step attempts (accepted + rejected) of one simulation, >= 0; a run that uses
        it up stops with a ``SimulationError`` saying so. 0 (default): 20 times the steps of
        a run at the largest step, ``max(1000, ceil(20 t_end / min(dt_max, 0.01 s)))``, for the
        implicit integrator (a typical run needs about 1 times that), and the run's fixed step
        count plus 1 % for the explicit one; see ``uqdrill.simulation.step_budget``.
    max_wall_time : float
        Wall-clock budget of one simulation (s), > 0; ``inf`` (default) for none. Checked
        about every 0.1 s; a run that exceeds it stops with a ``SimulationError``. Results do
        not depend on either budget: a run that completes is the same with any budget.
    """

    integrator: Literal["generalized_alpha", "explicit"] = "generalized_alpha"
    rho_inf: float = 0.9
    rho_inf_lateral: float = 0.6
    rtol: float = 1e-3
    atol_position: float = 1e-4
    atol_rotation: float = 1e-4
    dt_initial: float = 1e-3
    dt_min: float = 1e-7
    dt_max: float = 0.03
    explicit_dt: float = 1.0e-5
    max_newton_iterations: int = 8
    newton_tol: float = 1e-7
    t_end: float = 100.0
    output_dt: float = 0.1
    monitor_depths: tuple[float, ...] = (500.0, 1500.0, 2500.0, 2900.0)
    imperfection_amplitude: float = 1.0e-3
    imperfection_seed: int = 0
    max_steps: int = 0
    max_wall_time: float = math.inf

    def __post_init__(self) -> None:
        _choice(self, "integrator", ("generalized_alpha", "explicit"))
        for name in ("rho_inf", "rho_inf_lateral"):
            rho = _real(self, name)
            if not 0.0 <= rho <= 1.0:
                raise _fail(self, name, rho, f"must satisfy 0 <= {name} <= 1")
        for name in ("rtol", "atol_position", "atol_rotation"):
            _positive(self, name)
        dt_min = _positive(self, "dt_min")
        dt_initial = _positive(self, "dt_initial")
        dt_max = _positive(self, "dt_max")
        if not dt_min <= dt_initial:
            raise _fail(
                self,
                "dt_initial",
                dt_initial,
                f"must be >= dt_min={dt_min!r} (0 < dt_min <= dt_initial <= dt_max)",
            )
        if not dt_initial <= dt_max:
            raise _fail(
                self,
                "dt_initial",
                dt_initial,
                f"must be <= dt_max={dt_max!r} (0 < dt_min <= dt_initial <= dt_max)",
            )
        _positive(self, "explicit_dt")
        n_newton = _integer(self, "max_newton_iterations")
        if n_newton < 1:
            raise _fail(self, "max_newton_iterations", n_newton, "must be >= 1")
        _positive(self, "newton_tol")
        t_end = _positive(self, "t_end")
        output_dt = _positive(self, "output_dt")
        if not output_dt <= t_end:
            raise _fail(self, "output_dt", output_dt, f"must be <= t_end={t_end!r}")
        self._n_output_intervals()
        self._set_monitor_depths()
        _nonnegative(self, "imperfection_amplitude")
        seed = _integer(self, "imperfection_seed")
        if seed < 0:
            raise _fail(self, "imperfection_seed", seed, "must be >= 0")
        if _integer(self, "max_steps") < 0:
            raise _fail(self, "max_steps", self.max_steps, "must be >= 0 (0: the default budget)")
        wall = self.max_wall_time
        if isinstance(wall, bool) or not isinstance(wall, numbers.Real) or not wall > 0.0:
            raise _fail(self, "max_wall_time", wall, "must be a time > 0 (s), or inf for none")
        object.__setattr__(self, "max_wall_time", float(wall))

    def _set_monitor_depths(self) -> None:
        raw = self.monitor_depths
        if isinstance(raw, str | bytes) or not hasattr(raw, "__iter__"):
            raise _fail(self, "monitor_depths", raw, "must be a sequence of depths in m")
        depths: list[float] = []
        for depth in raw:
            if isinstance(depth, bool) or not isinstance(depth, numbers.Real):
                raise _fail(self, "monitor_depths", raw, "must contain real numbers only")
            if not (math.isfinite(depth) and depth >= 0.0):
                raise _fail(self, "monitor_depths", raw, "must contain finite depths >= 0 (m)")
            depths.append(float(depth))
        object.__setattr__(self, "monitor_depths", tuple(depths))

    def _n_output_intervals(self) -> int:
        n = round(self.t_end / self.output_dt)
        if abs(n * self.output_dt - self.t_end) > _GRID_RTOL * self.t_end:
            raise _fail(
                self,
                "t_end",
                self.t_end,
                f"must be an integer multiple of output_dt={self.output_dt!r}; "
                f"try t_end={n * self.output_dt!r}",
            )
        return n

    @property
    def output_times(self) -> NDArray[np.float64]:
        """Output grid ``0, output_dt, ..., t_end`` (s), shape ``(n + 1,)``, n = t_end/output_dt."""
        n = self._n_output_intervals()
        return np.round(np.arange(n + 1) * self.output_dt, 12)


@dataclass(frozen=True, kw_only=True)
class AnalysisParams:
    """Settings of the derived quantities (stick phases, stick-slip severity).

    Attributes
    ----------
    stick_threshold : float
        Bit speed (rad/s), > 0: ``|omega_bit| < stick_threshold`` counts as stick. The default,
        3.5 rad/s (33 rpm), is about the speed sqrt(3)*epsilon at which the Stribeck term of
        the regularised Tucker-Wang torque peaks: below it the law rises with speed like a
        regularised static friction (the bit creeps instead of stopping exactly), above it
        the torque weakens with speed (slip).
    analysis_start : float
        Start of the analysis window (s), >= 0; the derived quantities are computed on
        ``[analysis_start, t_end]`` so that the start-up transient is left out. Must be smaller
        than ``numerics.t_end``, with at least 10 output intervals in the window (checked
        by :class:`DrillStringParams`).

    ``stick_threshold`` must lie below ``top_drive.omega_target`` (also checked there):
    otherwise steady rotation at the target speed would count as stick.
    """

    stick_threshold: float = 3.5
    analysis_start: float = 20.0

    def __post_init__(self) -> None:
        _positive(self, "stick_threshold", " (rad/s)")
        _nonnegative(self, "analysis_start", " (s)")


_WELL_SHAPES = (*SHAPES, "survey")
_SURVEY_FIELDS = ("survey_md", "survey_inclination", "survey_azimuth")


@dataclass(frozen=True, kw_only=True)
class WellParams:
    """The well path the string hangs in: a named shape or survey stations (SI: m, rad, rad/m).

    Attributes
    ----------
    shape : {"vertical", "J", "S", "horizontal", "survey"}
        ``vertical`` (default): a vertical hole, the other fields unused. ``J``: vertical to
        ``kickoff_depth``, a build at ``build_rate`` to ``tangent_inclination``, a hold. ``S``:
        the J, a hold of ``hold_length``, a drop at ``drop_rate`` to ``final_inclination``, a
        hold. ``horizontal``: a build at ``build_rate`` to 90 degrees from ``kickoff_depth``,
        a lateral. ``survey``: the stations ``survey_*`` joined by minimum curvature.
    kickoff_depth : float
        Measured depth where the build starts (m), >= 0.
    build_rate, drop_rate : float
        Rates of inclination change of the build and of the drop (rad/m), > 0; plausible up
        to 30 deg/30 m (:data:`~uqdrill.params.DEG_PER_30M` is 1 deg/30 m in rad/m; files take
        ``build_rate = "3 deg/30m"``).
    tangent_inclination : float
        Inclination of the hold after the build (rad) in ``[0, pi]``.
    azimuth : float
        Azimuth of the plane of the named shapes (rad), clockwise from north.
    hold_length : float
        Length of the S well's hold between build and drop (m), >= 0.
    final_inclination : float
        Inclination after the S well's drop (rad), ``0 <= final_inclination <=
        tangent_inclination``.
    survey_md, survey_inclination, survey_azimuth : tuple of float
        The stations of a ``survey`` well (m, rad, rad), the first at MD 0; empty otherwise.
        :meth:`from_survey` reads them from a CSV or LAS file.

    Doglegs above 30 deg/30 m are refused as implausible (the string's bending stresses and
    the contact model's element size are judged for real wells).
    """

    shape: Literal["vertical", "J", "S", "horizontal", "survey"] = "vertical"
    kickoff_depth: float = 500.0
    build_rate: float = 3.0 * DEG_PER_30M
    tangent_inclination: float = math.pi / 3.0
    azimuth: float = 0.0
    hold_length: float = 500.0
    drop_rate: float = 3.0 * DEG_PER_30M
    final_inclination: float = 0.0
    survey_md: tuple[float, ...] = ()
    survey_inclination: tuple[float, ...] = ()
    survey_azimuth: tuple[float, ...] = ()

    def __post_init__(self) -> None:
        shape = _choice(self, "shape", _WELL_SHAPES)
        _nonnegative(self, "kickoff_depth", " (m)")
        _positive(self, "build_rate", " (rad/m)")
        _positive(self, "drop_rate", " (rad/m)")
        _nonnegative(self, "hold_length", " (m)")
        _real(self, "azimuth")
        for name in ("tangent_inclination", "final_inclination"):
            value = _real(self, name)
            if not 0.0 <= value <= math.pi:
                raise _fail(
                    self,
                    name,
                    value,
                    "must lie in [0, pi] rad (0 down, pi/2 horizontal); a parameter file "
                    "takes degrees with units, e.g. '60 deg'",
                )
        if not self.final_inclination <= self.tangent_inclination:
            raise _fail(
                self,
                "final_inclination",
                self.final_inclination,
                f"must not exceed tangent_inclination={self.tangent_inclination!r} rad "
                "(the S well's drop lowers the inclination)",
            )
        for name in _SURVEY_FIELDS:
            self._set_floats(name)
        if shape == "survey":
            path = self.survey_path()  # raises WellPathError (a ValueError) with a sentence
            if path.md_start != 0.0:
                raise _fail(
                    self,
                    "survey_md",
                    self.survey_md,
                    "must start at 0 m (the surface, where the string's top is); add the "
                    "tie-on station, e.g. md 0, inclination 0",
                )
            dls = path.dogleg_severity
            k = int(np.argmax(dls))
            limit = _PLAUSIBLE["well.build_rate"].high
            if dls[k] > limit and not implausible_allowed():
                raise ImplausibleParameterError(
                    f"the survey's dogleg severity between md {path.md[k]:g} and "
                    f"{path.md[k + 1]:g} m is {dls[k] / DEG_PER_30M:.4g} deg/30 m, above the "
                    f"{limit / DEG_PER_30M:.4g} deg/30 m of a real well (directional wells "
                    "build and turn at up to about 10-15 deg/30 m, short-radius wells about "
                    "30 deg/30 m); check the survey's units (md in m or ft, angles in deg). "
                    "If the survey is intended, build the parameters inside "
                    "uqdrill.params.allow_implausible()."
                )
        elif any(getattr(self, name) for name in _SURVEY_FIELDS):
            raise _fail(
                self,
                "shape",
                shape,
                "has survey stations: set shape='survey' to use them, or leave them out",
            )
        _plausible_fields(self)

    def _set_floats(self, name: str) -> None:
        raw = getattr(self, name)
        if isinstance(raw, str | bytes) or not hasattr(raw, "__iter__"):
            raise _fail(self, name, raw, "must be a sequence of numbers")
        values = []
        for value in raw:
            if isinstance(value, bool) or not isinstance(value, numbers.Real):
                raise _fail(self, name, raw, "must contain real numbers only")
            values.append(float(value))
        object.__setattr__(self, name, tuple(values))

    @property
    def is_vertical(self) -> bool:
        """Whether the well is the default vertical hole."""
        return self.shape == "vertical"

    def survey_path(self) -> WellPath:
        """The :class:`~uqdrill.params.WellPath` of the survey stations (shape ``survey``)."""
        return WellPath(self.survey_md, self.survey_inclination, self.survey_azimuth)

    def path(self, md_end: float) -> WellPath:
        """The well path from the surface down to measured depth ``md_end`` (m).

        A survey well's path is its stations (``md_end`` must not lie beyond the last);
        a named shape is built to ``md_end`` by :func:`~uqdrill.params.preset_stations`.
        """
        if self.shape == "survey":
            path = self.survey_path()
            if md_end > path.md_end:
                raise ValueError(
                    f"the survey ends at md {path.md_end:g} m, above md {md_end:g} m; "
                    "a survey must reach the bit"
                )
            return path
        md, inc, azi = preset_stations(
            self.shape,
            md_end=md_end,
            kickoff_depth=self.kickoff_depth,
            build_rate=self.build_rate,
            tangent_inclination=self.tangent_inclination,
            azimuth=self.azimuth,
            hold_length=self.hold_length,
            drop_rate=self.drop_rate,
            final_inclination=self.final_inclination,
        )
        return WellPath(md, inc, azi)

    def path_beyond(self, md_end: float) -> WellPath:
        """The well path to at least ``md_end`` (m; a stretched string reaches below its
        length): a named shape built that far, a survey continued straight along its last
        tangent (the static guess and the core's centreline both read it)."""
        if self.shape != "survey":
            return self.path(md_end)
        path = self.survey_path()
        if md_end <= path.md_end:
            return path
        return WellPath(
            np.append(path.md, md_end),
            np.append(path.inclination, path.inclination[-1]),
            np.append(path.azimuth, path.azimuth[-1]),
        )

    @classmethod
    def from_survey(cls, survey: WellPath | str | os.PathLike[str]) -> WellParams:
        """A ``survey`` well of a :class:`~uqdrill.params.WellPath` or of a CSV or LAS file
        (:func:`~uqdrill.params.read_survey`); a survey that starts below the surface gets a
        vertical tie-on station at MD 0."""
        path = survey if isinstance(survey, WellPath) else read_survey(survey)
        md, inc, azi = path.md, path.inclination, path.azimuth
        if md[0] > 0.0:
            md, inc, azi = np.insert(md, 0, 0.0), np.insert(inc, 0, 0.0), np.insert(azi, 0, azi[0])
        return cls(
            shape="survey",
            survey_md=tuple(md.tolist()),
            survey_inclination=tuple(inc.tolist()),
            survey_azimuth=tuple(azi.tolist()),
        )


# --- top level ----------------------------------------------------------------------------

_SECTION_TYPES: dict[str, type] = {
    "string": StringParams,
    "top_drive": TopDriveParams,
    "bit": BitParams,
    "borehole": BoreholeParams,
    "bit_torque": BitTorqueParams,
    "damping": DampingParams,
    "numerics": NumericsParams,
    "analysis": AnalysisParams,
    "well": WellParams,
}


@dataclass(frozen=True, kw_only=True)
class DrillStringParams:
    """All parameters of one drill-string simulation, one section per concern.

    Attributes
    ----------
    string : StringParams
        Geometry and material.
    top_drive : TopDriveParams
        Top drive and PI controller.
    bit : BitParams
        Bit / BHA and rock contact.
    borehole : BoreholeParams
        Borehole-wall contact.
    bit_torque : BitTorqueParams
        Tucker–Wang bit-torque law.
    damping : DampingParams
        Viscous damping.
    numerics : NumericsParams
        Time integration and output.
    analysis : AnalysisParams
        Derived quantities.
    well : WellParams
        The well path (default: vertical).

    Notes
    -----
    Cross-section checks run at construction: every ``numerics.monitor_depths`` entry lies in
    ``[0, string.length]``, ``numerics.imperfection_amplitude < borehole.clearance``,
    ``analysis.analysis_start < numerics.t_end`` and a survey well's stations reach the bit
    (``well.survey_md[-1] >= string.length``). Plausibility: the analysis window
    ``[analysis_start, t_end]`` holds at least 10 output intervals, and
    ``analysis.stick_threshold < top_drive.omega_target``.
    """

    string: StringParams = field(default_factory=StringParams)
    top_drive: TopDriveParams = field(default_factory=TopDriveParams)
    bit: BitParams = field(default_factory=BitParams)
    borehole: BoreholeParams = field(default_factory=BoreholeParams)
    bit_torque: BitTorqueParams = field(default_factory=BitTorqueParams)
    damping: DampingParams = field(default_factory=DampingParams)
    numerics: NumericsParams = field(default_factory=NumericsParams)
    analysis: AnalysisParams = field(default_factory=AnalysisParams)
    well: WellParams = field(default_factory=WellParams)

    def __post_init__(self) -> None:
        for name, section_type in _SECTION_TYPES.items():
            value = getattr(self, name)
            if not isinstance(value, section_type):
                raise _fail(self, name, value, f"must be a {section_type.__name__}")
        length = self.string.length
        for depth in self.numerics.monitor_depths:
            if depth > length:
                raise ValueError(
                    f"NumericsParams.monitor_depths={self.numerics.monitor_depths!r} must lie in "
                    f"[0, string.length={length!r}] (m, arc length from the top); "
                    f"{depth!r} is beyond the bit"
                )
        self._check_contacts()
        if self.well.shape == "survey" and self.well.survey_md[-1] < length:
            raise ValueError(
                f"the well's survey ends at md {self.well.survey_md[-1]!r} m, above the bit at "
                f"string.length={length!r} m; extend the survey to the bit or shorten the string"
            )
        amplitude = self.numerics.imperfection_amplitude
        clearance = self.borehole.clearance
        if not amplitude < clearance:
            raise ValueError(
                f"NumericsParams.imperfection_amplitude={amplitude!r} must be smaller than "
                f"borehole.clearance={clearance!r} (the initial state must lie inside the wall)"
            )
        start = self.analysis.analysis_start
        t_end = self.numerics.t_end
        if not start < t_end:
            raise ValueError(
                f"AnalysisParams.analysis_start={start!r} must be smaller than "
                f"numerics.t_end={t_end!r} (the analysis window is [analysis_start, t_end])"
            )
        object.__setattr__(self, "_implausible_allowed", implausible_allowed())
        if implausible_allowed():
            return
        output_dt = self.numerics.output_dt
        if t_end - start < MIN_WINDOW_INTERVALS * output_dt * (1.0 - _GRID_RTOL):
            raise ImplausibleParameterError(
                f"NumericsParams.t_end={t_end!r} leaves an analysis window [analysis_start="
                f"{start!r}, t_end] of {t_end - start:.6g} s, fewer than {MIN_WINDOW_INTERVALS} "
                f"output intervals of {output_dt!r} s: SSI, stick fraction and stick phases "
                f"from so few samples are no statistics of the motion. Set t_end >= "
                f"{start + MIN_WINDOW_INTERVALS * output_dt:.6g} s or an earlier "
                f"analysis.analysis_start (or a finer numerics.output_dt)."
            )
        threshold = self.analysis.stick_threshold
        omega = self.top_drive.omega_target
        if not threshold < omega:
            raise ImplausibleParameterError(
                f"AnalysisParams.stick_threshold={threshold!r} must be smaller than "
                f"top_drive.omega_target={omega!r} (rad/s): a bit turning steadily at the "
                f"target speed would count as stuck. Both are angular speeds in rad/s "
                f"(1 rpm = {2.0 * math.pi / 60.0:.6g} rad/s)."
            )

    def well_path(self) -> WellPath:
        """The borehole centreline from the surface to the bit (MD 0 to ``string.length``)."""
        return self.well.path(self.string.length)

    @property
    def hole_radius(self) -> float:
        """Radius of the borehole's contact surface (m): the top section's r_ext + clearance."""
        return self.borehole.clearance + self.string.r_ext

    def node_wall_contact(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Per node: radial clearance of the axis to the wall (m) and contact radius (m).

        A node's contact radius is the larger ``r_ext`` of its two elements; its clearance is
        :attr:`hole_radius` minus that (exactly ``borehole.clearance`` on the top section's
        pipe). Shapes (n_elements + 1,).
        """
        r_ext = self.string.element_properties()["r_ext"]
        radius = np.maximum(np.append(r_ext, r_ext[-1]), np.insert(r_ext, 0, r_ext[0]))
        clearance = np.where(
            radius == self.string.r_ext, self.borehole.clearance, self.hole_radius - radius
        )
        return clearance, radius

    def _check_contacts(self) -> None:
        for k, section in enumerate(self.string.sections):
            if not section.r_ext < self.hole_radius:
                raise ValueError(
                    f"string.sections[{k}] ({section.name or 'unnamed'}) has r_ext="
                    f"{section.r_ext!r} m, not inside the hole of radius {self.hole_radius:.6g} "
                    f"m (borehole.clearance={self.borehole.clearance!r} is the clearance of the "
                    "top section); set a larger borehole.clearance or a smaller r_ext"
                )
        clearance, _ = self.node_wall_contact()
        amplitude = self.numerics.imperfection_amplitude
        if self.string.sections and not amplitude < clearance.min():
            raise ValueError(
                f"NumericsParams.imperfection_amplitude={amplitude!r} must be smaller than the "
                f"smallest wall clearance of the sections, {clearance.min():.6g} m (the initial "
                "state must lie inside the wall)"
            )
        for k, (stab, node) in enumerate(
            zip(self.string.stabilisers, self.string.stabiliser_nodes, strict=True)
        ):
            if not stab.clearance < clearance[node]:
                raise ValueError(
                    f"string.stabilisers[{k}].clearance={stab.clearance!r} m must be smaller "
                    f"than the wall clearance {clearance[node]:.6g} m of the pipe at its depth "
                    f"{stab.depth!r} m (a stabiliser's blades reach further out than the pipe)"
                )

    def _context(self) -> Any:
        """Context of a derived copy: keeps accepting implausible values if ``self`` did."""
        if getattr(self, "_implausible_allowed", False):
            return allow_implausible()
        return contextlib.nullcontext()

    def with_a1(self, a1: float) -> DrillStringParams:
        """Return a copy with ``bit_torque.a1`` replaced by ``a1`` (m/s)."""
        with self._context():
            return dataclasses.replace(self, bit_torque=dataclasses.replace(self.bit_torque, a1=a1))

    def replace(self, **section_updates: Any) -> DrillStringParams:
        """Return a copy with some sections replaced or updated.

        Parameters
        ----------
        **section_updates
            ``section=value`` where ``value`` is either a new section object or a mapping
            of field updates applied to the current section with :func:`dataclasses.replace`.

        Returns
        -------
        DrillStringParams
            The validated copy.

        Examples
        --------
        >>> p = DrillStringParams().replace(
        ...     numerics={"t_end": 10.0}, analysis={"analysis_start": 2.0}
        ... )
        >>> p.numerics.t_end, p.analysis.analysis_start
        (10.0, 2.0)
        """
        changes: dict[str, Any] = {}
        with self._context():
            for name, value in section_updates.items():
                if name not in _SECTION_TYPES:
                    allowed = ", ".join(_SECTION_TYPES)
                    raise ValueError(f"unknown section {name!r}; allowed sections: {allowed}")
                if isinstance(value, dict):
                    value = dataclasses.replace(getattr(self, name), **value)
                changes[name] = value
            return dataclasses.replace(self, **changes)
