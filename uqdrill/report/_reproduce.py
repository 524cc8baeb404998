"""`reproduce`: run every study from the cached sweep and write one self-contained report."""

from __future__ import annotations

import os
import shlex
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from uqdrill._data import recompute_database_name
from uqdrill._figures import format_percent
from uqdrill._io import jsonable, write_json
from uqdrill._types import SweepReader
from uqdrill.report._advise import advise_blocks, run_advise
from uqdrill.report._beyond import beyond_blocks, run_beyond
from uqdrill.report._calibration import calibration_blocks, run_calibration
from uqdrill.report._deviated import deviated_blocks, run_deviated
from uqdrill.report._statements import check_statements
from uqdrill.report._writer import report_blocks, write_html, write_markdown
from uqdrill.studies import STUDIES, load_study, open_database

__all__ = [
    "PAPER_SWEEP_GRID",
    "STUDIES",
    "ReproduceSummary",
    "load_study",
    "reproduce",
    "summary_table",
]

#: The shipped sweep: ``uqdrill sweep --a1 0:0.02:201 --refine`` (``data/README.md``).
PAPER_SWEEP_GRID = (0.0, 0.02, 201)
_SMALL_SWEEP_GRID = (0.0, 0.02, 21)

TABLE_COLUMNS = (
    ("law", "input law of a1"),
    ("p_stick_slip", "P(stick-slip)"),
    ("modes_rpm", "PDF modes [rpm]"),
    ("mean_stick_duration_s", "mean stick duration [s]"),
    ("p_no_stick", "P(no stick phase)"),
    ("mass_outside", "mass outside sweep"),
)
#: Columns whose standard error the table shows after a ± (``<key>_error`` of a row).
ERROR_COLUMNS = ("p_stick_slip", "p_no_stick")


@dataclass
class ReproduceSummary:
    """What :func:`reproduce` made.

    Attributes
    ----------
    out_dir : Path
        The output folder (report, figures and each study's numbers).
    report_path : Path
        ``report.md`` (self-contained with the PNGs next to it).
    html_path : Path
        ``report.html``: the same report as one page, the figures embedded.
    database : str
        The sweep the studies read.
    results : dict
        Study name -> the dict its ``main`` returned.
    table : list of dict
        One row per input law (see :data:`TABLE_COLUMNS`).
    statements : list of dict
        The paper's statements checked with numbers (``id``, ``statement``, ``verdict``,
        ``evidence``, ``disagreement``).
    wall_times : dict
        Study name -> seconds.
    beyond : dict
        What the "beyond the paper" section's stability-map study returned (its ``figures``
        are in the report too); empty when the section was not made.
    calibration : dict
        What the calibration section read from the shipped twin experiments (its ``figures``
        are in the report too); empty when the section was not made.
    advice : dict
        What the advise section found on the shipped twin record (its ``figures`` are in the
        report too); empty when the section was not made.
    deviated : dict
        What the deviated-well section computed from the shipped J-well database and read
        from the shortcut study (its ``figures`` and ``study_figures`` are in the report
        too); empty when the section was not made.
    """

    out_dir: Path
    report_path: Path
    html_path: Path
    database: str
    results: dict[str, dict[str, Any]]
    table: list[dict[str, Any]]
    statements: list[dict[str, Any]]
    wall_times: dict[str, float] = field(default_factory=dict)
    beyond: dict[str, Any] = field(default_factory=dict)
    calibration: dict[str, Any] = field(default_factory=dict)
    advice: dict[str, Any] = field(default_factory=dict)
    deviated: dict[str, Any] = field(default_factory=dict)

    def format_table(self) -> str:
        """The summary table as aligned plain text."""
        header = [title for _, title in TABLE_COLUMNS]
        body = [
            [format_cell(key, row[key], row.get(key + "_error")) for key, _ in TABLE_COLUMNS]
            for row in self.table
        ]
        widths = [max(len(r[i]) for r in [header, *body]) for i in range(len(header))]
        lines = ["  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True))]
        lines.append("  ".join("-" * w for w in widths))
        lines += ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)) for r in body]
        return "\n".join(lines)

    def __str__(self) -> str:
        verdicts = "\n".join(f"  [{s['verdict']}] {s['statement']}" for s in self.statements)
        return (
            f"{self.format_table()}\n\npaper statements:\n{verdicts}\n\n"
            f"report: {self.report_path}\n        {self.html_path}"
        )


