"""Stick-slip threshold in a1 of the field string against the paper's uniform pipe.

    python pipelines/field_string_threshold.py --out data/field_string_threshold.json

For each string, bisection of direct 100-s simulations on the package's stick-slip flag (a
stick phase after start-up, `StickStats.stick_slip`), from a bracket checked at both ends,
until the bracket is narrower than 0.2 % of a1. Prints and writes JSON; the model-sensitivity
study of `uqdrill reproduce` reads the file. The runs use the numerics of the shipped
databases (`DATABASE_NUMERICS`) unless ``--numerics default``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from uqdrill.params import DATABASE_NUMERICS, field_string_parameters, paper_parameters
from uqdrill.simulation import simulate

ROOT = Path(__file__).resolve().parents[1]
STRINGS = {
    "paper uniform pipe": (paper_parameters, (2.5e-3, 4.0e-3)),
    "field string (2700 m 5-in pipe over 300 m 6.5-in collars)": (
        field_string_parameters,
        (4.0e-3, 5.5e-3),
    ),
}


def bisect(make, lo: float, hi: float, rtol: float = 2e-3, numerics: str = "database") -> dict:
    params = make()
    if numerics == "database":  # as the shipped sweep it is compared with
        params = params.replace(numerics=DATABASE_NUMERICS)
    runs = []

    def flag(a1: float) -> bool:
        t0 = time.perf_counter()
        res = simulate(params.with_a1(a1))
        runs.append(
            {
                "a1": a1,
                "stick_slip": bool(res.stick.stick_slip),
                "ssi": float(res.stick.ssi),
                "wall_s": time.perf_counter() - t0,
            }
        )
        return bool(res.stick.stick_slip)

    if not flag(lo) or flag(hi):
        raise SystemExit(f"bracket [{lo}, {hi}] does not hold the threshold: {runs}")
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        if flag(mid):
            lo = mid
        else:
            hi = mid
    return {"threshold_a1": 0.5 * (lo + hi), "bracket": [lo, hi], "runs": runs}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "data" / "field_string_threshold.json")
    ap.add_argument(
        "--numerics",
        choices=("database", "default"),
        default="database",
        help="database: DATABASE_NUMERICS, as the shipped sweep it is compared with (the "
        "committed file); default: the current NumericsParams defaults",
    )
    args = ap.parse_args(argv)
    result = {"command": " ".join(sys.argv), "numerics": args.numerics}
    for name, (make, (lo, hi)) in STRINGS.items():
        result[name] = bisect(make, lo, hi, numerics=args.numerics)
        print(name, result[name]["threshold_a1"], result[name]["bracket"], flush=True)
    args.out.write_text(json.dumps(result, indent=1))
    print(json.dumps({"written": str(args.out)}))


if __name__ == "__main__":
    main()
