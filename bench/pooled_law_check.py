"""The N-D law of the pooled bit speed against i.i.d. direct runs of a joint law no study uses.

    python bench/pooled_law_check.py run --n 200 --workers 2     # -> data/pooled_law_direct.json
    python bench/pooled_law_check.py check                       # -> data/pooled_law_check.json

The joint law (`check_law`): ``a1`` gamma with mean 3.6e-3 m/s and standard deviation
0.9e-3 m/s (shape 16), ``a5`` normal with mean 1480 N m and standard deviation 40 N m, WOB
uniform on the sub-range [90, 115] kN, with a Gaussian-copula correlation 0.3 between the
normal scores of ``a1`` and WOB. It lies inside the box of ``data/nd_sweep_adaptive.h5`` up to
a mass of about 4e-4 (``a5``'s normal tails), below `propagate_nd`'s ``mass_tol``; draws
outside the box are redrawn, as `propagate_nd` does, so both sides see the same truncated law.

``run`` draws the points i.i.d. (seed `SEED`), simulates each with the database's own
parameters and numerics (``SweepDatabase(...).params``, the point applied by the database's
space) and reduces each result as the sweep does (`uqdrill.sweep._sample.to_sample`). Per run
it keeps the point, the pooled bit speed's quantiles on `N_LEVELS` levels ``(k + 0.5) / m`` over
the pooling window of ``PooledChannel("bit_speed")`` (t = 1:0.1:100 s, the window the
surrogate is fitted on), the stick-slip and sustained flags and the SSI, so that ``check``
never needs the solver.

``check`` compares the surrogate's pooled law (``propagate_nd(db, law,
PooledChannel("bit_speed"))``) with the pooled direct runs (the equal-weight mixture of the
runs' quantile rows): the KS distance, the direct runs' own KS noise (bootstrap over whole
runs: median and 95 % quantile), P(stick-slip) and E[SSI] against the runs with their
bootstrap standard deviations, and the surrogate's stated error of the law
(`QuantileSurrogate.law_error`).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DATABASE = ROOT / "data" / "nd_sweep_adaptive.h5"
DIRECT = ROOT / "data" / "pooled_law_direct.json"
CHECK = ROOT / "data" / "pooled_law_check.json"
SEED = 1717
#: i.i.d. draws of a law at which the surrogate's own error and regime laws are evaluated
N_LAW_DRAWS = 4000
LAW_DRAWS_SEED = 99
N_LEVELS = 200
#: pooling window of ``PooledChannel("bit_speed")`` on a 100 s database (s)
T_START = 1.0
LAW_TEXT = (
    "a1 gamma(mean 3.6e-3 m/s, sd 0.9e-3 m/s; shape 16); a5 normal(1480, 40) N m; "
    "wob uniform(90e3, 115e3) N; Gaussian copula, correlation 0.3 between a1 and wob; "
    "truncated to the box of data/nd_sweep_adaptive.h5"
)


def check_law():
    """The joint law of this check (module docstring)."""
    from scipy import stats

    from uqdrill.uq import JointLaw

    shape = (3.6e-3 / 0.9e-3) ** 2
    return JointLaw(
        {
            "a1": stats.gamma(shape, scale=3.6e-3 / shape),
            "a5": stats.norm(1480.0, 40.0),
            "wob": stats.uniform(9.0e4, 2.5e4),
        },
        correlation=[[1.0, 0.0, 0.3], [0.0, 1.0, 0.0], [0.3, 0.0, 1.0]],
    )


def draw_points(n: int, space, seed: int = SEED, law=None) -> np.ndarray:
    """``n`` i.i.d. points of the law (default `check_law`) inside the database's box
    (redrawn outside), in the space's axis order."""
    law = check_law() if law is None else law
    lo = np.array([space.axis(k).lo for k in law.names])
    hi = np.array([space.axis(k).hi for k in law.names])
    rng = np.random.default_rng(seed)
    kept = np.empty((0, law.dim))
    while kept.shape[0] < n:
        x = law.rvs(n, rng)
        kept = np.vstack([kept, x[np.all((x >= lo) & (x <= hi), axis=1)]])
    x = kept[:n]
    return np.column_stack([x[:, law.names.index(k)] for k in space.names])


