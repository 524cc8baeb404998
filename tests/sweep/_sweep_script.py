"""Subprocess helper for the sweep tests (run as ``python -m _sweep_script``).

``sweep PATH LOG N SLEEP``  run a stand-in sweep of N points, SLEEP s per sample, logging calls
``nd PATH LOG SLEEP``        the analytic N-D stand-in sweep over `_standin.nd_space` (a 4 x 3
                            grid) on the process pool, SLEEP s per sample, logging calls
``lock PATH``               hold the writer lock of PATH, print ``locked``, wait to be killed
``stress PATH LOG N EXECUTOR CONSOLIDATE``  the stand-in sweep of `STRESS_FAIL_AT` failing and
                            N points at once (instant solver), rewriting the file every
                            CONSOLIDATE s: kills land inside writes (``bench/stress_store.py``)
"""

from __future__ import annotations

import sys
import time

from _standin import StandinSolver, standin_params, uniform_grid

from uqdrill.space import grid
from uqdrill.sweep import run_sweep
from uqdrill.sweep._lock import SweepLock

#: Indices of the grid points whose stand-in simulation fails in the ``stress`` sweep.
STRESS_FAIL_AT = [3, 17]


def main(argv: list[str]) -> None:
    if argv[0] == "sweep":
        path, log, n, sleep = argv[1], argv[2], int(argv[3]), float(argv[4])
        run_sweep(
            standin_params(),
            uniform_grid(n),
            path,
            executor="thread",
            workers=1,
            progress=False,
            simulate=StandinSolver(sleep=sleep, log=log),
        )
    elif argv[0] == "stress":
        path, log, n, executor, every = argv[1], argv[2], int(argv[3]), argv[4], float(argv[5])
        a1 = uniform_grid(n)
        run_sweep(
            standin_params(),
            a1,
            path,
            executor=executor,
            workers=2,
            progress=False,
            simulate=StandinSolver(log=log, fail_at=tuple(a1[STRESS_FAIL_AT])),
            consolidate_every=every,
        )
        print("done", flush=True)
    elif argv[0] == "nd":
        from _standin import NDStandin, nd_space

        path, log, sleep = argv[1], argv[2], float(argv[3])
        space = nd_space()
        run_sweep(
            standin_params(),
            space,
            grid(space, [4, 3]),
            path,
            executor="process",
            workers=2,
            progress=False,
            simulate=NDStandin(log=log, sleep=sleep),
        )
    elif argv[0] == "lock":
        with SweepLock(argv[1]):
            print("locked", flush=True)
            time.sleep(600)
    else:
        raise SystemExit(f"unknown command {argv[0]!r}")


if __name__ == "__main__":
    main(sys.argv[1:])
