"""`run_sweep`: compute the missing samples of an ``a1`` sweep and append them to the database."""

from __future__ import annotations

import difflib
import json
import os
import time
from collections.abc import Iterable
from contextlib import closing
from pathlib import Path
from typing import Any

import h5py
import numpy as np

from uqdrill._version import __version__
from uqdrill.sweep import _schema
from uqdrill.sweep._a1 import contains
from uqdrill.sweep._errors import ParameterMismatchError, SweepError, SweepLockedError
from uqdrill.sweep._executors import iter_tasks, make_executor
from uqdrill.sweep._lock import SweepLock
from uqdrill.sweep._sample import Failure, SimulateFn, evaluate, solver_simulate
from uqdrill.sweep._summary import FailedSample, SweepSummary
from uqdrill.sweep._threshold import find_transitions, located_threshold


def run_sweep(
    params: Any,
    a1_values: Iterable[float],
    path: str | os.PathLike[str],
    *,
    workers: int | None = None,
    executor: str = "process",
    dask_address: Any = None,
    retry_failed: bool = False,
    progress: bool = True,
    simulate: SimulateFn | None = None,
    command: str | None = None,
    dtype: str = "float64",
) -> SweepSummary:
    """Simulate every ``a1`` not yet in the database at ``path`` and append the results.

    Samples already in the file (equal ``a1`` to a relative 1e-15) are skipped, so rerunning an
    interrupted sweep computes only what is missing. Each finished sample is written and flushed
    at once; failed simulations are logged with their error, never stored as data.

    Parameters
    ----------
    params
        The parameter set (`uqdrill.params.DrillStringParams`); its hash must match an existing
        file's.
    a1_values
        ``(n,)`` Tucker-Wang ``a1`` values to sample, m/s, finite, any order.
    path
        HDF5 database, created if missing (layout: `uqdrill.sweep._schema`).
    workers
        Parallel workers; default all cores.
    executor
        ``"process"`` (local process pool), ``"thread"`` (the solver releases the GIL),
        ``"dask"`` (``dask_address``: scheduler address, ``Client`` or cluster object; None
        starts a ``LocalCluster``) or ``"serial"`` (in this thread).
    retry_failed
        Rerun samples whose earlier attempt failed (otherwise they are skipped).
    progress
        Show a progress bar (done/total, ETA, failures).
    simulate
        ``simulate(params, a1) -> result`` with the fields of `SimulationResult`; default the
        project's solver. Picklable (module-level) for the process and Dask executors.
    command
        The command line that asked for this sweep, stored in the file.
    dtype
        Storage type of the channels of a new file, ``"float64"`` or ``"float32"`` (half the
        size); an existing file keeps its own.

    Returns
    -------
    SweepSummary

    Raises
    ------
    ParameterMismatchError
        The file holds a sweep of other parameters.
    SweepLockedError
        Another process writes to the file.
    SweepError
        The file is not a sweep database, or a sample does not fit its layout.
    """
    wall_start = time.perf_counter()
    if dtype not in ("float64", "float32"):
        raise SweepError(f"dtype must be 'float64' or 'float32', got {dtype!r}")
    path = Path(path)
    requested = _unique_a1(a1_values)
    params_toml, params_hash = _params_identity(params)
    simulate_fn = solver_simulate if simulate is None else simulate
    solver_build = _solver_build(simulate_fn)
    path.parent.mkdir(parents=True, exist_ok=True)
    failures: list[FailedSample] = []
    n_done = 0
    with SweepLock(path), _open_for_writing(path) as f:
        if not _schema.is_initialised(f):
            if not _schema.is_blank(f):
                raise SweepError(
                    f"{path} is an HDF5 file but not a uqdrill sweep database; "
                    "choose another output path"
                )
            _schema.initialise(
                f,
                params_toml=params_toml,
                params_hash=params_hash,
                command=command or "",
                uqdrill_version=__version__,
                solver_build=solver_build,
            )
        else:
            _schema.check_format(f, str(path))
            _check_params(f, path, params_toml, params_hash)
            _schema.repair(f)
        done = np.sort(_schema.successful_a1(f))
        failed_a1 = np.sort(_schema.failure_log(f)[0])
        todo = [
            a
            for a in requested
            if not contains(done, a) and (retry_failed or not contains(failed_a1, a))
        ]
        _schema.append_history(
            f,
            {
                "time": _schema.now_iso(),
                "command": command or "",
                "uqdrill_version": __version__,
                "solver_build": solver_build,
                "n_requested": len(requested),
                "n_todo": len(todo),
            },
        )
        f.flush()
        seq = _schema.next_seq(f)
        if todo:
            with (
                make_executor(executor, workers, len(todo), dask_address) as pool,
                _progress_bar(len(todo), path, progress) as bar,
            ):
                outcomes = pool.imap_unordered(evaluate, iter_tasks(simulate_fn, params, todo))
                with closing(outcomes):  # cancel what is left before the pool closes
                    for outcome in outcomes:
                        if isinstance(outcome, Failure):
                            _schema.append_failure(f, outcome, seq)
                            failures.append(
                                FailedSample(outcome.a1, outcome.error_type, outcome.message)
                            )
                            bar.set_postfix(failed=len(failures))
                        else:
                            _schema.append_sample(f, outcome, seq, np.dtype(dtype))
                            n_done += 1
                        f.flush()
                        seq += 1
                        bar.update(1)
        a1_all = _schema.successful_a1(f)
        order = np.argsort(a1_all, kind="stable")
        flags = f["derived/stick_slip"][:][order] if _schema.has_data(f) else np.empty(0, bool)
        a1_sorted = a1_all[order]
    return SweepSummary(
        path=str(path),
        n_requested=len(requested),
        n_done=n_done,
        n_failed=len(failures),
        n_skipped=len(requested) - len(todo),
        n_total=int(a1_sorted.size),
        wall_time=time.perf_counter() - wall_start,
        threshold=located_threshold(a1_sorted, flags),
        transitions=find_transitions(a1_sorted, flags),
        failures=tuple(sorted(failures)),
    )


