"""``uqdrill propagate``: output law of a QoI for an input law of a1, from a cached sweep."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from uqdrill.cli._common import (
    CommandFailure,
    UsageError,
    add_command,
    check_input_file,
    check_output_file,
    describe,
    usage_errors,
)

_QOIS = ("bit_speed", "stick_duration", "ssi", "stick_fraction", "stick_slip")
#: The propagation methods (the keys of ``uqdrill.uq.propagate.METHODS``), spelled out here so
#: that building the command line does not import the UQ stack; a test keeps them in sync.
METHODS = ("reweight", "interpolate", "pce", "pce_piecewise", "gp")
#: The paper's moments of a1 (``uqdrill.uq.PAPER_MEAN``, ``PAPER_VARIANCE``) for the help text,
#: spelled out for the same reason; the same test keeps them in sync.
PAPER_MOMENTS = (3.429e-3, 7.9474e-7)
#: File types ``--out`` writes, by suffix.
OUT_SUFFIXES = (".csv", ".nc")


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    parser = add_command(
        subparsers,
        "propagate",
        help="propagate an input law of a1 through a cached sweep (no new simulations)",
        description=(
            "Propagate a moment-matched input law of the friction parameter a1 through a "
            "cached sweep database and print the output law's summary as JSON (speeds in "
            "rad/s and rpm). One of --db and --synthetic is required."
        ),
    )
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument(
        "--db",
        metavar="PATH.h5",
        help="sweep database (HDF5), e.g. "
        "the shipped paper_sweep.h5 (default: none, give --db or --synthetic)",
    )
    source.add_argument(
        "--synthetic",
        type=int,
        metavar="N",
        help="use an analytic synthetic sweep of N >= 2 points instead of a database, a demo "
        "(default: none)",
    )
    parser.add_argument(
        "--dist",
        default="lognormal",
        choices=("uniform", "gamma", "lognormal", "truncnormal"),
        help="input law of a1, moment-matched (truncnormal: the max-entropy law for the mean "
        "and variance)",
    )
    parser.add_argument(
        "--mean",
        type=float,
        default=None,
        metavar="M",
        help=f"mean of a1, m/s (default: the paper's, {PAPER_MOMENTS[0]:g})",
    )
    parser.add_argument(
        "--variance",
        type=float,
        default=None,
        metavar="V",
        help=f"variance of a1, m^2/s^2 (default: the paper's, {PAPER_MOMENTS[1]:g})",
    )
    parser.add_argument(
        "--method", default="interpolate", choices=METHODS, help="propagation method"
    )
    parser.add_argument("--qoi", default="bit_speed", choices=_QOIS, help="quantity of interest")
    parser.add_argument(
        "--truncate",
        action="store_true",
        help="condition the input law on the sweep range (needed when more than --mass-tol "
        "of it lies outside)",
    )
    parser.add_argument(
        "--mass-tol",
        type=float,
        default=1e-3,
        metavar="P",
        help="largest input probability outside the sweep range accepted without --truncate",
    )
    parser.add_argument(
        "--out",
        metavar="LAW.csv",
        help="also write the output law: .csv (one row per support point: value, probability, "
        "cdf, kind, label, qoi, unit, method) or .nc "
        "(netCDF of PropagatedDistribution.to_xarray(), needs xarray) (default: not written)",
    )
    parser.add_argument(
        "--plot", metavar="PNG", help="write the PDF and CDF to this image (default: no image)"
    )
    parser.set_defaults(func=run)
    return parser


def _open(args: argparse.Namespace) -> Any:
    if args.synthetic is not None:
        import numpy as np

        from uqdrill.uq import SyntheticSweep

        if args.synthetic < 2:
            raise UsageError(
                f"--synthetic {args.synthetic}: a sweep needs at least 2 points",
                "give --synthetic N with N >= 2, e.g. 120",
            )
        return SyntheticSweep(np.linspace(1.0e-3, 9.0e-3, args.synthetic))
    path = check_input_file(args.db, "--db", "sweep database")
    from uqdrill.sweep import SweepDatabase, SweepError

    try:
        return SweepDatabase(path)
    except (SweepError, OSError) as exc:
        raise UsageError(
            f"--db: {describe(exc)}", "give a sweep database written by `uqdrill sweep`"
        ) from exc


def _plot(law: Any, path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    edges, density = law.histogram()
    fig, (ax_pdf, ax_cdf) = plt.subplots(1, 2, figsize=(9, 3.5))
    ax_pdf.stairs(density, edges, fill=True, alpha=0.6, label="continuous part")
    for value, prob in law.atoms:
        ax_pdf.axvline(value, color="k", lw=1)
        ax_pdf.annotate(f"atom {prob:.3f}", (value, 0), xytext=(3, 10), textcoords="offset points")
    y = np.linspace(law.support[0], law.support[-1], 2000)
    ax_cdf.step(y, law.cdf(y), where="post")
    for ax, title in ((ax_pdf, "PDF"), (ax_cdf, "CDF")):
        ax.set_xlabel(f"{law.qoi} ({law.unit})")
        ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _check_out(path: str) -> Path:
    if Path(path).suffix not in OUT_SUFFIXES:
        raise UsageError(
            f"--out {path}: unknown file type {Path(path).suffix or '(none)'}",
            "name the file with .csv or .nc",
        )
    return check_output_file(path, "--out")


def run(args: argparse.Namespace) -> int:
    from uqdrill.uq import (
        PAPER_MEAN,
        PAPER_VARIANCE,
        RPM_PER_RAD_S,
        distribution_from_moments,
        propagate,
    )

    mean = PAPER_MEAN if args.mean is None else args.mean
    variance = PAPER_VARIANCE if args.variance is None else args.variance
    with usage_errors("give a positive --mean and --variance (m/s and m^2/s^2)"):
        dist = distribution_from_moments(args.dist, mean, variance)
    db = _open(args)
    out = _check_out(args.out) if args.out else None  # inputs first, then the outputs
    plot = check_output_file(args.plot, "--plot") if args.plot else None
    with usage_errors(
        "the message says what the sweep lacks: a longer or wider sweep, --truncate, another "
        "--qoi or --method",
        errors=(ValueError, KeyError),
    ):
        law = propagate(
            db,
            dist,
            args.qoi,
            args.method,
            truncate=args.truncate,
            mass_tol=args.mass_tol,
        )
    summary = law.summary()
    summary["input"] = {"dist": args.dist, "mean": mean, "variance": variance}
    if law.unit == "rad/s":
        summary["rpm"] = law.scaled(RPM_PER_RAD_S, "rpm").summary()
    try:
        if out is not None:
            if out.suffix == ".nc":
                law.to_xarray().to_netcdf(out)
            else:
                law.to_csv(out)
            summary["out"] = str(out)
        if plot is not None:
            _plot(law, str(plot))
            summary["plot"] = str(plot)
    except ImportError as exc:
        raise UsageError(describe(exc), "install xarray, or write --out as .csv") from exc
    except OSError as exc:
        raise CommandFailure(f"cannot write: {describe(exc)}", "choose another path") from exc
    print(json.dumps(summary, indent=2))
    return 0
