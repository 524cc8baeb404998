"""Figures and the reproduction report: the last pipeline stage.

The studies (:mod:`uqdrill.studies`, one per paper figure) use the helpers here (open a
database, Agg figures, numbers on disk, modes of a law); :func:`reproduce` runs every study and
writes the report: ``report.md`` with its PNG figures, and ``report.html``, one self-contained
page with the figures embedded.
"""

from uqdrill.report._analysis import find_modes, plot_law, probability_between
from uqdrill.report._io import (
    analysis_window,
    jsonable,
    new_figure,
    open_database,
    save_figure,
    stick_threshold,
    write_bit_speed_cdfs,
    write_csv,
    write_json,
)
from uqdrill.report._laws import POOLED_BIT_SPEED, OutputLaws, output_laws
from uqdrill.report._paths import (
    ACCURACY_REPORT_NAME,
    DATABASE_NAMES,
    data_dir,
    default_accuracy_report_path,
    default_database_path,
    recompute_database_name,
    repo_root,
)
from uqdrill.report._reproduce import ReproduceSummary, reproduce, summary_table
from uqdrill.studies import STUDIES, load_study

__all__ = [
    "ACCURACY_REPORT_NAME",
    "DATABASE_NAMES",
    "POOLED_BIT_SPEED",
    "STUDIES",
    "OutputLaws",
    "ReproduceSummary",
    "analysis_window",
    "data_dir",
    "default_accuracy_report_path",
    "default_database_path",
    "find_modes",
    "jsonable",
    "load_study",
    "new_figure",
    "open_database",
    "output_laws",
    "plot_law",
    "probability_between",
    "recompute_database_name",
    "repo_root",
    "reproduce",
    "save_figure",
    "stick_threshold",
    "summary_table",
    "write_bit_speed_cdfs",
    "write_csv",
    "write_json",
]
