"""TOML input and output of :class:`~uqdrill.params.DrillStringParams`.

The file holds one table per section (``[string]``, ``[top_drive]``, ...) with the field
names as keys. Values are numbers in SI units or strings with units read by
:func:`~uqdrill.params.parse_quantity` (``wob = "80 kN"``, ``omega_target = "100 rpm"``,
``length = "10000 ft"``, ``monitor_depths = ["500 m", "1 km"]``). A partial file is
completed with the defaults of ``DrillStringParams()``; unknown sections or keys are
rejected. A stepped string is an array of tables ``[[string.sections]]`` (top to bottom, keys
of :class:`~uqdrill.params.StringSection`) and stabilisers ``[[string.stabilisers]]``
(:class:`~uqdrill.params.Stabiliser`); with sections, the ``[string]`` keys ``length``,
``n_elements`` and the top section's radii and material may be left out (they follow from
the sections). Empty lists of sections and stabilisers are not written, so the uniform
string's text (and hash) is what it was before strings had sections. The ``[well]`` table
(:class:`~uqdrill.params.WellParams`) is written only when the well is not the default
vertical one, for the same reason; in a file it may name a survey instead of listing its
stations, ``survey_file = "survey.csv"`` (CSV or LAS, relative to the parameter file), whose
stations are read into ``survey_md``, ``survey_inclination`` and ``survey_azimuth`` (so the
canonical text and the hash hold the stations, not the file name). The text written by
:func:`to_toml_string` is canonical (SI floats, fixed section and key order, floats written
with ``repr`` so they round-trip exactly), which makes :func:`params_hash` a stable identifier
of a parameter set.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import os
import tomllib
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import tomli_w

from uqdrill.params._model import (
    _SECTION_TYPES,
    _TOP_SECTION_FIELDS,
    DrillStringParams,
    Stabiliser,
    StringParams,
    StringSection,
    WellParams,
)
from uqdrill.params._units import FIELD_UNITS, allow_implausible, parse_quantity

__all__ = [
    "from_toml_string",
    "load_toml",
    "params_hash",
    "save_toml",
    "text_hash",
    "to_toml_string",
]


#: Keys of [string] that hold arrays of tables (left out of a uniform string's text).
_TABLE_LISTS_KEYS = ("sections", "stabilisers")
#: List fields of sections whose items are tables (``[[string.sections]]``): item type.
_TABLE_LISTS: dict[str, type] = {
    "string.sections": StringSection,
    "string.stabilisers": Stabiliser,
}


def _section_to_dict(section: object, name: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for f in dataclasses.fields(section):  # type: ignore[arg-type]
        value = getattr(section, f.name)
        if f"{name}.{f.name}" in _TABLE_LISTS:
            if value:  # empty lists are left out: the text of a uniform string is unchanged
                out[f.name] = [_section_to_dict(item) for item in value]
            continue
        if name == "top_drive" and f.name == "axial_speed" and section.axial_mode != "velocity":  # type: ignore[attr-defined]
            continue  # 0 outside velocity mode: the text of the other modes is unchanged
        out[f.name] = list(value) if isinstance(value, tuple) else value
    return out


def to_toml_string(params: DrillStringParams) -> str:
    """Serialise ``params`` to canonical TOML text.

    Parameters
    ----------
    params : DrillStringParams
        The parameter set.

    Returns
    -------
    str
        TOML text with one table per section, every field written out.

    Examples
    --------
    >>> from uqdrill.params import DrillStringParams
    >>> print(to_toml_string(DrillStringParams()).splitlines()[0])
    [string]
    """
    if not isinstance(params, DrillStringParams):
        raise TypeError(f"expected DrillStringParams, got {type(params).__name__}")
    document = {
        name: _section_to_dict(getattr(params, name), name)
        for name in _SECTION_TYPES
        if not (name == "well" and params.well == WellParams())  # the vertical default
    }
    return tomli_w.dumps(document)


def from_toml_string(
    text: str,
    *,
    plausible: bool = True,
    stored: bool = False,
    base_dir: str | os.PathLike[str] | None = None,
) -> DrillStringParams:
    """Parse TOML text into a validated :class:`DrillStringParams`.

    Parameters
    ----------
    text : str
        TOML with tables named after the sections. Missing sections and keys take the
        defaults of ``DrillStringParams()``.
    plausible : bool
        Refuse magnitudes implausible for a drill string (default). ``False`` reads them
        as :func:`~uqdrill.params.allow_implausible` does: for the stored parameters of
        results that exist already (a database made from a verification case); the hard
        checks still apply.
    stored : bool
        The text is the stored canonical text of results that exist (a database, a result
        file): a field added after it was written (`LEGACY_FIELDS`) then takes the value it
        had in the version that wrote it, not today's default. ``False`` (default): missing
        keys take the defaults.
    base_dir : path, optional
        Folder that a relative ``[well] survey_file`` is read from (default: the current
        directory); :func:`load_toml` passes the parameter file's folder.

    Returns
    -------
    DrillStringParams

    Raises
    ------
    ValueError
        For invalid TOML, an unknown section or key (the message lists the allowed ones),
        a quantity that cannot be read or has the wrong dimension, or a value that fails
        validation (:class:`~uqdrill.params.ImplausibleParameterError` for a magnitude
        implausible for a drill string).

    Examples
    --------
    >>> text = '[bit_torque]\\nwob = "80 kN"\\n[top_drive]\\nomega_target = "120 rpm"'
    >>> p = from_toml_string(text)
    >>> p.bit_torque.wob, round(p.top_drive.omega_target, 4)
    (80000.0, 12.5664)
    """
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"invalid TOML parameter text: {exc}") from exc
    if stored:
        _fill_legacy(document)
    with contextlib.nullcontext() if plausible else allow_implausible():
        _read_survey_file(document, base_dir)
        return _parse(document)


def _read_survey_file(document: dict[str, Any], base_dir: str | os.PathLike[str] | None) -> None:
    """Replace ``[well] survey_file`` by the stations of the file (and ``shape = "survey"``)."""
    table = document.get("well")
    if not isinstance(table, dict) or "survey_file" not in table:
        return
    name = table.pop("survey_file")
    if not isinstance(name, str):
        raise ValueError(f"[well] survey_file must be a file name, got {name!r}")
    stations = [
        key for key in ("survey_md", "survey_inclination", "survey_azimuth") if key in table
    ]
    if stations:
        raise ValueError(
            f"[well] gives survey_file and {', '.join(stations)}: give the file or the stations"
        )
    path = Path(base_dir or ".") / name
    well = WellParams.from_survey(path)
    table.setdefault("shape", "survey")
    table["survey_md"] = list(well.survey_md)
    table["survey_inclination"] = list(well.survey_inclination)
    table["survey_azimuth"] = list(well.survey_azimuth)


#: Fields added after results were first stored, each with the field whose value it took in
#: the versions before it: ``numerics.rho_inf_lateral`` (generalized-alpha's spectral radius on
#: the lateral components) was ``numerics.rho_inf``, which then applied to every component.
LEGACY_FIELDS = {"numerics.rho_inf_lateral": "numerics.rho_inf"}


def _legacy_fields(document: dict[str, Any]) -> Iterator[tuple[dict[str, Any], str, Any]]:
    """Each `LEGACY_FIELDS` entry whose source field the document has: the table that holds
    (or would hold) the later field, its name, and the source field's value."""
    for path, source in LEGACY_FIELDS.items():
        section, name = path.split(".")
        src_section, src_name = source.split(".")
        table, src = document.get(section), document.get(src_section)
        if isinstance(table, dict) and isinstance(src, dict) and src_name in src:
            yield table, name, src[src_name]