def format_cell(key: str, value: Any, error: float | None = None) -> str:
    """Text of one summary-table cell (``error``: its standard error, shown after a ±)."""
    if value is None:
        return "—"
    if error is not None and isinstance(value, float):
        # the error to its first significant digit where three decimals would round it to 0
        return f"{value:.3f} ± " + (f"{error:.3f}" if error >= 5e-4 else f"{error:.1g}")
    if key == "modes_rpm":
        return (
            ", ".join(
                f"{m['value']:.0f}" + (f" (atom {m['height']:.2f})" if m["kind"] == "atom" else "")
                for m in value
            )
            or "—"
        )
    if key == "mass_outside":
        return format_percent(value)
    if isinstance(value, float):
        return f"{value:.3f}" if key.startswith("p_") else f"{value:.2f}"
    return str(value)


def summary_table(results: Mapping[str, Mapping[str, Any]]) -> list[dict[str, Any]]:
    """One row per input law: the paper's three laws, then the lognormal variances."""
    rows = []
    for name, s in results["distribution_type"]["laws"].items():
        rows.append({"law": f"{name} (paper mean, variance)", **s})
    for factor, s in results["lognormal_variance"]["laws"].items():
        if float(factor) != 1.0:
            rows.append({"law": f"lognormal, {factor} × variance", **s})
    keys = [key for key, _ in TABLE_COLUMNS] + [f"{key}_error" for key in ERROR_COLUMNS]
    return [{key: row.get(key) for key in keys} for row in rows]


def _recompute(db_path: Path, small: bool, progress: bool) -> None:
    from uqdrill.params import paper_parameters
    from uqdrill.sweep import refine_sweep, run_sweep

    start, stop, n = _SMALL_SWEEP_GRID if small else PAPER_SWEEP_GRID
    params = paper_parameters()
    words = ["uqdrill", "sweep", "--a1", f"{start:g}:{stop:g}:{n}", "--out", str(db_path)]
    if not small:
        words += ["--refine", "--a1-tol", repr(1e-6), "--max-refine", "64", "--float32"]
    command = shlex.join(words)
    db_path.parent.mkdir(parents=True, exist_ok=True)
    run_sweep(
        params,
        np.linspace(start, stop, n),
        db_path,
        progress=progress,
        command=command,
        dtype="float64" if small else "float32",
    )
    if not small:
        refine_sweep(
            params, db_path, a1_tol=1e-6, max_new_points=64, progress=progress, command=command
        )


def _sweep_flags(db: SweepReader) -> dict[str, Any]:
    """Samples in the Tucker-Wang torque-reversal region, and the paper laws' mass there
    (empty for a reader without the flag, e.g. a synthetic stand-in)."""
    try:
        flags = np.asarray(db.derived("torque_reversal"), dtype=bool)
        from uqdrill.simulation import torque_reversal_onset
        from uqdrill.uq import paper_distributions

        params = getattr(db, "params", None)  # optional: a stand-in may have none
        if params is None:
            return {}
        onset = torque_reversal_onset(params)

    except (KeyError, AttributeError, TypeError, ValueError):
        return {}
    out: dict[str, Any] = {"n_flagged": int(flags.sum()), "n_samples": int(flags.size)}
    if onset is not None:
        out["onset_a1"] = float(onset)
        out["law_mass"] = {
            name: float(1.0 - np.ravel(law.cdf(onset))[0])
            for name, law in paper_distributions().items()
        }
    return out


class _Steps:
    """One progress bar over every step of `reproduce`, the sections after the studies too
    (a bar that reached 100 % before a minute of work was misleading)."""

    def __init__(self, enabled: bool, total: int) -> None:
        self.bar: Any = None
        if enabled:
            from tqdm import tqdm

            self.bar = tqdm(total=total, desc="reproduce", unit="step")
        self.started = False

    def step(self, label: str) -> None:
        if self.bar is None:
            return
        if self.started:
            self.bar.update()
        self.started = True
        self.bar.set_postfix_str(label)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.n = self.bar.total
            self.bar.close()


