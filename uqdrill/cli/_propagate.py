"""``uqdrill propagate``: output law of a QoI for an input law, from a cached sweep.

Two forms: ``--dist/--mean/--variance`` (a moment-matched law of ``a1`` through a 1-D sweep,
the methods of `uqdrill.uq.propagate`, a JSON summary) and ``--law NAME=... [--at NAME=VALUE]``
(a joint law over the axes of any sweep database, `uqdrill.uq.propagate_nd`, a summary in
sentences).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from uqdrill.cli._common import (
    CommandFailure,
    UsageError,
    add_command,
    check_output_file,
    describe,
    usage_errors,
)
from uqdrill.cli._laws import LAW_FAMILIES, build_law, open_database

_QOIS = ("bit_speed", "stick_duration", "ssi", "stick_fraction", "stick_slip")
#: QoIs of the ``--law`` form: the pooled bit speed, the stick-phase durations and the scalar
#: QoIs of ``uqdrill.uq._nd.SCALAR_QOIS`` (spelled out so that the parser does not import the
#: UQ stack; a test keeps them in sync).
ND_QOIS = (
    "bit_speed",
    "stick_duration",
    "mean_bit_speed",
    "ssi",
    "stick_fraction",
    "mean_stick_duration",
    "rop",
    "stick_slip",
    "sustained_stick_slip",
)
#: Methods of the ``--law`` form (``uqdrill.uq._nd.ND_METHODS``).
ND_METHODS = ("gp", "pce")
#: The propagation methods (the keys of ``uqdrill.uq.propagate.METHODS``), spelled out here so
#: that building the command line does not import the UQ stack; a test keeps them in sync.
METHODS = ("reweight", "interpolate", "pce", "pce_piecewise", "gp")
#: The paper's moments of a1 (``uqdrill.uq.PAPER_MEAN``, ``PAPER_VARIANCE``) for the help text,
#: spelled out for the same reason; the same test keeps them in sync.
PAPER_MOMENTS = (3.429e-3, 7.9474e-7)
#: File types ``--out`` writes, by suffix.
OUT_SUFFIXES = (".csv", ".nc")


_EPILOG = """\
Examples:
  uqdrill propagate --db data/paper_sweep.h5 --dist gamma --out law.csv
  uqdrill propagate --db nd.h5 --law a1=lognormal:mean=3.429e-3,variance=7.9474e-7 \\
      --law wob=normal:mean=100kN,std=5kN --qoi stick_slip
  uqdrill propagate --db map.h5 --law a1=samples:a1_measured.csv#a1 --at rpm=100rpm \\
      --qoi bit_speed --out law.csv
