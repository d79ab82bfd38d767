"""graspopt.model.workers: chunks over the calling thread and the pool, in a process and after a fork."""

from __future__ import annotations

import subprocess
import sys
import threading
import time

import pytest

from graspopt.model import workers


def test_run_returns_the_chunks_results_in_order_and_raises_their_error() -> None:
    assert workers.run(lambda c: c * c, list(range(50)), threads=2) == [c * c for c in range(50)]
    assert workers.run(lambda c: c, []) == []

    def bad(c: int) -> int:
        if c == 7:
            raise ValueError("chunk 7")
        return c

    with pytest.raises(ValueError, match="chunk 7"):
        workers.run(bad, list(range(20)), threads=2)


def test_several_callers_at_once_each_get_their_own_results() -> None:
    results: dict[int, list[int]] = {}

    def caller(i: int) -> None:
        results[i] = workers.run(lambda c: (time.sleep(0.001), c + 1000 * i)[1], list(range(30)), threads=2)

    threads = [threading.Thread(target=caller, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(60)
    assert results == {i: [c + 1000 * i for c in range(30)] for i in range(4)}


@pytest.mark.skipif(workers.WORKERS < 2 or not hasattr(__import__("os"), "fork"), reason="needs 2 CPUs and fork")
def test_a_forked_child_makes_its_own_pool() -> None:
    """The parent's pool threads do not exist in a child: the child's chunks run on a pool of its
    own (before: every chunk on the calling thread, each batch's cancelled helpers queued forever)."""
    script = """
import os, sys, threading, time
from graspopt.model import workers
def work(c):
    time.sleep(0.01)
    return threading.current_thread().name
workers.run(work, list(range(8)))  # the parent's pool exists from here on
parent_pool = workers.pool()
pid = os.fork()
if pid == 0:
    names = workers.run(work, list(range(40)))
    ok = workers.pool() is not parent_pool and any(n.startswith("graspopt-kernels") for n in names)
    ok = ok and workers.pool()._work_queue.qsize() == 0
    os._exit(0 if ok else 3)
_, status = os.waitpid(pid, 0)
sys.exit(os.waitstatus_to_exitcode(status))
"""
    done = subprocess.run([sys.executable, "-c", script], timeout=120, capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr


@pytest.mark.skipif(not hasattr(__import__("os"), "fork"), reason="needs fork")
def test_a_child_forked_while_a_kernel_compiles_compiles_its_own() -> None:
    """graspopt.model.jit's lock, held by a thread for a compile when another forks, is copied held:
    the child's first kernel call waited for it forever (killed by its alarm); now it compiles."""
    script = """
import os, signal, sys, threading, time
from graspopt.model import jit
def twice(x):
    return 2.0 * x
def signature():
    from numba import types as t
    return t.float64(t.float64)
kernel = jit.Kernel(twice, signature)
inside, original = threading.Event(), jit.Kernel._compile
def slow(self):
    inside.set()
    time.sleep(1.0)  # a cold compile takes seconds, under the lock
    return original(self)
jit.Kernel._compile = slow
t = threading.Thread(target=kernel, args=(1.0,))
t.start()
inside.wait()
pid = os.fork()
if pid == 0:
    signal.alarm(20)
    os._exit(0 if kernel(3.0) == 6.0 else 3)
t.join()
_, status = os.waitpid(pid, 0)
sys.exit(os.waitstatus_to_exitcode(status))
"""
    done = subprocess.run([sys.executable, "-c", script], timeout=120, capture_output=True, text=True, check=False)
    assert done.returncode == 0, (done.returncode, done.stderr)
