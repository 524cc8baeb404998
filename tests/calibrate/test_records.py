"""Surface records: units from the header, resampling, and clear refusals of bad records."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uqdrill.calibrate import (
    RecordError,
    SurfaceRecord,
    parse_noise,
    read_statistics_json,
    record_statistics,
)
from uqdrill.calibrate._record import read_record_csv

RPM = 2.0 * math.pi / 60.0


def _write(path, header, rows):
    path.write_text(header + "\n" + "\n".join(",".join(str(v) for v in r) for r in rows) + "\n")
    return path


def _rows(n=200, dt=0.5):
    t = np.arange(n) * dt
    return [(ti, 100.0 + 5.0 * math.sin(2 * math.pi * ti / 8.0), 4.5) for ti in t]


def test_units_from_the_header_are_converted_to_si(tmp_path):
    p = _write(tmp_path / "r.csv", "time [min],top_speed [rpm],top_torque [kN m]", _rows())
    rec = read_record_csv(p)
    assert rec.dt == pytest.approx(30.0)  # 0.5 min
    assert rec.top_torque == pytest.approx(4500.0)
    s = record_statistics(rec)
    assert s.values["speed_mean"] == pytest.approx(100.0 * RPM, rel=5e-3)  # 12.5 cycles
    assert s.values["period"] == pytest.approx(8.0 * 60.0, rel=1e-3)


def test_units_given_by_the_caller_fill_or_override_the_header(tmp_path):
    p = _write(tmp_path / "r.csv", "time [s],top_speed,top_torque [N m]", _rows())
    with pytest.raises(RecordError, match="'top_speed' has no unit"):
        read_record_csv(p)
    rec = read_record_csv(p, units={"top_speed": "rpm", "top_torque": "kN*m"})
    assert rec.top_torque[0] == pytest.approx(4500.0)


def test_unequal_sampling_is_resampled_onto_a_regular_grid():
    rng = np.random.default_rng(0)
    t = np.sort(rng.uniform(0.0, 60.0, 700))
    speed = 10.0 + np.sin(2 * np.pi * t / 5.0)
    rec = SurfaceRecord.from_arrays(t, speed, np.full(t.size, 3.0e3), dt=0.1)
    assert np.allclose(np.diff(rec.t), 0.1)
    assert record_statistics(rec).values["period"] == pytest.approx(5.0, rel=0.02)


@pytest.mark.parametrize(
    ("header", "rows", "message"),
    [
        (
            "time [s],top_speed [rpm]",
            [(i, 1.0) for i in range(100)],
            r"missing column\(s\) \['top_torque'\]",
        ),
        ("time [s],top_speed [rpm],top_torque [kg]", _rows(), "not a unit of torque"),
        ("time [s],top_speed [rpm],top_torque [blorps]", _rows(), "unknown unit"),
        ("time [s],top_speed [rpm],top_torque [kN m]", [*_rows(100), (50.5, "nan", 4.5)], "NaN"),
        (
            "time [s],top_speed [rpm],top_torque [kN m]",
            [*_rows(100), (50.5, "", 4.5)],
            "empty or NaN",
        ),
        ("time [s],top_speed [rpm],top_torque [kN m]", _rows(10), "at least 32 are needed"),
        (
            "time [s],top_speed [rpm],top_torque [kN m]",
            [*_rows(100), (50.5, "fast", 1)],
            "not a number",
        ),
        ("time [s],top_speed [rpm],top_torque [kN m]", [*_rows(100), (500.0, 100, 4.5)], "gap of"),
    ],
)
def test_malformed_records_get_clear_errors(tmp_path, header, rows, message):
    p = _write(tmp_path / "bad.csv", header, rows)
    with pytest.raises(RecordError, match=message):
        read_record_csv(p)


def test_repeated_times_and_a_window_too_small_are_refused():
    t = np.arange(100.0)
    with pytest.raises(RecordError, match="repeated time stamps"):
        SurfaceRecord.from_arrays(np.r_[t, 5.0], np.ones(101), np.ones(101))
    rec = SurfaceRecord.from_arrays(t, np.ones(100), np.ones(100))
    with pytest.raises(RecordError, match="window"):
        rec.window(10.0, 20.0)


def test_statistics_json_reads_quantities_and_refuses_unknown_names(tmp_path):
    p = tmp_path / "s.json"
    p.write_text(
        '{"statistics": {"torque_mean": "5.2 kN m", '
        '"speed_std": {"value": "3 rpm", "sd": 0.01}}, "stick_slip": true}'
    )
    s = read_statistics_json(p)
    assert s.values["torque_mean"] == pytest.approx(5200.0)
    assert s.values["speed_std"] == pytest.approx(3 * RPM)
    assert s.record_sd["speed_std"] == 0.01 and s.stick_slip is True
    p.write_text('{"statistics": {"torque_max": 1.0}}')
    with pytest.raises(RecordError, match="unknown statistic 'torque_max'"):
        read_statistics_json(p)
    p.write_text('{"statistics": {"torque_mean": "5 rpm"}}')
    with pytest.raises(RecordError, match="quantity in N\\*m"):
        read_statistics_json(p)


def test_noise_texts():
    noise = parse_noise(["torque=3%+100 N m", "white_speed=0.6 rpm", "period=1 s"])
    assert noise.relative["torque_mean"] == noise.relative["torque_std"] == pytest.approx(0.03)
    assert noise.absolute["torque_std"] == pytest.approx(100.0)
    assert noise.white_sd["top_speed"] == pytest.approx(0.6 * RPM)
    assert noise.absolute["period"] == 1.0
    for bad in ("torque", "bogus=3%", "torque=3 rpm", "white_bit=1"):
        with pytest.raises(ValueError, match="noise"):
            parse_noise([bad])
