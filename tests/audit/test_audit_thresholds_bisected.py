"""Data audit of ``data/thresholds_bisected.json`` (bench/bisect_thresholds.py): the bisected
a1 thresholds of sustained stick-slip are internally consistent. Reads the committed JSON only;
no solver, no surrogate."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from tolerances import THRESHOLD_BRACKET_RTOL, THRESHOLD_P_ATOL

PATH = Path(__file__).resolve().parents[2] / "data" / "thresholds_bisected.json"
RECORD = json.loads(PATH.read_text())
OK = [p for p in RECORD["points"] if p["status"] == "ok"]
#: the paper's law of a1: lognormal with mean 3.429e-3 m/s and variance 7.9474e-7 m^2/s^2
#: (uqdrill.uq.PAPER_MEAN, PAPER_VARIANCE), written out so this audit needs no heavy import
MEAN, VARIANCE = 3.429e-3, 7.9474e-7
SIGMA2 = math.log1p(VARIANCE / MEAN**2)
MU = math.log(MEAN) - 0.5 * SIGMA2


def _cdf(a1: float) -> float:
    """The moment-matched lognormal's CDF in closed form (recomputed independently of the
    chaospy law the study used)."""
    return 0.5 * math.erfc(-(math.log(a1) - MU) / math.sqrt(2.0 * SIGMA2))


def _ids(points: list[dict]) -> list[str]:
    return [f"{p['wob_kN']:g}kN-{p['rpm']:g}rpm" for p in points]


def _flags(point: dict) -> list[tuple[float, bool]]:
    return [(r["a1"], r["sustained_stick_slip"]) for r in point["runs"] if r["ok"]]


def test_at_least_eight_points_spread_over_the_envelope_include_90kN_120rpm():
    assert len(OK) >= 8
    assert (90.0, 120.0) in {(p["wob_kN"], p["rpm"]) for p in OK}
    wob = [p["wob_kN"] for p in OK]
    rpm = [p["rpm"] for p in OK]
    assert min(wob) <= 70.0 and max(wob) >= 130.0
    assert min(rpm) <= 70.0 and max(rpm) >= 150.0


def test_operating_points_are_stated_in_both_units():
    for p in RECORD["points"]:
        assert p["wob_N"] == pytest.approx(p["wob_kN"] * 1e3, rel=1e-12)
        assert p["omega_rad_s"] == pytest.approx(p["rpm"] * 2.0 * math.pi / 60.0, rel=1e-12)


@pytest.mark.parametrize("point", RECORD["points"], ids=_ids(RECORD["points"]))
def test_the_coarse_scan_is_log_spaced_over_the_box_and_its_flips_are_counted(point):
    scan = point["scan"]
    a1 = np.asarray(scan["a1"])
    assert a1.size >= 6
    ratios = a1[1:] / a1[:-1]
    assert np.allclose(ratios, ratios[0], rtol=1e-9)
    lo, hi = RECORD["database"]["a1_box_m_s"]
    assert a1[0] == pytest.approx(lo) and a1[-1] == pytest.approx(hi)
    flips = int(np.sum(np.diff(np.asarray(scan["sustained_stick_slip"], dtype=int)) != 0))
    assert flips == scan["n_flips"]
    assert point["monotone_scan"] == (flips <= 1)
    assert (point["status"] == "ok") == (flips == 1)


@pytest.mark.parametrize("point", OK, ids=_ids(OK))
def test_the_bracket_is_narrower_than_half_a_percent_and_the_threshold_its_geometric_midpoint(
    point,
):
    lo, hi = point["bracket"]
    assert 0.0 < lo < hi
    assert hi / lo - 1.0 <= THRESHOLD_BRACKET_RTOL
    assert point["threshold"] == pytest.approx(math.sqrt(lo * hi), rel=1e-12)


@pytest.mark.parametrize("point", OK, ids=_ids(OK))
def test_the_flag_flips_across_the_bracket_in_the_recorded_direction(point):
    below = point["sustained_below"]
    assert point["direction"] == ("stick-slip below" if below else "stick-slip above")
    runs = dict(_flags(point))
    lo, hi = point["bracket"]
    assert runs[lo] is below  # both ends of the bracket are runs
    assert runs[hi] is (not below)


@pytest.mark.parametrize("point", OK, ids=_ids(OK))
def test_every_run_lies_on_the_side_of_the_threshold_its_flag_says(point):
    """Monotone along every run of the point: scan, bisection and the local check about the
    threshold."""
    lo, hi = point["bracket"]
    below = point["sustained_below"]
    for a1, flag in _flags(point):
        assert not (lo < a1 < hi)
        assert flag is (below if a1 <= lo else not below)
    assert point["monotone_local"]
    assert {r["stage"] for r in point["runs"]} == {"scan", "bisect", "local"}
    assert all(r["ok"] for r in point["runs"])


@pytest.mark.parametrize("point", OK, ids=_ids(OK))
def test_the_probability_is_the_laws_cdf_or_survival_at_the_threshold(point):
    lo, hi = point["bracket"]
    cdf = [_cdf(x) for x in (lo, point["threshold"], hi)]
    if point["sustained_below"]:
        p, ends = cdf[1], sorted((cdf[0], cdf[2]))
    else:
        p, ends = 1.0 - cdf[1], sorted((1.0 - cdf[0], 1.0 - cdf[2]))
    assert "mean 3.429e-3 m/s, variance 7.9474e-7" in point["law"]
    assert point["p_sustained"] == pytest.approx(p, abs=THRESHOLD_P_ATOL)
    assert point["p_sustained_range"] == pytest.approx(ends, abs=THRESHOLD_P_ATOL)
    assert ends[0] <= point["p_sustained"] <= ends[1]


def test_the_runs_used_the_databases_own_parameters_and_reproduce_its_samples():
    db = RECORD["database"]
    assert db["params_equal_database_parameters"] and db["space_equal_envelope_space"]
    assert db["params_hash"] == db["params_hash_of_database_parameters"]
    rep = RECORD["reproduction"]
    assert rep["flags_agree"]
    assert all(
        s["ok"] and s["sustained_stick_slip"] == s["stored_sustained"] for s in rep["samples"]
    )


def test_todays_paths_are_recorded_at_every_point_with_their_commands():
    before = RECORD["paths_before"]
    points = {(p["wob_kN"], p["rpm"]) for p in OK}
    prop = {(r["wob_kN"], r["rpm"]): r for r in before["propagate"]}
    assert set(prop) == points
    for (wob, rpm), r in prop.items():
        assert r["returncode"] == 0
        assert f"--at wob={wob:g}kN --at rpm={rpm:g}rpm" in r["command"]
        assert 0.0 <= r["p_sustained"] <= 1.0 and r["p_sustained_error"] >= 0.0
    cells = {(r["wob_kN"], r["rpm"]): r for r in before["map"]["points"]}
    assert set(cells) == points
    for r in cells.values():
        for key in ("nearest_cell", "at_point"):
            assert 0.0 <= r[key]["p_sustained"] <= 1.0
