"""Onset of sinusoidal buckling in an inclined straight section (issue 21, section 3) against
Dawson & Paslay's critical load ``F_sin = 2 sqrt(E I w sin(a) / r)``.

The case: the paper's pipe (E I = 1.23e6 N m^2, w = 267.6 N/m) in a J well with a 60 degree
tangent (kick-off 300 m, 3 deg/30 m, 1 600 m of tangent), or with a horizontal lateral (build
from the surface at 3 deg/30 m, 450 m lateral), a 5 cm clearance (F_sin = 151.0 kN at 60 deg,
162.2 kN at 90 deg), no wall friction, the bit on bottom pushed by the WOB (the top held at its
height), so that the lower tangent is in compression. The lower 400 m (450 m) are meshed with
1 m elements, 12.7 (12.2) per buckling half-wavelength ``pi (E I r / (w sin a))^(1/4)``; the
rest with 20 m elements (too long to buckle at that wavelength, and in less compression).

Two checks of the Cosserat model:
- static: the relaxed straight state (on the low side) is stable as long as the symmetric part
  of its tangent stiffness is positive definite. The test counts its negative eigenvalues
  (Sylvester's law of inertia on the block LDL^T of the block-tridiagonal matrix) on the window
  of the tangent from 390 m to 30 m above the bit, clamped at the window's ends: the free bit
  has a buckling mode of its own (a free end on an elastic foundation buckles at about half
  of F_sin; with the bit's 500 kg pressed into the wall it appears at 0.93 F_sin), which is
  not Dawson & Paslay's. The onset WOB is bisected;
- dynamic: from the relaxed state with a 0.1 mm random sideways seed, 3 s of damped motion:
  below the onset the seed dies out; above it a sinusoidal pattern grows across the low side,
  with half-wavelength ``pi sqrt(2 E I / F)`` (the fastest-growing mode of a beam on the
  foundation ``w sin(a) / r`` under the compression F).

Measured: horizontal lateral (uniform compression), onset at 1.0002-1.0012 F_sin for 0.5, 1
and 2 m elements and 0.9992-1.0002 for 4 m elements (3 per half-wavelength): the discretisation
error is below the bisection's 1e-3 on elements up to a sixth of the half-wavelength. At 60
degrees the compression falls by w cos(a) = 134 N/m upward and the bit's weight along the hole
(2.5 kN) comes off it: onset at 1.108 F_sin of WOB, 1.065 F_sin at the window's lower end, the
rest the compression's fall over the mode's extent. Dynamics: at 0.8 F_sin the sideways
offset falls to 1.4e-5 / 6.8e-6 m; at 1.3 F_sin it grows to 0.56 / 0.54 of the clearance,
half-wavelength 10.67 m against 10.73 m (90 deg) and 12.0 m against 11.1 m at the bit's
compression (60 deg: the compression inside the window is lower).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import tolerances as tol

from uqdrill.params import DEG_PER_30M, paper_parameters, sinusoidal_buckling_load
from uqdrill.params._model import StringParams, StringSection
from uqdrill.simulation._simulate import RodModel

P0 = paper_parameters()
PIPE = {
    "r_ext": P0.string.r_ext,
    "r_int": P0.string.r_int,
    "density": P0.string.density,
    "youngs_modulus": P0.string.youngs_modulus,
    "shear_modulus": P0.string.shear_modulus,
}
CLEARANCE = 0.05
WINDOW = (390.0, 30.0)  # the window of the tangent checked: from/to this far above the bit


def _pipe():
    s = P0.string
    area = math.pi * (s.r_ext**2 - s.r_int**2)
    second_moment = math.pi / 4.0 * (s.r_ext**4 - s.r_int**4)
    return s.youngs_modulus * second_moment, s.density * area * s.gravity


def critical_load(inc_deg):
    ei, w = _pipe()
    # E I as one number: E = E I, I = 1
    return float(sinusoidal_buckling_load(ei, 1.0, w, math.radians(inc_deg), CLEARANCE))


def _params(inc_deg, ratio, element=1.0, t_end=1.0):
    inc = math.radians(inc_deg)
    build = 3.0 * DEG_PER_30M
    if inc_deg < 89.0:
        kickoff, fine, tangent = 300.0, 400.0, 1600.0
    else:  # a build from the surface, so that the vertical part is not in compression
        kickoff, fine, tangent = 0.0, 450.0, 450.0
    length = kickoff + inc / build + tangent
    string = StringParams.from_sections(
        (
            StringSection(name="upper", length=length - fine, element_length=20.0, **PIPE),
            StringSection(name="lower", length=fine, element_length=element, **PIPE),
        )
    )
    p = P0.replace(
        numerics={"t_end": t_end, "monitor_depths": (500.0,)},
        analysis={"analysis_start": 0.0},
        well={
            "shape": "J",
            "kickoff_depth": kickoff,
            "build_rate": build,
            "tangent_inclination": inc,
        },
        borehole={"clearance": CLEARANCE, "wall_stiffness": 2e6, "wall_friction": 0.0},
        bit={"lateral": "free"},
        bit_torque={"wob": ratio * critical_load(inc_deg), "a1": 0.0, "a2": 0.0, "a3": 0.0,
                    "a4": 0.0, "a5": 0.0},
        top_drive={"kp": 0.0},
        damping={"translational": 300.0},
    )  # fmt: skip
    return dataclasses.replace(p, string=string)


def _relaxed(p):
    model = RodModel(p)
    iterations, residual = model.core.relax_static(1e-9, 100)
    assert residual < 1e-7
    return model


def _node_md(p):
    return np.concatenate([[0.0], np.cumsum(p.string.element_properties()["length"])])


def negative_eigenvalues(model):
    """Negative eigenvalues of the symmetric part of the static tangent stiffness on the
    window's blocks (its principal submatrix: the window clamped at its ends), by Sylvester's
    law of inertia: the inertia of the block LDL^T factors' diagonal blocks."""
    rod = model.core
    nb = rod.n_elements + 1
    # a step of 1e6 s: the Newton matrix is the stiffness (inertia / dt^2, damping / dt vanish)
    lower, diag, upper = rod.newton_matrix(np.zeros((nb, 6)), 1e6, True)
    md = _node_md(model.params)
    first = int(np.searchsorted(md, md[-1] - WINDOW[0]))
    last = int(np.searchsorted(md, md[-1] - WINDOW[1]))
    count, pivot = 0, None
    for b in range(first, last):
        block = 0.5 * (diag[b] + diag[b].T)
        if b > first:
            coupling = 0.5 * (lower[b] + upper[b - 1].T)
            block = block - coupling @ np.linalg.solve(pivot, coupling.T)
        pivot = 0.5 * (block + block.T)
        count += int(np.sum(np.linalg.eigvalsh(pivot) < 0.0))
    return count


