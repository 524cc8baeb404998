"""The compiled core is memory-safe and cannot hang: one test per case of the core audit.

Cases that crashed or hung the interpreter before the fix run in a subprocess with a timeout,
so a regression fails the test instead of killing (or stalling) pytest.
"""

from __future__ import annotations

import contextlib
import gc
import math
import resource
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest
import tolerances as tol

import uqdrill.params
from uqdrill.params import NumericsParams, paper_parameters
from uqdrill.simulation import SimulationError, _core, simulate, step_budget
from uqdrill.simulation._simulate import (
    MAX_SIMULATION_BYTES,
    RodModel,
    _core_config,
    _core_layout,
    memory_estimate,
)

N = 10
SMALL = paper_parameters().replace(
    string={"n_elements": N},
    numerics={"t_end": 2.0},
    analysis={"analysis_start": 0.0},
)
PRELUDE = textwrap.dedent(
    """
    import gc, sys
    import numpy as np
    from uqdrill.params import paper_parameters
    from uqdrill.simulation import _core
    from uqdrill.simulation._simulate import RodModel
    P = paper_parameters().replace(string={"n_elements": 10}, numerics={"t_end": 2.0},
                                   analysis={"analysis_start": 0.0})
    T = np.linspace(0.0, 2.0, 21)
    """
)


def _run(code: str, timeout: float = 60.0) -> subprocess.CompletedProcess[str]:
    """Run ``code`` after the prelude in a fresh interpreter; a crash shows as a return code."""
    return subprocess.run(
        [sys.executable, "-c", PRELUDE + textwrap.dedent(code)],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def _ok(proc: subprocess.CompletedProcess[str]) -> str:
    assert proc.returncode == 0, f"exit code {proc.returncode}\n{proc.stderr[-3000:]}"
    return proc.stdout


def _implausible_allowed():
    # the slow audit case (clearance 1 um, wall stiffness 1e12 N/m/m) is deliberately implausible
    return getattr(uqdrill.params, "allow_implausible", contextlib.nullcontext)()


# --- the core keeps no pointer to caller memory ---------------------------------------------


def test_set_output_with_temporaries_then_advance():
    # audit: segfault (the core kept pointers to the temporaries)
    out = _ok(
        _run(
            """
            core = RodModel(P).core
            core.set_output(np.linspace(0, 2, 21), np.array([1, 2], dtype=np.int32), np.zeros(2))
            gc.collect()
            junk = [np.full(1000, 7.0) for _ in range(2000)]  # reuse the freed memory
            status = core.advance(2.0)
            out = core.output
            print(status, out.shape, bool(np.isfinite(out).all()))
            """
        )
    )
    assert out.split() == ["0", "(21,", "21)", "True"]  # 17 scalar channels, 2 x 2 lateral


@pytest.mark.slow
def test_an_output_buffer_is_no_longer_accepted():
    # audit: a Fortran-order buffer aborted with heap corruption, a float32 one was copied and
    # left the core writing into freed memory. The core now owns its output buffer: no form of
    # caller buffer is accepted, in any layout.
    for order, dtype in (("F", "float64"), ("C", "float32"), ("C", "float64")):
        proc = _run(
            f"""
            core = RodModel(P).core
            buf = np.zeros((21, 20), order={order!r}, dtype={dtype!r})
            try:
                core.set_output(T, np.array([1, 2], dtype=np.int32), np.zeros(2), buf)
            except TypeError:
                print("refused")
            """
        )
        assert _ok(proc).strip() == "refused", (order, dtype)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        ("core.init_static(np.zeros((11, 2), order='F'))", "non-C-contiguous float64"),
        ("core.init_static(np.zeros((11, 2), dtype=np.float32))", "got a C-contiguous float32"),
        ("core.init_static(np.zeros((11, 4))[:, ::2])", "non-C-contiguous"),
        ("core.init_static(np.zeros((10, 2)))", r"shape \(11, 2\), got .* shape \(10, 2\)"),
        ("core.set_output(T.astype(np.float32), np.zeros(1, np.int32), np.zeros(1))", "times"),
        ("core.set_output(T, np.zeros(1, np.float64), np.zeros(1))", "int32 or int64"),
        ("core.set_output(T, np.zeros(1, np.int32), np.zeros(2))", "monitor weights"),
        ("core.set_output(T, np.array([11 + 5], np.int32), np.zeros(1))", "out of range"),
        ("core.set_output(T[::-1].copy(), np.zeros(1, np.int32), np.zeros(1))", "increasing"),
        ("core.set_output(np.zeros(0), np.zeros(0, np.int32), np.zeros(0))", "empty"),
        ("core.set_state(X, V, Q, W.astype(np.float32))", "w: expected .* float64"),
        ("core.set_state(np.asfortranarray(X), V, Q, W)", "x: expected a C-contiguous"),
        ("core.set_state(X, V, Q[:, :3].copy(), W)", r"q: expected .* shape \(11, 4\)"),
    ],
)
def test_inputs_are_checked_not_converted(call, message):
    namespace = {"np": np, "core": RodModel(SMALL).core, "T": np.linspace(0.0, 2.0, 21)}
    namespace.update(zip("XVQW", namespace["core"].get_state(), strict=True))
    with pytest.raises(ValueError, match=message):
        eval(call, namespace)


