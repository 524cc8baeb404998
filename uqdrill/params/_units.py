"""Units of the parameter fields, quantities with units, and plausible ranges.

One table, :data:`FIELD_UNITS`, gives the SI unit of every real-valued field as
``"section.field" -> unit``; the parameter files and the command line both read values
through :func:`parse_quantity`, which accepts a plain number (taken in that SI unit) or a
quantity with units (``"80 kN"``, ``"100 rpm"``, ``"10 ft"``, ``"18 klbf"``, ``"5 in"``,
parsed with pint) and returns the value in SI.

A second table gives a *plausible range* for the fields whose magnitude can be judged
physically (a drill string is not 3 m long; 80 N on the bit does not drill). A value
outside it is refused at construction of the parameters with
:class:`ImplausibleParameterError`, whose message gives the physical reason and suggests the
unit the number was probably meant in (``wob = 80`` -> "did you mean 80 kN?"). Values that
are meant, such as the non-drilling cases of verification tests, are built inside
:func:`allow_implausible`; the hard checks (signs, finiteness, consistency) always apply.
"""

from __future__ import annotations

import contextlib
import contextvars
import functools
import math
import numbers
import re
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

from uqdrill._errors import UqdrillError

__all__ = [
    "FIELD_UNITS",
    "ImplausibleParameterError",
    "PlausibleRange",
    "allow_implausible",
    "parse_quantity",
    "plausible_range",
]

_RPM = 2.0 * math.pi / 60.0  # rad/s per rpm

#: SI unit of every real-valued parameter field, keyed ``"section.field"`` (pint notation;
#: ``""`` is dimensionless). Integer and choice fields take no units and are not listed.
FIELD_UNITS: Mapping[str, str] = MappingProxyType(
    {
        "string.length": "m",
        "string.density": "kg/m^3",
        "string.r_ext": "m",
        "string.r_int": "m",
        "string.youngs_modulus": "Pa",
        "string.shear_modulus": "Pa",
        "string.poisson_ratio": "",
        "string.gravity": "m/s^2",
        "string.sections.length": "m",
        "string.sections.r_ext": "m",
        "string.sections.r_int": "m",
        "string.sections.density": "kg/m^3",
        "string.sections.youngs_modulus": "Pa",
        "string.sections.shear_modulus": "Pa",
        "string.sections.element_length": "m",
        "string.stabilisers.depth": "m",
        "string.stabilisers.clearance": "m",
        "string.stabilisers.stiffness": "N/m",
        "top_drive.mass": "kg",
        "top_drive.rotary_inertia": "kg*m^2",
        "top_drive.kp": "N*m*s/rad",
        "top_drive.ki": "N*m/rad",
        "top_drive.omega_target": "rad/s",
        "top_drive.axial_speed": "m/s",
        "bit.mass": "kg",
        "bit.rotary_inertia": "kg*m^2",
        "bit.rock_stiffness": "N/m",
        "borehole.clearance": "m",
        "borehole.wall_stiffness": "N/m^2",
        "borehole.wall_friction": "",
        "borehole.friction_regularisation": "m/s",
        "bit_torque.a1": "m/s",
        "bit_torque.a2": "m/(N*s)",
        "bit_torque.a3": "m/rad",
        "bit_torque.a4": "N*rad",
        "bit_torque.a5": "N*m",
        "bit_torque.epsilon": "rad/s",
        "bit_torque.wob": "N",
        "damping.translational": "N*s/m^2",
        "damping.rotational": "N*s",
        "numerics.rho_inf": "",
        "numerics.rho_inf_lateral": "",
        "numerics.rtol": "",
        "numerics.atol_position": "m",
        "numerics.atol_rotation": "rad",
        "numerics.dt_initial": "s",
        "numerics.dt_min": "s",
        "numerics.dt_max": "s",
        "numerics.explicit_dt": "s",
        "numerics.newton_tol": "",
        "numerics.t_end": "s",
        "numerics.output_dt": "s",
        "numerics.monitor_depths": "m",
        "numerics.imperfection_amplitude": "m",
        "numerics.max_wall_time": "s",
        "analysis.stick_threshold": "rad/s",
        "analysis.analysis_start": "s",
        "well.kickoff_depth": "m",
        "well.build_rate": "rad/m",
        "well.tangent_inclination": "rad",
        "well.azimuth": "rad",
        "well.hold_length": "m",
        "well.drop_rate": "rad/m",
        "well.final_inclination": "rad",
        "well.survey_md": "m",
        "well.survey_inclination": "rad",
        "well.survey_azimuth": "rad",
    }
)


