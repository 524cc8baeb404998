"""Benchmark of the solver on the paper case: 150 elements, 100 s simulated, output every 0.1 s.

Prints one JSON object, all figures from this one run on this machine:
- ``paper_case``: median wall (and CPU) time over repeated runs of the default settings, with
  the cost counters, and its convergence: the largest bit-speed difference (rpm) to the same
  run with rtol, atol and dt_max divided by 4;
- ``stick_slip_case``: the same convergence check at a1 = 2e-3 m/s, where the string
  stick-slips (the harder case for the step control);
- ``finite_difference_matrix``: the paper case with the Newton matrix by finite differences
  (the previous solver's method) and the same numerics, and the speed-up over it;
- ``first_version_numerics``: the paper case with the first version's numerics
  (``DATABASE_NUMERICS``: dt_max 0.01 s, rho_inf 0.6, newton_tol 1e-8; time and convergence)
  and the speed-up of the defaults over them, and the field string at a1 = 4.5e-3 m/s (SSI and
  stick-slip flag) under a converged run (dt_max 0.0025 s), the first version's numerics, the
  defaults and the default steps with rho_inf 0.6 on every component (generalized-alpha's
  numerical damping at large steps); the thresholds themselves are in
  ``pipelines/step_study.py``;
- ``scaling``: wall time against the element count (50, 150, 300, 600; 100 s) and against the
  simulated time (25, 50, 100, 200 s; 150 elements), with the time per element and per
  simulated second, which is constant if the cost is linear;
- ``pyelastica``: PyElastica on the same string over a short horizon (bench/pyelastica_case.py),
  extrapolated to 100 s, and the ratio to our median (when pyelastica is installed).

Usage: ``python bench/solver.py [--repeat 5] [--t-end 100] [--no-scaling] [--pyelastica-t 0.5]``
Pinned to one core: ``taskset -c 0 python bench/solver.py``.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from typing import Any

import numpy as np
from _provenance import emit  # bench/, the script's folder
from _reference import reference_numerics, tighter

from uqdrill import __version__
from uqdrill.params import (
    DATABASE_NUMERICS,
    DrillStringParams,
    field_string_parameters,
    paper_parameters,
)
from uqdrill.simulation import SimulationResult, build_info, simulate

STICK_SLIP_A1 = 2.0e-3
FIELD_A1 = 4.5e-3


def _timed(
    params: DrillStringParams,
    *,
    a1: float | None = None,
    overrides: dict | None = None,
    t_end: float | None = None,
) -> tuple[SimulationResult, float, float]:
    """One run: its result, wall time and CPU time of the process."""
    c0, w0 = time.process_time(), time.perf_counter()
    result = simulate(params, a1=a1, t_end=t_end, core_overrides=overrides)
    return result, time.perf_counter() - w0, time.process_time() - c0


def _counters(r: SimulationResult) -> dict[str, int]:
    return {
        "steps": r.n_steps,
        "rejected_steps": r.n_rejected,
        "newton_iterations": r.n_newton,
        "newton_matrices": r.n_jacobian,
        "residual_evaluations": r.n_residual,
    }


def _convergence(
    params: DrillStringParams, base: SimulationResult, a1: float | None, t_end: float
) -> dict[str, Any]:
    ref, wall, _ = _timed(tighter(params), a1=a1, t_end=t_end)
    diff = float(np.max(np.abs(base.rpm("bit_speed") - ref.rpm("bit_speed"))))
    return {
        "reference": "rtol, atol_position, atol_rotation and dt_max divided by 4",
        "reference_wall_time_s": round(wall, 4),
        "reference_steps": ref.n_steps,
        "max_bit_speed_difference_rpm": diff,
    }


def _repeat(params: DrillStringParams, n: int, **kw: Any) -> tuple[SimulationResult, dict]:
    runs = [_timed(params, **kw) for _ in range(n)]
    walls, cpus = [w for _, w, _ in runs], [c for _, _, c in runs]
    return runs[0][0], {
        "wall_time_s_median": statistics.median(walls),
        "wall_time_s_all": [round(w, 4) for w in walls],
        "cpu_time_s_median": statistics.median(cpus),
    }


def _median_of_3(params: DrillStringParams, t_end: float) -> tuple[SimulationResult, float]:
    runs = [_timed(params, t_end=t_end) for _ in range(3)]
    return runs[0][0], statistics.median(w for _, w, _ in runs)


def _scaling(params: DrillStringParams, t_end: float) -> dict[str, Any]:
    elements = []
    for n in (50, 150, 300, 600):
        r, wall = _median_of_3(params.replace(string={"n_elements": n}), t_end)
        elements.append(
            {
                "n_elements": n,
                "t_end_s": t_end,
                "wall_time_s": wall,
                "steps": r.n_steps,
                "wall_per_element_second_us": 1e6 * wall / (n * t_end),
            }
        )
    times = []
    for te in (25.0, 50.0, 100.0, 200.0):
        r, wall = _median_of_3(params, te)
        times.append(
            {
                "n_elements": params.string.n_elements,
                "t_end_s": te,
                "wall_time_s": wall,
                "steps": r.n_steps,
                "wall_per_simulated_second_s": wall / te,
            }
        )
    return {
        "elements": elements,
        "simulated_time": times,
        "note": "medians of 3 runs; linear cost = constant time per element-second",
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--t-end", type=float, default=100.0)
    parser.add_argument("--no-scaling", action="store_true")
    parser.add_argument(
        "--pyelastica-t",
        type=float,
        default=0.5,
        help="simulated seconds of the PyElastica run (0: skip it)",
    )
    args = parser.parse_args()

    params = paper_parameters()
    te = args.t_end
    simulate(params, t_end=min(te, 25.0))  # warm-up (imports, first allocation)
    base, timing = _repeat(params, args.repeat, t_end=te)
    median = timing["wall_time_s_median"]
    paper = {
        "a1": base.a1,
        **timing,
        "wall_per_simulated_second": median / te,
        **_counters(base),
        "convergence": _convergence(params, base, None, te),
    }
    ss, ss_wall, _ = _timed(params, a1=STICK_SLIP_A1, t_end=te)
    stick = {
        "a1": STICK_SLIP_A1,
        "stick_slip": bool(ss.stick.stick_slip),
        "wall_time_s": ss_wall,
        **_counters(ss),
        "convergence": _convergence(params, ss, STICK_SLIP_A1, te),
    }
    fd_params = params
    fd, fd_timing = _repeat(fd_params, 3, overrides={"newton_matrix": 1}, t_end=te)
    fdm = {
        "numerics": "Newton matrix by finite differences (core_overrides newton_matrix = 1), "
        "the default numerics otherwise: the previous solver's method",
        **fd_timing,
        **_counters(fd),
        "speed_up_of_default": fd_timing["wall_time_s_median"] / median,
    }
    first = params.replace(numerics=DATABASE_NUMERICS)
    fv, fv_timing = _repeat(first, args.repeat, t_end=te)
    field = field_string_parameters()
    field_runs = {}
    for label, numerics in (
        ("dt_max 0.0025 s, rho_inf 0.6, newton_tol 1e-9 (reference)", reference_numerics()),
        ("first version (DATABASE_NUMERICS)", DATABASE_NUMERICS),
        ("default", {}),
        ("default steps with rho_inf 0.6 on every component",
         {"rho_inf": 0.6, "rho_inf_lateral": 0.6}),
    ):  # fmt: skip
        r, w, _ = _timed(field.replace(numerics=numerics) if numerics else field, a1=FIELD_A1)
        field_runs[label] = {
            "ssi": float(r.stick.ssi),
            "stick_slip": bool(r.stick.stick_slip),
            "wall_time_s": w,
            "steps": r.n_steps,
        }
    first_version = {
        "numerics": DATABASE_NUMERICS,
        "paper_case": {
            **fv_timing,
            **_counters(fv),
            "convergence": _convergence(first, fv, None, te),
        },
        "speed_up_of_default": fv_timing["wall_time_s_median"] / median,
        "field_string_at_a1_4.5e-3": field_runs,
    }
    result: dict[str, Any] = {
        "benchmark": "solver_paper_case",
        "uqdrill_version": __version__,
        "build": build_info(),
        "machine": {
            "cpus": os.cpu_count(),
            "python": platform.python_version(),
            "affinity": sorted(os.sched_getaffinity(0)),
        },
        "n_elements": params.string.n_elements,
        "t_end_s": te,
        "numerics": {
            k: getattr(params.numerics, k)
            for k in (
                "rtol",
                "atol_position",
                "atol_rotation",
                "dt_max",
                "rho_inf",
                "rho_inf_lateral",
                "newton_tol",
            )
        },
        "paper_case": paper,
        "stick_slip_case": stick,
        "finite_difference_matrix": fdm,
        "first_version_numerics": first_version,
    }
    if not args.no_scaling:
        result["scaling"] = _scaling(params, te)
    if args.pyelastica_t > 0:
        try:
            import importlib.util
            import sys

            here = os.path.dirname(os.path.abspath(__file__))
            spec = importlib.util.spec_from_file_location(
                "pyelastica_case", os.path.join(here, "pyelastica_case.py")
            )
            assert spec and spec.loader
            mod = importlib.util.module_from_spec(spec)
            sys.modules["pyelastica_case"] = mod
            spec.loader.exec_module(mod)
            pe = mod.run_pyelastica(params, t_sim=args.pyelastica_t)
            pe["ratio_to_uqdrill_median"] = pe["extrapolated_wall_time_100s"] / (
                median * 100.0 / te
            )
            result["pyelastica"] = pe
        except ImportError as exc:
            result["pyelastica"] = {"skipped": f"pyelastica not importable: {exc}"}
    result["target"] = {
        "wall_time_s": 0.5,
        "stretch_wall_time_s": 0.3,
        "converged_rpm": 1.0,
        "issue_22_wall_time_s": 0.2,  # "a cheaper step", at unchanged accuracy
    }
    converged = (
        paper["convergence"]["max_bit_speed_difference_rpm"] <= 1.0
        and stick["convergence"]["max_bit_speed_difference_rpm"] <= 1.0
    )
    result["meets_target_default_numerics"] = bool(median <= 0.5 and converged)
    result["meets_issue_22_target"] = bool(median <= 0.2 and converged)
    emit(result, seeds={"imperfection_seed": params.numerics.imperfection_seed})


if __name__ == "__main__":
    main()