def reproduce(
    out_dir: str | os.PathLike[str],
    db_path: Any = None,
    *,
    recompute: bool = False,
    small: bool = False,
    accuracy_report: str | os.PathLike[str] | None = None,
    progress: bool = False,
    envelope: Any = None,
    calibration: bool = True,
    advise: bool = True,
    deviated: bool = True,
) -> ReproduceSummary:
    """Run every study from the cached sweep and write ``report.md`` with its figures.

    Parameters
    ----------
    out_dir : path
        Output folder; each study writes into ``out_dir/<study>/``, the report and a copy of
        every figure into ``out_dir``.
    db_path : path or sweep reader, optional
        The sweep database (default: the shipped ``data/paper_sweep.h5``), or any object with
        the ``SweepDatabase`` reader interface (e.g. :class:`uqdrill.uq.SyntheticSweep`).
    recompute : bool
        Run the sweep first (the shipped database's command, ``uqdrill sweep --a1 0:0.02:201
        --refine``; resumable: samples already in the file are kept) into ``db_path``, or else
        ``out_dir/paper_sweep.h5`` (the shipped file is never written). With ``small``, a
        coarse 21-point grid, by default into ``out_dir/sweep_small.h5``.
    small : bool
        Quick settings in every study (for tests).
    accuracy_report : path, optional
        The surrogate-accuracy JSON (default ``data/accuracy_report.json``).
    progress : bool
        Show a progress bar over the studies and the sections after them.
    envelope : path or sweep reader, optional
        The N-D envelope database of the "beyond the paper" section (the stochastic
        stability map; default the shipped ``data/envelope_sweep.h5``); False leaves the
        section out.
    calibration : bool
        Add the calibration section: the twin experiments of ``uqdrill calibrate``, read from
        the shipped ``data/calibration_coverage*.json`` (no simulation; False leaves it out).
    advise : bool
        Add the section on ``uqdrill advise``: the shipped twin record advised on the envelope
        database (no simulation; left out with ``envelope=False``) and the shipped twin
        experiments (``data/advise_twins.json``).
    deviated : bool
        Add the section on deviated wells: the stability map and sensitivity indices of the
        shipped J-well database (``data/jwell_sweep.h5``, no simulation) and the study of the
        torsional shortcut (``data/deviated_study.json``).

    Returns
    -------
    ReproduceSummary
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    mains = {name: load_study(name) for name in STUDIES}
    if recompute:
        if db_path is not None and not isinstance(db_path, (str, os.PathLike)):
            raise TypeError("recompute=True needs a database path, not a reader object")
        if db_path is None:
            db_path = out / recompute_database_name(small)
        _recompute(Path(db_path), small, progress)
    db = open_database(db_path)
    database = str(getattr(db, "path", None) or type(db).__name__)
    results: dict[str, dict[str, Any]] = {}
    wall: dict[str, float] = {}
    bar = _Steps(progress, len(STUDIES) + 5)  # the studies, then the sections after them
    for name in STUDIES:
        bar.step(name)
        kwargs: dict[str, Any] = {"small": small}
        if name == "surrogate_accuracy" and accuracy_report is not None:
            kwargs["report_path"] = accuracy_report
        t0 = time.perf_counter()
        results[name] = mains[name](out / name, db, **kwargs)
        wall[name] = time.perf_counter() - t0
    results["sweep_flags"] = _sweep_flags(db)
    table = summary_table(results)
    statements = check_statements(results)
    beyond: dict[str, Any] = {}
    if envelope is not False:
        bar.step("beyond the paper (stability map)")
        t0 = time.perf_counter()
        beyond = run_beyond(out, envelope, small=small)
        wall["beyond the paper"] = time.perf_counter() - t0
    blocks = report_blocks(
        out, db, database, results, table, statements, wall, TABLE_COLUMNS, format_cell
    )
    if envelope is not False:
        blocks[-2:-2] = beyond_blocks(beyond)  # before the run times
    cal: dict[str, Any] = {}
    if calibration:
        bar.step("calibration section")
        t0 = time.perf_counter()
        cal = run_calibration(out)
        wall["calibration (shipped twins)"] = time.perf_counter() - t0
        blocks[-2:-2] = calibration_blocks(cal)
    advice: dict[str, Any] = {}
    if advise and envelope is not False:
        bar.step("advise section")
        t0 = time.perf_counter()
        advice = run_advise(out, envelope, small=small)
        wall["advise (shipped twin record)"] = time.perf_counter() - t0
        blocks[-2:-2] = advise_blocks(advice)
    dev: dict[str, Any] = {}
    if deviated:
        bar.step("deviated-well section")
        t0 = time.perf_counter()
        dev = run_deviated(out, small=small)
        wall["deviated wells (J-well database)"] = time.perf_counter() - t0
        blocks[-2:-2] = deviated_blocks(dev)
    bar.step("writing report.md and report.html")
    report_path = write_markdown(out, blocks)
    html_path = write_html(out, blocks)
    bar.close()
    summary = ReproduceSummary(
        out,
        report_path,
        html_path,
        database,
        results,
        table,
        statements,
        wall,
        beyond,
        cal,
        advice,
        dev,
    )
    write_json(
        {
            "database": database,
            "table": table,
            "statements": statements,
            "wall_times": wall,
            "results": jsonable(results),
            "beyond_the_paper": jsonable(beyond),
            "calibration": jsonable(cal),
            "advise": jsonable(advice),
            "deviated": jsonable({k: v for k, v in dev.items() if k != "study_blocks"}),
        },
        out / "summary.json",
    )
    return summary