@dataclass(frozen=True)
class PlausibleRange:
    """Range of values (SI) a field takes for a real drill string, and why.

    Attributes
    ----------
    low, high : float
        Inclusive bounds in the SI unit of the field.
    reason : str
        The physical reason, shown in the refusal message.
    suggest : tuple of str
        Units a bare number was probably meant in (pint notation); the message proposes
        those in which the number falls inside the range.
    """

    low: float
    high: float
    reason: str
    suggest: tuple[str, ...] = ()


_PLAUSIBLE: dict[str, PlausibleRange] = {
    "string.length": PlausibleRange(
        10.0,
        2.0e4,
        "a drill string is at least one joint of pipe (about 9 m) long and no well is "
        "deeper than about 12.3 km measured depth",
        ("km",),
    ),
    "string.density": PlausibleRange(
        1.0e3,
        2.0e4,
        "drill-string materials weigh 2700 (aluminium) to 15600 (tungsten carbide) kg/m^3, "
        "steel 7850",
        ("g/cm^3", "lb/ft^3"),
    ),
    "string.r_ext": PlausibleRange(
        0.01,
        0.5,
        "drill pipe, collars and casing have outer radii from about 1.5 cm to 25 cm "
        "(outer diameters 1.3 in to 20 in); r_ext is a radius, not a diameter",
        ("mm", "cm", "in"),
    ),
    "string.youngs_modulus": PlausibleRange(
        1.0e10,
        1.0e12,
        "Young's modulus of drill-string materials: aluminium 70 GPa, titanium 110 GPa, "
        "steel 207 GPa, tungsten carbide 600 GPa",
        ("GPa", "psi"),
    ),
    "string.shear_modulus": PlausibleRange(
        5.0e9,
        5.0e11,
        "shear modulus of drill-string materials: aluminium 26 GPa, titanium 44 GPa, "
        "steel 80 GPa, tungsten carbide 250 GPa",
        ("GPa", "psi"),
    ),
    "string.gravity": PlausibleRange(
        0.0, 30.0, "9.81 m/s^2 on Earth; 0 switches gravity off", ("cm/s^2",)
    ),
    "string.sections.length": PlausibleRange(
        0.1,
        2.0e4,
        "a section is at least a short sub (tens of centimetres) and no well is deeper than "
        "about 12.3 km measured depth",
        ("km", "ft"),
    ),
    "string.stabilisers.clearance": PlausibleRange(
        0.0,
        0.1,
        "stabiliser blades are at or a few millimetres under the hole gauge; clearance is "
        "the radial gap in m",
        ("mm", "in"),
    ),
    "top_drive.mass": PlausibleRange(
        1.0e2,
        1.0e6,
        "the effective mass of the top drive and travelling block is tonnes to hundreds of tonnes",
        ("t", "lb"),
    ),
    "top_drive.omega_target": PlausibleRange(
        1.0 * _RPM,
        600.0 * _RPM,
        "rotary drilling turns the string at 1 to 600 rpm (top drives up to about 250 rpm); "
        "the value is an angular speed in rad/s",
        ("rpm",),
    ),
    "top_drive.axial_speed": PlausibleRange(
        -2.0,
        2.0,
        "a top drive picks up and slacks off (trips) at up to about 1 m/s (3 600 m/h); the "
        "value is a speed in m/s, positive down",
        ("m/min", "m/hr"),
    ),
    "bit.mass": PlausibleRange(
        1.0,
        2.0e5,
        "the effective mass of a bit and bottom-hole assembly is kilograms to about 200 tonnes",
        ("t",),
    ),
    "borehole.clearance": PlausibleRange(
        1.0e-3,
        1.0,
        "the radial gap between the string and the borehole wall is millimetres to tens of "
        "centimetres (hole diameters are below about 1 m)",
        ("mm", "cm", "in"),
    ),
    "borehole.wall_friction": PlausibleRange(
        0.0,
        1.5,
        "Coulomb coefficients of steel on rock or casing are 0.1 to 0.5",
        ("percent",),
    ),
    "well.build_rate": PlausibleRange(
        0.0,
        math.pi / 180.0,
        "directional wells build and turn at up to about 10-15 deg/30 m (short-radius "
        "wells about 30 deg/30 m, 1 deg/m); the rate is in rad/m, write e.g. '3 deg/30m'",
    ),
    "well.kickoff_depth": PlausibleRange(
        0.0, 2.0e4, "no well is deeper than about 12.3 km measured depth", ("km", "ft")
    ),
    "bit_torque.wob": PlausibleRange(
        1.0e3,
        2.0e6,
        "drilling puts 1 kN to about 1 MN (225 klbf) on the bit",
        ("kN", "klbf"),
    ),
}