def _fill_legacy(document: dict[str, Any]) -> None:
    for table, name, value in _legacy_fields(document):
        table.setdefault(name, value)


def _parse(document: dict[str, Any]) -> DrillStringParams:
    defaults = DrillStringParams()
    sections: dict[str, Any] = {}
    for name, table in document.items():
        if name not in _SECTION_TYPES:
            allowed = ", ".join(_SECTION_TYPES)
            raise ValueError(f"unknown parameter section [{name}]; allowed sections: {allowed}")
        if not isinstance(table, dict):
            raise ValueError(f"[{name}] must be a TOML table, got {table!r}")
        section_type = _SECTION_TYPES[name]
        allowed_keys = [f.name for f in dataclasses.fields(section_type)]
        for key in table:
            if key not in allowed_keys:
                raise ValueError(
                    f"unknown key {key!r} in [{name}]; allowed keys: {', '.join(allowed_keys)}"
                )
        values = {
            key: _table_list(f"{name}.{key}", value)
            if f"{name}.{key}" in _TABLE_LISTS
            else _with_units(name, key, value)
            for key, value in table.items()
        }
        if name == "string" and values.get("sections"):
            # what follows from the sections need not be written
            derived = StringParams.from_sections(values["sections"])
            for key in ("length", "n_elements", *_TOP_SECTION_FIELDS):
                values.setdefault(key, getattr(derived, key))
        sections[name] = dataclasses.replace(getattr(defaults, name), **values)
    return dataclasses.replace(defaults, **sections)


def _table_list(path: str, value: Any) -> tuple[Any, ...]:
    """The items of an array of tables ``[[path]]``, built with units read."""
    item_type = _TABLE_LISTS[path]
    if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
        raise ValueError(f"{path} must be an array of tables ([[{path}]]), got {value!r}")
    allowed = [f.name for f in dataclasses.fields(item_type)]
    items = []
    for k, table in enumerate(value):
        for key in table:
            if key not in allowed:
                raise ValueError(
                    f"unknown key {key!r} in [[{path}]] number {k + 1}; allowed keys: "
                    f"{', '.join(allowed)}"
                )
        required = [
            f.name
            for f in dataclasses.fields(item_type)
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        ]
        missing = [key for key in required if key not in table]
        if missing:
            raise ValueError(
                f"[[{path}]] number {k + 1} lacks {', '.join(missing)} (required keys: "
                f"{', '.join(required)})"
            )
        fields = {key: _with_units(path, key, v) for key, v in table.items()}
        items.append(item_type(**fields))
    return tuple(items)


