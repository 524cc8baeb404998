"""Verification of stepped strings (sections of their own radii, lengths and materials) and of
stabilisers, against analytic references.

- static stretch of a stepped string (on bottom and hanging free): the sum over the sections
  of their elongation under the weight of what hangs below;
- steady twist under a bit torque: ``TOB * sum L_i / (G_i Ip_i)``;
- first torsional and axial frequencies of a stepped string with the bit inertia at its end,
  against a transfer-matrix solution of the wave equation per section (written here);
- the contact force of a stabiliser on a beam bent by a lateral support displacement,
  against Euler-Bernoulli beam theory;
- energy balance with stabilisers in contact and wall friction;
- the paper's uniform pipe written as one section gives the same run.

Small meshes and short horizons; tolerances in ``tests/tolerances.py``.
"""

from __future__ import annotations

import numpy as np
import pytest
import tolerances as tol
from scipy.optimize import brentq

from uqdrill.params import allow_implausible, field_string_parameters, paper_parameters
from uqdrill.params._model import Stabiliser, StringParams, StringSection
from uqdrill.simulation import simulate
from uqdrill.simulation._simulate import RodModel
from uqdrill.simulation._tucker_wang import tucker_wang_torque

P0 = paper_parameters()
STEEL = {"density": 7850.0, "youngs_modulus": 2.07e11, "shear_modulus": 7.96e10}
ALUMINIUM = {"density": 2800.0, "youngs_modulus": 7.0e10, "shear_modulus": 2.6e10}
NO_FORCING = {"top_drive": {"kp": 0.0, "ki": 0.0}}
NO_BIT_TORQUE = {"bit_torque": {"a1": 0.0, "a2": 0.0, "a3": 0.0, "a4": 0.0, "a5": 0.0}}
NO_DAMPING = {"damping": {"translational": 0.0, "rotational": 0.0}}


def _stepped(element_length: float = 100.0) -> StringParams:
    """Steel drill pipe over aluminium pipe over steel collars: three radii, two materials."""
    sections = (
        StringSection(name="drill pipe", length=2000.0, r_ext=0.0635, r_int=0.0543,
                      element_length=element_length, **STEEL),
        StringSection(name="aluminium pipe", length=500.0, r_ext=0.0742, r_int=0.0625,
                      element_length=element_length / 2, **ALUMINIUM),
        StringSection(name="collars", length=500.0, r_ext=0.08255, r_int=0.0357,
                      element_length=element_length / 2, **STEEL),
    )  # fmt: skip
    return StringParams.from_sections(sections)


def _params(string: StringParams, t_end: float = 2.0, dt_max: float = 2e-2, **sections):
    """Paper parameters with ``string``, a short horizon and section updates."""
    upd = {
        "string": string,
        "borehole": {"clearance": 0.05},
        "numerics": {
            "t_end": t_end,
            "dt_max": dt_max,
            "dt_initial": min(1e-3, dt_max),
            "imperfection_amplitude": 0.0,
            "monitor_depths": (),
            **sections.pop("numerics", {}),
        },
        "analysis": {"analysis_start": 0.0},
    }
    upd.update(sections)
    return P0.replace(**upd)


def _mean_period(t, y):
    """Mean period from the first to the last upward zero crossing (linear interpolation)."""
    y = y - y.mean()
    idx = np.nonzero((y[:-1] < 0) & (y[1:] >= 0))[0]
    tc = t[idx] - y[idx] * (t[idx + 1] - t[idx]) / (y[idx + 1] - y[idx])
    assert tc.size >= 3, "too few oscillations to measure a period"
    return (tc[-1] - tc[0]) / (tc.size - 1)


def _stretch(string: StringParams, end_force: float) -> float:
    """Analytic elongation of the sections hanging from the top, each under its own weight
    below the point plus everything below it and ``end_force`` at the bit (N, downwards)."""
    g = string.gravity
    below = end_force
    total = 0.0
    for s in reversed(string.sections):
        w = s.density * s.area * g  # weight per length
        total += (w * s.length**2 / 2 + below * s.length) / (s.youngs_modulus * s.area)
        below += w * s.length
    return total


# --- statics ----------------------------------------------------------------------------------


