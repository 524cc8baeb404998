"""Stochastic stability maps on the paper case: the shipped envelope database, its checks, timing.

    python bench/map.py build --workers 2          # data/envelope_sweep.h5 (Sobol + refinement)
    python bench/map.py validate --n 100 --workers 2   # direct runs at 6 design points
    python bench/map.py bisect --workers 2         # deterministic boundary by bisection
    python bench/map.py time                       # 60 x 60 map timing -> bench/results_map.json

The envelope space: ``a1`` (uncertain, log scale) over [4e-4, 1.6e-2] m/s, which holds all but
~1e-3 of the paper's lognormal with four times its variance; WOB (``bit_torque.wob``, design)
60-140 kN; top-drive speed (``top_drive.omega_target``, design) 60-160 rpm. The build runs a
scrambled Sobol start, then AK-MCS-style boundary refinement (`uqdrill.uq._adaptive.refine_nd`)
of the sustained stick-slip regime and then of the any-stick regime, candidates drawn from the
a1 law with four times the paper's variance (it covers the laws of the variance study) and the
design axes uniform. Store: compact (derived quantities and quantiles), float32.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DB = ROOT / "data" / "envelope_sweep.h5"
VALIDATION = ROOT / "data" / "map_validation.json"
TIMING = ROOT / "bench" / "results_map.json"
RPM = 2.0 * math.pi / 60.0
#: (name, path, lo, hi, units, scale, role)
AXES = (
    ("a1", "bit_torque.a1", 4.0e-4, 1.6e-2, "m/s", "log", "uncertain"),
    ("wob", "bit_torque.wob", 6.0e4, 1.4e5, "N", "linear", "design"),
    ("omega_target", "top_drive.omega_target", 60 * RPM, 160 * RPM, "rad/s", "linear", "design"),
)
N_START = 128
BUDGET_SUSTAINED = 384
BUDGET_ANY = 128
BATCH = 48


def envelope_space():
    from uqdrill.params import paper_parameters
    from uqdrill.space import Axis, ParameterSpace

    axes = [
        Axis(name=n, path=p, lo=lo, hi=hi, units=u, scale=s, role=r)
        for n, p, lo, hi, u, s, r in AXES
    ]
    return ParameterSpace(axes, params=paper_parameters())


def a1_law(variance_factor: float = 1.0):
    from uqdrill.uq import PAPER_MEAN, PAPER_VARIANCE, lognormal_from_moments
    from uqdrill.uq._joint import JointLaw

    return JointLaw({"a1": lognormal_from_moments(PAPER_MEAN, variance_factor * PAPER_VARIANCE)})


def build(workers: int, n_start: int, budget_sustained: int, budget_any: int) -> None:
    from uqdrill.params import paper_parameters
    from uqdrill.space import qmc
    from uqdrill.sweep import SweepDatabase, run_sweep
    from uqdrill.uq._adaptive import refine_nd

    command = " ".join(["python", "bench/map.py", *sys.argv[1:]])
    t0 = time.perf_counter()
    space = envelope_space()
    params = paper_parameters()
    common = {"workers": workers, "command": command}
    run_sweep(
        params,
        space,
        qmc(space, n_start, seed=0),
        DB,
        store="compact",
        dtype="float32",
        **common,
    )
    log = {"command": command, "start": n_start, "refinement": []}
    law = a1_law(4.0)
    for regime, budget in (("sustained_stick_slip", budget_sustained), ("stick_slip", budget_any)):
        if budget <= 0:
            continue
        rep = refine_nd(
            params,
            DB,
            law,
            budget=budget,
            batch=BATCH,
            criterion="boundary",
            regime=regime,
            tol=1e-3,
            **common,
        )
        log["refinement"].append({"regime": regime, **rep.to_dict()})
        print(json.dumps(log["refinement"][-1]), flush=True)
    db = SweepDatabase(DB)
    log["n_samples"] = len(db)
    log["n_failed"] = len(db.failed)
    log["wall_s"] = time.perf_counter() - t0
    out = DB.with_name("envelope_build.json")
    out.write_text(json.dumps(log, indent=1))
    print(json.dumps({"n_samples": len(db), "wall_s": log["wall_s"]}), flush=True)


# ---------------------------------------------------------------- direct runs (validation)


def _run(point: np.ndarray) -> dict:
    from uqdrill.params import paper_parameters
    from uqdrill.simulation import simulate
    from uqdrill.sweep._schema import sustained_stick_slip

    params = envelope_space().apply(paper_parameters(), point)
    try:
        res = simulate(params)
    except Exception as exc:  # a failed run is recorded, never dropped silently
        return {"point": point.tolist(), "ok": False, "message": f"{type(exc).__name__}: {exc}"}
    st = res.stick
    window = tuple(float(w) for w in st.window)
    return {
        "point": point.tolist(),
        "ok": True,
        "stick_slip": bool(st.stick_slip),
        "sustained_stick_slip": bool(
            sustained_stick_slip(np.asarray(st.starts), np.asarray(st.durations), window)
        ),
    }


def validate(n: int, workers: int, wob_rpm: list[tuple[float, float]]) -> None:
    """``n`` i.i.d. draws of the paper's a1 law at each design point, simulated directly,
    against the map's P(sustained stick-slip) and its band."""
    import uqdrill
    from uqdrill.sweep import SweepDatabase

    command = " ".join(["python", "bench/map.py", *sys.argv[1:]])
    law = a1_law(1.0)
    db = SweepDatabase(DB)
    rows = []
    done = json.loads(VALIDATION.read_text()).get("points", []) if VALIDATION.exists() else []
    cached = {(r["wob_kN"], r["rpm"]): r for r in done if r.get("n_runs", 0) >= n}
    start = time.perf_counter()
    for k, (wob_kn, rpm) in enumerate(wob_rpm):
        if (wob_kn, rpm) in cached:
            rows.append(cached[(wob_kn, rpm)])
            continue
        a1 = law.rvs(n, random_state=1000 + k)[:, 0]
        pts = np.column_stack([a1, np.full(n, wob_kn * 1e3), np.full(n, rpm * RPM)])
        with ProcessPoolExecutor(workers) as pool:
            outs = list(pool.map(_run, pts))
        ok = [o for o in outs if o["ok"]]
        sus = np.array([o["sustained_stick_slip"] for o in ok], float)
        anyf = np.array([o["stick_slip"] for o in ok], float)
        m = uqdrill.stability_map(
            db, law, grid={"wob": [wob_kn * 1e3], "omega_target": [rpm * RPM]}
        )
        p_map = float(m.p_sustained[0, 0])
        band = float(m.p_sustained_error[0, 0])
        p_dir = float(sus.mean())
        mc_se = float(np.sqrt(max(p_dir * (1 - p_dir), 1.0 / len(ok)) / len(ok)))
        rows.append(
            {
                "wob_kN": wob_kn,
                "rpm": rpm,
                "n_runs": len(ok),
                "n_failed": len(outs) - len(ok),
                "seed": 1000 + k,
                "p_sustained_direct": p_dir,
                "p_sustained_direct_se": mc_se,
                "p_any_stick_direct": float(anyf.mean()),
                "p_sustained_map": p_map,
                "p_sustained_map_band": band,
                "p_any_stick_map": float(m.p_stick[0, 0]),
                "abs_error": abs(p_map - p_dir),
                "inside_band": bool(abs(p_map - p_dir) <= band),
                "inside_band_with_mc_noise": bool(
                    abs(p_map - p_dir) <= math.hypot(band, 2 * mc_se)
                ),
            }
        )
        print(json.dumps(rows[-1]), f"{time.perf_counter() - start:.0f} s", flush=True)
        _write_validation(command, rows, n)
    _write_validation(command, rows, n)


