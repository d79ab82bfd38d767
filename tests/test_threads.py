"""Public functions on one Hand from many threads at once (issue 14 §1, "Threads").

Each thread calls the hand's kinematics, the contact frames, β, the equilibrium and the closed
form on its own seeded configurations and compares every answer with the one computed before,
in one thread. A switch interval of 1 µs makes the interpreter hand the GIL over between almost
every pair of bytecodes, so a shared ``pinocchio.Data`` would be overwritten between a
forward-kinematics pass and the read of its result (before the fix: contact points up to 129 mm
wrong, about 1 call in 1,000 to 8,000).
"""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

import graspopt as go
from graspopt.contact.fingertips import contact_frames

from helpers import run_threads

N_THREADS = 8
CALLS = 40  # per thread, each a handful of public functions


def _answers(hand: go.Hand, q: np.ndarray, com: np.ndarray, contact: go.SoftContact) -> list:
    frames = contact_frames(hand, q)
    eq = go.equilibrium(hand, q, contact)
    points = hand.contact_points(q)
    out = [points[f.name] for f in hand.fingers]
    for f in hand.fingers:
        out += [
            hand.pad_normal(f, q),
            hand.distal_direction(f, q),
            hand.contact_jacobian(f, q),
            hand.frame_placement(f.contact_frame, q).translation,
            go.beta(hand, f, q, com),
            frames[f.name].point,
            frames[f.name].normal,
        ]
        if hand.is_paper_structured(f):
            omega = hand.distal_angle(f, q)
            sol = go.closed_form(hand, f, points[f.name], omega, q_near=q).solution
            out += [omega, np.asarray(hand.finger_axes(f, q)), sol.q]
    out += [bool(eq.holds), float(eq.margin)]
    return out


@pytest.mark.parametrize("source", ["prototype", "allegro-right"])
def test_public_functions_agree_from_many_threads(source: str) -> None:
    hand = go.load_hand(source)
    contact = go.resolve_contact("ecoflex-00-30")
    rng = np.random.default_rng(14)
    qs = rng.uniform(hand.lower, hand.upper, size=(N_THREADS, CALLS, hand.nq))
    com = np.array([0.0, 0.0, 0.1])
    expected = [[_answers(hand, q, com, contact) for q in row] for row in qs]
    wrong: list[str] = []
    errors: list[BaseException] = []
    start = threading.Barrier(N_THREADS)

    def work(t: int) -> None:
        try:
            start.wait()
            for k, q in enumerate(qs[t]):
                got = _answers(hand, q, com, contact)
                for i, (a, b) in enumerate(zip(got, expected[t][k], strict=True)):
                    if not np.array_equal(a, b):
                        wrong.append(f"thread {t}, call {k}, answer {i}: {a} != {b}")
        except BaseException as exc:  # noqa: BLE001 - reported below
            errors.append(exc)

    run_threads(work, N_THREADS)
    assert not errors, errors[0]
    assert not wrong, f"{len(wrong)} answers differ, first: {wrong[0]}"


def test_the_test_can_fail_with_one_shared_data(monkeypatch: pytest.MonkeyPatch) -> None:
    """With the hand's per-thread Data replaced by one shared Data, the threads do disagree.

    Runs until the first wrong answer or for at most 5 s (typically well under a second).
    """
    hand = go.load_hand("prototype")
    shared = hand.model.createData()
    monkeypatch.setattr(hand, "data", lambda: shared)
    rng = np.random.default_rng(15)
    qs = rng.uniform(hand.lower, hand.upper, size=(4, 200, hand.nq))
    expected = [[hand.pad_normal("A", q) for q in row] for row in qs]
    wrong = threading.Event()
    deadline = time.monotonic() + 5.0

    def work(t: int) -> None:
        while not wrong.is_set() and time.monotonic() < deadline:
            for k, q in enumerate(qs[t]):
                if not np.array_equal(hand.pad_normal("A", q), expected[t][k]):
                    wrong.set()
                    return

    run_threads(work, 4)
    assert wrong.is_set(), "a shared Data gave no wrong answer in 5 s: the threaded test above could not fail"


def test_closed_form_plans_from_many_threads_equal_the_serial_plan() -> None:
    """Before the fix a plan could report a false ``equilibrium-lost`` with another thread running."""
    hand = go.load_hand("prototype")
    grasp = go.initial_grasp(hand, go.Sphere())
    motion = go.Displacement(translation=(0.0, 0.0, 0.004), rotation_vector=(0.0, 0.05, 0.0))
    ref = go.plan(hand, grasp, motion, "ecoflex-00-30", solver="closed-form")
    assert ref.ok
    wrong: list[str] = []

    def work(t: int) -> None:
        for _ in range(8):
            p = go.plan(hand, grasp, motion, "ecoflex-00-30", solver="closed-form")
            same = p.status == ref.status and all(
                np.array_equal(a.q, b.q) and float(a.equilibrium.margin) == float(b.equilibrium.margin)
                for a, b in zip(p.steps, ref.steps, strict=True)
            )
            if not same:
                wrong.append(f"thread {t}: {p.status} {p.reason}")

    run_threads(work, 4)
    assert not wrong, wrong
