"""The one runner of the benchmarks: run one by name and record its result file.

    python bench/run.py --list                 # the benchmarks, their commands and result files
    python bench/run.py solver                 # -> bench/results_solver.json
    python bench/run.py sweep -- --repeat 1    # extra arguments after "--" go to the script
    python bench/table.py                      # then regenerate bench/README.md's figures table

Each benchmark is a script of this folder that prints one JSON object and ends with
`_provenance.emit`; the runner runs it with the recorded arguments below (those of the
committed figures) and ``UQDRILL_BENCH_OUT`` set to its result file, so the file holds the
result and its provenance (commit, CPU, cores, versions, seeds, date, command). Run benchmarks
on a quiet machine, one at a time: their figures are wall times.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

HERE = Path(__file__).resolve().parent


@dataclass(frozen=True)
class Benchmark:
    script: str
    args: tuple[str, ...]
    what: str

    def result_file(self, name: str) -> Path:
        return HERE / f"results_{name}.json"


#: name -> the benchmark; its result file is ``bench/results_<name>.json``.
BENCHMARKS: dict[str, Benchmark] = {
    "solver": Benchmark("solver.py", (), "paper case: wall time, convergence, scaling, PyElastica"),
    "sweep": Benchmark(
        "sweep.py",
        ("--n", "32", "--t-end", "100", "--repeat", "3"),
        "sweep throughput, 1 and 2 workers",
    ),
    "propagate": Benchmark("propagate.py", (), "1-D propagation per method and QoI"),
    "calibrate": Benchmark("calibrate.py", ("--repeat", "3"), "1-D calibration of a1"),
    "calibrate_nd": Benchmark("calibrate.py", ("--nd", "--repeat", "3"), "N-D calibration"),
    "map": Benchmark("map_time.py", ("--repeats", "5"), "60 x 60 stability map"),
    "uq_commands": Benchmark(
        "uq_commands.py", ("--repeat", "5"), "every UQ command, fresh process, cold and warm cache"
    ),
    "defaults_qoi": Benchmark("defaults_qoi.py", (), "QoIs at the default numerics vs converged"),
    "defaults_robustness": Benchmark(
        "defaults_robustness.py", (), "twelve variants under three numerics"
    ),
    "resimulate": Benchmark("resimulate.py", (), "shipped databases re-simulated on this core"),
    "stress_store": Benchmark("stress_store.py", ("--kills", "200"), "SIGKILL stress of the store"),
    "census": Benchmark("census.py", (), "bad and hostile inputs to every command (issue 19)"),
    "advise": Benchmark(
        "advise_time.py", ("--repeat", "5"), "uqdrill advise: a 100-s record to the rig's page"
    ),
    "deviated": Benchmark(
        "deviated.py", ("--repeat", "5"), "3 000 m J well beside the vertical paper case (issue 21)"
    ),
}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("name", nargs="?", choices=sorted(BENCHMARKS))
    ap.add_argument("--list", action="store_true", help="list the benchmarks")
    ap.add_argument("extra", nargs=argparse.REMAINDER, help="arguments after -- for the script")
    args = ap.parse_args(argv)
    if args.list or args.name is None:
        for name, b in BENCHMARKS.items():
            cmd = " ".join(["python", f"bench/{b.script}", *b.args])
            print(f"{name:20s} {cmd:60s} -> bench/{b.result_file(name).name}  ({b.what})")
        return 0
    b = BENCHMARKS[args.name]
    extra = [a for a in args.extra if a != "--"]
    env = dict(os.environ, UQDRILL_BENCH_OUT=str(b.result_file(args.name)))
    cmd = [sys.executable, str(HERE / b.script), *b.args, *extra]
    return subprocess.run(cmd, env=env, check=False).returncode


if __name__ == "__main__":
    sys.exit(main())
