"""The deviated-well study on the shipped J-well database (issue 21, section 4).

- the package's space, parameters and law are the database's (one copy, read by the
  pipeline that built it and by the report);
- the study's map, safe edge and Sobol indices, with every figure keeping the figure rules;
- the map and `uqdrill propagate` at a setpoint give one probability (one answer);
- the shipped direct Monte Carlo check: the map's P(sustained stick-slip) against i.i.d.
  direct runs at three setpoints, within two combined standard errors.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from _figure_rules import problems_of, record_figures

from uqdrill._data import data_dir
from uqdrill.params import params_hash
from uqdrill.studies import deviated_well as dw
from uqdrill.sweep import SweepDatabase

DB = data_dir() / dw.JWELL_DATABASE
VALIDATION = data_dir() / "jwell_validation.json"
RPM = 2 * math.pi / 60
LAW_ARGS = [
    "--law",
    "a1=lognormal:mean=3.429mm/s,std=0.8915mm/s",
    "--law",
    "wall_friction=uniform:lo=0.15,hi=0.35",
    "--law",
    "tangent_inclination=uniform:lo=30deg,hi=70deg",
]

pytestmark = pytest.mark.skipif(not DB.exists(), reason="no shipped J-well database")


@pytest.fixture(scope="module")
def db() -> SweepDatabase:
    return SweepDatabase(DB)


def test_the_package_defines_the_database_it_ships(db):
    space = dw.jwell_space()
    assert db.space.names == space.names
    for name in space.names:
        a, b = db.space.axis(name), space.axis(name)
        assert (a.lo, a.hi, a.scale, a.role, a.path) == (b.lo, b.hi, b.scale, b.role, b.path)
    assert params_hash(db.params) == params_hash(dw.jwell_parameters())
    assert db.params.well.shape == "J"
    law = dw.jwell_law()
    assert law.names == ("a1", "wall_friction", "tangent_inclination")
    assert len(db.failed) == 0


def test_the_shipped_map_prefit_is_the_databases(db):
    """`data/jwell_sweep.h5.map.json` (`pipelines/jwell.py prefit`): a first map conditions on
    its kernels instead of fitting them."""
    import uqdrill._cache as cache
    from uqdrill.maps._models import _fingerprint, _hyper_file, _read_hyper

    path = _hyper_file(db, True)
    assert path is not None and path.name == "jwell_sweep.h5.map.json"
    assert _read_hyper(path, _fingerprint(db, 0.1), cache.database_identity(db)) is not None


@pytest.mark.slow
def test_the_study_draws_its_map_and_indices_by_the_rules(db, tmp_path):
    with record_figures() as saved:
        res = dw.main(tmp_path, db, small=True)
    assert res["available"]
    assert {p.name for p, _ in saved} >= {"jwell_map.png", "jwell_sobol.png"}
    assert problems_of(saved) == {}
    assert 0.0 <= res["share_p_sustained_le_risk"] <= 1.0
    for row in res["sobol"]:
        for nm in ("a1", "wall_friction", "tangent_inclination"):
            first, total = row["first"][nm], row["total"][nm]
            err = row["first_error"][nm] + row["total_error"][nm]
            assert -0.05 - 3 * err <= first <= total + 3 * err <= 1.05 + 3 * err
    assert (tmp_path / "jwell_safe_wob.csv").is_file()
    assert json.loads((tmp_path / "jwell_map.json").read_text())["n_samples"] == len(db)


@pytest.mark.slow
def test_the_map_and_the_command_line_give_one_probability(db, capsys):
    from uqdrill.cli import main as cli
    from uqdrill.maps import stability_map

    at = {"wob": 100e3, "omega_target": 100 * RPM}
    m = stability_map(
        db, dw.jwell_law(), grid={"wob": [at["wob"]], "omega_target": [at["omega_target"]]},
        n_nodes=dw.N_NODES,
    )  # fmt: skip
    argv = ["propagate", "--db", str(DB), *LAW_ARGS, "--at", "wob=100kN", "--at", "rpm=100rpm"]
    argv += ["--qoi", "sustained_stick_slip", "--nodes", str(dw.N_NODES), "--json", "--quiet"]
    assert cli(argv) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["info"]["probability"] == pytest.approx(float(m.p_sustained[0, 0]), abs=1e-12)
    assert out["info"]["probability_error"] == pytest.approx(
        float(m.p_sustained_error[0, 0]), abs=1e-12
    )


@pytest.mark.skipif(not VALIDATION.exists(), reason="no shipped direct runs")
def test_the_map_agrees_with_direct_monte_carlo_runs(db):
    data = json.loads(VALIDATION.read_text())
    rows = data["validation"]["rows"]
    assert data["validation"]["n_samples"] == len(db)  # made on the shipped database
    assert len(rows) >= 3
    for r in rows:
        assert r["n_runs"] >= 50 and r["n_failed"] == 0
        combined = math.hypot(r["map_error"], r["direct_bootstrap_se"])
        assert abs(r["map"] - r["direct"]) <= 2.0 * combined + 1e-12, r
        flags = [x["sustained_stick_slip"] for p in data["points"] for x in p["runs"]
                 if p["wob_kN"] == r["wob_kN"] and p["rpm"] == r["rpm"]]  # fmt: skip
        assert np.mean(flags) == pytest.approx(r["direct"])
