"""Deviated wells in the core (issue 21, section 2): the wall measured from a curved centreline.

- a vertical well through the centreline code path gives the runs of the core before it
  (stored channels of short runs, ``data/vertical_before_issue21.npz``, made by commit
  77a27c1; regenerate it only for a deliberate change of the vertical physics);
- the core's centreline (arcs between samples) against `WellPath`, and its closest points
  against the Python reference `WellPath.closest_md`, with the walk's cost linear;
- a J well's relaxed static state, off bottom, against the soft string (hook load, wall
  contact force), and on bottom at the WOB (hook load);
- the steady off-bottom rotation's surface torque and hook load against the soft string.

Small meshes and short horizons; tolerances in ``tests/tolerances.py``.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
import tolerances as tol

from uqdrill.params import DEG_PER_30M, paper_parameters, soft_string_of
from uqdrill.params._model import Stabiliser, StringParams, StringSection
from uqdrill.simulation import simulate
from uqdrill.simulation._simulate import _SCALAR_NAMES, RodModel

P0 = paper_parameters()
STEEL = {"density": 7850.0, "youngs_modulus": 2.07e11, "shear_modulus": 7.96e10}
REFERENCE = Path(__file__).parent / "data" / "vertical_before_issue21.npz"


def _vertical_cases() -> dict[str, object]:
    """The cases of the stored reference (exactly as they were run to make it)."""
    base = {
        "string": {"n_elements": 20},
        "numerics": {"t_end": 3.0},
        "analysis": {"analysis_start": 0.0},
    }

    def mk(**kw):
        upd = {k: dict(v) for k, v in base.items()}
        for k, v in kw.items():
            upd[k] = {**upd.get(k, {}), **v}
        return P0.replace(**upd)

    sections = (
        StringSection(name="dp", length=2500.0, r_ext=0.0635, r_int=0.0543,
                      element_length=125.0, **STEEL),
        StringSection(name="dc", length=500.0, r_ext=0.08255, r_int=0.0357,
                      element_length=50.0, **STEEL),
    )  # fmt: skip
    string = StringParams.from_sections(
        sections,
        stabilisers=[Stabiliser(depth=d, clearance=2e-4, stiffness=1e7) for d in (1500.0, 2900.0)],
    )
    stab = P0.replace(
        numerics={"t_end": 3.0, "imperfection_amplitude": 1e-3},
        analysis={"analysis_start": 0.0},
        borehole={"clearance": 0.05, "wall_friction": 0.3},
    )
    stab = dataclasses.replace(stab, string=string)
    return {
        "paper": mk(),
        "hook_load": mk(top_drive={"axial_mode": "hook_load"}, bit={"lateral": "free"}),
        "stabilisers": stab,
        "stabilisers_free_nofric": stab.replace(
            bit={"lateral": "free"}, borehole={"wall_friction": 0.0}
        ),
        "stabilisers_free_hook": stab.replace(
            bit={"lateral": "free"}, top_drive={"axial_mode": "hook_load"}
        ),
    }


@pytest.mark.parametrize("case", list(_vertical_cases()))
def test_a_vertical_well_through_the_centreline_gives_the_runs_before_it(case):
    ref = np.load(REFERENCE)
    r = simulate(_vertical_cases()[case])
    names = [k.split("/", 1)[1] for k in ref.files if k.startswith(case + "/")]
    assert len(names) == 18  # every channel of then (hook_load is new)
    for name in names:
        want = ref[f"{case}/{name}"]
        scale = max(float(np.max(np.abs(want))), 1e-300)
        assert np.max(np.abs(r[name] - want)) <= tol.VERTICAL_REFERENCE_RTOL * scale, name


def _jwell(n=60, inc=30.0, friction=0.0, t_end=2.0, **sections):
    upd = {
        "string": {"n_elements": n},
        "numerics": {"t_end": t_end},
        "analysis": {"analysis_start": 0.0},
        "well": {
            "shape": "J",
            "kickoff_depth": 500.0,
            "build_rate": 3 * DEG_PER_30M,
            "tangent_inclination": math.radians(inc),
        },
        "borehole": {"wall_friction": friction, "wall_stiffness": 2e6},
        "bit": {"lateral": "free"},
    }
    for k, v in sections.items():
        upd[k] = {**upd.get(k, {}), **v}
    return P0.replace(**upd)


def _s_well(n=60):
    return _jwell(n).replace(
        well={
            "shape": "S",
            "kickoff_depth": 400.0,
            "build_rate": 4 * DEG_PER_30M,
            "tangent_inclination": math.radians(40.0),
            "hold_length": 800.0,
            "drop_rate": 2 * DEG_PER_30M,
            "final_inclination": math.radians(10.0),
            "azimuth": math.radians(35.0),
        }
    )


def test_the_core_centreline_is_the_well_path_on_its_arcs():
    p = _s_well()
    rod = RodModel(p).core
    path = p.well.path(1.2 * p.string.length)
    md = np.linspace(0.0, 1.05 * p.string.length, 397)
    for s in md:
        c, t, kv = (np.array(v) for v in rod.centreline_at(float(s)))
        assert np.max(np.abs(c - path.position(s))) <= tol.WELL_EXACT_RTOL * p.string.length
        assert np.max(np.abs(t - path.tangent(s))) <= tol.WELL_EXACT_RTOL
        assert np.max(np.abs(kv - path.curvature_vector(s)[0])) <= tol.WELL_EXACT_RTOL * 1e-2


def test_closest_points_match_the_reference_and_the_walk_is_linear():
    p = _s_well(n=120)
    model = RodModel(p)
    rod = model.core
    path = p.well.path(1.2 * p.string.length)
    rng = np.random.default_rng(3)
    s = np.linspace(0.0, p.string.length, 121)
    centre = path.position(s)
    tangent = path.tangent(s)
    # points 8 mm off the centreline in a random direction across it
    raw = rng.normal(size=(121, 3))
    across = raw - np.sum(raw * tangent, axis=1)[:, None] * tangent
    x = centre + 0.008 * across / np.linalg.norm(across, axis=1)[:, None]
    before = rod.counters["closest_point_moves"]
    md, offset = rod.centreline_offset(np.ascontiguousarray(x))
    moves = rod.counters["closest_point_moves"] - before
    ref_md, ref_offset, _ = path.closest_md(x)
    assert np.max(np.abs(md - ref_md)) <= tol.WELL_FOOT_ATOL
    assert np.max(np.abs(offset - ref_offset)) <= tol.WELL_FOOT_ATOL
    assert np.max(np.abs(np.linalg.norm(offset, axis=1) - 0.008)) <= tol.WELL_FOOT_ATOL
    # one pass: at most one move per node and per sample
    assert moves <= len(x) + rod.counters["closest_point_calls"]
    again = rod.counters["closest_point_moves"]
    rod.centreline_offset(np.ascontiguousarray(x))
    assert rod.counters["closest_point_moves"] == again  # warm caches: no move at all


def _relaxed_off_bottom(p):
    model = RodModel(p)
    rod = model.core
    rod.rock_depth = rod.rock_depth + 5.0  # lift the bit off bottom
    iterations, residual = rod.relax_static(1e-9, 50)
    assert iterations >= 0 and residual < 1e-9
    return model


def _bit_weight_along(p, inc):
    """The bit's weight along the hole (the soft string carries the pipe only)."""
    return p.bit.mass * p.string.gravity * math.cos(math.radians(inc))


