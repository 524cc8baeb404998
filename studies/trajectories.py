"""Trajectories of the drill-string axis at the monitor depths, stick-slip and steady cases.

Command-line entry point of :func:`uqdrill.studies.trajectories.main`; the study
itself lives in the package, so that ``uqdrill reproduce`` runs it from an installed wheel.
Run ``python studies/trajectories.py --help``.
"""

from __future__ import annotations

import argparse

from uqdrill.studies.trajectories import main

if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/trajectories", help="output folder")
    parser.add_argument("--db", default=None, help="sweep database (default: the shipped one)")
    parser.add_argument("--small", action="store_true", help="short runs if simulating")
    args = parser.parse_args()
    print(main(args.out, args.db, small=args.small)["cases"])
