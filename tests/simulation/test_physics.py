"""Verification of the Cosserat drill-string solver against analytic results.

Each test pairs a model feature with an exact or converged reference: static
stretch, steady twist, torsional wave travel time, first torsional and axial frequencies,
Euler buckling, lateral frequencies of a tensioned string, energy conservation and balance,
convergence orders in time step and mesh, implicit vs explicit integrator, and the
Tucker-Wang torque in the core vs the Python reference. Tolerances: ``tests/tolerances.py``.
"""

from __future__ import annotations

import numpy as np
import pytest
import tolerances as tol
from scipy.linalg import eigh
from scipy.optimize import brentq

from uqdrill.params import allow_implausible, paper_parameters
from uqdrill.simulation import simulate
from uqdrill.simulation._simulate import RodModel
from uqdrill.simulation._tucker_wang import tucker_wang_torque

P0 = paper_parameters()
S = P0.string
EA = S.youngs_modulus * S.area
GIP = S.shear_modulus * S.polar_moment
EI = S.youngs_modulus * S.second_moment
RHO_A = S.density * S.area


def _params(n=20, t_end=2.0, dt_max=2e-2, **sections):
    """Paper parameters on a coarse mesh and a short horizon, with section updates."""
    upd = {
        "string": {"n_elements": n, **sections.pop("string", {})},
        "numerics": {
            "t_end": t_end,
            "dt_max": dt_max,
            "dt_initial": min(1e-3, dt_max),
            **sections.pop("numerics", {}),
        },
        "analysis": {"analysis_start": 0.0, **sections.pop("analysis", {})},
    }
    upd.update(sections)
    return P0.replace(**upd)


NO_FORCING = {"top_drive": {"kp": 0.0, "ki": 0.0}}
NO_BIT_TORQUE = {"bit_torque": {"a1": 0.0, "a2": 0.0, "a3": 0.0, "a4": 0.0, "a5": 0.0}}
NO_DAMPING = {"damping": {"translational": 0.0, "rotational": 0.0}}


def _mean_period(t, y):
    """Mean period from the first to the last upward zero crossing (linear interpolation)."""
    y = y - y.mean()
    idx = np.nonzero((y[:-1] < 0) & (y[1:] >= 0))[0]
    tc = t[idx] - y[idx] * (t[idx + 1] - t[idx]) / (y[idx + 1] - y[idx])
    assert tc.size >= 3, "too few oscillations to measure a period"
    return (tc[-1] - tc[0]) / (tc.size - 1)


def test_static_state_is_equilibrium_and_matches_analytic_stretch():
    p = _params(n=30, t_end=1.0, numerics={"imperfection_amplitude": 0.0}, **NO_FORCING)
    r = simulate(p)
    # analytic: tension T(s) = rho A g (L - s) + M_bit g - WOB; stretch = int T ds / EA
    g, L = S.gravity, S.length
    stretch = (RHO_A * g * L**2 / 2 + (P0.bit.mass * g - P0.bit_torque.wob) * L) / EA
    assert r["bit_z"][0] == pytest.approx(L + stretch, rel=1e-12)
    # nothing moves when it starts in equilibrium
    assert np.ptp(r["bit_z"]) < 1e-9
    assert np.max(np.abs(r["bit_force"] - P0.bit_torque.wob)) < 1e-3


def test_relaxed_hanging_string_matches_analytic_stretch():
    """Off bottom, the damped string relaxes to the analytic free-hanging elongation."""
    p = _params(
        n=20,
        t_end=40.0,
        numerics={"imperfection_amplitude": 0.0},
        damping={"translational": 150.0, "rotational": 0.0},
        **NO_FORCING,
    )
    model = RodModel(p)
    model.core.rock_depth = 1e4  # rock far below: the bit hangs free
    model.run()
    g, L = S.gravity, S.length
    stretch = (RHO_A * g * L**2 / 2 + P0.bit.mass * g * L) / EA
    bit_z = model.channels()["bit_z"]
    assert bit_z[-1] == pytest.approx(L + stretch, rel=tol.STATIC_STRETCH_RTOL)


