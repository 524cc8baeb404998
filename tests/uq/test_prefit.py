"""Shipped pre-fits (`uqdrill.uq._prefit`): conditioning on the stored kernels gives the same
surrogate, bit for bit, as a fresh fit; an entry of another database or other code is not used."""

from __future__ import annotations

import shutil

import h5py
import numpy as np
import pytest
from _nd_standin import SPACE, StandInND

from uqdrill.space import qmc
from uqdrill.uq import PooledChannel, _prefit
from uqdrill.uq import _nd as ndmod
from uqdrill.uq import _propagate_nd as nd
from uqdrill.uq._plaingp import PlainGP

QOIS = ("stick_slip", "ssi", PooledChannel("bit_speed"))


def _sweep_file(path, values=(1.0, 2.0, 3.0)):
    with h5py.File(path, "w") as f:
        f.attrs["format"] = "uqdrill-sweep"
        f["samples/a1"] = np.asarray(values)
        f["t"] = np.asarray([0.0, 1.0])
    return path


def _db(path, n=32):
    db = StandInND(qmc(SPACE, n, seed=1))
    db.path = str(path)
    return db


def _gps(obj, seen=None):
    """Every `PlainGP` reachable from a surrogate, in a fixed order."""
    seen = set() if seen is None else seen
    if id(obj) in seen:
        return []
    seen.add(id(obj))
    if isinstance(obj, PlainGP):
        return [obj]
    if isinstance(obj, dict):
        items = [obj[k] for k in sorted(obj, key=repr)]
    elif isinstance(obj, list | tuple):
        items = list(obj)
    elif type(obj).__module__.startswith("uqdrill.") and hasattr(obj, "__dict__"):
        items = [vars(obj)[k] for k in sorted(vars(obj))]
    else:
        return []
    return [g for v in items for g in _gps(v, seen)]


def _same(a, b):
    ga, gb = _gps(a), _gps(b)
    assert len(ga) == len(gb) > 0
    for x, y in zip(ga, gb, strict=True):
        assert x.same_kernel(y)  # the same floats
        for name in ("X_train_", "alpha_", "L_"):
            assert np.array_equal(getattr(x, name), getattr(y, name))


@pytest.fixture
def fresh(tmp_path, monkeypatch):
    """Fits of `QOIS` recorded into ``<db>.fit.json``, the cache off."""
    monkeypatch.setenv("UQDRILL_CACHE", "off")
    db = _db(_sweep_file(tmp_path / "db.h5"))
    nd._CACHE.clear()
    with _prefit.recording() as entries:
        models = [nd.fit_surrogate(db, q) for q in QOIS]
    _prefit.write_prefit(db, entries[db.path])
    nd._CACHE.clear()
    return db, models


def test_the_stored_kernels_give_the_fresh_fit_bit_for_bit(fresh, monkeypatch):
    db, models = fresh

    def no_optimisation(*args, **kwargs):
        raise AssertionError("a kernel was optimised")

    monkeypatch.setattr(ndmod, "_gp_kernel", no_optimisation)  # the initial kernels of a fit
    monkeypatch.setattr(ndmod, "_label_kernel", no_optimisation)
    again = [nd.fit_surrogate(db, q) for q in QOIS]
    u = np.random.default_rng(0).random((200, 2))
    for a, b in zip(models, again, strict=True):
        _same(a, b)
    assert np.array_equal(models[0].latent(u)[0], again[0].latent(u)[0])
    assert models[0].cv_error_ == again[0].cv_error_
    assert np.array_equal(models[1].predict(u)[1], again[1].predict(u)[1])
    assert models[1].cv_rmse_ == again[1].cv_rmse_
    assert np.array_equal(models[2].predict(u)[0], again[2].predict(u)[0])
    assert models[2].errors(u) == again[2].errors(u)


def test_an_entry_of_other_content_or_other_code_is_not_used(fresh, tmp_path, monkeypatch):
    db, _ = fresh
    what = {"fit": ["classifier", "stick_slip", "0"]}
    assert _prefit.stored_kernels(db, "classifier", what, nd.FIT_MODULES) is not None
    assert _prefit.stored_kernels(db, "classifier", what, ("uqdrill.uq._joint",)) is None
    other = {"fit": ["classifier", "stick_slip", "1"]}  # another seed: another fit
    assert _prefit.stored_kernels(db, "classifier", other, nd.FIT_MODULES) is None
    copy = tmp_path / "copy.h5"
    shutil.copyfile(db.path, copy)
    shutil.copyfile(db.path + ".fit.json", str(copy) + ".fit.json")
    with h5py.File(copy, "r+") as f:
        f["samples/a1"][0] = 9.0  # other content beside the same pre-fit
    assert _prefit.stored_kernels(_db(copy), "classifier", what, nd.FIT_MODULES) is None
    (tmp_path / "db.h5.fit.json").write_text("{not json")
    assert _prefit.stored_kernels(db, "classifier", what, nd.FIT_MODULES) is None
    nd._CACHE.clear()
    assert nd.fit_surrogate(db, "stick_slip").cv_error_ >= 0.0  # a damaged file: a normal fit


def test_the_calibration_surrogate_conditioned_on_its_stored_kernels_is_the_same():
    from uqdrill.calibrate._nd import NdSummarySurrogate

    db = StandInND(qmc(SPACE, 32, seed=2))
    values = np.column_stack([db.derived("ssi"), db.points[:, 0] * 1e3 + db.points[:, 1] / 1e5])
    regimes = db.derived("stick_slip")
    first = NdSummarySurrogate(SPACE, infer=("a1",), fixed={"wob": 1e5})
    first.fit(db.points, values, regimes, ("ssi", "lin"))
    stored = _prefit._dec(_prefit._enc(first.fitted_kernels_))  # through exact JSON
    again = NdSummarySurrogate(SPACE, infer=("a1",), fixed={"wob": 1e5})
    again.fit(db.points, values, regimes, ("ssi", "lin"), kernels=stored)
    theta = np.linspace(1e-3, 8e-3, 101)[:, None]
    for x, y in zip(first.predict_regimes(theta), again.predict_regimes(theta), strict=True):
        assert np.array_equal(x, y)
    assert np.array_equal(first.cv_scale_, again.cv_scale_)
    assert np.array_equal(first.cv_rmse_, again.cv_rmse_, equal_nan=True)
