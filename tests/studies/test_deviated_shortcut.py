"""The pieces of the deviated-well study (uqdrill/studies/deviated_shortcut.py) against closed
forms: the law's nodes, the soft-string diagnostics, the bootstrap, the resumable JSON."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import tolerances as tol
from scipy.stats import lognorm

from uqdrill.studies import deviated_shortcut as ds


def test_law_nodes_are_the_lognormal_stratum_midpoints():
    nodes = ds.law_nodes(12)
    mean, sd = ds.A1_LAW
    s = math.sqrt(math.log(1.0 + (sd / mean) ** 2))
    law = lognorm(s=s, scale=mean * math.exp(-0.5 * s * s))
    assert law.mean() == pytest.approx(mean, rel=1e-12)
    assert law.std() == pytest.approx(sd, rel=1e-12)
    assert np.allclose(law.cdf(nodes), (np.arange(12) + 0.5) / 12, rtol=0, atol=1e-12)


@pytest.mark.parametrize("inc", [0.0, 60.0, 90.0])
def test_soft_string_diagnostics_closed_forms(inc):
    p = ds.case_parameters(inc, 0.3)
    d = ds.soft_string_diagnostics(p)
    s = p.string
    w = s.density * s.area * s.gravity
    wob = p.bit_torque.wob
    if inc == 0.0:
        # a vertical hole: no contact, the compressed bottom WOB / w long (1 m elements), and
        # Dawson-Paslay's critical load 0: all of it counts as buckled
        assert d["contact_force"] == 0.0
        assert d["compressed_length"] == pytest.approx(wob / w, abs=1.0)
        assert d["buckled_length"] == d["compressed_length"]
    else:
        # the tangent reaches the bit: compression WOB there, falling by w cos(inc) per m
        # (at 90 deg: WOB over the whole lateral); the wall torque mu r N
        assert d["wall_torque"] == pytest.approx(0.3 * s.r_ext * d["contact_force"], rel=1e-12)
        crit = 2.0 * math.sqrt(
            s.youngs_modulus * s.second_moment * w * math.sin(math.radians(inc)) / 0.01
        )
        assert d["max_compression_over_critical_inclined"] == pytest.approx(
            wob / crit, rel=tol.BUCKLING_HAND_RTOL
        )
        assert d["buckled_length_inclined"] == 0.0
        if inc == 60.0:
            assert d["compressed_length"] == pytest.approx(wob / (w * 0.5), abs=1.0)


def test_bootstrap_errors_are_the_standard_error_of_the_mean():
    rng = np.random.default_rng(0)
    values = rng.normal(size=400)
    b = ds._bootstrap(values, np.random.default_rng(1))
    assert b["mean"]["value"] == pytest.approx(values.mean())
    se = values.std(ddof=1) / math.sqrt(values.size)
    assert b["mean"]["error"] == pytest.approx(se, rel=0.1)  # 2000 resamples: ~3 % noise


def test_run_study_resumes_from_its_file(tmp_path, monkeypatch):
    """Stand-in runs (the Cosserat threshold at 3 mm/s, the shortcut's at 2.5 mm/s): the
    bracket moves up until it holds the flip, the bisection converges on it, the file holds
    every case after the run, and a second run computes nothing again."""
    calls = []

    def fake_run(params, a1):
        calls.append(a1)
        return {"a1": a1, "sustained": a1 < 3e-3, "mean_top_torque": 1.0e4 * (1 + a1),
                "mean_bit_speed_rpm": 100.0}  # fmt: skip

    def fake_law(inc, mu, *, n, t_end):
        return {"shortcut_mean_top_torque": {}, "cosserat_mean_top_torque": {}}

    def fake_shortcut(cases, *, steps, t_end, dt=0.02, redistributed=False):
        # a guess 2.5 mm/s: the Cosserat bracket (2.17, 2.88) mm/s must move up once
        return {ds.case_key(*c): {"threshold": 2.5e-3, "bracket": [2.4e-3, 2.6e-3]} for c in cases}

    monkeypatch.setattr(ds, "shortcut_thresholds", fake_shortcut)
    monkeypatch.setattr(ds, "_cosserat_run", fake_run)
    monkeypatch.setattr(ds, "law_case", fake_law)
    monkeypatch.setattr(ds, "_summarise", lambda data: {})
    out = tmp_path / "study.json"
    kw = {"inclinations": (30.0,), "frictions": (0.2,), "law_inclinations": (),
          "law_frictions": (), "t_end": 30.0, "shortcut_steps": 2, "cosserat_steps": 6,
          "log": lambda s: None}  # fmt: skip
    data = ds.run_study(out, **kw)
    c = data["thresholds"]["cosserat"]["inc30_mu0.2"]
    lo, hi = c["bracket"]
    assert c["bracket_holds_flip"] and lo < 3e-3 <= hi
    # the bracket keeps its width when it is moved, then halves (in log) at every step
    assert hi / lo == pytest.approx(ds.COSSERAT_HALF_WIDTH ** (2 / 2**6), rel=1e-12)
    assert json.loads(out.read_text())["thresholds"]["cosserat"]["inc30_mu0.2"] == c
    assert calls[:3] == pytest.approx([2.5e-3 / 1.15, 2.5e-3 * 1.15, 2.5e-3 * 1.15**3])
    n = len(calls)
    ds.run_study(out, **kw)
    assert len(calls) == n
