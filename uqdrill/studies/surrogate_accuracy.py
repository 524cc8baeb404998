"""Surrogate accuracy against direct Monte Carlo, from the committed accuracy report.

Reads ``data/accuracy_report.json`` (written by ``python -m uqdrill.uq._report``; see that
module) and plots the KS distance of every propagation method for each input law and QoI,
against the noise level of plain Monte Carlo with as many runs (the committed report uses
stratified draws, whose reference is much more accurate than that) and the target. Writes
``surrogate_accuracy.png``, ``.csv`` and ``.json``; when the report is missing, the JSON
says so (``"available": false``) and no figure is made.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from uqdrill._data import default_accuracy_report_path
from uqdrill._figures import new_figure, save_figure
from uqdrill._io import write_csv, write_json
from uqdrill.studies._common import DatabaseArg

REGENERATE = (
    "python -m uqdrill.uq._report --db data/paper_sweep.h5 --n-mc 200 "
    "--out data/accuracy_report.json"
)


def main(
    out_dir: str | Path,
    db: DatabaseArg = None,
    *,
    small: bool = False,
    report_path: str | Path | None = None,
) -> dict[str, Any]:
    """Plot the accuracy report (``db`` and ``small`` are unused: no propagation here)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    path = Path(report_path) if report_path is not None else default_accuracy_report_path()
    if not path.exists():
        result = {
            "available": False,
            "path": str(path),
            "message": f"no accuracy report at {path}; make it with `{REGENERATE}`",
            "figures": [],
        }
        write_json(result, out / "surrogate_accuracy.json")
        return result
    report = json.loads(path.read_text())
    results = report["results"]
    combos = [(law, qoi) for law in results for qoi in results[law]]
    methods = sorted({m for law, qoi in combos for m in results[law][qoi]["methods"]})
    fig, axes = new_figure(1, len(combos), figsize=(max(4.0, 2.6 * len(combos)), 3.6), sharey=True)
    axes = np.atleast_1d(axes).ravel()
    rows = []
    target = report.get("meta", {}).get("target_ks", 0.02)
    for ax, (law, qoi) in zip(axes, combos, strict=True):
        entry = results[law][qoi]["methods"]
        ks = [entry[m]["ks"] if m in entry else np.nan for m in methods]
        ax.bar(range(len(methods)), ks, color=[f"C{i}" for i in range(len(methods))])
        noise = next((entry[m].get("ks_noise") for m in entry if "ks_noise" in entry[m]), None)
        how = next(
            (entry[m]["ks_noise_method"] for m in entry if "ks_noise_method" in entry[m]), ""
        )
        if noise is not None:  # reports before the bootstrap estimate give 0.87/sqrt(n)
            label = f"MC noise, {how or '0.87/sqrt(n) (independent values)'}"
            ax.axhline(noise, color="k", ls=":", lw=0.8, label=label)
        ax.axhline(target, color="C3", ls="--", lw=0.8, label=f"target {target:g}")
        ax.set_xticks(range(len(methods)), methods, rotation=45, ha="right", fontsize=7)
        ax.set_yscale("log")
        ax.set_title(f"{law}, {qoi}", fontsize=8)
        for m in entry:
            rows.append(
                [
                    law,
                    qoi,
                    m,
                    entry[m].get("ks"),
                    entry[m].get("w1"),
                    entry[m].get("ks_noise"),
                    entry[m].get("wall_time"),
                ]
            )
    axes[0].set_ylabel("KS distance to direct Monte Carlo")
    axes[0].legend(fontsize=7)
    save_figure(fig, out / "surrogate_accuracy.png")
    write_csv(
        out / "surrogate_accuracy.csv",
        ["law", "qoi", "method", "ks", "w1", "ks_noise", "wall_time_s"],
        rows,
    )
    result = {
        "available": True,
        "path": str(path),
        "n_mc": report.get("meta", {}).get("n_mc"),
        "target_ks": target,
        "best": report.get("best", {}),
        "figures": ["surrogate_accuracy.png"],
    }
    write_json(result, out / "surrogate_accuracy.json")
    return result
