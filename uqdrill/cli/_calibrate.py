"""``uqdrill calibrate``: posterior of the friction parameters from a surface record, and the
bit speed they predict."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from uqdrill.cli._cache import add_no_cache_option
from uqdrill.cli._common import (
    CommandFailure,
    UsageError,
    add_command,
    check_input_file,
    check_output_dir,
    describe,
    option_pairs,
    record_columns,
    units_by_name,
    usage_errors,
)
from uqdrill.cli._rules import (
    Activity,
    Count,
    Quantity,
    QuantityRange,
    add_deprecated,
    add_output_options,
    progress_enabled,
)

if TYPE_CHECKING:
    from uqdrill._types import SweepReader
    from uqdrill.calibrate import Prior

#: The channels of a record a file may name through --columns.
RECORD_CHANNELS = ("time", "top_speed", "top_torque", "stick_slip")
_EPILOG = """examples:
  uqdrill calibrate --db data/paper_sweep.h5 --record rig.csv --out cal/
  uqdrill calibrate --db data/paper_sweep.h5 --record rig.csv --units top_torque="kN m" \\
      --noise torque=3% --noise white_torque="100 N m" \\
      --prior a1=lognormal:mean=3.429e-3,variance=7.9474e-7 --out cal/
  uqdrill calibrate --db data/paper_sweep.h5 --record rig.csv \
      --columns time=Time,top_speed=RPM,top_torque=TQ --units TQ="kN m" --window 20:100 \
      --out cal/
  uqdrill calibrate --db data/paper_sweep.h5 --stats summary.json --stick-slip yes --out cal/
  uqdrill calibrate --db data/nd_sweep_adaptive.h5 --record rig.h5 --infer a1,a5 \
      --at wob=100kN --prior a5=uniform:lo=1400,hi=1600 --out cal/ --json
