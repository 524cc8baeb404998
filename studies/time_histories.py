"""Time histories of the bit speed for several a1, stick-slip and steady (paper Fig. 4).

Command-line entry point of :func:`uqdrill.studies.time_histories.main`; the study
itself lives in the package, so that ``uqdrill reproduce`` runs it from an installed wheel.
Run ``python studies/time_histories.py --help``.
"""

from __future__ import annotations

import argparse

from uqdrill.studies.time_histories import main

if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/time_histories", help="output folder")
    parser.add_argument("--db", default=None, help="sweep database (default: the shipped one)")
    parser.add_argument("--small", action="store_true", help="fewer curves (for tests)")
    args = parser.parse_args()
    res = main(args.out, args.db, small=args.small)
    print({k: res[k] for k in ("largest_a1_sustained_stick_slip", "steady_from_a1")})
