"""The converged reference numerics of the benchmarks, read from the step study's output.

`pipelines/step_study.py` defines the reference (``REFERENCE_NUMERICS``: dt_max 0.0025 s,
rho_inf 0.6 on every component, newton_tol 1e-9) and records it with every threshold it
bisects in ``data/step_study.json``; the benchmarks that compare against converged runs
(``solver.py``, ``defaults_qoi.py``) take it from there, so the reference has one source.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

STEP_STUDY = Path(__file__).resolve().parents[1] / "data" / "step_study.json"


def reference_numerics() -> dict[str, Any]:
    """The step study's reference numerics (the same for every string it bisects)."""
    strings = json.loads(STEP_STUDY.read_text())["strings"]
    found = {
        json.dumps(entry["numerics"], sort_keys=True)
        for runs in strings.values()
        for label, entry in runs.items()
        if label.startswith("reference")
    }
    if len(found) != 1:
        raise ValueError(f"{STEP_STUDY}: expected one reference numerics, found {sorted(found)}")
    return dict(json.loads(found.pop()))


def tighter(params: Any) -> Any:
    """``params`` with rtol, both atols and dt_max divided by 4: the convergence check of the
    benchmarks (`solver.py`, `deviated.py`)."""
    num = params.numerics
    return params.replace(
        numerics={
            "rtol": num.rtol / 4,
            "atol_position": num.atol_position / 4,
            "atol_rotation": num.atol_rotation / 4,
            "dt_max": num.dt_max / 4,
            "dt_initial": min(num.dt_initial, num.dt_max / 4),
        }
    )