_PLAUSIBLE["well.drop_rate"] = _PLAUSIBLE["well.build_rate"]

# a section's radii and material are judged as the uniform string's
for _name in ("density", "r_ext", "youngs_modulus", "shear_modulus"):
    _PLAUSIBLE[f"string.sections.{_name}"] = _PLAUSIBLE[f"string.{_name}"]
del _name

#: Fewest output intervals the analysis window ``[analysis_start, t_end]`` must hold: SSI,
#: stick fraction and stick phases from fewer samples are not statistics of the motion.
MIN_WINDOW_INTERVALS = 10

#: ``a1`` is refused beyond this multiple of ``a2 * wob``: ``a1 / a2`` is the bit force below
#: which the law's rate of penetration vanishes at low speed, so a threshold ten times the
#: applied WOB means a bit that never cuts.
A1_MAX_OVER_A2_WOB = 10.0


class ImplausibleParameterError(UqdrillError, ValueError):
    """A parameter value that is valid mathematically but not for a real drill string.

    The message names the field and value, gives the plausible range and its physical
    reason, and suggests the unit the value was probably meant in. Build the parameters
    inside :func:`allow_implausible` if the value is intended.
    """


_ALLOWED: contextvars.ContextVar[bool] = contextvars.ContextVar(
    "uqdrill_allow_implausible", default=False
)


@contextlib.contextmanager
def allow_implausible() -> Iterator[None]:
    """Context in which parameters outside their plausible ranges are accepted.

    For deliberate non-drilling cases (verification against closed forms, stress tests).
    Only the plausibility checks are lifted; hard checks (finite, positive, consistent)
    still apply. The setting is local to the current thread / context (``contextvars``) and
    covers every parameter object constructed inside the ``with`` block; a
    :class:`~uqdrill.params.DrillStringParams` built there also keeps accepting its values
    in :meth:`~uqdrill.params.DrillStringParams.with_a1` and
    :meth:`~uqdrill.params.DrillStringParams.replace` later.

    Examples
    --------
    >>> from uqdrill.params import BitTorqueParams
    >>> with allow_implausible():
    ...     BitTorqueParams(wob=1.0).wob
    1.0
    """
    token = _ALLOWED.set(True)
    try:
        yield
    finally:
        _ALLOWED.reset(token)


def implausible_allowed() -> bool:
    """Whether :func:`allow_implausible` is active in the current context."""
    return _ALLOWED.get()


def plausible_range(field: str) -> PlausibleRange | None:
    """Plausible range of ``field`` (``"section.field"``), or ``None`` if it has none.

    Examples
    --------
    >>> plausible_range("bit_torque.wob").low
    1000.0
    """
    _unit_of(field)
    return _PLAUSIBLE.get(field)


@functools.cache
def _registry() -> Any:
    import pint  # deferred: sweep workers and the solver never parse units

    return pint.UnitRegistry()


def _unit_of(field: str) -> str:
    try:
        return FIELD_UNITS[field]
    except KeyError:
        known = ", ".join(FIELD_UNITS)
        raise ValueError(
            f"{field!r} is not a real-valued parameter field; fields with units: {known}"
        ) from None


def _show_unit(unit: str) -> str:
    return unit if unit else "dimensionless"


