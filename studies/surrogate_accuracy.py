"""Surrogate accuracy against direct Monte Carlo, from the committed accuracy report.

Command-line entry point of :func:`uqdrill.studies.surrogate_accuracy.main`; the study
itself lives in the package, so that ``uqdrill reproduce`` runs it from an installed wheel.
Run ``python studies/surrogate_accuracy.py --help``.
"""

from __future__ import annotations

import argparse

from uqdrill.studies.surrogate_accuracy import main

if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/surrogate_accuracy", help="output folder")
    parser.add_argument("--db", default=None, help="unused")
    parser.add_argument("--report", default=None, help="accuracy report JSON")
    args = parser.parse_args()
    print(main(args.out, args.db, report_path=args.report)["best"])