def _run(point: np.ndarray) -> dict:
    from uqdrill.simulation import simulate
    from uqdrill.sweep import SweepDatabase
    from uqdrill.sweep._sample import to_sample
    from uqdrill.sweep._schema import sustained_stick_slip
    from uqdrill.uq._nd import quantile_rows

    db = SweepDatabase(DATABASE)
    t0 = time.perf_counter()
    try:
        sample = to_sample(simulate(db.space.apply(db.params, point)), float(point[0]), point)
    except Exception as exc:  # a failed run is recorded, never dropped silently
        return {"point": point.tolist(), "ok": False, "message": f"{type(exc).__name__}: {exc}"}
    sel = sample.t >= T_START - 1e-9
    speed = sample.channels["bit_speed"][sel]
    return {
        "point": point.tolist(),
        "ok": True,
        "quantiles": [round(float(v), 5) for v in quantile_rows(speed[None, :], N_LEVELS)[0]],
        "stick_slip": bool(sample.stick_slip),
        "sustained_stick_slip": sustained_stick_slip(
            sample.stick_starts, sample.stick_durations, sample.window
        ),
        "ssi": float(sample.ssi),
        "wall_s": round(time.perf_counter() - t0, 3),
    }


def _provenance(argv: list[str]) -> dict:
    """The benchmarks' provenance record (`bench/_provenance.py`)."""
    from _provenance import provenance

    seeds = {"direct runs": SEED, "law draws": LAW_DRAWS_SEED}
    return provenance(seeds=seeds, command=["bench/pooled_law_check.py", *argv])


def run(n: int, workers: int, argv: list[str]) -> None:
    """Simulate ``n`` i.i.d. draws of the law and write the per-run results."""
    from uqdrill.sweep import SweepDatabase

    db = SweepDatabase(DATABASE)
    points = draw_points(n, db.space)
    runs: list[dict] = []
    start = time.perf_counter()
    with ProcessPoolExecutor(workers) as pool:
        for k, out in enumerate(pool.map(_run, points)):
            runs.append(out)
            if (k + 1) % 10 == 0:
                print(f"  {k + 1}/{n}  {time.perf_counter() - start:.0f} s", flush=True)
    result = {
        "law": LAW_TEXT,
        "seed": SEED,
        "n_runs": n,
        "n_ok": sum(r["ok"] for r in runs),
        "database": DATABASE.name,
        "params_hash": db.params_hash,
        "axes": list(db.space.names),
        "units": {"point": ["m/s", "N m", "N"], "quantiles": "rad/s", "ssi": "1"},
        "pooling_window_s": [T_START, float(np.asarray(db.t)[-1])],
        "n_levels": N_LEVELS,
        "levels": "(k + 0.5) / n_levels, k = 0 .. n_levels - 1 (inverted empirical CDF)",
        "wall_s": round(time.perf_counter() - start, 1),
        "provenance": {**_provenance(argv), "seed": SEED, "workers": workers},
        "runs": runs,
    }
    DIRECT.write_text(json.dumps(result, separators=(",", ":")))
    print(json.dumps({"written": str(DIRECT), "n_ok": result["n_ok"], "wall_s": result["wall_s"]}))


def load_direct(path: Path = DIRECT) -> dict:
    """The committed per-run results as arrays: ``points`` (n, 3), ``quantiles`` (n, m),
    ``stick_slip``, ``sustained_stick_slip``, ``ssi`` (n,) (failed runs left out)."""
    data = json.loads(path.read_text())
    runs = [r for r in data["runs"] if r["ok"]]
    return {
        "points": np.array([r["point"] for r in runs]),
        "quantiles": np.array([r["quantiles"] for r in runs]),
        "stick_slip": np.array([r["stick_slip"] for r in runs]),
        "sustained_stick_slip": np.array([r["sustained_stick_slip"] for r in runs]),
        "ssi": np.array([r["ssi"] for r in runs]),
    }


