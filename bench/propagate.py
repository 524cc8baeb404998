"""Benchmark: wall time of ``uqdrill.uq.propagate`` per method and QoI (JSON on stdout).

A synthetic 250-point sweep with 1001 time steps (t = 0:0.1:100 s) stands in for the shipped
database; each (method, QoI) pair is timed ``--repeat`` times (QoI extraction included) and
the median is reported. Target: <= 1 s each (issue 4).

    python bench/propagate.py [--points 250] [--repeat 5]
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time

import numpy as np

from uqdrill.uq import (
    PAPER_MEAN,
    PAPER_VARIANCE,
    SyntheticSweep,
    lognormal_from_moments,
    propagate,
)

QOIS = ("bit_speed", "stick_duration", "ssi")
METHODS = ("reweight", "interpolate", "pce", "pce_piecewise", "gp")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--points", type=int, default=250)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    dist = lognormal_from_moments(PAPER_MEAN, PAPER_VARIANCE)
    db = SyntheticSweep(np.linspace(1.0e-3, 9.0e-3, args.points))
    db.channel("bit_speed")  # "load" the stored channel once, as a database reader would
    results = {}
    for qoi in QOIS:
        for method in METHODS:
            if method == "gp" and qoi != "ssi":
                continue
            opts = {"random_state": 0} if method == "gp" else {}
            times = []
            for _ in range(args.repeat):
                start = time.perf_counter()
                propagate(db, dist, qoi, method, **opts)
                times.append(time.perf_counter() - start)
            results[f"{method}/{qoi}"] = {
                "median_s": statistics.median(times),
                "max_s": max(times),
                "meets_1s": statistics.median(times) <= 1.0,
            }
    print(
        json.dumps(
            {
                "benchmark": "propagate",
                "sweep_points": args.points,
                "time_steps": int(db.t.size),
                "repeat": args.repeat,
                "python": platform.python_version(),
                "results": results,
            },
            indent=2,
        )
    )


if __name__ == "__main__":
    main()
