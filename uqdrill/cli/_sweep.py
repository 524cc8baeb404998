"""``uqdrill sweep``: run (or resume) a sweep into an HDF5 database.

Two forms: ``--a1 START:STOP:N`` (the 1-D sweep of the Tucker-Wang ``a1``) and
``--axis NAME=LO:HI ... --design KIND:N`` (the points of a parameter space of any dimension).
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from uqdrill.cli._cache import add_fit_surrogates_option, fit_after_sweep
from uqdrill.cli._common import (
    UsageError,
    add_command,
    check_input_file,
    check_output_file,
    describe,
    usage_errors,
)
from uqdrill.cli._laws import AXIS_ALIASES, AxisSpec, parse_axis
from uqdrill.cli._rules import (
    HDF5_SUFFIXES,
    Count,
    Quantity,
    QuantityRange,
    add_output_options,
    check_output_suffix,
    progress_enabled,
)

if TYPE_CHECKING:
    import numpy as np

    from uqdrill.space import ParameterSpace
    from uqdrill.uq import JointLaw

#: What a bare ``--refine`` means (the 1-D refinement of `uqdrill.sweep.refine_sweep`).
_REFINE_1D = "threshold"

_EPILOG = """\
Rerunning the same command resumes: only samples missing from the file are computed.
Examples:
  uqdrill sweep --a1 0:0.02:201 --refine --out data/sweep_paper.h5
  uqdrill sweep --a1 1mm/s:8mm/s:50 --t-end 2min --out s.h5 --json
  uqdrill sweep --params my.toml --a1 0.001:0.008:50 --out s.h5 --dask tcp://head:8786
  uqdrill sweep --axis a1=1e-3:8e-3 --axis a5=1300:1650 --axis wob=90kN:110kN --design sobol:128 \\
      --refine boundary:64 --law a1=lognormal:mean=3.429e-3,variance=7.9474e-7 --out nd.h5
  uqdrill sweep --axis a1=1e-3:8e-3 --axis rpm=60rpm:160rpm:design --design grid:20,6 \\
      --store compact --out map.h5