def pooled_cdf(rows: np.ndarray, grid: np.ndarray, counts: np.ndarray | None = None) -> np.ndarray:
    """CDF on ``grid`` of the mixture of the runs' empirical laws (quantile rows), each run
    weighted by ``counts`` (default 1)."""
    n, m = rows.shape
    w = np.ones(n) if counts is None else np.asarray(counts, float)
    values = rows.ravel()
    weights = np.repeat(w / w.sum() / m, m)
    order = np.argsort(values, kind="stable")
    cum = np.concatenate([[0.0], np.cumsum(weights[order])])
    return cum[np.searchsorted(values[order], grid, side="right")]


def grid_of(rows: np.ndarray) -> np.ndarray:
    """The evaluation grid of the KS distances: every value of the runs and a fine uniform
    grid over their range (the supremum of a step CDF against another is at their jumps)."""
    return np.union1d(rows.ravel(), np.linspace(0.0, rows.max() * 1.05, 4000))


def bootstrap_noise(
    rows: np.ndarray, flags: np.ndarray, ssi: np.ndarray, n_boot: int = 1000, seed: int = 7
) -> dict:
    """The direct runs' Monte Carlo noise, by bootstrap over whole runs (a run's time samples
    are correlated; a run is one draw of the law): the KS distance of a resample's pooled law
    to the full one (median, 95 % quantile) and the standard deviations of P(stick-slip) and
    E[SSI]."""
    rng = np.random.default_rng(seed)
    n = rows.shape[0]
    grid = grid_of(rows)
    full = pooled_cdf(rows, grid)
    ks, p, e = [], [], []
    for _ in range(n_boot):
        counts = np.bincount(rng.integers(0, n, n), minlength=n)
        ks.append(float(np.max(np.abs(pooled_cdf(rows, grid, counts) - full))))
        p.append(float(np.average(flags, weights=counts)))
        e.append(float(np.average(ssi, weights=counts)))
    return {
        "method": f"bootstrap over the {n} runs ({n_boot} resamples of whole runs, seed {seed})",
        "ks_median": float(np.median(ks)),
        "ks_95": float(np.quantile(ks, 0.95)),
        "p_stick_slip_sd": float(np.std(p)),
        "mean_ssi_sd": float(np.std(e)),
    }


def surrogate_vs_direct(db, direct: dict, *, random_state: int = 1) -> dict:
    """The surrogate's pooled law, P(stick-slip) and E[SSI] under `check_law` against the runs."""
    from uqdrill.uq import PooledChannel
    from uqdrill.uq._propagate_nd import fit_surrogate, propagate_nd

    law = check_law()
    rows = direct["quantiles"]
    grid = grid_of(rows)
    full = pooled_cdf(rows, grid)
    dist = propagate_nd(db, law, PooledChannel("bit_speed"), random_state=random_state)
    ks = float(np.max(np.abs(dist.cdf(grid) - full)))
    gap = (grid > 0.5) & (grid < 2.5)
    model = fit_surrogate(db, PooledChannel("bit_speed"))
    u_law = db.space.to_unit(draw_points(N_LAW_DRAWS, db.space, seed=LAW_DRAWS_SEED))
    own = float(model.law_error(u_law)) if hasattr(model, "law_error") else float("nan")
    stated = float(dist.info.get("ks_error", own))
    # the same model at the direct runs' own points: no Monte Carlo noise of drawing the points
    pts, pw = model.predict(db.space.to_unit(direct["points"]))
    paired = _rows_cdf(pts, pw, grid)
    regimes = _per_regime(model, u_law, direct, grid)
    pout = propagate_nd(db, law, "stick_slip", n_draws=8000, random_state=random_state)
    sout = propagate_nd(db, law, "ssi", random_state=random_state)
    return {
        "ks_pooled_bit_speed": ks,
        "ks_paired_at_the_direct_points": float(np.max(np.abs(paired - full))),
        "mass_0.5_to_2.5_rad_s": {
            "surrogate": float(_mass(dist.cdf, 0.5, 2.5)),
            "direct": float(_mass(lambda x: pooled_cdf(rows, np.atleast_1d(x)), 0.5, 2.5)),
        },
        "worst_point_rad_s": float(grid[np.argmax(np.abs(dist.cdf(grid) - full))]),
        "ks_in_0.5_to_2.5_rad_s": float(np.max(np.abs(dist.cdf(grid) - full)[gap])),
        "stated_law_error": stated,
        "stated_law_error_from": "propagate_nd info['ks_error']"
        if "ks_error" in dist.info
        else f"QuantileSurrogate.law_error at {N_LAW_DRAWS} i.i.d. draws",
        "law_error_at_iid_draws": own,
        "per_regime": regimes,
        "cv_ks_one_sample_law": float(dist.info["cv_ks"]),
        "p_stick_slip": pout.info["probability"],
        "p_stick_slip_error": pout.info["probability_error"],
        "mean_ssi": sout.info["mean"],
        "mean_ssi_error": sout.info["mean_error"],
    }


