"""Stress test of the sweep store: SIGKILL a stand-in sweep at random instants, resume, check.

The sweep uses the instant stand-in solver of ``tests/sweep/_standin.py`` (so nearly all of the
writer's time is spent writing: kills land inside journal commits and consolidations) and rewrites
its HDF5 file every ``--consolidate`` seconds. Each *epoch* sweeps a fresh database: the sweep is
started, killed with SIGKILL after a random delay (uniform between 0 and 1.2 times an
uninterrupted run), checked, and restarted, until a run completes; the final database is then
compared with an uninterrupted run. After every kill:

* the database must open (``SweepDatabase``) without any recovery warning;
* every sample it holds must equal the uninterrupted run's bit for bit (every channel, derived
  quantity, stick phase and solver field except the run-dependent ``seq``, ``finished_at``,
  ``wall_time``): a difference is *silently wrong*;
* every sample seen after an earlier kill must still be there: a missing one is *lost*
  (the samples being computed at a kill are in flight, not lost: they are computed again);
* the worker processes and anything else in the killed sweep's session must exit within 5 s.

Every restarted run must end by itself with exit code 0 (the file is resumable). The executor
alternates: local threads on most runs, the local process pool (2 workers) on every third.

Usage (the committed figures, ``bench/results_stress_store.json``)::

    python bench/stress_store.py --kills 200 --out bench/results_stress_store.json

Prints the JSON summary. ``tests/stress`` runs it with ``--kills 30``.

A frozen copy: the sweeps import ``uqdrill`` anew at every restart, so the code must not change
while the script runs (in a checkout others are editing, the parameter hash can change between
two restarts and the resume is rightly refused). The committed figures were measured on a copy
of the commit, made with ``git archive HEAD uqdrill tests bench | tar -x -C COPY`` plus the
compiled ``uqdrill/simulation/_core*.so``, and run as
``PYTHONPATH=COPY:SITE_PACKAGES python -S COPY/bench/stress_store.py ...`` (``-S`` keeps the
editable install out; the sweeps and their workers inherit it).
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np
from _provenance import emit  # bench/, the script's folder

from uqdrill.sweep import SweepDatabase, SweepRecoveryWarning
from uqdrill.sweep._database import INFO

REPO = Path(__file__).resolve().parents[1]
HELPERS = REPO / "tests" / "sweep"
RUN_DEPENDENT = ("seq", "finished_at", "wall_time")


def child_env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(HELPERS), env.get("PYTHONPATH")) if p)
    return env


def start(path: Path, log: Path, n: int, executor: str, every: float) -> subprocess.Popen:
    flags = ["-S"] if sys.flags.no_site else []  # see "A frozen copy" in the docstring
    command = [sys.executable, *flags, "-m", "_sweep_script", "stress", str(path), str(log)]
    command.append(str(n))
    return subprocess.Popen(
        [*command, executor, repr(every)],
        env=child_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=path.parent,  # ``-m`` puts the working directory first on sys.path: a clean one
        start_new_session=True,  # its workers share its session id: stragglers can be found
    )


def session_members(sid: int) -> list[int]:
    """Live processes of session ``sid`` (Linux ``/proc``)."""
    out = []
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if fields[0] != "Z" and int(fields[3]) == sid:
            out.append(int(entry))
    return out


def rows(path: Path) -> tuple[dict[float, dict[str, Any]], set[float], int]:
    """Per-sample content keyed by ``a1``, the failed ``a1``, and recovery warnings."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", SweepRecoveryWarning)
        db = SweepDatabase(path)
        data = {name: db.channel(name) for name in db.channels}
    n_warn = sum(issubclass(w.category, SweepRecoveryWarning) for w in caught)
    out = {}
    for i, a in enumerate(db.a1):
        row: dict[str, Any] = {f"channel/{k}": v[i] for k, v in data.items()}
        row.update({f"derived/{k}": db.derived(k)[i] for k in db.derived_names()})
        row.update({f"info/{k}": np.asarray(db.info(k))[i] for k in INFO if k not in RUN_DEPENDENT})
        for k in ("stick_starts", "stick_durations", "stick_censored"):
            row[k] = getattr(db, k)[i]
        row["point"] = db.points[i]
        out[float(a)] = row
    return out, {f.a1 for f in db.failed}, n_warn


def same(a: dict[str, Any], b: dict[str, Any]) -> bool:
    if a.keys() != b.keys():
        return False
    for key in a:
        x, y = np.asarray(a[key]), np.asarray(b[key])
        if x.dtype != y.dtype or x.shape != y.shape or x.tobytes() != y.tobytes():
            return False
    return True