def test_steady_rotation_twist_matches_tob_l_over_gip():
    """In steady rotation the twist between top drive and bit is TOB(Omega) L / (G Ip)."""
    a1 = 7.0e-3  # beyond the Stribeck threshold: the steady rotation is stable
    p = _params(
        n=20,
        t_end=80.0,
        top_drive={"kp": 2000.0, "ki": 1000.0},
        bit_torque={"a1": a1, "force_source": "wob"},
        numerics={"imperfection_amplitude": 0.0},
        **NO_DAMPING,
    )
    r = simulate(p)
    omega = P0.top_drive.omega_target
    assert r["bit_speed"][-1] == pytest.approx(omega, rel=1e-3)
    tob = float(tucker_wang_torque(omega, P0.bit_torque.wob, p.bit_torque))
    twist = r["top_angle"][-1] - r["bit_angle"][-1]
    assert twist == pytest.approx(tob * S.length / GIP, rel=tol.STATIC_TWIST_RTOL)
    # the paper's nominal value, for the record: about 14.6 rad
    tob_nominal = float(tucker_wang_torque(omega, P0.bit_torque.wob, P0.bit_torque))
    assert tob_nominal * S.length / GIP == pytest.approx(14.6, abs=0.05)


def test_torsional_wave_reaches_the_bit_after_l_over_c():
    p = _params(n=150, t_end=1.5, dt_max=1e-3, numerics={"output_dt": 0.001}, **NO_BIT_TORQUE)
    r = simulate(p)
    c = np.sqrt(S.shear_modulus / S.density)
    travel = S.length / c
    assert travel == pytest.approx(0.95, abs=0.01)
    # Behind the front the bit speed grows as (t - t_arrival)^2 (a speed ramp arriving at a
    # heavy end), so sqrt(bit speed) is linear in t: extrapolate it back to zero.
    ratio = r["bit_speed"] / np.maximum(r["top_speed"], 1e-12)
    sel = (ratio > 2e-3) & (ratio < 5e-2) & (r.t < 1.5 * travel)
    slope, intercept = np.polyfit(r.t[sel], np.sqrt(r["bit_speed"][sel]), 1)
    arrival = -intercept / slope
    assert arrival == pytest.approx(travel, rel=tol.WAVE_TIME_RTOL)


def _torsion_reference():
    """First root of beta tan(beta) = rho Ip L / J_bit (top clamped, bit inertia on)."""
    ratio = S.density * S.polar_moment * S.length / P0.bit.rotary_inertia
    beta = brentq(lambda b: b * np.tan(b) - ratio, 1e-6, np.pi / 2 - 1e-9)
    return beta * np.sqrt(S.shear_modulus / S.density) / S.length


def _torsion_frequency(n):
    p = _params(
        n=n, t_end=40.0, numerics={"imperfection_amplitude": 0.0}, **NO_FORCING, **NO_BIT_TORQUE
    )
    p = p.replace(**NO_DAMPING)
    model = RodModel(p, core_overrides={"top_inertia": 1e12})  # clamped top
    st = model.get_state()
    # release from a linearly twisted state (close to the first mode shape); links are the
    # top drive (s = 0) and the element centres
    centres = np.concatenate([[0.0], (np.arange(n) + 0.5) / n])
    angle = 0.1 * centres
    q = np.zeros((n + 1, 4))
    q[:, 0], q[:, 3] = np.cos(angle / 2), np.sin(angle / 2)
    model.set_state(q=q, x=st["x"])
    model.run()
    ch = model.channels()
    return 2 * np.pi / _mean_period(model.t, ch["bit_angle"])


def test_first_torsional_frequency_with_bit_inertia():
    ref = _torsion_reference()
    assert ref == pytest.approx(0.80, abs=0.005)
    assert _torsion_frequency(50) == pytest.approx(ref, rel=tol.TORSION_FREQ_RTOL)