def _write_validation(command: str, rows: list[dict], n: int) -> None:
    prev = json.loads(VALIDATION.read_text()) if VALIDATION.exists() else {}
    prev.update(
        {
            "command": command,
            "law": "a1 lognormal(mean 3.429e-3 m/s, variance 7.9474e-7 m^2/s^2)",
            "database": "data/envelope_sweep.h5",
            "runs_per_point": n,
            "points": rows,
            "n_abs_error_le_0.05": int(sum(r["abs_error"] <= 0.05 for r in rows)),
            "n_inside_band": int(sum(r["inside_band"] for r in rows)),
        }
    )
    VALIDATION.write_text(json.dumps(prev, indent=1))


def bisect(workers: int, wobs_kn: list[float], rpm: float, steps: int) -> None:
    """Deterministic boundary at the nominal a1: the top-drive speed at which sustained
    stick-slip ends, by bisection of direct runs at each WOB, against the map's boundary."""
    import uqdrill
    from uqdrill.sweep import SweepDatabase
    from uqdrill.uq import PAPER_MEAN

    command = " ".join(["python", "bench/map.py", *sys.argv[1:]])
    db = SweepDatabase(DB)
    lo_rpm, hi_rpm = 60.0, 160.0
    m = uqdrill.stability_map(db, a1_law(1.0))
    rows = []

    def sus(wob_kn: float, r: float) -> bool:
        out = _run(np.array([PAPER_MEAN, wob_kn * 1e3, r * RPM]))
        if not out["ok"]:
            raise RuntimeError(out["message"])
        return out["sustained_stick_slip"]

    from concurrent.futures import ThreadPoolExecutor

    prev_rows = {}
    if VALIDATION.exists():
        prev = json.loads(VALIDATION.read_text()).get("deterministic_boundary", {})
        prev_rows = {(r["wob_kN"], r["runs"]): r for r in prev.get("rows", [])}

    def one(wob_kn: float) -> dict:
        cached = prev_rows.get((wob_kn, steps + 2))
        if cached is not None:  # the direct runs of an earlier call (same WOB, same steps)
            keep = ("wob_kN", "runs", "bracket_rpm", "stick_slip_below", "all")
            return {k: cached[k] for k in keep if k in cached}
        a, b = lo_rpm, hi_rpm
        fa, fb = sus(wob_kn, a), sus(wob_kn, b)
        runs = 2
        if fa == fb:
            return {"wob_kN": wob_kn, "runs": runs, "bracket_rpm": None, "all": fa}
        for _ in range(steps):
            c = 0.5 * (a + b)
            fc = sus(wob_kn, c)
            runs += 1
            if fc == fa:
                a = c
            else:
                b = c
        return {"wob_kN": wob_kn, "runs": runs, "bracket_rpm": [a, b], "stick_slip_below": fa}

    rpm_step = float(m.grid["omega_target"][1] - m.grid["omega_target"][0]) / RPM
    with ThreadPoolExecutor(workers) as pool:
        for r in pool.map(one, wobs_kn):
            b = m.deterministic_boundary_at("wob", r["wob_kN"] * 1e3)
            r["map_boundary_rpm"] = None if b is None else b / RPM
            if r["bracket_rpm"] is not None and b is not None:
                mid = 0.5 * sum(r["bracket_rpm"])
                half = 0.5 * (r["bracket_rpm"][1] - r["bracket_rpm"][0])
                r["abs_difference_rpm"] = abs(b / RPM - mid)
                r["agrees_along_rpm"] = bool(abs(b / RPM - mid) <= half + rpm_step)
                # the boundary is steep in WOB here: the distance to the map's boundary
                # curve in grid cells (either direction), the map's own resolution
                cells = _cells_to_boundary(m, r["wob_kN"] * 1e3, mid * RPM)
                r["distance_to_map_boundary_cells"] = cells
                r["agrees_within_resolution"] = bool(cells <= 1.0 + half / rpm_step)
            rows.append(r)
            print(json.dumps(r), flush=True)
    prev = json.loads(VALIDATION.read_text()) if VALIDATION.exists() else {}
    prev["deterministic_boundary"] = {
        "command": command,
        "a1": PAPER_MEAN,
        "map_resolution_rpm": rpm_step,
        "rows": rows,
    }
    VALIDATION.write_text(json.dumps(prev, indent=1))


