"""The stability map's surrogates in the cache of fitted surrogates (`uqdrill._cache`)."""

from __future__ import annotations

import numpy as np
import pytest
from _map_standin import SPACE, StandInMap
from tolerances import CACHED_VS_FRESH_RTOL

from uqdrill import _cache
from uqdrill.space import qmc


@pytest.mark.slow
def test_a_cached_map_is_the_freshly_fitted_map(tmp_path, monkeypatch):
    import h5py

    from uqdrill.maps import _map, stability_map
    from uqdrill.maps._models import _CACHE
    from uqdrill.uq import PAPER_MEAN, PAPER_VARIANCE, lognormal_from_moments
    from uqdrill.uq import _propagate_nd as nd

    monkeypatch.setenv("UQDRILL_CACHE", str(tmp_path / "cache"))
    path = tmp_path / "map.h5"
    with h5py.File(path, "w") as f:  # stands for the database file: its content identity
        f["samples/a1"] = np.arange(3.0)
    db = StandInMap(qmc(SPACE, 64, seed=2))
    db.path = str(path)
    law = {"a1": lognormal_from_moments(PAPER_MEAN, PAPER_VARIANCE)}
    kw = {"grid": {"wob": 8, "omega_target": 8}, "n_nodes": 8, "coarse": 4, "truncate": True}
    _CACHE.clear()
    nd._CACHE.clear()
    fresh = stability_map(db, law, hyperparameters=False, **kw)  # fitted and stored
    assert "map-models" in _cache.cache_info().by_kind
    assert not (tmp_path / "map.h5.map.json").exists()  # nothing beside the database
    _CACHE.clear()
    nd._CACHE.clear()
    monkeypatch.setattr("uqdrill.maps._models._fit_map_models", None)  # a refit would fail
    monkeypatch.setitem(_map._RESULTS, "off", True)  # the models' entry, not the map's
    cached = stability_map(db, law, hyperparameters=False, **kw)
    assert cached.fields.keys() == fresh.fields.keys()
    for name, values in fresh.fields.items():
        np.testing.assert_allclose(cached.fields[name], values, rtol=CACHED_VS_FRESH_RTOL)


def _standin_db(tmp_path, seed=2):
    import h5py

    path = tmp_path / "map.h5"
    with h5py.File(path, "w") as f:  # stands for the database file: its content identity
        f["samples/a1"] = np.arange(3.0)
    db = StandInMap(qmc(SPACE, 64, seed=seed))
    db.path = str(path)
    return db


@pytest.mark.slow
def test_a_map_result_and_its_figures_are_computed_once_per_content(tmp_path, monkeypatch):
    """A map of the same database, law, grid and settings is read back from the cache (its
    fields, window and deterministic boundary the same numbers; the figures and the netCDF the
    same bytes as drawn afresh); another law, grid or setting is computed again."""
    from uqdrill.maps import _map, plot_map, stability_map
    from uqdrill.maps._models import _CACHE
    from uqdrill.uq import PAPER_MEAN, PAPER_VARIANCE, lognormal_from_moments
    from uqdrill.uq import _propagate_nd as nd

    monkeypatch.setenv("UQDRILL_CACHE", str(tmp_path / "cache"))
    db = _standin_db(tmp_path)
    law = {"a1": lognormal_from_moments(PAPER_MEAN, PAPER_VARIANCE)}
    kw = {"grid": {"wob": 8, "omega_target": 8}, "n_nodes": 8, "coarse": 4, "truncate": True}
    _CACHE.clear()
    nd._CACHE.clear()
    fresh = stability_map(db, law, hyperparameters=False, **kw)
    assert _cache.cache_info().by_kind.get("map-result") == 1
    assert fresh._content_key is not None
    fresh_files = fresh.save(tmp_path / "fresh")
    png = plot_map(fresh, tmp_path / "fresh" / "map.png")
    wob = float(fresh.x[3])
    boundary = fresh.deterministic_boundary_at("wob", wob)
    with _cache.cache_disabled():  # the same map drawn and written without any cache
        plain = stability_map(db, law, hyperparameters=False, **kw)
        assert plain._content_key is None
        plain_files = plain.save(tmp_path / "plain")
        plain_png = plot_map(plain, tmp_path / "plain" / "map.png")
    assert png.read_bytes() == plain_png.read_bytes()
    assert fresh_files["nc"].read_bytes() == plain_files["nc"].read_bytes()
    _CACHE.clear()
    nd._CACHE.clear()
    calls = []
    real = _map.fit_map_models
    monkeypatch.setattr(_map, "fit_map_models", lambda *a, **k: calls.append(1) or real(*a, **k))
    cached = stability_map(db, law, hyperparameters=False, **kw)
    assert calls == []  # read back: no model evaluated
    assert cached._content_key == fresh._content_key
    for name, values in fresh.fields.items():
        np.testing.assert_array_equal(cached.fields[name], values)
    np.testing.assert_array_equal(cached.nominal_latent, fresh.nominal_latent)
    assert cached.info == fresh.info
    assert cached.window(0.05) == fresh.window(0.05)
    monkeypatch.setattr("uqdrill.maps._plot._map_figure", None)  # a drawing would fail
    again = plot_map(cached, tmp_path / "again.png")
    assert again.read_bytes() == png.read_bytes()
    assert cached.save(tmp_path / "again")["nc"].read_bytes() == fresh_files["nc"].read_bytes()
    assert cached.deterministic_boundary_at("wob", wob) == boundary  # evaluated on demand
    assert calls == [1]
    other = stability_map(db, law, hyperparameters=False, **{**kw, "n_nodes": 9})
    assert other._content_key != fresh._content_key
    assert _cache.cache_info().by_kind.get("map-result") == 2