@pytest.mark.slow
def test_mesh_convergence_order_of_torsional_frequency():
    ref = _torsion_reference()
    ns = np.array([5, 10, 20])
    err = np.array([abs(_torsion_frequency(int(n)) - ref) for n in ns])
    order = np.polyfit(np.log(ns), np.log(err), 1)[0]
    assert -order >= tol.MESH_ORDER_MIN


def test_first_axial_frequency_hook_fixed_bit_off_bottom():
    ratio = RHO_A * S.length / P0.bit.mass
    beta = brentq(lambda b: b * np.tan(b) - ratio, 1e-6, np.pi / 2 - 1e-12)
    ref = beta * np.sqrt(S.youngs_modulus / S.density) / S.length
    assert ref == pytest.approx(2.65, abs=0.01)
    p = _params(
        n=50,
        t_end=24.0,
        dt_max=5e-3,
        numerics={"imperfection_amplitude": 0.0, "output_dt": 0.01},
        **NO_FORCING,
        **NO_DAMPING,
    )
    model = RodModel(p)
    model.core.rock_depth = 1e4  # lift off: the string oscillates about its free-hanging state
    model.run()
    omega = 2 * np.pi / _mean_period(model.t, model.channels()["bit_z"])
    assert omega == pytest.approx(ref, rel=tol.AXIAL_FREQ_RTOL)


def _column_growth(load_factor):
    """Lateral growth of a short weightless column, top clamped, bit pinned, under P."""
    length, n = 12.0, 24
    p_cr = 20.19073 * EI / length**2  # clamped-pinned Euler load, (4.4934 / L)^2 EI
    p = _params(
        n=n,
        t_end=3.0,
        dt_max=2e-3,
        string={"length": length, "gravity": 0.0},
        bit_torque={"wob": load_factor * p_cr},
        borehole={"clearance": 1.0},
        numerics={"imperfection_amplitude": 1e-5, "monitor_depths": (length / 2,)},
        **NO_FORCING,
        **NO_DAMPING,
    )
    r = simulate(p)
    return np.max(np.abs(r["lateral_x"][-100:])) / 1e-5, p_cr


def test_euler_buckling_load_of_a_short_column():
    below, p_cr = _column_growth(1.0 - tol.BUCKLING_MARGIN)
    above, _ = _column_growth(1.0 + tol.BUCKLING_MARGIN)
    assert below < 3.0  # bounded oscillation about the straight state
    assert above > 30.0  # exponential growth: buckled


def _tensioned_beam_frequencies(length, m_bit, n_modes, m=1500):
    """Converged reference: Euler-Bernoulli beam under the hanging tension
    T(s) = g (m_bit + rho A (L - s)), clamped at the top, pinned at the bottom; second-order
    finite differences on m intervals (ghost points carry the boundary conditions)."""
    hs = length / m

    def tension(s):
        return S.gravity * (m_bit + RHO_A * (length - s))

    size = m - 1  # unknowns y_1 .. y_{m-1}
    k = np.zeros((size, size))
    for row, j in enumerate(range(1, m)):
        tl, tr = tension((j - 0.5) * hs), tension((j + 0.5) * hs)
        for col_j, c in ((j - 1, -tl), (j, tl + tr), (j + 1, -tr)):
            if 1 <= col_j <= m - 1:
                k[row, col_j - 1] += c / hs**2
        for off, c in zip((-2, -1, 0, 1, 2), (1.0, -4.0, 6.0, -4.0, 1.0), strict=True):
            col_j = j + off
            if col_j == -1:  # clamped top: y_{-1} = y_1
                col_j = 1
            elif col_j == m + 1:  # pinned bottom: y_{m+1} = -y_{m-1}
                col_j, c = m - 1, -c
            if 1 <= col_j <= m - 1:
                k[row, col_j - 1] += EI * c / hs**4
    w2 = eigh(k, RHO_A * np.eye(size), eigvals_only=True, subset_by_index=[0, n_modes - 1])
    return np.sqrt(w2)