def _cells_to_boundary(m, wob: float, omega: float) -> float:
    """Distance from ``(wob, omega)`` to the zero contour of the map's nominal latent, in grid
    steps of each axis (the contour traced on a 4x finer bilinear resampling)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    dx, dy = m.x[1] - m.x[0], m.y[1] - m.y[0]
    fig, ax = plt.subplots()
    cs = ax.contour(m.x / dx, m.y / dy, m.nominal_latent.T, levels=[0.0])
    segs = [np.asarray(p) for p in cs.allsegs[0] if len(p)]
    plt.close(fig)
    if not segs:
        return float("inf")
    pts = np.vstack(segs)
    # densify the polyline so the distance to it is the distance to its segments
    fine = []
    for seg in segs:
        for a, b in zip(seg[:-1], seg[1:], strict=True):
            fine.append(a + np.linspace(0, 1, 20)[:, None] * (b - a))
    pts = np.vstack(fine) if fine else pts
    return float(np.min(np.hypot(pts[:, 0] - wob / dx, pts[:, 1] - omega / dy)))


def timing(repeats: int) -> None:
    """60 x 60 maps from the shipped database: with the kernels file (a fresh process's first
    map: conditioning the GPs on the stored hyperparameters, then the map) and with the
    surrogates in memory (a new law); the one-off hyperparameter fit for reference."""
    import uqdrill
    from uqdrill.maps._models import _CACHE, fit_map_models
    from uqdrill.sweep import SweepDatabase

    db = SweepDatabase(DB)
    t0 = time.perf_counter()
    fit_map_models(db, hyperparameters=False)
    fit = time.perf_counter() - t0
    _CACHE.clear()
    t0 = time.perf_counter()
    first = uqdrill.stability_map(db, a1_law(1.0))
    cold = time.perf_counter() - t0
    times = []
    for k in range(repeats):
        t0 = time.perf_counter()
        uqdrill.stability_map(db, a1_law(0.25 * 2**k))
        times.append(time.perf_counter() - t0)
    out = {
        "command": " ".join(["python", "bench/map.py", *sys.argv[1:]]),
        "database": "data/envelope_sweep.h5",
        "n_samples": len(db),
        "grid": "60 x 60 (wob x omega_target), 32 law nodes, surrogates on 20 x 20 x 32",
        "kernels_from": first.info["kernels_from"],
        "map_with_kernels_file_s": cold,
        "map_new_law_median_s": float(np.median(times)),
        "map_new_law_s": times,
        "hyperparameter_fit_once_s": fit,
        "target_s": 10.0,
        "machine": f"{os.cpu_count()} cores shared with other jobs, load average "
        f"{os.getloadavg()[0]:.1f} at the end of the run",
    }
    TIMING.write_text(json.dumps(out, indent=1))
    print(json.dumps(out))


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    b = sub.add_parser("build")
    b.add_argument("--workers", type=int, default=2)
    b.add_argument("--start", type=int, default=N_START)
    b.add_argument("--budget-sustained", type=int, default=BUDGET_SUSTAINED)
    b.add_argument("--budget-any", type=int, default=BUDGET_ANY)
    v = sub.add_parser("validate")
    v.add_argument("--n", type=int, default=100)
    v.add_argument("--workers", type=int, default=2)
    v.add_argument("--at", nargs="+", required=True, help="WOB_kN:RPM pairs")
    bi = sub.add_parser("bisect")
    bi.add_argument("--workers", type=int, default=2)
    bi.add_argument("--wob", nargs="+", type=float, default=[70.0, 85.0, 100.0, 115.0, 130.0])
    bi.add_argument("--rpm", type=float, default=100.0)
    bi.add_argument("--steps", type=int, default=6)
    t = sub.add_parser("time")
    t.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args(argv)
    if args.cmd == "build":
        build(args.workers, args.start, args.budget_sustained, args.budget_any)
    elif args.cmd == "validate":
        pairs = [tuple(float(x) for x in s.split(":")) for s in args.at]
        validate(args.n, args.workers, pairs)
    elif args.cmd == "bisect":
        bisect(args.workers, args.wob, args.rpm, args.steps)
    elif args.cmd == "time":
        timing(args.repeats)


if __name__ == "__main__":
    main()
