"""``uqdrill sweep``: run (or resume) an ``a1`` sweep into an HDF5 database."""

from __future__ import annotations

import argparse
import dataclasses
import shlex
import sys
from typing import Any

import numpy as np

_EPILOG = """\
Rerunning the same command resumes: only samples missing from the file are computed.
Examples:
  uqdrill sweep --a1 0:0.02:201 --refine --out data/sweep_paper.h5
  uqdrill sweep --params my.toml --a1 0.001:0.008:50 --out s.h5 --dask tcp://head:8786
"""


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``uqdrill sweep``."""
    parser = subparsers.add_parser(
        "sweep",
        help="run or resume an a1 sweep into an HDF5 database",
        description="Simulate the drill-string over a grid of the Tucker-Wang parameter a1 and "
        "cache every sample in an HDF5 database (resumable, parallel, optional refinement "
        "at the stick-slip threshold).",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "--params",
        metavar="FILE.toml",
        help="parameter file (default: the paper's set, paper_parameters())",
    )
    parser.add_argument(
        "--a1",
        required=True,
        metavar="START:STOP:N",
        help="N evenly spaced a1 values from START to STOP inclusive, m/s",
    )
    parser.add_argument("--out", required=True, metavar="PATH.h5", help="database file")
    parser.add_argument(
        "--refine",
        action="store_true",
        help="then bisect where stick-slip starts/stops and densify where "
        "derived quantities are steep",
    )
    parser.add_argument(
        "--a1-tol",
        type=float,
        default=1e-6,
        metavar="DA1",
        help="refinement: threshold bracket width to reach, m/s (default 1e-6)",
    )
    parser.add_argument(
        "--max-refine",
        type=int,
        default=64,
        metavar="N",
        help="refinement: at most N added samples (default 64)",
    )
    parser.add_argument(
        "--workers", type=int, metavar="N", help="parallel workers (default: all cores)"
    )
    parser.add_argument(
        "--executor",
        choices=("process", "thread", "serial"),
        default="process",
        help="local pool kind (default process); --dask overrides it",
    )
    parser.add_argument(
        "--dask",
        metavar="ADDRESS",
        nargs="?",
        const="local",
        help="run on a Dask scheduler at ADDRESS (e.g. tcp://host:8786); "
        "without ADDRESS, on a local Dask cluster",
    )
    parser.add_argument(
        "--retry-failed", action="store_true", help="rerun samples whose earlier attempt failed"
    )
    parser.add_argument(
        "--t-end",
        type=float,
        metavar="T",
        help="simulated time per sample, s (sets numerics.t_end)",
    )
    parser.add_argument(
        "--float32",
        action="store_true",
        help="store the channels of a new file as float32 (half the size)",
    )
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)
    return parser


def parse_grid(text: str) -> np.ndarray:
    """``"START:STOP:N"`` -> ``numpy.linspace(START, STOP, N)``."""
    parts = text.split(":")
    try:
        if len(parts) != 3:
            raise ValueError
        start, stop, n = float(parts[0]), float(parts[1]), int(parts[2])
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected START:STOP:N (e.g. 0:0.02:201), got {text!r}"
        ) from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"N must be at least 1, got {n}")
    return np.linspace(start, stop, n)


def command_line(args: argparse.Namespace) -> str:
    """The canonical command line of ``args``, as stored in the database."""
    words = ["uqdrill", "sweep"]
    if args.params:
        words += ["--params", args.params]
    words += ["--a1", args.a1, "--out", args.out]
    if args.refine:
        words += ["--refine", "--a1-tol", repr(args.a1_tol), "--max-refine", str(args.max_refine)]
    if args.t_end is not None:
        words += ["--t-end", repr(args.t_end)]
    if args.retry_failed:
        words.append("--retry-failed")
    if args.float32:
        words.append("--float32")
    return shlex.join(words)


def run(args: argparse.Namespace) -> int:
    """Run the sweep of ``args``; exit code 0 when no sample failed, 1 otherwise, 2 on errors."""
    from uqdrill.params import load_toml, paper_parameters
    from uqdrill.sweep import SweepError, refine_sweep, run_sweep

    try:
        a1 = parse_grid(args.a1)
    except argparse.ArgumentTypeError as exc:
        print(f"uqdrill sweep: error: --a1: {exc}", file=sys.stderr)
        return 2
    params = load_toml(args.params) if args.params else paper_parameters()
    if args.t_end is not None:
        params = dataclasses.replace(
            params, numerics=dataclasses.replace(params.numerics, t_end=args.t_end)
        )
    executor, address = (
        ("dask", None if args.dask == "local" else args.dask)
        if args.dask
        else (args.executor, None)
    )
    options = dict(
        workers=args.workers,
        executor=executor,
        dask_address=address,
        progress=not args.no_progress,
        command=command_line(args),
    )
    try:
        summary = run_sweep(
            params,
            a1,
            args.out,
            retry_failed=args.retry_failed,
            dtype="float32" if args.float32 else "float64",
            **options,
        )
        if args.refine:
            summary = summary.then(
                refine_sweep(
                    params, args.out, a1_tol=args.a1_tol, max_new_points=args.max_refine, **options
                )
            )
    except SweepError as exc:
        print(f"uqdrill sweep: error: {exc}", file=sys.stderr)
        return 2
    print(summary)
    if summary.failures:
        print(
            "some samples failed (recorded in the file, not stored as data); rerun with "
            "--retry-failed to try them again",
            file=sys.stderr,
        )
        return 1
    return 0