@pytest.mark.parametrize("inc", [30.0, 60.0])
def test_relaxed_j_well_off_bottom_matches_the_soft_string(inc):
    p = _jwell(inc=inc)
    ch = dict(zip(_SCALAR_NAMES, _relaxed_off_bottom(p).core.channels_now(), strict=False))
    ss = soft_string_of(p, on_bottom=False)
    hook = ch["hook_load"] - p.top_drive.mass * p.string.gravity - _bit_weight_along(p, inc)
    assert hook == pytest.approx(ss.tension[0], rel=tol.SOFT_STRING_HOOK_RTOL)
    assert ch["wall_contact_force"] == pytest.approx(
        float(np.sum(ss.normal_force)), rel=tol.SOFT_STRING_CONTACT_RTOL
    )
    assert ch["bit_force"] == 0.0


def test_relaxed_j_well_on_bottom_holds_the_wob():
    p = _jwell(inc=30.0)
    model = RodModel(p)
    ch = dict(zip(_SCALAR_NAMES, model.core.channels_now(), strict=False))
    ss = soft_string_of(p, on_bottom=True)
    assert ch["bit_force"] == pytest.approx(p.bit_torque.wob, rel=1e-9)
    hook = ch["hook_load"] - p.top_drive.mass * p.string.gravity - _bit_weight_along(p, 30.0)
    assert hook == pytest.approx(ss.tension[0], rel=tol.SOFT_STRING_HOOK_RTOL)


