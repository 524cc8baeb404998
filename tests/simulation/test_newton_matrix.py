"""The analytic Newton matrix of the implicit step against finite differences of the residual.

The matrix (``solver/src/integrator.cpp``) is assembled from each load's tangent
(``solver/src/loads.cpp``), the inertia and the generalized-alpha coefficients, with the left
Jacobian of the exponential map on the rotation columns. Finite differences of the residual
(the core's verification path, ``core_overrides={"newton_matrix": 1}``) give the same matrix
to their truncation error, for every 3x3 sub-block (translation and rotation rows and
columns) of every block, in states that exercise every load: a spinning, whirling paper
string in wall contact, the same with wall friction, the field string with its stabilisers,
and a laterally free bit on a string hanging from the hook load with the bit torque taken
from the constant WOB. Tolerances in
``tests/tolerances.py``.
"""

from __future__ import annotations

import numpy as np
import pytest
import tolerances as tol

from uqdrill.params import field_string_parameters, paper_parameters
from uqdrill.simulation import simulate
from uqdrill.simulation._simulate import RodModel


def _short(p, n=30):
    return p.replace(
        string={"n_elements": n}, numerics={"t_end": 10.0}, analysis={"analysis_start": 0.0}
    )


def _matrices(p, t, dt=0.02, seed=0):
    model = RodModel(p)
    model.core.advance(t)
    st = model.get_state()
    rng = np.random.default_rng(seed)
    d = np.hstack([st["v"], st["w"]]) * dt
    d += 1e-6 * rng.standard_normal(d.shape)
    d = np.ascontiguousarray(d)
    analytic = model.core.newton_matrix(d, dt, True)
    fd = model.core.newton_matrix(d, dt, False)
    return analytic, fd


def _worst(analytic, fd):
    worst = 0.0
    for a, f in zip(analytic, fd, strict=True):
        for r in (0, 3):
            for c in (0, 3):
                sa, sf = a[:, r : r + 3, c : c + 3], f[:, r : r + 3, c : c + 3]
                scale = np.abs(sf).max()
                if scale > 0:
                    worst = max(worst, float(np.abs(sa - sf).max() / scale))
                else:
                    assert np.abs(sa).max() == 0.0
    return worst


CASES = {
    "paper": lambda: _short(paper_parameters()),
    "wall_friction": lambda: _short(
        paper_parameters().replace(borehole={"wall_friction": 0.3}, bit_torque={"a1": 2.0e-3})
    ),
    "field_string": lambda: field_string_parameters().replace(
        numerics={"t_end": 10.0}, analysis={"analysis_start": 0.0}
    ),
    "free_bit_hook_load_wob": lambda: _short(
        paper_parameters().replace(
            bit_torque={"force_source": "wob"},
            bit={"lateral": "free"},
            top_drive={"axial_mode": "hook_load"},
        )
    ),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_analytic_newton_matrix_matches_finite_differences(name):
    p = CASES[name]()
    analytic, fd = _matrices(p, t=3.0)
    assert _worst(analytic, fd) < tol.NEWTON_MATRIX_RTOL


def test_the_matrix_check_catches_a_wrong_matrix():
    # the comparison fails when one tangent term is off by 1 % (so it can fail)
    analytic, fd = _matrices(CASES["paper"](), t=3.0)
    wrong = [m.copy() for m in analytic]
    wrong[1][5, 3:, 3:] *= 1.01
    assert _worst(wrong, fd) > tol.NEWTON_MATRIX_RTOL


def test_runs_with_either_matrix_agree():
    p = CASES["wall_friction"]()
    a = simulate(p)
    f = simulate(p, core_overrides={"newton_matrix": 1})
    assert np.max(np.abs(a.channels["bit_speed"] - f.channels["bit_speed"])) < (
        tol.NEWTON_MATRIX_RUN_ATOL
    )


def test_newton_matrix_refuses_bad_input():
    model = RodModel(CASES["paper"]())
    with pytest.raises(ValueError, match="shape"):
        model.core.newton_matrix(np.zeros((3, 6)), 0.01, True)
    with pytest.raises(ValueError, match="dt"):
        model.core.newton_matrix(np.zeros((31, 6)), 0.0, True)


def _chung_hulbert(rho, dt):
    """d acc / d d and d vel / d d of generalized-alpha with spectral radius rho."""
    am, af = (2 * rho - 1) / (rho + 1), rho / (rho + 1)
    gamma = 0.5 + af - am
    beta = 0.25 * (gamma + 0.5) ** 2
    return (1 - am) / ((1 - af) * beta * dt * dt), gamma / (beta * dt)


def test_the_lateral_spectral_radius_enters_the_lateral_columns_only():
    """numerics.rho_inf_lateral sets generalized-alpha's coefficients of the lateral
    displacements (x, y), numerics.rho_inf those of the axial one (z): between two models in
    the same state that differ only in rho_inf_lateral, the Newton matrix's axial columns are
    equal and the diagonal x, y entries of every node differ by m dc_a + c_t dc_v (lumped
    mass, mud damping), with the Chung-Hulbert coefficients of the two spectral radii."""
    p = _short(paper_parameters()).replace(numerics={"rho_inf": 0.9, "rho_inf_lateral": 0.9})
    q = p.replace(numerics={"rho_inf_lateral": 0.6})
    a, b = RodModel(p), RodModel(q)
    a.core.advance(3.0)
    st = a.get_state()
    a.set_state(**st)
    b.set_state(**st)
    dt = 0.02
    d = np.ascontiguousarray(np.hstack([st["v"], st["w"]]) * dt)
    ja, jb = a.core.newton_matrix(d, dt, True), b.core.newton_matrix(d, dt, True)
    for ma, mb in zip(ja, jb, strict=True):
        assert np.array_equal(ma[:, :, 2], mb[:, :, 2])  # the axial column
    ca9, cv9 = _chung_hulbert(0.9, dt)
    ca6, cv6 = _chung_hulbert(0.6, dt)
    el = p.string.element_properties()
    half_mass = 0.5 * el["density"] * el["area"] * el["length"]
    mass = half_mass[:-1] + half_mass[1:]  # interior nodes, laterally free
    length = 0.5 * (el["length"][:-1] + el["length"][1:])
    expected = mass * (ca6 - ca9) + p.damping.translational * length * (cv6 - cv9)
    for k in (0, 1):
        got = (jb[1] - ja[1])[1:-1, k, k]
        np.testing.assert_allclose(got, expected, rtol=tol.NEWTON_MATRIX_RTOL)
