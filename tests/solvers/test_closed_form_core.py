"""graspopt.solvers.closed_form_core: the compiled kernels against the same Python run in CPython, bit for bit.

The kernels are plain Python compiled by numba; run in CPython the same functions are the
reference (``math.sin``, ``atan2``, ``sqrt`` are libm's in both). Inputs: seeded random
configurations of the prototype and the Allegro index, their contact points (Pinocchio FK) and
distal angles, and the edge cases: joints at a limit, straight fingers, targets on the workspace
boundary (stretched) and outside it, on the yaw axis, q_near far outside the limits, ω beyond
±π, non-finite values, respect_limits False. The public ``closed_form`` / ``closed_form_batch``
are compared with the interpreted core too. Correctness against the model itself is
``tests/solvers/test_closed_form.py`` (Pinocchio FK round trips, workspace annulus).
"""

from __future__ import annotations

import math
import re
from functools import cache

import numpy as np
import pinocchio as pin
import pytest

from graspopt.checks import reduce_angle
from graspopt.errors import GraspoptError
from graspopt.model.hand import Hand, load_hand
from graspopt.solvers import closed_form_core as core
from graspopt.solvers.closed_form import BRANCHES, ClosedFormResult, _solver, closed_form, closed_form_batch

CASES = [("prototype", "A"), ("allegro-right", "index")]


@cache
def hand_of(source: str) -> Hand:
    return load_hand(source)


def bits(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64).view(np.int64)


def test_remainder_2pi_is_math_remainder_bit_for_bit() -> None:
    import numba

    rng = np.random.default_rng(0)
    two_pi = 2.0 * math.pi
    x = np.concatenate(
        [
            rng.uniform(-30.0, 30.0, 20000),
            rng.normal(size=500) * 1e9,
            np.arange(-16, 17) * math.pi,  # the half-way points and the multiples of 2π
            np.arange(-16, 17) * two_pi,
            [0.0, -0.0, 5e-324, -5e-324, 4.0 * math.pi, 3.0 * math.pi, 1e300, -1e300],
        ]
    )
    x = np.concatenate([x, np.nextafter(x, np.inf), np.nextafter(x, -np.inf)])
    ref = np.array([math.remainder(v, two_pi) for v in x.tolist()])
    interpreted = np.array([core.remainder_2pi(v) for v in x.tolist()])
    compiled = numba.njit(core.remainder_2pi)
    got = np.array([compiled(v) for v in x.tolist()])
    assert np.array_equal(bits(interpreted), bits(ref))
    assert np.array_equal(bits(got), bits(ref))


def _fk(hand: Hand, frame: int, finger: object, q: np.ndarray) -> tuple[np.ndarray, float]:
    data = hand.model.createData()
    pin.framesForwardKinematics(hand.model, data, q)
    return data.oMf[frame].translation.copy(), hand.distal_angle(finger, q)


