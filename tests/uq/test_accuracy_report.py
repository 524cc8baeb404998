"""The accuracy-report script runs end to end on the synthetic sweep."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import sweep

from uqdrill.uq import paper_distributions
from uqdrill.uq._report import accuracy_report, write_report


@pytest.mark.slow
def test_accuracy_report_synthetic(tmp_path):
    db = sweep(200)
    dists = {k: v for k, v in paper_distributions().items() if k != "uniform"}
    report = accuracy_report(
        db,
        db.simulate,
        n_mc=60,
        rng=np.random.default_rng(3),
        distributions=dists,
        qois=("bit_speed", "stick_duration"),
        command="pytest",
    )
    path = write_report(report, tmp_path / "accuracy.json")
    data = json.loads(path.read_text())
    assert data["meta"]["command"] == "pytest"
    assert set(data["results"]) == {"gamma", "lognormal"}
    entry = data["results"]["gamma"]["stick_duration"]["methods"]
    assert set(entry) == {"reweight", "interpolate", "pce", "pce_piecewise"}
    for law in data["best"].values():
        for best in law.values():
            assert best["ks"] < 3 * best["ks_noise"]  # agrees within Monte Carlo noise
