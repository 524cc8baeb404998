"""``uqdrill sweep``: run (or resume) an ``a1`` sweep into an HDF5 database."""

from __future__ import annotations

import argparse
import shlex
import sys
from typing import Any

import numpy as np

from uqdrill.cli._common import (
    UsageError,
    add_command,
    check_input_file,
    check_output_file,
    describe,
    usage_errors,
)

_EPILOG = """\
Rerunning the same command resumes: only samples missing from the file are computed.
Examples:
  uqdrill sweep --a1 0:0.02:201 --refine --out data/sweep_paper.h5
  uqdrill sweep --params my.toml --a1 0.001:0.008:50 --out s.h5 --dask tcp://head:8786
"""


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``uqdrill sweep``."""
    parser = add_command(
        subparsers,
        "sweep",
        help="run or resume an a1 sweep into an HDF5 database",
        description="Simulate the drill-string over a grid of the Tucker-Wang parameter a1 and "
        "cache every sample in an HDF5 database (resumable, parallel, optional refinement "
        "at the stick-slip threshold).",
        epilog=_EPILOG,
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
        help="N evenly spaced a1 values from START to STOP inclusive, m/s (START <= STOP)",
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
        help="refinement: threshold bracket width to reach, m/s",
    )
    parser.add_argument(
        "--max-refine",
        type=int,
        default=64,
        metavar="N",
        help="refinement: at most N added samples",
    )
    parser.add_argument(
        "--workers", type=int, metavar="N", help="parallel workers (default: all cores)"
    )
    parser.add_argument(
        "--executor",
        choices=("process", "thread", "serial"),
        default="process",
        help="local pool kind; --dask overrides it",
    )
    parser.add_argument(
        "--dask",
        metavar="ADDRESS",
        nargs="?",
        const="local",
        help="run on a Dask scheduler at ADDRESS (e.g. tcp://host:8786); "
        "without ADDRESS, on a local Dask cluster (default: no Dask, see --executor)",
    )
    parser.add_argument(
        "--retry-failed", action="store_true", help="rerun samples whose earlier attempt failed"
    )
    parser.add_argument(
        "--t-end",
        type=float,
        metavar="T",
        help="simulated time per sample, s (sets numerics.t_end; default: the parameter file's)",
    )
    parser.add_argument(
        "--analysis-start",
        type=float,
        metavar="T0",
        help="start of the stick-phase analysis window, s (sets analysis.analysis_start; "
        "default: the parameter file's, 20 s in the paper's set: give a smaller one with a "
        "shorter --t-end)",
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
    if not (np.isfinite(start) and np.isfinite(stop)):
        raise argparse.ArgumentTypeError(f"START and STOP must be finite numbers, got {text!r}")
    if n < 1:
        raise argparse.ArgumentTypeError(f"N must be at least 1, got {n}")
    if start > stop:
        raise argparse.ArgumentTypeError(
            f"START {parts[0]} is above STOP {parts[1]} in {text!r}; write the range "
            f"ascending, {parts[1]}:{parts[0]}:{n}"
        )
    if n == 1 and start != stop:
        raise argparse.ArgumentTypeError(
            f"N = 1 gives one value but START != STOP in {text!r}; write {parts[0]}:{parts[0]}:1"
        )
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
    if args.analysis_start is not None:
        words += ["--analysis-start", repr(args.analysis_start)]
    if args.retry_failed:
        words.append("--retry-failed")
    if args.float32:
        words.append("--float32")
    return shlex.join(words)


def _sweep_params(args: argparse.Namespace, a1: np.ndarray) -> Any:
    """The sweep's parameters (file or paper's set, overrides applied), every ``a1`` checked."""
    from uqdrill.params import load_toml, paper_parameters

    if args.params:
        check_input_file(args.params, "--params", "parameter file")
    with usage_errors(
        "change the value named above; with a short --t-end also give a smaller --analysis-start"
    ):
        params = load_toml(args.params) if args.params else paper_parameters()
        updates: dict[str, dict[str, float]] = {}
        if args.t_end is not None:
            updates["numerics"] = {"t_end": args.t_end}
        if args.analysis_start is not None:
            updates["analysis"] = {"analysis_start": args.analysis_start}
        if updates:
            params = params.replace(**updates)
    with usage_errors("change the --a1 range"):
        for value in a1:
            params.with_a1(float(value))
    return params


def _hint(exc: Exception) -> str:
    """What to change after the sweep store refused the request."""
    from uqdrill.sweep import ParameterMismatchError, SweepLockedError

    if isinstance(exc, ParameterMismatchError):
        return "resume with the parameters the file was made with, or choose another --out"
    if isinstance(exc, SweepLockedError):
        return "another sweep writes to this file: wait for it to finish, or choose another --out"
    return "choose another --out"


def run(args: argparse.Namespace) -> int:
    """Run the sweep of ``args``; exit code 0 when no sample failed, 1 otherwise, 2 on errors."""
    from uqdrill.sweep import SweepError, refine_sweep, run_sweep

    try:
        a1 = parse_grid(args.a1)
    except argparse.ArgumentTypeError as exc:
        raise UsageError(f"--a1: {exc}", "give --a1 as START:STOP:N, e.g. 0:0.02:201") from None
    params = _sweep_params(args, a1)
    check_output_file(args.out, "--out")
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
        raise UsageError(describe(exc), _hint(exc)) from exc
    print(summary)
    if summary.failures:
        print(
            "some samples failed (recorded in the file, not stored as data); rerun with "
            "--retry-failed to try them again",
            file=sys.stderr,
        )
        return 1
    return 0
