"""Parameters of the drill-string model: frozen dataclasses in SI units, TOML I/O, named sets.

The top-level object is :class:`DrillStringParams` with one section per concern;
:func:`paper_parameters` returns the paper's set (Tables 1-2), :func:`field_string_parameters`
a stepped string of drill pipe over drill collars with two stabilisers. The well path
(:class:`WellParams`: vertical by default, a named shape or a survey) becomes a borehole
centreline by the minimum-curvature method (:class:`WellPath`, :func:`read_survey`), along
which :func:`soft_string` gives the soft-string torque and drag of the field's reference
model and :func:`sinusoidal_buckling_load` Dawson and Paslay's buckling load. Values
are in SI; parameter files and the command line also take quantities with units
(:func:`parse_quantity`, :data:`FIELD_UNITS`), and magnitudes implausible for a drill string
are refused with a message that suggests the unit meant (:func:`allow_implausible` lifts the
check).
"""

from uqdrill.params._buckling import helical_buckling_load, sinusoidal_buckling_load
from uqdrill.params._initial_state import StaticGuess, static_guess
from uqdrill.params._model import (
    AnalysisParams,
    BitParams,
    BitTorqueParams,
    DrillStringParams,
    NumericsParams,
    WellParams,
)
from uqdrill.params._sets import DATABASE_NUMERICS, field_string_parameters, paper_parameters
from uqdrill.params._soft_string import (
    SoftStringResult,
    check_wall_stiffness,
    soft_string,
    soft_string_of,
    static_side_force,
    wall_stiffness_for,
)
from uqdrill.params._toml import (
    from_toml_string,
    load_toml,
    params_hash,
    save_toml,
    to_toml_string,
)
from uqdrill.params._units import (
    FIELD_UNITS,
    ImplausibleParameterError,
    allow_implausible,
    parse_quantity,
)
from uqdrill.params._well import (
    DEG_PER_30M,
    CentrelineSamples,
    SurveyFormatError,
    WellPath,
    WellPathError,
    preset_stations,
    read_survey,
)

__all__ = [
    "DATABASE_NUMERICS",
    "DEG_PER_30M",
    "FIELD_UNITS",
    "AnalysisParams",
    "BitParams",
    "BitTorqueParams",
    "CentrelineSamples",
    "DrillStringParams",
    "ImplausibleParameterError",
    "NumericsParams",
    "SoftStringResult",
    "StaticGuess",
    "SurveyFormatError",
    "WellParams",
    "WellPath",
    "WellPathError",
    "allow_implausible",
    "check_wall_stiffness",
    "field_string_parameters",
    "from_toml_string",
    "helical_buckling_load",
    "load_toml",
    "paper_parameters",
    "params_hash",
    "parse_quantity",
    "preset_stations",
    "read_survey",
    "save_toml",
    "sinusoidal_buckling_load",
    "soft_string",
    "soft_string_of",
    "static_guess",
    "static_side_force",
    "to_toml_string",
    "wall_stiffness_for",
]
