"""Stepped strings in the parameters: sections and stabilisers, their validation and TOML."""

from __future__ import annotations

import numpy as np
import pytest

from uqdrill.params import (
    DrillStringParams,
    ImplausibleParameterError,
    field_string_parameters,
    from_toml_string,
    paper_parameters,
    params_hash,
    to_toml_string,
)
from uqdrill.params._model import Stabiliser, StringParams, StringSection

STEEL = {"density": 7850.0, "youngs_modulus": 2.07e11, "shear_modulus": 7.96e10}
PIPE = {"r_ext": 0.0635, "r_int": 0.0543, **STEEL}
COLLAR = {"r_ext": 0.08255, "r_int": 0.0357, **STEEL}


def _two(**collar):
    return (
        StringSection(length=2700.0, element_length=20.0, **PIPE),
        StringSection(length=300.0, n_elements=30, **{**COLLAR, **collar}),
    )


def test_the_uniform_string_is_written_as_before_and_keeps_its_hash():
    text = to_toml_string(paper_parameters())
    assert "sections" not in text and "stabilisers" not in text
    assert from_toml_string(text) == paper_parameters()
    assert params_hash(field_string_parameters()) != params_hash(paper_parameters())


def test_from_sections_sets_length_elements_and_the_top_section():
    s = StringParams.from_sections(_two())
    assert s.length == 3000.0 and s.n_elements == 135 + 30
    assert (s.r_ext, s.r_int, s.density) == (PIPE["r_ext"], PIPE["r_int"], STEEL["density"])
    # element boundaries on the section boundary, equal elements inside each section
    depths = s.node_depths
    assert depths[135] == pytest.approx(2700.0, abs=1e-9) and depths[-1] == pytest.approx(3000.0)
    props = s.element_properties()
    np.testing.assert_allclose(props["length"][:135], 20.0)
    np.testing.assert_allclose(props["length"][135:], 10.0)
    assert np.all(props["r_ext"][135:] == COLLAR["r_ext"])
    assert list(np.bincount(s.section_of_element)) == [135, 30]


def test_a_target_element_length_is_rounded_to_whole_elements():
    sec = StringSection(length=100.0, element_length=30.0, **PIPE)
    assert sec.elements == 3
    assert StringSection(length=5.0, element_length=30.0, **PIPE).elements == 1


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"n_elements": 5, "element_length": 10.0}, "exactly one of n_elements"),
        ({"n_elements": 0, "element_length": 0.0}, "exactly one of n_elements"),
        ({"r_int": 0.09}, "r_int=0.09 must be smaller than r_ext"),
        ({"length": -1.0}, "length=-1.0 must be > 0"),
        ({"shear_modulus": 0.0}, "shear_modulus=0.0 must be > 0"),
    ],
)
def test_invalid_sections_are_refused(change, match):
    fields = {"length": 300.0, "n_elements": 30, **COLLAR, **change}
    with pytest.raises(ValueError, match=match):
        StringSection(**fields)


def test_an_implausible_section_suggests_the_unit_meant():
    with pytest.raises(ImplausibleParameterError, match="mm"):
        StringSection(length=300.0, n_elements=3, **{**COLLAR, "r_ext": 82.55, "r_int": 35.7})


def test_string_fields_must_agree_with_the_sections():
    sections = _two()
    with pytest.raises(ValueError, match=r"length=3000.0 must be 3100.0.*from_sections"):
        StringParams(n_elements=165, length=3000.0, sections=(*sections, sections[1].__class__(
            length=100.0, n_elements=1, **COLLAR)))  # fmt: skip
    with pytest.raises(ValueError, match="n_elements=150 must be 165"):
        StringParams(n_elements=150, length=3000.0, sections=sections)
    with pytest.raises(ValueError, match="r_ext=0.07 must be 0.0635, that of the top section"):
        StringParams(n_elements=165, length=3000.0, r_ext=0.07, sections=sections)
    with pytest.raises(ValueError, match="at least one"):
        StringParams.from_sections([])


def test_stabilisers_are_checked_against_the_string_and_the_hole():
    string = StringParams.from_sections(_two())
    with pytest.raises(ValueError, match="beyond the bit"):
        StringParams.from_sections(_two(), stabilisers=[{"depth": 3100.0, "clearance": 1e-3,
                                                        "stiffness": 1e7}])  # fmt: skip
    wide = StringParams.from_sections(
        _two(), stabilisers=[Stabiliser(depth=2990.0, clearance=0.03, stiffness=1e7)]
    )
    with pytest.raises(ValueError, match="stabilisers.0..clearance=0.03 m must be smaller"):
        DrillStringParams(string=wide, borehole=paper_parameters().borehole.__class__(
            clearance=0.04445))  # fmt: skip
    with pytest.raises(ValueError, match=r"sections\[1\].*not inside the hole"):
        paper_parameters().replace(string=string)  # 1 cm clearance: the collars do not fit
    with pytest.raises(ValueError, match="depth=0.0 must be > 0"):
        Stabiliser(depth=0.0, clearance=1e-3, stiffness=1e7)


def test_a_stabiliser_acts_on_the_nearest_node():
    s = StringParams.from_sections(
        _two(), stabilisers=[Stabiliser(depth=d, clearance=1e-3, stiffness=1e7)
                             for d in (2990.0, 2996.0, 1234.0)]
    )  # fmt: skip
    assert list(s.stabiliser_nodes) == [164, 165, 62]


def test_field_string_round_trips_through_toml():
    p = field_string_parameters()
    text = to_toml_string(p)
    assert "[[string.sections]]" in text
    q = from_toml_string(text)
    assert q == p and params_hash(q) == params_hash(p)


def test_toml_sections_with_units_and_derived_string_keys():
    text = """
[string]
[[string.sections]]
name = "5 in drill pipe"
length = "8858.27 ft"
r_ext = "2.5 in"
r_int = "2.138 in"
density = "7.85 g/cm^3"
youngs_modulus = "207 GPa"
shear_modulus = "79.6 GPa"
element_length = "20 m"
[[string.sections]]
length = "300 m"
r_ext = "3.25 in"
r_int = "1.40625 in"
density = 7850.0
youngs_modulus = 2.07e11
shear_modulus = 7.96e10
n_elements = 30
[[string.stabilisers]]
depth = "2990 m"
clearance = "0.03125 in"
stiffness = "1e7 N/m"
[borehole]
clearance = "1.75 in"
"""
    p = from_toml_string(text)
    s = p.string
    assert s.length == pytest.approx(3000.0, rel=1e-6) and s.n_elements == 135 + 30
    assert s.r_ext == pytest.approx(0.0635) and s.density == pytest.approx(7850.0)
    assert s.sections[1].r_ext == pytest.approx(0.08255)
    assert s.stabilisers[0].clearance == pytest.approx(0.00079375)
    assert s.sections[0].name == "5 in drill pipe"


@pytest.mark.parametrize(
    ("table", "match"),
    [
        ('[[string.sections]]\nlength = 10.0\ncolour = "red"', "unknown key 'colour'"),
        ("[[string.sections]]\nlength = 10.0\nn_elements = 2", "lacks r_ext, r_int"),
        ("[string]\nsections = 3", r"array of tables \(\[\[string.sections\]\]\)"),
        (
            '[[string.stabilisers]]\ndepth = "10 kN"\nclearance = 1e-3\nstiffness = 1e7',
            "string.stabilisers.depth",
        ),
    ],
)
def test_toml_sections_are_refused_with_a_message(table, match):
    with pytest.raises(ValueError, match=match):
        from_toml_string(table)
