"""Wall-friction convergence study (issue 21, section 2): the friction regularisation, the
contact penalty and the step against the torsional QoIs, the penetration and the cost.

Two cases, each the paper's string and bit-torque law at its defaults, 100 s, analysis window
[20, 100] s, wall friction 0.25:

- ``deviated``: a 3 000 m J well (kick-off 500 m, 3 deg/30 m, 60 deg tangent), bit free
  laterally;
- ``vertical``: the paper's vertical case (bit pinned) with wall friction 0.25.

Each varies ``borehole.friction_regularisation`` (0.04 ... 0.0025 m/s, halving), the
``borehole.wall_stiffness`` (1e5, 1e6, 1e7 N/m^2 and, deviated, the stiffness
``uqdrill.params.wall_stiffness_for`` chooses) and the step (the default numerics and a
quarter of ``dt_max`` and ``rtol``), and the imperfection seed at the chosen values (how much
of a difference is the run's sensitivity to its start). Per run: mean bit speed (rpm), SSI,
mean top torque (N m) over the window, the largest penetration as a fraction of the clearance,
steps, rejected steps, wall time. The convergence order in the regularisation is
``log2(|Q(e) - Q(e/2)| / |Q(e/2) - Q(e/4)|)``.

    taskset -c 0 python pipelines/wall_friction_study.py --out data/wall_friction_study.json

(about 7 minutes on one core). Runs below the refusal of ``check_wall_stiffness`` (the
deviated well at 1e5 N/m^2) are made inside ``allow_implausible``: they are the evidence for
it.
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

import uqdrill
from uqdrill.params import (
    DEG_PER_30M,
    allow_implausible,
    paper_parameters,
    static_side_force,
    wall_stiffness_for,
)
from uqdrill.params._soft_string import DEVIATED_PENETRATION_LIMIT, DEVIATED_PENETRATION_TARGET
from uqdrill.simulation import simulate

FRICTION = 0.25
REGULARISATIONS = (0.04, 0.02, 0.01, 0.005, 0.0025)
STIFFNESSES = (1e5, 1e6, 1e7)
DEFAULT_REGULARISATION = 0.01  # BoreholeParams' default, kept (see DESIGN.md "Deviated wells")
SEEDS = (1, 2)
QOIS = ("bit_speed_rpm", "ssi", "top_torque")


def case(name: str) -> Any:
    p = paper_parameters()
    if name == "deviated":
        with allow_implausible():  # the default stiffness is refused here: the runs show why
            return p.replace(
                well={
                    "shape": "J",
                    "kickoff_depth": 500.0,
                    "build_rate": 3.0 * DEG_PER_30M,
                    "tangent_inclination": math.radians(60.0),
                },
                bit={"lateral": "free"},
                borehole={"wall_friction": FRICTION},
            )
    return p.replace(borehole={"wall_friction": FRICTION})


def variant(p: Any, *, k: float, reg: float, step: str, seed: int | None = None) -> Any:
    num: dict[str, Any] = {}
    if step == "quarter":
        num = {"dt_max": p.numerics.dt_max / 4.0, "rtol": p.numerics.rtol / 4.0}
    if seed is not None:
        num["imperfection_seed"] = seed
    with allow_implausible():
        return p.replace(
            borehole={"wall_stiffness": k, "friction_regularisation": reg}, numerics=num
        )


def run(name: str, p: Any, **tags: Any) -> dict[str, Any]:
    start = time.perf_counter()
    r = simulate(p)
    wall = time.perf_counter() - start
    window = r.t >= p.analysis.analysis_start
    out = {
        "case": name,
        **tags,
        "bit_speed_rpm": float(np.mean(r["bit_speed"][window]) * 30.0 / math.pi),
        "ssi": float(r.stick.ssi),
        "top_torque": float(np.mean(r["top_torque"][window])),
        "max_penetration_fraction": float(r.max_penetration / p.borehole.clearance),
        "steps": int(r.n_steps),
        "rejected": int(r.n_rejected),
        "wall_time": round(wall, 2),
        "status": int(r.status),
    }
    print(json.dumps(out), flush=True)
    return out


def orders(runs: list[dict[str, Any]], step: str) -> dict[str, Any]:
    """Per QoI: the values along the regularisation (halving), their differences and the
    observed orders log2(|d_i| / |d_i+1|)."""
    series = sorted(
        (r for r in runs if r["step"] == step and r.get("seed") is None),
        key=lambda r: -r["friction_regularisation"],
    )
    regs = [r["friction_regularisation"] for r in series]
    out: dict[str, Any] = {"friction_regularisation": regs}
    for q in QOIS:
        values = [r[q] for r in series]
        diffs = [a - b for a, b in zip(values[:-1], values[1:], strict=True)]
        ords = [
            math.log2(abs(a) / abs(b)) if a != 0.0 and b != 0.0 else None
            for a, b in zip(diffs[:-1], diffs[1:], strict=True)
        ]
        out[q] = {"values": values, "differences": diffs, "orders": ords}
    return out


def study(names: tuple[str, ...]) -> dict[str, Any]:
    result: dict[str, Any] = {"cases": {}}
    for name in names:
        base = case(name)
        chosen_k = wall_stiffness_for(base) if name == "deviated" else 1e5
        runs: list[dict[str, Any]] = []
        regs = REGULARISATIONS if name == "deviated" else REGULARISATIONS[:4]
        steps = ("default", "quarter") if name == "deviated" else ("default",)
        for step in steps:
            for reg in regs:
                p = variant(base, k=chosen_k, reg=reg, step=step)
                runs.append(
                    run(name, p, wall_stiffness=chosen_k, friction_regularisation=reg, step=step)
                )
        if name == "vertical":  # the step at the default regularisation only (runs are long)
            p = variant(base, k=chosen_k, reg=DEFAULT_REGULARISATION, step="quarter")
            runs.append(
                run(
                    name,
                    p,
                    wall_stiffness=chosen_k,
                    friction_regularisation=DEFAULT_REGULARISATION,
                    step="quarter",
                )
            )
        for k in STIFFNESSES:
            if k == chosen_k:
                continue
            for step in steps:
                p = variant(base, k=k, reg=DEFAULT_REGULARISATION, step=step)
                runs.append(
                    run(
                        name,
                        p,
                        wall_stiffness=k,
                        friction_regularisation=DEFAULT_REGULARISATION,
                        step=step,
                    )
                )
        for seed in SEEDS:
            p = variant(base, k=chosen_k, reg=DEFAULT_REGULARISATION, step="default", seed=seed)
            runs.append(
                run(
                    name,
                    p,
                    wall_stiffness=chosen_k,
                    friction_regularisation=DEFAULT_REGULARISATION,
                    step="default",
                    seed=seed,
                )
            )
        at_chosen = [r for r in runs if r["wall_stiffness"] == chosen_k]
        info: dict[str, Any] = {
            "params": {
                "well": base.well.shape,
                "bit_lateral": base.bit.lateral,
                "wall_friction": FRICTION,
                "clearance": base.borehole.clearance,
                "t_end": base.numerics.t_end,
                "analysis_start": base.analysis.analysis_start,
                "dt_max": base.numerics.dt_max,
                "rtol": base.numerics.rtol,
            },
            "static_side_force": static_side_force(base),
            "chosen_wall_stiffness": chosen_k,
            "runs": runs,
            "regularisation_orders": {s: orders(at_chosen, s) for s in steps},
        }
        seeds = [r for r in at_chosen if r.get("seed") is not None] + [
            r
            for r in at_chosen
            if r.get("seed") is None
            and r["step"] == "default"
            and r["friction_regularisation"] == DEFAULT_REGULARISATION
        ]
        info["seed_spread"] = {q: float(np.ptp([r[q] for r in seeds])) for q in QOIS}
        result["cases"][name] = info
    return result


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("data/wall_friction_study.json"))
    ap.add_argument("--cases", nargs="+", default=["deviated", "vertical"])
    args = ap.parse_args(argv)
    start = time.perf_counter()
    out = study(tuple(args.cases))
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "HEAD"], capture_output=True, text=True, check=False
        ).stdout.strip()
    except OSError:
        commit = ""
    out["defaults"] = {
        "friction_regularisation": DEFAULT_REGULARISATION,
        "deviated_wall_stiffness": "uqdrill.params.wall_stiffness_for(params)",
        "deviated_penetration_target": DEVIATED_PENETRATION_TARGET,
        "deviated_penetration_limit": DEVIATED_PENETRATION_LIMIT,
        "vertical_wall_stiffness": 1e5,
    }
    out["provenance"] = {
        "command": "python pipelines/wall_friction_study.py " + " ".join(argv or sys.argv[1:]),
        "uqdrill": uqdrill.__version__,
        "commit": commit,
        "python": platform.python_version(),
        "machine": platform.machine(),
        "wall_time_total": round(time.perf_counter() - start, 1),
    }
    args.out.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {args.out} in {out['provenance']['wall_time_total']} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
