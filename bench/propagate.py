"""Benchmark: wall time of ``uqdrill.uq.propagate`` per method and QoI (JSON on stdout).

By default the shipped database ``data/paper_sweep.h5`` is used (opened once, as a user
would; the time counts the QoI extraction from the loaded arrays and the fit of a one-axis
method, with its error estimate, a second fit on every other sample); ``--synthetic`` uses a
synthetic sweep of ``--points`` points with 1001 time steps instead. Each (method, QoI) pair is
timed ``--repeat`` times and the median is reported; the regime-split surrogates (``gp``,
``pce``) are fitted once per database and QoI and cached, so their median is the warm time and
``cold_s`` the first call's. Target: <= 1 s each.

    python bench/propagate.py [--db data/paper_sweep.h5 | --synthetic] [--repeat 5]
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time

import numpy as np
from _provenance import emit  # bench/, the script's folder

from uqdrill.sweep import SweepDatabase
from uqdrill.uq import (
    PAPER_MEAN,
    PAPER_VARIANCE,
    SyntheticSweep,
    lognormal_from_moments,
    propagate,
)

QOIS = ("bit_speed", "stick_duration", "ssi")
METHODS = ("reweight", "interpolate", "pce_piecewise", "gp", "pce")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--db", default="data/paper_sweep.h5")
    parser.add_argument("--synthetic", action="store_true", help="use a synthetic sweep")
    parser.add_argument("--points", type=int, default=250, help="synthetic sweep size")
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    dist = lognormal_from_moments(PAPER_MEAN, PAPER_VARIANCE)
    if args.synthetic:
        db = SyntheticSweep(np.linspace(1.0e-3, 9.0e-3, args.points))
        source = f"synthetic, {args.points} points"
    else:
        db = SweepDatabase(args.db)
        source = args.db
    db.channel("bit_speed")  # load the stored channel once, as a user's session would
    seeds = {"surrogate random_state": 0, "quadrature seed": 0}
    results = {}
    for qoi in QOIS:
        for method in METHODS:
            if method == "pce" and qoi != "ssi":
                continue  # the regressor choice matters only for scalars
            times = []
            for _ in range(args.repeat + (method in ("gp", "pce"))):
                start = time.perf_counter()
                propagate(db, dist, qoi, method, truncate=True)
                times.append(time.perf_counter() - start)
            cold = times.pop(0) if method in ("gp", "pce") else None
            results[f"{method}/{qoi}"] = {
                "median_s": statistics.median(times),
                "max_s": max(times),
                "cold_s": cold,
                "meets_1s": statistics.median(times) <= 1.0,
            }
    emit(
        {
            "benchmark": "propagate",
            "database": source,
            "sweep_points": int(np.asarray(db.a1).size),
            "time_steps": int(db.t.size),
            "repeat": args.repeat,
            "python": platform.python_version(),
            "results": results,
        },
        seeds=seeds,
    )


if __name__ == "__main__":
    main()