@pytest.mark.slow
def test_lateral_frequencies_of_a_tensioned_string():
    """Lateral modes of a hanging string under a heavy bit vs a converged beam reference."""
    length, n, m_bit = 200.0, 50, 2.0e4
    with allow_implausible():  # 1 N on the bit: no drilling, a hanging string
        p = _params(
            n=n,
            t_end=30.0,
            dt_max=5e-3,
            string={"length": length},
            bit={"mass": m_bit},
            bit_torque={"wob": 1.0},
            borehole={"clearance": 1.0},
            numerics={"imperfection_amplitude": 1e-3, "monitor_depths": (0.37 * length,)},
            **NO_FORCING,
            **NO_DAMPING,
        )
    r = simulate(p)
    ref = _tensioned_beam_frequencies(length, m_bit, n_modes=3)
    # measured: spectrum peak of the lateral motion at one monitor depth
    y = r["lateral_x"][:, 0] - r["lateral_x"][:, 0].mean()
    dt = r.t[1] - r.t[0]
    nfft = 1 << 18
    spec = np.abs(np.fft.rfft(y * np.hanning(y.size), nfft))
    freqs = 2 * np.pi * np.fft.rfftfreq(nfft, dt)
    peak = freqs[np.argmax(spec * (freqs < 1.5 * ref[0]) * (freqs > 0.5 * ref[0]))]
    assert peak == pytest.approx(ref[0], rel=tol.LATERAL_FREQ_RTOL)


def test_energy_is_conserved_without_forcing_and_damping():
    p = _params(
        n=20,
        t_end=10.0,
        dt_max=5e-3,
        numerics={"rho_inf": 1.0, "rho_inf_lateral": 1.0, "imperfection_amplitude": 5e-3},
        **NO_FORCING,
        **NO_BIT_TORQUE,
        **NO_DAMPING,
    )
    drift, exchanged = _free_energy_drift(p)
    assert exchanged > 100.0
    assert drift / exchanged < tol.ENERGY_CONSERVATION_RTOL


def _free_energy_drift(p):
    """Spread of kinetic + potential energy, and the kinetic energy exchanged, of a free run of
    ``p`` from a spinning, twisting state pushed onto the rock."""
    model = RodModel(p)
    st = model.get_state()
    w = np.zeros_like(st["w"])
    w[:, 2] = np.linspace(0.0, 5.0, w.shape[0])  # a spinning, twisting (buckled) string
    # and an axial push from the rock that keeps the bit on bottom (a smooth problem: an impact
    # would put a kink inside a step, which no step-based integrator resolves exactly)
    model.core.rock_depth = model.core.rock_depth - 0.0005
    model.set_state(w=w)
    model.run()
    ch = model.channels()
    energy = ch["kinetic_energy"] + ch["potential_energy"]
    return float(np.ptp(energy)), float(np.ptp(ch["kinetic_energy"]))


def test_the_axial_and_torsional_spectral_radius_is_rho_inf():
    """numerics.rho_inf sets generalized-alpha's dissipation of the axial and torsional
    components, rho_inf_lateral that of the lateral ones. A straight string (no imperfection)
    moves only axially and in torsion: it conserves energy with rho_inf = 1 even with the
    most dissipative lateral value (0), and loses it with rho_inf = 0.6 and rho_inf_lateral = 1.
    (The lateral columns: tests/simulation/test_newton_matrix.py.)"""

    def drift(rho, lateral):
        p = _params(
            n=20,
            t_end=10.0,
            dt_max=2e-2,
            numerics={"rho_inf": rho, "rho_inf_lateral": lateral, "imperfection_amplitude": 0.0},
            **NO_FORCING,
            **NO_BIT_TORQUE,
            **NO_DAMPING,
        )
        d, exchanged = _free_energy_drift(p)
        assert exchanged > 100.0
        return d / exchanged

    assert drift(1.0, 0.0) < tol.ENERGY_CONSERVATION_RTOL
    assert drift(0.6, 1.0) > 100 * tol.ENERGY_CONSERVATION_RTOL


