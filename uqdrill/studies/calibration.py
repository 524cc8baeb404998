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

N-D (``--nd``): twins of the three-axis database ``data/nd_sweep_adaptive.h5`` (a1, a5, WOB).
Each record is a *new simulation* with the real solver at a hidden point of the box (a
scrambled Sobol design over its inner 90 %, none of them a database sample), with sensor
errors; ``a1`` and ``a5`` are inferred jointly, conditioned on the true WOB (the driller knows
it). Three cases share the simulations: the nominal twin noise (torque gain 3 %), a precise
torque sensor (gain 0.5 %), which shows how far ``a5``, a constant torque offset of a few per
cent, can be resolved, and ``a1`` with the WOB inferred jointly (conditioned on the true
``a5``), for a rig whose weight on bit is not trusted. The runs are cached in
``DIR/nd_twin_runs.npz`` (a rerun simulates only the missing ones; ``--simulate-only`` stops
after them, to run the simulations in short batches). Writes ``calibration_coverage_nd.json``
and ``calibration_coverage_nd*.png``; the shipped ``data/calibration_coverage_nd.json`` is
``--nd --out <folder> --json data/calibration_coverage_nd.json``.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Any

import numpy as np

from uqdrill._data import data_dir
from uqdrill._io import write_csv, write_json
from uqdrill._types import ParamsReader
from uqdrill.calibrate import TwinNoise
from uqdrill.studies._common import DatabaseArg, open_database

#: Record lengths (s) of the narrowing check, besides the whole window.
DURATIONS = (20.0, 40.0)
#: Sensor errors of the record-length check: white noise only (a gain error does not average
#: out over a longer record, white noise does).
WHITE_NOISE = TwinNoise(torque_gain_sd=0.0, speed_gain_sd=0.0, white_torque=1500.0, white_speed=0.3)
#: Noise factors of the narrowing check (times the nominal twin noise).
NOISE_FACTORS = (0.5, 2.0)


def main(out_dir: str | Path, db: DatabaseArg = None, *, small: bool = False) -> dict[str, Any]:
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


#: The N-D database of the twins.
ND_DATABASE = "nd_sweep_adaptive.h5"
#: Parameters inferred in the main N-D twins (the rest conditioned on).
ND_INFER = ("a1", "a5")
#: Number of N-D twins, the seed of their Sobol design, the share of each axis' range kept
#: away from its ends.
ND_TWINS = 24
ND_SEED = 12
ND_MARGIN = 0.05
#: The N-D cases: name -> (twin noise, parameters inferred).
ND_CASES = {
    "nominal": (TwinNoise(), ND_INFER),
    "precise_torque": (TwinNoise(torque_gain_sd=0.005), ND_INFER),
    "a1_and_wob": (TwinNoise(), ("a1", "wob")),
}


def nd_truths(space: Any, n: int = ND_TWINS, seed: int = ND_SEED) -> np.ndarray:
    """``(n, D)`` hidden points: a scrambled Sobol design over the inner part of the box."""
    from scipy.stats import qmc

    m = 1 << max(int(n - 1).bit_length(), 0)  # a power of 2, the first n points kept
    u = qmc.Sobol(space.dim, scramble=True, seed=seed).random(m)[:n]
    u = ND_MARGIN + (1.0 - 2.0 * ND_MARGIN) * u
    return np.asarray(space.from_unit(u), dtype=float)


def simulate_nd_twins(
    db: ParamsReader, truths: np.ndarray, cache: Path, *, limit: int | None = None
) -> list[dict[str, Any]]:
    """The solver's runs at ``truths``, cached in ``cache`` (npz; missing ones simulated,
    at most ``limit`` of them in this call)."""
    from uqdrill.calibrate import simulate_surface

    runs: dict[int, dict[str, Any]] = {}
    if cache.exists():
        with np.load(cache) as f:
            for i in range(truths.shape[0]):
                key = f"run{i}"
                if f"{key}_point" in f and np.allclose(f[f"{key}_point"], truths[i]):
                    runs[i] = {
                        "t": f[f"{key}_t"],
                        "top_torque": f[f"{key}_torque"],
                        "top_speed": f[f"{key}_speed"],
                        "stick_slip": bool(f[f"{key}_stick"]),
                        "wall_time_s": float(f[f"{key}_wall"]),
                    }
    done = 0
    for i in range(truths.shape[0]):
        if i in runs or (limit is not None and done >= limit):
            continue
        runs[i] = simulate_surface(db, truths[i])
        done += 1
        arrays = {}
        for j, r in runs.items():
            arrays.update(
                {
                    f"run{j}_point": truths[j],
                    f"run{j}_t": r["t"],
                    f"run{j}_torque": r["top_torque"],
                    f"run{j}_speed": r["top_speed"],
                    f"run{j}_stick": np.array(r["stick_slip"]),
                    f"run{j}_wall": np.array(r["wall_time_s"]),
                }
            )
        np.savez_compressed(cache, **arrays)
        print(
            f"simulated twin {i} at {truths[i].tolist()} ({runs[i]['wall_time_s']:.1f} s)",
            flush=True,
        )
    return [runs[i] for i in sorted(runs)]