def test_int64_monitor_nodes_are_copied_exactly():
    # audit: an int64 index array was silently converted to a temporary
    model = RodModel(SMALL)
    core = model.core
    core.set_output(np.linspace(0.0, 2.0, 21), np.array([3, 7], dtype=np.int64), np.zeros(2))
    x0 = core.get_state()[0]
    assert core.advance(2.0) == _core.STATUS_OK
    ns = len(_core.scalar_channel_names())
    np.testing.assert_array_equal(core.output[0, ns::2], x0[[3, 7], 0])  # the row at t = 0
    assert np.isfinite(core.output).all()


def test_a_core_outliving_its_model_writes_only_its_own_buffer():
    # audit: after the model was gone the core wrote into an unrelated live array
    out = _ok(
        _run(
            """
            core = RodModel(P).core
            gc.collect()
            victims = [np.zeros(21 * 24) for _ in range(200)]
            status = core.advance(2.0)
            touched = sum(int(np.count_nonzero(v)) for v in victims)
            print(status, touched, bool(np.isfinite(core.output).all()))
            """
        )
    )
    assert out.split() == ["0", "0", "True"]


def test_output_view_stays_valid_after_the_rod_is_gone_and_is_read_only():
    model = RodModel(SMALL)
    model.run()
    view = model.core.output
    expected = view.copy()
    assert not view.flags.writeable
    with pytest.raises(ValueError):
        view[0, 0] = 1.0
    del model
    gc.collect()
    junk = [np.full(24 * 21, -1.0) for _ in range(2000)]
    np.testing.assert_array_equal(view, expected)
    assert junk[0][0] == -1.0


def test_a_new_output_grid_leaves_old_views_intact():
    model = RodModel(SMALL)
    model.run()
    old = model.core.output
    expected = old.copy()
    model.core.set_output(np.linspace(0.0, 1.0, 5), np.zeros(0, np.int32), np.zeros(0))
    assert model.core.output.shape == (5, len(_core.scalar_channel_names()))
    np.testing.assert_array_equal(old, expected)


def test_get_state_returns_new_float64_arrays():
    # audit: get_state into a float32 array returned zeros
    model = RodModel(SMALL)
    x, v, q, w = model.core.get_state()
    for a, cols in ((x, 3), (v, 3), (q, 4), (w, 3)):
        assert a.dtype == np.float64 and a.shape == (N + 1, cols) and a.flags.c_contiguous
    # the static state: the bit hangs about one string length down, frames are unit quaternions
    assert x[-1, 2] == pytest.approx(SMALL.string.length, rel=1e-2)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-12)
    x[:] = 0.0  # a copy: the rod's state is untouched
    assert model.core.get_state()[0][-1, 2] > 0.0
    with pytest.raises(TypeError):
        model.core.get_state(np.zeros((N + 1, 3), np.float32), v, q, w)
    ns = len(_core.scalar_channel_names())
    assert model.core.channels_now().shape == (ns + 2 * len(SMALL.numerics.monitor_depths),)


