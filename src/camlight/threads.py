"""The process's thread pools: OpenCV's and BLAS's, run one thread per call where that is
cheaper or where results must not depend on them.

OpenCV splits a call over its own thread pool and OpenBLAS a matrix product over its threads.
For small calls made often (`camlight live`: a few dozen remaps and products over ~8000 sample
points every 33 ms) waking a pool's threads, and OpenBLAS's spin while they wait for more work,
cost more CPU time than they save. And a product split over threads sums in another order on
some CPUs, so the last bits of a result can depend on the thread count: `camlight dataset`
promises the same shard byte for byte from one process or from `camlight batch`'s
single-threaded workers. `camlight live` (its loop), `camlight serve` (its hub's thread) and
the dataset task run their work inside `one_thread_per_call`.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator

import cv2
from threadpoolctl import threadpool_limits

__all__ = ["one_thread_per_call"]


@contextlib.contextmanager
def one_thread_per_call() -> Iterator[None]:
    """Run OpenCV and BLAS calls on the calling thread while the block runs (also usable as a
    decorator: ``@one_thread_per_call()``).

    Both settings are process-wide and are put back when the block ends. Enter it once, on the
    thread that runs the work: BLAS limits belong to the thread that set them (threadpoolctl's
    rule; another thread's limits are ignored while that one holds them), and blocks that
    overlap on several threads are not supported (the first to end puts back the settings while
    the others still run).

    Yields
    ------
    None : the block runs with OpenCV and BLAS on one thread each.

    Examples
    --------
    >>> import cv2
    >>> from camlight.threads import one_thread_per_call
    >>> with one_thread_per_call():
    ...     cv2.getNumThreads()
    1
    """
    cv_threads = cv2.getNumThreads()
    cv2.setNumThreads(1)
    try:
        with threadpool_limits(limits=1, user_api="blas"):
            yield
    finally:
        cv2.setNumThreads(cv_threads)
