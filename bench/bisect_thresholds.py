"""The a1 threshold of sustained stick-slip at fixed operating points of the envelope database.

    python bench/bisect_thresholds.py --workers 2 --out data/thresholds_bisected.json

At a fixed WOB and top-drive speed, where the sustained-stick-slip flag of a direct run is
monotone in a1, P(sustained stick-slip) under a law of a1 is that law's CDF at the a1 threshold
(stick-slip below it) or its survival function (stick-slip above it). Per operating point:

1. a coarse scan of `N_SCAN` log-spaced a1 values over the database's a1 axis: the flag must
   flip exactly once (monotone, and a threshold inside the box), else the point is recorded
   as skipped with its scan;
2. bisection in log a1 of the scan's bracket until ``hi / lo - 1 <= RTOL``;
3. a local check: runs at ``threshold * (1 +- d)`` for `LOCAL_OFFSETS` must fall on the
   sides the bisection says (monotone near the threshold, too).

Every run is a sweep sample: the database's own stored parameters and space
(``SweepDatabase.params``, ``.space``, checked equal to `map.database_parameters` and
`map.envelope_space`), evaluated as `uqdrill.sweep.run_sweep` evaluates a sample, and the flag
computed by the function that fills the database's ``derived/sustained_stick_slip``. A few
stored samples are re-simulated first, to check this build reproduces the database.

Then, for comparison and with no new simulations, what today's paths answer at the same
points (``paths_before``): ``uqdrill propagate --at ... --qoi sustained_stick_slip --json``
and the stability map (its default 60 x 60 grid's nearest cell, and a one-cell grid at the
point itself).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
# the envelope database's pipeline, map.py (pipelines/; bench/, this folder, before the split)
sys.path.insert(0, str(ROOT / "pipelines"))
from map import DB, RPM, database_parameters, envelope_space  # noqa: E402

OUT = ROOT / "data" / "thresholds_bisected.json"
#: relative width of the final bracket, hi / lo - 1
RTOL = 5e-3
#: a1 values of the coarse monotonicity scan (log-spaced over the database's a1 axis, ends in)
N_SCAN = 8
#: relative offsets of the local check about the threshold
LOCAL_OFFSETS = (-0.1, -0.03, 0.03, 0.1)
#: stored samples re-simulated to check this build reproduces the database
N_REPRODUCE = 6
#: operating points (WOB kN, top-drive rpm): the four corners, the six points of the map's
#: direct-run validation (bench/map.py direct), and two more across the boundary band
POINTS = (
    (90.0, 120.0),
    (60.0, 60.0),
    (60.0, 160.0),
    (140.0, 60.0),
    (140.0, 160.0),
    (80.0, 80.0),
    (100.0, 100.0),
    (110.0, 140.0),
    (120.0, 80.0),
    (80.0, 140.0),
    (100.0, 150.0),
    (120.0, 160.0),
)
LAW_SPEC = "a1=lognormal:mean=3.429e-3,variance=7.9474e-7"

_DB_CACHE: dict = {}


def _database():
    """The envelope database's stored parameters and space (one read per process)."""
    if not _DB_CACHE:
        from uqdrill.sweep import SweepDatabase

        db = SweepDatabase(DB)
        _DB_CACHE.update(params=db.params, space=db.space)
    return _DB_CACHE["params"], _DB_CACHE["space"]


def run(a1: float, wob: float, omega: float) -> dict:
    """One direct run at (a1, WOB, omega_target), SI: a sweep sample of the envelope database
    (`uqdrill.sweep._sample.evaluate` of a `Task`, as `run_sweep` runs it) and its sustained
    stick-slip flag (`uqdrill.sweep._schema.sustained_stick_slip`, as the store derives it)."""
    from uqdrill.sweep._sample import Sample, Task, evaluate, solver_simulate
    from uqdrill.sweep._schema import sustained_stick_slip

    params, space = _database()
    t0 = time.perf_counter()
    s = evaluate(Task(solver_simulate, params, (float(a1), float(wob), float(omega)), space))
    wall = time.perf_counter() - t0
    if not isinstance(s, Sample):
        return {
            "a1": float(a1),
            "ok": False,
            "message": f"{s.error_type}: {s.message}",
            "wall_s": wall,
        }
    return {
        "a1": float(a1),
        "ok": True,
        "sustained_stick_slip": sustained_stick_slip(s.stick_starts, s.stick_durations, s.window),
        "stick_slip": bool(s.stick_slip),
        "ssi": float(s.ssi),
        "wall_s": wall,
    }