def test_static_state_of_a_stepped_string_on_bottom_matches_the_sum_over_sections():
    string = _stepped()
    p = _params(string, t_end=1.0, **NO_FORCING)
    r = simulate(p)
    g, wob, m_bit = string.gravity, P0.bit_torque.wob, P0.bit.mass
    assert r["bit_z"][0] == pytest.approx(
        string.length + _stretch(string, m_bit * g - wob), rel=tol.STEPPED_STATIC_RTOL
    )
    # the lumped masses add up to the string's: hook load = total weight - WOB
    weight = sum(s.density * s.area * s.length for s in string.sections) * g
    hook = weight + (P0.top_drive.mass + m_bit) * g - wob
    assert r.extras["hook_load"] == pytest.approx(hook, rel=tol.STEPPED_STATIC_RTOL)
    assert np.ptp(r["bit_z"]) < 1e-9  # the initial state is an equilibrium


def test_relaxed_hanging_stepped_string_matches_the_sum_over_sections():
    """Off bottom, the damped stepped string relaxes to the analytic free-hanging stretch."""
    string = _stepped(element_length=250.0)
    p = _params(
        string, t_end=30.0, damping={"translational": 150.0, "rotational": 0.0}, **NO_FORCING
    )
    model = RodModel(p)
    model.core.rock_depth = 1e4  # rock far below: the bit hangs free
    model.run()
    expected = string.length + _stretch(string, P0.bit.mass * string.gravity)
    assert model.channels()["bit_z"][-1] == pytest.approx(expected, rel=tol.STEPPED_STRETCH_RTOL)


def test_steady_twist_of_a_stepped_string_is_tob_times_sum_of_section_compliances():
    a1 = 7.0e-3  # beyond the Stribeck threshold: the steady rotation is stable
    string = _stepped(element_length=200.0)
    p = _params(
        string,
        t_end=60.0,
        top_drive={"kp": 300.0, "ki": 50.0},  # kp near the pipe's impedance: waves die out
        bit_torque={"a1": a1, "force_source": "wob"},
        **NO_DAMPING,
    )
    r = simulate(p)
    omega = P0.top_drive.omega_target
    assert r["bit_speed"][-1] == pytest.approx(omega, rel=1e-3)
    tob = float(tucker_wang_torque(omega, P0.bit_torque.wob, p.bit_torque))
    compliance = sum(s.length / (s.shear_modulus * 2 * s.second_moment) for s in string.sections)
    twist = r["top_angle"][-1] - r["bit_angle"][-1]
    assert twist == pytest.approx(tob * compliance, rel=tol.STEPPED_TWIST_RTOL)
    # the uniform-pipe formula with the top section's pipe is off by far more than that
    uniform = string.length / (string.shear_modulus * 2 * string.second_moment)
    assert abs(tob * uniform - twist) > 20 * tol.STEPPED_TWIST_RTOL * twist


# --- frequencies: transfer matrix of the wave equation per section -----------------------------


def _transfer(omega: float, string: StringParams, kind: str) -> np.ndarray:
    """Transfer matrix of (displacement, force) from the top to the bit at ``omega``.

    Per section, ``y'' + k^2 y = 0`` with ``k = omega / c``, c the wave speed, and force
    ``S y'`` with stiffness S (G Ip for torsion, EA for the axial motion).
    """
    total = np.eye(2)
    for s in string.sections:
        stiff, k = _wave(s, kind, omega)
        c, sn = np.cos(k * s.length), np.sin(k * s.length)
        total = np.array([[c, sn / (stiff * k)], [-stiff * k * sn, c]]) @ total
    return total


def _wave(s: StringSection, kind: str, omega: float) -> tuple[float, float]:
    """Stiffness S and wave number k = omega / c of a section."""
    if kind == "torsion":
        stiff, speed = s.shear_modulus * 2 * s.second_moment, np.sqrt(s.shear_modulus / s.density)
    else:
        stiff, speed = s.youngs_modulus * s.area, np.sqrt(s.youngs_modulus / s.density)
    return stiff, omega / speed