@pytest.mark.parametrize("inc", [30.0, 60.0])
def test_off_bottom_rotation_torque_and_hook_load_match_the_soft_string(inc):
    """Steady rotation at 100 rpm off bottom with wall friction 0.25, no bit torque and no
    rotational damping: the surface torque is the wall friction's.

    The rotating pipe climbs the wall until the normal force N and the circumferential
    friction mu N together carry the lateral load q: N = q / sqrt(1 + mu^2), 3.0 % below the
    soft string's N = q (Johancsik's model leaves the friction out of the lateral balance). The
    wall contact force and the torque are compared with the soft string's divided by
    sqrt(1 + mu^2). The closest-point walk makes no move in the run (the nodes move far less
    than a sample per step)."""
    mu = 0.25
    p = _jwell(
        inc=inc,
        friction=mu,
        t_end=100.0,
        bit_torque={"a1": 0.0, "a2": 0.0, "a3": 0.0, "a4": 0.0, "a5": 0.0},
        damping={"rotational": 0.0},
    )
    model = _relaxed_off_bottom(p)
    before = model.core.counters
    assert model.run() == 0
    after = model.core.counters
    moves = after["closest_point_moves"] - before["closest_point_moves"]
    calls = after["closest_point_calls"] - before["closest_point_calls"]
    assert moves <= tol.WALK_MOVES_PER_CALL * calls
    ch = model.channels()
    late = model.t > 70.0  # the PI controller's transient has settled
    ss = soft_string_of(p, mode="rotating", on_bottom=False)
    climb = math.sqrt(1.0 + mu**2)
    torque = float(np.mean(ch["top_torque"][late]))
    assert torque == pytest.approx(float(ss.torque[0]) / climb, rel=tol.SOFT_STRING_TORQUE_RTOL)
    wall = float(np.mean(ch["wall_contact_force"][late]))
    assert wall == pytest.approx(
        float(np.sum(ss.normal_force)) / climb, rel=tol.SOFT_STRING_CONTACT_RTOL
    )
    hook = float(np.mean(ch["hook_load"][late]))
    hook -= p.top_drive.mass * p.string.gravity + _bit_weight_along(p, inc)
    assert hook == pytest.approx(ss.tension[0], rel=tol.SOFT_STRING_HOOK_RTOL)
    assert model.core.max_penetration < 0.25 * p.borehole.clearance


def test_a_well_that_does_not_start_vertical_is_refused():
    from uqdrill.params import WellPathError

    p = _jwell().replace(
        well={
            "shape": "survey",
            "survey_md": (0.0, 3500.0),
            "survey_inclination": (0.1, 0.1),
            "survey_azimuth": (0.0, 0.0),
        }
    )
    with pytest.raises(WellPathError, match="starts vertical"):
        RodModel(p)


def test_the_hook_load_channel_of_a_vertical_well_is_the_hanging_formula():
    r = simulate(_vertical_cases()["paper"])
    assert r["hook_load"][0] == pytest.approx(r.extras["hook_load"], rel=tol.HOOK_LOAD_STATIC_RTOL)


@pytest.mark.parametrize("bit", ["free", "pinned"])
def test_the_newton_matrix_of_a_j_well_matches_finite_differences(bit):
    """The contact tangents across the curved axis (the projector I - t t^T, the foot's motion
    left out), the rock contact and bit torque along the axis at the bit, and the pinned bit's
    spring, against finite differences of the residual, rotating with wall friction. The
    regularisation speed is 0.05 m/s: the core's finite differences are one-sided, and at
    0.01 m/s their truncation on the slowly sliding contacts of the spin-up is 3.5e-4."""
    p = _jwell(n=30, friction=0.3, bit={"lateral": bit})
    p = p.replace(borehole={"friction_regularisation": 0.05})
    model = RodModel(p)
    model.core.advance(1.0)
    st = model.get_state()
    dt = 0.02
    d = np.ascontiguousarray(np.hstack([st["v"], st["w"]]) * dt)
    analytic = model.core.newton_matrix(d, dt, True)
    fd = model.core.newton_matrix(d, dt, False)
    worst = 0.0
    for a, f in zip(analytic, fd, strict=True):
        for r in (0, 3):
            for c in (0, 3):
                sa, sf = a[:, r : r + 3, c : c + 3], f[:, r : r + 3, c : c + 3]
                scale = np.abs(sf).max()
                if scale > 0:
                    worst = max(worst, float(np.abs(sa - sf).max() / scale))
    assert worst < tol.NEWTON_MATRIX_RTOL


