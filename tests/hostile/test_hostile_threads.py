"""Threads: CasADi plans side by side leave the process's stdout alone; refusals stay exact.

Silencing CasADi with ``os.dup2`` on fd 1 left stdout on /dev/null in 6 of 10 runs of two
concurrent CasADi plans (one thread restored the other's saved /dev/null). The solvers are
now silenced by their own print options, so fd 1 is never touched.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest
from corpus import proto, start, within

import graspopt as go
from graspopt.errors import InvalidInput

CHILD = textwrap.dedent(
    """
    import os, sys, threading
    import graspopt as go
    hand = go.load_hand("prototype")
    grasp = go.initial_grasp(hand, go.Sphere(diameter=0.070))
    moves = [go.Displacement(translation=(0.0, 0.0, 0.002)), go.Displacement(translation=(0.002, 0.0, 0.0))]
    for _ in range({rounds}):
        plans = [None, None]
        def run(i):
            plans[i] = go.plan(hand, grasp, moves[i], "ecoflex-00-30", solver="casadi")
        threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
        for t in threads: t.start()
        for t in threads: t.join()
        assert all(p.ok for p in plans), [p.reason for p in plans]
    sys.stdout.write("python stdout alive\\n"); sys.stdout.flush()
    os.write(1, b"fd 1 alive\\n")
    """
)


def test_two_concurrent_casadi_plans_leave_stdout_and_fd1_working() -> None:
    """In a fresh process: nothing but the child's own two lines reaches its stdout."""
    out = within(
        60.0,
        lambda: subprocess.run(
            [sys.executable, "-c", CHILD.format(rounds=4)], capture_output=True, text=True, timeout=60, check=False
        ),
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout == "python stdout alive\nfd 1 alive\n"  # no solver banner, no lost line


@pytest.mark.parametrize("solver", ["ipopt", "sqp"])
def test_building_and_solving_in_threads_never_redirects_fd1(solver: str) -> None:
    """In this process: fd 1 is the same file before, during and after (never /dev/null)."""
    from graspopt.solvers.nlp import StepProblem

    before = os.fstat(1)
    null = os.stat(os.devnull)
    seen = []
    stop = threading.Event()

    def watch() -> None:
        while not stop.is_set():
            st = os.fstat(1)
            seen.append((st.st_dev, st.st_ino))

    watcher = threading.Thread(target=watch)
    watcher.start()
    contact = go.resolve_contact("ecoflex-00-30")
    try:
        with ThreadPoolExecutor(2) as pool:
            problems = list(pool.map(lambda _: StepProblem(proto(), start(), contact, solver=solver), range(2)))
            g = start()
            results = list(pool.map(lambda p: p.solve(dict(g.contacts), g.com, g.q), problems))
    finally:
        stop.set()
        watcher.join()
    assert all(r.success for r in results)
    after = os.fstat(1)
    assert (after.st_dev, after.st_ino) == (before.st_dev, before.st_ino)
    assert (null.st_dev, null.st_ino) not in set(seen)


BAD_CALLS = [
    (lambda: go.plan("prototype", start(), go.Displacement(), "ecoflex-00-30"), "hand"),
    (lambda: go.closed_form(proto(), ["A"], start().contacts["A"], 0.3), "finger"),
    (lambda: go.equilibrium(proto(), "q", "ecoflex-00-30"), "q"),
    (lambda: go.Sphere(diameter=70), "diameter"),
    (lambda: go.plan(proto(), start(), go.Displacement(), "ecoflex-00-30", steps=10**9), "steps"),
    (lambda: go.beta(proto(), "A", start().q, start().contacts["A"]), "com"),
]


@pytest.mark.parametrize("seed", range(24))
def test_refusals_from_many_threads_name_their_own_argument(seed: int) -> None:
    """16 threads, each refusing a shuffled bad call: each gets its own message, none crosses."""
    rng = np.random.default_rng(seed)
    picks = rng.integers(0, len(BAD_CALLS), 16)
    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)
    try:

        def attempt(k: int) -> str:
            call, _ = BAD_CALLS[k]
            try:
                call()
            except InvalidInput as exc:
                return str(exc)
            return "accepted"

        with ThreadPoolExecutor(8) as pool:
            messages = within(30.0, lambda: list(pool.map(attempt, picks)))
    finally:
        sys.setswitchinterval(old)
    for k, message in zip(picks, messages, strict=True):
        assert message.startswith(BAD_CALLS[k][1] + ":"), message