"""
#: ``--design`` kinds.
DESIGNS = ("sobol", "halton", "lhs", "grid", "sparse")


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``uqdrill sweep``."""
    parser = add_command(
        subparsers,
        "sweep",
        help="run or resume a sweep (of a1, or of a parameter space) into an HDF5 database",
        description="Simulate the drill-string over a grid of the Tucker-Wang parameter a1 "
        "(--a1), or over a design of a parameter space of any dimension (--axis ... --design), "
        "and cache every sample in an HDF5 database (resumable, parallel, optional refinement "
        "at the stick-slip boundary).",
        epilog=_EPILOG,
    )
    parser.add_argument(
        "--params",
        metavar="FILE.toml",
        help="parameter file (default: the parameters of the --out database when it exists, "
        "so it is resumed or extended with what it was run with; else the paper's set, "
        "paper_parameters())",
    )
    form = parser.add_mutually_exclusive_group(required=True)
    form.add_argument(
        "--a1",
        type=A1_RANGE,
        metavar="START:STOP:N",
        help="1-D sweep: N evenly spaced a1 values from START to STOP inclusive, bare numbers "
        "in m/s or with units (1mm/s:8mm/s:50; START <= STOP) (default: none, give --a1 or "
        "--axis)",
    )
    form.add_argument(
        "--axis",
        action="append",
        default=[],
        metavar="NAME=LO:HI[:log][:design]",
        help="N-D sweep: one axis of the parameter space, repeated for each; NAME is a short "
        f"name ({', '.join(AXIS_ALIASES)}) or a dotted parameter path (bit_torque.a2); bounds "
        "with units (wob=80kN:120kN) or bare in the axis's SI unit (N for wob), in rpm for "
        "rpm (rpm=60:160); ':log' for a log scale, "
        "':design' for a design axis (chosen by the user, never integrated) (default: none)",
    )
    parser.add_argument(
        "--design",
        metavar="KIND:N",
        help="N-D sweep: the points, sobol:N (N a power of two), halton:N, lhs:N (seeded "
        "quasi-random), grid:N or grid:N1,N2,... (full grid, one count per axis), "
        "sparse:LEVEL (Smolyak sparse grid for a PCE) (default: none, required with --axis)",
    )
    parser.add_argument(
        "--seed",
        type=int,
        default=0,
        metavar="S",
        help="N-D sweep: seed of the quasi-random design and of the refinement",
    )
    parser.add_argument(
        "--out", required=True, metavar="PATH.h5", help="database file (HDF5: .h5 or .hdf5)"
    )
    parser.add_argument(
        "--refine",
        nargs="?",
        const=_REFINE_1D,
        default=None,
        metavar="CRITERION:N",
        help="1-D sweep (no value): then bisect where stick-slip starts/stops and densify "
        "where derived quantities are steep. N-D sweep: then add up to N samples where the "
        "input law (--law) needs them: boundary:N at the stick-slip boundary, or "
        "variance:QOI:N where the surrogate of a scalar QoI is least sure (e.g. "
        "variance:ssi:32) (default: no refinement)",
    )
    parser.add_argument(
        "--law",
        action="append",
        default=[],
        metavar="NAME=LAW",
        help="N-D refinement: input law of an uncertain axis, as in `uqdrill propagate` "
        "(default: uniform over the bounds of each uncertain axis without one)",
    )
    parser.add_argument(
        "--store",
        choices=("full", "compact"),
        default=None,
        help="what a new database keeps: full (every channel's time series) or compact "
        "(derived quantities, stick phases and quantiles of each channel: small N-D files) "
        "(default: full, or the existing file's mode)",
    )
    parser.add_argument(
        "--a1-tol",
        type=Quantity("bit_torque.a1", "m/s", positive=True),
        default=1e-6,
        metavar="DA1",
        help="1-D refinement: threshold bracket width to reach, a bare number in m/s or with "
        "a unit",
    )
    parser.add_argument(
        "--max-refine",
        type=Count(0),
        default=64,
        metavar="N",
        help="1-D refinement: at most N added samples",
    )
    parser.add_argument(
        "--workers", type=Count(1), metavar="N", help="parallel workers (default: all cores)"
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
        type=Quantity("numerics.t_end", "s", positive=True),
        metavar="T",
        help="simulated time per sample: a bare number in s, or with a unit ('2min') (sets "
        "numerics.t_end; default: the parameter file's)",
    )
    parser.add_argument(
        "--analysis-start",
        type=Quantity("analysis.analysis_start", "s"),
        metavar="T0",
        help="start of the stick-phase analysis window: a bare number in s, or with a unit "
        "(sets analysis.analysis_start; default: the parameter file's, 20 s in the paper's "
        "set: give a smaller one with a shorter --t-end)",
    )
    parser.add_argument(
        "--float32",
        action="store_true",
        help="store the channels of a new file as float32 (half the size)",
    )
    add_fit_surrogates_option(parser)
    add_output_options(parser, progress=True)
    parser.set_defaults(func=run)
    return parser


class _A1Range(QuantityRange):
    """``--a1 START:STOP:N``: the range with its text kept (for the stored command line)."""

    def __call__(self, text: str) -> Any:
        start, stop, n = super().__call__(text)
        if n == 1 and start != stop:
            parts = text.split(":")
            raise argparse.ArgumentTypeError(
                f"N = 1 gives one value but START != STOP in {text!r}; write "
                f"{parts[0]}:{parts[0]}:1"
            )
        import numpy as np  # here, not at import: the parser is built without numpy

        return _Text(text, np.linspace(start, stop, n))


class _Text(str):
    """The text of an option with its parsed value (``.value``)."""

    value: Any

    def __new__(cls, text: str, value: Any) -> _Text:
        self = super().__new__(cls, text)
        self.value = value
        return self


A1_RANGE = _A1Range("bit_torque.a1", "m/s", min_n=1, option="--a1")


def parse_grid(text: str) -> np.ndarray:
    """``"START:STOP:N"`` (bare numbers in m/s, or with units) -> the N values of a1 from
    START to STOP inclusive, in m/s."""
    import numpy as np

    return np.asarray(A1_RANGE(text).value)


def command_line(args: argparse.Namespace) -> str:
    """The canonical command line of ``args``, as stored in the database."""
    words = ["uqdrill", "sweep"]
    if args.params:
        words += ["--params", args.params]
    if args.a1 is not None:
        words += ["--a1", args.a1, "--out", args.out]
        if args.refine:
            words += [
                "--refine",
                "--a1-tol",
                repr(args.a1_tol),
                "--max-refine",
                str(args.max_refine),
            ]
    else:
        for text in args.axis:
            words += ["--axis", text]
        words += ["--design", args.design]
        if args.design.split(":")[0] in ("sobol", "halton", "lhs"):
            words += ["--seed", str(args.seed)]
        words += ["--out", args.out]
        if args.refine:
            words += ["--refine", args.refine]
            for text in args.law:
                words += ["--law", text]
    if args.store is not None:
        words += ["--store", args.store]
    if args.t_end is not None:
        words += ["--t-end", repr(args.t_end)]
    if args.analysis_start is not None:
        words += ["--analysis-start", repr(args.analysis_start)]
    if args.retry_failed:
        words.append("--retry-failed")
    if args.float32:
        words.append("--float32")
    return shlex.join(words)


