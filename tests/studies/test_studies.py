"""Every study runs at a small size, writes its files, and returns sane numbers; on the synthetic
sweep, and on the shipped database when it exists. The scripts in ``studies/`` (run with runpy)
are entry points to the package's studies."""

from __future__ import annotations

import json
import math
import runpy
from pathlib import Path

import numpy as np
import pytest

from uqdrill._data import default_database_path
from uqdrill.studies import STUDIES, load_study
from uqdrill.uq import SyntheticSweep, paper_distributions
from uqdrill.uq._report import accuracy_report, write_report

SYNTHETIC_A1 = np.linspace(1.0e-3, 9.0e-3, 60)


def _databases():
    yield pytest.param(lambda: SyntheticSweep(SYNTHETIC_A1), id="synthetic")
    path = default_database_path()
    yield pytest.param(
        lambda: str(path),
        id="shipped",
        # the shipped database's run of each study is in the full suite (the fast tier runs the
        # synthetic one)
        marks=[pytest.mark.skipif(not path.exists(), reason=f"no {path} yet"), pytest.mark.slow],
    )


@pytest.fixture(scope="module")
def accuracy_json(tmp_path_factory):
    db = SyntheticSweep(SYNTHETIC_A1)
    report = accuracy_report(
        db,
        db.simulate,
        n_mc=30,
        rng=np.random.default_rng(7),
        distributions={"lognormal": paper_distributions()["lognormal"]},
    )
    return write_report(report, tmp_path_factory.mktemp("acc") / "accuracy_report.json")


def _check_outputs(out, result):
    assert result["figures"] or result.get("available") is False
    for fig in result["figures"]:
        assert (out / fig).stat().st_size > 1000
    assert list(out.glob("*.json")), "the numbers behind the figures are written"
    json.loads(next(out.glob("*.json")).read_text())


@pytest.mark.parametrize("make_db", list(_databases()))
@pytest.mark.parametrize("name", [s for s in STUDIES if s != "surrogate_accuracy"])
def test_study_runs(name, make_db, tmp_path):
    main = load_study(name)
    out = tmp_path / name
    result = main(out, make_db(), small=True)
    _check_outputs(out, result)
    assert list(out.glob("*.csv"))


def test_friction_curves_numbers(tmp_path):
    res = load_study("friction_curves")(tmp_path, small=True)
    assert res["a2_wob"] == pytest.approx(5.672e-3, rel=1e-3)
    # the Stribeck weakening disappears at a1 = a2 WOB, and the nominal curve has it
    assert res["curves"][f"{res['nominal_a1']:.4e}"]["velocity_weakening"]
    assert res["largest_a1_with_velocity_weakening"] < res["a2_wob"]
    assert 0.0 < res["a1_zero_slope_at_100rpm"] < res["a2_wob"]


def test_distribution_numbers_synthetic(tmp_path):
    res = load_study("distribution_type")(tmp_path, SyntheticSweep(SYNTHETIC_A1), small=True)
    for law in res["laws"].values():
        assert 0.0 <= law["mass_outside"] < 1e-2
        assert 0.0 <= law["p_stick_slip"] <= 1.0
        assert law["p_stick_slip"] + law["p_no_stick"] == pytest.approx(1.0, abs=0.02)
        assert any(
            m["kind"] == "atom" and m["value"] == pytest.approx(100.0) for m in law["modes_rpm"]
        ), "the synthetic steady state is an atom at 100 rpm"
    assert 0.0 <= res["max_ks"] < 0.2


@pytest.mark.slow
def test_variance_studies_synthetic(tmp_path):
    db = SyntheticSweep(SYNTHETIC_A1)
    lv = load_study("lognormal_variance")(tmp_path / "lv", db, small=True)
    assert lv["p_near_100rpm_increasing"]  # more variance -> more mass above the threshold
    sd = load_study("stick_duration")(tmp_path / "sd", db, small=True)
    p_no = [v["p_no_stick"] for v in sd["laws"].values()]
    assert all(0.0 < p < 1.0 for p in p_no)
    assert sd["ks_smallest_vs_largest_variance"] > 0.0
    for v in sd["laws"].values():
        assert math.isfinite(v["mean_stick_duration_s"])


