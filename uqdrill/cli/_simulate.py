"""``uqdrill simulate``: one simulation to an HDF5 file, with an optional figure.

Every value takes units; a bare number is in the unit its option names (``--rpm`` in rpm,
``--wob`` in N, ``--a1`` in m/s, times in s), as everywhere in the command line
(`uqdrill.cli._rules`).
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
    check_input_file,
    check_output_file,
    describe,
)
from uqdrill.cli._rules import (
    FIGURE_SUFFIXES,
    HDF5_SUFFIXES,
    Quantity,
    add_output_options,
    check_output_suffix,
    cli_words,
    progress_enabled,
)

#: File types ``--out`` writes, by suffix: the HDF5 file with the parameters, or netCDF, a CSV
#: table of the channels, a JSON summary.
OUT_SUFFIXES = (*HDF5_SUFFIXES, ".nc", ".csv", ".json")

_EPILOG = """\
Examples:
  uqdrill simulate --out run.h5 --plot
  uqdrill simulate --params my.toml --a1 6mm/s --wob 90kN --rpm 120 --t-end 30s \
      --analysis-start 5 --out r.h5 --json
"""


def add_parser(subparsers: Any) -> argparse.ArgumentParser:
    """Register ``uqdrill simulate``."""
    parser = add_command(
        subparsers,
        "simulate",
        help="run one simulation and write it to an HDF5 file",
        description="Simulate the drill-string for one parameter set (default: the paper's, "
        "paper_parameters()) and write every output channel, the stick-phase analysis and "
        "the parameters to an HDF5 file.",
        epilog=_EPILOG,
    )
    parser.add_argument(
        "--params",
        metavar="FILE.toml",
        help="parameter file (default: the paper's set, paper_parameters())",
    )
    parser.add_argument(
        "--a1",
        type=Quantity("bit_torque.a1", "m/s"),
        metavar="A1",
        help="Tucker-Wang a1: a bare number in m/s, or with a unit ('3.4mm/s') (sets "
        "bit_torque.a1; default: the parameter file's)",
    )
    parser.add_argument(
        "--wob",
        type=Quantity("bit_torque.wob", "N"),
        metavar="WOB",
        help="weight on bit: a bare number in N, or with a unit ('80kN', '18klbf') (sets "
        "bit_torque.wob; default: the parameter file's)",
    )
    parser.add_argument(
        "--rpm",
        type=Quantity("top_drive.omega_target", "rpm"),
        metavar="RPM",
        help="top-drive target speed: a bare number in rpm, or with a unit ('12.6 rad/s') "
        "(sets top_drive.omega_target; default: the parameter file's)",
    )
    parser.add_argument(
        "--t-end",
        type=Quantity("numerics.t_end", "s", positive=True),
        metavar="T",
        help="simulated time: a bare number in s, or with a unit ('2min') (sets "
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
        "--out",
        required=True,
        metavar="RESULT.h5",
        help="output file, the format by the extension: .h5 or .hdf5 (every channel, the "
        "stick phases and the parameters), .nc (netCDF of the channels), .csv (one row per "
        "output time) or .json (the summary)",
    )
    parser.add_argument(
        "--plot",
        nargs="?",
        const="",
        metavar="PNG",
        help="also write a figure (.png, .pdf or .svg): speeds in rpm vs time and axis "
        "trajectories (default: no figure; --plot alone writes it next to --out, with .png)",
    )
    add_output_options(parser, progress=True)
    parser.add_argument(
        "--force",
        action="store_true",
        help="write --out even over a file that is not a simulation result (a sweep "
        "database, another HDF5 file, any other file); without it such a file is refused",
    )
    parser.set_defaults(func=run)
    return parser


#: The parameter each value option sets.
_OPTION_FIELDS = {
    "--a1": "bit_torque.a1",
    "--wob": "bit_torque.wob",
    "--rpm": "top_drive.omega_target",
    "--t-end": "numerics.t_end",
    "--analysis-start": "analysis.analysis_start",
}


def _in_options(text: str, args: argparse.Namespace) -> str:
    """A refusal of the parameters in the words of the options given (``--wob: ...``)."""
    for option, field in _OPTION_FIELDS.items():
        if getattr(args, option[2:].replace("-", "_")) is not None and (
            field in text or f".{field.split('.')[1]}=" in text
        ):
            return f"{option}: {cli_words(text)}"
    return cli_words(text)


def _run_params(args: argparse.Namespace) -> Any:
    """The parameters of the run: the file (or the paper's set) with the overrides applied."""
    from uqdrill.params import load_toml, paper_parameters, parse_quantity

    params = load_toml(args.params) if args.params else paper_parameters()
    given = {  # SI floats from the options' Quantity types (a bare --rpm is read in rpm there)
        "bit_torque.a1": args.a1,
        "bit_torque.wob": args.wob,
        "top_drive.omega_target": args.rpm,
        "numerics.t_end": args.t_end,
        "analysis.analysis_start": args.analysis_start,
    }
    updates: dict[str, dict[str, float]] = {}
    for path, value in given.items():
        if value is not None:
            section, name = path.split(".")
            updates.setdefault(section, {})[name] = parse_quantity(value, path)
    return params.replace(**updates) if updates else params


def run(args: argparse.Namespace) -> int:
    """Run ``uqdrill simulate``; return the exit code."""
    from tqdm import tqdm

    from uqdrill.simulation import (
        OverwriteError,
        SimulationError,
        check_result_path,
        simulate,
        write_result_h5,
    )

    if args.params:
        check_input_file(args.params, "--params", "parameter file")
    try:
        params = _run_params(args)
    except (ValueError, TypeError) as exc:
        raise UsageError(
            _in_options(describe(exc), args),
            "change the value named above; with a short --t-end also give a smaller "
            "--analysis-start",
        ) from None
    out = check_output_file(
        check_output_suffix(args.out, "--out", OUT_SUFFIXES, "a simulation result"), "--out"
    )
    try:
        check_result_path(out, force=args.force)
    except OverwriteError as exc:
        hint = "give another --out, or add --force to replace it"
        raise UsageError(describe(exc), hint) from None
    png = None
    if args.plot is not None:
        plot = args.plot or out.with_suffix(".png")
        png = check_output_file(
            check_output_suffix(plot, "--plot", FIGURE_SUFFIXES, "a figure"), "--plot"
        )

    t_end = params.numerics.t_end
    bar = tqdm(
        total=t_end,
        unit="s simulated",
        disable=not progress_enabled(args),
        bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} s simulated [{elapsed}<{remaining}]",
    )

    def progress(t_done: float, t_total: float) -> None:
        bar.update(min(t_done, t_total) - bar.n)

    try:
        with bar:
            result = simulate(params, a1=params.bit_torque.a1, t_end=t_end, progress=progress)
    except SimulationError as exc:
        raise CommandFailure(
            f"the simulation failed: {describe(exc)}",
            "try smaller time steps (numerics.dt_max) or check the parameters",
        ) from exc

    try:
        if out.suffix.lower() in HDF5_SUFFIXES:
            write_result_h5(result, out, params)
        else:  # .nc, .csv, .json: uqdrill's one writer
            from uqdrill._io import save

            save(result, out)
    except OSError as exc:
        raise CommandFailure(
            f"cannot write {out}: {describe(exc)}", "free space or choose another --out"
        ) from exc
    if png is not None:
        plot_result(result, png, clearance=params.borehole.clearance)
    if args.json:
        print(json.dumps(summary_dict(result, out, png), indent=2))
        return 0
    print(summary(result, out))
    if png is not None:
        print(f"figure: {png}")
    return 0


