"""`uqdrill advise` end to end on the shipped envelope database, from a twin record.

The record is a 100-s run of the database's string at a1 = 2 mm/s, 100 kN, 100 rpm (sustained
stick-slip) with the twin sensor noise, start-up included; the advice must know the friction
(the 90 % interval covers the hidden a1), see the risk at the current setpoint, and advise a
setpoint that is safe by its own rule, faster, and the same from Python and the command line.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from uqdrill.advise import AdviseError, advise
from uqdrill.calibrate import SurfaceRecord, TwinNoise

sys.path.insert(0, str(Path(__file__).parents[1] / "report"))
sys.path.insert(0, str(Path(__file__).parents[1]))
from _browser import check_page, chromium  # noqa: E402
from _figure_rules import figure_problems  # noqa: E402

RPM = 2 * math.pi / 60
DATA = Path(__file__).parents[2] / "data"
ENVELOPE = DATA / "envelope_sweep.h5"
HIDDEN = {"a1": 2e-3, "wob": 100e3, "rpm": 100.0}
RISK = 0.1


@pytest.fixture(scope="module")
def record():
    from uqdrill import SweepDatabase
    from uqdrill.calibrate._twin import noisy_record
    from uqdrill.simulation import simulate

    db = SweepDatabase(ENVELOPE)
    point = np.array([HIDDEN["a1"], HIDDEN["wob"], HIDDEN["rpm"] * RPM])
    run = simulate(db.space.apply(db.params, point))
    return noisy_record(
        run.t,
        run.channels["top_torque"],
        run.channels["top_speed"],
        TwinNoise(),
        np.random.default_rng(0),
        source="twin record",
    )


@pytest.fixture(scope="module")
def advice(record):
    setpoint = {"wob": HIDDEN["wob"], "omega_target": HIDDEN["rpm"] * RPM}
    return advise(record, str(ENVELOPE), setpoint=setpoint, risk=RISK)


@pytest.mark.slow
def test_the_advice_knows_the_friction_and_the_risk_and_is_faster_and_safe(advice):
    from uqdrill.maps import WINDOW_SIGMAS

    lo, hi = advice.posterior["a1"]["ci90"]
    assert lo <= HIDDEN["a1"] <= hi
    assert "start-up" in advice.steady.describe()
    assert advice.current.p_sustained.value > 0.9  # the record sticks and slips
    assert advice.feasible
    a = advice.advised
    assert a.p_sustained.value + WINDOW_SIGMAS * a.p_sustained.error <= RISK + 0.01
    assert advice.rop_gain.value > 0 and advice.rop_gain.error > 0
    assert advice.sentence().startswith("at 100 kN / 100 rpm: P(sustained stick-slip) ")
    assert " advise " in advice.sentence()
    # one answer: the advised numbers are propagate's at that point under the same law
    from uqdrill import SweepDatabase
    from uqdrill.uq import propagate

    law = advice.map.info  # the law the map was computed under
    assert law["n_nodes"] >= 4
    rows = advice.safe_wob.rows()
    assert len(rows) == advice.map.y.size or len(rows) == advice.map.x.size
    db = SweepDatabase(ENVELOPE)
    from uqdrill.advise._advise import _posterior

    _, post_law, _ = _posterior(advice.calibration)
    p = propagate(
        db,
        post_law,
        "sustained_stick_slip",
        design_point=a.point,
        truncate=True,
        mass_tol=0.999,
    )
    assert p.info["probability"] == pytest.approx(a.p_sustained.value, abs=1e-12)


@pytest.mark.slow
def test_the_advice_writes_json_netcdf_and_a_page_that_renders(advice, tmp_path):
    import xarray as xr

    data = json.loads(advice.save(tmp_path / "a.json").read_text())
    for key in ("current", "advised", "posterior", "steady_part", "largest_safe_wob"):
        assert key in data
    assert data["error_convention"] == "one standard error"
    ds = xr.open_dataset(advice.save(tmp_path / "a.nc"), engine="h5netcdf")
    assert ds["largest_safe_wob"].attrs["units"] == "N"
    assert ds.attrs["sentence"] == advice.sentence()
    page = advice.save(tmp_path / "a.html")
    text = page.read_text()
    assert text.count("<img ") == 4 and "Largest safe WOB" in text
    assert "omega_target" not in text.replace("omega_target_rad_s", "")
    if chromium() is not None:
        check = check_page(page, tmp_path / "browser")
        assert len(check.images) == 4
        assert all(i["complete"] and i["width"] > 100 for i in check.images), check.images
        assert check.errors == []
    for name, fig in advice.figures().items():  # every axis labelled, units, no internal names
        assert figure_problems(fig) == [], name
    with pytest.raises(AdviseError, match=r"\.json, \.nc or \.html"):
        advice.save(tmp_path / "a.xyz")


@pytest.mark.slow
def test_the_command_line_gives_the_same_advice(advice, record, tmp_path, capsys):
    from uqdrill.cli import main

    csv = tmp_path / "rig.csv"
    rows = np.column_stack([record.t, record.top_speed / RPM, record.top_torque / 1e3])
    np.savetxt(csv, rows, delimiter=",", header="Time [s],RPM [rpm],TQ [kN m]", comments="")
    code = main(
        [
            "advise",
            "--db",
            str(ENVELOPE),
            "--record",
            str(csv),
            "--columns",
            "time=Time,top_speed=RPM,top_torque=TQ",
            "--wob",
            "100kN",
            "--rpm",
            "100",
            "--risk",
            "10%",
            "--out",
            str(tmp_path / "out"),
            "--json",
            "--quiet",
        ]
    )
    out = json.loads(capsys.readouterr().out)
    assert code == 0
    assert out["advised"]["wob_N"] == pytest.approx(advice.advised.wob, rel=1e-9)
    assert out["advised"]["rpm"] == pytest.approx(advice.advised.rpm, rel=1e-9)
    assert out["current"]["p_sustained"]["value"] == pytest.approx(
        advice.current.p_sustained.value, abs=1e-9
    )
    for name in ("advice.json", "advice.nc", "advice.html"):
        assert (tmp_path / "out" / name).is_file()


def _flat_record(seconds: float = 100.0) -> SurfaceRecord:
    t = np.arange(0.0, seconds, 0.1)
    speed = 100 * RPM * (1 + 0.01 * np.sin(t))
    return SurfaceRecord.from_arrays(t, speed, np.full(t.size, 3e3))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"risk": 0.0, "setpoint": {"wob": 1e5}}, "strictly between 0 and 1"),
        ({"risk": 1.5, "setpoint": {"wob": 1e5}}, "strictly between 0 and 1"),
        ({"setpoint": {"wob": 2e5}}, "outside the database's range"),
        ({"setpoint": {"wob": 1e5, "rpm": 300}}, "outside the database's range"),
        ({}, "does not say its weight on bit"),
    ],
)
def test_bad_inputs_end_in_a_sentence_before_any_work(kwargs, match):
    with pytest.raises(AdviseError, match=match):
        advise(_flat_record(), str(ENVELOPE), **kwargs)


def test_a_record_without_a_steady_part_is_refused():
    t = np.arange(0.0, 40.0, 0.1)
    speed = np.where(t < 3.0, 0.0, 100 * RPM)
    rec = SurfaceRecord.from_arrays(t, speed, np.full(t.size, 3e3))
    with pytest.raises(AdviseError, match="steady part"):
        advise(rec, str(ENVELOPE), setpoint={"wob": 1e5})


def test_the_same_record_and_settings_read_the_advice_back(record, tmp_path, monkeypatch):
    """An advice of the same record content, database and settings is read from the cache
    (`uqdrill._cache`, the user's folder here as in every test): the same numbers, the same
    page and netCDF bytes; another setting is advised again."""
    from uqdrill import _cache
    from uqdrill.advise import _advise

    if not _cache.enabled():
        pytest.skip("the cache is off")
    setpoint = {"wob": HIDDEN["wob"], "omega_target": HIDDEN["rpm"] * RPM}
    first = advise(record, str(ENVELOPE), setpoint=setpoint, risk=RISK)  # stored (or read)
    assert first.content_key is not None
    calls = []
    real = _advise._advise
    monkeypatch.setattr(_advise, "_advise", lambda *a, **k: calls.append(1) or real(*a, **k))
    again = advise(record, str(ENVELOPE), setpoint=setpoint, risk=RISK)
    assert calls == []
    a, b = first.to_dict(), again.to_dict()
    a.pop("timings_s"), b.pop("timings_s")
    assert a == b
    for suffix in (".html", ".nc"):
        fa = first.save(tmp_path / f"first{suffix}")
        fb = again.save(tmp_path / f"again{suffix}")
        assert fa.read_bytes() == fb.read_bytes()
    monkeypatch.setattr(_advise, "_ADVICE", {"off": True})
    plain = advise(record, str(ENVELOPE), setpoint=setpoint, risk=RISK)  # computed afresh
    assert calls == [1] and plain.content_key is None
    c = plain.to_dict()
    c.pop("timings_s")
    assert c == a
    assert (
        plain.save(tmp_path / "plain.html").read_bytes() == (tmp_path / "first.html").read_bytes()
    )