def _with_units(section: str, key: str, value: Any) -> Any:
    """SI value of ``[section] key = value`` when the value carries units (strings)."""
    field = f"{section}.{key}"
    if field not in FIELD_UNITS:
        return value
    if isinstance(value, str):
        return parse_quantity(value, field)
    if isinstance(value, list):
        return [parse_quantity(v, field) if isinstance(v, str) else v for v in value]
    return value


def save_toml(params: DrillStringParams, path: str | os.PathLike[str]) -> None:
    """Write ``params`` to ``path`` as canonical TOML (UTF-8)."""
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(to_toml_string(params))


def load_toml(path: str | os.PathLike[str], *, plausible: bool = True) -> DrillStringParams:
    """Read a parameter file written by :func:`save_toml` or by hand (partial files allowed).

    ``plausible`` as in :func:`from_toml_string`. A file that sets nothing (empty, or only
    comments), that has an empty table, or that looks written by :func:`save_toml` (its
    ``[string]`` table complete) but lacks tables such a file has, is refused as empty or
    truncated (``ValueError``): it would run silently with the defaults. So is a file that is
    not UTF-8 text.
    """
    try:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
    except UnicodeDecodeError:
        raise ValueError(
            f"the parameter file {os.fspath(path)!r} is not a text file (it holds bytes that are "
            "not UTF-8 text); give a TOML file (uqdrill params --template writes one)"
        ) from None
    _check_complete(text, os.fspath(path))
    return from_toml_string(text, plausible=plausible, base_dir=Path(path).parent)


def _check_complete(text: str, where: str) -> None:
    """Refuse the text of a parameter file that is empty or truncated (see `load_toml`)."""
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        return  # from_toml_string says what is wrong
    if not document:
        raise ValueError(
            f"the parameter file {where!r} sets nothing (it is empty or holds only comments): "
            "it would run with the paper's defaults; give the sections to change (e.g. "
            '[bit_torque] wob = "100 kN"), or leave the file out to run the defaults'
        )
    empty = [name for name, table in document.items() if isinstance(table, dict) and not table]
    if empty:
        raise ValueError(
            f"the parameter file {where!r} has empty tables [{'], ['.join(empty)}]: the file "
            "may be truncated; give their keys or remove the headers"
        )
    string = document.get("string")
    complete = {f.name for f in dataclasses.fields(StringParams)} - set(_TABLE_LISTS_KEYS)
    if isinstance(string, dict) and complete <= set(string):  # written by save_toml
        written = set(tomllib.loads(to_toml_string(DrillStringParams())))
        missing = [name for name in _SECTION_TYPES if name in written and name not in document]
        if missing:
            raise ValueError(
                f"the parameter file {where!r} looks written by save_toml (its [string] table is "
                f"complete) but lacks [{'], ['.join(missing)}]: it is probably truncated; write "
                "it again, or remove the [string] keys you did not mean to set"
            )


#: Fields that bound what a run may cost but never change the results of a run that finishes:
#: left out of `params_hash`, so a database keeps its identity when a budget is changed or a
#: budget field is added to the package.
COST_ONLY_FIELDS = ("numerics.max_steps", "numerics.max_wall_time")


def params_hash(params: DrillStringParams | str) -> str:
    """SHA-256 hex digest of the canonical TOML text of ``params``, less `COST_ONLY_FIELDS`.

    Equal parameter sets give equal hashes, across processes and sessions; any change of a
    value that can change a result changes the hash. ``params`` may also be a stored canonical
    TOML text (as written by `to_toml_string`): its hash is computed on the text itself (see
    `text_hash`), so that a stored file keeps its hash when a later version adds fields.
    """
    if isinstance(params, str):
        return text_hash(params)
    if not isinstance(params, DrillStringParams):
        raise TypeError(f"expected DrillStringParams, got {type(params).__name__}")
    return text_hash(to_toml_string(params))


def text_hash(text: str) -> str:
    """`params_hash` of a stored canonical TOML text, computed on the text itself (so a file
    keeps its hash when a later version adds parameter fields): its tables less
    `COST_ONLY_FIELDS` and less the `LEGACY_FIELDS` that equal the field they were before,
    written back canonically."""
    document = tomllib.loads(text)
    for path in COST_ONLY_FIELDS:
        section, name = path.split(".")
        document.get(section, {}).pop(name, None)
    # a later field at the value it had before it existed does not change the identity
    for table, name, value in list(_legacy_fields(document)):
        if name in table and table[name] == value:
            table.pop(name)
    return hashlib.sha256(tomli_w.dumps(document).encode("utf-8")).hexdigest()
