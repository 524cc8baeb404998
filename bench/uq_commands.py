"""Benchmark: wall time of every UQ command from a fresh process, cold and warm (JSON).

    python bench/uq_commands.py [--repeat 5] [--only map,calibrate] [--cold-repeat 1]

Each command runs as a user runs it, ``python -m uqdrill.cli ...`` in a new process, on the
shipped databases:

- ``propagate_at``: P(sustained stick-slip) under the paper's law of a1 at one operating point
  of ``data/envelope_sweep.h5`` (``--at wob=80kN --at rpm=80rpm``);
- ``propagate_law``: E[mean bit speed] under a law of all three axes of
  ``data/nd_sweep_adaptive.h5`` (a1, a5, WOB);
- ``sensitivity``: Sobol indices of the SSI over the same three-input law;
- ``map``: the default 60 x 60 stability map of ``data/envelope_sweep.h5``;
- ``calibrate``: a1 from the summary statistics of one envelope sample, conditioned on its WOB
  and speed (32 walkers x 1500 steps, with the posterior predictive).

*Cold*: an empty cache folder (``UQDRILL_CACHE`` set to a new temporary folder): every surrogate
is fitted. *Warm*: the same command again, the same folder after the cold run: its whole answer
is kept (`uqdrill.cli._answers`) and replayed. *New question*: the same folder, a command that
differs in one value (`new_question`: another WOB, law mean or prior bound; a new one for
each run), so its surrogates are read back and its answer is computed. The
figures are medians of ``--repeat`` warm runs and ``--cold-repeat`` cold runs (each cold run
with a new empty folder). ``import uqdrill`` is timed the same way (``python -c "import
uqdrill"`` minus ``python -c pass``). The machine's load average is recorded beside them, and
the CPU time (user + system) of each command's process (``*_cpu_s``), which moves much less
with the load than the wall time.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from _provenance import emit  # bench/, the script's folder

ROOT = Path(__file__).resolve().parents[1]
ENVELOPE = ROOT / "data" / "envelope_sweep.h5"
ND = ROOT / "data" / "nd_sweep_adaptive.h5"
A1_LAW = "a1=lognormal:mean=3.429e-3,variance=7.9474e-7"
ND_LAW = (
    "--law",
    "a1=lognormal:mean=3.429e-3,variance=7.9474e-7",
    "--law",
    "a5=normal:mean=1475,std=40",
    "--law",
    "wob=normal:mean=100kN,std=5kN",
)
#: Envelope sample whose summary statistics the calibration is given.
CALIBRATE_INDEX = 200
#: The figures before the cache (s): issue 22's, measured from a fresh process on the quiet
#: machine, and this script's commands run on the commit before it (c2eb477, `--checkout`),
#: 2026-12-21 10:19-10:48 UTC under a load average of 9-15 (2 cores), one cold and two warm
#: runs each (calibrate did not finish within the 30 min allowed).
BEFORE = {
    "issue_22": {
        "map_warm_s": 15.0,
        "map_cold_without_kernel_file_s": 180.0,
        "propagate_at_s": 17.0,
        "calibrate_envelope_s": [25.0, 30.0],
        "propagate_three_inputs_s": 3.5,
    },
    "with_surrogate_cache_4a10e9b": {
        # this script at 4a10e9b (surrogates cached, GPs pickled as scikit-learn estimators,
        # no cache of answers), 2026-12-21 12:00 UTC, load 0.2-2.5: medians of 5 warm runs
        "propagate_at": {"cold_s": 4.8, "warm_s": 2.8},
        "propagate_law": {"cold_s": 2.9, "warm_s": 2.8},
        "sensitivity": {"cold_s": 3.9, "warm_s": 3.8},
        "map": {"cold_s": 49.8, "warm_s": 15.6},
        "calibrate": {"cold_s": 74.8, "warm_s": 25.2},
    },
    "measured_loaded": {
        "propagate_at": {"cold_s": 29.1, "warm_s": [7.8, 11.2]},
        "propagate_law": {"cold_s": 24.5, "warm_s": [10.4, 8.3]},
        "sensitivity": {"cold_s": 20.8, "warm_s": [11.1, 8.7]},
        "map": {"cold_s": 189.2, "warm_s": [176.2, 186.8]},
    },
}


def _calibrate_stats(folder: Path) -> tuple[Path, list[str]]:
    """A statistics file of envelope sample `CALIBRATE_INDEX` and the ``--at`` of its point."""
    from uqdrill.calibrate import DEFAULT_STATISTICS
    from uqdrill.calibrate._stats import database_statistics
    from uqdrill.sweep import SweepDatabase

    db = SweepDatabase(ENVELOPE)
    values = database_statistics(db, DEFAULT_STATISTICS)[CALIBRATE_INDEX]
    stick = bool(db.derived("stick_slip")[CALIBRATE_INDEX])
    stats = {n: float(v) for n, v in zip(DEFAULT_STATISTICS, values, strict=True) if v == v}
    path = folder / "stats.json"
    path.write_text(json.dumps({"statistics": stats, "stick_slip": stick}))
    point = dict(zip(db.space.names, db.points[CALIBRATE_INDEX], strict=True))
    rpm = point["omega_target"] * 60.0 / (2.0 * math.pi)
    at = ["--at", f"wob={point['wob'] / 1e3:.6g}kN", "--at", f"rpm={rpm:.6g}rpm"]
    return path, at


def commands(folder: Path) -> dict[str, list[str]]:
    """name -> the command's words after ``uqdrill``."""
    stats, at = _calibrate_stats(folder)
    return {
        "propagate_at": [
            *("propagate", "--db", str(ENVELOPE), "--law", A1_LAW),
            *("--at", "wob=80kN", "--at", "rpm=80rpm", "--qoi", "sustained_stick_slip", "--json"),
        ],
        "propagate_law": [
            *("propagate", "--db", str(ND), *ND_LAW, "--qoi", "mean_bit_speed", "--json"),
        ],
        "sensitivity": ["sensitivity", "--db", str(ND), *ND_LAW, "--qoi", "ssi", "--json"],
        "map": ["map", "--db", str(ENVELOPE), "--law", A1_LAW, "--out", str(folder / "map")],
        "calibrate": [
            *("calibrate", "--db", str(ENVELOPE), "--stats", str(stats), *at),
            *("--prior", "a1=uniform:lo=1e-3,hi=8e-3", "--out", str(folder / "cal")),
        ],
    }


