"""A deviated well: the stochastic stability map and the drivers of stick-slip risk in a J well.

From the shipped J-well database (``data/jwell_sweep.h5``, built by ``pipelines/jwell.py``: a
3 000 m J well, kickoff 500 m, build 3 deg/30 m, the tangent inclination, the wall friction and
``a1`` uncertain, WOB and top-drive speed design), under `jwell_law` (``a1`` the paper's
lognormal, wall friction uniform on 0.15-0.35, tangent inclination uniform on 30-70 deg,
independent):

- the map of P(sustained stick-slip) over WOB x top-drive speed with its error band, the risk
  contour and the largest safe WOB at each speed (`uqdrill.maps.stability_map`);
- the same map with the well's friction and inclination at their means (only ``a1``
  uncertain), to show what the well's uncertainty adds;
- Sobol indices (first order and total, SALib's Saltelli estimators on the regime classifier's
  probability, `uqdrill.uq.sobol`) of sustained stick-slip with respect to bit-rock friction
  (``a1``), wall friction and inclination at three setpoints.

Writes ``jwell_map.png``, ``jwell_sobol.png``, ``jwell_map.json``, ``jwell_safe_wob.csv`` and
``jwell_sobol.csv`` into the output folder.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from uqdrill._types import SweepReader

__all__ = [
    "AXES",
    "JWELL_DATABASE",
    "N_NODES",
    "RISK",
    "SETPOINTS",
    "jwell_law",
    "jwell_parameters",
    "jwell_space",
    "main",
]

RPM = 2.0 * math.pi / 60.0
DEG = math.pi / 180.0
#: The shipped database's file name in the data folder.
JWELL_DATABASE = "jwell_sweep.h5"
#: (name, path, lo, hi, units, scale, role) of the database's axes.
AXES = (
    ("a1", "bit_torque.a1", 4.0e-4, 1.6e-2, "m/s", "log", "uncertain"),
    ("wall_friction", "borehole.wall_friction", 0.1, 0.4, "1", "linear", "uncertain"),
    ("tangent_inclination", "well.tangent_inclination", 15 * DEG, 75 * DEG, "rad", "linear",
     "uncertain"),
    ("wob", "bit_torque.wob", 6.0e4, 1.4e5, "N", "linear", "design"),
    ("omega_target", "top_drive.omega_target", 60 * RPM, 160 * RPM, "rad/s", "linear", "design"),
)  # fmt: skip
#: Quadrature nodes of the three-input law in the maps (the map's default, 32, resolves a
#: probability only to 1/32 over three inputs).
N_NODES = 256
#: Risk of the map's contour and safe edge.
RISK = 0.1
#: Setpoints (WOB in kN, speed in rpm) of the sensitivity indices.
SETPOINTS = ((80.0, 80.0), (100.0, 100.0), (120.0, 140.0))
#: The law's ranges (wall friction, inclination in degrees).
WALL_FRICTION_RANGE = (0.15, 0.35)
INCLINATION_RANGE_DEG = (30.0, 70.0)
_DISPLAY = {
    "a1": "bit-rock friction a1",
    "wall_friction": "wall friction",
    "tangent_inclination": "tangent inclination",
}


def jwell_parameters() -> Any:
    """The paper's string in the database's J well (the default numerics): the tangent at
    45 deg and the wall friction 0.25 until the axes set them, the bit free laterally, a wall
    of 2e6 N/m^2."""
    from uqdrill.params import DEG_PER_30M, paper_parameters

    return paper_parameters().replace(
        well={
            "shape": "J",
            "kickoff_depth": 500.0,
            "build_rate": 3 * DEG_PER_30M,
            "tangent_inclination": 45 * DEG,
        },
        borehole={"wall_friction": 0.25, "wall_stiffness": 2.0e6},
        bit={"lateral": "free"},
    )


def jwell_space() -> Any:
    """The database's parameter space (`AXES` over `jwell_parameters`)."""
    from uqdrill.space import Axis, ParameterSpace

    axes = [
        Axis(name=n, path=p, lo=lo, hi=hi, units=u, scale=s, role=r)  # type: ignore[arg-type]
        for n, p, lo, hi, u, s, r in AXES
    ]
    return ParameterSpace(axes, params=jwell_parameters())


def jwell_law(*, well_uncertain: bool = True) -> Any:
    """The law of the uncertain axes: ``a1`` the paper's lognormal; with ``well_uncertain``
    the wall friction and the tangent inclination uniform on their ranges (independent),
    else only ``a1`` (the others then sit at their means)."""
    import chaospy

    from uqdrill.uq import PAPER_MEAN, PAPER_VARIANCE, JointLaw, lognormal_from_moments

    marginals: dict[str, Any] = {"a1": lognormal_from_moments(PAPER_MEAN, PAPER_VARIANCE)}
    if well_uncertain:
        marginals["wall_friction"] = chaospy.Uniform(*WALL_FRICTION_RANGE)
        marginals["tangent_inclination"] = chaospy.Uniform(
            INCLINATION_RANGE_DEG[0] * DEG, INCLINATION_RANGE_DEG[1] * DEG
        )
    return JointLaw(marginals)


def default_jwell_path() -> Path:
    from uqdrill._data import data_dir

    return data_dir() / JWELL_DATABASE


