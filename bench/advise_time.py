"""Benchmark: `uqdrill advise` from a 100-s record to the rig's page, fresh process (JSON).

    python bench/advise_time.py [--repeat 5]

The shipped twin record (``data/advise_record.csv``, 100 s, start-up included) advised on the
shipped envelope database at 100 kN / 100 rpm, risk 0.1, as a user runs it (``python -m
uqdrill.cli advise ... --out DIR``: JSON, netCDF and the HTML page). *Cold*: an empty cache
folder (``UQDRILL_CACHE``), every surrogate fitted; *warm*: the same command again, the same
folder afterwards (its whole answer kept and replayed, `uqdrill.cli._answers`); *new question*:
the same record and folder at another risk level (0.11, 0.12, ...; each a new answer, its
surrogates and posterior read back). Medians of ``--repeat`` runs; the load average beside.
Target (issue 20): <= 60 s; issue 22: <= 2 s warm, <= 30 s cold.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _provenance import emit  # bench/, the script's folder

ROOT = Path(__file__).resolve().parents[1]
RECORD = ROOT / "data" / "advise_record.csv"
ARGS = (
    "--record",
    str(RECORD),
    "--columns",
    "time=Time,top_speed=RPM,top_torque=TQ",
    "--wob",
    "100kN",
    "--rpm",
    "100",
    "--risk",
    "0.1",
    "--quiet",
)


#: CPU seconds (user + system) of each run's process.
CPU: list[float] = []


def _children_cpu() -> float:
    import resource

    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _args(risk: float | None = None) -> list[str]:
    """`ARGS`, with another risk level if given (a new question of the same record)."""
    if risk is None:
        return list(ARGS)
    return [f"{risk:g}" if a == "0.1" else a for a in ARGS]


def _run(cache: Path, out: Path, risk: float | None = None) -> float:
    env = dict(os.environ, UQDRILL_CACHE=str(cache))
    cpu0 = _children_cpu()
    start = time.perf_counter()
    subprocess.run(
        [sys.executable, "-m", "uqdrill.cli", "advise", *_args(risk), "--out", str(out)],
        check=True,
        env=env,
        capture_output=True,
    )
    wall = time.perf_counter() - start
    CPU.append(_children_cpu() - cpu0)
    return wall


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        cache = Path(tmp) / "cache"
        load0 = os.getloadavg()[0]
        cold = _run(cache, Path(tmp) / "out")
        warm = [_run(cache, Path(tmp) / "out") for _ in range(args.repeat)]
        risks = [0.11 + 0.01 * k for k in range(args.repeat)]
        fresh = [_run(cache, Path(tmp) / f"new{k}", r) for k, r in enumerate(risks)]
        page = (Path(tmp) / "out" / "advice.html").stat().st_size
    result = {
        "command": "uqdrill advise "
        + " ".join(a if a != str(RECORD) else "data/advise_record.csv" for a in ARGS),
        "cold_s": cold,
        "warm_s": warm,
        "warm_median_s": statistics.median(warm),
        "cold_cpu_s": CPU[0],
        "warm_cpu_s": CPU[1 : 1 + args.repeat],
        "warm_cpu_median_s": statistics.median(CPU[1 : 1 + args.repeat]),
        "new_question_s": fresh,
        "new_question_median_s": statistics.median(fresh),
        "new_question_cpu_median_s": statistics.median(CPU[1 + args.repeat :]),
        "new_question_risks": risks,
        "target_s": 60.0,
        "targets_issue_22_s": {"warm": 2.0, "cold": 30.0},
        # d0dfff3 (before the cache of answers), load 2-3: warm median 24.8 s, cold 227 s
        "before_issue_22": {"warm_median_s": 24.8, "cold_s": 227.0},
        "page_bytes": page,
        "load_average_start": load0,
        "load_average_end": os.getloadavg()[0],
    }
    emit(result, seeds={"advise": 0})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