def summary_dict(result: Any, out: Path | str, png: Path | str | None) -> dict[str, Any]:
    """The summary of one result for ``--json`` (SI units)."""
    stick = result.stick
    complete = stick.durations[~stick.censored]
    return {
        "out": str(out),
        "plot": None if png is None else str(png),
        "a1": float(result.a1),
        "status": int(result.status),
        "message": str(result.message),
        "wall_time_s": float(result.wall_time),
        "n_steps": int(result.n_steps),
        "n_rejected": int(result.n_rejected),
        "n_newton": int(result.n_newton),
        "stick_slip": bool(stick.stick_slip),
        "analysis_window_s": [float(stick.window[0]), float(stick.window[1])],
        "ssi": float(stick.ssi),
        "n_stick_phases": len(stick.starts),
        "stick_fraction": float(stick.fraction),
        "mean_stick_duration_s": float(complete.mean()) if complete.size else None,
        "max_penetration_m": float(result.max_penetration),
        "warnings": list(getattr(result, "warnings", ())),
    }


def summary(result: Any, out: Path | str) -> str:
    """A short human-readable summary of one result."""
    stick = result.stick
    mean = stick.durations[~stick.censored]
    mean_text = f"{mean.mean():.3g} s" if mean.size else "n/a (no complete phase)"
    window = f"[{stick.window[0]:g}, {stick.window[1]:g}] s"
    return "\n".join(
        [
            f"wrote {out}",
            f"  a1 = {result.a1:.6g} m/s, status {result.status} "
            f"({result.message.split('; warning: ')[0]})",
            f"  wall time {result.wall_time:.2f} s, {result.n_steps} steps "
            f"({result.n_rejected} rejected), {result.n_newton} Newton iterations",
            f"  stick-slip: {'yes' if stick.stick_slip else 'no'} over {window}; "
            f"SSI = {stick.ssi:.3f}; {len(stick.starts)} stick phases, "
            f"stick fraction {stick.fraction:.3f}, mean stick duration {mean_text}",
            f"  max wall penetration {result.max_penetration * 1e3:.3g} mm",
            *(f"  WARNING: {w}" for w in getattr(result, "warnings", ())),
        ]
    )