"""


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    parser = add_command(
        subparsers,
        "propagate",
        help="propagate an input law of a1 through a cached sweep (no new simulations)",
        description=(
            "Propagate an input law through a cached sweep database (no new simulations). "
            "1-D form: a moment-matched law of the friction parameter a1 (--dist, --mean, "
            "--variance), the output law's summary printed as JSON (speeds in rad/s and rpm). "
            "N-D form (any database, also a 1-D one): a joint law of the database's uncertain "
            "axes (--law, repeated), the other axes fixed (--at), the summary printed as "
            "sentences (mean with its error band, P(stick-slip) with its error, input mass "
            "outside the sweep). One of --db and --synthetic is required."
        ),
        epilog=_EPILOG,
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
        default=None,
        choices=("uniform", "gamma", "lognormal", "truncnormal"),
        help="1-D form: input law of a1, moment-matched (truncnormal: the max-entropy law for "
        "the mean and variance) (default: lognormal)",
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
        "--method",
        default=None,
        choices=METHODS,
        help="propagation method; the --law form takes gp or pce (the regressor of the "
        "regime-split surrogate) (default: interpolate, gp with --law)",
    )
    parser.add_argument(
        "--qoi",
        default="bit_speed",
        choices=tuple(dict.fromkeys(_QOIS + ND_QOIS)),
        metavar="QOI",
        help="quantity of interest; 1-D form: "
        + ", ".join(_QOIS)
        + "; --law form: "
        + ", ".join(ND_QOIS)
        + " (bit_speed is the pooled bit speed)",
    )
    parser.add_argument(
        "--law",
        action="append",
        default=[],
        metavar="NAME=SPEC",
        help="N-D form: input law of one uncertain axis, repeated for each: "
        "NAME=FAMILY:mean=M,variance=V (or mean=M,std=S; mean and std may carry units, "
        "e.g. wob=normal:mean=100kN,std=5kN) with FAMILY one of "
        + ", ".join(LAW_FAMILIES)
        + " (moment-matched), or NAME=samples:FILE.csv[#column] (a law from measured values "
        "in SI units: the first numeric column, or the named one); NAME is an axis of the "
        "database, its path or a short name (default: none, the 1-D form)",
    )
    parser.add_argument(
        "--at",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="N-D form: fix an axis (every design axis, and uncertain ones without a --law) "
        "at VALUE, in SI or with units (wob=100kN, rpm=120rpm) (default: none)",
    )
    parser.add_argument(
        "--correlation",
        action="append",
        default=[],
        metavar="NAME1,NAME2=RHO",
        help="N-D form: correlation of the normal scores of two --law axes (a Gaussian "
        "copula), repeated for each pair (default: independent)",
    )
    parser.add_argument(
        "--samples-method",
        default="kde",
        choices=("kde", "fit"),
        help="N-D form: how a samples: law is built, a bounded kernel density (kde) or the "
        "best-fitting of a few families by AIC (fit)",
    )
    parser.add_argument(
        "--draws",
        type=int,
        default=4000,
        metavar="N",
        help="N-D form: draws of the input law",
    )
    parser.add_argument(
        "--seed", type=int, default=0, metavar="S", help="N-D form: seed of the draws"
    )
    parser.add_argument(
        "--json",
        action="store_true",
        help="N-D form: print the summary as JSON instead of sentences",
    )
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
    return open_database(args.db)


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


def _nd_form(args: argparse.Namespace) -> bool:
    """Whether ``args`` asks for the ``--law`` form (the 1-D options then may not be given)."""
    if not (args.law or args.at or args.correlation):
        return False
    given = [
        option
        for option, value in (
            ("--dist", args.dist),
            ("--mean", args.mean),
            ("--variance", args.variance),
            ("--synthetic", args.synthetic),
        )
        if value is not None
    ]
    if given:
        raise UsageError(
            f"{', '.join(given)}: option{'s' if len(given) > 1 else ''} of the 1-D form, "
            "not of the --law form",
            "describe the input law with --law NAME=FAMILY:mean=M,variance=V only, and give --db",
        )
    return True


def run(args: argparse.Namespace) -> int:
    if _nd_form(args):
        return _run_nd(args)
    return _run_1d(args)


def _run_1d(args: argparse.Namespace) -> int:
    from uqdrill.uq import (
        PAPER_MEAN,
        PAPER_VARIANCE,
        RPM_PER_RAD_S,
        distribution_from_moments,
        propagate,
    )

    kind = args.dist or "lognormal"
    method = args.method or "interpolate"
    if args.qoi not in _QOIS:
        raise UsageError(
            f"--qoi {args.qoi} is a QoI of the --law form",
            f"choose one of {', '.join(_QOIS)}, or give the input law with --law",
        )
    mean = PAPER_MEAN if args.mean is None else args.mean
    variance = PAPER_VARIANCE if args.variance is None else args.variance
    with usage_errors("give a positive --mean and --variance (m/s and m^2/s^2)"):
        dist = distribution_from_moments(kind, mean, variance)
    db = _open(args)
    space = getattr(db, "space", None)
    if space is not None and space.dim > 1:
        raise UsageError(
            f"--db {args.db}: an N-D database (axes {', '.join(space.names)}) needs a joint "
            "input law",
            "give --law NAME=FAMILY:mean=M,variance=V for each uncertain axis and --at "
            "NAME=VALUE for the others",
        )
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
            method,
            truncate=args.truncate,
            mass_tol=args.mass_tol,
        )
    summary = law.summary()
    summary["input"] = {"dist": kind, "mean": mean, "variance": variance}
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


def _fmt(value: float) -> str:
    return f"{value:.4g}"


def _law_text(args: argparse.Namespace, fixed: dict[str, float], space: Any) -> str:
    laws = "; ".join(args.law)
    at = ", ".join(f"{n} = {_fmt(v)} {space.axis(n).units}".rstrip() for n, v in fixed.items())
    return f"{laws}" + (f"; at {at}" if at else "")


def _nd_sentences(
    law: Any, stick: Any, args: argparse.Namespace, fixed: dict[str, float], db: Any
) -> list[str]:
    """The summary of the ``--law`` form as sentences."""
    from uqdrill.uq import RPM_PER_RAD_S

    info = law.info
    unit = f" {law.unit}" if law.unit and law.unit != "1" else ""
    lines = [
        f"{args.qoi} under {_law_text(args, fixed, db.space)} ({len(db)} sweep samples, "
        f"{args.draws} draws, method {law.method}):"
    ]
    if "probability" in info:
        lines.append(
            f"  P({args.qoi}) = {_fmt(info['probability'])} +/- "
            f"{_fmt(info['probability_error'])} (one standard error: surrogate "
            f"{_fmt(info['surrogate_error'])}, finite draws {_fmt(info['sampling_error'])})."
        )
    else:
        mean = f"  mean {_fmt(law.mean)}{unit}"
        if law.unit == "rad/s":
            mean += f" ({_fmt(law.mean * RPM_PER_RAD_S)} rpm)"
        if "mean_error" in info:
            mean += (
                f" +/- {_fmt(info['mean_error'])}{unit} (one standard error: surrogate "
                f"{_fmt(info['surrogate_error'])}, finite draws {_fmt(info['sampling_error'])})"
            )
        q05, q95 = law.quantile([0.05, 0.95])
        lines.append(f"{mean}; 5-95 % range [{_fmt(q05)}, {_fmt(q95)}]{unit}.")
        if "ks_error" in info:
            verdict = "resolved" if info.get("resolved") else "NOT resolved by the database"
            lines.append(
                f"  surrogate error: KS distance of the whole law about {_fmt(info['ks_error'])}"
                f" (K-fold jackknife of its CDF): {verdict}."
            )
        elif "cv_ks" in info:
            lines.append(
                f"  surrogate error: cross-validated KS distance {_fmt(info['cv_ks'])} of one "
                "sample's conditional law."
            )
        elif "cv_rmse" in info:
            lines.append(f"  surrogate error: cross-validated RMSE {_fmt(info['cv_rmse'])}{unit}.")
    if stick is not None:
        s_info = stick.info
        lines.append(
            f"  P(stick-slip) = {_fmt(s_info['probability'])} +/- "
            f"{_fmt(s_info['probability_error'])} (one standard error)."
        )
    outside = law.mass_outside
    what = (
        "the draws are taken inside the box, so the output law is conditioned on it"
        if outside > 0
        else "the whole law lies inside the sweep"
    )
    lines.append(f"  input probability outside the sweep's box: {_fmt(outside)} ({what}).")
    return lines


def _run_nd(args: argparse.Namespace) -> int:
    """The ``--law`` form: `uqdrill.uq.propagate_nd` over the database's space."""
    if args.db is None:
        raise UsageError("--law needs --db", "give the sweep database with --db PATH.h5")
    if args.qoi not in ND_QOIS:
        raise UsageError(
            f"--qoi {args.qoi} is not a QoI of the --law form",
            f"choose one of {', '.join(ND_QOIS)}",
        )
    method = args.method or "gp"
    if method not in ND_METHODS:
        raise UsageError(
            f"--method {method} is a method of the 1-D form",
            f"with --law choose one of {', '.join(ND_METHODS)}",
        )
    if args.draws < 10:
        raise UsageError(f"--draws {args.draws}: too few", "give --draws 10 or more")
    db = open_database(args.db)
    law, fixed = build_law(
        db.space,
        args.law,
        at_texts=args.at,
        correlation_texts=args.correlation,
        samples_method=args.samples_method,
    )
    out = _check_out(args.out) if args.out else None  # inputs first, then the outputs
    plot = check_output_file(args.plot, "--plot") if args.plot else None
    from uqdrill.uq import PooledChannel, StickDurations
    from uqdrill.uq._propagate_nd import propagate_nd

    qoi: Any = {"bit_speed": PooledChannel("bit_speed"), "stick_duration": StickDurations()}.get(
        args.qoi, args.qoi
    )
    options = dict(
        method=method,
        design_point=fixed,
        n_draws=args.draws,
        random_state=args.seed,
        mass_tol=args.mass_tol,
        truncate=args.truncate,
    )
    with usage_errors(
        "the message says what to change: a wider or denser sweep, --truncate, other laws",
        errors=(ValueError, KeyError),
    ):
        result = propagate_nd(db, law, qoi, **options)
        stick = None if args.qoi == "stick_slip" else propagate_nd(db, law, "stick_slip", **options)
    try:
        if out is not None:
            if out.suffix == ".nc":
                result.to_xarray().to_netcdf(out)
            else:
                result.to_csv(out)
        if plot is not None:
            _plot(result, str(plot))
    except ImportError as exc:
        raise UsageError(describe(exc), "install xarray, or write --out as .csv") from exc
    except OSError as exc:
        raise CommandFailure(f"cannot write: {describe(exc)}", "choose another path") from exc
    if args.json:
        summary = result.summary()
        summary["info"] = {k: v for k, v in result.info.items() if _plain(v)}
        summary["input"] = {"law": list(args.law), "at": fixed, "correlation": args.correlation}
        if stick is not None:
            summary["stick_slip"] = {k: stick.info[k] for k in ("probability", "probability_error")}
        for key, path in (("out", out), ("plot", plot)):
            if path is not None:
                summary[key] = str(path)
        print(json.dumps(summary, indent=2))
        return 0
    lines = _nd_sentences(result, stick, args, fixed, db)
    for what, path in (("the output law", out), ("the plot", plot)):
        if path is not None:
            lines.append(f"  wrote {what} to {path}.")
    print("\n".join(lines))
    return 0


def _plain(value: Any) -> bool:
    return isinstance(value, str | int | float | bool) or value is None
