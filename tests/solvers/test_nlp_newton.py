"""Newton's method on square steps (graspopt.solvers.nlp.newton) and the buffered evaluations.

Independent paths: the closed form (the exact answer of a paper-structured finger, nearest
branch), the same problem solved by IPOPT alone (``newton=False``), and ``Function.call``.
"""

from __future__ import annotations

import functools

import casadi as ca
import numpy as np
import pytest

from graspopt.contact.materials import resolve_contact
from graspopt.model.objects import Displacement
from graspopt.planning.start import initial_grasp
from graspopt.solvers import crossval
from graspopt.solvers.nlp import StepProblem, newton
from graspopt.solvers.nlp.numeric import Buffered

from helpers import run_threads


@pytest.fixture(scope="module")
def contact():
    return resolve_contact("ecoflex-00-30")


@pytest.fixture(scope="module")
def grasp(proto):
    return initial_grasp(proto)


def _random_inputs(problem: StepProblem, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    x = rng.uniform(problem._lower, problem._upper)
    p = rng.normal(size=problem._p.shape[0])
    return x, p


def test_buffered_evaluation_is_function_call_bit_for_bit(proto, grasp, contact) -> None:
    problem = StepProblem(proto, grasp, contact)
    rng = np.random.default_rng(0)
    for _ in range(20):
        x, p = _random_inputs(problem, rng)
        ref = [np.array(o.full()).ravel(order="F") for o in problem._report_fn.call([ca.DM(x), ca.DM(p)])]
        got = problem._report(x, p)
        assert len(got) == len(ref)
        for a, b in zip(got, ref, strict=True):
            assert np.array_equal(a, b, equal_nan=True)


def test_buffered_evaluation_from_threads(proto, grasp, contact) -> None:
    problem = StepProblem(proto, grasp, contact)
    rng = np.random.default_rng(1)
    inputs = [_random_inputs(problem, rng) for _ in range(50)]
    serial = [problem._report(x, p) for x, p in inputs]
    out: dict[int, list] = {}

    def work(k: int) -> None:
        out[k] = [problem._report(x, p) for x, p in inputs]

    run_threads(work, 4)
    for k in range(4):
        for a, b in zip(out[k], serial, strict=True):
            assert all(np.array_equal(u, v, equal_nan=True) for u, v in zip(a, b, strict=True))


def test_buffered_refuses_sparse_outputs() -> None:
    x = ca.SX.sym("x", 2)
    with pytest.raises(ValueError, match="sparse"):
        Buffered(ca.Function("f", [x], [ca.jacobian(ca.vertcat(x[0], 0), x)]))


def test_newton_is_built_for_square_ipopt_problems_only(proto, grasp, contact) -> None:
    assert StepProblem(proto, grasp, contact)._newton is not None
    assert StepProblem(proto, grasp, contact, newton=False)._newton is None
    assert StepProblem(proto, grasp, contact, solver="sqp")._newton is None
    assert StepProblem(proto, grasp, contact, redundancy="min-beta-change")._newton is None  # 6 rows, 8 joints


@pytest.mark.parametrize("hand_name", ["proto", "allegro"])
def test_newton_reaches_the_optimum_ipopt_approximates(hand_name, request, monkeypatch) -> None:
    """Seeded random steps (crossval's sampler): Newton's answers against IPOPT's and the closed form.

    Where Newton's answer is kept it is within round-off of the closed form, and no further
    from IPOPT's than IPOPT's is from the closed form (IPOPT stops at its tolerance: up to
    2.3e-12 rad from the closed form on these samples); where it is declined the step is
    IPOPT's answer bit for bit, with IPOPT's status.
    """
    hand = request.getfixturevalue(hand_name)
    fingers = ["A"] if hand_name == "proto" else ["index"]
    new = crossval.cross_validate(hand, fingers, n=40, seed=3)
    monkeypatch.setattr(crossval, "StepProblem", functools.partial(StepProblem, newton=False))
    old = crossval.cross_validate(hand, fingers, n=40, seed=3)
    kept = declined = 0
    d_new, d_old = [], []
    for a, b in zip(new.samples, old.samples, strict=True):
        assert np.array_equal(a.target, b.target)  # the same samples
        assert a.nlp_ok == b.nlp_ok
        if a.nlp_status == newton.STATUS:
            kept += 1
            assert a.nlp_ok and a.nlp_starts == 1 and a.closed_form_ok
            d_new.append(float(np.max(np.abs(a.nlp_q - a.closed_form_q))))
            d_old.append(float(np.max(np.abs(b.nlp_q - b.closed_form_q))))
            assert d_new[-1] <= 1e-13
            assert float(np.max(np.abs(a.nlp_q - b.nlp_q))) <= 1e-11
        else:
            declined += 1
            assert a.nlp_status == b.nlp_status
            assert np.array_equal(a.nlp_q, b.nlp_q)
    assert kept >= 30
    assert np.median(d_new) <= np.median(d_old) and max(d_new) <= max(d_old)


def test_two_finger_steps_by_newton_are_ipopts(proto, grasp, contact) -> None:
    """A task-d-like motion of both fingers: every step is Newton's, within 1e-12 rad of IPOPT's."""
    motion = Displacement(translation=(0.0, 0.0, 0.004), rotation_vector=(0.0, 0.1, 0.0))
    problem = StepProblem(proto, grasp, contact)
    reference = StepProblem(proto, grasp, contact, newton=False)
    q_new, q_ref = grasp.q.copy(), grasp.q.copy()
    for k in range(1, 9):
        step = motion.fraction(k / 8)
        targets = {f: step.apply(grasp.contacts[f], grasp.com) for f in grasp.fingers}
        com = grasp.com + step.translation
        a = problem.solve(targets, com, q_new)
        b = reference.solve(targets, com, q_ref)
        assert a.status == newton.STATUS and a.success and b.success
        assert float(np.max(np.abs(a.q - b.q))) <= 1e-12
        assert a.constraint_names == b.constraint_names
        assert np.allclose(a.constraint_values, b.constraint_values, rtol=0.0, atol=1e-12)
        q_new, q_ref = a.q, b.q


def test_a_declined_step_is_the_solvers(proto, grasp, contact) -> None:
    """Roots outside the θ1 bounds, or a joint move beyond RESTART_MOVE: the step is IPOPT's as before."""
    problem = StepProblem(proto, grasp, contact)
    reference = StepProblem(proto, grasp, contact, newton=False)
    theta1 = {"A": (grasp.q[0] - 1e-6, grasp.q[0] + 1e-6)}
    cases = [((0.0, 0.001, 0.002), {"theta1_bounds": theta1}, False), ((0.0, 0.0, 0.003), {}, False)]  # 0.087 rad
    cases.append(((0.0, 0.001, 0.002), {}, True))
    for t, kw, kept in cases:
        motion = Displacement(translation=t)
        targets = {f: motion.apply(grasp.contacts[f], grasp.com) for f in grasp.fingers}
        a = problem.solve(targets, grasp.com + motion.translation, grasp.q, **kw)
        b = reference.solve(targets, grasp.com + motion.translation, grasp.q, **kw)
        assert (a.status == newton.STATUS) == kept
        if not kept:
            assert a.status == b.status and a.starts == b.starts and np.array_equal(a.q, b.q)
            assert np.array_equal(a.constraint_values, b.constraint_values)


def test_one_problem_solved_from_threads(proto, grasp, contact) -> None:
    """Newton's buffers are per thread: concurrent solves on one problem answer as serial ones."""
    problem = StepProblem(proto, grasp, contact)
    motions = [Displacement(translation=(0.0, 0.0002 * k, 0.001), rotation_vector=(0, 0.004 * k, 0)) for k in range(6)]
    cases = [
        ({f: m.apply(grasp.contacts[f], grasp.com) for f in grasp.fingers}, grasp.com + m.translation) for m in motions
    ]
    serial = [problem.solve(t, c, grasp.q) for t, c in cases]
    assert all(r.status == newton.STATUS for r in serial)
    out: dict[int, list] = {}

    def work(k: int) -> None:
        out[k] = [problem.solve(t, c, grasp.q) for t, c in cases * 5]

    run_threads(work, 4)
    for k in range(4):
        for a, b in zip(out[k], serial * 5, strict=True):
            assert a.status == b.status and np.array_equal(a.q, b.q)


def test_a_straight_finger_start(proto, grasp, contact) -> None:
    """From a straight finger (a fold: the Jacobian loses rank) no NaN leaves; a declined step is IPOPT's."""
    problem = StepProblem(proto, grasp, contact)
    reference = StepProblem(proto, grasp, contact, newton=False)
    straight = grasp.q.copy()
    straight[list(problem.q_indices)] = 0.0
    a = problem.solve(dict(grasp.contacts), grasp.com, straight)
    b = reference.solve(dict(grasp.contacts), grasp.com, straight)
    assert np.isfinite(a.q).all() and np.isfinite(a.constraint_values[np.isfinite(b.constraint_values)]).all()
    if a.status != newton.STATUS:
        assert a.status == b.status and np.array_equal(a.q, b.q)
    else:
        assert a.fold_measure >= 0.01 and not a.crossed_fold