def _existing_database_params(args: argparse.Namespace) -> Any:
    """The parameters an existing ``--out`` database was run with (None if there is none or it
    cannot be read: the sweep then reports what is wrong with it)."""
    out = getattr(args, "out", None)
    if not out or not Path(out).is_file():
        return None
    try:
        from uqdrill.sweep import SweepDatabase

        return SweepDatabase(out, verify=False).params
    except Exception:  # noqa: BLE001 - the sweep itself reports an unreadable file
        return None


def _base_params(args: argparse.Namespace) -> Any:
    """The parameter file (or the paper's set) with ``--t-end`` / ``--analysis-start`` applied."""
    from uqdrill.params import load_toml, paper_parameters

    if args.params:
        check_input_file(args.params, "--params", "parameter file")
    with usage_errors(
        "change the value named above; with a short --t-end also give a smaller --analysis-start"
    ):
        if args.params:
            params = load_toml(args.params)
        else:
            params = _existing_database_params(args) or paper_parameters()
        updates: dict[str, dict[str, float]] = {}
        if args.t_end is not None:
            updates["numerics"] = {"t_end": args.t_end}
        if args.analysis_start is not None:
            updates["analysis"] = {"analysis_start": args.analysis_start}
        if updates:
            params = params.replace(**updates)
    return params


def _sweep_params(args: argparse.Namespace, a1: np.ndarray) -> Any:
    """The sweep's parameters (file or paper's set, overrides applied), every ``a1`` checked."""
    params = _base_params(args)
    with usage_errors("change the --a1 range"):
        for value in a1:
            params.with_a1(float(value))
    return params


def _hint(exc: Exception) -> str:
    """What to change after the sweep store refused the request."""
    from uqdrill.sweep import ParameterMismatchError, SweepLockedError, WorkerEnvironmentError

    if isinstance(exc, WorkerEnvironmentError):
        return "check the installation (pip show uqdrill), or run from another folder"
    if isinstance(exc, ParameterMismatchError):
        return "resume with the parameters the file was made with, or choose another --out"
    if isinstance(exc, SweepLockedError):
        return "another sweep writes to this file: wait for it to finish, or choose another --out"
    option = getattr(exc, "option", None)
    if option == "workers":
        return "give --workers a whole number of at least 1, or leave it out for all cores"
    if option == "a1_tol":
        return "give --a1-tol a positive width of a1 in m/s, e.g. 1e-6"
    if option == "max_new_points":
        return "give --max-refine a whole number of at least 0, e.g. 64"
    if option == "executor":
        return "install it (pip install 'uqdrill[dask]'), or run without --dask"
    return "choose another --out"


def _executor(args: argparse.Namespace) -> tuple[str, Any]:
    if args.dask:
        return "dask", None if args.dask == "local" else args.dask
    return args.executor, None


def _check_form(args: argparse.Namespace) -> None:
    """Exactly one of the two forms, with only the options of that form."""
    if args.a1 is not None:
        for option, value in (("--design", args.design), ("--law", args.law)):
            if value:
                raise UsageError(
                    f"{option} belongs to an N-D sweep (--axis), not to --a1",
                    f"drop {option}, or describe the space with --axis",
                )
        if args.refine not in (None, _REFINE_1D):
            raise UsageError(
                f"--refine {args.refine}: a 1-D sweep takes a bare --refine",
                "write --refine (with --a1-tol and --max-refine), or sweep with --axis",
            )
        return
    if args.refine == _REFINE_1D:
        raise UsageError(
            "--refine of an N-D sweep needs a criterion and a budget",
            "write --refine boundary:N or --refine variance:QOI:N (e.g. variance:ssi:32)",
        )
    if args.design is None:
        raise UsageError("--axis needs --design", "e.g. --design sobol:64 or --design grid:10,5")
    if args.law and not args.refine:
        raise UsageError(
            "--law is only used by the N-D refinement", "add --refine boundary:N, or drop --law"
        )


