"""Independent jobs in forked worker processes: kernels are derived and rendered in parallel.

``parallel_map(fn, items)`` returns ``[fn(x) for x in items]`` in the items' order, whatever order
the workers finish in, so what is built from the results stays deterministic. Workers are forked
(they inherit the imported modules, the registered kinds and the parent's memo of derived kernels),
so ``fn`` may be any callable; only the items' indices and the results cross process boundaries.
Without ``fork`` (Windows, macOS spawn-only setups), inside a worker, with one job or one usable
core, the map runs in this process. ``$KINEGEN_JOBS`` caps the number of workers.
"""
from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

_JOB: tuple[Callable, Sequence] | None = None  # what forked workers run (inherited, never pickled)
_IN_WORKER = False


def usable_cores() -> int:
    """Worker processes to use: ``$KINEGEN_JOBS`` if set (≥ 1), else the cores this process may run on."""
    env = os.environ.get("KINEGEN_JOBS", "").strip()
    if env:
        try:
            return max(1, int(env))
        except ValueError:
            pass
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def _mark_worker() -> None:
    global _IN_WORKER
    _IN_WORKER = True


def _run(index: int):
    fn, items = _JOB
    return fn(items[index])


def parallel_map(fn: Callable, items: Sequence, jobs: int | None = None) -> list:
    """``[fn(x) for x in items]``, computed by up to ``jobs`` forked workers (default: usable cores).

    A worker that dies (killed, out of memory) makes the remaining items run here."""
    global _JOB
    items = list(items)
    jobs = usable_cores() if jobs is None else jobs
    if jobs <= 1 or len(items) <= 1 or _IN_WORKER or "fork" not in multiprocessing.get_all_start_methods():
        return [fn(x) for x in items]
    _JOB = (fn, items)
    try:
        with ProcessPoolExecutor(max_workers=min(jobs, len(items)), mp_context=multiprocessing.get_context("fork"),
                                 initializer=_mark_worker) as pool:
            return list(pool.map(_run, range(len(items))))
    except BrokenProcessPool:
        return [fn(x) for x in items]
    finally:
        _JOB = None
