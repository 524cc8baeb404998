"""Twin experiments: records made from held-out database samples, with realistic noise.

A twin record needs no new simulation: one database sample is left out of the surrogate, its
``top_torque`` and ``top_speed`` channels become the record, and sensor errors are added (a
calibration gain per channel, white noise per sample, dropped samples that make the sampling
unequal). Calibrating it and checking whether the credible interval holds the sample's ``a1``
measures the coverage of the whole chain (statistics, surrogate error, noise model, sampler).
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from uqdrill._types import CompactSweepReader, FullSweepReader, ParamsReader
from uqdrill.calibrate._likelihood import NoiseModel
from uqdrill.calibrate._record import SurfaceRecord
from uqdrill.calibrate._stats import DEFAULT_STATISTICS, database_statistics, database_window
from uqdrill.calibrate._surrogate import fit_database_surrogate

__all__ = [
    "TwinNoise",
    "coverage_experiment",
    "coverage_experiment_nd",
    "noisy_record",
    "simulate_surface",
    "twin_record",
]


@dataclass(frozen=True)
class TwinNoise:
    """Sensor errors of a twin record.

    Attributes
    ----------
    torque_gain_sd, speed_gain_sd : float
        Standard deviation of the channel's calibration gain (relative; a torque from the
        motor current is typically a few per cent off, an encoder speed much less).
    white_torque, white_speed : float
        White noise per sample (N m, rad/s).
    drop_fraction : float
        Fraction of samples dropped at random (unequal sampling, resampled on reading).
    """

    torque_gain_sd: float = 0.03
    speed_gain_sd: float = 0.005
    white_torque: float = 100.0
    white_speed: float = 0.05
    drop_fraction: float = 0.05

    def scaled(self, factor: float) -> TwinNoise:
        """All errors times ``factor`` (sampling kept)."""
        return TwinNoise(
            self.torque_gain_sd * factor,
            self.speed_gain_sd * factor,
            self.white_torque * factor,
            self.white_speed * factor,
            self.drop_fraction,
        )

    def noise_model(self) -> NoiseModel:
        """The :class:`NoiseModel` that states these errors (what a careful user would give)."""
        rel_t, rel_s = self.torque_gain_sd, self.speed_gain_sd
        return NoiseModel(
            relative={
                "torque_mean": rel_t,
                "torque_std": rel_t,
                "speed_mean": rel_s,
                "speed_std": rel_s,
                "period": 0.05,
            },
            absolute={
                "torque_mean": 10.0,
                "torque_std": 10.0,
                "speed_mean": 1e-3,
                "speed_std": 1e-3,
                "period": 0.2,
            },
            white_sd={"top_torque": self.white_torque, "top_speed": self.white_speed},
        )


def twin_record(
    db: FullSweepReader,
    index: int,
    noise: TwinNoise,
    rng: np.random.Generator,
    *,
    duration: float | None = None,
    t0: float | None = None,
) -> SurfaceRecord:
    """The record of database sample ``index`` over ``[t0, t0 + duration]`` with ``noise``.

    Default window: the last ``duration`` seconds of the analysis window
    (:func:`database_window`; all of it without ``duration``).
    """
    t = np.asarray(db.t, dtype=float)
    if t0 is None:
        start, stop = database_window(db, duration)
    else:
        start, stop = t0, (t[-1] if duration is None else t0 + duration)
    keep = (t >= start - 1e-9) & (t <= stop + 1e-9)
    torque = np.asarray(db.channel("top_torque")[index], dtype=float)[keep]
    speed = np.asarray(db.channel("top_speed")[index], dtype=float)[keep]
    return noisy_record(
        t[keep],
        torque,
        speed,
        noise,
        rng,
        source=f"twin of sample {index} (a1 = {float(db.a1[index]):.6g} m/s)",
    )


def noisy_record(
    t: Any,
    torque: Any,
    speed: Any,
    noise: TwinNoise,
    rng: np.random.Generator,
    *,
    source: str = "",
) -> SurfaceRecord:
    """A record of the noise-free channels ``torque`` (N m) and ``speed`` (rad/s) at times ``t``
    (s, regular) with the sensor errors ``noise`` (a gain per channel, white noise, drops)."""
    tt = np.asarray(t, dtype=float)
    n = tt.size
    torque = np.asarray(torque, dtype=float) * rng.normal(1.0, noise.torque_gain_sd)
    torque = torque + rng.normal(0.0, noise.white_torque, n)
    speed = np.asarray(speed, dtype=float) * rng.normal(1.0, noise.speed_gain_sd)
    speed = speed + rng.normal(0.0, noise.white_speed, n)
    kept = rng.random(n) >= noise.drop_fraction
    kept[[0, -1]] = True
    return SurfaceRecord.from_arrays(
        tt[kept], speed[kept], torque[kept], dt=float(np.median(np.diff(tt))), source=source
    )


def simulate_surface(db: ParamsReader, point: ArrayLike) -> dict[str, Any]:
    """Run the solver at ``point`` (SI, the database's axes) with the database's parameters.

    Returns the top-drive channels over the database's analysis window (``t``,
    ``top_torque``, ``top_speed``), the run's ``stick_slip`` flag and its wall time: a new
    simulation, for twin experiments at points the database does not hold.
    """
    from uqdrill.simulation import simulate

    params = db.space.apply(db.params, np.asarray(point, dtype=float))
    start = time.perf_counter()
    result = simulate(params)
    wall = time.perf_counter() - start
    t = np.asarray(result.t, dtype=float)
    keep = t >= params.analysis.analysis_start - 1e-9
    return {
        "t": t[keep],
        "top_torque": np.asarray(result.channels["top_torque"], dtype=float)[keep],
        "top_speed": np.asarray(result.channels["top_speed"], dtype=float)[keep],
        "stick_slip": bool(result.stick.stick_slip),
        "wall_time_s": wall,
    }


def coverage_experiment(
    db: FullSweepReader,
    *,
    n_twins: int = 24,
    noise: TwinNoise | None = None,
    durations: Sequence[float | None] = (None,),
    noise_factors: Sequence[float] = (1.0,),
    statistics: Sequence[str] = DEFAULT_STATISTICS,
    n_steps: int = 1000,
    random_state: int = 0,
) -> dict[str, Any]:
    """Coverage of the 90 % credible interval over ``n_twins`` twins at spread-out true ``a1``.

    For every record length in ``durations`` (s; ``None``: the database's whole analysis
    window) and noise factor in ``noise_factors`` (times ``noise``), each twin's sample is left
    out of the surrogate, its record made and calibrated with the matching noise model.
    Returns the settings, one row per twin and case, and per case the coverage and the median
    interval width.
    """
    from uqdrill.calibrate._calibrate import calibrate

    noise = TwinNoise() if noise is None else noise
    rng = np.random.default_rng(random_state)
    a1 = np.asarray(db.a1, dtype=float)
    targets = np.linspace(a1[0], a1[-1], n_twins + 2)[1:-1]
    indices = sorted({int(np.argmin(np.abs(a1 - v))) for v in targets})
    cases = []
    rows = []
    started = time.perf_counter()
    for duration in durations:
        window = database_window(db, duration)
        stats = database_statistics(db, statistics, window=window)
        for factor in noise_factors:
            case_noise = noise.scaled(factor)
            case_rows = []
            for i in indices:
                sur = fit_database_surrogate(db, statistics, exclude=[i], statistics=stats)
                rec = twin_record(db, i, case_noise, rng, duration=duration)
                res = calibrate(
                    db,
                    rec,
                    noise=case_noise.noise_model(),
                    surrogate=sur,
                    statistics=statistics,
                    n_steps=n_steps,
                    random_state=int(rng.integers(2**31)),
                    allow_outside=True,  # a refusal would be a miss; it is counted as flagged
                )
                post = res.summary()["posterior"]["a1"]
                row = {
                    "index": i,
                    "true": float(a1[i]),
                    "duration_s": rec.duration,
                    "noise_factor": factor,
                    "mean": post["mean"],
                    "sd": post["sd"],
                    "ci90": post["ci90"],
                    "grid_ci90": res.grid.summary()["ci90"] if res.grid is not None else None,
                    "covered": bool(post["ci90"][0] <= a1[i] <= post["ci90"][1]),
                    "rhat": res.mcmc.rhat.tolist(),
                    "acceptance": res.mcmc.acceptance,
                    "fit_p_value": res.fit_p_value,
                    "flagged": bool(res.warnings),
                }
                case_rows.append(row)
            widths = [r["ci90"][1] - r["ci90"][0] for r in case_rows]
            cases.append(
                {
                    "duration_s": case_rows[0]["duration_s"],
                    "noise_factor": factor,
                    "n_twins": len(case_rows),
                    "coverage_90": float(np.mean([r["covered"] for r in case_rows])),
                    "median_ci90_width": float(np.median(widths)),
                    "mean_posterior_sd": float(np.mean([r["sd"] for r in case_rows])),
                    "n_flagged": int(sum(r["flagged"] for r in case_rows)),
                }
            )
            rows += case_rows
    return {
        "twin_noise": asdict(noise),
        "noise_model": noise.noise_model().as_dict(),
        "statistics": list(statistics),
        "n_steps": n_steps,
        "random_state": random_state,
        "cases": cases,
        "rows": rows,
        "wall_time_s": time.perf_counter() - started,
        "finite": all(math.isfinite(r["mean"]) for r in rows),
    }


def coverage_experiment_nd(
    db: FullSweepReader | CompactSweepReader,
    truths: Any,
    runs: Sequence[Mapping[str, Any]],
    *,
    infer: Sequence[str],
    noise: TwinNoise | None = None,
    statistics: Sequence[str] = DEFAULT_STATISTICS,
    n_steps: int = 1000,
    random_state: int = 0,
    surrogate: Any = None,
) -> dict[str, Any]:
    """Coverage of the 90 % credible intervals of N-D twins: records simulated at ``truths``.

    ``truths (n, D)`` are points of the database's space (SI) the database does not hold,
    ``runs`` the matching :func:`simulate_surface` outputs. Each record gets the sensor errors
    ``noise`` and is calibrated on the whole database, inferring ``infer`` and conditioned on
    the true values of the other axes (what the driller knows). Returns one row per twin and,
    per parameter, the coverage, the median interval width and the ratio of the posterior to
    the prior standard deviation.
    """
    from uqdrill.calibrate._calibrate import calibrate
    from uqdrill.calibrate._nd import fit_nd_surrogate

    noise = TwinNoise() if noise is None else noise
    truths = np.atleast_2d(np.asarray(truths, dtype=float))
    space = db.space
    infer = tuple(infer)
    rng = np.random.default_rng(random_state)
    started = time.perf_counter()
    window = database_window(db, None)
    if surrogate is None:
        first = {n: float(truths[0, space.names.index(n)]) for n in space.names if n not in infer}
        surrogate = fit_nd_surrogate(db, statistics, infer=infer, fixed=first, window=window)
    fit_time = time.perf_counter() - started
    rows = []
    for i, (truth, run) in enumerate(zip(truths, runs, strict=True)):
        fixed = {n: float(truth[space.names.index(n)]) for n in space.names if n not in infer}
        sur = surrogate.conditioned(fixed)
        rec = noisy_record(run["t"], run["top_torque"], run["top_speed"], noise, rng)
        t0 = time.perf_counter()
        res = calibrate(
            db,
            rec,
            noise=noise.noise_model(),
            surrogate=sur,
            statistics=statistics,
            n_steps=n_steps,
            grid=False,
            random_state=int(rng.integers(2**31)),
            allow_outside=True,  # a refusal would be a miss; it is counted as flagged
        )
        summary = res.summary()
        post = summary["posterior"]
        true = {n: float(truth[space.names.index(n)]) for n in infer}
        rows.append(
            {
                "index": i,
                "true": true,
                "conditioned_on": fixed,
                "stick_slip": bool(run["stick_slip"]),
                "mean": {n: post[n]["mean"] for n in infer},
                "sd": {n: post[n]["sd"] for n in infer},
                "ci90": {n: post[n]["ci90"] for n in infer},
                "covered": {
                    n: bool(post[n]["ci90"][0] <= true[n] <= post[n]["ci90"][1]) for n in infer
                },
                "covered_all": all(
                    post[n]["ci90"][0] <= true[n] <= post[n]["ci90"][1] for n in infer
                ),
                "sd_over_prior_sd": summary.get("posterior_sd_over_prior_sd", {}),
                "correlation": post.get("correlation"),
                "rhat": res.mcmc.rhat.tolist(),
                "ess": res.mcmc.ess.tolist(),
                "acceptance": res.mcmc.acceptance,
                "fit_p_value": res.fit_p_value,
                "flagged": bool(res.warnings),
                "warnings": list(res.warnings),
                "calibration_s": time.perf_counter() - t0,
            }
        )
    per = {}
    for n in infer:
        widths = [r["ci90"][n][1] - r["ci90"][n][0] for r in rows]
        per[n] = {
            "coverage_90": float(np.mean([r["covered"][n] for r in rows])),
            "median_ci90_width": float(np.median(widths)),
            "median_sd_over_prior_sd": float(
                np.median([r["sd_over_prior_sd"].get(n, math.nan) for r in rows])
            ),
            "unit": str(space.axis(n).units),
        }
    return {
        "parameters": list(infer),
        "conditioned_on": [n for n in space.names if n not in infer],
        "twin_noise": asdict(noise),
        "noise_model": noise.noise_model().as_dict(),
        "statistics": list(statistics),
        "n_steps": n_steps,
        "random_state": random_state,
        "n_twins": len(rows),
        "per_parameter": per,
        "coverage_all_90": float(np.mean([r["covered_all"] for r in rows])),
        "n_flagged": int(sum(r["flagged"] for r in rows)),
        "max_rhat": float(max(max(r["rhat"]) for r in rows)),
        "min_ess": float(min(min(r["ess"]) for r in rows)),
        "surrogate": surrogate.describe(),
        "surrogate_fit_s": fit_time,
        "rows": rows,
        "wall_time_s": time.perf_counter() - started,
    }