def test_energy_balance_with_forcing_and_damping():
    p = _params(n=20, t_end=30.0, dt_max=5e-3, numerics={"rho_inf": 1.0, "rho_inf_lateral": 1.0})
    r = simulate(p)
    ch = r.channels
    balance = (
        ch["kinetic_energy"]
        + ch["potential_energy"]
        - ch["external_work"]
        + ch["dissipated_energy"]
    )
    work = np.max(np.abs(ch["external_work"])) + np.max(ch["dissipated_energy"])
    assert work > 1e4
    assert np.ptp(balance) < tol.ENERGY_BALANCE_RTOL * work


def test_quaternions_stay_unit_and_directors_follow_the_centre_line():
    """After 20 s of stick-slip spinning (up to ~20 rad/s) the element frames are still unit
    quaternions and each element's d3 director is aligned with its tangent up to the tiny
    shear strain (|n|/GA): a wrong rotation update (body vs spatial increments, a missing
    gyroscopic term) would tear them apart."""
    model = RodModel(_params(n=20, t_end=20.0, bit_torque={"a1": 0.0}))
    model.run()
    st = model.get_state()
    q = st["q"]
    assert np.max(np.abs(np.linalg.norm(q, axis=1) - 1.0)) < tol.QUATERNION_NORM_ATOL
    assert np.max(np.abs(st["w"][:, 2])) > 10.0  # it did spin
    w, a, b, c = q[1:].T  # the elements (link 0 is the top drive)
    d3 = np.stack([2 * (a * c + w * b), 2 * (b * c - w * a), 1 - 2 * (a * a + b * b)], axis=1)
    tangent = np.diff(st["x"], axis=0)
    tangent /= np.linalg.norm(tangent, axis=1)[:, None]
    misalignment = np.arccos(np.clip(np.sum(d3 * tangent, axis=1), -1.0, 1.0))
    assert np.max(misalignment) < tol.DIRECTOR_ALIGNMENT_RAD


def _fixed_step_bit_speed(dt, t_end=6.0):
    p = _params(
        n=20,
        t_end=t_end,
        dt_max=dt,
        numerics={"dt_initial": dt, "rtol": 1e6, "atol_position": 1e6, "atol_rotation": 1e6},
        bit_torque={"a1": 0.0},
    )
    return simulate(p)["bit_speed"]


def test_time_step_convergence_order():
    dts = [0.02, 0.01, 0.005]
    ref = _fixed_step_bit_speed(0.00125)
    err = np.array([np.max(np.abs(_fixed_step_bit_speed(dt) - ref)) for dt in dts])
    order = np.polyfit(np.log(dts), np.log(err), 1)[0]
    assert order >= tol.DT_ORDER_MIN


@pytest.mark.slow
def test_implicit_matches_explicit_reference():
    common = dict(n=20, t_end=3.0, bit_torque={"a1": 0.0})
    implicit = simulate(_params(dt_max=2e-3, **common))
    explicit = simulate(
        _params(**common, numerics={"integrator": "explicit", "explicit_dt": 1.0e-5})
    )
    diff = np.max(np.abs(implicit.rpm("bit_speed") - explicit.rpm("bit_speed")))
    assert diff < tol.IMPLICIT_VS_EXPLICIT_RPM
    assert np.max(explicit.rpm("bit_speed")) > 5.0  # the bit did turn


def test_core_bit_torque_matches_python_reference():
    # fixed steps that land on the output grid, so outputs are states, not interpolations
    dt = 0.01
    p = _params(
        n=20,
        t_end=6.0,
        dt_max=dt,
        numerics={"dt_initial": dt, "rtol": 1e6, "atol_position": 1e6, "atol_rotation": 1e6},
    )
    r = simulate(p)
    expected = tucker_wang_torque(r["bit_speed"], r["bit_force"], P0.bit_torque)
    assert np.max(np.abs(r["bit_speed"])) > 1.0
    np.testing.assert_allclose(r["tob"], expected, rtol=tol.TOB_RTOL, atol=1e-6)
