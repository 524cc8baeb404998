"""The shipped pre-fits ``data/<database>.fit.json`` (``pipelines/prefit.py``) are their
databases' and the code's: content hash, sample count and every entry's code digest (hashes
only, no refit). When this fails after an edit of the fitting code, rerun the pipeline."""

from __future__ import annotations

import json

import pytest

import uqdrill._cache as cache
from uqdrill._data import data_dir
from uqdrill.calibrate import _nd as calibrate_nd
from uqdrill.sweep import SweepDatabase
from uqdrill.uq import _prefit
from uqdrill.uq import _propagate_nd as nd

PREFITS = sorted(data_dir().glob("*.fit.json"))
#: The modules each kind of entry is keyed by, as the fitting code says.
MODULES = {
    "classifier": nd.FIT_MODULES,
    "scalar": nd.FIT_MODULES,
    "quantile": nd.FIT_MODULES,
    calibrate_nd.KIND: calibrate_nd.FIT_MODULES,
}


def test_the_envelope_database_ships_a_prefit():
    assert "envelope_sweep.h5.fit.json" in {p.name for p in PREFITS}


@pytest.mark.parametrize("path", PREFITS, ids=lambda p: p.name)
def test_a_shipped_prefit_is_its_databases_and_the_codes(path):
    data = json.loads(path.read_text())
    db = SweepDatabase(path.with_name(path.name.removesuffix(".fit.json")))
    assert data["format"] == _prefit.FORMAT
    assert data["content"] == cache.database_identity(db)
    assert data["n_samples"] == len(db)
    stale = [
        f"{e['kind']} {e['what']}"
        for e in data["fits"].values()
        if tuple(e["modules"]) != MODULES[e["kind"]]
        or e["code"] != cache.source_digest(*MODULES[e["kind"]])
    ]
    assert not stale, f"stale entries (rerun python pipelines/prefit.py): {stale}"
    for entry_id, e in data["fits"].items():
        assert _prefit.stored_kernels(db, e["kind"], e["what"], MODULES[e["kind"]]) is not None
        assert entry_id == _prefit._entry_id(e["kind"], e["what"])


def test_the_envelope_prefit_holds_what_the_cold_commands_fit():
    """``uqdrill calibrate`` from statistics and ``uqdrill advise`` on the shipped record fit the
    regime classifiers, the scalar surrogates, the pooled bit speed's and one summary
    surrogate of the calibration (both over the window [20, 100] s)."""
    data = json.loads((data_dir() / "envelope_sweep.h5.fit.json").read_text())
    kinds = {}
    for e in data["fits"].values():
        kinds.setdefault(e["kind"], []).append(e["what"])
    flags = {w["fit"][1] for w in kinds["classifier"]}
    assert flags == {"stick_slip", "sustained_stick_slip"}
    scalars = {w["fit"][0].strip("'") for w in kinds["scalar"]}
    assert scalars >= {"ssi", "rop", "peak_top_torque", "mean_bit_speed"}
    assert len(kinds["quantile"]) == 1 and "bit_speed" in kinds["quantile"][0]["fit"][0]
    (summary,) = kinds[calibrate_nd.KIND]
    assert summary["infer"] == ["a1"] and summary["window"] == [20.0, 100.0]
