"""Re-simulate samples of the shipped databases with the current solver core.

Each database stores the parameters its samples were run with (including the numerics); a
sample re-simulated from them on this build must reproduce what is stored. Prints one JSON
object: for each database, the samples checked (spread over the database, stick-slip and
steady ones), and the largest bit-speed difference in rpm, against the stored curve (full
databases: every output time) or the stored quantiles of the analysis window (compact ones).

Usage: ``python bench/resimulate.py [--per-db 8] [--workers 1]``
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from _provenance import emit  # bench/, the script's folder

from uqdrill.simulation import build_info, simulate
from uqdrill.sweep import SweepDatabase

DATA = Path(__file__).resolve().parent.parent / "data"
DATABASES = ("paper_sweep.h5", "nd_sweep_adaptive.h5", "envelope_sweep.h5", "jwell_sweep.h5")
RPM = 60.0 / (2.0 * np.pi)


def _pick(db: SweepDatabase, k: int) -> list[int]:
    """k samples spread over the database, half of them stick-slipping when there are any."""
    n = len(db)
    stick = np.flatnonzero(db.derived("stick_slip"))
    steady = np.setdiff1d(np.arange(n), stick)
    take = []
    for group, m in ((stick, k // 2), (steady, k - k // 2)):
        if len(group):
            take += list(group[np.linspace(0, len(group) - 1, min(m, len(group))).astype(int)])
    return sorted(set(int(i) for i in take))


def _check(name: str, k: int) -> dict:
    db = SweepDatabase(DATA / name)
    base = db.params
    space = db.space
    points = np.asarray(db.points, dtype=float)
    full = not len(db.quantile_levels)
    ref = db.channel("bit_speed") if full else db.quantiles("bit_speed")
    rows = []
    start = time.perf_counter()
    for i in _pick(db, k):
        params = space.apply(base, points[i])
        r = simulate(params)
        if full:
            diff = float(np.max(np.abs(r.channels["bit_speed"] - ref[i]))) * RPM
        else:
            t0, t1 = r.stick.window  # the window the store's quantiles are taken over
            window = (r.t >= t0) & (r.t <= t1)
            q = np.quantile(r.channels["bit_speed"][window], db.quantile_levels)
            diff = float(np.max(np.abs(q - ref[i]))) * RPM
        rows.append(
            {
                "sample": i,
                "point": {a.name: float(v) for a, v in zip(space.axes, points[i], strict=True)},
                "stick_slip": bool(r.stick.stick_slip),
                "stored_stick_slip": bool(db.derived("stick_slip")[i]),
                "max_bit_speed_difference_rpm": diff,
            }
        )
    return {
        "database": f"data/{name}",
        "store": "full (every output time)" if full else "compact (quantiles of the window)",
        "stored_dt_max_s": base.numerics.dt_max,
        "samples": rows,
        "max_bit_speed_difference_rpm": max(r["max_bit_speed_difference_rpm"] for r in rows),
        "stick_slip_flags_agree": all(r["stick_slip"] == r["stored_stick_slip"] for r in rows),
        "wall_time_s": time.perf_counter() - start,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--per-db", type=int, default=8)
    args = parser.parse_args()
    out = {
        "benchmark": "resimulate_shipped_databases",
        "build": build_info(),
        "target_rpm": 0.1,
        "databases": [_check(name, args.per_db) for name in DATABASES],
    }
    out["max_bit_speed_difference_rpm"] = max(
        d["max_bit_speed_difference_rpm"] for d in out["databases"]
    )
    out["meets_target"] = out["max_bit_speed_difference_rpm"] <= 0.1
    emit(out, seeds={})


if __name__ == "__main__":
    main()