def _unique_a1(values: Iterable[float]) -> list[float]:
    """Distinct finite values (to ``_a1.A1_RTOL``), first occurrence kept, order kept."""
    a1 = np.asarray(list(values) if not isinstance(values, np.ndarray) else values, dtype=float)
    if a1.ndim != 1:
        raise SweepError(f"a1_values must be one-dimensional, got shape {a1.shape}")
    if not np.all(np.isfinite(a1)):
        raise SweepError(f"a1_values must be finite, got {a1[~np.isfinite(a1)][:5]}")
    kept: list[float] = []
    seen = np.empty(0)
    for a in a1:
        if not contains(seen, float(a)):
            kept.append(float(a))
            seen = np.sort(np.append(seen, a))
    return kept


def _params_identity(params: Any) -> tuple[str, str]:
    from uqdrill.params import params_hash, to_toml_string

    return to_toml_string(params), params_hash(params)


def _solver_build(simulate: SimulateFn) -> str:
    """Build information of the solver behind ``simulate``."""
    if simulate is not solver_simulate:
        name = getattr(simulate, "__qualname__", type(simulate).__qualname__)
        module = getattr(simulate, "__module__", type(simulate).__module__)
        return f"custom simulate {module}.{name}"
    try:
        from uqdrill.simulation import build_info
    except ImportError:
        return "unknown"
    info = build_info()
    return info if isinstance(info, str) else json.dumps(info, sort_keys=True, default=str)


def _check_params(f: h5py.File, path: Path, params_toml: str, params_hash: str) -> None:
    stored = str(f.attrs["params_hash"])
    if stored == params_hash:
        return
    diff = list(
        difflib.unified_diff(
            str(f.attrs["params_toml"]).splitlines(),
            params_toml.splitlines(),
            "in the file",
            "given",
            lineterm="",
            n=0,
        )
    )
    shown = "\n".join(diff[:20]) + ("\n..." if len(diff) > 20 else "")
    raise ParameterMismatchError(
        f"{path} holds a sweep of other parameters: its parameter hash is {stored}, the given "
        f"parameters hash to {params_hash}. Write this sweep to a new path, or extend the file "
        f"with its own parameters (uqdrill.sweep.SweepDatabase({str(path)!r}).params). "
        f"Differences:\n{shown}"
    )


def _open_for_writing(path: Path) -> h5py.File:
    if path.exists() and path.stat().st_size == 0:
        path.unlink()  # created but never written: nothing to keep
    try:
        # The earliest file format: newer superblocks carry consistency flags that refuse to
        # reopen a file whose writer was killed (until ``h5clear``), defeating resumption.
        return h5py.File(path, "a", libver="earliest")
    except OSError as exc:
        text = str(exc).lower()
        if "lock" in text or "already open" in text:
            raise SweepLockedError(
                f"{path} is open elsewhere ({exc}); close the h5py handle or the process that "
                "holds it (uqdrill.sweep.SweepDatabase does not keep files open), or write to "
                "another path"
            ) from exc
        raise SweepError(f"cannot open {path} as an HDF5 file: {exc}") from exc


def _progress_bar(total: int, path: Path, enabled: bool) -> Any:
    from tqdm.auto import tqdm

    bar = tqdm(
        total=total,
        desc=f"sweep {path.name}",
        unit="sim",
        disable=not enabled,
        dynamic_ncols=True,
        smoothing=0.1,
    )
    bar.set_postfix(failed=0)
    return bar
