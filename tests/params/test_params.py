"""Tests of uqdrill.params: defaults, validation, TOML round trip, hashing."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uqdrill.params import (
    AnalysisParams,
    BitParams,
    BitTorqueParams,
    DrillStringParams,
    NumericsParams,
    allow_implausible,
    from_toml_string,
    load_toml,
    paper_parameters,
    params_hash,
    save_toml,
    to_toml_string,
)
from uqdrill.params._model import BoreholeParams, DampingParams, StringParams, TopDriveParams

# Paper Tables 1-2 (and §3.2 controller, §3.4 epsilon): (section, field, value).
PAPER_VALUES = [
    ("string", "n_elements", 150),
    ("string", "density", 8.01e3),
    ("string", "length", 3.00e3),
    ("string", "r_ext", 6.35e-2),
    ("string", "r_int", 5.43e-2),
    ("string", "gravity", 9.81),
    ("string", "youngs_modulus", 2.07e11),
    ("string", "poisson_ratio", 0.30),
    ("string", "shear_modulus", 7.96e10),
    ("top_drive", "mass", 5.08e4),
    ("top_drive", "rotary_inertia", 5.00e2),
    ("top_drive", "kp", 200.0),
    ("top_drive", "ki", 100.0),
    ("top_drive", "omega_target", 100.0 * 2.0 * math.pi / 60.0),
    ("bit", "mass", 5.00e2),
    ("bit", "rotary_inertia", 3.94e2),
    ("borehole", "clearance", 0.01),
    ("bit_torque", "wob", 100e3),
    ("bit_torque", "a1", 3.429e-3),
    ("bit_torque", "a2", 5.672e-8),
    ("bit_torque", "a3", 1.374e-4),
    ("bit_torque", "a4", 9.537e6),
    ("bit_torque", "a5", 1.475e3),
    ("bit_torque", "epsilon", 2.0),
]


@pytest.mark.parametrize("factory", [DrillStringParams, paper_parameters])
@pytest.mark.parametrize(("section", "name", "value"), PAPER_VALUES)
def test_defaults_are_paper_values(factory, section, name, value):
    assert getattr(getattr(factory(), section), name) == value


def test_paper_parameters_equal_defaults_and_fresh():
    first, second = paper_parameters(), paper_parameters()
    assert first == DrillStringParams()
    assert first is not second


def test_section_geometry():
    s = StringParams()
    assert s.area == pytest.approx(math.pi * (0.0635**2 - 0.0543**2), rel=1e-15)
    assert s.second_moment == pytest.approx(math.pi / 4 * (0.0635**4 - 0.0543**4), rel=1e-15)
    assert s.polar_moment == 2 * s.second_moment
    assert s.element_length == 20.0


def test_float_fields_are_coerced_and_ints_kept():
    s = StringParams(length=3000, n_elements=np.int64(10))
    assert type(s.length) is float
    assert type(s.n_elements) is int
    n = NumericsParams(monitor_depths=[1, 2.5])
    assert n.monitor_depths == (1.0, 2.5)
    assert all(type(d) is float for d in n.monitor_depths)


# (section class, kwargs, field name expected in the message)
INVALID = [
    (StringParams, {"n_elements": 1}, "n_elements"),
    (StringParams, {"n_elements": 10.0}, "n_elements"),
    (StringParams, {"length": 0.0}, "length"),
    (StringParams, {"length": math.inf}, "length"),
    (StringParams, {"length": "3000"}, "length"),
    (StringParams, {"density": -1.0}, "density"),
    (StringParams, {"r_ext": 0.0}, "r_ext"),
    (StringParams, {"r_int": 0.07}, "r_int"),
    (StringParams, {"r_int": -0.01}, "r_int"),
    (StringParams, {"youngs_modulus": 0.0}, "youngs_modulus"),
    (StringParams, {"shear_modulus": -1.0}, "shear_modulus"),
    (StringParams, {"poisson_ratio": 0.5}, "poisson_ratio"),
    (StringParams, {"poisson_ratio": -1.0}, "poisson_ratio"),
    (StringParams, {"gravity": -9.81}, "gravity"),
    (TopDriveParams, {"mass": 0.0}, "mass"),
    (TopDriveParams, {"rotary_inertia": -1.0}, "rotary_inertia"),
    (TopDriveParams, {"kp": -1.0}, "kp"),
    (TopDriveParams, {"ki": -1.0}, "ki"),
    (TopDriveParams, {"omega_target": math.nan}, "omega_target"),
    (TopDriveParams, {"axial_mode": "floating"}, "axial_mode"),
    (BitParams, {"mass": 0.0}, "mass"),
    (BitParams, {"rotary_inertia": 0.0}, "rotary_inertia"),
    (BitParams, {"rock_stiffness": 0.0}, "rock_stiffness"),
    (BitParams, {"lateral": "clamped"}, "lateral"),
    (BoreholeParams, {"clearance": 0.0}, "clearance"),
    (BoreholeParams, {"wall_stiffness": 0.0}, "wall_stiffness"),
    (BoreholeParams, {"wall_friction": -0.1}, "wall_friction"),
    (BoreholeParams, {"friction_regularisation": 0.0}, "friction_regularisation"),
    (BitTorqueParams, {"a1": -1e-3}, "a1"),
    (BitTorqueParams, {"a1": math.inf}, "a1"),
    (BitTorqueParams, {"a2": -1.0}, "a2"),
    (BitTorqueParams, {"a3": -1.0}, "a3"),
    (BitTorqueParams, {"a4": -1.0}, "a4"),
    (BitTorqueParams, {"a5": -1.0}, "a5"),
    (BitTorqueParams, {"epsilon": 0.0}, "epsilon"),
    (BitTorqueParams, {"wob": 0.0}, "wob"),
    (BitTorqueParams, {"force_source": "hook"}, "force_source"),
    (DampingParams, {"translational": -1.0}, "translational"),
    (DampingParams, {"rotational": -1.0}, "rotational"),
    (NumericsParams, {"integrator": "rk4"}, "integrator"),
    (NumericsParams, {"rho_inf": 1.5}, "rho_inf"),
    (NumericsParams, {"rho_inf": -0.1}, "rho_inf"),
    (NumericsParams, {"rho_inf_lateral": 1.5}, "rho_inf_lateral"),
    (NumericsParams, {"rho_inf_lateral": float("nan")}, "rho_inf_lateral"),
    (NumericsParams, {"rtol": 0.0}, "rtol"),
    (NumericsParams, {"atol_position": 0.0}, "atol_position"),
    (NumericsParams, {"atol_rotation": -1.0}, "atol_rotation"),
    (NumericsParams, {"dt_min": 0.0}, "dt_min"),
    (NumericsParams, {"dt_initial": 1e-8}, "dt_initial"),
    (NumericsParams, {"dt_initial": 0.1}, "dt_initial"),
    (NumericsParams, {"dt_max": 0.0}, "dt_max"),
    (NumericsParams, {"explicit_dt": 0.0}, "explicit_dt"),
    (NumericsParams, {"max_newton_iterations": 0}, "max_newton_iterations"),
    (NumericsParams, {"newton_tol": 0.0}, "newton_tol"),
    (NumericsParams, {"t_end": 0.0}, "t_end"),
    (NumericsParams, {"t_end": 10.05}, "t_end"),
    (NumericsParams, {"output_dt": 0.0}, "output_dt"),
    (NumericsParams, {"output_dt": 200.0}, "output_dt"),
    (NumericsParams, {"monitor_depths": [-1.0]}, "monitor_depths"),
    (NumericsParams, {"monitor_depths": 5.0}, "monitor_depths"),
    (NumericsParams, {"imperfection_amplitude": -1e-3}, "imperfection_amplitude"),
    (NumericsParams, {"imperfection_seed": -1}, "imperfection_seed"),
    (AnalysisParams, {"stick_threshold": 0.0}, "stick_threshold"),
    (AnalysisParams, {"analysis_start": -1.0}, "analysis_start"),
]


@pytest.mark.parametrize(
    ("cls", "kwargs", "name"), INVALID, ids=[f"{c.__name__}-{n}" for c, _, n in INVALID]
)
def test_validation_names_field_and_value(cls, kwargs, name):
    with pytest.raises(ValueError) as info:
        cls(**kwargs)
    assert str(info.value).startswith(f"{cls.__name__}.{name}={kwargs[name]!r} ")


def test_r_int_message_is_explicit():
    with pytest.raises(ValueError) as info:
        StringParams(r_int=0.07)
    assert str(info.value) == (
        "StringParams.r_int=0.07 must be smaller than r_ext=0.0635 "
        "(the section is hollow: 0 <= r_int < r_ext)"
    )


CROSS_INVALID = [
    ({"numerics": NumericsParams(monitor_depths=(100.0, 3500.0))}, "monitor_depths"),
    ({"numerics": NumericsParams(imperfection_amplitude=0.02)}, "imperfection_amplitude"),
    ({"borehole": BoreholeParams(clearance=1e-3)}, "imperfection_amplitude"),
    ({"numerics": NumericsParams(t_end=10.0)}, "analysis_start"),
    ({"string": {"length": 1.0}}, "string"),
]


@pytest.mark.parametrize(("kwargs", "name"), CROSS_INVALID)
def test_cross_section_checks(kwargs, name):
    with pytest.raises(ValueError, match=name):
        DrillStringParams(**kwargs)


def test_frozen():
    p = paper_parameters()
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.string.length = 10.0  # type: ignore[misc]
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.bit_torque = BitTorqueParams()  # type: ignore[misc]


def test_keyword_only():
    with pytest.raises(TypeError):
        StringParams(150)  # type: ignore[misc]


def test_with_a1_and_replace():
    p = paper_parameters()
    q = p.with_a1(5e-3)
    assert q.bit_torque.a1 == 5e-3
    assert p.bit_torque.a1 == 3.429e-3
    assert dataclasses.replace(q.bit_torque, a1=p.bit_torque.a1) == p.bit_torque
    assert q.string == p.string
    with pytest.raises(ValueError, match="a1"):
        p.with_a1(-1.0)
    r = p.replace(numerics={"t_end": 10.0, "output_dt": 0.5}, analysis={"analysis_start": 1.0})
    assert r.numerics.t_end == 10.0
    assert r.numerics.output_times.shape == (21,)
    assert r.replace(damping=DampingParams(translational=0.0)).damping.translational == 0.0
    with pytest.raises(ValueError, match="unknown section 'stringg'"):
        p.replace(stringg={})


def test_output_times():
    times = NumericsParams().output_times
    assert times.shape == (1001,)
    assert times[0] == 0.0
    assert times[-1] == 100.0
    assert times[1] == 0.1
    assert times[3] == 0.3  # rounded, not 0.30000000000000004
    np.testing.assert_allclose(np.diff(times), 0.1, rtol=1e-10)
    assert NumericsParams(t_end=1.0, output_dt=1.0).output_times.tolist() == [0.0, 1.0]


def test_toml_round_trip(tmp_path):
    p = paper_parameters().replace(
        top_drive={"axial_mode": "hook_load"},
        numerics={"monitor_depths": (10.0, 2999.5), "imperfection_seed": 7},
        bit_torque={"a1": 0.001 + 0.002},  # not exactly 0.003: repr must round-trip
    )
    assert from_toml_string(to_toml_string(p)) == p
    path = tmp_path / "p.toml"
    save_toml(p, path)
    assert load_toml(path) == p
    assert params_hash(load_toml(path)) == params_hash(p)


def test_partial_toml_fills_defaults():
    text = '[bit_torque]\na1 = 0.005\n\n[numerics]\nt_end = 50\nintegrator = "explicit"\n'
    p = from_toml_string(text)
    assert p == DrillStringParams().replace(
        bit_torque={"a1": 0.005}, numerics={"t_end": 50.0, "integrator": "explicit"}
    )
    assert type(p.numerics.t_end) is float
    assert from_toml_string("") == DrillStringParams()


def test_unknown_key_rejected():
    with pytest.raises(ValueError, match=r"unknown key 'lenght' in \[string\].*length"):
        from_toml_string("[string]\nlenght = 1.0\n")


def test_unknown_section_rejected():
    with pytest.raises(ValueError, match=r"unknown parameter section \[mud\].*damping"):
        from_toml_string("[mud]\nviscosity = 1.0\n")


def test_invalid_value_in_toml_rejected():
    with pytest.raises(ValueError, match=r"BitTorqueParams\.a1=-1\.0"):
        from_toml_string("[bit_torque]\na1 = -1.0\n")
    with pytest.raises(ValueError, match="invalid TOML"):
        from_toml_string("[string\n")


def test_hash_stable_and_sensitive():
    p = paper_parameters()
    h = params_hash(p)
    assert len(h) == 64
    assert h == params_hash(paper_parameters())
    assert h != params_hash(p.with_a1(np.nextafter(p.bit_torque.a1, 1.0)))
    assert h != params_hash(p.replace(bit={"lateral": "free"}))
    assert h != params_hash(p.replace(numerics={"imperfection_seed": 1}))


positive_floats = st.floats(min_value=1e-300, max_value=1e300, allow_nan=False)


@settings(max_examples=50, deadline=None)
@given(
    a1=st.floats(min_value=0.0, max_value=1e10, allow_nan=False),
    wob=positive_floats,
    damping=st.floats(min_value=0.0, max_value=1e300, allow_nan=False),
    clearance=st.floats(min_value=1.0e-3 * (1 + 1e-12), max_value=1e3),
    depth=st.floats(min_value=0.0, max_value=3000.0),
)
def test_toml_round_trip_property(a1, wob, damping, clearance, depth):
    # every finite value must round-trip, plausible for a drill string or not
    with allow_implausible():
        p = paper_parameters().replace(
            bit_torque={"a1": a1, "wob": wob},
            damping={"rotational": damping},
            borehole={"clearance": clearance},
            numerics={"monitor_depths": (depth,)},
        )
        q = from_toml_string(to_toml_string(p))
    assert q == p
    assert params_hash(q) == params_hash(p)
