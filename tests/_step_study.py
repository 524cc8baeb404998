"""The committed step study (``data/step_study.json``), read by its audit and by the live test
that re-simulates one of its entries."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from uqdrill.params import NumericsParams

STUDY = Path(__file__).resolve().parents[1] / "data" / "step_study.json"
NUMERICS_KEYS = ("dt_max", "rho_inf", "rho_inf_lateral", "newton_tol")


def load_study() -> dict[str, Any]:
    return dict(json.loads(STUDY.read_text()))


def defaults_entry(by_numerics: dict[str, Any]) -> dict[str, Any]:
    """The study's entry at the default numerics (exactly one)."""
    defaults = NumericsParams()
    want = {k: getattr(defaults, k) for k in NUMERICS_KEYS}
    hits = [e for e in by_numerics.values() if e["numerics"] == want]
    assert len(hits) == 1, f"the study has no entry for the default numerics {want}"
    return dict(hits[0])
