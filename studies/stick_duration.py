"""Stick-phase durations against the variance of a lognormal a1 (paper Figs 9-10).

Command-line entry point of :func:`uqdrill.studies.stick_duration.main`; the study
itself lives in the package, so that ``uqdrill reproduce`` runs it from an installed wheel.
Run ``python studies/stick_duration.py --help``.
"""

from __future__ import annotations

import argparse

from uqdrill.studies.stick_duration import main

if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/stick_duration", help="output folder")
    parser.add_argument("--db", default=None, help="sweep database (default: the shipped one)")
    parser.add_argument("--small", action="store_true", help="quick settings (for tests)")
    args = parser.parse_args()
    res = main(args.out, args.db, small=args.small)
    print(
        res["ks_smallest_vs_largest_variance"], {k: v["p_no_stick"] for k, v in res["laws"].items()}
    )
