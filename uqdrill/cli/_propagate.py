"""``uqdrill propagate``: output law of a QoI for an input law of a1, from a cached sweep."""

from __future__ import annotations

import argparse
import json
from typing import Any

_QOIS = ("bit_speed", "stick_duration", "ssi", "stick_fraction", "stick_slip")
#: The propagation methods (the keys of ``uqdrill.uq.propagate.METHODS``), spelled out here so
#: that building the command line does not import the UQ stack; a test keeps them in sync.
METHODS = ("reweight", "interpolate", "pce", "pce_piecewise", "gp")


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "propagate",
        help="propagate an input law of a1 through a cached sweep (no new simulations)",
        description=(
            "Propagate a moment-matched input law of the friction parameter a1 through a "
            "cached sweep database and print the output law's summary as JSON (speeds in "
            "rad/s and rpm)."
        ),
    )
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--db", help="sweep database (HDF5)")
    source.add_argument(
        "--synthetic",
        type=int,
        metavar="N",
        help="use an analytic synthetic sweep of N points instead of a database (a demo)",
    )
    parser.add_argument(
        "--dist",
        default="lognormal",
        choices=("uniform", "gamma", "lognormal", "truncnormal"),
        help="input law, moment-matched (truncnormal: the max-entropy law for mean and variance)",
    )
    parser.add_argument("--mean", type=float, default=None, help="mean of a1 (m/s); paper's")
    parser.add_argument(
        "--variance", type=float, default=None, help="variance of a1 (m^2/s^2); paper's"
    )
    parser.add_argument("--method", default="interpolate", choices=sorted(METHODS))
    parser.add_argument("--qoi", default="bit_speed", choices=_QOIS)
    parser.add_argument(
        "--truncate", action="store_true", help="condition the input law on the sweep range"
    )
    parser.add_argument("--mass-tol", type=float, default=1e-3)
    parser.add_argument("--plot", metavar="PNG", help="write the PDF and CDF to this image")
    parser.set_defaults(func=run)
    return parser


def _open(args: argparse.Namespace) -> Any:
    if args.synthetic is not None:
        import numpy as np

        from uqdrill.uq import SyntheticSweep

        return SyntheticSweep(np.linspace(1.0e-3, 9.0e-3, args.synthetic))
    from uqdrill.sweep import SweepDatabase

    return SweepDatabase(args.db)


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
    dist = distribution_from_moments(args.dist, mean, variance)
    law = propagate(
        _open(args),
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
    if args.plot:
        _plot(law, args.plot)
        summary["plot"] = args.plot
    print(json.dumps(summary, indent=2))
    return 0