"""


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    parser = add_command(
        subparsers,
        "calibrate",
        help="infer friction parameters from a surface record (top-drive speed and torque), "
        "no new simulations",
        description=(
            "Calibrate friction parameters on a surface record: its summary statistics (mean "
            "and standard deviation of the top-drive torque and speed) are compared with those "
            "of every sample of a cached sweep, through a surrogate whose own error is added to "
            "the measurement noise; emcee samples the posterior (in 1-D also computed on a "
            "grid). On an N-D database (several axes) the parameters named by --infer are "
            "inferred jointly and every other axis is conditioned on the value --at gives (the "
            "weight on bit, the top-drive speed the driller set). Writes calibration.json "
            "(summaries, diagnostics, posterior predictive of the pooled bit speed), "
            "posterior.nc (the posterior per parameter, netCDF with units), "
            "predictive_bit_speed.csv (the predictive law, a few hundred points), "
            "posterior_samples.csv and figures into --out. A record the database does not "
            "cover is refused (--allow-outside to flag it instead)."
        ),
        epilog=_EPILOG,
    )
    parser.add_argument("--db", required=True, metavar="PATH.h5", help="sweep database (HDF5)")
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument(
        "--record",
        metavar="RECORD",
        help="surface record: CSV with columns 'time [s]', 'top_speed [rpm]', "
        "'top_torque [kN m]' (any units pint reads; other names through --columns), optional "
        "'stick_slip' (0/1); or HDF5 (.h5/.hdf5) with datasets time, top_speed, top_torque, "
        "each with a 'units' attribute (default: none, give --record or --stats)",
    )
    source.add_argument(
        "--stats",
        metavar="S.json",
        help='summary statistics as JSON: {"statistics": {"torque_mean": "5.2 kN m", ...}, '
        '"stick_slip": true} (default: none, give --record or --stats)',
    )
    parser.add_argument(
        "--columns",
        metavar="NAME=HEADER,...",
        help="the record's own names of its columns (or HDF5 datasets): comma-separated "
        "NAME=HEADER with NAME one of time, top_speed, top_torque, stick_slip, e.g. "
        "time=Time,top_speed=RPM,top_torque=TQ (default: the names time, top_speed, "
        "top_torque)",
    )
    parser.add_argument(
        "--units",
        action="append",
        default=[],
        metavar="COLUMN=UNIT",
        help="unit of a record column (its name, or its own name of --columns), for a header "
        "without units or to override it (repeatable; default: the header's)",
    )
    parser.add_argument(
        "--window",
        type=QuantityRange("numerics.t_end", "s", count=False, option="--window"),
        metavar="T0:T1",
        help="analysis window of the record: bare numbers in s, or with units (20:100, "
        "20s:2min; the old T0,T1 is read with a note) (default: the whole record)",
    )
    parser.add_argument(
        "--dt",
        type=Quantity("numerics.t_end", "s", positive=True),
        metavar="DT",
        help="resampling step: a bare number in s, or with a unit (default: the median step)",
    )
    parser.add_argument(
        "--max-gap",
        type=Quantity("numerics.t_end", "s", positive=True),
        metavar="T",
        help="longest gap bridged by interpolation: a bare number in s, or with a unit "
        "(default: 10 resampling steps)",
    )
    parser.add_argument(
        "--noise",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="measurement noise of a statistic or group (torque, speed, period) as a percentage "
        "and/or a quantity (torque=5%%, torque_std=3%%+100 N m), or a sensor's white noise per "
        "sample (white_torque=100 N m, white_speed=0.5 rpm); repeatable (default: torque 5%% "
        "+ 50 N m, speed 1%% + 0.01 rad/s, no white noise)",
    )
    parser.add_argument(
        "--prior",
        action="append",
        default=[],
        metavar="NAME=LAW",
        help="prior of a parameter, in the grammar of `uqdrill propagate --law`: "
        "NAME=FAMILY:mean=M,variance=V (or std=S; FAMILY uniform, gamma, lognormal, normal, "
        "truncnorm), NAME=uniform:lo=A,hi=B or NAME=samples:FILE.csv[#column], values in SI "
        "or with units; on a database of a1 alone NAME= may be left out; repeatable, one per "
        "parameter; restricted to the database's range (default: uniform over the database's "
        "range)",
    )
    parser.add_argument(
        "--infer",
        metavar="LIST",
        help="N-D database: comma-separated axes to infer, e.g. a1,a5 (default: its friction "
        "coefficients a1..a5 not fixed by --at)",
    )
    add_deprecated(parser, "--params", "--infer", "infer")
    parser.add_argument(
        "--at",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="N-D database: the value an axis had in the record, conditioned on, e.g. "
        "--at wob=100kN (repeatable; default: none; every axis not inferred needs one)",
    )
    parser.add_argument(
        "--stick-slip",
        choices=("yes", "no"),
        help="a downhole tool saw stick-slip in the record, or not (default: unknown, or the "
        "record's stick_slip column)",
    )
    parser.add_argument(
        "--statistics",
        metavar="LIST",
        help="comma-separated statistics to use among torque_mean, torque_std, speed_mean, "
        "speed_std, period (default: the first four)",
    )
    parser.add_argument(
        "--record-params",
        metavar="FILE.toml",
        help="parameters the record was taken with; refused if they differ from the "
        "database's (default: not checked)",
    )
    parser.add_argument(
        "--allow-outside",
        action="store_true",
        help="flag a record outside the database in the output instead of refusing it",
    )
    parser.add_argument(
        "--walkers", type=Count(4), default=32, metavar="N", help="emcee walkers, at least 4"
    )
    parser.add_argument(
        "--steps", type=Count(100), default=1500, metavar="N", help="emcee steps, at least 100"
    )
    parser.add_argument(
        "--seed", type=int, default=0, metavar="S", help="random seed of the sampler"
    )
    parser.add_argument(
        "--no-predictive",
        action="store_true",
        help="skip the posterior predictive of the pooled bit speed",
    )
    parser.add_argument(
        "--out",
        required=True,
        metavar="DIR",
        help="output folder (created if missing; its parent must exist)",
    )
    add_output_options(
        parser, json_help="print the posterior summary as JSON instead of sentences", progress=True
    )
    add_no_cache_option(parser)
    parser.set_defaults(func=run)
    return parser


def _read_source(args: argparse.Namespace, source: Path, units: dict[str, str], noise: Any):
    """The record's (or the JSON's) summary statistics."""
    import dataclasses

    from uqdrill.calibrate import (
        RecordError,
        read_record,
        read_statistics_json,
        record_statistics,
    )

    window = None if args.window is None else tuple(args.window)
    columns = record_columns(args.columns, RECORD_CHANNELS)
    try:
        if args.record:
            record = read_record(
                source,
                units=units_by_name(units, columns),
                dt=args.dt,
                max_gap=args.max_gap,
                columns=columns or None,
            )
            if args.stick_slip is not None:
                record = dataclasses.replace(record, stick_slip=args.stick_slip == "yes")
            return record_statistics(record, window=window, white_sd=noise.white_sd)
        observed = read_statistics_json(source)
        if args.stick_slip is not None:
            observed = dataclasses.replace(observed, stick_slip=args.stick_slip == "yes")
        return observed
    except RecordError as exc:
        raise UsageError(
            str(exc), "fix the record, or describe it with --columns / --units / --window"
        ) from exc
    except OSError as exc:
        raise UsageError(f"cannot read {source}: {describe(exc)}", "check the file") from exc


def _law_1d(args: argparse.Namespace, db: SweepReader) -> Any:
    """The law of ``--prior`` on a database of a1 alone (None: uniform over its range), read
    before the surrogate fit so that a wrong one is refused at once."""
    from uqdrill.cli._laws import parse_law

    if len(args.prior) > 1:
        raise UsageError(
            "this database has one parameter, a1: give one --prior",
            "e.g. --prior a1=lognormal:mean=3.429e-3,variance=7.9474e-7",
        )
    text = args.prior[0].strip() if args.prior else "uniform"
    if "=" not in text.partition(":")[0]:
        text = f"a1={text}"  # the one parameter's name may be left out
    if text in ("a1=uniform", "uniform"):
        return None
    return parse_law(text, db.space, option="--prior")[1]


def _prior_1d(surrogate: Any, law: Any) -> Prior:
    from uqdrill.calibrate import Prior

    if law is None:
        return Prior(surrogate.bounds)
    with usage_errors("choose a prior that overlaps the database's range"):
        return Prior(surrogate.bounds, law)


def _prior_nd(texts: list[str], space: Any, infer: tuple[str, ...], bounds: Any) -> Prior:
    """Independent marginals from ``NAME=...`` texts (uniform over the range by default)."""
    from uqdrill.calibrate import Prior
    from uqdrill.cli._laws import parse_law, resolve_axis

    marginals: dict[str, Any] = {}
    for text in texts:
        name, sep, _ = text.partition("=")
        if not sep or ":" in name:
            raise UsageError(
                f"--prior {text!r}: on an N-D database name the parameter, NAME=LAW",
                "e.g. --prior a5=uniform:lo=1400,hi=1600 or "
                "--prior a1=lognormal:mean=3.4e-3,std=8e-4",
            )
        axis = resolve_axis(space, name.strip(), "--prior", text)
        if axis not in infer:
            raise UsageError(
                f"--prior {text}: {axis} is not inferred (inferred: {', '.join(infer)})",
                "give priors only to the parameters named by --infer",
            )
        if axis in marginals:
            raise UsageError(f"--prior {text}: {axis} has two priors", "give each one --prior")
        marginals[axis] = parse_law(text, space, option="--prior")[1]
    with usage_errors("choose priors that overlap the database's range"):
        return Prior(bounds, [marginals.get(n) for n in infer])


def run(args: argparse.Namespace) -> int:
    """Calibrate, with a progress display of the stage reached (`uqdrill.cli._rules`)."""
    with Activity(progress_enabled(args), "calibrate") as activity:
        args.activity = activity
        activity.stage("reading the record and the database")
        return _run(args)


def _run(args: argparse.Namespace) -> int:
    from uqdrill.calibrate import (
        DEFAULT_STATISTICS,
        RecordError,
        RecordOutsideDatabase,
        calibrate,
        check_sampler_memory,
        check_statistics,
        database_window,
        fit_database_surrogate,
        fit_nd_surrogate,
        parse_noise,
        predictive,
        resolve_roles,
    )

    db_path = check_input_file(args.db, "--db", "sweep database")
    source = check_input_file(args.record or args.stats, "--record" if args.record else "--stats")
    units = option_pairs(args.units, "--units")
    with usage_errors("write each --noise as NAME=VALUE, e.g. torque=5% or white_torque=100 N m"):
        noise = parse_noise(args.noise)
    if args.walkers < 4 or args.steps < 100:
        raise UsageError(
            "--walkers must be >= 4 and --steps >= 100", "e.g. --walkers 32 --steps 1500"
        )
    check_sampler_memory(args.walkers, args.steps)  # before any work
    names = None
    if args.statistics:
        names = [s.strip() for s in args.statistics.split(",") if s.strip()]
        with usage_errors("give --statistics as a comma-separated list of those"):
            names = list(check_statistics(names))
    params = None
    if args.record_params:
        from uqdrill.params import load_toml

        path = check_input_file(args.record_params, "--record-params", "parameter file")
        with usage_errors("give a parameter TOML file (uqdrill simulate --help)"):
            params = load_toml(path, plausible=False)
    out = check_output_dir(args.out, "--out")
    observed = _read_source(args, source, units, noise)

    from uqdrill.sweep import SweepDatabase, SweepError

    try:
        db = SweepDatabase(db_path)
    except (SweepError, OSError) as exc:
        raise UsageError(
            f"--db: {describe(exc)}", "give a database written by `uqdrill sweep`"
        ) from exc
    compact = getattr(db, "store", "full") == "compact"
    if compact:
        try:
            db.quantiles("top_torque"), db.quantiles("top_speed")
        except Exception as exc:
            raise UsageError(
                f"--db: the compact database keeps no quantiles of top_torque/top_speed "
                f"({describe(exc)})",
                "calibrate on a database swept with store='full'",
            ) from exc
    elif "top_torque" not in db.channels or "top_speed" not in db.channels:
        raise UsageError(
            "--db: the database stores no top_torque/top_speed channels",
            "calibrate on a database swept with the default store (store='full')",
        )
    space = db.space
    nd = space.dim > 1
    if not nd and (args.infer or args.at):
        raise UsageError(
            "--infer and --at are for an N-D database; this one sweeps a1 alone",
            "drop them (a1 is inferred)",
        )
    stat_names = tuple(names or DEFAULT_STATISTICS)
    db_window = database_window(db, observed.duration)
    fixed: dict[str, float] = {}
    if nd:
        from uqdrill.cli._laws import parse_at, resolve_axis

        fixed = parse_at(args.at, space)
        infer = None
        if args.infer:
            infer = [
                resolve_axis(space, n.strip(), "--infer", args.infer)
                for n in args.infer.split(",")
                if n.strip()
            ]
        try:
            infer_t, fixed = resolve_roles(space, infer, fixed)
        except RecordError as exc:
            raise UsageError(
                describe(exc).replace("=...", "=VALUE"),
                "fix those axes with --at NAME=VALUE, or name them in --infer to infer them",
            ) from exc
        # the prior is read before the (slow) surrogate fit, so a wrong one fails at once
        import numpy as np

        box = np.array([[space.axis(n).lo, space.axis(n).hi] for n in infer_t])
        prior = _prior_nd(args.prior, space, infer_t, box)
    law_1d = None if nd else _law_1d(args, db)  # read before the (slow) surrogate fit
    args.activity.stage("fitting the surrogate of the statistics")
    with usage_errors(
        "choose statistics among torque_mean, torque_std, speed_mean, speed_std, period",
        errors=(ValueError,),
    ):
        surrogate: Any
        if nd:
            surrogate = fit_nd_surrogate(
                db, stat_names, infer=infer_t, fixed=fixed, window=db_window
            )
        else:
            surrogate = fit_database_surrogate(db, stat_names, window=db_window)
    if not nd:
        prior = _prior_1d(surrogate, law_1d)
    args.activity.stage(f"sampling the posterior ({args.walkers} walkers x {args.steps} steps)")
    try:
        result = calibrate(
            db,
            observed,
            noise=noise,
            prior=prior,
            statistics=names,
            surrogate=surrogate,
            params=params,
            allow_outside=args.allow_outside,
            n_walkers=args.walkers,
            n_steps=args.steps,
            grid=not nd,
            random_state=args.seed,
        )
    except RecordOutsideDatabase as exc:
        raise CommandFailure(
            str(exc), "rerun with --allow-outside to fit it anyway, flagged in the output"
        ) from exc
    except (RecordError, ValueError) as exc:
        raise UsageError(describe(exc), "check the record, --noise and --statistics") from exc
    extra: dict[str, Any] = {
        "command_input": {"db": str(db_path), "source": str(source)},
        "database_window_s": list(db_window),
    }
    written: dict[str, Path] = {}
    if not args.no_predictive:
        from uqdrill.calibrate import predictive_key
        from uqdrill.uq import RPM_PER_RAD_S, PooledChannel

        args.activity.stage("the posterior predictive of the pooled bit speed")
        law = predictive(db, result)
        key = predictive_key(db, result, PooledChannel("bit_speed"), {})
        written["predictive"] = result.output_file(
            "predictive_bit_speed" + ("" if key is None else f" {sorted(key.items())!r}"),
            Path(out) / "predictive_bit_speed.csv",
            law.save,
        )
        extra["posterior_predictive"] = {
            "qoi": "pooled bit_speed",
            "conditioned_on": fixed,
            "summary": law.summary(),
            "rpm": law.scaled(RPM_PER_RAD_S, "rpm").summary(),
            "file": str(Path(out) / "predictive_bit_speed.csv"),
        }
    try:
        written["posterior"] = result.output_file(
            "posterior_netcdf", Path(out) / "posterior.nc", result.save
        )
        files = result.write(out, extra=extra, written=written)
    except OSError as exc:
        raise CommandFailure(f"cannot write: {describe(exc)}", "choose another --out") from exc
    summary = result.summary()["posterior"]
    diag = result.mcmc
    post = {n: summary[n] for n in result.param_names}
    args.activity.stop()
    if args.json:
        data = {**post, "conditioned_on": fixed, "warnings": result.warnings}
        data["files"] = {key: str(path) for key, path in files.items()}
        print(json.dumps(data, indent=2))
    text = "; ".join(
        f"{n}: posterior mean {p['mean']:.4g}, sd {p['sd']:.2g}, 90 % credible interval "
        f"[{p['ci90'][0]:.4g}, {p['ci90'][1]:.4g}]"
        for n, p in post.items()
    )
    sentence = (
        f"{text}; acceptance {diag.acceptance:.2f}, R-hat {float(diag.rhat.max()):.3f}, "
        f"ESS {float(diag.ess.min()):.0f}"
        + (
            f" (chain extended from {diag.n_steps_asked} to {diag.n_steps} steps to converge)"
            if diag.n_steps > diag.n_steps_asked
            else ""
        )
        + f"; wrote {files['summary']}"
        + (
            f" ({len(result.warnings)} warning(s): the record is flagged)"
            if result.warnings
            else ""
        )
    )
    if not args.json:
        print(sentence)
    for problem in diag.problems:
        print(f"warning: {problem}; the interval above is not reliable", file=sys.stderr)
    return 0
