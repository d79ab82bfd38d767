"""The CasADi step's inputs as the planner gives them (``StepProblem._plain_inputs``) against the full checks.

The same parameter vector bit for bit on seeded steps; every input the full checks refuse is
still refused with their message (a NaN, a wrong shape, an int array, a missing or unknown
finger, a NaN in q_prev), because the plain path hands anything unusual to them.
"""

from __future__ import annotations

from types import MappingProxyType

import numpy as np
import pytest

import graspopt as go
from graspopt.errors import InvalidInput
from graspopt.solvers.nlp import StepProblem


@pytest.fixture(scope="module")
def problem() -> StepProblem:
    hand = go.load_hand("prototype")
    return StepProblem(hand, go.initial_grasp(hand, go.Sphere()), go.resolve_contact("ecoflex-00-30"))


def test_the_plain_inputs_are_the_checked_ones(problem: StepProblem) -> None:
    rng = np.random.default_rng(2)
    g = problem.grasp
    for _ in range(50):
        targets = {f: g.contacts[f] + rng.uniform(-0.01, 0.01, 3) for f in g.fingers}
        com = g.com + rng.uniform(-0.01, 0.01, 3)
        q = np.clip(g.q + rng.uniform(-0.2, 0.2, g.q.shape), g.hand.lower, g.hand.upper)
        plain = problem._plain_inputs(targets, com, q)  # noqa: SLF001
        full = problem._inputs(MappingProxyType(targets), com, q, None, None, None)  # noqa: SLF001 - not a dict
        assert plain is not None
        assert plain[0].tobytes() == full[0].tobytes() and plain[1] is q and full[1] is q
        assert plain[2] is full[2] and plain[3] is full[3] and plain[4] == full[4] == []


def test_what_the_checks_refuse_is_still_refused_by_name(problem: StepProblem) -> None:
    g = problem.grasp
    a, b = g.fingers
    good = {f: g.contacts[f].copy() for f in g.fingers}
    bad = [
        ({a: np.array([np.nan, 0.0, 0.0]), b: good[b]}, g.com, g.q, f"targets['{a}']"),
        ({a: good[a][:2], b: good[b]}, g.com, g.q, f"targets['{a}']"),
        ({a: good[a]}, g.com, g.q, "missing finger"),
        ({**good, "Z": good[a]}, g.com, g.q, "unknown finger"),
        (good, np.array([0.0, np.inf, 0.0]), g.q, "com"),
        (good, np.array([0, 0, 0]), g.q, None),  # an int com is fine: converted by the checks
        (good, g.com, np.full(g.q.shape, np.nan), "q"),
        (good, g.com, g.q[:-1], "q"),
    ]
    for targets, com, q, word in bad:
        assert problem._plain_inputs(targets, com, q) is None  # noqa: SLF001 - handed to the full checks
        if word is None:
            problem._inputs(targets, com, q, None, None, None)  # noqa: SLF001
            continue
        with pytest.raises(InvalidInput, match=word.replace("[", r"\[").replace("]", r"\]")):
            problem.solve(targets, com, q)
