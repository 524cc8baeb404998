"""Plausible variants of the paper case and the field string under three numerics, as JSON.

    python bench/defaults_robustness.py > bench/results_defaults_robustness.json

Each case runs 100 s under the defaults, the first version's numerics (``DATABASE_NUMERICS``)
and the rejected candidate "dt_max 0.04 s with rho_inf 0.9 on every component" (whose lateral
modes are too little damped: a 1e7 N/m^2 wall blows it up). Per run: success or the solver's
message, wall time, SSI and the stick-slip flag. The SSI of the wall-friction cases is not a
converged figure under any of these numerics (the whirl it comes from is sensitive to every
numerical change; references at dt_max 0.0025 s with rho_inf 0.6 and 0.9 on the axial and
torsional components, 0.6 lateral, differ by 12 % on the field string), so only their success
and cost compare.
"""

from __future__ import annotations

import math
import time

from _provenance import emit  # bench/, the script's folder

from uqdrill.params import DATABASE_NUMERICS, field_string_parameters, paper_parameters
from uqdrill.simulation import SimulationError, simulate

RPM = 2 * math.pi / 60
NUMERICS = {
    "default": {},
    "first version (DATABASE_NUMERICS)": DATABASE_NUMERICS,
    "dt_max 0.04 s, rho_inf 0.9 on every component": {
        "dt_max": 0.04,
        "rho_inf": 0.9,
        "rho_inf_lateral": 0.9,
    },
}


def cases() -> dict:
    paper, field = paper_parameters(), field_string_parameters()
    return {
        "paper": paper,
        "paper, wall friction 0.3": paper.replace(borehole={"wall_friction": 0.3}),
        "paper, wall stiffness 1e7 N/m^2": paper.replace(borehole={"wall_stiffness": 1e7}),
        "paper, WOB 200 kN": paper.replace(bit_torque={"wob": 2e5}),
        "paper, 60 rpm": paper.replace(top_drive={"omega_target": 60 * RPM}),
        "paper, 180 rpm": paper.replace(top_drive={"omega_target": 180 * RPM}),
        "paper, a1 = 1e-3 m/s": paper.with_a1(1e-3),
        "paper, a1 = 7e-3 m/s": paper.with_a1(7e-3),
        "field string": field,
        "field string, wall friction 0.3": field.replace(borehole={"wall_friction": 0.3}),
        "field string, a1 = 3e-3 m/s": field.with_a1(3e-3),
        "field string, WOB 150 kN": field.replace(bit_torque={"wob": 1.5e5}),
    }


def main() -> None:
    out: dict = {"cases": {}}
    for name, params in cases().items():
        row = {}
        for label, num in NUMERICS.items():
            t0 = time.perf_counter()
            try:
                r = simulate(params.replace(numerics=num) if num else params)
                row[label] = {
                    "ok": True,
                    "wall_s": time.perf_counter() - t0,
                    "ssi": float(r.stick.ssi),
                    "stick_slip": bool(r.stick.stick_slip),
                    "steps": int(r.n_steps),
                }
            except SimulationError as exc:
                row[label] = {"ok": False, "wall_s": time.perf_counter() - t0, "message": str(exc)}
        out["cases"][name] = row
        print(name, {k: (round(v["wall_s"], 2), v["ok"]) for k, v in row.items()}, flush=True)
    emit(out, seeds={"imperfection_seed": paper_parameters().numerics.imperfection_seed}, indent=1)


if __name__ == "__main__":
    main()