def parse_design(text: str, space: Any, seed: int = 0) -> np.ndarray:
    """``KIND:N`` of ``--design`` -> ``(n, d)`` points of ``space`` (SI); ``seed`` seeds the
    quasi-random kinds."""
    from uqdrill.space import SpaceError, grid, qmc, sparse_grid

    hint = (
        "write --design sobol:N (N a power of two), halton:N, lhs:N, grid:N[,N2,...] or "
        "sparse:LEVEL"
    )
    kind, sep, value = text.partition(":")
    if kind not in DESIGNS or not sep or not value:
        raise UsageError(f"--design {text!r}: expected KIND:N with KIND one of {DESIGNS}", hint)
    try:
        counts = [int(v) for v in value.split(",")]
    except ValueError:
        raise UsageError(f"--design {text}: {value!r} is not a count", hint) from None
    if kind != "grid" and len(counts) != 1:
        raise UsageError(f"--design {text}: {kind} takes one count", hint)
    if kind == "grid" and len(counts) not in (1, space.dim):
        raise UsageError(
            f"--design {text}: {len(counts)} counts for {space.dim} axes "
            f"({', '.join(space.names)})",
            "give one count for every axis, or one for all",
        )
    try:
        if kind == "grid":
            return grid(space, counts[0] if len(counts) == 1 else counts)
        if kind == "sparse":
            return sparse_grid(space, counts[0])
        return qmc(space, counts[0], kind=kind, seed=seed)
    except SpaceError as exc:
        raise UsageError(f"--design {text}: {describe(exc)}", hint) from None


def _parse_refine(text: str) -> tuple[str, int]:
    """``boundary:N`` or ``variance:QOI:N`` -> (criterion of `refine_nd`, budget)."""
    from uqdrill.uq.surrogates import SCALAR_QOIS

    hint = "write --refine boundary:N or --refine variance:QOI:N (e.g. variance:ssi:32)"
    criterion, _, count = text.rpartition(":")
    try:
        budget = int(count)
    except ValueError:
        raise UsageError(f"--refine {text!r}: expected CRITERION:N", hint) from None
    if budget < 1:
        raise UsageError(f"--refine {text}: N must be at least 1", hint)
    if criterion == "boundary":
        return criterion, budget
    kind, _, qoi = criterion.partition(":")
    if kind == "variance" and qoi in SCALAR_QOIS:
        return criterion, budget
    if kind == "variance":
        raise UsageError(
            f"--refine {text}: unknown QoI {qoi!r}", f"choose one of {', '.join(SCALAR_QOIS)}"
        )
    raise UsageError(f"--refine {text}: unknown criterion {criterion!r}", hint)


def _refine_law(args: argparse.Namespace, space: ParameterSpace) -> JointLaw:
    """The law that weighs the N-D refinement: ``--law`` specs, uniform for the other
    uncertain axes."""
    from scipy import stats

    from uqdrill.cli._laws import parse_law
    from uqdrill.uq import JointLaw

    marginals: dict[str, Any] = {}
    for text in args.law:
        name, law = parse_law(text, space)
        if space.axis(name).role == "design":
            raise UsageError(
                f"--law {text}: {name} is a design axis (sampled over its whole range)",
                "give laws only to uncertain axes",
            )
        if name in marginals:
            raise UsageError(f"--law {text}: {name} has two laws", "give each axis one --law")
        marginals[name] = law
    for axis in space.axes:
        if axis.role == "uncertain" and axis.name not in marginals:
            marginals[axis.name] = stats.uniform(axis.lo, axis.hi - axis.lo)
    if not marginals:
        raise UsageError(
            "--refine: the space has no uncertain axis to refine over",
            "make at least one axis uncertain (drop its ':design')",
        )
    return JointLaw(marginals)