class RunFailed(RuntimeError):
    pass


def study_point(wob_kn: float, rpm: float) -> dict:
    """Scan, bisection and local check at one operating point (sequential: one process)."""
    _, space = _database()
    lo_box, hi_box = float(space.lower[0]), float(space.upper[0])
    wob, omega = wob_kn * 1e3, rpm * RPM
    runs: list[dict] = []
    t_start = time.perf_counter()

    def flag(a1: float, stage: str) -> bool:
        r = run(a1, wob, omega)
        r["stage"] = stage
        runs.append(r)
        if not r["ok"]:
            raise RunFailed(f"a1 = {a1:.6g} m/s: {r['message']}")
        return bool(r["sustained_stick_slip"])

    out: dict = {"wob_N": wob, "wob_kN": wob_kn, "rpm": rpm, "omega_rad_s": omega, "runs": runs}
    try:
        grid = np.geomspace(lo_box, hi_box, N_SCAN)
        flags = [flag(a, "scan") for a in grid]
        flips = int(np.sum(np.diff(np.asarray(flags, dtype=int)) != 0))
        out["scan"] = {"a1": grid.tolist(), "sustained_stick_slip": flags, "n_flips": flips}
        out["monotone_scan"] = flips <= 1
        if flips != 1:
            out["status"] = "no threshold in the a1 box" if flips == 0 else "not monotone"
            return out
        k = int(np.flatnonzero(np.diff(np.asarray(flags, dtype=int)))[0])
        lo, hi = float(grid[k]), float(grid[k + 1])
        below = flags[k]  # the flag below the threshold
        while hi / lo - 1.0 > RTOL:
            mid = math.sqrt(lo * hi)
            if flag(mid, "bisect") == below:
                lo = mid
            else:
                hi = mid
        thr = math.sqrt(lo * hi)
        local = []
        for d in LOCAL_OFFSETS:
            f = flag(thr * (1.0 + d), "local")
            local.append(
                {"offset": d, "sustained_stick_slip": f, "expected": below if d < 0 else not below}
            )
        out.update(
            status="ok",
            bracket=[lo, hi],
            bracket_rel_width=hi / lo - 1.0,
            threshold=thr,
            direction="stick-slip below" if below else "stick-slip above",
            sustained_below=bool(below),
            local_check=local,
            monotone_local=all(c["sustained_stick_slip"] == c["expected"] for c in local),
        )
    except RunFailed as exc:
        out["status"] = f"failed run: {exc}"
    finally:
        out["n_runs"] = len(runs)
        out["wall_s"] = time.perf_counter() - t_start
    return out


def probabilities(point: dict) -> dict:
    """P(sustained stick-slip) under the paper's lognormal law of a1 at the threshold, and the
    range implied by the bracket's ends; the slope dP / d ln(a1) at the threshold."""
    from uqdrill.uq import PAPER_MEAN, PAPER_VARIANCE, lognormal_from_moments

    law = lognormal_from_moments(PAPER_MEAN, PAPER_VARIANCE)
    lo, hi = point["bracket"]
    thr = point["threshold"]
    cdf = [float(law.cdf(x)) for x in (lo, thr, hi)]
    if point["sustained_below"]:
        p, ends = cdf[1], (cdf[0], cdf[2])
    else:
        p, ends = 1.0 - cdf[1], (1.0 - cdf[2], 1.0 - cdf[0])
    return {
        "law": "a1 lognormal, mean 3.429e-3 m/s, variance 7.9474e-7 m^2/s^2 "
        "(uqdrill.uq.lognormal_from_moments(PAPER_MEAN, PAPER_VARIANCE), untruncated)",
        "p_sustained": p,
        "p_sustained_range": [min(ends), max(ends)],
        "dp_dlog_a1": float(law.pdf(thr)) * thr,
    }