def _first_frequency(string: StringParams, kind: str, end_inertia: float) -> float:
    """First root of the frequency equation: fixed top (y = 0), the bit's inertia at the
    bottom (force S y' = end_inertia omega^2 y there)."""

    def residual(omega):
        t = _transfer(omega, string, kind)
        # from (0, F0): y(L) = t01 F0, F(L) = t11 F0
        return t[1, 1] - end_inertia * omega**2 * t[0, 1]

    grid = np.linspace(0.05, 30.0, 3000)
    values = [residual(w) for w in grid]
    k = next(i for i in range(len(grid) - 1) if np.sign(values[i]) != np.sign(values[i + 1]))
    return brentq(residual, grid[k], grid[k + 1], xtol=1e-12)


def _mode_shape(string: StringParams, kind: str, omega: float, s: np.ndarray) -> np.ndarray:
    """Displacement of the mode at arc lengths ``s`` (top fixed, unit force at the top)."""
    out = np.empty_like(s)
    state = np.array([0.0, 1.0])
    start = 0.0
    for sec in string.sections:
        stiff, k = _wave(sec, kind, omega)
        inside = (s >= start - 1e-9) & (s <= start + sec.length + 1e-9)
        x = s[inside] - start
        out[inside] = state[0] * np.cos(k * x) + state[1] / (stiff * k) * np.sin(k * x)
        c, sn = np.cos(k * sec.length), np.sin(k * sec.length)
        state = np.array([[c, sn / (stiff * k)], [-stiff * k * sn, c]]) @ state
        start += sec.length
    return out


def test_first_torsional_frequency_of_a_stepped_string_matches_the_transfer_matrix():
    string = _stepped(element_length=60.0)
    ref = _first_frequency(string, "torsion", P0.bit.rotary_inertia)
    period = 2 * np.pi / ref
    p = _params(string, t_end=round(5 * period, 1), **NO_FORCING, **NO_BIT_TORQUE, **NO_DAMPING)
    model = RodModel(p, core_overrides={"top_inertia": 1e12})  # clamped top
    # release from the mode shape (links: top drive at s = 0, then the element centres)
    depths = string.node_depths
    links = np.concatenate([[0.0], 0.5 * (depths[:-1] + depths[1:])])
    shape = _mode_shape(string, "torsion", ref, links)
    angle = 0.1 * shape / shape[-1]
    q = np.zeros((string.n_elements + 1, 4))
    q[:, 0], q[:, 3] = np.cos(angle / 2), np.sin(angle / 2)
    model.set_state(q=q)
    model.run()
    omega = 2 * np.pi / _mean_period(model.t, model.channels()["bit_angle"])
    assert omega == pytest.approx(ref, rel=tol.STEPPED_TORSION_FREQ_RTOL)
    # the stepped string's frequency is not the uniform pipe's
    uniform = StringParams(n_elements=string.n_elements, length=string.length)
    assert abs(_first_frequency_uniform(uniform) - ref) > 0.05 * ref


def _first_frequency_uniform(s: StringParams) -> float:
    ratio = s.density * s.polar_moment * s.length / P0.bit.rotary_inertia
    beta = brentq(lambda b: b * np.tan(b) - ratio, 1e-6, np.pi / 2 - 1e-9)
    return beta * np.sqrt(s.shear_modulus / s.density) / s.length


def test_first_axial_frequency_of_a_stepped_string_matches_the_transfer_matrix():
    string = _stepped(element_length=60.0)
    ref = _first_frequency(string, "axial", P0.bit.mass)
    period = 2 * np.pi / ref
    p = _params(
        string,
        t_end=round(8 * period, 2),
        dt_max=5e-3,
        numerics={"output_dt": 0.01},
        **NO_FORCING,
        **NO_DAMPING,
    )
    model = RodModel(p)
    model.core.rock_depth = 1e4  # off bottom
    # start from the free-hanging equilibrium plus the first mode (discrete statics: element
    # tension = the lumped weight below it)
    props = string.element_properties()
    half_mass = 0.5 * props["density"] * props["area"] * props["length"]
    node_mass = np.append(half_mass, 0.0) + np.insert(half_mass, 0, 0.0)
    node_mass[-1] += P0.bit.mass
    tension = np.cumsum(node_mass[::-1])[::-1][1:] * string.gravity
    stretch = props["length"] * tension / (props["youngs_modulus"] * props["area"])
    z = np.concatenate([[0.0], np.cumsum(props["length"] + stretch)])
    shape = _mode_shape(string, "axial", ref, string.node_depths)
    x = model.get_state()["x"]
    x[:, 2] = z + 0.05 * shape / shape[-1]
    model.set_state(x=x)
    model.run()
    omega = 2 * np.pi / _mean_period(model.t, model.channels()["bit_z"])
    assert omega == pytest.approx(ref, rel=tol.STEPPED_AXIAL_FREQ_RTOL)


