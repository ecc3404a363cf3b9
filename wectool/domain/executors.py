"""Where independent work items run: serially, in a local process pool, or on Dask.

``run_points(fn, points, executor=...)`` evaluates ``fn(point)`` for each point and calls
``on_result(index, result)`` as each finishes (so a caller can store results as they come).
``fn`` and the points must be picklable (module-level functions, plain data). The same
function on the same point gives the same result on every executor: workers run one thread
each, and results are delivered by index, not by completion order.

Executors:
    "serial"    in this process, in order;
    "process"   a local process pool (default; ``workers`` defaults to the CPU count);
    "dask"      Dask distributed: ``scheduler`` is an address ("tcp://host:8786") of a
                running cluster, "local" for a LocalCluster of worker processes on this
                machine, or "inprocess" for a threaded in-process LocalCluster (tests).
"""

from __future__ import annotations

import os
from typing import Callable, Iterable

from wectool.domain.errors import SceneError

EXECUTORS = ("serial", "process", "dask")


def run_points(fn: Callable, points: Iterable, executor: str = "process", workers: int | None = None,
               scheduler: str | None = None, on_result: Callable | None = None, progress: bool = True,
               description: str = "points") -> list:
    """Evaluate ``fn`` on every point; return the results in input order."""
    points = list(points)
    if executor not in EXECUTORS:
        raise SceneError("executor", f"{executor!r} is not allowed; one of {', '.join(EXECUTORS)}")
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise SceneError("workers", f"{workers!r}; must be a positive integer")
    results = [None] * len(points)

    def deliver(i, r):
        results[i] = r
        if on_result is not None:
            on_result(i, r)
        bar.update(1)

    from tqdm import tqdm

    with tqdm(total=len(points), desc=description, disable=not progress or not points, leave=False) as bar:
        if not points:
            return results
        if executor == "serial" or (executor == "process" and (workers == 1 or len(points) == 1)):
            for i, p in enumerate(points):
                deliver(i, fn(p))
        elif executor == "process":
            _run_process_pool(fn, points, workers, deliver)
        else:
            _run_dask(fn, points, workers, scheduler, deliver)
    return results


def _run_process_pool(fn, points, workers, deliver):
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor, as_completed

    n = min(workers or os.cpu_count() or 1, len(points))
    with ProcessPoolExecutor(max_workers=n, mp_context=mp.get_context("spawn"), initializer=_single_thread) as pool:
        futures = {pool.submit(fn, p): i for i, p in enumerate(points)}
        try:
            for fut in as_completed(futures):
                deliver(futures[fut], fut.result())
        except BaseException:
            for fut in futures:
                fut.cancel()
            raise


def _run_dask(fn, points, workers, scheduler, deliver):
    try:
        from dask.distributed import Client, LocalCluster, as_completed
    except ImportError:
        raise SceneError("executor", "'dask' needs the dask extra: pip install -e \".[dask]\"") from None
    if scheduler in (None, "local", "inprocess"):
        cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                               processes=scheduler != "inprocess", dashboard_address=None)
        client = Client(cluster)
    else:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError) as exc:
            raise SceneError("scheduler", f"cannot reach the Dask scheduler at {scheduler!r} ({exc})") from None
        cluster = None
    try:
        futures = client.map(fn, points, pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        for fut in as_completed(futures):
            deliver(index[fut.key], fut.result())
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _single_thread():
    """Worker initialiser: one BLAS/numba thread per worker, so results match serial runs."""
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
        os.environ.setdefault(var, "1")
