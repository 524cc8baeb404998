"""Write the reproduction report: ``report.md`` with its PNG figures in the same folder."""

from __future__ import annotations

import shutil
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from uqdrill._version import __version__

__all__ = ["FIGURE_CAPTIONS", "write_markdown"]

#: One sentence per figure: what it shows.
FIGURE_CAPTIONS = {
    "friction_curves.png": "Torque on bit of the Tucker–Wang law against bit speed at the "
    "weight on bit, for a range of a1 (paper Fig. 3): below a2·WOB the torque falls with speed "
    "after its peak (Stribeck effect), above it it does not.",
    "time_histories.png": "Bit speed against time for a few a1 from the sweep (paper Fig. 4), "
    "from sustained stick-slip at small a1 to steady rotation at the top-drive target.",
    "time_histories_sweep.png": "Range of the bit speed over the analysis window and over its "
    "last 25 s for every sample of the sweep, against a1: where stick-slip persists, decays, "
    "or the rotation is steady.",
    "distribution_type_input.png": "The uniform, gamma and lognormal input PDFs of a1 at the "
    "paper's mean and variance, with the sweep range shaded (paper Fig. 5, input).",
    "distribution_type_output.png": "PDF and CDF of the bit speed pooled over t = 1–100 s for "
    "the three input laws (paper Figs 5–6); atoms, if any, are drawn as dotted lines with "
    "their probability.",
    "lognormal_variance_input.png": "Lognormal input PDFs of a1 at the paper's mean with "
    "0.25 to 4 times the paper's variance (paper Fig. 7, input).",
    "lognormal_variance_output.png": "PDF and CDF of the pooled bit speed for those variances "
    "(paper Figs 7–8).",
    "stick_duration.png": "Stick-phase duration: PDF of the continuous part, CDF with the jump "
    "at 0 s, and the probability of no stick phase at all as separate bars, against the "
    "variance (paper Figs 9–10).",
    "model_sensitivity.png": "The nominal case simulated with each modelling choice the paper "
    "leaves open changed, and with the paper's torsional parameters changed: bit speed over "
    "time and its lowest value after start-up against the stick threshold.",
    "trajectories.png": "Lateral trajectories of the drill-string axis at the monitor depths "
    "inside the wall-clearance circle, for a stick-slip and a steady case.",
    "surrogate_accuracy.png": "KS distance of each propagation method to direct Monte Carlo, "
    "per input law and quantity, with the Monte Carlo noise level and the target.",
}


def _provenance(db: Any, database: str) -> list[str]:
    a1 = np.asarray(db.a1, dtype=float)
    lines = [
        f"- sweep database: `{database}`",
        f"- samples: {a1.size}, a1 from {a1[0]:.4g} to {a1[-1]:.4g} m/s, "
        f"{np.asarray(db.t).size} time points up to {float(np.asarray(db.t)[-1]):g} s",
    ]
    attrs = getattr(db, "attrs", None) or {}
    if attrs.get("command"):
        lines.append(f"- sweep command: `{attrs['command']}`")
    for key in ("params_hash", "solver_build", "uqdrill_version", "created"):
        if attrs.get(key):
            lines.append(f"- {key}: `{attrs[key]}`")
    if getattr(db, "params", None) is None and not attrs:
        lines.append(
            "- **this is not the paper's sweep** (a stand-in reader without "
            "parameters, e.g. a synthetic sweep): the numbers below do not describe "
            "the drill-string model"
        )
    failed = getattr(db, "failed", ())
    lines.append(f"- failed samples: {len(failed)}")
    lines.append(f"- made by uqdrill {__version__} on {time.strftime('%Y-%m-%d %H:%M')}")
    return lines


def write_markdown(
    out: Path,
    db: Any,
    database: str,
    results: Mapping[str, Mapping[str, Any]],
    table: Sequence[Mapping[str, Any]],
    statements: Sequence[Mapping[str, Any]],
    wall: Mapping[str, float],
    columns: Sequence[tuple[str, str]],
    format_cell: Callable[[str, Any], str],
) -> Path:
    """Copy every study's figures into ``out`` and write ``out/report.md``."""
    lines = [
        "# uqdrill: reproduction of the paper's figures",
        "",
        "Stochastic drill-string dynamics: the friction parameter a1 of the Tucker–Wang "
        "bit-torque law is uncertain; its input laws are propagated through a cached sweep "
        "of our Cosserat-rod solver (no new simulations). Speeds are in rpm.",
        "",
        "## Provenance",
        "",
        *_provenance(db, database),
        "",
    ]

    lines += [
        "## Summary (one row per input law of a1)",
        "",
        "P(stick-slip): probability that a run has a stick phase after start-up. "
        "Modes: peaks of the pooled bit-speed PDF (t = 1–100 s). Mean stick duration: "
        "given a stick phase. Mass outside sweep: input probability outside the sweep's "
        "a1 range, conditioned away (never extrapolated).",
        "",
    ]
    lines.append("| " + " | ".join(title for _, title in columns) + " |")
    lines.append("|" + "---|" * len(columns))
    for row in table:
        lines.append("| " + " | ".join(format_cell(k, row[k]) for k, _ in columns) + " |")
    lines.append("")

    lines += ["## The paper's statements, checked with numbers", ""]
    for i, s in enumerate(statements, 1):
        lines += [f"### {i}. {s['statement']} — **{s['verdict']}**", "", s["evidence"], ""]
        if s["disagreement"]:
            lines += [f"> {s['disagreement']}", ""]

    lines += ["## Figures", ""]
    for name, res in results.items():
        figures = res.get("figures", [])
        if not figures:
            msg = res.get("message", "no figure")
            lines += [f"### {name.replace('_', ' ')}", "", f"*Not available: {msg}*", ""]
            continue
        lines += [f"### {name.replace('_', ' ')}", ""]
        for fig in figures:
            src = out / name / fig
            if src.exists():
                shutil.copy2(src, out / fig)
            lines += [f"![{fig}]({fig})", "", FIGURE_CAPTIONS.get(fig, fig), ""]
        lines += [f"Numbers behind it: `{name}/` (CSV and JSON).", ""]
    acc = results.get("surrogate_accuracy", {})
    if acc.get("available"):
        lines += [
            "### surrogate accuracy: best method per law and quantity",
            "",
            "| law | quantity | best method | KS | Monte Carlo noise | meets target |",
            "|---|---|---|---|---|---|",
        ]
        for law, per in acc["best"].items():
            for qoi, b in per.items():
                lines.append(
                    f"| {law} | {qoi} | {b['method']} | {b['ks']:.4f} | "
                    f"{b.get('ks_noise', float('nan')):.4f} | {b['meets_target']} |"
                )
        lines.append("")
    lines += ["## Run time", "", ", ".join(f"{k} {v:.1f} s" for k, v in wall.items()), ""]
    path = out / "report.md"
    path.write_text("\n".join(lines))
    return path
