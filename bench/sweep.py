"""Sweep throughput with 1 and 2 local worker processes, as JSON.

Runs ``--n`` short real-solver simulations (paper parameters, ``--t-end`` simulated seconds,
``--n-elements`` elements) through `uqdrill.sweep.run_sweep` with a process pool of 1 and of 2
workers, ``--repeat`` times each, into fresh temporary databases (pool start-up and HDF5 writes
included: this is the sweep's throughput, not the solver's). Prints the median wall times,
simulations per hour and the 2-over-1 speed-up. Prints ``{"solver_available": false, ...}`` and
exits 0 when the compiled solver is not importable.

    python bench/sweep.py                    # the recorded figures (bench/README.md)
    python bench/sweep.py --n 2 --t-end 2    # a quick check that it runs
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import statistics
import tempfile
import time
from pathlib import Path

from _provenance import emit  # bench/, the script's folder


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=8, help="simulations per measurement")
    parser.add_argument("--t-end", type=float, default=10.0, help="simulated time per run, s")
    parser.add_argument(
        "--n-elements", type=int, default=None, help="rod elements (default: the paper's)"
    )
    parser.add_argument("--repeat", type=int, default=3, help="measurements per worker count")
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument(
        "--dt-max", type=float, default=None, help="numerics.dt_max, s (default: the default)"
    )
    args = parser.parse_args()
    try:
        from uqdrill.simulation import build_info

        build = build_info()
    except ImportError as exc:
        print(json.dumps({"solver_available": False, "reason": str(exc)}, indent=2))
        return

    import numpy as np

    from uqdrill.params import paper_parameters
    from uqdrill.sweep import run_sweep

    params = paper_parameters()
    numerics = dataclasses.replace(params.numerics, t_end=args.t_end)
    if args.dt_max is not None:
        numerics = dataclasses.replace(numerics, dt_max=args.dt_max)
    params = dataclasses.replace(
        params,
        numerics=numerics,
        analysis=dataclasses.replace(
            params.analysis, analysis_start=min(params.analysis.analysis_start, args.t_end / 2)
        ),
    )
    if args.n_elements is not None:
        params = dataclasses.replace(
            params, string=dataclasses.replace(params.string, n_elements=args.n_elements)
        )
    a1 = np.linspace(1e-3, 8e-3, args.n)
    results: dict[str, dict[str, object]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for workers in args.workers:
            times, failed = [], 0
            for k in range(args.repeat):
                path = Path(tmp) / f"w{workers}_{k}.h5"
                start = time.perf_counter()
                summary = run_sweep(
                    params, a1, path, workers=workers, executor="process", progress=False
                )
                times.append(time.perf_counter() - start)
                failed += summary.n_failed
            median = statistics.median(times)
            results[str(workers)] = {
                "median_wall_s": median,
                "wall_s": times,
                "sims_per_hour": 3600.0 * args.n / median,
                "failed": failed,
            }
    report = {
        "solver_available": True,
        "build_info": build,
        "n_sims": args.n,
        "t_end_s": args.t_end,
        "dt_max_s": numerics.dt_max,
        "n_elements": params.string.n_elements,
        "repeat": args.repeat,
        "workers": results,
    }
    if "1" in results and "2" in results:
        report["speedup_2_over_1"] = results["1"]["median_wall_s"] / results["2"]["median_wall_s"]
    emit(report, seeds={"imperfection_seed": params.numerics.imperfection_seed})


if __name__ == "__main__":
    main()
