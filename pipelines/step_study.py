"""Stick-slip thresholds of four strings under several time-integration numerics.

    python pipelines/step_study.py --out data/step_study.json

Why: larger implicit steps are cheaper, but generalized-alpha's numerical damping
(``numerics.rho_inf`` < 1) removes energy from the torsional and axial modes that a light bit
excites, so a string whose bit is light against its collars (the field string) stops
stick-slipping at a1 where a converged run still stick-slips. The local error estimate does not
see this (a run that never starts to stick-slip has nothing to estimate), so the step limit and
``rho_inf`` are chosen from this study: for each string, the stick-slip threshold in a1 is found
by bisection of direct 100-s runs (``field_string_threshold.bisect``) under each set of numerics
and compared with the run at four times smaller steps and ten times tighter Newton tolerance.

Strings: the paper's uniform pipe with its lumped BHA (394 kg m^2), and the field string
(``field_string_parameters``) with its 0.6 kg m^2 bit and with bit inertias of 30 and 300 kg m^2
(a heavier bit filters the high-frequency content). Numerics: the reference, the first
version's defaults (dt_max 0.01 s, rho_inf 0.6, newton_tol 1e-8, the shipped databases'), and
larger steps with generalized-alpha's spectral radius ``rho_inf`` on the axial and torsional
components and ``rho_inf_lateral`` on the lateral ones (displacements and bending rotations),
the same or split. Prints and writes JSON; ``tests/audit/test_audit_step_study.py`` audits the
file and ``tests/simulation/test_step_study.py`` re-runs the field string's bracket.
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from field_string_threshold import bisect  # noqa: E402

from uqdrill.params import (  # noqa: E402
    DATABASE_NUMERICS,
    BitParams,
    field_string_parameters,
    paper_parameters,
)

#: The converged reference; recorded with every threshold in data/step_study.json, where the
#: benchmarks that compare with converged runs read it (bench/_reference.py).
REFERENCE_NUMERICS = {"dt_max": 0.0025, "rho_inf": 0.6, "rho_inf_lateral": 0.6, "newton_tol": 1e-9}

NUMERICS = {
    "reference (dt_max 0.0025 s, rho_inf 0.6, newton_tol 1e-9)": REFERENCE_NUMERICS,
    "first version (dt_max 0.01 s, rho_inf 0.6, newton_tol 1e-8)": DATABASE_NUMERICS,
    "dt_max 0.04 s, rho_inf 0.6 on every component": {
        "dt_max": 0.04,
        "rho_inf": 0.6,
        "rho_inf_lateral": 0.6,
        "newton_tol": 1e-7,
    },
    "dt_max 0.04 s, rho_inf 0.9 on every component": {
        "dt_max": 0.04,
        "rho_inf": 0.9,
        "rho_inf_lateral": 0.9,
        "newton_tol": 1e-7,
    },
    "dt_max 0.04 s, rho_inf 0.9 axial and torsional, 0.6 lateral": {
        "dt_max": 0.04,
        "rho_inf": 0.9,
        "rho_inf_lateral": 0.6,
        "newton_tol": 1e-7,
    },
    "dt_max 0.03 s, rho_inf 0.9 axial and torsional, 0.6 lateral (default)": {
        "dt_max": 0.03,
        "rho_inf": 0.9,
        "rho_inf_lateral": 0.6,
        "newton_tol": 1e-7,
    },
}


def _field(inertia: float):
    def make():
        p = field_string_parameters()
        return p.replace(bit=BitParams(mass=p.bit.mass, rotary_inertia=inertia))

    return make


STRINGS = {
    "paper uniform pipe": (paper_parameters, (2.5e-3, 4.0e-3)),
    "field string": (field_string_parameters, (3.5e-3, 5.5e-3)),
    "field string, 30 kg m^2 bit": (_field(30.0), (3.5e-3, 5.5e-3)),
    "field string, 300 kg m^2 bit": (_field(300.0), (2.5e-3, 4.0e-3)),
}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--rtol", type=float, default=2e-3, help="bisection's relative bracket")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    results: dict = {}
    for sname, (make, (lo, hi)) in STRINGS.items():
        results[sname] = {}
        for nname, num in NUMERICS.items():
            run_num = dict(num, dt_initial=min(1e-3, num["dt_max"]))

            def made(make=make, run_num=run_num):
                return make().replace(numerics=run_num)

            r = bisect(made, lo, hi, rtol=args.rtol, numerics="default")
            walls = [run["wall_s"] for run in r["runs"]]
            results[sname][nname] = {
                "numerics": num,
                "threshold_a1": r["threshold_a1"],
                "bracket": r["bracket"],
                "median_run_wall_s": sorted(walls)[len(walls) // 2],
                "runs": r["runs"],
            }
            print(f"{sname:32s} {nname:70s} {r['threshold_a1']:.5e}", flush=True)
    for by in results.values():
        ref = next(iter(by.values()))["threshold_a1"]
        for entry in by.values():
            entry["relative_error"] = entry["threshold_a1"] / ref - 1.0
    out = {
        "command": "python pipelines/step_study.py --out data/step_study.json",
        "bisection_rtol": args.rtol,
        "machine": platform.processor() or platform.machine(),
        "wall_s": time.perf_counter() - t0,
        "strings": results,
    }
    text = json.dumps(out, indent=1)
    if args.out:
        args.out.write_text(text + "\n")
    summary = {
        s: {n: round(e["relative_error"], 4) for n, e in by.items()} for s, by in results.items()
    }
    print(json.dumps(summary, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
