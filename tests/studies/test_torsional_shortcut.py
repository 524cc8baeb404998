"""The torsional shortcut of a deviated well (uqdrill/studies/_torsional.py, issue 21 section 4).

- natural frequencies of the free chain with its end inertias against the roots of the
  continuum's transcendental equation, second order in the mesh;
- generalized-alpha at a fixed step: second order in the step;
- the steady rotating surface torque of a J well against the soft string's (TOB at the target
  speed plus the lumped wall torques), exact up to the friction's regularisation;
- the vertical paper case (no wall friction) against the Cosserat core at F = WOB: the whole
  bit-speed history, the mean bit speed and surface torque, and the sustained stick-slip flag
  on both sides of the threshold.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import tolerances as tol
from scipy.optimize import brentq

from uqdrill.params import DEG_PER_30M, paper_parameters, soft_string_of
from uqdrill.simulation import simulate, tucker_wang_torque
from uqdrill.studies._torsional import (
    natural_frequencies,
    simulate_torsional,
    simulate_torsional_batch,
    sustained,
    torsional_string,
)

P0 = paper_parameters().replace(bit_torque={"force_source": "wob"})
RPM = 30.0 / math.pi


def _analytic_frequencies(p, count):
    """Roots of tan(kL) (mu1 mu2 k^2 - 1) = (mu1 + mu2) k, mu_i = J_i / (rho Ip): a uniform
    shaft with rotary inertias at both free ends (the top drive's, the bit's)."""
    s = p.string
    rho_ip = s.density * s.polar_moment
    c = math.sqrt(s.shear_modulus / s.density)
    length = s.length
    mu1 = p.top_drive.rotary_inertia / rho_ip
    mu2 = p.bit.rotary_inertia / rho_ip

    def f(k):
        return math.sin(k * length) * (mu1 * mu2 * k * k - 1.0) - (mu1 + mu2) * k * math.cos(
            k * length
        )

    ks = np.linspace(1e-6, 4 * math.pi * count / length, 20001)
    vals = np.array([f(k) for k in ks])
    roots = [brentq(f, ks[i], ks[i + 1]) for i in np.flatnonzero(vals[:-1] * vals[1:] < 0)]
    return np.array(roots[:count]) * c / (2.0 * math.pi)


def test_free_chain_frequencies_match_the_transcendental_equation():
    exact = _analytic_frequencies(P0, 3)
    errors = {}
    for n in (50, 100):
        got = natural_frequencies(torsional_string(P0.replace(string={"n_elements": n})), 3)
        errors[n] = np.abs(got / exact - 1.0)
    assert np.all(errors[50] <= tol.TORSION_FREQ_RTOL)  # measured 9.5e-5, 3.6e-4, 8.1e-4
    order = np.log2(errors[50] / errors[100])
    assert np.all(order >= tol.MESH_ORDER_MIN)


def test_the_fixed_step_is_second_order():
    """In the asymptotic range (measured on 10 elements: orders 2.15 and 1.98 of the bit
    speed from 0.025 s to 0.00625 s; the start-up's torque step excites the high modes, so
    coarser steps on finer meshes are not yet asymptotic)."""
    s = torsional_string(P0.replace(string={"n_elements": 10}))
    dts = (0.0125, 0.00625, 0.0015625)
    runs = {
        dt: simulate_torsional_batch([s], [4e-3], t_end=10.0, dt=dt, analysis_start=0.0)[0]
        for dt in dts
    }
    ref = runs[dts[-1]]["bit_speed"]
    e = [np.max(np.abs(runs[dt]["bit_speed"] - ref)) for dt in dts[:2]]
    assert math.log2(e[0] / e[1]) >= tol.DT_ORDER_MIN


def _jwell(inc, mu, **kw):
    return P0.replace(
        well={
            "shape": "J",
            "kickoff_depth": 500.0,
            "build_rate": 3 * DEG_PER_30M,
            "tangent_inclination": math.radians(inc),
        },
        borehole={"wall_friction": mu, "wall_stiffness": 2e6},
        bit={"lateral": "free"},
        **kw,
    )


@pytest.mark.parametrize("inc", [30.0, 60.0])
def test_steady_rotating_surface_torque_is_tob_plus_the_lumped_wall_torques(inc):
    # a damping controller (kp 1000 N m s, ki 300 N m) so that the start-up has died out by
    # the last 20 s, whose mean is compared; a1 far above the stick-slip threshold
    p = _jwell(inc, 0.25, top_drive={"kp": 1000.0, "ki": 300.0}, string={"n_elements": 60})
    s = torsional_string(p)
    omega = p.top_drive.omega_target
    r = simulate_torsional(p, a1=6e-3, t_end=100.0)
    last = r.t >= 80.0
    assert not r.stick.stick_slip
    tob = float(tucker_wang_torque(omega, p.bit_torque.wob, p.bit_torque, a1=6e-3))
    reg = s.reg_speed[1:]
    regularised = float(np.sum(s.wall_torque[1:] * omega / np.sqrt(omega**2 + reg**2)))
    steady_torque = float(np.mean(r["top_torque"][last]))
    assert steady_torque == pytest.approx(tob + regularised, rel=tol.SHORTCUT_STEADY_RTOL)
    steady_speed = float(np.mean(r["bit_speed"][last]))
    assert steady_speed == pytest.approx(omega, rel=tol.SHORTCUT_STEADY_RTOL)
    # the lumped wall torques are the soft string's: its surface torque less the bit's
    ss = soft_string_of(p, on_bottom=True, bit_torque=tob)
    assert tob + float(np.sum(s.wall_torque)) == pytest.approx(
        ss.surface_torque, rel=tol.SOFT_STRING_EXACT_RTOL
    )
    # ... within the regularisation's share (v_reg / (r Omega))^2 / 2 = 1.1e-4
    assert regularised == pytest.approx(float(np.sum(s.wall_torque)), rel=2e-4)


@pytest.mark.slow
def test_vertical_paper_case_matches_the_cosserat_core():
    """100-s runs on both sides of the threshold (3.2 and 3.4 mm/s; data/deviated_study.json
    bisects it): the same flag, bit speed and surface torque."""
    a1 = [3.2e-3, 3.4e-3]
    shortcut = simulate_torsional_batch([torsional_string(P0)] * 2, a1)
    for a, r in zip(a1, shortcut, strict=True):
        c = simulate(P0, a1=a)
        w = c.t >= P0.analysis.analysis_start
        assert sustained(c.stick) == r.sustained == (a < 3.3e-3)
        diff = np.max(np.abs(c["bit_speed"] - r["bit_speed"])) * RPM
        assert diff <= tol.SHORTCUT_VERTICAL_HISTORY_RPM  # measured 0.26, 0.29 rpm
        mean_c = float(np.mean(c["bit_speed"][w])) * RPM
        mean_r = float(np.mean(r["bit_speed"][w])) * RPM
        assert abs(mean_c - mean_r) <= tol.SHORTCUT_VERTICAL_MEAN_RPM
        tq_c, tq_r = float(np.mean(c["top_torque"][w])), float(np.mean(r["top_torque"][w]))
        assert tq_r == pytest.approx(tq_c, rel=tol.SHORTCUT_VERTICAL_TORQUE_RTOL)


def test_vertical_short_history_matches_the_cosserat_core():
    """A 30-s start-up of the vertical paper case into stick-slip (a1 = 2.5 mm/s)."""
    p = P0.replace(numerics={"t_end": 30.0}, analysis={"analysis_start": 5.0})
    c = simulate(p, a1=2.5e-3)
    r = simulate_torsional(p, a1=2.5e-3)
    assert c.stick.stick_slip and r.stick.stick_slip
    diff = np.max(np.abs(c["bit_speed"] - r["bit_speed"])) * RPM
    assert diff <= tol.SHORTCUT_VERTICAL_HISTORY_RPM
    w = c.t >= 5.0
    mean_diff = abs(float(np.mean(c["bit_speed"][w] - r["bit_speed"][w]))) * RPM
    assert mean_diff <= tol.SHORTCUT_VERTICAL_MEAN_RPM


def test_the_batch_is_the_runs_alone_and_the_flag_is_the_stores():
    from uqdrill.sweep._schema import sustained_stick_slip

    p = _jwell(45.0, 0.3, string={"n_elements": 30}, numerics={"t_end": 30.0})
    q = P0.replace(string={"n_elements": 30}, numerics={"t_end": 30.0})
    kw = {"t_end": 30.0, "analysis_start": 5.0}
    both = simulate_torsional_batch([torsional_string(p), torsional_string(q)], [2e-3, 3e-3], **kw)
    alone = simulate_torsional_batch([torsional_string(q)], [3e-3], **kw)[0]
    assert (
        np.max(np.abs(both[1]["bit_speed"] - alone["bit_speed"])) <= 1e-6
    )  # Newton tolerance: the batch iterates until every run converged
    for r in (*both, alone):
        st = r.stick
        assert r.sustained == sustained_stick_slip(st.starts, st.durations, st.window)
