"""Where the simulations run: a local process or thread pool, or a Dask cluster.

Every executor only *computes*: tasks return `Sample`/`Failure` objects to the calling process,
which is the only writer of the database. `Executor.imap_unordered` yields outcomes as they
complete.

Pointing the Dask executor at a cluster
---------------------------------------
``dask_address`` may be a scheduler address (``"tcp://head-node:8786"``, started with
``dask scheduler`` and ``dask worker tcp://head-node:8786 --nthreads 1`` on each node), a
``distributed.Client``, or a cluster object such as dask-jobqueue's::

    from dask_jobqueue import SLURMCluster          # or PBSCluster
    cluster = SLURMCluster(cores=1, processes=1, memory="2GB", walltime="02:00:00")
    cluster.scale(jobs=32)
    run_sweep(params, a1, "sweep.h5", executor="dask", dask_address=cluster)

Workers must be able to import ``uqdrill`` (same environment). Use one thread per worker: the
solver is single-threaded. With ``dask_address=None`` a ``LocalCluster`` with ``workers``
single-threaded worker processes is started and closed.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
from collections.abc import Callable, Generator, Iterable, Sequence
from contextlib import ExitStack
from typing import Any, Literal

from uqdrill.sweep._errors import SweepError
from uqdrill.sweep._sample import Failure, Sample

ExecutorKind = Literal["process", "thread", "dask", "serial"]
EXECUTORS: tuple[str, ...] = ("process", "thread", "dask", "serial")

Task = tuple[Any, ...]


def default_workers() -> int:
    """All cores this process may use."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


class Executor:
    """Runs ``fn(*task)`` for each task; ``imap_unordered`` yields results in completion order."""

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Release the workers."""

    def imap_unordered(
        self, fn: Callable[..., Sample | Failure], tasks: Sequence[Task]
    ) -> Generator[Sample | Failure, None, None]:
        raise NotImplementedError


class SerialExecutor(Executor):
    """In the calling thread, in order (debugging, and the simplest possible writer)."""

    def imap_unordered(
        self, fn: Callable[..., Sample | Failure], tasks: Sequence[Task]
    ) -> Generator[Sample | Failure, None, None]:
        for task in tasks:
            yield fn(*task)


class PoolExecutor(Executor):
    """A `concurrent.futures` pool of processes (``spawn``ed, so safe next to threads and open
    HDF5 files) or of threads (the compiled solver releases the GIL)."""

    def __init__(self, kind: Literal["process", "thread"], workers: int) -> None:
        if kind == "process":
            context = multiprocessing.get_context("spawn")
            self._pool: cf.Executor = cf.ProcessPoolExecutor(workers, mp_context=context)
        else:
            self._pool = cf.ThreadPoolExecutor(workers, thread_name_prefix="uqdrill-sweep")
        self.kind = kind

    def close(self) -> None:
        self._pool.shutdown(wait=True, cancel_futures=True)

    def imap_unordered(
        self, fn: Callable[..., Sample | Failure], tasks: Sequence[Task]
    ) -> Generator[Sample | Failure, None, None]:
        futures = [self._pool.submit(fn, *task) for task in tasks]
        try:
            for future in cf.as_completed(futures):
                try:
                    yield future.result()
                except cf.BrokenExecutor as exc:
                    raise SweepError(
                        "a sweep worker process died (a crash in the solver, or out of memory); "
                        "the samples finished so far are saved, rerun the same command to "
                        "continue, with --executor thread or fewer workers to find the culprit"
                    ) from exc
        finally:
            for future in futures:
                future.cancel()


class DaskExecutor(Executor):
    """Tasks on a Dask cluster; results come back to the client, the only writer."""

    def __init__(self, workers: int, address: Any = None) -> None:
        try:
            import distributed
        except ImportError as exc:
            raise SweepError(
                "executor='dask' needs dask.distributed: pip install 'uqdrill[dask]'"
            ) from exc
        self._stack = ExitStack()
        if address is None:
            cluster = self._stack.enter_context(
                distributed.LocalCluster(
                    n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
                )
            )
            self.client = self._stack.enter_context(distributed.Client(cluster))
        elif isinstance(address, distributed.Client):
            self.client = address  # the caller's: not closed here
        else:
            self.client = self._stack.enter_context(distributed.Client(address))
        self._as_completed = distributed.as_completed

    def close(self) -> None:
        self._stack.close()

    def imap_unordered(
        self, fn: Callable[..., Sample | Failure], tasks: Sequence[Task]
    ) -> Generator[Sample | Failure, None, None]:
        futures = [self.client.submit(fn, *task, pure=False) for task in tasks]
        a1_of = {future.key: task[-1] for future, task in zip(futures, tasks, strict=True)}
        try:
            for future in self._as_completed(futures):
                try:
                    result = future.result()
                except Exception as exc:  # e.g. KilledWorker: record it against the sample
                    result = Failure(
                        a1=float(a1_of[future.key]),
                        error_type=type(exc).__name__,
                        message=str(exc) or repr(exc),
                        wall_time=float("nan"),
                    )
                future.release()
                yield result
        finally:
            pending = [f for f in futures if not f.done()]
            if pending and self.client.status == "running":
                self.client.cancel(pending)


def make_executor(
    kind: str, workers: int | None, n_tasks: int, dask_address: Any = None
) -> Executor:
    """The executor ``kind`` with ``workers`` workers (default: all cores), at most ``n_tasks``
    of them for the local pools."""
    if kind not in EXECUTORS:
        raise SweepError(f"unknown executor {kind!r}; choose one of {', '.join(EXECUTORS)}")
    if workers is not None and workers < 1:
        raise SweepError(f"workers must be at least 1, got {workers}")
    n = workers or default_workers()
    if kind == "serial":
        return SerialExecutor()
    if kind == "dask":
        return DaskExecutor(n, dask_address)
    return PoolExecutor(kind, max(1, min(n, n_tasks)))  # type: ignore[arg-type]


def iter_tasks(simulate: Any, params: Any, a1_values: Iterable[float]) -> list[Task]:
    """The ``(simulate, params, a1)`` task tuples of `uqdrill.sweep._sample.evaluate`."""
    return [(simulate, params, float(a1)) for a1 in a1_values]
