"""Parameter spaces: validation through the parameter dataclasses, maps, JSON, designs."""

from __future__ import annotations

import numpy as np
import pytest

from uqdrill.params import paper_parameters
from uqdrill.space import Axis, ParameterSpace, SpaceError, grid, qmc, sparse_grid


def _space(params=None) -> ParameterSpace:
    return ParameterSpace(
        [
            Axis(name="a1", path="bit_torque.a1", lo=1e-3, hi=6e-3, units="m/s"),
            Axis(name="a5", path="bit_torque.a5", lo=1e3, hi=2e3, units="N m", scale="log"),
            Axis(name="wob", path="bit_torque.wob", lo=6e4, hi=1.4e5, units="N", role="design"),
        ],
        params=params,
    )


def test_apply_sets_each_field_and_nothing_else():
    p = paper_parameters()
    q = _space(p).apply(p, [2e-3, 1.5e3, 8e4])
    assert (q.bit_torque.a1, q.bit_torque.a5, q.bit_torque.wob) == (2e-3, 1.5e3, 8e4)
    assert q.bit_torque.a2 == p.bit_torque.a2
    assert q.string == p.string and q.top_drive == p.top_drive


def test_roles_and_lookup():
    s = _space()
    assert s.uncertain == ("a1", "a5") and s.design == ("wob",)
    assert s.index("bit_torque.wob") == 2 and s.axis("a5").scale == "log"
    with pytest.raises(SpaceError, match="no axis 'kp'"):
        s.axis("kp")


@pytest.mark.parametrize(
    ("axis", "match"),
    [
        (dict(name="x", path="bit_torque.nope", lo=0.0, hi=1.0), "has no field 'nope'"),
        (dict(name="x", path="bitt.a1", lo=0.0, hi=1.0), "not a parameter section"),
        (dict(name="n", path="string.n_elements", lo=10.0, hi=20.0), "only float fields"),
        (dict(name="wob", path="bit_torque.wob", lo=-1e3, hi=1e5), "invalid model"),
        (dict(name="eps", path="bit_torque.epsilon", lo=0.0, hi=2.0), "invalid model"),
    ],
)
def test_axes_that_make_invalid_models_are_refused(axis, match):
    with pytest.raises(SpaceError, match=match):
        ParameterSpace([Axis(**axis)], params=paper_parameters())


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(name="a1", path="bit_torque.a1", lo=2.0, hi=1.0), "smaller than"),
        (dict(name="a1", path="bit_torque.a1", lo=0.0, hi=1.0, scale="log"), "lo > 0"),
        (dict(name="a 1", path="bit_torque.a1", lo=0.0, hi=1.0), "identifier"),
        (dict(name="a1", path="a1", lo=0.0, hi=1.0), "section.field"),
        (dict(name="a1", path="bit_torque.a1", lo=0.0, hi=float("nan")), "finite"),
        (dict(name="a1", path="bit_torque.a1", lo=0.0, hi=1.0, role="random"), "role"),
    ],
)
def test_inconsistent_axes_are_refused(kwargs, match):
    with pytest.raises(SpaceError, match=match):
        Axis(**kwargs)


def test_duplicate_axes_are_refused():
    a = Axis(name="a1", path="bit_torque.a1", lo=0.0, hi=1e-2)
    b = Axis(name="a1b", path="bit_torque.a1", lo=0.0, hi=1e-2)
    with pytest.raises(SpaceError, match="paths must be distinct"):
        ParameterSpace([a, b])


def test_check_points_shapes_and_bounds():
    s = _space()
    assert s.check_points([2e-3, 1.5e3, 8e4]).shape == (1, 3)
    with pytest.raises(SpaceError, match=r"shape \(n, 3\)"):
        s.check_points(np.zeros((4, 2)))
    with pytest.raises(SpaceError, match="outside the space's bounds"):
        s.check_points([7e-3, 1.5e3, 8e4])
    with pytest.raises(SpaceError, match="non-finite"):
        s.check_points([np.nan, 1.5e3, 8e4])
    with pytest.raises(SpaceError, match="string"):
        s.check_points("0:1:3")
    one = ParameterSpace.a1_only(0.0, 2e-2)
    assert one.check_points([1e-3, 2e-3]).shape == (2, 1)


def test_unit_cube_maps_invert_and_log_axis_is_geometric():
    s = _space()
    u = np.array([[0.0, 0.5, 1.0], [0.25, 1.0, 0.0]])
    x = s.from_unit(u)
    np.testing.assert_allclose(s.to_unit(x), u, atol=1e-14)
    np.testing.assert_allclose(x[0, 1], np.sqrt(1e3 * 2e3), rtol=1e-14)


def test_json_round_trip_and_one_axis_space():
    s = _space()
    assert ParameterSpace.from_json(s.to_json()) == s
    one = ParameterSpace.a1_only(0.0, 0.02)
    assert one.names == ("a1",) and one.paths == ("bit_torque.a1",)
    with pytest.raises(SpaceError, match="not a uqdrill parameter space"):
        ParameterSpace.from_json('{"axes": [{"name": "a1"}]}')


def test_grid_covers_the_bounds_exactly():
    s = _space()
    pts = grid(s, [3, 4, 2])
    assert pts.shape == (24, 3)
    np.testing.assert_array_equal(pts.min(axis=0), s.lower)
    np.testing.assert_array_equal(pts.max(axis=0), s.upper)
    assert len(np.unique(pts[:, 1])) == 4
    ratios = np.diff(np.log(np.unique(pts[:, 1])))
    np.testing.assert_allclose(ratios, ratios[0], rtol=1e-12)  # log axis: geometric
    with pytest.raises(SpaceError, match="one count per axis"):
        grid(s, [3, 4])


@pytest.mark.parametrize("kind", ["sobol", "halton", "lhs"])
def test_qmc_designs_fill_the_box_and_are_seeded(kind):
    s = _space()
    pts = qmc(s, 256, kind=kind, seed=3)
    assert pts.shape == (256, 3)
    s.check_points(pts)
    u = s.to_unit(pts)
    # every axis is covered: each of 8 equal bins of every axis holds 32 +- 12 points
    for j in range(3):
        counts = np.histogram(u[:, j], bins=8, range=(0, 1))[0]
        assert counts.min() >= 20 and counts.max() <= 44, counts
    np.testing.assert_array_equal(pts, qmc(s, 256, kind=kind, seed=3))
    assert not np.array_equal(pts, qmc(s, 256, kind=kind, seed=4))


def test_sobol_needs_a_power_of_two():
    with pytest.raises(SpaceError, match="use 64 or 128"):
        qmc(_space(), 100)


def test_sparse_grid_is_nested_and_covers_the_bounds():
    s = _space()
    lo, hi = sparse_grid(s, 1), sparse_grid(s, 2)
    assert len(lo) < len(hi)
    as_set = {tuple(row) for row in np.round(s.to_unit(hi), 12)}
    assert all(tuple(row) in as_set for row in np.round(s.to_unit(lo), 12))  # nested
    np.testing.assert_array_equal(hi.min(axis=0), s.lower)
    np.testing.assert_array_equal(hi.max(axis=0), s.upper)
    assert len(sparse_grid(s, 0)) == 1
