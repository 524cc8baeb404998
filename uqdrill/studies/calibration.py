"""Calibration twin experiments: coverage of the credible interval of ``a1`` and its narrowing.

Each twin holds one database sample out of the surrogate, makes a surface record from its
``top_torque``/``top_speed`` channels with sensor errors (:class:`uqdrill.calibrate.TwinNoise`:
a calibration gain per channel, white noise, dropped samples) and calibrates it with the
matching noise model. The main case (whole analysis window, nominal noise) measures how often
the 90 % credible interval holds the true ``a1``; shorter records and other noise levels show
the posterior narrowing as the record gets longer or the noise smaller. Writes
``calibration_coverage.json``, ``calibration_coverage.png`` (true against inferred ``a1``) and
``calibration_narrowing.csv``.

Run as ``python -m uqdrill.studies.calibration --out DIR [--db PATH] [--small] [--json PATH]``
(the shipped ``data/calibration_coverage.json`` is ``--out <folder> --json
data/calibration_coverage.json``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

from uqdrill.calibrate import TwinNoise
from uqdrill.report import open_database, write_csv, write_json

#: Record lengths (s) of the narrowing check, besides the whole window.
DURATIONS = (20.0, 40.0)
#: Sensor errors of the record-length check: white noise only (a gain error does not average
#: out over a longer record, white noise does).
WHITE_NOISE = TwinNoise(torque_gain_sd=0.0, speed_gain_sd=0.0, white_torque=1500.0, white_speed=0.3)
#: Noise factors of the narrowing check (times the nominal twin noise).
NOISE_FACTORS = (0.5, 2.0)


def main(out_dir: str | Path, db: Any = None, *, small: bool = False) -> dict[str, Any]:
    """Run the twin experiments; ``small`` uses fewer twins and shorter chains."""
    from uqdrill.calibrate import coverage_experiment, plot_coverage_figure

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    db = open_database(db)
    if "top_torque" not in getattr(db, "channels", ()):
        result = {
            "available": False,
            "reason": "the database stores no top_torque/top_speed channels",
            "figures": [],
        }
        write_json(result, out / "calibration_coverage.json")
        return result
    n_main, n_side, n_steps = (6, 4, 400) if small else (24, 12, 1000)
    main_case = coverage_experiment(db, n_twins=n_main, n_steps=n_steps, random_state=1)
    longer = coverage_experiment(
        db,
        n_twins=n_side,
        noise=WHITE_NOISE,
        durations=(*DURATIONS, None),
        n_steps=n_steps,
        random_state=2,
    )
    noisier = coverage_experiment(
        db, n_twins=n_side, noise_factors=NOISE_FACTORS, n_steps=n_steps, random_state=3
    )
    narrowing = []
    for label, exp in (("record length (white noise only)", longer), ("noise", noisier)):
        for c in exp["cases"]:
            narrowing.append({"varied": label, **c})
    fig = plot_coverage_figure(
        main_case["rows"],
        out / "calibration_coverage.png",
        f"{len(main_case['rows'])} twins, coverage of the 90 % interval "
        f"{main_case['cases'][0]['coverage_90']:.0%}",
    )
    write_csv(
        out / "calibration_narrowing.csv",
        ["varied", "duration_s", "noise_factor", "n_twins", "coverage_90", "median_ci90_width"],
        [
            [
                r["varied"],
                r["duration_s"],
                r["noise_factor"],
                r["n_twins"],
                r["coverage_90"],
                r["median_ci90_width"],
            ]
            for r in narrowing
        ],
    )
    result = {
        "command": "python -m uqdrill.studies.calibration --out DIR"
        + (" --small" if small else ""),
        "database": str(getattr(db, "path", "")),
        "small": small,
        "coverage_90": main_case["cases"][0]["coverage_90"],
        "n_twins": main_case["cases"][0]["n_twins"],
        "main": main_case,
        "narrowing": {"cases": narrowing, "details": [longer, noisier]},
        "figures": [Path(fig).name],
    }
    write_json(result, out / "calibration_coverage.json")
    return result


def _cli(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m uqdrill.studies.calibration")
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--db", default=None, help="sweep database (default: the shipped one)")
    parser.add_argument("--small", action="store_true", help="fewer twins, shorter chains")
    parser.add_argument("--json", help="also write the JSON summary to this path")
    args = parser.parse_args(argv)
    result = main(args.out, args.db, small=args.small)
    if args.json:
        write_json(
            {
                **result,
                "command": " ".join(
                    [
                        "python -m uqdrill.studies.calibration",
                        *(argv if argv is not None else sys.argv[1:]),
                    ]
                ),
            },
            args.json,
        )
    print(
        f"coverage of the 90 % interval: {result.get('coverage_90')} over "
        f"{result.get('n_twins')} twins; wrote {args.out}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(_cli())