# --- stabiliser -------------------------------------------------------------------------------


def test_stabiliser_contact_force_on_a_laterally_loaded_beam_matches_beam_theory():
    """A short weightless column, clamped at the top and pinned at the bit, bent by moving
    its top sideways by delta; a stabiliser at mid-length with a gap c pushes it back.

    Euler-Bernoulli (the shear correction is ~1e-5 here): the unloaded deflection at a is
    ``w0 = delta (1 - 3/2 xi^2 + 1/2 xi^3)``, xi = a / L; a unit force at a deflects it by
    ``f_aa = a^3 / (3 EI) - R a^2 (3L - a) / (6 EI)`` with the prop reaction
    ``R = a^2 (3L - a) / (2 L^3)``; the spring k then carries ``(w0 - c) / (f_aa + 1/k)``.
    """
    length, n, a, delta, gap, k = 12.0, 48, 6.0, 5e-3, 1e-3, 1e6
    with allow_implausible():
        string = StringParams(
            n_elements=n, length=length, gravity=0.0,
            stabilisers=(Stabiliser(depth=a, clearance=gap, stiffness=k),),
        )  # fmt: skip
        p = _params(
            string,
            t_end=4.0,
            dt_max=5e-3,
            borehole={"clearance": 1.0},  # the wall is far away
            bit_torque={"wob": 1.0, **NO_BIT_TORQUE["bit_torque"]},
            damping={"translational": 1000.0, "rotational": 0.0},
            **NO_FORCING,
        )
    # the static state is reached by damped dynamics from a sudden 5 mm top offset; rho_inf
    # 0.6 on every component damps the stiff 0.25-m elements' modes that offset excites (at
    # 0.9 the steps collapse and the step budget runs out)
    p = p.replace(numerics={"rho_inf": 0.6, "rho_inf_lateral": 0.6})
    model = RodModel(p)
    model.core.rock_depth = 1e4  # off bottom: no axial load
    x = model.get_state()["x"]
    x[0, 0] = delta  # move the clamped top sideways
    model.set_state(x=x)
    model.run()
    ei = string.youngs_modulus * string.second_moment
    xi = a / length
    w0 = delta * (1 - 1.5 * xi**2 + 0.5 * xi**3)
    prop = a**2 * (3 * length - a) / (2 * length**3)
    f_aa = a**3 / (3 * ei) - prop * a**2 * (3 * length - a) / (6 * ei)
    expected = (w0 - gap) / (f_aa + 1 / k)
    force = model.channels()["wall_contact_force"]
    assert force[-1] == pytest.approx(expected, rel=tol.STABILISER_FORCE_RTOL)
    assert abs(force[-1] - force[-11]) < 1e-3 * expected  # static by the end
    # the stabiliser is what pushes back: the same string without it is not in contact
    free = RodModel(p.replace(string={"stabilisers": ()}))
    free.core.rock_depth = 1e4
    free.set_state(x=x)
    free.run()
    assert np.all(free.channels()["wall_contact_force"] == 0.0)


# --- the uniform pipe as one section ----------------------------------------------------------


def test_uniform_pipe_written_as_one_section_gives_the_same_run():
    s = P0.string
    one = StringParams.from_sections(
        [
            StringSection(
                length=s.length, r_ext=s.r_ext, r_int=s.r_int, density=s.density,
                youngs_modulus=s.youngs_modulus, shear_modulus=s.shear_modulus, n_elements=30,
            )
        ]
    )  # fmt: skip
    uniform = StringParams(n_elements=30)
    r1 = simulate(_params(one, t_end=3.0, numerics={"imperfection_amplitude": 1e-3}))
    r0 = simulate(_params(uniform, t_end=3.0, numerics={"imperfection_amplitude": 1e-3}))
    np.testing.assert_allclose(r1["bit_speed"], r0["bit_speed"], rtol=0, atol=1e-9)
    np.testing.assert_allclose(r1["bit_z"], r0["bit_z"], rtol=1e-14)


