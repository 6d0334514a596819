"""One BLAS thread while pinprbm works: its matrices are small (tens to a hundred rows).

For matrices of that size a multi-threaded BLAS spends more time starting and syncing its
threads than computing, and on a busy machine far more: measured on this project's 2-core
machine with the other core loaded, an 80-piece beam solve took 24 ms with two BLAS threads
and 2.2 ms with one (benchmarks/beam.py). The command line, the trial pipeline, the tests and
the benchmarks run inside :func:`single_blas_thread`; a library user's own loop of solves can
too (entering it costs about 0.4 ms, so wrap loops, not single solves).
"""

from __future__ import annotations

from contextlib import contextmanager

from threadpoolctl import threadpool_limits


@contextmanager
def single_blas_thread():
    """Limit BLAS to one thread inside the block (restored afterwards)."""
    with threadpool_limits(limits=1, user_api="blas"):
        yield