def _per_regime(model, u: np.ndarray, direct: dict, grid: np.ndarray) -> dict:
    """Each regime's pooled law: the surrogate's rows of that regime weighted by its
    probability at the law's draws, against the runs flagged so (the regimes' own bootstrap
    noise: resampling the runs of that regime)."""
    rows, weights = model.predict(u)
    n = u.shape[0]
    out = {}
    for k, g in enumerate((True, False)):
        sel = direct["stick_slip"] == g
        if not sel.any():
            continue
        part = slice(k * n, (k + 1) * n) if len(model.parts_) == 2 else slice(None)
        sur = _rows_cdf(rows[part], weights[part], grid)
        runs = direct["quantiles"][sel]
        noise = bootstrap_noise(runs, direct["stick_slip"][sel], direct["ssi"][sel], n_boot=400)
        out["stick_slip" if g else "no_stick_slip"] = {
            "n_runs": int(sel.sum()),
            "ks": float(np.max(np.abs(sur - pooled_cdf(runs, grid)))),
            "noise_ks_median": noise["ks_median"],
            "noise_ks_95": noise["ks_95"],
        }
    return out


def study_law_check(db) -> dict:
    """The study law (`pipelines/nd_study.py`) against its direct runs
    (``data/nd_direct_mc.h5``, pooled on t >= 1 s), the same comparison."""
    import h5py

    from uqdrill.uq import PooledChannel
    from uqdrill.uq._nd import quantile_rows
    from uqdrill.uq._propagate_nd import fit_surrogate, propagate_nd

    sys.path.insert(0, str(ROOT / "pipelines"))
    from nd_study import study_law

    with h5py.File(ROOT / "data" / "nd_direct_mc.h5", "r") as f:
        ok = f["ok"][:]
        t = np.asarray(f.attrs["t"])
        rows = quantile_rows(f["bit_speed"][:][ok].astype(float)[:, t >= T_START - 1e-9], N_LEVELS)
        flags, ssi = f["stick_slip"][:][ok], f["ssi"][:][ok]
    grid = grid_of(rows)
    dist = propagate_nd(db, study_law(), PooledChannel("bit_speed"), random_state=1)
    model = fit_surrogate(db, PooledChannel("bit_speed"))
    u = db.space.to_unit(draw_points(N_LAW_DRAWS, db.space, LAW_DRAWS_SEED, study_law()))
    own = float(model.law_error(u)) if hasattr(model, "law_error") else float("nan")
    noise = bootstrap_noise(rows, flags, ssi)
    ks = float(np.max(np.abs(dist.cdf(grid) - pooled_cdf(rows, grid))))
    return {
        "n_direct": int(rows.shape[0]),
        "ks_pooled_bit_speed": ks,
        "noise_ks_median": noise["ks_median"],
        "noise_ks_95": noise["ks_95"],
        "stated_law_error": float(dist.info.get("ks_error", own)),
        "law_error_at_iid_draws": own,
    }