def main(argv: list[str] | None = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kills", type=int, default=200, help="SIGKILLs in total (default 200)")
    parser.add_argument("--points", type=int, default=60, help="samples per epoch (60)")
    parser.add_argument(
        "--consolidate", type=float, default=0.05, help="seconds between rewrites (0.05)"
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the kill instants (0)")
    parser.add_argument("--out", help="write the JSON summary here too")
    args = parser.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    work = Path(tempfile.mkdtemp(prefix="uqdrill-stress-"))
    wall = time.perf_counter()

    reference_path = work / "reference.h5"
    t0 = time.perf_counter()
    ref_proc = start(reference_path, work / "reference.log", args.points, "thread", 0.05)
    out, err = ref_proc.communicate(timeout=600)
    if ref_proc.returncode != 0:
        raise SystemExit(f"the uninterrupted reference run failed:\n{err}")
    run_time = time.perf_counter() - t0
    reference, reference_failed, _ = rows(reference_path)

    stats: dict[str, Any] = {
        "kills": 0,
        "epochs": 0,
        "runs_completed": 0,
        "kills_inside_consolidation": 0,
        "kills_inside_journal_commit": 0,
        "kills_on_process_pool": 0,
        "lost": 0,
        "silently_wrong": 0,
        "unreadable_after_kill": 0,
        "recovery_warnings": 0,
        "resume_failures": 0,
        "final_mismatches": 0,
        "leftover_processes": 0,
        "samples_computed": 0,
        "samples_recomputed": 0,
        "max_recomputed_per_kill": 0,
        "samples_seen_after_kills": 0,
        "kills_before_first_commit": 0,
    }
    run = 0
    while stats["kills"] < args.kills:
        stats["epochs"] += 1
        path, log = work / f"epoch{stats['epochs']}.h5", work / f"epoch{stats['epochs']}.log"
        seen: set[float] = set()
        calls_before = 0
        while True:
            run += 1
            executor = "process" if run % 3 == 0 else "thread"
            proc = start(path, log, args.points, executor, args.consolidate)
            delay = rng.uniform(0.0, 1.2 * run_time) if stats["kills"] < args.kills else None
            try:
                proc.wait(timeout=delay)
            except subprocess.TimeoutExpired:
                pass
            if proc.poll() is None:  # still running: kill it
                proc.send_signal(signal.SIGKILL)
                proc.communicate()
                stats["kills"] += 1
                stats["kills_on_process_pool"] += executor == "process"
                deadline = time.monotonic() + 5.0
                while session_members(proc.pid) and time.monotonic() < deadline:
                    time.sleep(0.05)
                stragglers = session_members(proc.pid)
                stats["leftover_processes"] += len(stragglers)
                for pid in stragglers:
                    os.kill(pid, signal.SIGKILL)
                names = [p.name for p in work.iterdir()] + [
                    p.name for p in (work / f"{path.name}.journal").glob(".*")
                ]
                stats["kills_inside_consolidation"] += any(
                    n.startswith(f".{path.name}.tmp-") for n in names
                )
                stats["kills_inside_journal_commit"] += any(n.endswith(".npz.tmp") for n in names)
                header = work / f"{path.name}.journal" / "header.json"
                if not path.exists() and not header.exists():
                    # killed before the first commit (the journal's folder may exist without
                    # its header, which is committed before any row): nothing to check
                    stats["kills_before_first_commit"] += 1
                    continue
                try:
                    have, _, n_warn = rows(path)
                except Exception as exc:  # noqa: BLE001 - counted, not raised
                    stats["unreadable_after_kill"] += 1
                    print(f"unreadable after kill {stats['kills']}: {exc}", file=sys.stderr)
                    continue
                stats["recovery_warnings"] += n_warn
                stats["silently_wrong"] += sum(
                    a not in reference or not same(row, reference[a]) for a, row in have.items()
                )
                stats["lost"] += len(seen - set(have))
                seen |= set(have)
                stats["samples_seen_after_kills"] += len(have)
                calls = log.read_text().split() if log.exists() else []
                recomputed = len(calls) - len(set(calls))
                stats["max_recomputed_per_kill"] = max(
                    stats["max_recomputed_per_kill"], recomputed - calls_before
                )
                calls_before = recomputed
                continue
            out, err = proc.communicate()
            if proc.returncode != 0 or "done" not in out:
                stats["resume_failures"] += 1
                print(f"run {run} failed ({proc.returncode}):\n{err}", file=sys.stderr)
                if stats["resume_failures"] > 5:
                    raise SystemExit("the database does not resume; stopping")
                continue
            stats["runs_completed"] += 1
            break
        final, final_failed, n_warn = rows(path)
        stats["recovery_warnings"] += n_warn
        stats["lost"] += len(seen - set(final))
        stats["final_mismatches"] += int(
            final.keys() != reference.keys()
            or final_failed != reference_failed
            or any(not same(final[a], reference[a]) for a in final)
        )
        calls = log.read_text().split() if log.exists() else []
        stats["samples_computed"] += len(calls)
        stats["samples_recomputed"] += len(calls) - len(set(calls))

    stats.update(
        points_per_epoch=args.points,
        failing_points_per_epoch=len(reference_failed),
        consolidate_every_s=args.consolidate,
        uninterrupted_run_s=round(run_time, 3),
        wall_time_s=round(time.perf_counter() - wall, 1),
        seed=args.seed,
        ok=all(
            stats[k] == 0
            for k in (
                "lost",
                "silently_wrong",
                "unreadable_after_kill",
                "recovery_warnings",
                "resume_failures",
                "final_mismatches",
                "leftover_processes",
            )
        ),
    )
    command = ["bench/stress_store.py", *(sys.argv[1:] if argv is None else argv)]
    return emit(
        stats, seeds={"kill instants": args.seed}, out=args.out, command=command, sort_keys=True
    )


if __name__ == "__main__":
    result = main()
    sys.exit(0 if result["ok"] else 1)
