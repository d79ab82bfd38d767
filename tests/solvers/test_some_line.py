"""graspopt.solvers.nlp.some_line: the smooth "some line holds" constraint against the 16-line test."""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest

from graspopt.contact.equilibrium import equilibrium
from graspopt.contact.materials import resolve_contact
from graspopt.model.objects import Sphere
from graspopt.planning.synthesis import synthesize_grasp
from graspopt.solvers.nlp.expressions import _finger_sx
from graspopt.solvers.nlp.some_line import conservatism, some_line_sx


@pytest.mark.parametrize(("name", "pair"), [("proto", ("A", "B")), ("allegro", ("index", "thumb"))])
def test_smooth_bound_implies_the_16_line_test_and_is_tight(request, name, pair):
    hand = request.getfixturevalue(name)
    contact = resolve_contact("dragon-skin-30")
    lam = contact.friction_angle
    q = ca.SX.sym("q", hand.nq)
    thr = ca.SX.sym("thr")
    ga, gb = (_finger_sx(hand, hand.finger(f), q) for f in pair)
    g = ca.Function("g", [q, thr], [some_line_sx([(ga, gb)], contact.clearance_radius, thr)])
    rng = np.random.default_rng(11)
    start = synthesize_grasp(hand, Sphere(diameter=0.06), contact, fingers=pair).q  # near holding grasps
    seen = {True: 0, False: 0}
    for _ in range(400):
        qq = np.clip(start + rng.normal(0.0, 0.15, hand.nq), hand.lower, hand.upper)
        m = float(rng.uniform(0.0, 0.2))
        value = float(g(qq, math.cos(lam - m) ** 2))
        eq = equilibrium(hand, qq, contact, fingers=pair).pair
        # the true best line in the same cos² units, from the kernel's angles
        cos2 = np.cos(np.maximum(eq.angle_a, eq.angle_b)) ** 2 - math.cos(lam - m) ** 2
        true = float(cos2.max())
        assert true - conservatism() - 1e-12 <= value <= true + 1e-12
        if value >= 0:
            assert float(eq.margin) >= m - 1e-12
        seen[value >= 0] += 1
    assert seen[True] > 10 and seen[False] > 10  # both sides of the constraint were tested


def test_step_problem_accepts_only_what_the_16_line_test_accepts(proto):
    """StepProblem's 'equilibrium' row at random configurations against graspopt.equilibrium."""
    from graspopt.planning.start import initial_grasp
    from graspopt.solvers.nlp import StepProblem

    contact = resolve_contact("ecoflex-00-30")
    start = initial_grasp(proto)
    prob = StepProblem(proto, start, contact, min_margin=math.radians(2.0))
    rng = np.random.default_rng(3)
    seen = {True: 0, False: 0}
    for _ in range(200):
        q = start.q + rng.normal(0.0, 0.25, proto.nq)
        r = prob.evaluate(q, dict(start.contacts), start.com)
        accepted = r.values["equilibrium"] >= 0.0
        if accepted:
            assert float(equilibrium(proto, q, contact).margin) >= math.radians(2.0) - 1e-12
        seen[accepted] += 1
    assert seen[True] > 10 and seen[False] > 10
    assert not any(name.startswith("cone[") for name in prob.constraint_names)
