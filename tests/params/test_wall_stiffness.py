"""The boundary check of a deviated well's wall stiffness (issue 21, section 2): the soft
string's static side force per unit length over the penalty stiffness is the wall penetration
of the string at rest; above a quarter of the clearance the run is refused, naming the
stiffness that gives 5 % (``uqdrill.params.wall_stiffness_for``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uqdrill.params import (
    DEG_PER_30M,
    ImplausibleParameterError,
    allow_implausible,
    check_wall_stiffness,
    paper_parameters,
    soft_string_of,
    static_side_force,
    wall_stiffness_for,
)


def _j(inc=60.0, **borehole):
    with allow_implausible():
        return paper_parameters().replace(
            well={
                "shape": "J",
                "kickoff_depth": 500.0,
                "build_rate": 3.0 * DEG_PER_30M,
                "tangent_inclination": math.radians(inc),
            },
            bit={"lateral": "free"},
            borehole={"wall_friction": 0.25, **borehole},
        )


def test_the_side_force_is_the_soft_strings_largest_contact_load():
    p = _j()
    q = max(
        float(np.max(r.normal_force / np.diff(r.md)))
        for r in (soft_string_of(p, element_length=10.0, on_bottom=b) for b in (False, True))
    )
    assert static_side_force(p) == q
    # the tension in the build dominates it: more than the tangent's w sin(a)
    s = p.string
    w = s.density * math.pi * (s.r_ext**2 - s.r_int**2) * s.gravity
    assert q > 2.0 * w * math.sin(math.radians(60.0))
    assert static_side_force(paper_parameters()) == 0.0


@pytest.mark.parametrize("inc", [30.0, 60.0, 90.0])
def test_the_stiffness_chosen_presses_the_string_five_percent_of_the_clearance(inc):
    p = _j(inc)
    k = wall_stiffness_for(p)
    fraction = static_side_force(p) / (k * p.borehole.clearance)
    assert 0.045 < fraction <= 0.05  # rounded up to two digits
    check_wall_stiffness(p.replace(borehole={"wall_stiffness": k}))


def test_a_soft_wall_in_a_deviated_well_is_refused_with_the_stiffness_to_use():
    p = _j()  # the default 1e5 N/m^2: 6.7 mm of a 10 mm clearance
    with pytest.raises(ImplausibleParameterError, match=r"wall_stiffness >= 1\.4e\+06"):
        check_wall_stiffness(dataclass_copy(p))
    from uqdrill.simulation import simulate

    with pytest.raises(ImplausibleParameterError, match="67 % of the clearance"):
        simulate(dataclass_copy(p))  # refused before any step


def test_vertical_wells_and_deliberate_sets_pass():
    check_wall_stiffness(paper_parameters().replace(borehole={"wall_stiffness": 1.0}))
    check_wall_stiffness(_j())  # built inside allow_implausible


def dataclass_copy(p):
    """The same set built outside allow_implausible (so the check applies)."""
    from uqdrill.params import from_toml_string, to_toml_string

    return from_toml_string(to_toml_string(p))