def plot_result(result: Any, path: Path | str, *, clearance: float) -> None:
    """Figure of one result: speeds in rpm vs time, and the axis trajectories.

    Left: bit and top-drive speed (rpm) against time, as in the paper's Fig. 4. Right: the
    lateral position of the axis (mm) at each monitor depth with the clearance circle.
    Uses the Agg canvas directly (no pyplot, no global backend change), in the house style
    (`uqdrill._figures`: Okabe-Ito colours, units in brackets).
    """
    import numpy as np

    from uqdrill._figures import format_quantity, new_figure

    to_rpm = 30.0 / np.pi
    fig, axes = new_figure(1, 2, figsize=(11.0, 4.5), gridspec_kw={"width_ratios": (1.6, 1.0)})
    ax_speed, ax_traj = axes.ravel()

    t = np.asarray(result.t)
    ax_speed.plot(t, np.asarray(result.channels["top_speed"]) * to_rpm, lw=0.8, label="top drive")
    ax_speed.plot(t, np.asarray(result.channels["bit_speed"]) * to_rpm, lw=0.8, label="bit")
    ax_speed.axvspan(*result.stick.window, color="0.92", zorder=0, label="analysis window")
    ax_speed.set_xlabel("time t [s]")
    ax_speed.set_ylabel("angular speed [rpm]")
    ax_speed.set_title(f"a1 = {format_quantity(result.a1, 'm/s')}")
    ax_speed.legend(loc="best", fontsize="small")

    theta = np.linspace(0.0, 2.0 * np.pi, 361)
    c_mm = clearance * 1e3
    ax_traj.plot(c_mm * np.cos(theta), c_mm * np.sin(theta), "k--", lw=0.8, label="clearance")
    x = np.atleast_2d(np.asarray(result.channels["lateral_x"]).T).T * 1e3
    y = np.atleast_2d(np.asarray(result.channels["lateral_y"]).T).T * 1e3
    for j, depth in enumerate(np.asarray(result.monitor_depths)):
        ax_traj.plot(x[:, j], y[:, j], lw=0.6, label=f"{depth:g} m")
    ax_traj.set_aspect("equal")
    ax_traj.set_xlabel("lateral offset x [mm]")
    ax_traj.set_ylabel("lateral offset y [mm]")
    ax_traj.set_title("axis trajectories")
    ax_traj.legend(loc="upper right", fontsize="x-small")
    fig.savefig(path, dpi=130)
