"""Accuracy report: every propagation method against direct Monte Carlo.

For each input law (by default the paper's uniform, gamma and lognormal at the paper's mean and
variance), ``n_mc`` values of ``a1`` are drawn, simulated directly, and the surrogates' output
laws (pooled bit speed, stick duration, ...) are compared with the Monte Carlo law by
:func:`uqdrill.uq.validate`. The result is plain data for a committed JSON file.

Run on the real case (needs the solver and the shipped database; the committed
``data/accuracy_report.json`` was made with this command)::

    python -m uqdrill.uq._report --db data/paper_sweep.h5 --n-mc 200 --workers 2 \
        --out data/accuracy_report.json
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import chaospy
import numpy as np

from uqdrill._types import FullSweepReader
from uqdrill.uq._base import as_qoi
from uqdrill.uq._gp import GPPropagator
from uqdrill.uq._pce import PCEPropagator
from uqdrill.uq._propagate import ONE_AXIS_METHODS
from uqdrill.uq._threshold import detect_thresholds
from uqdrill.uq._validate import monte_carlo_from_results, validate
from uqdrill.uq.distributions import PAPER_MEAN, PAPER_VARIANCE, paper_distributions

__all__ = ["DEFAULT_METHODS", "TARGET_KS", "accuracy_report", "main", "write_report"]

#: Methods compared by default (``gp`` is added for scalar QoIs).
DEFAULT_METHODS = ("reweight", "interpolate", "pce", "pce_piecewise")
#: The one-axis estimators the report compares: `uqdrill.uq.propagate`'s one-axis methods and
#: two baselines that do not earn a place in it (``pce``: one global chaospy expansion in a1,
#: ten times the KS of ``interpolate``; ``gp``: a Gaussian process of a scalar in a1), kept
#: here to show why; ``propagate``'s ``gp`` and ``pce`` are the regime-split surrogates.
ESTIMATORS: dict[str, tuple[type, dict[str, Any]]] = {
    **ONE_AXIS_METHODS,
    "pce": (PCEPropagator, {"piecewise": False}),
    "gp": (GPPropagator, {}),
}


def make_estimator(method: str, **settings: Any) -> Any:
    """The (unfitted) one-axis estimator the report names ``method``."""
    cls, fixed = ESTIMATORS[method]
    return cls(**fixed, **settings)


#: The KS distance the best method meets against the direct runs, for every law and QoI.
TARGET_KS = 0.02


def accuracy_report(
    db: FullSweepReader,
    simulate_fn: Callable[[float], Any],
    *,
    n_mc: int = 200,
    rng: np.random.Generator | int | None = None,
    distributions: Mapping[str, chaospy.Distribution] | None = None,
    qois: Sequence[Any] = ("bit_speed", "stick_duration"),
    methods: Sequence[str] = DEFAULT_METHODS,
    truncate: bool = True,
    mass_tol: float = 1e-3,
    method_options: Mapping[str, Mapping[str, Any]] | None = None,
    command: str = "",
    progress: Callable[[str], None] | None = None,
    design: str = "stratified",
    workers: int = 1,
) -> dict[str, Any]:
    """Compare every method with direct Monte Carlo; return JSON-ready data.

    Parameters
    ----------
    db : sweep reader
        The cached sweep (``SweepDatabase`` interface).
    simulate_fn : callable
        ``simulate_fn(a1) -> SimulationResult``-like, for the direct Monte Carlo runs.
    n_mc : int
        Simulations per input law (200 in the committed report).
    rng : numpy Generator or seed
        Draws of ``a1``; the same simulations serve all QoIs and methods of one law.
    distributions : mapping, optional
        Name -> chaospy law; default :func:`paper_distributions`.
    qois, methods : sequences
        QoIs (objects or names) and method names to compare.
    truncate, mass_tol : see :func:`uqdrill.uq.propagate`.
    method_options : mapping, optional
        Method name -> extra settings.
    command : str
        The command line that made the report (recorded).
    progress : callable, optional
        Called with a short message after each stage.
    design : {"stratified", "random"}
        How the ``a1`` of the direct simulations are drawn. ``"random"``: plain Monte Carlo,
        ``u_i`` iid uniform. ``"stratified"`` (default): one uniform draw in each of ``n_mc``
        equal-probability strata, ``u_i = (i + U_i) / n_mc``, mapped by the inverse CDF: still
        an unbiased sample of the law, with a CDF error of order ``1/n_mc`` instead of
        ``1/sqrt(n_mc)``, so KS values near the 0.02 target are resolved with 200 runs.
    workers : int
        Threads running the direct simulations (the solver releases the GIL).

    Returns
    -------
    dict
        ``{"meta": ..., "results": {law: {qoi: {method: {...report, "wall_time": s}}}},
        "best": {law: {qoi: {"method", "ks", "meets_target"}}}}``.
    """
    rng = np.random.default_rng(rng)
    distributions = dict(distributions or paper_distributions())
    options: dict[str, dict[str, Any]] = {k: dict(v) for k, v in (method_options or {}).items()}
    # the piecewise expansion splits where the sweep's stick-slip flag changes; the flags live
    # in the database, not in the per-QoI conditional laws the methods are fitted on
    thresholds = detect_thresholds(db)
    options.setdefault("pce_piecewise", {}).setdefault("thresholds", thresholds)
    qois = [as_qoi(q) for q in qois]
    laws_by_qoi = {q.name: q.conditional(db) for q in qois}
    results: dict[str, Any] = {}
    best: dict[str, Any] = {}
    mc_time = {}
    if design not in ("stratified", "random"):
        raise ValueError(f"design={design!r} must be 'stratified' or 'random'")
    for law_name, dist in distributions.items():
        u = rng.random(int(n_mc))
        if design == "stratified":
            u = (np.arange(int(n_mc)) + u) / int(n_mc)
        a1 = np.asarray(dist.inv(u), dtype=float).ravel()
        start = time.perf_counter()
        if workers > 1:
            with ThreadPoolExecutor(max_workers=workers) as pool:
                runs = list(pool.map(simulate_fn, (float(a) for a in a1)))
        else:
            runs = [simulate_fn(float(a)) for a in a1]
        mc_time[law_name] = time.perf_counter() - start
        if progress:
            progress(f"{law_name}: {len(runs)} direct simulations in {mc_time[law_name]:.1f} s")
        results[law_name], best[law_name] = {}, {}
        for qoi in qois:
            mc = monte_carlo_from_results(a1, runs, qoi)
            # one bootstrap of the reference per law and QoI, shared by all methods
            noise_seed = int(rng.integers(2**31 - 1))
            laws = laws_by_qoi[qoi.name]
            per_method = {}
            names = list(methods) + (["gp"] if laws.scalar and "gp" not in methods else [])
            for method in names:
                estimator = make_estimator(
                    method, truncate=truncate, mass_tol=mass_tol, **options.get(method, {})
                )
                start = time.perf_counter()
                out = estimator.fit(laws, dist, qoi).distribution_
                wall = time.perf_counter() - start
                entry = validate(out, mc, random_state=noise_seed).to_dict()
                entry.update(wall_time=wall, mass_outside=out.mass_outside, mean=out.mean)
                per_method[method] = entry
            results[law_name][qoi.name] = {
                "monte_carlo": {
                    "n": mc.n,
                    "mean": mc.distribution.mean,
                    "std": mc.distribution.std,
                    "atoms": [[v, p] for v, p in mc.distribution.atoms],
                },
                "methods": per_method,
            }
            top = min(per_method, key=lambda m: per_method[m]["ks"])
            best[law_name][qoi.name] = {
                "method": top,
                "ks": per_method[top]["ks"],
                "w1": per_method[top]["w1"],
                "ks_noise": per_method[top]["ks_noise"],
                "meets_target": per_method[top]["ks"] <= TARGET_KS,
            }
            if progress:
                progress(f"{law_name}/{qoi.name}: best {top} KS={per_method[top]['ks']:.4f}")
    a1_grid = np.asarray(db.a1, dtype=float)
    meta = {
        "command": command,
        "n_mc": int(n_mc),
        "design": design,
        "sweep": {
            "n": int(a1_grid.size),
            "a1_min": float(a1_grid[0]),
            "a1_max": float(a1_grid[-1]),
        },
        "distributions": {k: str(v) for k, v in distributions.items()},
        "paper_moments": {"mean": PAPER_MEAN, "variance": PAPER_VARIANCE},
        "truncate": truncate,
        "mass_tol": mass_tol,
        "piecewise_thresholds": [float(x) for x in thresholds],
        "target_ks": TARGET_KS,
        "mc_wall_time": mc_time,
        "python": platform.python_version(),
        "note": (
            "ks_noise is the median KS between the Monte Carlo reference and its bootstrap "
            "replicates over whole runs (uqdrill.uq.validate.bootstrap_ks_noise): the noise of "
            "a plain Monte Carlo reference of n_mc runs, an upper bound for the stratified "
            "design (whose CDF error is of order 1/n_mc)"
        ),
    }
    return {"meta": meta, "results": results, "best": best}


def write_report(report: Mapping[str, Any], path: str | Path) -> Path:
    """Write ``report`` as indented JSON (numpy scalars converted)."""

    def default(obj: Any) -> Any:
        if isinstance(obj, np.generic):
            return obj.item()
        if isinstance(obj, np.ndarray):
            return obj.tolist()
        raise TypeError(f"not JSON serialisable: {type(obj).__name__}")

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(report, indent=2, default=default, allow_nan=True) + "\n")
    return path


def main(argv: Sequence[str] | None = None) -> int:
    """Command line for the real case (needs ``uqdrill.sweep`` and ``uqdrill.simulation``)."""
    parser = argparse.ArgumentParser(prog="python -m uqdrill.uq._report", description=__doc__)
    parser.add_argument("--db", required=True, help="sweep database (HDF5)")
    parser.add_argument("--out", required=True, help="JSON file to write")
    parser.add_argument("--n-mc", type=int, default=200, help="direct simulations per law")
    parser.add_argument("--seed", type=int, default=20240401, help="seed of the a1 draws")
    parser.add_argument("--t-end", type=float, default=None, help="simulated time (s)")
    parser.add_argument("--design", choices=("stratified", "random"), default="stratified")
    parser.add_argument("--workers", type=int, default=2, help="threads for the simulations")
    args = parser.parse_args(argv)

    from uqdrill.simulation import simulate
    from uqdrill.sweep import SweepDatabase

    db = SweepDatabase(args.db)
    params = db.params

    def simulate_fn(a1: float) -> Any:
        return simulate(params, a1=a1, t_end=args.t_end)

    report = accuracy_report(
        db,
        simulate_fn,
        n_mc=args.n_mc,
        rng=args.seed,
        command=" ".join(["python -m uqdrill.uq._report", *sys.argv[1:]]),
        progress=lambda msg: print(msg, file=sys.stderr),
        design=args.design,
        workers=args.workers,
    )
    write_report(report, args.out)
    print(json.dumps(report["best"], indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
