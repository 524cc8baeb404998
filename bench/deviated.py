"""Benchmark of a deviated well beside the vertical paper case (issue 21, section 5).

Prints one JSON object, all figures from this one run on this machine (pin it to one core:
``taskset -c 0 python bench/deviated.py``):

- ``vertical``: the paper case (150 elements, 100 s, default numerics), median wall time of
  ``--repeat`` runs;
- ``jwell``: the paper's string in a 3 000 m J well (kickoff 500 m, build 3 deg/30 m, 60 deg
  tangent, wall friction 0.25, wall 2e6 N/m^2, the bit free laterally), 100 s, the same
  numerics: median wall time, cost counters, penetration as a share of the clearance, and
  its convergence: the largest bit-speed difference (rpm) to the same run with rtol, atol
  and dt_max divided by 4 (target: 1 rpm), and the surface torque's and hook load's relative
  differences;
- ``jwell_scaling``: the J well's wall time against the element count (75, 150, 300; 100 s)
  and the simulated time (25, 50, 100 s; 150 elements), per element and simulated second.

Usage: ``python bench/deviated.py [--repeat 5] [--no-scaling]``.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from typing import Any

import numpy as np
from _provenance import emit  # bench/, the script's folder
from _reference import tighter

from uqdrill.params import DEG_PER_30M, DrillStringParams, paper_parameters
from uqdrill.simulation import SimulationResult, simulate

TANGENT_DEG = 60.0
WALL_FRICTION = 0.25


def jwell_case() -> DrillStringParams:
    """The issue's case: 3 000 m J well, 60 deg tangent, wall friction 0.25."""
    return paper_parameters().replace(
        well={
            "shape": "J",
            "kickoff_depth": 500.0,
            "build_rate": 3 * DEG_PER_30M,
            "tangent_inclination": math.radians(TANGENT_DEG),
        },
        borehole={"wall_friction": WALL_FRICTION, "wall_stiffness": 2.0e6},
        bit={"lateral": "free"},
    )


def _timed(params: DrillStringParams) -> tuple[SimulationResult, float]:
    t0 = time.perf_counter()
    r = simulate(params)
    return r, time.perf_counter() - t0


def _median(params: DrillStringParams, n: int) -> tuple[SimulationResult, dict[str, Any]]:
    runs = [_timed(params) for _ in range(n)]
    walls = [w for _, w in runs]
    r = runs[0][0]
    return r, {
        "wall_time_s_median": statistics.median(walls),
        "wall_time_s_all": [round(w, 4) for w in walls],
        "steps": r.n_steps,
        "rejected_steps": r.n_rejected,
        "newton_iterations": r.n_newton,
        "newton_matrices": r.n_jacobian,
    }


def _window_mean(r: SimulationResult, name: str) -> float:
    t0, t1 = r.stick.window
    inside = (r.t >= t0) & (r.t <= t1)
    return float(np.mean(r[name][inside]))


def main(argv: list[str] | None = None) -> dict[str, Any]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--no-scaling", action="store_true")
    args = ap.parse_args(argv)
    vertical = paper_parameters()
    jwell = jwell_case()
    out: dict[str, Any] = {}
    # interleaved so that both medians see the same machine load
    vr, vstats = _median(vertical, args.repeat)
    jr, jstats = _median(jwell, args.repeat)
    out["vertical"] = {"case": "paper case, 150 elements, 100 s", **vstats}
    ref, ref_wall = _timed(tighter(jwell))
    clearance = jwell.borehole.clearance
    out["jwell"] = {
        "case": f"3000 m J well, kickoff 500 m, build 3 deg/30 m, {TANGENT_DEG:g} deg tangent, "
        f"wall friction {WALL_FRICTION:g}, wall stiffness 2e6 N/m^2, 150 elements, 100 s",
        **jstats,
        "ratio_to_vertical": jstats["wall_time_s_median"] / vstats["wall_time_s_median"],
        "max_penetration_share_of_clearance": jr.max_penetration / clearance,
        "message": jr.message,
        "stick_slip": bool(jr.stick.stick_slip),
        "mean_bit_speed_rpm": _window_mean(jr, "bit_speed") * 30 / math.pi,
        "mean_top_torque_Nm": _window_mean(jr, "top_torque"),
        "mean_hook_load_N": _window_mean(jr, "hook_load"),
        "convergence": {
            "reference": "rtol, atol_position, atol_rotation and dt_max divided by 4",
            "reference_wall_time_s": round(ref_wall, 4),
            "reference_steps": ref.n_steps,
            "max_bit_speed_difference_rpm": float(
                np.max(np.abs(jr.rpm("bit_speed") - ref.rpm("bit_speed")))
            ),
            "mean_top_torque_relative_difference": abs(
                _window_mean(jr, "top_torque") / _window_mean(ref, "top_torque") - 1
            ),
            "mean_hook_load_relative_difference": abs(
                _window_mean(jr, "hook_load") / _window_mean(ref, "hook_load") - 1
            ),
        },
    }
    if not args.no_scaling:
        rows = []
        for n in (75, 150, 300):
            r, s = _median(jwell.replace(string={"n_elements": n}), 3)
            rows.append(
                {
                    "n_elements": n,
                    "t_end_s": 100.0,
                    "wall_time_s": s["wall_time_s_median"],
                    "steps": r.n_steps,
                    "wall_per_element_second_us": 1e6 * s["wall_time_s_median"] / (n * 100.0),
                }
            )
        times = []
        for te in (25.0, 50.0, 100.0):
            p = jwell.replace(numerics={"t_end": te}, analysis={"analysis_start": te / 5})
            r, s = _median(p, 3)
            times.append(
                {
                    "n_elements": 150,
                    "t_end_s": te,
                    "wall_time_s": s["wall_time_s_median"],
                    "steps": r.n_steps,
                    "wall_per_simulated_second_s": s["wall_time_s_median"] / te,
                }
            )
        out["jwell_scaling"] = {"elements": rows, "simulated_time": times}
    return out


if __name__ == "__main__":
    emit(main(), seeds={})
