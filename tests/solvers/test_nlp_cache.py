"""The step-problem cache: a reused problem answers exactly as a newly built one."""

from __future__ import annotations

import numpy as np

import graspopt as go
from graspopt.contact.materials import resolve_contact
from graspopt.solvers.nlp import StepProblem, cache


def _steps(problem: StepProblem, grasp: go.Grasp, n: int = 4) -> list[np.ndarray]:
    motion = go.Displacement(translation=(0.0, 0.0, 0.004), rotation_vector=(0.0, 0.05, 0.0))
    q = grasp.q.copy()
    out = []
    for k in range(1, n + 1):
        step = motion.fraction(k / n)
        targets = {f: step.apply(grasp.contacts[f], grasp.com) for f in grasp.fingers}
        result = problem.solve(targets, grasp.com + step.translation, q)
        assert result.success
        q = result.q
        out.append(q)
    return out


def test_a_returned_problem_answers_as_a_new_one() -> None:
    hand = go.load_hand("prototype")
    grasp = go.initial_grasp(hand, go.Sphere())
    contact = resolve_contact("ecoflex-00-30")
    for solver in ("ipopt", "sqp"):
        fresh = _steps(StepProblem(hand, grasp, contact, solver=solver), grasp)
        first = cache.borrow(hand, grasp, contact, solver=solver)
        _steps(first, grasp)  # leaves warm-start multipliers behind
        cache.give_back(first)
        again = cache.borrow(hand, grasp, contact, solver=solver)
        assert again is first  # reused, not rebuilt
        for a, b in zip(_steps(again, grasp), fresh, strict=True):
            assert np.array_equal(a, b)
        cache.give_back(again)


def test_the_key_is_what_the_problem_depends_on() -> None:
    hand = go.load_hand("prototype")
    sphere = go.initial_grasp(hand, go.Sphere())
    same = go.initial_grasp(hand, go.Sphere())  # another object, equal q and β
    cube = go.initial_grasp(hand, go.Cube())
    soft, hard = resolve_contact("ecoflex-00-30"), resolve_contact("dragon-skin-30")
    p = cache.borrow(hand, sphere, soft)
    cache.give_back(p)
    assert cache.borrow(hand, same, soft) is p  # equal inputs: reused
    held = p  # lent out: the next borrower of the key gets another problem
    other = cache.borrow(hand, sphere, soft)
    assert other is not held
    for g, c in ((sphere, hard), (cube, soft)):
        q = cache.borrow(hand, g, c)
        assert q is not held and q is not other
        assert q.contact.friction_coefficient == c.friction_coefficient
        assert np.array_equal(q.grasp.q, g.q)
    assert cache.borrow(hand, sphere, soft, solver="sqp").solver == "sqp"
    assert cache.borrow(go.load_hand("prototype"), sphere, soft) is not held  # another hand


def test_plans_with_the_cache_equal_plans_without(monkeypatch) -> None:  # noqa: ANN001
    hand = go.load_hand("prototype")
    grasp = go.initial_grasp(hand, go.Sphere())
    motion = go.Displacement(translation=(0.0, 0.0, 0.003))
    first = go.plan(hand, grasp, motion, "ecoflex-00-30", solver="casadi")
    second = go.plan(hand, grasp, motion, "ecoflex-00-30", solver="casadi")  # reuses the problem
    monkeypatch.setattr(cache, "borrow", lambda h, g, c, **o: StepProblem(h, g, c, **o))
    rebuilt = go.plan(hand, grasp, motion, "ecoflex-00-30", solver="casadi")
    for a, b, c in zip(first.steps, second.steps, rebuilt.steps, strict=True):
        assert np.array_equal(a.q, b.q) and np.array_equal(a.q, c.q)