def _onset(inc_deg, element):
    lo, hi = 0.8, 1.3
    while hi / lo - 1.0 > tol.BUCKLING_BISECTION_RTOL:
        mid = 0.5 * (lo + hi)
        if negative_eigenvalues(_relaxed(_params(inc_deg, mid, element))) > 0:
            hi = mid
        else:
            lo = mid
    return lo, hi


@pytest.mark.parametrize("inc", [60.0, 90.0])
def test_the_straight_state_is_stable_below_and_unstable_above_dawson_paslay(inc):
    assert negative_eigenvalues(_relaxed(_params(inc, 0.8))) == 0
    assert negative_eigenvalues(_relaxed(_params(inc, 1.3))) > 0


@pytest.mark.parametrize("element", [1.0, 4.0])
def test_onset_in_a_horizontal_lateral_is_dawson_paslays_load(element):
    """Uniform compression along the lateral: the onset is F_sin within the discretisation
    error (measured: below the bisection's 1e-3 with 1 m elements, -5e-4 with 4 m)."""
    lo, hi = _onset(90.0, element)
    assert lo <= 1.0 + tol.BUCKLING_ONSET_RTOL and hi >= 1.0 - tol.BUCKLING_ONSET_RTOL


def test_onset_in_a_60_degree_tangent_is_above_dawson_paslay_by_the_gradient():
    """The compression falls upward by w cos(a): the onset WOB lies above F_sin (measured
    1.108: 0.043 F_sin is the bit's weight along the hole and the fall over the 30 m below the
    window, the rest the fall over the mode's extent, a few half-wavelengths)."""
    lo, hi = _onset(60.0, 1.0)
    assert 1.0 < lo and hi < 1.0 + tol.BUCKLING_GRADIENT_BAND


def _sideways(model):
    """Offsets of the nodes across the low side (m): the offset's component along t x n_low."""
    rod = model.core
    x = model.get_state()["x"]
    _, offset = rod.centreline_offset(np.ascontiguousarray(x))
    return offset


@pytest.mark.parametrize("inc", [60.0, 90.0])
@pytest.mark.parametrize("ratio", [0.8, 1.3])
def test_a_sideways_seed_dies_below_and_grows_sinusoidal_above(inc, ratio):
    p = _params(inc, ratio, t_end=3.0)
    model = _relaxed(p)
    md = _node_md(p)
    offset = _sideways(model)
    tangent = p.well_path().tangent(md)
    radius = np.linalg.norm(offset, axis=1)
    low = offset / np.maximum(radius, 1e-300)[:, None]
    side = np.cross(tangent, low)
    window = (md > md[-1] - WINDOW[0]) & (md < md[-1] - WINDOW[1])
    assert np.all(radius[window] > CLEARANCE)  # on the low side, in contact
    seed = 1e-4 * np.random.default_rng(1).normal(size=(len(md), 1)) * side
    seed[md < md[-1] - 400.0] = 0.0
    x = model.get_state()["x"] + seed
    model.set_state(x=x)
    assert model.run() == 0
    across = np.sum(_sideways(model) * side, axis=1)
    peak = float(np.max(np.abs(across[window])))
    if ratio < 1.0:
        assert peak < 0.1 * float(np.max(np.abs(seed)))
        return
    assert peak > 0.25 * CLEARANCE
    z = md[window]
    sign = np.sign(across[window])
    crossings = z[np.nonzero(sign[1:] != sign[:-1])[0]]
    half_wave = float(np.mean(np.diff(crossings)))
    ei, _ = _pipe()
    fastest = math.pi * math.sqrt(2.0 * ei / (ratio * critical_load(inc)))
    assert half_wave == pytest.approx(fastest, rel=tol.BUCKLING_WAVELENGTH_RTOL)