def targets(hand: Hand, name: str, n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Configurations (n, nq), contact points (n, 3) and ω (n,): random ones and the edge cases, in turn."""
    rng = np.random.default_rng(seed)
    f = hand.finger(name)
    idx = list(f.q_indices)
    lo, hi = hand.lower, hand.upper
    qs = rng.uniform(lo, hi, size=(n, hand.nq))
    points, omegas = np.empty((n, 3)), np.empty(n)
    for i in range(n):
        kind = i % 9
        if kind == 1:  # a joint at a limit
            j = idx[i // 9 % 4]
            qs[i, j] = lo[j] if i % 2 else hi[j]
        elif kind == 2:  # straight: the workspace's outer boundary
            qs[i, idx[2]] = float(np.clip(0.0, lo[idx[2]], hi[idx[2]]))
        elif kind == 3:  # θ1 beyond its limit: every branch outside (respect_limits)
            qs[i, idx[0]] = hi[idx[0]] + 0.4
        points[i], omegas[i] = _fk(hand, f.contact_frame_id, f, qs[i])
        if kind == 4:  # outside the workspace
            points[i] += rng.normal(size=3) * 0.05
        elif kind == 5:  # just inside / outside the straight finger's reach
            points[i] *= 1.0 + (-1e-9, -1e-13, 0.0, 1e-13, 1e-9)[i // 9 % 5]
        elif kind == 6:  # ω beyond ±π (closed_form reduces it)
            omegas[i] += 2.0 * math.pi * (1 if i % 2 else -1)
        elif kind == 7:  # q_near far outside the limits
            qs[i, idx] += 7.0 if i % 2 else -7.0
        elif kind == 8:  # on the yaw axis of the finger (θ1 is then the centre's)
            s = _solver(hand, f)
            e_z = np.array(s.axes_f[2])
            points[i] = np.array(s.base_f) + e_z * rng.uniform(0.0, 0.2)
    return qs, points, omegas


def _centre(s: object, q: np.ndarray | None) -> tuple[float, ...]:
    if q is None:
        return tuple(s.middle_f)
    return core.centre_at(s.k, *q[s.q_idx].tolist())


@pytest.mark.parametrize(("source", "name"), CASES)
def test_compiled_solve_is_the_interpreted_one(source: str, name: str) -> None:
    hand = hand_of(source)
    s = _solver(hand, name)
    qs, points, omegas = targets(hand, name, 360, seed=1)
    solve = core.SOLVE.get()
    seen = set()
    for i in range(len(qs)):
        om = math.remainder(float(omegas[i]), 2.0 * math.pi)
        for q_near in (qs[i], None):
            c = _centre(s, q_near)
            for respect in (True, False):
                want, got = np.zeros(core.OUT), np.zeros(core.OUT)
                args = (s.k, *points[i].tolist(), om, *c, respect)
                status = core.solve_at(*args, want, 0)
                assert solve(*args, got, 0) == status
                seen.add(status)
                assert np.array_equal(bits(got), bits(want)), (i, status)
    assert seen == {core.SOLVED, core.UNREACHABLE, core.OUTSIDE_LIMITS}


@pytest.mark.parametrize(("source", "name"), CASES)
def test_compiled_single_is_the_interpreted_one(source: str, name: str) -> None:
    hand = hand_of(source)
    s = _solver(hand, name)
    qs, points, omegas = targets(hand, name, 180, seed=2)
    one = core.ONE.get()
    bad_q = qs[0].copy()
    bad_q[-1] = np.nan  # a non-finite value outside the finger's columns is refused too
    cases = [(points[i], math.remainder(float(omegas[i]), 2.0 * math.pi), qs[i]) for i in range(len(qs))]
    cases += [(points[i], float(omegas[i]), core.np.empty(0)) for i in range(0, len(qs), 5)]
    cases += [
        (np.array([np.nan, 0.0, 0.1]), 0.3, qs[0]),
        (np.array([0.0, 2e6, 0.1]), 0.3, qs[0]),
        (points[0], math.inf, qs[0]),
        (points[0], 4.0, qs[0]),  # not reduced
        (points[0], 0.3, bad_q),
    ]
    statuses = set()
    for p, om, q_near in cases:
        for respect in (True, False):
            want, got = np.zeros(core.OUT), np.zeros(core.OUT)
            status = core.one_at(s.k, s.tape, p, om, q_near, respect, want)
            assert one(s.k, s.tape, p, om, q_near, respect, got) == status
            statuses.add(status)
            assert np.array_equal(bits(got), bits(want))
    assert statuses == {core.SOLVED, core.UNREACHABLE, core.OUTSIDE_LIMITS, core.INVALID}


def _many(fn: object, s: object, p: np.ndarray, w: np.ndarray, q_near: np.ndarray, respect: bool) -> tuple:
    n = len(w)
    outs = (
        np.zeros((n, 4)),
        np.zeros(n, dtype=np.intp),
        np.zeros(n, dtype=bool),
        np.zeros(n, dtype=bool),
        np.zeros(n),
        np.zeros((n, 4, 4)),
        np.zeros((n, 4), dtype=bool),
        np.zeros((n, 4), dtype=bool),
        np.zeros(n),
    )
    ret = fn(s.k, s.tape, p, w, q_near, respect, *outs)
    return tuple(ret), outs


@pytest.mark.parametrize(("source", "name"), CASES)
def test_compiled_batch_is_the_interpreted_one(source: str, name: str) -> None:
    hand = hand_of(source)
    s = _solver(hand, name)
    qs, points, omegas = targets(hand, name, 90, seed=3)
    w = np.array([math.remainder(v, 2.0 * math.pi) for v in omegas.tolist()])
    many = core.MANY.get()
    for q_near in (qs, qs[3:4], np.empty((0, hand.nq))):
        for respect in (True, False):
            (bad, worst), want = _many(core.many_at, s, points, w, q_near, respect)
            got_ret, got = _many(many, s, points, w, q_near, respect)
            assert got_ret == (bad, worst) and bad == 0
            for a, b in zip(got, want, strict=True):
                assert np.array_equal(
                    a.view(np.int64) if a.dtype == np.float64 else a, b.view(np.int64) if b.dtype == np.float64 else b
                )
            assert worst == int(np.argmax(want[-1]))
    for spoil in ("point", "omega", "q_near"):
        p, ww, qn = points.copy(), w.copy(), qs.copy()
        {"point": p, "omega": ww, "q_near": qn}[spoil].flat[40] = np.nan
        assert _many(core.many_at, s, p, ww, qn, True)[0] == _many(many, s, p, ww, qn, True)[0] == (1, 0)


@pytest.mark.parametrize(("source", "name"), CASES)
def test_closed_form_and_its_batch_are_the_interpreted_core(source: str, name: str) -> None:
    """The public calls return what the interpreted core computes, bit for bit (and raise where it fails)."""
    hand = hand_of(source)
    s = _solver(hand, name)
    qs, points, omegas = targets(hand, name, 120, seed=4)
    batch = closed_form_batch(hand, name, points, omegas, q_near=qs, branches=True)
    for i in range(len(qs)):
        om = reduce_angle(float(omegas[i]))  # as closed_form reduces it
        want = np.zeros(core.OUT)
        status = core.one_at(s.k, s.tape, points[i], om, qs[i], True, want)
        assert batch.reachable[i] == (status != core.UNREACHABLE)
        if status != core.UNREACHABLE:
            assert batch.q[i].tolist() == want[core.Q : core.Q + 4].tolist()
            assert batch.branch[i] == int(want[core.BRANCH])
            assert batch.branch_valid[i].tolist() == [
                bool(want[core.REACH + b] and want[core.INSIDE + b]) for b in range(4)
            ]
        try:
            res = closed_form(hand, name, points[i], omegas[i], q_near=qs[i])
        except Exception:  # noqa: BLE001 - compared with the core's status
            assert status != core.SOLVED
            continue
        assert status == core.SOLVED
        assert res.solution.q.tolist() == want[core.Q : core.Q + 4].tolist()
        assert (res.solution.reach, res.solution.elbow) == BRANCHES[int(want[core.BRANCH])]
        assert res.residual == want[core.RESIDUAL] == batch.residual[i]
        assert res.point.tolist() == points[i].tolist() and res.omega == om
        labels = [BRANCHES[b] for b in range(4) if want[core.REACH + b]]
        assert [(b.reach, b.elbow) for b in res.branches] == labels
        assert any(b is res.solution for b in res.branches)
        assert all(type(b.within_limits) is bool for b in res.branches)


def test_the_lazy_result_reads_pickles_and_copies_as_a_closed_form_result() -> None:
    import copy
    import dataclasses
    import pickle

    hand = hand_of("prototype")
    qs, points, omegas = targets(hand, "B", 1, seed=6)
    fresh = [closed_form(hand, "B", points[0], omegas[0], q_near=qs[0]) for _ in range(5)]
    a, b, c, d, e = fresh
    ref = (a.point.tolist(), a.omega, a.solution.q.tolist(), [x.q.tolist() for x in a.branches], a.residual)
    _ = e.branches  # branches read first: the solution is then one of them
    assert any(x is e.solution for x in e.branches) and any(x is a.solution for x in a.branches)
    assert repr(b) == repr(a) and repr(b).startswith("ClosedFormResult(point=array(")
    for other in (pickle.loads(pickle.dumps(b)), copy.deepcopy(c), copy.copy(d)):
        assert type(other) is ClosedFormResult
        got = (other.point.tolist(), other.omega, other.solution.q.tolist(), [x.q.tolist() for x in other.branches])
        assert (*got, other.residual) == ref
    assert dataclasses.asdict(a)["solution"]["reach"] == a.solution.reach
    assert dataclasses.replace(a, residual=1.0).residual == 1.0
    assert not hasattr(a, "nothing") and [f.name for f in dataclasses.fields(a)][:4] == [
        "point",
        "omega",
        "solution",
        "branches",
    ]
    with pytest.raises(dataclasses.FrozenInstanceError):
        a.omega = 0.0  # type: ignore[misc]


def test_the_solver_lookup_forgets_a_freed_hand_and_takes_a_truthy_flag() -> None:
    import gc

    from graspopt.solvers import closed_form as cf

    hand = load_hand("prototype")
    qs, points, omegas = targets(hand, "A", 1, seed=7)
    res = closed_form(hand, "A", points[0], omegas[0], q_near=qs[0], respect_limits=1)  # any truthy value, as before
    assert res.solution.q.tolist() == closed_form(hand, "A", points[0], omegas[0], q_near=qs[0]).solution.q.tolist()
    assert closed_form_batch(hand, "A", points, omegas, respect_limits=0).reachable.shape == (1,)
    key = (id(hand), "A")
    assert cf._BY_ID[key][1] is _solver(hand, "A")
    del hand, res
    gc.collect()
    assert key not in cf._BY_ID


def test_the_last_solver_by_name_leaves_with_its_hand() -> None:
    import gc

    from graspopt.solvers import closed_form as cf

    hand = load_hand("prototype")
    qs, points, omegas = targets(hand, "B", 1, seed=13)
    closed_form(hand, "B", points[0], omegas[0], q_near=qs[0])
    assert cf._LAST[0]() is hand and cf._LAST[1] == "B" and cf._LAST[2] is _solver(hand, "B")
    del hand
    gc.collect()
    assert cf._LAST is cf._NO_LAST


@pytest.mark.parametrize(("source", "name"), CASES)
def test_compiled_single_code_is_the_interpreted_one(source: str, name: str) -> None:
    """core.SINGLE (what closed_form runs) = single_at in CPython: one_at's output, its answer encoded in the code."""
    hand = hand_of(source)
    s = _solver(hand, name)
    qs, points, omegas = targets(hand, name, 90, seed=9)
    single = core.SINGLE.get()
    codes = set()
    for i in range(len(qs)):
        om = reduce_angle(float(omegas[i]))
        for q_near, respect in ((qs[i], True), (core.np.empty(0), False)):
            want, got = np.zeros(core.OUT), np.zeros(core.OUT)
            code = core.single_at(s.k, s.tape, points[i], om, q_near, respect, want)
            assert single(s.k, s.tape, points[i], om, q_near, respect, got) == code
            assert np.array_equal(bits(got), bits(want))
            status = core.one_at(s.k, s.tape, points[i], om, q_near, respect, np.zeros(core.OUT))
            if code >= core.ACCEPTED:
                b = int(want[core.BRANCH])
                assert status == core.SOLVED and want[core.RESIDUAL] <= 1e-9
                assert code == core.ACCEPTED + 2 * b + (want[core.INSIDE + b] != 0.0)
            else:
                assert code == status != core.SOLVED
            codes.add(code)
            # the dispatcher's path (a list and a float: the full checks) gives the same result
            q_or_none = q_near if respect else None
            try:
                fast = closed_form(hand, name, points[i], omegas[i], q_or_none, respect_limits=respect)
            except Exception as exc:  # noqa: BLE001 - compared with the other path's
                with pytest.raises(type(exc), match="^" + re.escape(str(exc)) + "$"):
                    closed_form(hand, name, points[i].tolist(), float(omegas[i]), q_or_none,
                                respect_limits=respect)  # fmt: skip
                continue
            slow = closed_form(hand, name, points[i].tolist(), float(omegas[i]), q_or_none,
                               respect_limits=respect)  # fmt: skip
            assert repr(slow) == repr(fast) and slow.residual == fast.residual == want[core.RESIDUAL]
    assert {core.UNREACHABLE, core.OUTSIDE_LIMITS} <= codes and len([c for c in codes if c >= core.ACCEPTED]) >= 4


def _outcome(hand: Hand, name: str, p: np.ndarray, om: float, q_near: np.ndarray) -> tuple:
    try:
        res = closed_form(hand, name, p, om, q_near=q_near)
    except Exception as exc:  # noqa: BLE001 - an error is an answer too
        return (type(exc).__name__, str(exc)), None
    return _read(res), res


def _read(res: ClosedFormResult) -> tuple:
    sol = res.solution
    branches = [(b.reach, b.elbow, b.within_limits, bits(b.q).tolist()) for b in res.branches]
    return (bits(sol.q).tolist(), sol.reach, sol.elbow, sol.within_limits, res.point.tolist(), res.omega,
            res.residual, branches)  # fmt: skip


def test_threads_calling_closed_form_by_name_on_two_hands_get_their_own_answers() -> None:
    """Eight threads, a 1 µs switch interval, one finger name on two hands with other lengths, alternating.

    Every answer (and error) equals the one computed before in one thread, read at once and
    again when every thread has finished: no scratch shared between calls, no solver of the
    other hand (closed_form remembers the last solver it found by name).
    """
    import dataclasses

    from graspopt.model.generator import HandParameters

    from helpers import run_threads

    longer = HandParameters()
    hands = [hand_of("prototype"), load_hand(dataclasses.replace(longer, l2=longer.l2 * 1.25))]
    jobs = []
    for h, hand in enumerate(hands):
        for name in ("A", "B"):
            qs, points, omegas = targets(hand, name, 27, seed=10 + h)
            jobs += [(h, name, points[i], omegas[i], qs[i]) for i in range(len(qs))]
    rng = np.random.default_rng(12)
    order = [rng.permutation(len(jobs)) for _ in range(8)]
    expected = [_outcome(hands[h], name, p, om, q)[0] for h, name, p, om, q in jobs]
    assert len({e for e in expected if len(e) == 2}) >= 2  # errors among the answers
    assert expected[0] != _outcome(hands[1], *jobs[0][1:])[0]  # the hands answer differently
    wrong: list[str] = []
    kept: list[list[tuple[int, ClosedFormResult]]] = [[] for _ in order]

    def work(t: int) -> None:
        try:
            for j in order[t]:
                h, name, p, om, q = jobs[j]
                got, res = _outcome(hands[h], name, p, om, q)
                if got != expected[j]:
                    wrong.append(f"thread {t}, job {j}: {got} != {expected[j]}")
                if res is not None:
                    kept[t].append((j, res))
        except BaseException as exc:  # noqa: BLE001 - reported below
            wrong.append(f"thread {t}: {exc!r}")

    run_threads(work, len(order))
    assert not wrong, f"{len(wrong)} wrong, first: {wrong[0]}"
    late = [j for row in kept for j, res in row if _read(res) != expected[j]]
    assert not late, f"{len(late)} results changed after they were returned"


@pytest.mark.parametrize(("source", "name"), CASES)
def test_the_fk_check_is_pinocchios_distance(source: str, name: str) -> None:
    """The residual of closed_form (the finger's compiled FK tape) is Pinocchio's (polish.fk_residual)
    to round-off, on seeded reachable targets: the check is against an independent FK."""
    from graspopt.solvers.polish import fk_residual

    hand = hand_of(source)
    f = hand.finger(name)
    qs, points, omegas = targets(hand, name, 90, seed=11)
    checked = 0
    for q, p, om in zip(qs, points, omegas, strict=True):
        try:
            res = closed_form(hand, name, p, om, q_near=q, respect_limits=False)
        except GraspoptError:
            continue
        other = np.zeros(hand.nq)  # the tape's FK has the other joints at 0, as the check had them
        other[list(f.q_indices)] = res.solution.q
        assert abs(res.residual - fk_residual(hand, f, other, p)) <= 1e-15
        checked += 1
    assert checked >= 40