# --- steps: refused when non-positive, interruptible, budgeted --------------------------------


@pytest.mark.parametrize(
    ("overrides", "field"),
    [
        ({"dt_min": 0.0, "dt_initial": 0.0, "dt_max": 0.0}, "dt_min = 0 must be finite and > 0"),
        ({"dt_min": -1e-3}, "dt_min = -0.001"),
        ({"dt_min": math.nan}, "dt_min is NaN or not set"),
        ({"dt_max": 1e-5}, "dt_min <= dt_initial <= dt_max"),
        ({"dt_explicit": 0.0}, "dt_explicit = 0 must be finite and > 0; set numerics.explicit_dt"),
        ({"dt_explicit": math.inf}, "dt_explicit = inf"),
        ({"newton_tol": 0.0}, "newton_tol"),
        ({"max_newton_iterations": 0}, "max_newton_iterations"),
        ({"integrator": 3}, "integrator = 3 must be 0 or 1"),
    ],
)
def test_non_positive_or_inconsistent_steps_are_refused(overrides, field):
    # audit: dt_min = dt_max = 0, explicit_dt = 0 and dt_min < 0 looped forever; in a
    # subprocess so that a regression times out instead of hanging the suite
    integrator = "explicit" if "dt_explicit" in overrides else "generalized_alpha"
    proc = _run(
        f"""
        from math import nan, inf
        try:
            m = RodModel(P.replace(numerics={{"integrator": {integrator!r}}}),
                         core_overrides={overrides!r})
            print("accepted", m.core.advance(2.0))
        except ValueError as exc:
            print(exc)
        """,
        timeout=30,
    )
    assert field in _ok(proc)


