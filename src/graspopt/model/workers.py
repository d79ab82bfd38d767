"""Worker threads for the compiled batch kernels: chunks of a batch run at once on the usable CPUs.

The kernels of :mod:`graspopt.model.jit` are ``nogil`` and write only into the arrays their
caller passes, so disjoint chunks of one batch run in parallel threads. :func:`run` spreads a
list of chunks over the calling thread and the workers of one pool, made on first use
(:func:`pool`) and kept for the next batches. Nothing else is process-wide: no environment
variable, no thread count set anywhere; several threads may call :func:`run` at once (each
call drains its own chunks, the pool's workers help whichever call they take). A child process
forked after the pool exists makes a pool of its own on its first batch.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import TypeVar

__all__ = ["CHUNK", "WORKERS", "pool", "run", "spans", "usable_cpus"]

T = TypeVar("T")
C = TypeVar("C")


def usable_cpus() -> int:
    """Logical CPUs this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        return os.cpu_count() or 1


#: Threads a batch runs on (the caller and WORKERS - 1 workers): one per usable CPU, at most 8.
#: The batch equilibrium kernel is scalar, compute-bound code (libm's sin and cos, divisions):
#: two threads on the 2-vCPU development machine ran it in 0.51 of one thread's time, quiet.
WORKERS = max(1, min(8, usable_cpus()))
_POOL: ThreadPoolExecutor | None = None
_LOCK = threading.Lock()


def _forget_in_child() -> None:
    """After a fork, in the child: forget the parent's pool (no threads here, its lock maybe copied held)."""
    global _POOL, _LOCK
    _POOL, _LOCK = None, threading.Lock()


if hasattr(os, "register_at_fork"):  # POSIX; as concurrent.futures and threading do for their own state
    os.register_at_fork(after_in_child=_forget_in_child)


#: Rows per chunk of a batch kernel: 2048 (about 1 ms of the two-finger equilibrium's kernel;
#: threads take chunks in turn, so they finish within a chunk of each other).
CHUNK = 2048


def spans(m: int, per: int) -> list[tuple[int, int]]:
    """``(start, stop)`` of the chunks of ``per`` rows of a batch of ``m`` (the last one shorter)."""
    return [(s, min(m, s + per)) for s in range(0, m, per)]


def pool() -> ThreadPoolExecutor:
    """The kernels' worker threads (WORKERS - 1 of them), started on first use and kept."""
    global _POOL
    with _LOCK:
        if _POOL is None:
            _POOL = ThreadPoolExecutor(max(1, WORKERS - 1), thread_name_prefix="graspopt-kernels")
        return _POOL


def run(work: Callable[[C], T], chunks: Sequence[C], threads: int | None = None) -> list[T]:
    """``[work(c) for c in chunks]``, the chunks spread over up to ``threads`` threads (default WORKERS).

    The calling thread takes chunks too, in order from a shared counter with the workers, so
    no chunk waits behind another while a thread is idle. ``work`` must be safe to run in
    several threads at once on different chunks (a nogil kernel writing disjoint rows).
    Results are in the order of ``chunks``; an exception of ``work`` is raised here.
    """
    n = len(chunks)
    threads = WORKERS if threads is None else max(1, threads)
    if n <= 1 or threads == 1:
        return [work(c) for c in chunks]
    out: list = [None] * n
    lock = threading.Lock()
    nxt = [0]

    def drain() -> None:
        while True:
            with lock:
                i = nxt[0]
                nxt[0] = i + 1
            if i >= n:
                return
            out[i] = work(chunks[i])

    helpers = [pool().submit(drain) for _ in range(min(threads, n) - 1)]
    try:
        drain()
    finally:
        for f in helpers:  # one not started yet (the pool busy with another call's chunks) is not waited for
            if not f.cancel():
                f.result()
    return out
