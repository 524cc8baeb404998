"""Audit of ``data/wall_friction_study.json`` (``pipelines/wall_friction_study.py``): the
choices of DESIGN.md "Deviated wells" against the study's runs.

- deviated (3 000 m J well, 60 deg, wall friction 0.25): at the chosen numerics (the default
  regularisation 0.01 m/s and step, the stiffness of ``wall_stiffness_for``) the torsional QoIs
  agree with the finest run (0.0025 m/s, a quarter of the step) and with ten times the
  stiffness within the WALL_FRICTION_* tolerances; they converge at second order in the
  regularisation; the penetration is the stated fraction of the clearance and the static side
  force predicts it; the stiffness refused (1e5 N/m^2) penetrates beyond the limit;
- vertical (the paper's case with wall friction 0.25): the figures DESIGN.md gives, the
  spread of the QoIs over numerics and seeds and the penetration, are the study's.

No solver run: the file and the package's cheap soft-string estimate only.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest
import tolerances as tol

from uqdrill.params import DEG_PER_30M, allow_implausible, paper_parameters, wall_stiffness_for
from uqdrill.params._soft_string import DEVIATED_PENETRATION_LIMIT, DEVIATED_PENETRATION_TARGET

STUDY = Path(__file__).resolve().parents[2] / "data" / "wall_friction_study.json"


@pytest.fixture(scope="module")
def study():
    return json.loads(STUDY.read_text())


def _runs(case, **match):
    return [r for r in case["runs"] if all(r.get(k) == v for k, v in match.items())]


def _one(case, **match):
    (r,) = [r for r in _runs(case, **match) if r.get("seed") is None]
    return r


def _deviated_params():
    with allow_implausible():
        return paper_parameters().replace(
            well={
                "shape": "J",
                "kickoff_depth": 500.0,
                "build_rate": 3.0 * DEG_PER_30M,
                "tangent_inclination": math.radians(60.0),
            },
            bit={"lateral": "free"},
            borehole={"wall_friction": 0.25},
        )


def _close(a, b):
    assert abs(a["bit_speed_rpm"] - b["bit_speed_rpm"]) <= tol.WALL_FRICTION_BIT_RPM
    assert a["ssi"] == pytest.approx(b["ssi"], rel=tol.WALL_FRICTION_SSI_RTOL)
    assert a["top_torque"] == pytest.approx(b["top_torque"], rel=tol.WALL_FRICTION_TORQUE_RTOL)


def test_the_study_ran_the_package_defaults(study):
    d = study["defaults"]
    p = paper_parameters()
    assert d["friction_regularisation"] == p.borehole.friction_regularisation
    assert d["vertical_wall_stiffness"] == p.borehole.wall_stiffness
    assert d["deviated_penetration_target"] == DEVIATED_PENETRATION_TARGET
    assert d["deviated_penetration_limit"] == DEVIATED_PENETRATION_LIMIT
    dev = study["cases"]["deviated"]
    assert dev["chosen_wall_stiffness"] == wall_stiffness_for(_deviated_params())
    for case in study["cases"].values():
        assert case["params"]["dt_max"] == p.numerics.dt_max
        assert case["params"]["rtol"] == p.numerics.rtol
        assert all(r["status"] == 0 for r in case["runs"])
    assert study["provenance"]["wall_time_total"] < 15 * 60


def test_deviated_chosen_numerics_are_converged(study):
    dev = study["cases"]["deviated"]
    k = dev["chosen_wall_stiffness"]
    chosen = _one(dev, wall_stiffness=k, friction_regularisation=0.01, step="default")
    finest = _one(dev, wall_stiffness=k, friction_regularisation=0.0025, step="quarter")
    stiffer = _one(dev, wall_stiffness=1e7, friction_regularisation=0.01, step="default")
    _close(chosen, finest)
    _close(chosen, stiffer)
    assert chosen["steps"] <= 1.01 * dev["params"]["t_end"] / dev["params"]["dt_max"]


def test_deviated_qois_converge_at_second_order_in_the_regularisation(study):
    for step, series in study["cases"]["deviated"]["regularisation_orders"].items():
        for q in ("bit_speed_rpm", "ssi"):
            assert min(series[q]["orders"]) >= tol.WALL_FRICTION_ORDER_MIN, (step, q)


def test_deviated_penetration_is_the_stated_fraction_and_the_soft_string_predicts_it(study):
    dev = study["cases"]["deviated"]
    q = dev["static_side_force"]
    clearance = dev["params"]["clearance"]
    for r in dev["runs"]:
        static = q / (r["wall_stiffness"] * clearance)
        assert r["max_penetration_fraction"] == pytest.approx(
            static, rel=tol.WALL_FRICTION_PENETRATION_RTOL
        )
    chosen = _runs(dev, wall_stiffness=dev["chosen_wall_stiffness"])
    assert max(r["max_penetration_fraction"] for r in chosen) <= DEVIATED_PENETRATION_TARGET
    refused = _runs(dev, wall_stiffness=1e5)
    assert min(r["max_penetration_fraction"] for r in refused) > DEVIATED_PENETRATION_LIMIT


def test_vertical_figures_of_the_design_notes(study):
    """DESIGN.md: with wall friction 0.25 the paper's vertical case whirls: the penetration
    exceeds the clearance at 1e5 N/m^2 and the SSI moves by more than 10 % with the numerics
    and the seed, against less than 0.5 % in the deviated well."""
    ver = study["cases"]["vertical"]
    dev = study["cases"]["deviated"]
    soft = _runs(ver, wall_stiffness=1e5)
    assert min(r["max_penetration_fraction"] for r in soft) > 1.0
    spread = max(r["ssi"] for r in ver["runs"]) - min(r["ssi"] for r in ver["runs"])
    mean = sum(r["ssi"] for r in ver["runs"]) / len(ver["runs"])
    assert spread / mean > 0.1
    converged = [r["ssi"] for r in dev["runs"] if r["friction_regularisation"] <= 0.01]
    assert (max(converged) - min(converged)) / min(converged) < 0.005