def _rows_cdf(rows: np.ndarray, weights: np.ndarray, grid: np.ndarray) -> np.ndarray:
    values = rows.ravel()
    w = np.repeat(weights / weights.sum(), rows.shape[1]) / rows.shape[1]
    order = np.argsort(values, kind="stable")
    cum = np.concatenate([[0.0], np.cumsum(w[order])])
    return cum[np.searchsorted(values[order], grid, side="right")]


def _mass(cdf, a: float, b: float) -> float:
    return float(np.asarray(cdf(np.array([b])))[0] - np.asarray(cdf(np.array([a])))[0])


def check(argv: list[str], label: str) -> None:
    """Surrogate against the committed runs; writes `CHECK` (the entry ``label`` replaced)."""
    from uqdrill.sweep import SweepDatabase
    from uqdrill.uq._propagate_nd import _CACHE

    os.environ.setdefault("UQDRILL_CACHE", "off")  # a measurement refits
    direct = load_direct()
    noise = bootstrap_noise(direct["quantiles"], direct["stick_slip"], direct["ssi"])
    db = SweepDatabase(DATABASE)
    _CACHE.clear()
    t0 = time.perf_counter()
    from uqdrill.uq import PooledChannel
    from uqdrill.uq._propagate_nd import fit_surrogate

    fit_surrogate(db, "stick_slip")  # the classifier, shared by every QoI
    t1 = time.perf_counter()
    fit_surrogate(db, PooledChannel("bit_speed"))
    fit_s = time.perf_counter() - t1
    sur = surrogate_vs_direct(db, direct)
    study = study_law_check(db)
    truth = {
        "p_stick_slip": float(direct["stick_slip"].mean()),
        "p_sustained_stick_slip": float(direct["sustained_stick_slip"].mean()),
        "mean_ssi": float(direct["ssi"].mean()),
    }
    entry = {
        **sur,
        "ks_over_noise_95": sur["ks_pooled_bit_speed"] / noise["ks_95"],
        "within_noise_95": sur["ks_pooled_bit_speed"] <= noise["ks_95"],
        "honest": sur["ks_pooled_bit_speed"] <= 2 * (sur["stated_law_error"] + noise["ks_median"]),
        "dp_over_noise": abs(sur["p_stick_slip"] - truth["p_stick_slip"])
        / noise["p_stick_slip_sd"],
        "d_mean_ssi_over_noise": abs(sur["mean_ssi"] - truth["mean_ssi"]) / noise["mean_ssi_sd"],
        "classifier_fit_s": t1 - t0,
        "pooled_fit_s": fit_s,
        "study_law_against_nd_direct_mc": study,
        "provenance": _provenance(argv),
    }
    out = json.loads(CHECK.read_text()) if CHECK.exists() else {}
    out.update(
        {
            "law": LAW_TEXT,
            "database": DATABASE.name,
            "n_direct": int(direct["quantiles"].shape[0]),
            "truth_direct": truth,
            "monte_carlo_noise": noise,
        }
    )
    out.setdefault("surrogates", {})[label] = entry
    CHECK.write_text(json.dumps(out, indent=1))
    print(json.dumps({"truth": truth, "noise": noise, label: entry}, indent=1, default=str))


def main(argv: list[str] | None = None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("run", help="simulate the i.i.d. direct runs")
    r.add_argument("--n", type=int, default=200)
    r.add_argument("--workers", type=int, default=2)
    c = sub.add_parser("check", help="the surrogate against the committed direct runs")
    c.add_argument("--label", default="current", help="name of this entry in the check file")
    args = ap.parse_args(argv)
    if args.cmd == "run":
        run(args.n, args.workers, argv)
    else:
        check(argv, args.label)


if __name__ == "__main__":
    main()
