"""Running independent tasks on Dask distributed: an embedded ``LocalCluster`` or an existing cluster.

Used by falsification campaigns (:mod:`gpc_verify.search.campaign`) and by the parallel ledger
(:func:`gpc_verify.claims.ledger.run_obligations_parallel`). Every task is a pure function of its arguments (seeds are
arguments, never wall clock), so results do not depend on the number of workers, on which worker
ran what, or on the order in which results come back: results are returned in submission order.

Workers are processes with one thread each and ``OPENBLAS_NUM_THREADS=1`` (the matrices are
small; BLAS threads would only compete with the other workers for the cores).
"""

from __future__ import annotations

import contextlib
import logging
import os
import sys
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from gpc_verify.core.errors import SpecError

__all__ = ["WORKER_ENV", "available_cores", "dask_client", "default_workers", "map_tasks"]

WORKER_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
"""Environment of every worker process of an embedded cluster."""


def available_cores() -> int:
    """The number of CPU cores this process may run on (its affinity mask where the platform has one)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def default_workers(n_tasks: int) -> int:
    """Workers of a run of ``n_tasks`` independent tasks by default: the available cores, capped at
    the number of tasks (a worker without a task would only cost its start-up); at least 1."""
    return max(1, min(available_cores(), int(n_tasks)))


@contextlib.contextmanager
def dask_client(workers: int = 2, scheduler: str | None = None, *, one_task_at_a_time: bool = False) -> Iterator[Any]:
    """A ``distributed.Client``: connected to ``scheduler`` when given, else to an embedded
    ``LocalCluster`` of ``workers`` single-threaded worker processes (no dashboard).

    ``one_task_at_a_time``: the embedded scheduler hands a worker its next task only when it is
    free (worker saturation 1), so that long tasks submitted longest first are spread as a list
    schedule; by default a worker may hold a second task in reserve, which suits many short tasks.

    Raises
    ------
    SpecError
        ``workers < 1`` (field ``--workers``) or an unreachable scheduler (field ``--scheduler``).
    """
    from distributed import Client, LocalCluster

    if scheduler is None and (not isinstance(workers, int) or workers < 1):
        raise SpecError("--workers", f"must be an integer >= 1, got {workers!r}")
    for k, v in WORKER_ENV.items():
        os.environ.setdefault(k, v)
    if scheduler is not None:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError) as exc:
            raise SpecError("--scheduler", f"cannot connect to {scheduler!r}: {exc}") from None
        try:
            yield client
        finally:
            client.close()
        return
    import dask

    config = {"distributed.scheduler.worker-saturation": 1.0} if one_task_at_a_time else {}
    with dask.config.set(config):
        # no dashboard; the scheduler's own HTTP endpoint (health checks) on a free port, not 8787,
        # so that clusters started side by side (test workers, two commands) never contend for it
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                               scheduler_kwargs={"dashboard_address": ":0"},
                               silence_logs=logging.ERROR, env=dict(WORKER_ENV))
    client = Client(cluster)
    try:
        yield client
    finally:
        client.close()
        cluster.close()


def map_tasks(fn: Callable[..., Any], args: Sequence[tuple[Any, ...]], *, client: Any,
              label: str = "tasks", progress: bool | None = None,
              on_result: Callable[[int, Any], None] | None = None) -> list[Any]:
    """Run ``fn(*a)`` for every ``a`` in ``args`` on the cluster; results in the order of ``args``.

    Results stream back as they finish (``on_result(index, result)`` is called for each, and a
    rich progress bar on stderr advances when ``progress`` is true; by default only on a
    terminal). An exception in a task is re-raised here.
    """
    from distributed import as_completed

    futures = [client.submit(fn, *a, pure=False) for a in args]
    index = {f.key: i for i, f in enumerate(futures)}
    out: list[Any] = [None] * len(futures)
    show = sys.stderr.isatty() if progress is None else progress
    bar = _progress(label, len(futures), show)
    with bar as (advance):
        for fut in as_completed(futures):
            i = index[fut.key]
            out[i] = fut.result()
            if on_result is not None:
                on_result(i, out[i])
            advance()
    return out


@contextlib.contextmanager
def _progress(label: str, total: int, show: bool) -> Iterator[Callable[[], None]]:
    """A rich progress bar on stderr (a no-op when ``show`` is false)."""
    if not show:
        yield lambda: None
        return
    from rich.console import Console
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
    )

    with Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                  console=Console(stderr=True), transient=False) as prog:
        task = prog.add_task(label, total=total)
        yield lambda: prog.advance(task)
