"""Lognormal variance study: a1 lognormal at the paper's mean with several variances

Command-line entry point of :func:`uqdrill.studies.lognormal_variance.main`; the study
itself lives in the package, so that ``uqdrill reproduce`` runs it from an installed wheel.
Run ``python studies/lognormal_variance.py --help``.
"""

from __future__ import annotations

import argparse

from uqdrill.studies.lognormal_variance import main

if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/lognormal_variance", help="output folder")
    parser.add_argument("--db", default=None, help="sweep database (default: the shipped one)")
    parser.add_argument("--small", action="store_true", help="quick settings (for tests)")
    args = parser.parse_args()
    res = main(args.out, args.db, small=args.small)
    print({k: res[k] for k in ("p_near_100rpm", "p_near_100rpm_increasing")})