def _interrupt_after(code: str, delay: float) -> tuple[subprocess.CompletedProcess[str], float]:
    proc = subprocess.Popen(
        [sys.executable, "-c", PRELUDE + textwrap.dedent(code)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert proc.stdout is not None
        assert proc.stdout.readline().strip() == "running"  # the long call is about to start
        time.sleep(delay)
        sent = time.perf_counter()
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=20)
        latency = time.perf_counter() - sent
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    return subprocess.CompletedProcess(proc.args, proc.returncode, out, err), latency


@pytest.mark.slow
@pytest.mark.parametrize("entry", ["core.advance", "simulate"])
def test_ctrl_c_interrupts_a_long_run(entry):
    # an explicit run of 100 s at 1e-7 s: 1e9 steps, hours without the interrupt
    code = """
        from uqdrill.simulation import simulate
        p = P.replace(numerics={"integrator": "explicit", "explicit_dt": 1e-7,
                                "t_end": 100.0, "max_steps": 10**12})
        model = RodModel(p)
        print("running", flush=True)
        try:
            if ENTRY == "simulate":
                simulate(p)
            else:
                model.core.advance(100.0)
        except KeyboardInterrupt:
            print("interrupted")
            model.core.advance(model.core.time + 1e-4)  # the rod is still usable
            x = model.core.get_state()[0]
            print("time", model.core.time, "finite", bool(np.isfinite(x).all()))
    """.replace("ENTRY", repr(entry))
    proc, latency = _interrupt_after(code, delay=1.0)
    out = _ok(proc)
    assert "interrupted" in out and "finite True" in out
    assert latency < 3.0


def test_a_rod_is_used_by_one_thread_at_a_time():
    model = RodModel(SMALL.replace(numerics={"integrator": "explicit", "explicit_dt": 1e-7}))
    core = model.core
    status = []
    worker = threading.Thread(target=lambda: status.append(core.advance(2.0, -1, 1.0)))
    worker.start()
    deadline = time.monotonic() + 10.0
    while core.time == 0.0 and time.monotonic() < deadline:  # wait until it is inside advance
        time.sleep(0.01)
    try:
        with pytest.raises(RuntimeError, match="another thread"):
            core.get_state()
        with pytest.raises(RuntimeError, match="another thread"):
            core.advance(2.0)
    finally:
        worker.join()
    assert status == [_core.STATUS_WALL_BUDGET]
    assert core.get_state()[0].shape == (N + 1, 3)  # free again


def _slow_case(**numerics):
    # a slow case: with a 1 um clearance, a 1e12 N/m/m wall and sharply regularised wall
    # friction the implicit steps collapse to ~1e-6 s after about 2.5 s. (Without friction
    # this was the audit's slow case, 117 s of wall time for 10 s with the finite-difference
    # Newton matrix; with the analytic one it takes 0.4 s.)
    with _implausible_allowed():
        return paper_parameters().replace(
            borehole={
                "clearance": 1e-6,
                "wall_stiffness": 1e12,
                "wall_friction": 0.3,
                "friction_regularisation": 1e-4,
            },
            # the steps crawl from about t = 2.5 s: the budgets are what must stop it
            numerics={
                "t_end": 10.0,
                "imperfection_amplitude": 5e-7,
                "newton_tol": 1e-8,
                **numerics,
            },
            analysis={"analysis_start": 0.0},
        )


def test_step_budget_stops_the_slow_audit_case():
    p = _slow_case(max_steps=2000)
    start = time.perf_counter()
    with pytest.raises(SimulationError) as info:
        simulate(p)
    assert time.perf_counter() - start < 20.0
    err = info.value
    assert err.status == _core.STATUS_STEP_BUDGET
    assert 1.0 < err.time < 10.0
    text = str(err)
    assert "step budget of 2000 step attempts" in text and "numerics.max_steps" in text
    assert f"t = {err.time:.4f} s of 10 s" in text and "wall_stiffness" in text


def test_wall_clock_budget_stops_the_slow_audit_case():
    # the faster step of issue 22 reaches the crawl (t ~ 3.93 s) in about 0.3 s and falls
    # below dt_min there after about 0.8 s of wall time: a half-second budget stops the crawl
    p = _slow_case(max_wall_time=0.5)
    start = time.perf_counter()
    with pytest.raises(SimulationError) as info:
        simulate(p)
    wall = time.perf_counter() - start
    assert 0.5 <= wall < 2.5
    err = info.value
    assert err.status == _core.STATUS_WALL_BUDGET
    assert "numerics.max_wall_time = 0.5 s" in str(err) and "t = " in str(err)
    assert 1.0 < err.time < 10.0


def test_default_step_budget():
    num = paper_parameters().numerics
    p = paper_parameters()
    assert step_budget(p) == 20 * round(num.t_end / min(num.dt_max, 0.01))  # dt_max capped
    short = p.replace(numerics={"t_end": 0.4, "output_dt": 0.01}, analysis={"analysis_start": 0.0})
    assert step_budget(short) == 1000  # the floor (20 * 0.4 / 0.01 = 800)
    assert step_budget(p.replace(numerics={"dt_max": 0.01})) == 200_000
    assert step_budget(p.replace(numerics={"dt_max": 0.005})) == 400_000
    assert step_budget(p.replace(numerics={"max_steps": 77})) == 77
    explicit = SMALL.replace(numerics={"integrator": "explicit"})
    assert step_budget(explicit) >= round(2.0 / explicit.numerics.explicit_dt)
    # a normal run uses a small part of it; a completed run does not depend on the budget
    r = simulate(SMALL)
    assert r.n_steps + r.n_rejected < step_budget(SMALL) / 10
    tight = simulate(SMALL.replace(numerics={"max_steps": r.n_steps + r.n_rejected}))
    np.testing.assert_array_equal(tight["bit_speed"], r["bit_speed"])
    with pytest.raises(SimulationError, match="step budget"):
        simulate(SMALL.replace(numerics={"max_steps": r.n_steps + r.n_rejected - 1}))


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("max_steps", -1, "must be >= 0"),
        ("max_steps", 1.5, "integer"),
        ("max_wall_time", 0.0, "must be a time > 0"),
        ("max_wall_time", math.nan, "must be a time > 0"),
        ("max_wall_time", True, "must be a time > 0"),
    ],
)
def test_budget_fields_are_validated(field, value, message):
    with pytest.raises(ValueError, match=message):
        NumericsParams(**{field: value})