def new_question(name: str, words: list[str], i: int) -> list[str]:
    """``words`` with one value changed (the ``i``-th variant): the same database and
    surrogates, another question, so the answer is not a kept one."""

    def swap(old: str, new: str) -> list[str]:
        assert old in words, (name, old)
        return [new if w == old else w for w in words]

    if name == "propagate_at":
        return swap("wob=80kN", f"wob={81 + i}kN")
    if name in ("propagate_law", "sensitivity"):
        return swap(
            "wob=normal:mean=100kN,std=5kN", f"wob=normal:mean={100.2 + 0.2 * i:.1f}kN,std=5kN"
        )
    if name == "map":
        return swap(A1_LAW, f"a1=lognormal:mean={3.44 + 0.01 * i:.2f}e-3,variance=7.9474e-7")
    if name == "calibrate":
        return swap("a1=uniform:lo=1e-3,hi=8e-3", f"a1=uniform:lo=1e-3,hi={8.1 + 0.1 * i:.1f}e-3")
    raise KeyError(name)


#: Runs the CLI of the checkout in ``sys.argv[1]`` instead of the installed package (the
#: editable install's import hook would otherwise win over ``PYTHONPATH``).
_FROM_CHECKOUT = (
    "import runpy, sys; "
    "sys.meta_path[:] = [f for f in sys.meta_path if 'editable' not in type(f).__module__]; "
    "sys.path.insert(0, sys.argv.pop(1)); sys.argv[0] = 'uqdrill'; "
    "runpy.run_module('uqdrill.cli', run_name='__main__')"
)


#: CPU seconds (user + system) of each command's process, by `_run` (wall times move with the
#: machine's load; the CPU time of a process much less).
CPU: list[float] = []