def reproduce(n: int) -> dict:
    """Re-simulate ``n`` stored samples (half of them sustained stick-slip, spread over the
    database's order) and compare flag and SSI with the stored ones."""
    from uqdrill.sweep import SweepDatabase

    db = SweepDatabase(DB)
    pts = np.asarray(db.points)
    sus = np.asarray(db.derived("sustained_stick_slip"), dtype=bool)
    ssi = np.asarray(db.derived("ssi"), dtype=float)
    take = []
    for group in (np.flatnonzero(sus), np.flatnonzero(~sus)):
        take += list(group[np.linspace(0, group.size - 1, n // 2).astype(int)])
    rows = []
    for i in take:
        r = run(*pts[i])
        rows.append(
            {
                "sample": int(i),
                "point": pts[i].tolist(),
                "stored_sustained": bool(sus[i]),
                "stored_ssi": float(ssi[i]),
                **{k: r[k] for k in ("ok", "sustained_stick_slip", "ssi", "wall_s") if k in r},
            }
        )
    ok = [r for r in rows if r["ok"]]
    return {
        "what": "stored samples of the database re-simulated with this build: flag and SSI",
        "database_solver_build": str(db.attrs.get("solver_build")),
        "samples": rows,
        "flags_agree": all(r["sustained_stick_slip"] == r["stored_sustained"] for r in ok),
        "max_abs_ssi_difference": max(abs(r["ssi"] - r["stored_ssi"]) for r in ok),
    }


def check_database() -> dict:
    """The database's stored parameters and space against `map.database_parameters` and
    `map.envelope_space` (the study's runs use the stored ones)."""
    from uqdrill.params import params_hash
    from uqdrill.sweep import SweepDatabase

    db = SweepDatabase(DB)
    same_params = db.params == database_parameters()
    same_space = db.space == envelope_space()
    if not (same_params and same_space):
        raise SystemExit(
            f"{DB}: stored parameters equal database_parameters(): {same_params}, stored space "
            f"equals envelope_space(): {same_space}; the thresholds would not be the database's"
        )
    return {
        "path": str(DB.relative_to(ROOT)),
        "n_samples": len(db),
        "params_hash": db.params_hash,
        "params_equal_database_parameters": bool(same_params),
        "params_hash_of_database_parameters": params_hash(database_parameters()),
        "space_equal_envelope_space": bool(same_space),
        "space": str(db.space),
        "a1_box_m_s": [float(db.space.lower[0]), float(db.space.upper[0])],
    }


#: run first in every subprocess of a code snapshot: drop the editable install's import hook
#: (it would map ``uqdrill`` back to the working tree), so ``uqdrill`` comes from PYTHONPATH
_PRELUDE = (
    "import sys; sys.meta_path[:] = [f for f in sys.meta_path "
    "if not type(f).__module__.startswith('_editable_')]; "
)
_MAP_CODE = """
import json, time
import numpy as np
import uqdrill
from uqdrill.sweep import SweepDatabase
from uqdrill.uq import PAPER_MEAN, PAPER_VARIANCE, lognormal_from_moments
from uqdrill.uq._joint import JointLaw
db_path, rpm_unit, points = sys.argv[1], float(sys.argv[2]), json.loads(sys.argv[3])
db = SweepDatabase(db_path)
law = JointLaw({"a1": lognormal_from_moments(PAPER_MEAN, PAPER_VARIANCE)})
t0 = time.perf_counter()
m = uqdrill.stability_map(db, law)
wall = time.perf_counter() - t0
gw, go = m.grid["wob"], m.grid["omega_target"]
rows = []
for wob_kn, rpm in points:
    i = int(np.argmin(np.abs(gw - wob_kn * 1e3)))
    j = int(np.argmin(np.abs(go - rpm * rpm_unit)))
    t1 = time.perf_counter()
    one = uqdrill.stability_map(
        db, law, qoi="p_sustained", grid={"wob": [wob_kn * 1e3], "omega_target": [rpm * rpm_unit]}
    )
    rows.append({
        "wob_kN": wob_kn, "rpm": rpm,
        "nearest_cell": {
            "wob_N": float(gw[i]), "rpm": float(go[j] / rpm_unit),
            "p_sustained": float(m.fields["p_sustained"][i, j]),
            "p_sustained_error": float(m.fields["p_sustained_error"][i, j]),
        },
        "at_point": {
            "p_sustained": float(one.fields["p_sustained"][0, 0]),
            "p_sustained_error": float(one.fields["p_sustained_error"][0, 0]),
            "wall_s": time.perf_counter() - t1,
        },
    })
print(json.dumps({"wall_s_60x60": wall, "n_nodes": int(m.info["n_nodes"]), "points": rows}))
"""


class Snapshot:
    """The package as committed at ``commit`` (``git archive``), with this build's compiled
    core copied in: today's paths run from it, untouched by uncommitted edits in the tree."""

    def __init__(self, commit: str) -> None:
        import shutil
        import tempfile

        import uqdrill.simulation._core as core

        self.commit = _git("rev-parse", commit)
        self._tmp = tempfile.TemporaryDirectory(prefix="uqdrill-snapshot-")
        self.root = Path(self._tmp.name)
        archive = subprocess.run(
            ["git", "archive", self.commit, "uqdrill"], cwd=ROOT, capture_output=True, check=True
        ).stdout
        subprocess.run(["tar", "-x", "-C", str(self.root)], input=archive, check=True)
        shutil.copy(core.__file__, self.root / "uqdrill" / "simulation")
        self.env = {**os.environ, "PYTHONPATH": str(self.root)}

    def python(self, code: str, *args: str) -> subprocess.CompletedProcess:
        """``python -c PRELUDE + code args`` with the snapshot first on the path (run in the
        snapshot's folder: the working tree's package must not be on ``sys.path``)."""
        return subprocess.run(
            [sys.executable, "-c", _PRELUDE + code, *args],
            cwd=self.root,
            env=self.env,
            capture_output=True,
            text=True,
            check=False,
        )

    def close(self) -> None:
        self._tmp.cleanup()


def propagate_cli(snap: Snapshot, wob_kn: float, rpm: float) -> dict:
    """``uqdrill propagate --at`` at one point (the command, its answer, its time)."""
    words = [
        "propagate",
        "--db",
        str(DB),
        "--law",
        LAW_SPEC,
        "--at",
        f"wob={wob_kn:g}kN",
        "--at",
        f"rpm={rpm:g}rpm",
        "--qoi",
        "sustained_stick_slip",
        "--json",
    ]
    t0 = time.perf_counter()
    proc = snap.python("from uqdrill.cli import main; sys.exit(main(sys.argv[1:]))", *words)
    wall = time.perf_counter() - t0
    words[2] = str(DB.relative_to(ROOT))
    out = {"command": " ".join(["uqdrill", *words]), "wall_s": wall, "returncode": proc.returncode}
    if proc.returncode != 0:
        out["stderr"] = proc.stderr.strip()
        return out
    res = json.loads(proc.stdout)
    out.update(
        p_sustained=res["info"]["probability"],
        p_sustained_error=res["info"]["probability_error"],
        error_convention="one standard error (surrogate and finite draws in quadrature)",
        surrogate_error=res["info"]["surrogate_error"],
        sampling_error=res["info"]["sampling_error"],
    )
    return out


def map_values(snap: Snapshot, points: list[tuple[float, float]]) -> dict:
    """The stability map under the paper's law (``uqdrill.stability_map``, what ``uqdrill map``
    draws): the default 60 x 60 grid's nearest cell to each point, and a one-cell grid at it."""
    t0 = time.perf_counter()
    proc = snap.python(_MAP_CODE, str(DB), repr(RPM), json.dumps(points))
    out = {
        "command_nearest_cell": f"uqdrill map --db {DB.relative_to(ROOT)} --law {LAW_SPEC} "
        "--out DIR: uqdrill.stability_map(db, law), the default 60 x 60 grid over the design "
        "axes; the value of the grid cell nearest the point",
        "command_at_point": "uqdrill.stability_map(db, law, qoi='p_sustained', grid={'wob': "
        "[wob], 'omega_target': [omega]}): a one-cell grid, the surrogates at the point itself",
        "error_convention": "two standard errors (surrogate jackknife and finite-node "
        "quadrature in quadrature): the map's p_sustained_error",
        "wall_s": time.perf_counter() - t0,
        "returncode": proc.returncode,
    }
    if proc.returncode != 0:
        out["stderr"] = proc.stderr.strip()[-2000:]
        return out
    out.update(json.loads(proc.stdout.strip().splitlines()[-1]))
    return out


def _git(*args: str) -> str:
    return subprocess.run(
        ["git", *args], cwd=ROOT, capture_output=True, text=True, check=False
    ).stdout.strip()


def provenance(argv: list[str]) -> dict:
    """The benchmarks' provenance record (`bench/_provenance.py`) and the package files that
    were not committed when the runs were made."""
    from _provenance import provenance as record

    out = record(command=["bench/bisect_thresholds.py", *argv])
    out["uncommitted_package_files"] = [
        ln[3:]
        for ln in _git("status", "--porcelain").splitlines()
        if ln[3:].startswith(("uqdrill/", "solver/"))
    ]
    return out


def paths_before(points: list[tuple[float, float]], commit: str) -> dict:
    """Today's answers at ``points`` from the package as committed at ``commit``."""
    snap = Snapshot(commit)
    try:
        out: dict = {
            "what": "today's paths at the same points under the same law, no new simulations",
            "code": f"the package as committed at {snap.commit} (git archive; uncommitted "
            "edits in the working tree are not part of it)",
            "git_commit": snap.commit,
            "law": LAW_SPEC,
            "propagate": [],
        }
        for w, r in points:
            out["propagate"].append({"wob_kN": w, "rpm": r, **propagate_cli(snap, w, r)})
            print(json.dumps(out["propagate"][-1]), flush=True)
        out["map"] = map_values(snap, points)
        print(json.dumps(out["map"]), flush=True)
    finally:
        snap.close()
    return out


def simulate_points(points: tuple, workers: int) -> tuple[list[dict], dict]:
    """Every point's scan, bisection and local check, and the reproduction check, in
    ``workers`` processes (each point sequential in one of them)."""
    with ProcessPoolExecutor(workers) as pool:
        rep = pool.submit(reproduce, N_REPRODUCE)
        futures = [pool.submit(study_point, w, r) for w, r in points]
        results = []
        for fut in futures:
            res = fut.result()
            if res["status"] == "ok":
                res.update(probabilities(res))
            results.append(res)
            keys = ("wob_kN", "rpm", "status", "threshold", "direction", "p_sustained")
            print(json.dumps({k: res.get(k) for k in (*keys, "n_runs", "wall_s")}), flush=True)
        reproduction = rep.result()
    print(json.dumps({k: v for k, v in reproduction.items() if k != "samples"}), flush=True)
    return results, reproduction


def main(argv: list[str] | None = None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--workers", type=int, default=2, help="processes (one point each)")
    ap.add_argument("--out", type=Path, default=OUT)
    ap.add_argument(
        "--points", nargs="+", default=None, metavar="WOB_KN:RPM", help="default: POINTS"
    )
    ap.add_argument(
        "--paths-commit", default="HEAD", help="commit whose package gives paths_before"
    )
    ap.add_argument("--no-paths", action="store_true", help="skip paths_before")
    ap.add_argument(
        "--paths-only", action="store_true", help="only (re)compute paths_before of --out"
    )
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    if args.paths_only:
        record = json.loads(args.out.read_text())
    else:
        points = (
            POINTS
            if args.points is None
            else tuple(tuple(float(v) for v in p.split(":")) for p in args.points)
        )
        record = {
            "what": "a1 threshold of sustained stick-slip at fixed operating points of the "
            "envelope database, bisected in log a1 with direct runs (the database's own "
            "parameters and numerics), and P(sustained stick-slip) under the paper's lognormal "
            "law of a1: the law's CDF (stick-slip below) or survival function (above) at it",
            "method": {
                "scan": f"{N_SCAN} log-spaced a1 over the database's a1 axis, ends included; "
                "the flag must flip exactly once",
                "bisection": f"geometric midpoints until hi / lo - 1 <= {RTOL}",
                "threshold": "geometric midpoint of the final bracket",
                "local_check": f"runs at threshold * (1 + d), d in {list(LOCAL_OFFSETS)}",
                "flag": "uqdrill.sweep._schema.sustained_stick_slip of a sweep sample "
                "(uqdrill.sweep._sample.evaluate of the database's stored parameters and "
                "space), as the store fills derived/sustained_stick_slip",
            },
            "rtol": RTOL,
            "provenance": provenance(argv),
            "database": check_database(),
        }
        print(json.dumps(record["database"]), flush=True)
        record["points"], record["reproduction"] = simulate_points(points, args.workers)
        record["n_points_ok"] = sum(r["status"] == "ok" for r in record["points"])
        record["wall_s_simulations"] = time.perf_counter() - t0
        args.out.write_text(json.dumps(record, indent=1))
    if not args.no_paths:
        ok = [(r["wob_kN"], r["rpm"]) for r in record["points"] if r["status"] == "ok"]
        t1 = time.perf_counter()
        record["paths_before"] = paths_before(ok, args.paths_commit)
        record["paths_before"]["command"] = " ".join(
            ["python", "bench/bisect_thresholds.py", *argv]
        )
        record["paths_before"]["wall_s"] = time.perf_counter() - t1
        args.out.write_text(json.dumps(record, indent=1))
    print(json.dumps({"written": str(args.out), "n_points_ok": record["n_points_ok"]}))


if __name__ == "__main__":
    main()