def _plot_sobol(rows: list[dict[str, Any]], path: Path) -> Path:
    from uqdrill._figures import axis_label, cycle_colors, new_figure, save_figure

    names = list(_DISPLAY)
    fig, grid = new_figure(1, len(rows), figsize=(4.6 * len(rows), 4.4), sharey=True)
    axes = np.atleast_1d(grid).ravel()
    colours = cycle_colors(2)
    x = np.arange(len(names))
    for ax, row in zip(axes, rows, strict=True):
        for k, (kind, label) in enumerate((("first", "first order"), ("total", "total"))):
            vals = np.array([row[kind][n] for n in names])
            errs = np.array([row[kind + "_error"][n] for n in names])
            bars = ax.bar(x + (k - 0.5) * 0.38, vals, 0.36, yerr=errs, capsize=3,
                          color=colours[k], label=label)  # fmt: skip
            ax.bar_label(bars, labels=[f"{v:.2f}" for v in vals], fontsize=8, padding=2)
        ax.set_xticks(x, [_DISPLAY[n] for n in names], rotation=15)
        ax.set_title(f"{row['wob_kn']:g} kN, {row['rpm']:g} rpm")
        ax.set_xlabel("uncertain input")
        ax.set_ylim(0.0, 1.15)
    axes[0].set_ylabel(axis_label("Sobol index of sustained stick-slip", "1"))
    axes[0].legend(loc="upper right")
    return save_figure(fig, path)


def main(
    out_dir: str | Path, db: SweepReader | None = None, *, small: bool = False
) -> dict[str, Any]:
    """Compute the maps, the indices and the figures; return the key numbers (``available``
    False with a ``message`` when there is no J-well database)."""
    from uqdrill.maps import plot_map, stability_map
    from uqdrill.sweep import SweepDatabase
    from uqdrill.uq import sobol

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    if db is None:
        path = default_jwell_path()
        if not path.exists():
            return {"available": False, "message": f"no J-well database at {path}", "figures": []}
        db = SweepDatabase(path)
    grid = {n: (24 if small else 60) for n in db.space.design}
    law = jwell_law()
    full = stability_map(db, law, grid=grid, n_nodes=N_NODES)
    means = {"wall_friction": float(np.mean(WALL_FRICTION_RANGE)),
             "tangent_inclination": float(np.mean(INCLINATION_RANGE_DEG)) * DEG}  # fmt: skip
    a1_only = stability_map(
        db, jwell_law(well_uncertain=False), grid=grid, design_point=means, n_nodes=N_NODES
    )
    figures = [
        plot_map(
            full,
            out / "jwell_map.png",
            risk=RISK,
            title="J well: P(sustained stick-slip) with a1, wall friction and inclination "
            "uncertain",
        ).name
    ]
    edge = full.largest_safe_wob(RISK)
    edge.to_csv(out / "jwell_safe_wob.csv")
    edge_a1 = a1_only.largest_safe_wob(RISK)
    sob_rows = []
    n = 1024 if small else 4096
    for wob_kn, rpm in SETPOINTS:
        s = sobol(
            db,
            law,
            "sustained_stick_slip",
            design_point={"wob": wob_kn * 1e3, "omega_target": rpm * RPM},
            n=n,
        )
        row: dict[str, Any] = {"wob_kn": wob_kn, "rpm": rpm}
        for kind in ("first", "total", "first_error", "total_error"):
            row[kind] = {nm: float(v) for nm, v in zip(s.names, getattr(s, kind), strict=True)}
        sob_rows.append(row)
    figures.append(_plot_sobol(sob_rows, out / "jwell_sobol.png").name)
    with (out / "jwell_sobol.csv").open("w") as fh:
        fh.write("wob [kN],speed [rpm],input,first,first_error,total,total_error\n")
        for row in sob_rows:
            for nm in _DISPLAY:
                fh.write(
                    f"{row['wob_kn']:g},{row['rpm']:g},{nm},{row['first'][nm]:.4f},"
                    f"{row['first_error'][nm]:.4f},{row['total'][nm]:.4f},"
                    f"{row['total_error'][nm]:.4f}\n"
                )
    p_full = full.fields["p_sustained"]
    p_a1 = a1_only.fields["p_sustained"]
    res = {
        "available": True,
        "database": str(getattr(db, "path", "")),
        "n_samples": len(db),
        "risk": RISK,
        "law": full.info["law"],
        "share_p_sustained_le_risk": float(np.mean(p_full <= RISK)),
        "share_p_sustained_le_risk_a1_only": float(np.mean(p_a1 <= RISK)),
        "max_p_sustained_error": float(full.fields["p_sustained_error"].max()),
        "largest_safe_wob": edge.to_dict(),
        "largest_safe_wob_a1_only": edge_a1.to_dict(),
        "sobol": sob_rows,
        "figures": figures,
    }
    import json

    (out / "jwell_map.json").write_text(json.dumps(res, indent=1, default=str))
    return res


if __name__ == "__main__":  # pragma: no cover - command-line entry point
    import argparse
    import json

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="out/deviated_well")
    ap.add_argument("--small", action="store_true")
    args = ap.parse_args()
    print(json.dumps(main(args.out, small=args.small), indent=1, default=str))
