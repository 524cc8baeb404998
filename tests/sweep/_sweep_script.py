"""Subprocess helper for the sweep tests (run as ``python -m _sweep_script``).

``sweep PATH LOG N SLEEP``  run a stand-in sweep of N points, SLEEP s per sample, logging calls
``lock PATH``               hold the writer lock of PATH, print ``locked``, wait to be killed
"""

from __future__ import annotations

import sys
import time

from _standin import StandinSolver, standin_params, uniform_grid

from uqdrill.sweep import SweepLock, run_sweep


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
    elif argv[0] == "lock":
        with SweepLock(argv[1]):
            print("locked", flush=True)
            time.sleep(600)
    else:
        raise SystemExit(f"unknown command {argv[0]!r}")


if __name__ == "__main__":
    main(sys.argv[1:])