def parse_quantity(value: object, field: str) -> float:
    """Read the value of a parameter field, with or without units, in SI.

    Parameters
    ----------
    value : float, int, str or pint.Quantity
        A plain number is taken in the field's SI unit (``80000`` for ``bit_torque.wob`` is
        80 kN). A string is parsed by pint: ``"80 kN"``, ``"18 klbf"``, ``"100 rpm"``,
        ``"10 ft"``, ``"5 in"``, ``"207 GPa"``; a string without a unit (``"80000"``) is
        again a number in SI.
    field : str
        ``"section.field"`` as in the parameter file, e.g. ``"bit_torque.wob"``,
        ``"top_drive.omega_target"``; :data:`FIELD_UNITS` lists them with their SI units.

    Returns
    -------
    float
        The value in the field's SI unit. Its plausibility is judged when the parameter
        object is built, not here.

    Raises
    ------
    ValueError
        For an unknown field, a text pint cannot read, an unknown unit, or a unit of the
        wrong dimension (the message names the expected SI unit).

    Examples
    --------
    >>> parse_quantity("80 kN", "bit_torque.wob")
    80000.0
    >>> parse_quantity("100 rpm", "top_drive.omega_target") == 100 * 2 * 3.141592653589793 / 60
    True
    >>> round(parse_quantity("10000 ft", "string.length"), 1)
    3048.0
    >>> parse_quantity(0.01, "borehole.clearance")
    0.01
    """
    unit = _unit_of(field)
    if isinstance(value, bool):
        raise ValueError(f"{field} must be a number or a quantity with units, got {value!r}")
    if isinstance(value, numbers.Real):
        return float(value)
    if isinstance(value, str):
        simple = _simple_quantity(value, unit)
        if simple is not None:
            return simple
    ureg = _registry()
    if isinstance(value, str):
        text = value.strip()
        if "," in text:  # pint reads "1,5" as 15
            raise ValueError(
                f"{field}={value!r}: a comma in a number is ambiguous (a decimal comma or a "
                "thousands separator); write it with a decimal point and no separators, e.g. "
                f"'1.5' or '{_example(field)}'"
            )
        if unit == "rad/m":  # a rate per course length as the field writes it: "3 deg/30m"
            text = _PER_COURSE.sub(r"/(\g<length> \g<unit>)", text)
        try:
            quantity = ureg.Quantity(text)
        except Exception as exc:  # pint raises several types (undefined unit, syntax)
            raise ValueError(
                f"{field}={value!r} is not a number or a quantity pint can read ({exc}); "
                f"give a number in {_show_unit(unit)} or a number with a unit such as "
                f"'{_example(field)}'"
            ) from None
    elif isinstance(value, ureg.Quantity):
        quantity = value
    else:
        raise ValueError(
            f"{field} must be a number or a quantity with units, got {type(value).__name__}"
        )
    if not isinstance(quantity, ureg.Quantity):  # pint returns a bare number for "80000"
        return float(quantity)
    if quantity.dimensionless and unit and str(quantity.units) == "dimensionless":
        return float(quantity.magnitude)  # a number without units: SI
    target = ureg.Unit(unit) if unit else ureg.dimensionless
    try:
        if quantity.units == ureg.rpm and unit == "rad/s":
            si = float(quantity.magnitude) * 2.0 * math.pi / 60.0  # as the defaults write it
        else:
            si = float(quantity.to(target).magnitude)
    except Exception:
        raise ValueError(
            f"{field}={value!r} has units of {quantity.dimensionality}, but the field is in "
            f"{_show_unit(unit)} ({target.dimensionality}); e.g. '{_example(field)}'"
        ) from None
    if not math.isfinite(si):
        raise ValueError(f"{field}={value!r} must be finite")
    return si