def test_field_string_runs_and_its_collars_lie_in_the_wall_contact_geometry():
    p = field_string_parameters().replace(analysis={"analysis_start": 0.0})
    clearance, radius = p.node_wall_contact()
    assert clearance[0] == pytest.approx(0.04445)  # 5-in pipe in an 8.5-in hole
    assert clearance[-1] == pytest.approx(0.0254)  # 6.5-in collars
    assert radius[-1] == pytest.approx(0.08255)
    r = simulate(p, t_end=2.0)
    assert r.success and np.isfinite(r["bit_speed"]).all()


def test_energy_balance_with_stabilisers_in_contact_and_wall_friction():
    """The stabilisers' contact and friction forces are consistent with their potential
    energy and dissipation: kinetic + potential - external work + dissipated stays constant."""
    base = _stepped(element_length=100.0)
    string = StringParams.from_sections(
        base.sections,
        stabilisers=[Stabiliser(depth=d, clearance=2e-4, stiffness=1e7) for d in (1500.0, 2900.0)],
    )
    p = _params(
        string,
        t_end=20.0,
        dt_max=5e-3,
        borehole={"clearance": 0.05, "wall_friction": 0.3},
        numerics={"rho_inf": 1.0, "rho_inf_lateral": 1.0, "imperfection_amplitude": 1e-3},
    )
    r = simulate(p)
    ch = r.channels
    assert r.max_penetration > 1e-4  # the stabilisers are pressed against the wall
    balance = (
        ch["kinetic_energy"]
        + ch["potential_energy"]
        - ch["external_work"]
        + ch["dissipated_energy"]
    )
    work = np.max(np.abs(ch["external_work"])) + np.max(ch["dissipated_energy"])
    assert work > 1e4
    assert np.ptp(balance) < tol.ENERGY_BALANCE_RTOL * work


# --- the core refuses a bad layout at its boundary --------------------------------------------


@pytest.mark.parametrize(
    ("spoil", "match"),
    [
        (lambda el, nd, sn, st: (el[:-1].copy(), nd, sn, st), r"elements: expected .* \(8, 6\)"),
        (lambda el, nd, sn, st: (el.astype(np.float32), nd, sn, st), "elements: .*float32"),
        (lambda el, nd, sn, st: (el, nd[:, :1].copy(), sn, st), r"nodes: expected .* \(9, 2\)"),
        (lambda el, nd, sn, st: (el, nd, sn.astype(float), st), "int32 or int64"),
        (lambda el, nd, sn, st: (el, nd, sn + 20, st), "stabiliser node index 27 out of range"),
        (lambda el, nd, sn, st: (el, nd, sn, st[:, :2].copy()), r"stabilisers: expected"),
    ],
)
def test_the_core_refuses_layout_arrays_of_the_wrong_shape_or_type(spoil, match):
    from uqdrill.simulation import _core
    from uqdrill.simulation._simulate import _core_config, _core_layout

    string = StringParams(
        n_elements=8, stabilisers=(Stabiliser(depth=2625.0, clearance=1e-3, stiffness=1e7),)
    )
    p = _params(string)
    with pytest.raises(ValueError, match=match):
        _core.Rod(_core_config(p), *spoil(*_core_layout(p)))


@pytest.mark.parametrize(
    ("column", "value", "match"),
    [
        (1, -1.0, r"StringLayout.area\[3\] = -1 must be finite and > 0"),
        (5, np.nan, r"StringLayout.shear_modulus\[3\] = nan must be finite"),
        (0, 0.0, r"StringLayout.element_length\[3\] = 0 must be finite and > 0"),
    ],
)
def test_the_core_refuses_non_physical_element_properties(column, value, match):
    from uqdrill.simulation import _core
    from uqdrill.simulation._simulate import _core_config, _core_layout

    p = _params(StringParams(n_elements=8))
    elements, nodes, stab_nodes, stabilisers = _core_layout(p)
    elements[3, column] = value
    with pytest.raises(ValueError, match=match):
        _core.Rod(_core_config(p), elements, nodes, stab_nodes, stabilisers)