def _children_cpu() -> float:
    import resource

    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _run(words: list[str], cache: Path, checkout: Path | None = None) -> float:
    env = dict(os.environ, UQDRILL_CACHE=str(cache))
    cpu0 = _children_cpu()
    t0 = time.perf_counter()
    launch = ["-m", "uqdrill.cli"] if checkout is None else ["-c", _FROM_CHECKOUT, str(checkout)]
    done = subprocess.run(
        [sys.executable, *launch, *words],
        env=env,
        capture_output=True,
        text=True,
        check=False,
    )
    wall = time.perf_counter() - t0
    CPU.append(_children_cpu() - cpu0)
    if done.returncode != 0:
        raise SystemExit(f"{' '.join(words)} failed ({done.returncode}):\n{done.stderr}")
    return wall


def import_time(repeat: int) -> dict[str, Any]:
    """Median wall time of ``import uqdrill`` in a fresh process, interpreter start removed."""

    def wall(code: str) -> float:
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-c", code], check=True)
        return time.perf_counter() - t0

    base = statistics.median(wall("pass") for _ in range(repeat))
    full = statistics.median(wall("import uqdrill") for _ in range(repeat))
    inner = [
        float(
            subprocess.run(
                [
                    sys.executable,
                    "-c",
                    "import time; t = time.perf_counter(); import uqdrill; "
                    "print(time.perf_counter() - t)",
                ],
                check=True,
                capture_output=True,
                text=True,
            ).stdout
        )
        for _ in range(repeat)
    ]
    return {
        "import_uqdrill_s": statistics.median(inner),
        "process_with_import_minus_empty_process_s": full - base,
    }


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="warm runs per command")
    ap.add_argument("--cold-repeat", type=int, default=1, help="cold runs per command")
    ap.add_argument("--only", default="", help="comma-separated command names")
    ap.add_argument("--out", type=Path, default=None, help="also write the result here")
    ap.add_argument(
        "--checkout",
        type=Path,
        default=None,
        help="run the commands of the package in this folder (an export of an earlier commit, "
        "its compiled core copied in) instead of the installed one: the figures before a change",
    )
    args = ap.parse_args(argv)
    results: dict[str, Any] = {}
    loads = [os.getloadavg()[0]]
    with tempfile.TemporaryDirectory(prefix="uqdrill-bench-") as tmp:
        folder = Path(tmp)
        cmds = commands(folder)
        only = [n for n in args.only.split(",") if n] or list(cmds)
        for name in only:
            words = cmds[name]
            cold = []
            CPU.clear()
            for k in range(args.cold_repeat):
                cache = folder / f"cache-{name}-{k}"
                cold.append(_run(words, cache, args.checkout))
            cold_cpu = list(CPU)
            CPU.clear()
            warm = [_run(words, cache, args.checkout) for _ in range(args.repeat)]
            warm_cpu = list(CPU)
            CPU.clear()
            variants = [new_question(name, words, i) for i in range(args.repeat)]
            fresh = [_run(v, cache, args.checkout) for v in variants]
            fresh_cpu = list(CPU)
            loads.append(os.getloadavg()[0])
            results[name] = {
                "command": "uqdrill " + " ".join(w.replace(str(ROOT) + "/", "") for w in words),
                "cold_s": statistics.median(cold),
                "cold_runs_s": cold,
                "warm_s": statistics.median(warm),
                "warm_runs_s": warm,
                "cold_cpu_s": statistics.median(cold_cpu),
                "warm_cpu_s": statistics.median(warm_cpu),
                "warm_cpu_runs_s": warm_cpu,
                "new_question_s": statistics.median(fresh),
                "new_question_runs_s": fresh,
                "new_question_cpu_s": statistics.median(fresh_cpu),
                "new_question_commands": [
                    "uqdrill " + " ".join(w.replace(str(ROOT) + "/", "") for w in v)
                    for v in variants
                ],
            }
            print(f"{name}: cold {cold}, warm {warm}, new question {fresh}", file=sys.stderr)
    out = {
        "benchmark": "UQ commands from a fresh process, cold and warm cache",
        "commands": results,
        "import": import_time(args.repeat),
        "targets_s": {"warm": 2.0, "cold": 30.0, "import_uqdrill": 0.1},
        "before": BEFORE,
        "machine": f"{os.cpu_count()} cores shared with other jobs; load average (1 min) "
        f"{min(loads):.1f}-{max(loads):.1f} during the run",
        "load_average_1min": loads,
    }
    emit(out, seeds={"commands": "their defaults (seed 0)"}, out=args.out, indent=1)


if __name__ == "__main__":
    main()
