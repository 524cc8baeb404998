"""The report's section on deviated wells: the shipped J-well database's stochastic stability
map and sensitivity indices, and the study of where a torsional shortcut fails."""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

from uqdrill.report._beyond import _safe_wob_blocks

__all__ = ["DEVIATED_CAPTIONS", "deviated_blocks", "run_deviated"]

DEVIATED_CAPTIONS = {
    "jwell_map.png": "The J well (3 000 m, kickoff 500 m, build 3°/30 m): P(sustained "
    "stick-slip) over WOB × top-drive speed with a1, the wall friction and the tangent "
    "inclination uncertain (the law in the text), the risk contour P = 10 % (solid) and the "
    "safe edge P + 2 s.e. = 10 % (dashed), the deterministic boundary at the law's means "
    "(dash-dotted); "
    "right: one standard error.",
    "jwell_sobol.png": "Sobol indices (first order and total, with one standard error) of "
    "sustained stick-slip with respect to bit-rock friction a1, wall friction and tangent "
    "inclination, at three setpoints of the J well.",
}


def run_deviated(out: Path, *, small: bool = False, data: Path | None = None) -> dict[str, Any]:
    """The J-well study into ``out/deviated_well/`` (figures copied into ``out``), and the
    shortcut study's blocks from its committed JSON."""
    from uqdrill._data import data_dir
    from uqdrill.studies.deviated_well import JWELL_DATABASE, main
    from uqdrill.sweep import SweepDatabase

    data = data_dir() if data is None else Path(data)
    path = data / JWELL_DATABASE
    if path.exists():
        res = main(out / "deviated_well", SweepDatabase(path), small=small)
        for fig in res.get("figures", []):
            src = out / "deviated_well" / fig
            if src.exists():
                shutil.copy2(src, out / fig)
    else:
        res = {"available": False, "message": f"no {JWELL_DATABASE} in {data}", "figures": []}
    try:
        from uqdrill.report._deviated_study import deviated_study_blocks
    except ImportError:  # pragma: no cover - the study section is optional
        res["study_blocks"] = []
    else:
        blocks, figures = deviated_study_blocks(data, out)
        res["study_blocks"] = blocks
        res["study_figures"] = list(figures)
    return res


def deviated_blocks(res: dict[str, Any]) -> list[tuple[Any, ...]]:
    """Report blocks of the section (see `uqdrill.report._writer.report_blocks`)."""
    blocks: list[tuple[Any, ...]] = [("h2", "Deviated wells: stick-slip risk in a J well")]
    if not res.get("available"):
        blocks.append(("p", f"Left out: {res.get('message', 'no J-well database')}."))
    else:
        blocks.append(
            (
                "p",
                f"The shipped J-well database (`data/jwell_sweep.h5`, {res['n_samples']} "
                "Cosserat runs of 100 s, `pipelines/jwell.py`) spans a1, the wall friction "
                "0.1–0.4 and the tangent inclination 15–75° (uncertain) and WOB 60–140 kN and "
                f"top-drive speed 60–160 rpm (design). Under {res['law']}, "
                f"{res['share_p_sustained_le_risk']:.0%} of the envelope keeps P(sustained "
                f"stick-slip) at or below {res['risk']:.0%} (largest one standard error "
                f"{res['max_p_sustained_error']:.3f}); with only a1 uncertain and the well at "
                f"its means, {res['share_p_sustained_le_risk_a1_only']:.0%}. Every ± below is "
                "one standard error.",
            )
        )
        blocks += _safe_wob_blocks(res["largest_safe_wob"], res["risk"])
        rows = []
        for row in res["sobol"]:
            cells = [f"{row['wob_kn']:g} kN, {row['rpm']:g} rpm"]
            for nm in ("a1", "wall_friction", "tangent_inclination"):
                cells.append(
                    f"{row['first'][nm]:.2f} ± {row['first_error'][nm]:.2f} / "
                    f"{row['total'][nm]:.2f} ± {row['total_error'][nm]:.2f}"
                )
            rows.append(cells)
        blocks.append(
            (
                "table",
                [
                    "setpoint",
                    "a1: first / total",
                    "wall friction: first / total",
                    "inclination: first / total",
                ],
                rows,
            )
        )
        drivers = []
        for row in res["sobol"]:
            top = max(row["total"], key=lambda k: row["total"][k])
            drivers.append(f"{row['wob_kn']:g} kN and {row['rpm']:g} rpm: {_NAMES[top]}")
        blocks.append(
            (
                "p",
                "The input with the largest total index (what drives the risk of sustained "
                "stick-slip) at each setpoint — " + "; ".join(drivers) + ". Each ± is one "
                "standard error (bootstrap of SALib's Saltelli estimators, n = 4 096 base "
                "samples on the regime classifier's probability).",
            )
        )
        for fig in res["figures"]:
            blocks.append(("figure", fig, DEVIATED_CAPTIONS.get(fig, fig)))
    blocks.extend(res.get("study_blocks", []))
    return blocks


_NAMES = {"a1": "bit-rock friction a1", "wall_friction": "wall friction",
          "tangent_inclination": "tangent inclination"}  # fmt: skip
