"""The simulate() API: result contents, options of the model, failure reporting, threads."""

from __future__ import annotations

import threading

import numpy as np
import pytest
import tolerances as tol

from uqdrill.params import paper_parameters
from uqdrill.simulation import CHANNELS, SimulationError, simulate

P0 = paper_parameters()


def _small(**sections):
    upd = {
        "string": {"n_elements": 20},
        "numerics": {"t_end": 4.0},
        "analysis": {"analysis_start": 0.0},
    }
    for k, v in sections.items():
        upd[k] = {**upd.get(k, {}), **v}
    return P0.replace(**upd)


def test_result_has_every_channel_on_the_output_grid():
    p = _small()
    r = simulate(p)
    n_t = p.numerics.output_times.size
    assert r.success and r.status == 0
    assert set(r.channels) == set(CHANNELS)
    for name, values in r.channels.items():
        expected = (n_t, len(p.numerics.monitor_depths)) if name.startswith("lateral") else (n_t,)
        assert values.shape == expected, name
        assert np.all(np.isfinite(values)), name
    assert r.n_steps > 0 and r.n_newton >= r.n_steps and r.wall_time > 0
    np.testing.assert_allclose(r.t, p.numerics.output_times)
    assert r.rpm("bit_speed") == pytest.approx(r["bit_speed"] * 30 / np.pi)
    with pytest.raises(ValueError, match="not a speed"):
        r.rpm("tob")


def test_a1_and_t_end_overrides():
    r = simulate(_small(), a1=5e-3, t_end=2.0)
    assert r.a1 == 5e-3
    assert r.t[-1] == pytest.approx(2.0)


def test_progress_callback_reaches_the_end():
    calls = []
    simulate(_small(), progress=lambda done, total: calls.append((done, total)))
    assert len(calls) >= 10
    assert calls[-1][0] == pytest.approx(calls[-1][1])
    assert all(b[0] >= a[0] for a, b in zip(calls, calls[1:], strict=False))


def test_hook_load_mode_holds_the_static_weight_on_bit():
    p = _small(
        top_drive={"axial_mode": "hook_load", "kp": 0.0, "ki": 0.0},
        numerics={"imperfection_amplitude": 0.0},
    )
    r = simulate(p)
    np.testing.assert_allclose(r["bit_force"], P0.bit_torque.wob, rtol=1e-7)
    assert np.ptp(r["top_z"]) < 1e-9
    # hook load = weight of string, top drive and bit minus the WOB
    s = P0.string
    weight = (s.density * s.area * s.length + P0.top_drive.mass + P0.bit.mass) * s.gravity
    assert r.extras["hook_load"] == pytest.approx(weight - P0.bit_torque.wob, rel=1e-12)


def test_free_bit_stays_inside_the_wall_and_moves_laterally():
    p = P0.replace(
        string={"n_elements": 30},
        bit={"lateral": "free"},
        numerics={"t_end": 20.0},
        analysis={"analysis_start": 0.0},
    )
    r = simulate(p)
    assert r.success
    assert r["max_radial_offset"].max() < P0.borehole.clearance + 5e-3
    assert r.max_penetration < 5e-3


def test_wall_friction_dissipates_energy_and_the_balance_holds():
    p = _small(
        borehole={"wall_friction": 0.3},
        numerics={"t_end": 20.0, "rho_inf": 1.0, "rho_inf_lateral": 1.0, "dt_max": 5e-3},
        damping={"translational": 0.0, "rotational": 0.0},
    )
    r = simulate(p)
    ch = r.channels
    assert ch["wall_contact_force"].max() > 0.0
    assert ch["dissipated_energy"][-1] > 0.0
    balance = (
        ch["kinetic_energy"]
        + ch["potential_energy"]
        - ch["external_work"]
        + ch["dissipated_energy"]
    )
    work = np.max(np.abs(ch["external_work"]))
    assert np.ptp(balance) < tol.ENERGY_BALANCE_RTOL * work


def test_constant_wob_option_uses_the_nominal_force():
    r = simulate(_small(bit_torque={"force_source": "wob"}))
    from uqdrill.simulation._tucker_wang import tucker_wang_torque

    # at steps landing on output times the torque is the law at the constant WOB
    expected = tucker_wang_torque(r["bit_speed"], P0.bit_torque.wob, P0.bit_torque)
    assert np.max(np.abs(r["tob"] - expected)) < 50.0  # only interpolation between steps


def test_a_diverging_run_raises_and_says_when_and_where():
    # a step floor far above what Newton needs on this stiff rock contact: the step fails
    p = _small(
        bit={"rock_stiffness": 1e13},
        numerics={"dt_min": 5e-3, "dt_initial": 5e-3, "dt_max": 5e-3, "max_newton_iterations": 1},
    )
    with pytest.raises(SimulationError) as info:
        simulate(p)
    err = info.value
    assert err.status < 0
    assert "t =" in str(err) and "a1 =" in str(err)
    assert 0.0 <= err.time <= 4.0


def test_runs_in_threads_give_the_same_result_as_serial():
    p = _small()
    a1s = (2e-3, 4e-3)
    serial = {a1: simulate(p, a1=a1) for a1 in a1s}
    out = {}
    errors = []

    def work(a1):
        try:
            out[a1] = simulate(p, a1=a1)
        except BaseException as exc:  # a thread's exception would otherwise only be printed
            errors.append(exc)

    threads = [threading.Thread(target=work, args=(a1,)) for a1 in a1s]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    assert sorted(out) == sorted(a1s)
    for a1 in a1s:
        np.testing.assert_array_equal(out[a1]["bit_speed"], serial[a1]["bit_speed"])
    # different inputs give different curves, so the comparison above can tell them apart
    assert not np.array_equal(serial[a1s[0]]["bit_speed"], serial[a1s[1]]["bit_speed"])


def test_the_core_refuses_arrays_of_the_wrong_size():
    from uqdrill.simulation import _core
    from uqdrill.simulation._simulate import RodModel, _core_config, _core_layout

    model = RodModel(_small())
    n = model.params.string.n_elements
    x, v, q, w = model.core.get_state()
    with pytest.raises(ValueError, match="x: expected"):
        model.core.set_state(x[:-1].copy(), v, q, w)  # one row short
    with pytest.raises(ValueError, match="imperfection"):
        model.core.init_static(np.zeros((n, 2)))
    with pytest.raises(ValueError, match="out of range"):
        model.core.set_output(np.zeros(2), np.array([n + 5], dtype=np.int32), np.zeros(1))
    with pytest.raises(ValueError, match="empty"):
        model.core.set_output(np.zeros(0), np.zeros(0, dtype=np.int32), np.zeros(0))
    with pytest.raises(ValueError, match="cannot change"):
        RodModel(_small(), core_overrides={"n_elements": 40})
    config = _core_config(_small())
    config.n_elements = 1
    with pytest.raises(ValueError, match="n_elements = 1 must be >= 2"):
        _core.Rod(config, *_core_layout(_small()))
