"""Parameters of the drill-string model: frozen dataclasses in SI units, TOML I/O, named sets.

The top-level object is :class:`DrillStringParams` with one section per concern;
:func:`paper_parameters` returns the paper's set (Tables 1-2).
"""

from uqdrill.params._model import (
    AnalysisParams,
    BitParams,
    BitTorqueParams,
    BoreholeParams,
    DampingParams,
    DrillStringParams,
    NumericsParams,
    StringParams,
    TopDriveParams,
)
from uqdrill.params._sets import paper_parameters
from uqdrill.params._toml import (
    from_toml_string,
    load_toml,
    params_hash,
    save_toml,
    to_toml_string,
)

__all__ = [
    "AnalysisParams",
    "BitParams",
    "BitTorqueParams",
    "BoreholeParams",
    "DampingParams",
    "DrillStringParams",
    "NumericsParams",
    "StringParams",
    "TopDriveParams",
    "from_toml_string",
    "load_toml",
    "paper_parameters",
    "params_hash",
    "save_toml",
    "to_toml_string",
]
