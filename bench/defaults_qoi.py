"""The paper case's quantities of interest under the default numerics against converged runs.

    python bench/defaults_qoi.py > bench/results_defaults_qoi.json

At a1 = 2e-3 m/s (stick-slip) and the nominal 3.429e-3 m/s, one 100-s run each under: a
converged reference (dt_max 0.0025 s, rho_inf 0.6, newton_tol 1e-9), the same with rho_inf 0.9
on every component,
the first version's numerics (``DATABASE_NUMERICS``) and the defaults. Over the analysis
window (from 20 s): mean bit speed, SSI, stick phases and their mean duration, the mean,
median, 90 % and 99 % quantiles and peak of the wall-contact force, and the largest radial
offset. Prints JSON with each figure's difference
from the reference. The lateral peaks are sensitive to any numerical change at contact
instants (the two references differ there too); the torsional figures are not.
"""

from __future__ import annotations

import numpy as np
from _provenance import emit  # bench/, the script's folder
from _reference import reference_numerics

from uqdrill.params import DATABASE_NUMERICS, paper_parameters
from uqdrill.simulation import simulate

REFERENCE_NUMERICS = reference_numerics()
NUMERICS = {
    "reference (dt_max 0.0025 s, rho_inf 0.6, newton_tol 1e-9)": REFERENCE_NUMERICS,
    "reference with rho_inf 0.9 on every component": dict(
        REFERENCE_NUMERICS, rho_inf=0.9, rho_inf_lateral=0.9
    ),
    "first version (DATABASE_NUMERICS)": DATABASE_NUMERICS,
    "default": {},
}


def figures(a1: float, numerics: dict) -> dict[str, float]:
    params = paper_parameters().with_a1(a1)
    r = simulate(params.replace(numerics=numerics) if numerics else params)
    m = r.t >= params.analysis.analysis_start
    d = np.asarray(r.stick.durations, dtype=float)
    wall = np.asarray(r.channels["wall_contact_force"])[m]
    return {
        "mean_bit_speed_rpm": float(r.rpm("bit_speed")[m].mean()),
        "ssi": float(r.stick.ssi),
        "stick_phases": int(d.size),
        "mean_stick_duration_s": float(d.mean()) if d.size else 0.0,
        "mean_wall_contact_force_N": float(wall.mean()),
        "median_wall_contact_force_N": float(np.quantile(wall, 0.5)),
        "q90_wall_contact_force_N": float(np.quantile(wall, 0.9)),
        "q99_wall_contact_force_N": float(np.quantile(wall, 0.99)),
        "peak_wall_contact_force_N": float(wall.max()),
        "max_radial_offset_m": float(np.max(np.asarray(r.channels["max_radial_offset"])[m])),
        "wall_time_s": float(r.wall_time),
    }


def main() -> None:
    out: dict = {"cases": {}}
    for a1 in (2.0e-3, 3.429e-3):
        runs = {name: figures(a1, num) for name, num in NUMERICS.items()}
        ref = next(iter(runs.values()))
        for fig in runs.values():
            fig["difference_from_reference"] = {
                k: fig[k] - ref[k] for k in fig if k not in ("wall_time_s", "stick_phases")
            }
        out["cases"][f"a1 = {a1:g} m/s"] = runs
    emit(out, seeds={"imperfection_seed": paper_parameters().numerics.imperfection_seed}, indent=1)


if __name__ == "__main__":
    main()
