"""Benchmark: wall time of a one-parameter calibration from the shipped database (JSON).

Times the whole chain a user runs on a record (open the database, summary statistics of all
its samples, the regime-wise surrogate with its leave-one-out error, the grid posterior, emcee
with 32 walkers x 1500 steps) and, separately, the posterior predictive of the pooled bit
speed. The record is a twin of one database sample with the default twin noise. Target:
<= 30 s for one parameter (issue 12).

    python bench/calibrate.py [--db data/paper_sweep.h5] [--repeat 3] [--index 100]
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time

import numpy as np

from uqdrill.calibrate import TwinNoise, calibrate, predictive, twin_record
from uqdrill.sweep import SweepDatabase


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--db", default="data/paper_sweep.h5")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--index", type=int, default=100, help="database sample of the twin")
    args = parser.parse_args()
    calib, pred = [], []
    result = None
    for r in range(args.repeat):
        db0 = SweepDatabase(args.db)
        record = twin_record(db0, args.index, TwinNoise(), np.random.default_rng(r))
        start = time.perf_counter()
        db = SweepDatabase(args.db)
        result = calibrate(db, record, noise=TwinNoise().noise_model(), random_state=r)
        calib.append(time.perf_counter() - start)
        start = time.perf_counter()
        predictive(db, result)
        pred.append(time.perf_counter() - start)
    assert result is not None
    summary = result.summary()
    out = {
        "benchmark": "calibrate (1 parameter, a1)",
        "database": args.db,
        "n_samples": int(len(db.a1)),
        "true_a1": float(db.a1[args.index]),
        "posterior": summary["posterior"]["a1"],
        "diagnostics": summary["diagnostics"],
        "calibrate_s_median": statistics.median(calib),
        "calibrate_s_all": calib,
        "predictive_s_median": statistics.median(pred),
        "target_s": 30.0,
        "meets_target": statistics.median(calib) <= 30.0,
        "python": platform.python_version(),
        "machine": platform.machine(),
    }
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