# --- memory: the size is computed and refused before allocating -------------------------------


def test_a_mesh_too_large_for_any_simulation_is_refused_with_the_parameters():
    rss_before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    start = time.perf_counter()
    with pytest.raises(ValueError, match="more than 500000 elements"):
        paper_parameters().replace(string={"n_elements": 10**7})
    assert time.perf_counter() - start < 1.0
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - rss_before < 100_000  # KiB


@pytest.mark.parametrize(
    ("changes", "names"),
    [
        ({"numerics": {"output_dt": 1e-5, "t_end": 1000.0}}, "output_dt = 1e-05"),
    ],
)
def test_absurd_memory_is_refused_before_allocating(changes, names):
    p = paper_parameters().replace(**changes, analysis={"analysis_start": 0.0})
    assert memory_estimate(p) > MAX_SIMULATION_BYTES
    rss_before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    start = time.perf_counter()
    with pytest.raises(ValueError, match="GiB") as info:
        simulate(p)
    assert time.perf_counter() - start < 1.0
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - rss_before < 100_000  # KiB
    text = str(info.value)
    assert names in text and "2 GiB allowed" in text
    need = float(text.split("would need ")[1].split(" GiB")[0])
    assert need == pytest.approx(memory_estimate(p) / 1024**3, rel=1e-2)


def test_memory_estimate_matches_what_the_core_allocates():
    # 20 000 elements and 200 001 output rows: ~46 MB of work arrays and ~40 MB of output
    out = _ok(
        _run(
            """
            import os
            from uqdrill.simulation._simulate import memory_estimate
            def rss():
                with open("/proc/self/statm") as fh:
                    return int(fh.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")
            p = P.replace(string={"n_elements": 20000},
                          numerics={"t_end": 2000.0, "output_dt": 0.01})
            before = rss()
            m = RodModel(p)
            after = rss()
            n_t, nc = m.core.output.shape
            result_copy = 8 * n_t * (nc + 1)  # what channels() adds, not allocated yet
            print(after - before, memory_estimate(p) - result_copy)
            """
        )
    )
    measured, estimated = (float(v) for v in out.split())
    assert measured == pytest.approx(estimated, rel=tol.MEMORY_ESTIMATE_RTOL)


# --- one source for the defaults -------------------------------------------------------------


def test_the_core_configuration_has_no_defaults_of_its_own():
    fresh = _core.RodConfig()
    for name in _core.CONFIG_FIELDS:
        value = getattr(fresh, name)
        assert math.isnan(value) if isinstance(value, float) else value == -(2**31), name
    with pytest.raises(ValueError, match="RodConfig.n_elements is NaN or not set"):
        _core.Rod(fresh, *_core_layout(SMALL))


def test_every_core_field_comes_from_the_parameters():
    p = paper_parameters().replace(
        numerics={"dt_max": 7e-3, "explicit_dt": 3e-6},
        damping={"translational": 1.5, "rotational": 2.5},
    )
    config = _core_config(p)
    for name in _core.CONFIG_FIELDS:
        value = getattr(config, name)
        assert not (isinstance(value, float) and math.isnan(value)), name
        assert value != -(2**31), name
    # the two defaults that once differed between the core and the parameter classes
    assert config.dt_max == 7e-3 and config.dt_explicit == 3e-6
    assert config.damping_translational == 1.5 and config.damping_rotational == 2.5
    defaults = _core_config(paper_parameters())
    assert defaults.dt_max == NumericsParams().dt_max


def test_the_core_refuses_a_mesh_beyond_its_index_range_before_allocating():
    config = _core_config(SMALL)
    config.n_elements = 10**8
    with pytest.raises(ValueError, match="n_elements = 100000000 must be <= 50000000"):
        _core.Rod(config, *_core_layout(SMALL))


def test_unknown_override_is_refused():
    with pytest.raises(ValueError, match="unknown core configuration field 'dt_maximum'"):
        RodModel(SMALL, core_overrides={"dt_maximum": 1e-3})
