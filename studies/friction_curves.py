"""Friction curves: Tucker-Wang torque on bit against bit speed for a range of a1 (paper Fig. 3).

Command-line entry point of :func:`uqdrill.studies.friction_curves.main`; the study
itself lives in the package, so that ``uqdrill reproduce`` runs it from an installed wheel.
Run ``python studies/friction_curves.py --help``.
"""

from __future__ import annotations

import argparse

from uqdrill.studies.friction_curves import main

if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/friction_curves", help="output folder")
    parser.add_argument("--db", default=None, help="unused (the law needs no database)")
    parser.add_argument("--small", action="store_true", help="coarse grid (for tests)")
    args = parser.parse_args()
    print(main(args.out, args.db, small=args.small)["a1_zero_slope_at_100rpm"])