def test_time_histories_regimes_synthetic(tmp_path):
    res = load_study("time_histories")(tmp_path, SyntheticSweep(SYNTHETIC_A1), small=True)
    # the synthetic threshold is 4e-3: stick-slip below, exactly 100 rpm above
    assert res["largest_a1_stick_slip"] < 4.0e-3
    assert res["steady_from_a1"] >= 4.0e-3
    assert res["steady_at_and_above_a2_wob"] is True


@pytest.mark.slow
def test_surrogate_accuracy(tmp_path, accuracy_json):
    main = load_study("surrogate_accuracy")
    res = main(tmp_path / "a", small=True, report_path=accuracy_json)
    _check_outputs(tmp_path / "a", res)
    assert res["available"] and "lognormal" in res["best"]
    missing = main(tmp_path / "b", small=True, report_path=tmp_path / "nope.json")
    assert missing["available"] is False and "nope.json" in missing["message"]


def test_entry_point_scripts_call_the_package_studies():
    folder = Path(__file__).parents[2] / "studies"
    scripts = sorted(p.stem for p in folder.glob("*.py"))
    assert scripts == sorted(STUDIES)
    for name in STUDIES:
        namespace = runpy.run_path(str(folder / f"{name}.py"), run_name="not_main")
        assert namespace["main"] is load_study(name)


def test_unknown_study_is_refused():
    with pytest.raises(ValueError, match="unknown study"):
        load_study("fig_11")


def _check_edge(edge, a1, inside, located_is_midpoint):
    """A regime edge: two neighbouring samples, the regime on the lower one only, the located
    value inside the bracket."""
    i = int(np.flatnonzero(a1 == edge["lower"])[0])
    assert a1[i + 1] == edge["upper"]
    assert inside[i] and not inside[i + 1]
    assert edge["lower"] <= edge["located"] <= edge["upper"]
    if located_is_midpoint:
        assert edge["located"] == pytest.approx(0.5 * (edge["lower"] + edge["upper"]))


@pytest.mark.parametrize("make_db", list(_databases()))
def test_time_histories_bracket_the_regime_edges(make_db, tmp_path):
    from uqdrill.studies import open_database
    from uqdrill.studies.time_histories import regimes

    db = open_database(make_db())
    res = load_study("time_histories")(tmp_path, db, small=True)
    reg = regimes(db, res["target_rpm"])
    a1 = reg["a1"]
    _check_edge(res["stick_slip_edge"], a1, reg["stick_slip"], True)
    sus = res["sustained_stick_slip_edge"]
    _check_edge(sus, a1, reg["sustained"], False)
    assert sus["lower"] == res["largest_a1_sustained_stick_slip"]
    # located where the lowest bit speed of the tail crosses the stick threshold
    i = int(np.flatnonzero(a1 == sus["lower"])[0])
    lo, hi = reg["tail_min_rpm"][i], reg["tail_min_rpm"][i + 1]
    frac = (sus["located"] - sus["lower"]) / (sus["upper"] - sus["lower"])
    assert lo + frac * (hi - lo) == pytest.approx(reg["stick_threshold_rpm"])
    steady = res["steady_edge"]
    assert steady["upper"] == res["steady_from_a1"] and steady["lower"] < steady["upper"]


@pytest.mark.slow
@pytest.mark.skipif(not default_database_path().exists(), reason="no shipped database")
def test_shipped_sustained_edge_is_located_not_sampled(tmp_path):
    """The paper sweep: sustained stick-slip ends at 3.2477e-3 m/s, inside [3.225e-3, 3.25e-3]."""
    res = load_study("time_histories")(tmp_path, small=True)
    sus = res["sustained_stick_slip_edge"]
    assert (sus["lower"], sus["upper"]) == pytest.approx((3.225e-3, 3.25e-3))
    assert sus["located"] == pytest.approx(3.2477e-3, abs=1e-7)
