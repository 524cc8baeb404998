"""The N-D study on the paper case: three uncertain inputs (a1, a5, WOB), direct Monte Carlo.

    python bench/nd_study.py direct --n 300 --workers 2      # i.i.d. direct simulations
    python bench/nd_study.py sweep --n 256 --workers 2       # the sweep database (Sobol design)
    python bench/nd_study.py report --out data/nd_accuracy_report.json

The joint law (`study_law`): ``a1`` the paper's lognormal (mean 3.429e-3 m/s, variance
7.9474e-7 m^2/s^2, moment-matched), ``a5`` uniform +-10 % about 1475 N m (the coefficient is
fitted to sparse data), WOB normal with mean 100 kN and standard deviation 5 kN (+-10 % at two
standard deviations), independent. Direct runs are drawn i.i.d. from it (seed 2026) and stored
in ``data/nd_direct_mc.h5``: the points, the bit speed on t = 0:0.1:100 s and the stick flags.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import h5py
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DIRECT = ROOT / "data" / "nd_direct_mc.h5"
SEED = 2026
#: (name, path, lo, hi, units): the box of the study's sweep
AXES = (
    ("a1", "bit_torque.a1", 1.0e-3, 8.0e-3, "m/s"),
    ("a5", "bit_torque.a5", 1327.5, 1622.5, "N m"),
    ("wob", "bit_torque.wob", 8.0e4, 1.2e5, "N"),
)


def study_space():
    from uqdrill.params import paper_parameters
    from uqdrill.space import Axis, ParameterSpace

    axes = [Axis(name=n, path=p, lo=lo, hi=hi, units=u) for n, p, lo, hi, u in AXES]
    return ParameterSpace(axes, params=paper_parameters())


def study_law():
    import chaospy
    from scipy import stats

    from uqdrill.uq import PAPER_MEAN, PAPER_VARIANCE, lognormal_from_moments
    from uqdrill.uq._joint import JointLaw

    return JointLaw(
        {
            "a1": lognormal_from_moments(PAPER_MEAN, PAPER_VARIANCE),
            "a5": chaospy.Uniform(1327.5, 1622.5),
            "wob": stats.norm(1.0e5, 5.0e3),
        }
    )


def _run(point: np.ndarray) -> dict:
    from uqdrill.params import paper_parameters
    from uqdrill.simulation import simulate

    params = study_space().apply(paper_parameters(), point)
    t0 = time.perf_counter()
    try:
        res = simulate(params)
    except Exception as exc:  # a failed run is recorded, never dropped silently
        return {"point": point, "ok": False, "message": f"{type(exc).__name__}: {exc}"}
    return {
        "point": point,
        "ok": True,
        "t": res.t,
        "bit_speed": res.channels["bit_speed"],
        "stick_slip": bool(res.stick.stick_slip),
        "ssi": float(res.stick.ssi),
        "wall": time.perf_counter() - t0,
    }


def direct(n: int, workers: int) -> None:
    """Draw ``n`` i.i.d. points of the law and simulate those not yet in the file."""
    points = study_law().rvs(n, random_state=SEED)
    DIRECT.parent.mkdir(exist_ok=True)
    with h5py.File(DIRECT, "a") as f:
        done = int(f.attrs.get("n_done", 0))
        f.attrs["law"] = (
            "a1 lognormal(PAPER_MEAN, PAPER_VARIANCE); a5 U(1327.5, 1622.5); "
            "wob N(1e5, 5e3); independent"
        )
        f.attrs["seed"] = SEED
        f.attrs["command"] = " ".join(sys.argv)
    todo = list(range(done, n))
    print(f"{len(todo)} direct runs to do ({done} done)", flush=True)
    start = time.perf_counter()
    with ProcessPoolExecutor(workers) as pool:
        for k, out in zip(todo, pool.map(_run, points[todo]), strict=True):
            _append(k, out)
            if (k + 1) % 10 == 0:
                el = time.perf_counter() - start
                print(f"  {k + 1}/{n}  {el:.0f} s", flush=True)


def _append(k: int, out: dict) -> None:
    with h5py.File(DIRECT, "a") as f:
        if "points" not in f:
            f.create_dataset("points", (0, 3), maxshape=(None, 3), dtype="f8")
            f.create_dataset("ok", (0,), maxshape=(None,), dtype=bool)
            f.create_dataset("stick_slip", (0,), maxshape=(None,), dtype=bool)
            f.create_dataset("ssi", (0,), maxshape=(None,), dtype="f8")
            f.create_dataset(
                "bit_speed",
                (0, 1001),
                maxshape=(None, 1001),
                dtype="f4",
                compression="gzip",
                shuffle=True,
                chunks=(16, 1001),
            )
        for name in ("points", "ok", "stick_slip", "ssi", "bit_speed"):
            f[name].resize(k + 1, axis=0)
        f["points"][k] = out["point"]
        f["ok"][k] = out["ok"]
        if out["ok"]:
            f["stick_slip"][k] = out["stick_slip"]
            f["ssi"][k] = out["ssi"]
            f["bit_speed"][k] = out["bit_speed"]
            f.attrs["t"] = out["t"]
        f.attrs["n_done"] = k + 1
        f.flush()


SOBOL_DB = ROOT / "data" / "nd_sweep_sobol.h5"


def sweep(n: int, workers: int, path: Path = SOBOL_DB) -> None:
    """The first ``n`` points of the study's scrambled Sobol sequence (seed 0, 256 points: its
    prefixes of 2^m points are themselves balanced designs) into ``path``."""
    from uqdrill.params import paper_parameters
    from uqdrill.space import qmc
    from uqdrill.sweep import run_sweep

    space = study_space()
    points = qmc(space, 256, seed=0)[:n]
    summary = run_sweep(
        paper_parameters(), space, points, path, workers=workers, command=" ".join(sys.argv)
    )
    print(summary)


ADAPTIVE_DB = ROOT / "data" / "nd_sweep_adaptive.h5"
#: 64 Sobol samples + 64 law draws spread by a minimum distance: what the first refinement
#: run chose while its label GP had collapsed (U constant), kept as a law-weighted
#: space-filling design
LAW_SPREAD_DB = ROOT / "data" / "nd_sweep_lawspread.h5"


def adaptive(n_start: int, budget: int, batch: int, workers: int) -> None:
    """The first ``n_start`` Sobol samples (copied from the Sobol database, the same points),
    then ``budget`` samples chosen by AK-MCS-style boundary refinement under the study law."""
    import json as _json
    import shutil

    from uqdrill.params import paper_parameters
    from uqdrill.space import qmc
    from uqdrill.sweep import SweepDatabase, run_sweep
    from uqdrill.uq._adaptive import refine_nd

    if not ADAPTIVE_DB.exists():
        # the first n_start samples of the Sobol run, taken from its journal (one committed
        # file per sample, in completion order: the Sobol run of n_start came first)
        src = SOBOL_DB.with_name(SOBOL_DB.name + ".journal")
        dst = ADAPTIVE_DB.with_name(ADAPTIVE_DB.name + ".journal")
        dst.mkdir(parents=True)
        for item in src.iterdir():
            if item.suffix == ".json" or (item.suffix == ".npz" and int(item.stem) < n_start):
                shutil.copy(item, dst / item.name)
        start = qmc(study_space(), 256, seed=0)[:n_start]
        if len(SweepDatabase(ADAPTIVE_DB)) != n_start:
            raise SystemExit(f"the Sobol journal does not hold its first {n_start} samples")
        # nothing to compute: the copy holds the start design (this also consolidates it)
        run_sweep(paper_parameters(), study_space(), start, ADAPTIVE_DB, workers=workers)
    report = refine_nd(
        paper_parameters(),
        ADAPTIVE_DB,
        study_law(),
        budget=budget,
        batch=batch,
        workers=workers,
        executor="thread",
        command=" ".join(sys.argv),
    )
    out = ROOT / "data" / "nd_refinement.json"
    out.write_text(_json.dumps({"command": " ".join(sys.argv), **report.to_dict()}, indent=1))
    print(report.to_dict())


class _Subset:
    """The first ``n`` samples of a database in completion order (a smaller design)."""

    path = None

    def __init__(self, db, n: int) -> None:
        seq = np.asarray(db.info("seq"))
        self._idx = np.sort(np.argsort(seq, kind="stable")[:n])
        self._db = db
        self.space, self.t, self.channels = db.space, db.t, db.channels
        self.points = db.points[self._idx]

    def __len__(self) -> int:
        return int(self._idx.size)

    def channel(self, name):
        return self._db.channel(name)[self._idx]

    def derived(self, name):
        return self._db.derived(name)[self._idx]


def _pooled(rows: np.ndarray, t: np.ndarray) -> np.ndarray:
    return np.sort(rows[:, (t >= 1.0 - 1e-9)].ravel())


def _ks_sorted(a: np.ndarray, b_cdf) -> float:
    return float(np.max(np.abs(np.arange(1, a.size + 1) / a.size - b_cdf(a))))


def _paired(sub, points, flags, ssi, pooled, grid, full) -> dict:
    """The surrogates evaluated at the direct runs' own points: the comparison without the
    Monte Carlo noise of drawing the points (what is left is the surrogate's error)."""
    from uqdrill.uq import PooledChannel
    from uqdrill.uq._propagate_nd import fit_nd_surrogate

    inside = np.all((points >= sub.space.lower) & (points <= sub.space.upper), axis=1)
    u = sub.space.to_unit(points[inside])
    clf = fit_nd_surrogate(sub, "stick_slip")
    ssi_model = fit_nd_surrogate(sub, "ssi")
    qs = fit_nd_surrogate(sub, PooledChannel("bit_speed"))
    rows, weights = qs.predict(u)
    values = rows.ravel()
    w = np.repeat(weights, rows.shape[1])
    order = np.argsort(values)
    cdf = np.cumsum(w[order]) / w.sum()
    pred = np.interp(grid, values[order], cdf, left=0.0, right=1.0)
    return {
        "n_points": int(inside.sum()),
        "p_stick_slip_error": float(np.mean(clf.predict_proba(u)) - flags[inside].mean()),
        "regime_misclassified": float(np.mean(clf.predict(u) != flags[inside])),
        "mean_ssi_error": float(np.mean(ssi_model.predict(u)[0]) - ssi[inside].mean()),
        "ssi_rmse": float(np.sqrt(np.mean((ssi_model.predict(u)[0] - ssi[inside]) ** 2))),
        "ks_pooled_bit_speed": float(np.max(np.abs(pred - full(grid)))),
    }


def report(out: Path, n_boot: int = 200, noise_only: bool = False) -> None:
    """Surrogates of every design size against the direct runs; bootstrap Monte Carlo noise;
    Sobol indices; propagation time."""
    from uqdrill.sweep import SweepDatabase
    from uqdrill.uq import PooledChannel
    from uqdrill.uq._propagate_nd import _CACHE, propagate_nd, sobol

    law = study_law()
    with h5py.File(DIRECT, "r") as f:
        ok = f["ok"][:]
        speed = f["bit_speed"][:][ok].astype(float)
        flags = f["stick_slip"][:][ok]
        ssi = f["ssi"][:][ok]
        t = np.asarray(f.attrs["t"])
    n_mc = int(ok.sum())
    pooled = _pooled(speed, t)
    grid = np.linspace(0.0, pooled.max() * 1.05, 4000)

    def ecdf(x):
        return lambda y: np.searchsorted(x, y, side="right") / x.size

    points = np.asarray(h5py.File(DIRECT, "r")["points"][:])[ok]
    truth = {"p_stick_slip": float(flags.mean()), "mean_ssi": float(ssi.mean())}
    rng = np.random.default_rng(7)
    boot_ks, boot_p, boot_ssi = [], [], []
    full = ecdf(pooled)
    for _ in range(n_boot):
        idx = rng.integers(0, n_mc, n_mc)
        b = _pooled(speed[idx], t)
        boot_ks.append(float(np.max(np.abs(ecdf(b)(grid) - full(grid)))))
        boot_p.append(float(flags[idx].mean()))
        boot_ssi.append(float(ssi[idx].mean()))
    noise = {
        "method": f"bootstrap over the {n_mc} runs ({n_boot} resamples of whole runs)",
        "ks_pooled_bit_speed_median": float(np.median(boot_ks)),
        "ks_pooled_bit_speed_95": float(np.quantile(boot_ks, 0.95)),
        "p_stick_slip_sd": float(np.std(boot_p)),
        "mean_ssi_sd": float(np.std(boot_ssi)),
        "ks_formula_0.87_over_sqrt_n": 0.87 / np.sqrt(n_mc),
    }

    def plain_mc(n: int, reps: int = 200) -> dict:
        """Error of direct Monte Carlo with n runs: bootstrap resamples of n whole runs from
        the 300, against the 300 (the bootstrap's estimate of the sampling error at n)."""
        ks, dp = [], []
        for _ in range(reps):
            idx = rng.integers(0, n_mc, n)
            ks.append(float(np.max(np.abs(ecdf(_pooled(speed[idx], t))(grid) - full(grid)))))
            dp.append(abs(float(flags[idx].mean()) - truth["p_stick_slip"]))
        return {
            "n": n,
            "ks_median": float(np.median(ks)),
            "ks_95": float(np.quantile(ks, 0.95)),
            "dp_median": float(np.median(dp)),
            "dp_95": float(np.quantile(dp, 0.95)),
        }

    if noise_only:
        result = json.loads(out.read_text())
        result["monte_carlo_noise"] = noise
        result["plain_monte_carlo"] = [plain_mc(n) for n in (32, 64, 128, 256, 300)]
        result["noise_command"] = " ".join(sys.argv)
        out.write_text(json.dumps(result, indent=1))
        print(json.dumps({"updated": str(out)}))
        return
    rows = []
    designs = (("adaptive", ADAPTIVE_DB), ("law_spread", LAW_SPREAD_DB), ("sobol", SOBOL_DB))
    for label, path in designs:
        if not path.exists():
            continue
        db = SweepDatabase(path)
        sizes = sorted({n for n in (32, 64, 80, 96, 112, 128, 256) if n <= len(db)})
        if label != "sobol":  # the first 64 are the Sobol design's
            sizes = [n for n in sizes if n > 64]
        for n in sizes:
            sub = _Subset(db, n)
            t0 = time.perf_counter()
            pout = propagate_nd(sub, law, "stick_slip", n_draws=8000, random_state=1)
            dist = propagate_nd(sub, law, PooledChannel("bit_speed"), random_state=1)
            sout = propagate_nd(sub, law, "ssi", random_state=1)
            fit_time = time.perf_counter() - t0
            ks = float(np.max(np.abs(dist.cdf(grid) - full(grid))))
            paired = _paired(sub, points, flags, ssi, pooled, grid, full)
            rows.append(
                {
                    "design": label,
                    "n_samples": n,
                    "ks_pooled_bit_speed": ks,
                    "ks_over_noise": ks / noise["ks_pooled_bit_speed_median"],
                    "cv_ks_one_sample_law": dist.info["cv_ks"],
                    "p_stick_slip": pout.info["probability"],
                    "abs_dp": abs(pout.info["probability"] - truth["p_stick_slip"]),
                    "dp_over_noise": abs(pout.info["probability"] - truth["p_stick_slip"])
                    / noise["p_stick_slip_sd"],
                    "p_stated_error": pout.info["probability_error"],
                    "mean_ssi": sout.info["mean"],
                    "abs_d_mean_ssi": abs(sout.info["mean"] - truth["mean_ssi"]),
                    "ssi_stated_error": sout.info["mean_error"],
                    "d_mean_ssi_over_noise": abs(sout.info["mean"] - truth["mean_ssi"])
                    / noise["mean_ssi_sd"],
                    "fit_and_propagate_s": fit_time,
                    "paired_at_the_direct_points": paired,
                }
            )
            print(rows[-1], flush=True)
    best = SweepDatabase(ADAPTIVE_DB)
    _CACHE.clear()
    propagate_nd(best, law, "ssi")  # fit once; the timing below is a new law
    propagate_nd(best, law, PooledChannel("bit_speed"))
    propagate_nd(best, law, "stick_slip")
    import chaospy
    from scipy import stats

    from uqdrill.uq import lognormal_from_moments
    from uqdrill.uq._joint import JointLaw

    law2 = JointLaw(
        {
            "a1": lognormal_from_moments(3.6e-3, 4e-7),
            "a5": chaospy.Uniform(1400.0, 1550.0),
            "wob": stats.norm(1.02e5, 4e3),
        }
    )
    timing = {}
    for name, q in (
        ("ssi", "ssi"),
        ("stick_slip", "stick_slip"),
        ("pooled_bit_speed", PooledChannel("bit_speed")),
    ):
        times = []
        for _ in range(5):
            t0 = time.perf_counter()
            propagate_nd(best, law2, q, random_state=2)
            times.append(time.perf_counter() - t0)
        timing[name] = float(np.median(times))
    indices = {}
    for q in ("stick_slip", "mean_bit_speed", "ssi"):
        s = sobol(best, law, q, n=2048)
        indices[q] = s.to_dict()
    result = {
        "command": " ".join(sys.argv),
        "law": "a1 lognormal(mean 3.429e-3, variance 7.9474e-7); a5 U(1327.5, 1622.5) N m; "
        "wob N(1e5, 5e3) N; independent",
        "space": json.loads(study_space().to_json()),
        "n_direct": n_mc,
        "truth_direct": truth,
        "monte_carlo_noise": noise,
        "surrogates": rows,
        "plain_monte_carlo": [plain_mc(n) for n in (32, 64, 128, 256, 300)],
        "propagate_new_law_median_s": timing,
        "sobol_indices_on_surrogate": indices,
    }
    out.write_text(json.dumps(result, indent=1))
    print(json.dumps({"written": str(out)}))


def plot(report_path: Path, out: Path) -> None:
    """Sample efficiency: error against the number of simulations, surrogates (paired, at
    the direct runs' points) and plain Monte Carlo (bootstrap median at n)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rep = json.loads(report_path.read_text())
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    styles = {"adaptive": "o-", "law_spread": "s--", "sobol": "^-"}
    for design, style in styles.items():
        rows = [r for r in rep["surrogates"] if r["design"] == design]
        if design != "sobol":  # the shared first 64 samples
            rows = [
                r for r in rep["surrogates"] if r["design"] == "sobol" and r["n_samples"] == 64
            ] + rows
        n = [r["n_samples"] for r in rows]
        pr = [r["paired_at_the_direct_points"] for r in rows]
        axes[0].loglog(
            n,
            [max(abs(p["p_stick_slip_error"]), 1e-4) for p in pr],
            style,
            label=f"surrogate, {design} design",
        )
        axes[1].loglog(
            n, [p["ks_pooled_bit_speed"] for p in pr], style, label=f"surrogate, {design} design"
        )
    mc = rep["plain_monte_carlo"]
    axes[0].loglog(
        [m["n"] for m in mc],
        [m["dp_median"] for m in mc],
        "k:",
        label="plain Monte Carlo (bootstrap median)",
    )
    axes[1].loglog(
        [m["n"] for m in mc],
        [m["ks_median"] for m in mc],
        "k:",
        label="plain Monte Carlo (bootstrap median)",
    )
    axes[0].set(xlabel="simulations", ylabel="|error of P(stick-slip)|", title="P(stick-slip)")
    axes[1].set(xlabel="simulations", ylabel="KS distance", title="pooled bit speed")
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
    axes[1].legend(fontsize=7)
    fig.suptitle("N-D paper case (a1, a5, WOB): surrogate error at the 300 direct runs' points")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(json.dumps({"figure": str(out)}))


def durations(out: Path) -> None:
    """The stick-duration law of the shipped database against the 300 direct runs (their
    phases recomputed from the stored bit speed with the package's own analysis)."""
    from uqdrill.simulation._derived import analyse_bit_speed
    from uqdrill.sweep import SweepDatabase
    from uqdrill.uq import StickDurations
    from uqdrill.uq._propagate_nd import propagate_nd

    with h5py.File(DIRECT, "r") as f:
        ok = f["ok"][:]
        speed = f["bit_speed"][:][ok].astype(float)
        t = np.asarray(f.attrs["t"])
    db = SweepDatabase(ADAPTIVE_DB)
    params = db.params
    window = (params.analysis.analysis_start, params.numerics.t_end)
    values, weights, n_none = [], [], 0
    for w in speed:
        st = analyse_bit_speed(t, w, threshold=params.analysis.stick_threshold, window=window)
        if st.durations.size:
            values.append(st.durations)
            weights.append(np.full(st.durations.size, 1.0 / st.durations.size))
        else:
            n_none += 1
    n = speed.shape[0]
    vals = np.concatenate(values + [np.zeros(n_none)])
    wts = np.concatenate(weights + [np.ones(n_none)]) / n
    order = np.argsort(vals)
    vals, cum = vals[order], np.cumsum(wts[order])
    law = propagate_nd(db, study_law(), StickDurations(), random_state=1)
    grid = np.linspace(0.0, vals.max() * 1.05, 3000)
    direct_cdf = np.interp(grid, vals, cum, left=0.0, right=1.0)
    direct_cdf[grid < vals[0]] = 0.0
    idx = np.searchsorted(vals, grid, side="right") - 1
    direct_cdf = np.where(idx >= 0, cum[np.clip(idx, 0, None)], 0.0)
    rng = np.random.default_rng(3)
    boot = []
    for _ in range(200):  # bootstrap over whole runs: the reference's own noise
        pick = rng.integers(0, len(values) + n_none, len(values) + n_none)
        p_none = np.mean(pick >= len(values))
        boot.append(float(p_none))
    result = json.loads(out.read_text())
    result["stick_durations"] = {
        "command": " ".join(sys.argv),
        "direct_p_no_stick_phase": n_none / n,
        "surrogate_p_no_stick_phase": law.info["p_no_stick_phase"],
        "surrogate_p_no_stick_phase_error": law.info["p_no_stick_phase_error"],
        "p_no_stick_phase_bootstrap_sd": float(np.std(boot)),
        "ks_whole_law": float(np.max(np.abs(law.cdf(grid) - direct_cdf))),
        "cv_ks_one_sample_law": law.info["cv_ks"],
        "direct_mean_duration_given_stick_s": float(
            np.sum(vals[vals > 0] * wts[order][vals > 0]) / np.sum(wts[order][vals > 0])
        ),
    }
    out.write_text(json.dumps(result, indent=1))
    print(json.dumps(result["stick_durations"]))


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    d = sub.add_parser("direct")
    d.add_argument("--n", type=int, default=300)
    d.add_argument("--workers", type=int, default=2)
    sw = sub.add_parser("sweep")
    sw.add_argument("--n", type=int, default=256)
    sw.add_argument("--workers", type=int, default=2)
    sw.add_argument("--out", type=Path, default=SOBOL_DB)
    ad = sub.add_parser("adaptive")
    ad.add_argument("--start", type=int, default=64)
    ad.add_argument("--budget", type=int, default=64)
    ad.add_argument("--batch", type=int, default=16)
    ad.add_argument("--workers", type=int, default=1)
    nz = sub.add_parser("noise", help="recompute only the Monte Carlo noise of the report")
    nz.add_argument("--out", type=Path, default=ROOT / "data" / "nd_accuracy_report.json")
    du = sub.add_parser("durations", help="stick-duration law vs the direct runs")
    du.add_argument("--out", type=Path, default=ROOT / "data" / "nd_accuracy_report.json")
    pl = sub.add_parser("plot")
    pl.add_argument("--out", type=Path, default=ROOT / "bench" / "nd_sample_efficiency.png")
    rp = sub.add_parser("report")
    rp.add_argument("--out", type=Path, default=ROOT / "data" / "nd_accuracy_report.json")
    args = ap.parse_args(argv)
    if args.cmd == "direct":
        direct(args.n, args.workers)
    elif args.cmd == "sweep":
        sweep(args.n, args.workers, args.out)
    elif args.cmd == "report":
        report(args.out)
    elif args.cmd == "durations":
        durations(args.out)
    elif args.cmd == "plot":
        plot(ROOT / "data" / "nd_accuracy_report.json", args.out)
    elif args.cmd == "noise":
        report(args.out, noise_only=True)
    elif args.cmd == "adaptive":
        adaptive(args.start, args.budget, args.batch, args.workers)
    print(json.dumps({"done": args.cmd}))


if __name__ == "__main__":
    main()