#: A number with one of the units whose conversion to SI is exact in floating point (a power of
#: ten of at least 1, whole seconds, rpm as `parse_quantity` converts it): unit -> (SI unit,
#: factor). These are read without pint (its import and registry cost most of a quick
#: command's second); anything else goes through pint.
_SIMPLE_UNITS: Mapping[str, tuple[str, float]] = MappingProxyType(
    {
        "N": ("N", 1.0),
        "kN": ("N", 1e3),
        "MN": ("N", 1e6),
        "N m": ("N*m", 1.0),
        "N*m": ("N*m", 1.0),
        "kN m": ("N*m", 1e3),
        "kN*m": ("N*m", 1e3),
        "m": ("m", 1.0),
        "km": ("m", 1e3),
        "s": ("s", 1.0),
        "min": ("s", 60.0),
        "h": ("s", 3600.0),
        "m/s": ("m/s", 1.0),
        "rad/s": ("rad/s", 1.0),
        "Pa": ("Pa", 1.0),
        "kPa": ("Pa", 1e3),
        "MPa": ("Pa", 1e6),
        "GPa": ("Pa", 1e9),
        "kg": ("kg", 1.0),
    }
)
_SIMPLE = re.compile(
    r"^\s*(?P<number>[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)\s*"
    r"(?P<unit>(?:[A-Za-z/]+(?:[ *][A-Za-z/]+)*)?)\s*$"
)


def _simple_quantity(text: str, unit: str) -> float | None:
    """``text`` in SI when it is a number with no unit or a unit of `_SIMPLE_UNITS` of the
    field's dimension (the float pint would give), else None (left to pint)."""
    m = _SIMPLE.match(text)
    if m is None:
        return None
    number, written = float(m["number"]), m["unit"]
    if not math.isfinite(number):
        return None
    if not written:
        return number
    if written == "rpm" and unit == "rad/s":
        return number * 2.0 * math.pi / 60.0  # as parse_quantity converts rpm
    si, factor = _SIMPLE_UNITS.get(written, ("", 0.0))
    if not factor or si != unit:
        return None
    return number * factor


#: ``/30m``, ``/100 ft`` at the end of a rate: pint would read ``deg/30m`` as ``deg/30*m``.
_PER_COURSE = re.compile(r"/\s*(?P<length>\d+(?:\.\d*)?)\s*(?P<unit>[A-Za-z]+)\s*$")


def _example(field: str) -> str:
    rng = _PLAUSIBLE.get(field)
    unit = FIELD_UNITS[field]
    if rng is not None and rng.suggest:
        return f"1 {rng.suggest[0]}"
    return f"1 {unit}" if unit else "0.5"


def _format_si(value: float, unit: str) -> str:
    """``value`` in ``unit`` for a message: prefixed for N, Pa and m, rpm for rad/s."""
    if unit in ("N", "Pa", "m") and value > 0.0:
        return f"{_registry().Quantity(value, unit).to_compact():~.4g}"
    text = f"{value:.4g} {unit}".strip()
    if unit == "rad/s":
        text += f" = {value / _RPM:.4g} rpm"
    return text


def suggestions(
    value: float, field: str, low: float, high: float, units: tuple[str, ...]
) -> list[str]:
    """Units in which the number ``value`` would fall inside ``[low, high]`` (SI)."""
    ureg = _registry()
    target = ureg.Unit(FIELD_UNITS[field]) if FIELD_UNITS[field] else ureg.dimensionless
    out = []
    for unit in units:
        si = float(ureg.Quantity(value, unit).to(target).magnitude)
        if low <= si <= high:
            out.append(f"{value:g} {unit}")
    return out


def implausible_message(
    owner: str,
    name: str,
    value: float,
    field: str,
    low: float,
    high: float,
    reason: str,
    units: tuple[str, ...],
) -> str:
    """Text of an :class:`ImplausibleParameterError` for ``owner.name = value``."""
    unit = FIELD_UNITS[field]
    text = (
        f"{owner}.{name}={value!r} is not plausible for a drill string: {field} is "
        f"{'in ' + unit if unit else 'dimensionless'} and lies in "
        f"[{_format_si(low, unit)}, {_format_si(high, unit)}] ({reason})."
    )
    guesses = suggestions(value, field, low, high, units)
    if guesses:
        key = field.split(".")[1]
        text += (
            f" Did you mean {' or '.join(guesses)}? Parameter files and the command line "
            f'accept units: {key} = "{guesses[0]}".'
        )
    text += (
        " If the value is intended, build the parameters inside uqdrill.params.allow_implausible()."
    )
    return text
