"""Which modelling choices move the stick-slip edge at the nominal a1?

Command-line entry point of :func:`uqdrill.studies.model_sensitivity.main`; the study
itself lives in the package, so that ``uqdrill reproduce`` runs it from an installed wheel.
Run ``python studies/model_sensitivity.py --help``.
"""

from __future__ import annotations

import argparse

from uqdrill.studies.model_sensitivity import main

if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out/model_sensitivity")
    parser.add_argument("--small", action="store_true")
    args = parser.parse_args()
    main(args.out, small=args.small)
