"""Figures and the reproduction report: the last pipeline stage.

:func:`reproduce` runs every study of :mod:`uqdrill.studies` (one per paper figure) and
writes the report: ``report.md`` with its PNG figures, and ``report.html``, one self-contained
page with the figures embedded.
"""

from uqdrill.report._reproduce import ReproduceSummary, reproduce

__all__ = ["ReproduceSummary", "reproduce"]