def run(args: argparse.Namespace) -> int:
    """Run the sweep of ``args``; exit code 0 when no sample failed, 1 otherwise, 2 on errors."""
    _check_form(args)
    if args.a1 is None:
        return _run_nd(args)
    import numpy as np

    from uqdrill.sweep import SweepError, refine_sweep, run_sweep

    a1 = np.asarray(args.a1.value) if isinstance(args.a1, _Text) else parse_grid(args.a1)
    params = _sweep_params(args, a1)
    _check_out(args.out)
    options, extra = _run_options(args)
    try:
        summary = run_sweep(
            params,
            a1,
            args.out,
            retry_failed=args.retry_failed,
            dtype="float32" if args.float32 else "float64",
            **extra,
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
    _print(args, summary)
    return _failures(len(summary.failures))


def _check_out(path: str) -> None:
    suffixed = check_output_suffix(path, "--out", HDF5_SUFFIXES, "a sweep database")
    check_output_file(suffixed, "--out")


def _summary_dict(summary: Any, refinement: Any = None) -> dict[str, Any]:
    """The sweep's summary for ``--json``."""
    data: dict[str, Any] = {
        key: getattr(summary, key)
        for key in (
            "path",
            "n_requested",
            "n_done",
            "n_failed",
            "n_skipped",
            "n_total",
            "wall_time",
            "n_refined",
        )
    }
    data["notes"] = list(summary.notes)
    data["failures"] = [
        {"point": [float(x) for x in f.point], "error": f"{f.error_type}: {f.message}"}
        for f in summary.failures
    ]
    if summary.threshold is not None:
        t = summary.threshold
        data["threshold"] = {"lower": float(t.lower), "upper": float(t.upper)}
    if refinement is not None:
        data["refinement"] = refinement
    return data


def _print(args: argparse.Namespace, summary: Any, refinement: Any = None) -> None:
    if args.json:
        print(json.dumps(_summary_dict(summary, refinement), indent=2))
    else:
        print(summary)


def _run_options(args: argparse.Namespace) -> tuple[dict[str, Any], dict[str, Any]]:
    """Keywords of `run_sweep` common to every sweep (executor, progress, provenance), and
    those for a new file only (the store)."""
    executor, address = _executor(args)
    options = dict(
        workers=args.workers,
        executor=executor,
        dask_address=address,
        progress=progress_enabled(args),
        command=command_line(args),
    )
    return options, ({} if args.store is None else {"store": args.store})


def _failures(n_failed: int) -> int:
    if n_failed:
        print(
            "some samples failed (recorded in the file, not stored as data); rerun with "
            "--retry-failed to try them again",
            file=sys.stderr,
        )
        return 1
    return 0


def _space(args: argparse.Namespace, params: Any) -> ParameterSpace:
    """The `uqdrill.space.ParameterSpace` of the ``--axis`` specs, checked against ``params``."""
    from uqdrill.space import ParameterSpace, SpaceError

    specs: list[AxisSpec] = [parse_axis(text) for text in args.axis]
    try:
        return ParameterSpace([spec.axis for spec in specs], params=params)
    except SpaceError as exc:
        raise UsageError(
            f"--axis: {describe(exc)}",
            "narrow the axis bounds so that every corner of the box is a valid model, or "
            "name each parameter once",
        ) from None


def _run_nd(args: argparse.Namespace) -> int:
    from uqdrill.sweep import SweepDatabase, SweepError, run_sweep
    from uqdrill.uq import refine_nd

    params = _base_params(args)
    space = _space(args, params)
    points = parse_design(args.design, space, args.seed)
    refine = (*_parse_refine(args.refine), _refine_law(args, space)) if args.refine else None
    _check_out(args.out)
    options, extra = _run_options(args)
    try:
        summary = run_sweep(
            params,
            space,
            points,
            args.out,
            retry_failed=args.retry_failed,
            dtype="float32" if args.float32 else "float64",
            **extra,
            **options,
        )
        n_failed = len(summary.failures)
        refinement = None
        if refine is not None:
            criterion, budget, law = refine
            try:
                report = refine_nd(
                    params,
                    args.out,
                    law,
                    budget=budget,
                    criterion=criterion,
                    random_state=args.seed,
                    **options,
                )
            except ValueError as exc:
                raise UsageError(
                    f"--refine: {describe(exc)}",
                    "start from a larger --design (the surrogate needs both regimes and at "
                    "least 10 samples)",
                ) from exc
            refinement = {
                "criterion": criterion,
                "n_added": report.n_added,
                "rounds": len(report.rounds),
                "stopped": str(report.stopped),
            }
            n_failed = len(SweepDatabase(args.out).failed)
        _print(args, summary, refinement)
        if refinement is not None and not args.json:
            print(
                f"refinement ({criterion}) added {report.n_added} samples in "
                f"{len(report.rounds)} rounds; stopped on {report.stopped}"
            )
    except SweepError as exc:
        raise UsageError(describe(exc), _hint(exc)) from exc
    if args.fit_surrogates:
        fit_after_sweep(args.out, quiet=args.json)
    return _failures(n_failed)
