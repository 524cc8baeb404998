"""Figures and the reproduction report: the last pipeline stage.

The study scripts (``studies/`` in the repository, one per paper figure) use the helpers here
(open a database, Agg figures, numbers on disk, modes of a law); :func:`reproduce` runs every
study and writes one self-contained report (``report.md`` with its PNG figures).
"""

from uqdrill.report._analysis import find_modes, plot_law, probability_between
from uqdrill.report._io import (
    analysis_window,
    jsonable,
    new_figure,
    open_database,
    save_figure,
    stick_threshold,
    write_csv,
    write_json,
)
from uqdrill.report._laws import POOLED_BIT_SPEED, OutputLaws, output_laws
from uqdrill.report._paths import (
    ACCURACY_REPORT_NAME,
    DATABASE_NAMES,
    default_accuracy_report_path,
    default_database_path,
    repo_root,
    studies_dir,
)
from uqdrill.report._reproduce import (
    STUDIES,
    ReproduceSummary,
    load_study,
    reproduce,
    summary_table,
)

__all__ = [
    "ACCURACY_REPORT_NAME",
    "DATABASE_NAMES",
    "POOLED_BIT_SPEED",
    "STUDIES",
    "OutputLaws",
    "ReproduceSummary",
    "analysis_window",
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
    "repo_root",
    "reproduce",
    "save_figure",
    "stick_threshold",
    "studies_dir",
    "summary_table",
    "write_csv",
    "write_json",
]
