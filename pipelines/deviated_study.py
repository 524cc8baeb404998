"""Where 3-D matters (issue 21, section 4): the Cosserat model against the torsional shortcut.

    python pipelines/deviated_study.py --out data/deviated_study.json   # 15-20 min, one core

Inputs (declared): `uqdrill.params.paper_parameters()` (the string, 100 kN, 100 rpm) in the
J well of `uqdrill.studies.deviated_shortcut.case_parameters` (3 000 m, kickoff 500 m, build
3 deg/30 m, wall 2e6 N/m^2, bit free, F = WOB, the core's default numerics); the grids
``INCLINATIONS_DEG`` x ``FRICTIONS`` (thresholds) and ``LAW_INCLINATIONS_DEG`` x
``LAW_FRICTIONS`` (laws); the paper's lognormal law of a1 at ``N_LAW`` equal-probability
nodes; bootstrap seed ``SEED``. No randomness besides the bootstrap.

Output: ``data/deviated_study.json``, written after every case: a rerun skips the cases the
file holds (a kill loses at most one case; the shortcut's batched bisection is one step of
about two minutes). ``--small`` runs a tiny grid with short bisections into another file
(a check of the pipeline, not data).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "data" / "deviated_study.json"


def main(argv: list[str] | None = None) -> None:
    from uqdrill.studies.deviated_shortcut import run_study

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=OUT)
    ap.add_argument("--small", action="store_true", help="a tiny grid (a check of the pipeline)")
    args = ap.parse_args(argv)
    command = " ".join(["python", "pipelines/deviated_study.py", *sys.argv[1:]])
    kw = {}
    if args.small:
        kw = {
            "inclinations": (0.0, 60.0),
            "frictions": (0.25,),
            "law_inclinations": (60.0,),
            "law_frictions": (0.25,),
            "n_law": 3,
            "t_end": 40.0,
            "shortcut_steps": 4,
            "cosserat_steps": 1,
        }
    data = run_study(args.out, command=command, log=lambda s: print(s, flush=True), **kw)
    s = data["summary"]
    print(
        f"thresholds within {100 * s['agreement']:g} %: {s['thresholds_within']} of "
        f"{s['thresholds_compared']}; written {args.out}"
    )


if __name__ == "__main__":
    main()