def main_nd(
    out_dir: str | Path,
    db: ParamsReader | str | os.PathLike[str] | None = None,
    *,
    n_twins: int = ND_TWINS,
    n_steps: int = 1000,
    simulate_only: bool = False,
    limit: int | None = None,
) -> dict[str, Any]:
    """The N-D twin experiments (see the module docstring)."""
    from uqdrill.calibrate import (
        coverage_experiment_nd,
        database_window,
        fit_nd_surrogate,
        plot_coverage_nd_figure,
    )

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    db = open_database(db if db is not None else data_dir() / ND_DATABASE)
    truths = nd_truths(db.space, n_twins)
    runs = simulate_nd_twins(db, truths, out / "nd_twin_runs.npz", limit=limit)
    if simulate_only or len(runs) < n_twins:
        return {"simulated": len(runs), "of": n_twins}
    space = db.space
    stats = ("torque_mean", "torque_std", "speed_mean", "speed_std")
    surrogates: dict[tuple[str, ...], Any] = {}
    cases = {}
    figures = []
    for k, (name, (noise, infer)) in enumerate(ND_CASES.items()):
        if infer not in surrogates:
            first = {
                n: float(truths[0, space.names.index(n)]) for n in space.names if n not in infer
            }
            surrogates[infer] = fit_nd_surrogate(
                db, stats, infer=infer, fixed=first, window=database_window(db, None)
            )
        cases[name] = coverage_experiment_nd(
            db,
            truths,
            runs,
            infer=infer,
            noise=noise,
            n_steps=n_steps,
            random_state=10 + k,
            surrogate=surrogates[infer],
        )
        print(name, {n: v["coverage_90"] for n, v in cases[name]["per_parameter"].items()})
        if name == "precise_torque":
            continue
        case = cases[name]
        units = [str(space.axis(n).units) for n in infer]
        cover = ", ".join(f"{n} {case['per_parameter'][n]['coverage_90']:.0%}" for n in infer)
        fixed = ", ".join(case["conditioned_on"])
        stem = "calibration_coverage_nd" + ("" if name == "nominal" else f"_{name}")
        figures.append(
            plot_coverage_nd_figure(
                case["rows"],
                list(infer),
                units,
                out / f"{stem}.png",
                f"{case['n_twins']} N-D twins (new simulations), nominal noise, conditioned on "
                f"{fixed}; coverage of the 90 % intervals: {cover}",
            )
        )
    result = {
        "command": "python -m uqdrill.studies.calibration --nd --out DIR",
        "database": str(getattr(db, "path", "")),
        "truths": truths.tolist(),
        "axes": list(space.names),
        "simulation_wall_time_s": [r["wall_time_s"] for r in runs],
        "twin_stick_slip": [r["stick_slip"] for r in runs],
        "cases": cases,
        "figures": [Path(f).name for f in figures],
    }
    write_json(result, out / "calibration_coverage_nd.json")
    return result


def _cli(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m uqdrill.studies.calibration")
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--db", default=None, help="sweep database (default: the shipped one)")
    parser.add_argument("--small", action="store_true", help="fewer twins, shorter chains")
    parser.add_argument("--json", help="also write the JSON summary to this path")
    parser.add_argument("--nd", action="store_true", help="the N-D twins (new simulations)")
    parser.add_argument("--simulate-only", action="store_true", help="N-D: only simulate")
    parser.add_argument("--limit", type=int, help="N-D: simulate at most this many now")
    parser.add_argument("--n-twins", type=int, default=ND_TWINS, help="N-D: number of twins")
    args = parser.parse_args(argv)
    if args.nd:
        result = main_nd(
            args.out,
            args.db,
            n_twins=args.n_twins,
            simulate_only=args.simulate_only,
            limit=args.limit,
        )
        if "cases" not in result:
            print(f"simulated {result['simulated']} of {result['of']} twins")
            return 0
        if args.json:
            cmd = " ".join(
                [
                    "python -m uqdrill.studies.calibration",
                    *(argv if argv is not None else sys.argv[1:]),
                ]
            )
            write_json({**result, "command": cmd}, args.json)
        for name, case in result["cases"].items():
            print(name, {n: v["coverage_90"] for n, v in case["per_parameter"].items()})
        return 0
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
