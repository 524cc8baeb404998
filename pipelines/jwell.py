"""The shipped deviated-well database: a 3 000 m J well with uncertain friction and inclination.

    python pipelines/jwell.py build --workers 1      # data/jwell_sweep.h5 (Sobol + refinement)

The J well: vertical to 500 m, a build at 3 deg/30 m, a tangent at ``tangent_inclination`` to
the bit (3 000 m measured depth), the paper's string and bit law, the bit free laterally, a
wall of 2e6 N/m^2 (penetration under the string's weight a few per cent of the 10 mm
clearance, ``tests/simulation/test_deviated.py``), the default numerics. The space:

- ``a1`` (uncertain, log) 4e-4 - 1.6e-2 m/s, the envelope database's range;
- ``wall_friction`` (``borehole.wall_friction``, uncertain) 0.1 - 0.4;
- ``tangent_inclination`` (``well.tangent_inclination``, uncertain) 15 - 75 deg;
- ``wob`` (``bit_torque.wob``, design) 60 - 140 kN;
- ``omega_target`` (``top_drive.omega_target``, design) 60 - 160 rpm.

The build runs a scrambled Sobol start, then AK-MCS-style boundary refinement
(`uqdrill.uq._adaptive.refine_nd`) of the sustained stick-slip regime with candidates from
`jwell_law` (the design axes uniform). Store: compact, float32. `jwell_law` is the law the
report's map and sensitivity indices use: a1 the paper's lognormal (mean 3.429 mm/s, std
0.8915 mm/s), wall friction uniform on 0.15 - 0.35, inclination uniform on 30 - 70 deg, independent.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DB = ROOT / "data" / "jwell_sweep.h5"
LOG = ROOT / "data" / "jwell_build.json"
#: The database's space, parameters and law are the package's (one copy):
#: `uqdrill.studies.deviated_well` (``AXES``, ``jwell_parameters``, ``jwell_space``,
#: ``jwell_law``).
N_START = 512
BUDGET = 192
BATCH = 64


def build(workers: int, n_start: int, budget: int, batch: int) -> None:
    from uqdrill.space import qmc
    from uqdrill.studies.deviated_well import jwell_law, jwell_parameters, jwell_space
    from uqdrill.sweep import SweepDatabase, run_sweep, write_manifest
    from uqdrill.uq._adaptive import refine_nd

    command = " ".join(["python", "pipelines/jwell.py", *sys.argv[1:]])
    t0 = time.perf_counter()
    space = jwell_space()
    params = jwell_parameters()
    common = {"workers": workers, "command": command}
    run_sweep(params, space, qmc(space, n_start, seed=0), DB, store="compact", dtype="float32",
              **common)  # fmt: skip
    log = {"command": command, "start": n_start, "wall_start_s": time.perf_counter() - t0}
    LOG.write_text(json.dumps(log, indent=1))
    if budget > 0:
        rep = refine_nd(
            params,
            DB,
            jwell_law(),
            budget=budget,
            batch=batch,
            criterion="boundary",
            regime="sustained_stick_slip",
            tol=1e-3,
            **common,
        )
        log["refinement"] = rep.to_dict()
    db = SweepDatabase(DB)
    log["n_samples"] = len(db)
    log["n_failed"] = len(db.failed)
    log["wall_s"] = time.perf_counter() - t0
    LOG.write_text(json.dumps(log, indent=1))
    write_manifest(DB)
    print(json.dumps({"n_samples": len(db), "n_failed": len(db.failed), "wall_s": log["wall_s"]}))


#: Setpoints (kN, rpm) of the direct Monte Carlo check and its seeds (numpy, one per point).
DIRECT_POINTS = ((100.0, 100.0), (120.0, 80.0), (80.0, 140.0))
DIRECT_SEED = 4100
VALIDATION = ROOT / "data" / "jwell_validation.json"


def _run(point):
    """One direct simulation at ``point`` (the space's axes, SI), reduced as a sweep sample is
    (`uqdrill.sweep._sample.to_sample`): the regime flags and the SSI."""
    from uqdrill.simulation import simulate
    from uqdrill.studies.deviated_well import jwell_parameters, jwell_space
    from uqdrill.sweep._sample import to_sample
    from uqdrill.sweep._schema import sustained_stick_slip

    try:
        r = simulate(jwell_space().apply(jwell_parameters(), point))
        s = to_sample(r, float(point[0]), tuple(point))
    except Exception as exc:  # a failed run is recorded, never dropped silently
        return {"ok": False, "message": f"{type(exc).__name__}: {exc}"}
    return {
        "ok": True,
        "stick_slip": bool(s.stick_slip),
        "sustained_stick_slip": bool(
            sustained_stick_slip(s.stick_starts, s.stick_durations, s.window)
        ),
        "ssi": float(s.ssi),
        "max_penetration": float(r.max_penetration),
    }


def direct(n: int, workers: int) -> None:
    """``n`` i.i.d. draws of `jwell_law` at each of `DIRECT_POINTS`, simulated directly, into
    ``data/jwell_validation.json`` (points already there with ``n`` runs are skipped)."""
    from concurrent.futures import ProcessPoolExecutor

    import numpy as np

    from uqdrill.studies.deviated_well import jwell_law, jwell_space

    command = " ".join(["python", "pipelines/jwell.py", *sys.argv[1:]])
    law = jwell_law()
    space = jwell_space()
    data = json.loads(VALIDATION.read_text()) if VALIDATION.exists() else {"points": []}
    done = {(p["wob_kN"], p["rpm"]): p for p in data["points"]}
    for k, (wob_kn, rpm) in enumerate(DIRECT_POINTS):
        if len(done.get((wob_kn, rpm), {}).get("runs", [])) >= n:
            continue
        draws = law.rvs(n, random_state=DIRECT_SEED + k)
        pts = np.empty((n, space.dim))
        for j, nm in enumerate(space.names):
            if nm == "wob":
                pts[:, j] = wob_kn * 1e3
            elif nm == "omega_target":
                pts[:, j] = rpm * 2 * 3.141592653589793 / 60
            else:
                pts[:, j] = draws[:, law.names.index(nm)]
        t0 = time.perf_counter()
        with ProcessPoolExecutor(workers) as pool:
            runs = list(pool.map(_run, pts))
        for r, x in zip(runs, pts, strict=True):
            r["point"] = x.tolist()
        done[(wob_kn, rpm)] = {
            "wob_kN": wob_kn,
            "rpm": rpm,
            "seed": DIRECT_SEED + k,
            "wall_s": time.perf_counter() - t0,
            "runs": runs,
        }
        data = {
            "command": command,
            "law": str(law),
            "description": "direct simulations of the J well at fixed setpoints, the uncertain "
            "inputs drawn i.i.d. from the law (numpy seed `seed`); per run the regime flags",
            "points": list(done.values()),
            **{k2: v for k2, v in data.items() if k2 == "validation"},
        }
        VALIDATION.write_text(json.dumps(data, indent=1))
        ok = [r for r in runs if r["ok"]]
        print(f"{wob_kn} kN {rpm} rpm: {len(ok)}/{n} ok, P(sustained) "
              f"{np.mean([r['sustained_stick_slip'] for r in ok]):.3f}", flush=True)  # fmt: skip


def validate(n_boot: int = 2000) -> None:
    """P(sustained stick-slip) of the map (`uqdrill.stability_map` on the shipped database)
    at each direct point against the direct estimate, its Monte Carlo noise by bootstrap."""
    import numpy as np

    import uqdrill
    from uqdrill.studies.deviated_well import N_NODES, jwell_law
    from uqdrill.sweep import SweepDatabase

    data = json.loads(VALIDATION.read_text())
    db = SweepDatabase(DB)
    rng = np.random.default_rng(0)
    rows = []
    for pt in data["points"]:
        flags = np.array([r["sustained_stick_slip"] for r in pt["runs"] if r["ok"]], float)
        boot = rng.choice(flags, size=(n_boot, flags.size)).mean(axis=1)
        m = uqdrill.stability_map(
            db,
            jwell_law(),
            grid={"wob": [pt["wob_kN"] * 1e3], "omega_target": [pt["rpm"] * 2 * math.pi / 60]},
            n_nodes=N_NODES,
        )
        value = float(m.fields["p_sustained"][0, 0])
        err = float(m.fields["p_sustained_error"][0, 0])
        se = float(np.std(boot, ddof=1))
        diff = abs(value - float(flags.mean()))
        rows.append(
            {
                "wob_kN": pt["wob_kN"],
                "rpm": pt["rpm"],
                "n_runs": int(flags.size),
                "n_failed": len(pt["runs"]) - int(flags.size),
                "direct": float(flags.mean()),
                "direct_bootstrap_se": se,
                "map": value,
                "map_error": err,
                "abs_error": diff,
                "within_two_combined_se": bool(diff <= 2.0 * math.hypot(err, se)),
            }
        )
        print(json.dumps(rows[-1]), flush=True)
    data["validation"] = {
        "command": " ".join(["python", "pipelines/jwell.py", *sys.argv[1:]]),
        "n_samples": len(db),
        "n_nodes": N_NODES,
        "rows": rows,
    }
    VALIDATION.write_text(json.dumps(data, indent=1))


def prefit() -> None:
    """The map's shipped pre-fit ``data/jwell_sweep.h5.map.json``: the fitted kernels of the
    map's surrogates, keyed by the database's content hash (run with no journal folder beside
    the database, as in a clone)."""
    from uqdrill.maps import fit_map_models
    from uqdrill.sweep import SweepDatabase

    out = Path(str(DB) + ".map.json")
    out.unlink(missing_ok=True)
    fit_map_models(SweepDatabase(DB), hyperparameters=out)
    print(f"wrote {out}")


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    b = sub.add_parser("build", help="the Sobol start and the boundary refinement")
    b.add_argument("--workers", type=int, default=1)
    b.add_argument("--n-start", type=int, default=N_START)
    b.add_argument("--budget", type=int, default=BUDGET)
    b.add_argument("--batch", type=int, default=BATCH)
    d = sub.add_parser("direct", help="direct Monte Carlo runs at DIRECT_POINTS")
    d.add_argument("--n", type=int, default=100)
    d.add_argument("--workers", type=int, default=1)
    sub.add_parser("validate", help="the map against the direct runs")
    sub.add_parser("prefit", help="the map's pre-fit kernels beside the database")
    a = ap.parse_args(argv)
    if a.cmd == "build":
        build(a.workers, a.n_start, a.budget, a.batch)
    elif a.cmd == "direct":
        direct(a.n, a.workers)
    elif a.cmd == "validate":
        validate()
    else:
        prefit()


if __name__ == "__main__":
    main()