def test_energy_balance_of_a_j_well_with_wall_friction():
    """The curved wall's contact force is the gradient of its penalty energy (the offset is
    perpendicular to the axis), and friction dissipates what it takes: kinetic + potential -
    external work + dissipated stays constant."""
    p = _jwell(
        n=40,
        friction=0.3,
        t_end=4.0,
        numerics={"rho_inf": 1.0, "rho_inf_lateral": 1.0, "dt_max": 5e-3},
    )
    r = simulate(p)
    ch = r.channels
    assert r.max_penetration > 1e-4  # in contact along the build and the hold
    balance = (
        ch["kinetic_energy"]
        + ch["potential_energy"]
        - ch["external_work"]
        + ch["dissipated_energy"]
    )
    work = np.max(np.abs(ch["external_work"])) + np.max(ch["dissipated_energy"])
    assert np.max(ch["dissipated_energy"]) > 1e3
    assert np.ptp(balance) < tol.ENERGY_BALANCE_RTOL * work


def test_a_pinned_bit_in_a_deviated_well_stays_on_the_axis():
    p = _jwell(n=30, t_end=2.0, bit={"lateral": "pinned"})
    model = RodModel(p)
    assert model.run() == 0
    x = model.get_state()["x"]
    _, offset = model.core.centreline_offset(np.ascontiguousarray(x))
    bit_offset = float(np.linalg.norm(offset[-1]))
    assert bit_offset < tol.PINNED_BIT_OFFSET * p.borehole.clearance


def test_relaxed_s_well_off_bottom_matches_the_soft_string():
    p = _s_well()
    ch = dict(zip(_SCALAR_NAMES, _relaxed_off_bottom(p).core.channels_now(), strict=False))
    ss = soft_string_of(p, on_bottom=False)
    path = p.well.path(1.2 * p.string.length)
    t_bit = path.tangent(p.string.length)
    bit = p.bit.mass * p.string.gravity * float(t_bit[2])
    hook = ch["hook_load"] - p.top_drive.mass * p.string.gravity - bit
    assert hook == pytest.approx(ss.tension[0], rel=tol.SOFT_STRING_HOOK_RTOL)
    assert ch["wall_contact_force"] == pytest.approx(
        float(np.sum(ss.normal_force)), rel=tol.SOFT_STRING_CONTACT_RTOL
    )


@pytest.mark.parametrize("build_deg_per_30m", [3.0, 30.0])
def test_a_sharp_build_in_drill_pipe_stays_a_soft_string(build_deg_per_30m):
    """Up to the plausible dogleg limit (30 deg/30 m) the paper's drill pipe (EI = 1.2e6 N m^2)
    in a build at 1 000 m hangs as the soft string says. Measured at 5 m elements: total wall
    contact +0.58 % at 3 and +0.57 % at 30 deg/30 m, hook load -4.6e-5 and -3.6e-4: the
    contact's difference does not grow with the dogleg (the mesh's, not bending's), so for this
    pipe the bending stiffness does not show; stiff collars in a build are not checked here."""
    p = P0.replace(
        string={"n_elements": 600},
        numerics={"t_end": 2.0},
        analysis={"analysis_start": 0.0},
        well={
            "shape": "J",
            "kickoff_depth": 1000.0,
            "build_rate": build_deg_per_30m * DEG_PER_30M,
            "tangent_inclination": math.radians(30.0),
        },
        borehole={"wall_friction": 0.0, "wall_stiffness": 2e7},
        bit={"lateral": "free"},
    )
    ch = dict(zip(_SCALAR_NAMES, _relaxed_off_bottom(p).core.channels_now(), strict=False))
    ss = soft_string_of(p, on_bottom=False)
    hook = ch["hook_load"] - p.top_drive.mass * p.string.gravity - _bit_weight_along(p, 30.0)
    assert hook == pytest.approx(ss.tension[0], rel=tol.SOFT_STRING_DOGLEG_HOOK_RTOL)
    assert ch["wall_contact_force"] == pytest.approx(
        float(np.sum(ss.normal_force)), rel=tol.SOFT_STRING_DOGLEG_CONTACT_RTOL
    )
