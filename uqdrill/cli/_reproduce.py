"""``uqdrill reproduce``: run every study from the cached sweep and write the report."""

from __future__ import annotations

import argparse
import sys
from typing import Any


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``uqdrill reproduce``."""
    parser = subparsers.add_parser(
        "reproduce",
        help="reproduce the paper's figures and checks from the shipped sweep database",
        description=(
            "Run every study script (studies/) from the cached sweep database, print a summary "
            "table per input law of a1 and write a self-contained report (report.md with its "
            "PNG figures) that checks the paper's statements with numbers."
        ),
    )
    parser.add_argument(
        "--out", default="reproduce", metavar="DIR", help="output folder (default: ./reproduce)"
    )
    parser.add_argument(
        "--db",
        default=None,
        metavar="PATH",
        help="sweep database (default: data/paper_sweep.h5 in the repository)",
    )
    parser.add_argument(
        "--recompute",
        action="store_true",
        help="run (or resume) the sweep first, with the shipped database's "
        "command (hours with the full grid)",
    )
    parser.add_argument(
        "--small", action="store_true", help="quick settings in every study (a smoke test)"
    )
    parser.add_argument(
        "--accuracy-report",
        default=None,
        metavar="JSON",
        help="surrogate-accuracy report (default: data/accuracy_report.json)",
    )
    parser.set_defaults(func=run)
    return parser


def run(args: argparse.Namespace) -> int:
    """Run the studies; exit code 0, or 2 when the database or the studies are missing."""
    from uqdrill.report import reproduce

    try:
        summary = reproduce(
            args.out,
            args.db,
            recompute=args.recompute,
            small=args.small,
            accuracy_report=args.accuracy_report,
            progress=True,
        )
    except FileNotFoundError as exc:
        print(f"uqdrill reproduce: error: {exc}", file=sys.stderr)
        return 2
    print(summary)
    return 0
