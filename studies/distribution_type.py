"""Distribution type: uniform, gamma and lognormal a1 at the paper's mean and variance

Command-line entry point of :func:`uqdrill.studies.distribution_type.main`; the study
itself lives in the package, so that ``uqdrill reproduce`` runs it from an installed wheel.
Run ``python studies/distribution_type.py --help``.
"""

from __future__ import annotations

import argparse

from uqdrill.studies.distribution_type import main

if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/distribution_type", help="output folder")
    parser.add_argument("--db", default=None, help="sweep database (default: the shipped one)")
    parser.add_argument("--small", action="store_true", help="quick settings (for tests)")
    args = parser.parse_args()
    res = main(args.out, args.db, small=args.small)
    print({k: res[k] for k in ("max_ks", "max_w1_rpm")})
