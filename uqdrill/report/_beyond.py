"""The report's "beyond the paper" section: the stochastic stability map over the envelope."""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

__all__ = ["BEYOND_CAPTIONS", "beyond_blocks", "run_beyond"]

BEYOND_CAPTIONS = {
    "stability_map.png": "Left: P(sustained stick-slip) over WOB × top-drive speed under the "
    "paper's lognormal law of a1 (filled contours, iso-lines at 5, 50 and 95 %), the "
    "deterministic boundary at the law's mean a1 (dashed, the classic stability map) and the "
    "recommended window (green: the largest rectangle where P plus two standard errors stays "
    "at or below 5 %). Right: one standard error (jackknife of the regime classifier + finite "
    "quadrature of the law); do not trust a contour where it is large.",
    "stability_map_variance.png": "The 5 % iso-line of P(sustained stick-slip) as the variance "
    "of the lognormal law of a1 grows from 0.25 to 4 times the paper's (same mean), over the "
    "deterministic boundary; right: the share of the envelope with P <= 5 % and the recommended "
    "window's share.",
}


def run_beyond(out: Path, envelope: Any = None, *, small: bool = False) -> dict[str, Any]:
    """Run the stability-map study into ``out/stability_map/`` (``envelope``: a database path
    or reader, default the shipped ``envelope_sweep.h5``); copy its figures into ``out``."""
    from uqdrill.studies.stability_map import main

    db = envelope
    if isinstance(envelope, str | Path):
        from uqdrill.sweep import SweepDatabase

        db = SweepDatabase(envelope)
    res = main(out / "stability_map", db, small=small)
    for fig in res.get("figures", []):
        src = out / "stability_map" / fig
        if src.exists():
            shutil.copy2(src, out / fig)
    return res


def beyond_blocks(res: dict[str, Any]) -> list[tuple[Any, ...]]:
    """Report blocks of the section (see `uqdrill.report._writer.report_blocks`)."""
    blocks: list[tuple[Any, ...]] = [("h2", "Beyond the paper: stochastic stability map")]
    if not res.get("available"):
        blocks.append(("p", f"*Not available: {res.get('message', 'no envelope database')}*"))
        return blocks
    paper = res["paper_law"]
    win = paper["window"]
    if win["x_range"] is None:
        wtext = "no operating point keeps P(sustained stick-slip) plus its band at or below 5 %"
    else:
        wtext = (
            f"WOB {win['x_range'][0] / 1e3:.0f}–{win['x_range'][1] / 1e3:.0f} kN × top-drive "
            f"speed {win['y_range'][0] * 30 / 3.141592653589793:.0f}–"
            f"{win['y_range'][1] * 30 / 3.141592653589793:.0f} rpm "
            f"({100 * win['fraction']:.1f} % of the envelope)"
        )
    blocks += [
        (
            "p",
            "Which weight on bit and top-drive speed keep the risk of stick-slip below 5 %, "
            "given what we do not know about the bit–rock friction? From the envelope sweep "
            f"(`{Path(res['database']).name}`, {res['n_samples']} simulations over a1 × WOB × "
            "top-drive speed, built by boundary-adaptive refinement), "
            "`uqdrill.stability_map` integrates the law of a1 at every point of a 60 × 60 grid "
            f"(no new simulations). Recommended window at the paper's law: {wtext}.",
        ),
    ]
    for fig in res["figures"]:
        blocks.append(("figure", fig, BEYOND_CAPTIONS.get(fig, fig)))
    rows = []
    for r in res["variance_sensitivity"]:
        w = r["window"]
        rows.append(
            [
                f"{r['variance_factor']:g}",
                f"{100 * r['share_p_sustained_le_risk']:.1f} %",
                f"{100 * w['fraction']:.1f} %",
                f"{r['max_band_p_sustained']:.3f}",
                f"{r['mass_outside']:.1e}",
            ]
        )
    blocks += [
        (
            "table",
            [
                "variance (× paper)",
                "envelope with P <= 5 %",
                "recommended window",
                "largest band of P",
                "mass outside sweep",
            ],
            rows,
        ),
        ("p", "Numbers behind it: `stability_map/` (NPZ and JSON)."),
    ]
    return blocks
