"""Adaptive refinement: bisect where the response changes character, densify where it is steep.

Between each pair of neighbouring samples (ascending ``a1``):

* a **change of character** -- the stick-slip flag differs, or the SSI jumps by more than
  ``ssi_tol`` -- is bisected until the pair is closer than ``a1_tol``; the last such bracket
  where stick-slip stops is the located threshold;
* a **steep derived quantity** -- ``stick_fraction``, ``mean_stick_duration`` (or any name of
  `SweepDatabase.derived`) changing by more than its tolerance in ``derived_tol`` -- gets its
  midpoint added while the pair is wider than ``derived_min_width``.

Each round computes all proposed midpoints in parallel; rounds repeat until nothing is proposed or
``max_new_points`` samples were added (character changes first). Midpoints whose simulation
failed are not proposed again, so a failing bracket stays as wide as it is.
"""

from __future__ import annotations

import os
import time
from collections.abc import Mapping
from typing import Any

import numpy as np

from uqdrill.sweep._a1 import contains
from uqdrill.sweep._database import SweepDatabase
from uqdrill.sweep._errors import SweepError
from uqdrill.sweep._runner import run_sweep
from uqdrill.sweep._sample import SimulateFn
from uqdrill.sweep._summary import FailedSample, SweepSummary
from uqdrill.sweep._threshold import find_transitions, located_threshold

#: Default tolerances of `refine_sweep` on derived quantities (absolute; s for durations).
DERIVED_TOL: Mapping[str, float] = {"stick_fraction": 0.05, "mean_stick_duration": 0.5}


def refinement_points(
    a1: np.ndarray,
    stick_slip: np.ndarray,
    ssi: np.ndarray,
    derived: Mapping[str, np.ndarray],
    *,
    a1_tol: float,
    ssi_tol: float,
    derived_tol: Mapping[str, float],
    derived_min_width: float,
) -> tuple[list[float], list[float]]:
    """Midpoints to sample next.

    Parameters
    ----------
    a1
        ``(n,)`` sampled values, ascending, m/s.
    stick_slip, ssi
        ``(n,)`` the stick-slip flag and severity index of each sample.
    derived
        Name -> ``(n,)`` values of the quantities named in ``derived_tol``.
    a1_tol, ssi_tol, derived_tol, derived_min_width
        See `refine_sweep`.

    Returns
    -------
    character, steep : list of float
        Midpoints of character changes, and of steep derived quantities (not in ``character``).
    """
    a1 = np.asarray(a1, dtype=float)
    width = np.diff(a1)
    mid = 0.5 * (a1[1:] + a1[:-1])
    flags = np.asarray(stick_slip, dtype=bool)
    ssi = np.asarray(ssi, dtype=float)
    with np.errstate(invalid="ignore"):
        ssi_jump = np.abs(np.diff(ssi)) > ssi_tol
    character_change = (flags[1:] != flags[:-1]) | ssi_jump
    character = character_change & (width > a1_tol)
    steep = np.zeros_like(character)
    for name, tol in derived_tol.items():
        values = np.asarray(derived[name], dtype=float)
        with np.errstate(invalid="ignore"):
            steep |= np.abs(np.diff(values)) > tol  # NaN (no stick phase) compares False
    steep &= ~character_change & (width > derived_min_width)
    return [float(m) for m in mid[character]], [float(m) for m in mid[steep]]


def refine_sweep(
    params: Any,
    path: str | os.PathLike[str],
    *,
    a1_tol: float = 1e-6,
    ssi_tol: float = 0.5,
    derived_tol: Mapping[str, float] | None = None,
    derived_min_width: float | None = None,
    max_new_points: int = 64,
    workers: int | None = None,
    executor: str = "process",
    dask_address: Any = None,
    progress: bool = True,
    simulate: SimulateFn | None = None,
    command: str | None = None,
) -> SweepSummary:
    """Add samples to an existing sweep where its response changes character or is steep.

    Parameters
    ----------
    params
        The sweep's parameter set (its hash must match the file's).
    path
        The database, with at least two successful samples.
    a1_tol
        Bisect character changes until the bracket is narrower than this, m/s.
    ssi_tol
        An SSI difference between neighbours larger than this is a change of character.
    derived_tol
        Name -> absolute tolerance on a derived quantity between neighbours; default
        `DERIVED_TOL`. ``{}`` turns this refinement off.
    derived_min_width
        Do not split neighbours closer than this for a steep derived quantity, m/s; default
        ``10 * a1_tol``.
    max_new_points
        Cap on the samples refinement adds (failed ones included).
    workers, executor, dask_address, progress, simulate, command
        As in `run_sweep`.

    Returns
    -------
    SweepSummary
        With ``threshold`` the located bracket (None if the flag never goes from stick-slip to
        steady rotation) and ``n_refined`` the samples added.
    """
    if a1_tol <= 0:
        raise SweepError(f"a1_tol must be positive, got {a1_tol}")
    tolerances = dict(DERIVED_TOL if derived_tol is None else derived_tol)
    unknown = set(tolerances) - set(SweepDatabase.derived_names())
    if unknown:
        raise SweepError(
            f"cannot refine on {sorted(unknown)}; choose among "
            f"{', '.join(SweepDatabase.derived_names())}"
        )
    min_width = 10.0 * a1_tol if derived_min_width is None else derived_min_width
    start = time.perf_counter()
    n_requested = n_done = n_failed = 0
    failures: list[FailedSample] = []
    while n_done + n_failed < max_new_points:
        db = SweepDatabase(path)
        if len(db) < 2:
            raise SweepError(f"{path} has {len(db)} successful samples; refinement needs two")
        character, steep = refinement_points(
            db.a1,
            db.derived("stick_slip"),
            db.derived("ssi"),
            {name: db.derived(name) for name in tolerances},
            a1_tol=a1_tol,
            ssi_tol=ssi_tol,
            derived_tol=tolerances,
            derived_min_width=min_width,
        )
        failed = np.sort([f.a1 for f in db.failed])
        points = [a for a in character + steep if not contains(failed, a)]
        points = points[: max_new_points - n_done - n_failed]
        if not points:
            break
        summary = run_sweep(
            params,
            points,
            path,
            workers=workers,
            executor=executor,
            dask_address=dask_address,
            progress=progress,
            simulate=simulate,
            command=command,
        )
        n_requested += summary.n_requested
        n_done += summary.n_done
        n_failed += summary.n_failed
        failures.extend(summary.failures)
        if summary.n_done + summary.n_failed == 0:
            break
    db = SweepDatabase(path)
    flags = db.derived("stick_slip")
    return SweepSummary(
        path=str(path),
        n_requested=n_requested,
        n_done=n_done,
        n_failed=n_failed,
        n_skipped=0,
        n_total=len(db),
        wall_time=time.perf_counter() - start,
        threshold=located_threshold(db.a1, flags),
        transitions=find_transitions(db.a1, flags),
        n_refined=n_done + n_failed,
        failures=tuple(sorted(failures)),
    )
