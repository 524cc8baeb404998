"""HDF5 surface records: the same units, resampling and refusals as CSV records."""

from __future__ import annotations

import math

import h5py
import numpy as np
import pytest

from uqdrill.calibrate import RecordError, read_record
from uqdrill.calibrate._record import read_record_csv, read_record_h5

RPM = 2.0 * math.pi / 60.0


def _columns(n=200, dt=0.5):
    t = np.arange(n) * dt
    return {
        "time": (t, "s"),
        "top_speed": (100.0 + 5.0 * np.sin(2 * np.pi * t / 8.0), "rpm"),
        "top_torque": (np.full(n, 4.5), "kN m"),
    }


def _write(path, columns, **attrs):
    with h5py.File(path, "w") as f:
        for name, (values, unit) in columns.items():
            f[name] = values
            if unit is not None:
                f[name].attrs["units"] = unit
        f.attrs.update(attrs)
    return path


def test_h5_record_is_read_in_si_and_matches_the_csv_reader(tmp_path):
    cols = _columns()
    rec = read_record_h5(_write(tmp_path / "r.h5", cols, stick_slip=True))
    assert rec.top_torque == pytest.approx(4500.0)
    assert rec.top_speed[0] == pytest.approx(100.0 * RPM)
    assert rec.stick_slip is True
    csv = tmp_path / "r.csv"
    rows = np.column_stack([v for v, _ in cols.values()])
    np.savetxt(
        csv,
        rows,
        delimiter=",",
        comments="",
        fmt="%.10g",
        header="time [s],top_speed [rpm],top_torque [kN m]",
    )
    other = read_record_csv(csv)
    np.testing.assert_allclose(rec.top_speed, other.top_speed, rtol=1e-9)
    assert read_record(tmp_path / "r.h5").t.size == rec.t.size  # dispatch on the suffix


def test_h5_units_from_the_caller_and_a_stick_slip_dataset(tmp_path):
    cols = _columns()
    cols["top_torque"] = (cols["top_torque"][0], None)
    path = _write(tmp_path / "r.h5", cols)
    with pytest.raises(RecordError, match="'top_torque' has no 'units' attribute"):
        read_record_h5(path)
    rec = read_record_h5(path, units={"top_torque": "kN*m"})
    assert rec.top_torque[0] == pytest.approx(4500.0)
    with h5py.File(path, "a") as f:
        f["stick_slip"] = np.r_[np.zeros(100), np.ones(100)]
    assert read_record_h5(path, units={"top_torque": "kN*m"}).stick_slip is True


def _missing(c):
    del c["top_torque"]


def _wrong_unit(c):
    c["top_speed"] = (c["top_speed"][0], "kg")


def _nan(c):
    v = c["top_speed"][0].copy()
    v[17] = np.nan
    c["top_speed"] = (v, "rpm")


def _short(c):
    for k in c:
        c[k] = (c[k][0][:10], c[k][1])


def _two_d(c):
    c["top_torque"] = (np.ones((200, 2)), "kN m")


def _gap(c):
    t = c["time"][0].copy()
    t[150:] += 400.0
    c["time"] = (t, "s")


@pytest.mark.parametrize(
    ("spoil", "message"),
    [
        (_missing, r"missing dataset\(s\) \['top_torque'\]"),
        (_wrong_unit, "not a unit of rotational speed"),
        (_nan, "1 NaN values .the first at index 17"),
        (_short, "at least 32 are needed"),
        (_two_d, "one-dimensional"),
        (_gap, "gap of"),
    ],
)
def test_malformed_h5_records_get_clear_errors(tmp_path, spoil, message):
    cols = _columns()
    spoil(cols)
    with pytest.raises(RecordError, match=message):
        read_record_h5(_write(tmp_path / "bad.h5", cols))


def test_not_an_h5_file_and_text_datasets_are_refused(tmp_path):
    p = tmp_path / "r.h5"
    p.write_text("time,top_speed\n")
    with pytest.raises(RecordError, match="not a readable HDF5 file"):
        read_record(p)
    cols = _columns()
    path = _write(tmp_path / "t.h5", {k: v for k, v in cols.items() if k != "top_speed"})
    with h5py.File(path, "a") as f:
        f["top_speed"] = np.array([b"fast"] * 200)
        f["top_speed"].attrs["units"] = "rpm"
    with pytest.raises(RecordError, match="not numbers"):
        read_record_h5(path)
