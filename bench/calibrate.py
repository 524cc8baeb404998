"""Benchmark: wall time of a one-parameter calibration from the shipped database (JSON).

Times the whole chain a user runs on a record (open the database, summary statistics of all
its samples, the regime-wise surrogate with its leave-one-out error, the grid posterior, emcee
with 32 walkers x 1500 steps) and, separately, the posterior predictive of the pooled bit
speed. The record is a twin of one database sample with the default twin noise. Target:
<= 30 s for one parameter (issue 12).

    python bench/calibrate.py [--db data/paper_sweep.h5] [--repeat 3] [--index 100]

With ``--nd`` it times the N-D calibration on ``data/nd_sweep_adaptive.h5`` (a1 x a5 x WOB,
128 samples): the whole chain (open, statistics, the regime-split GP surrogate of the four
statistics with its K-fold error, emcee with 32 walkers x 1500 steps), for one parameter (a1,
conditioned on a5 and WOB) and for two (a1 and a5, conditioned on WOB), and separately the
posterior predictive of the pooled bit speed through ``propagate_nd``:

    python bench/calibrate.py --nd [--repeat 3] [--json bench/results_calibrate_nd.json]
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time

import numpy as np
from _provenance import emit  # bench/, the script's folder

from uqdrill.calibrate import TwinNoise, calibrate, predictive, twin_record
from uqdrill.sweep import SweepDatabase


def _seeds(repeat: int) -> dict[str, list[int]]:
    """Repeat r draws its twin record's noise and runs emcee with seed r."""
    return {"twin noise and emcee, per repeat": list(range(repeat))}


def main_nd(args: argparse.Namespace) -> dict:
    """N-D calibration times (see the module docstring)."""
    db0 = SweepDatabase(args.db)
    point = np.asarray(db0.points)[args.index]
    names = list(db0.space.names)
    cases = {
        "one parameter (a1; a5, wob fixed)": ["a1"],
        "two parameters (a1, a5; wob fixed)": ["a1", "a5"],
    }
    out: dict = {
        "benchmark": "calibrate N-D",
        "database": args.db,
        "n_samples": int(np.asarray(db0.points).shape[0]),
        "axes": names,
        "true_point": point.tolist(),
        "cases": {},
        "target_s_one_parameter": 30.0,
    }
    for label, infer in cases.items():
        fixed = {n: float(point[names.index(n)]) for n in names if n not in infer}
        calib, pred = [], []
        result = None
        for r in range(args.repeat):
            record = twin_record(db0, args.index, TwinNoise(), np.random.default_rng(r))
            start = time.perf_counter()
            db = SweepDatabase(args.db)
            result = calibrate(
                db,
                record,
                noise=TwinNoise().noise_model(),
                infer=infer,
                fixed=fixed,
                grid=False,
                random_state=r,
            )
            calib.append(time.perf_counter() - start)
            if r == 0:
                start = time.perf_counter()
                predictive(db, result)
                pred.append(time.perf_counter() - start)
        assert result is not None
        summary = result.summary()
        out["cases"][label] = {
            "inferred": infer,
            "conditioned_on": fixed,
            "posterior": {n: summary["posterior"][n] for n in infer},
            "posterior_sd_over_prior_sd": summary["posterior_sd_over_prior_sd"],
            "diagnostics": summary["diagnostics"],
            "calibrate_s_median": statistics.median(calib),
            "calibrate_s_all": calib,
            "predictive_s": pred[0],
        }
    one = out["cases"]["one parameter (a1; a5, wob fixed)"]["calibrate_s_median"]
    out["meets_target"] = one <= 30.0
    out["python"] = platform.python_version()
    out["machine"] = platform.machine()
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--db", default=None)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--index", type=int, default=None, help="database sample of the twin")
    parser.add_argument("--nd", action="store_true", help="the N-D database (see above)")
    parser.add_argument("--json", help="also write the result to this file")
    args = parser.parse_args()
    if args.nd:
        args.db = args.db or "data/nd_sweep_adaptive.h5"
        args.index = 40 if args.index is None else args.index
        out = main_nd(args)
        emit(out, seeds=_seeds(args.repeat), out=args.json)
        return
    args.db = args.db or "data/paper_sweep.h5"
    args.index = 100 if args.index is None else args.index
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
    emit(out, seeds=_seeds(args.repeat), out=args.json)


if __name__ == "__main__":
    main()
