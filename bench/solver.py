"""Benchmark of the solver on the paper case: 150 elements, 100 s simulated, output every 0.1 s.

Prints one JSON object: the median wall time over repeated runs of the default settings with
the cost counters, and a convergence check (the same run with 4x tighter tolerances and a 4x
smaller largest step): the largest bit-speed difference in rpm.

Usage: ``python bench/solver.py [--repeat 3] [--a1 A1] [--t-end 100]``
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics

import numpy as np

from uqdrill import __version__
from uqdrill.params import paper_parameters
from uqdrill.simulation import build_info, simulate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--a1", type=float, default=None, help="default: the paper's 3.429e-3")
    parser.add_argument("--t-end", type=float, default=100.0)
    args = parser.parse_args()

    params = paper_parameters()
    runs = [simulate(params, a1=args.a1, t_end=args.t_end) for _ in range(args.repeat)]
    base = runs[0]
    num = params.numerics
    tight = params.replace(
        numerics={
            "rtol": num.rtol / 4,
            "atol_position": num.atol_position / 4,
            "atol_rotation": num.atol_rotation / 4,
            "dt_max": num.dt_max / 4,
            "dt_initial": min(num.dt_initial, num.dt_max / 4),
        }
    )
    ref = simulate(tight, a1=args.a1, t_end=args.t_end)
    diff = float(np.max(np.abs(base.rpm("bit_speed") - ref.rpm("bit_speed"))))
    result = {
        "benchmark": "solver_paper_case",
        "uqdrill_version": __version__,
        "build": build_info(),
        "machine": {"cpus": os.cpu_count(), "python": platform.python_version()},
        "n_elements": params.string.n_elements,
        "t_end_s": args.t_end,
        "a1": base.a1,
        "repeat": args.repeat,
        "wall_time_s_median": statistics.median(r.wall_time for r in runs),
        "wall_time_s_all": [round(r.wall_time, 4) for r in runs],
        "wall_per_simulated_second": statistics.median(r.wall_time for r in runs) / args.t_end,
        "steps": base.n_steps,
        "rejected_steps": base.n_rejected,
        "newton_iterations": base.n_newton,
        "jacobians": base.n_jacobian,
        "residual_evaluations": base.n_residual,
        "convergence": {
            "reference": "rtol, atol /4 and dt_max /4",
            "reference_wall_time_s": ref.wall_time,
            "reference_steps": ref.n_steps,
            "max_bit_speed_difference_rpm": diff,
        },
        "target": {"wall_time_s": 5.0, "stretch_wall_time_s": 2.0, "converged_rpm": 1.0},
        "meets_target": statistics.median(r.wall_time for r in runs) <= 5.0 and diff <= 1.0,
    }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
