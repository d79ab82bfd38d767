"""The planner's lean step (``planning.stepping``) against the checked public calls it replaces.

Reference path, written here from the public API: ``Displacement.fraction(s).apply`` for the
targets; per finger the reach branch by numpy, ``distal_angle_keeping_beta`` and
``closed_form(..., q_near=q_prev)`` (its own FK check) for the step; ``Hand.tip_geometry`` +
``beta_of_tip`` and the domain's ``sub_contains`` for the record. Seeded random steps from
the start, from joints at a limit, from straight fingers, and targets on and beyond the
workspace boundary (the same error, same message); whole plans re-solved step by step; plans
run in several threads at once.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import graspopt as go
from graspopt.errors import GraspoptError
from graspopt.model.grasp import beta_of_tip, distal_angle_keeping_beta
from graspopt.planning.domain import analytic_domain
from graspopt.planning.planner import plan
from graspopt.planning.stepping import PlanSteps
from graspopt.solvers.closed_form import closed_form

from helpers import plan_starts, run_threads


@pytest.fixture(scope="module")
def hand() -> go.Hand:
    return go.load_hand("prototype")


@pytest.fixture(scope="module")
def starts(hand: go.Hand) -> dict[str, go.Grasp]:
    return {"sphere": go.initial_grasp(hand, go.Sphere()), "cube": go.initial_grasp(hand, go.Cube())}


def _kit(hand: go.Hand, grasp: go.Grasp, disp: go.Displacement) -> PlanSteps:
    contact = go.resolve_contact("ecoflex-00-30")
    domains = {f: analytic_domain(hand, grasp, contact, f) for f in grasp.fingers}
    return PlanSteps(hand, grasp, disp, domains, True)


def _reference_step(hand: go.Hand, grasp: go.Grasp, targets: dict, com: np.ndarray, q_prev: np.ndarray):  # noqa: ANN202
    """(q, branches) by the public calls, or the error's (type, message)."""
    q = q_prev.copy()
    branches = {}
    try:
        for f in grasp.fingers:
            finger, pf = hand.finger(f), hand.paper_finger(f)
            theta1 = q_prev[finger.q_indices[0]]
            front, side, _ = pf.world_axes
            e_x = math.cos(theta1) * front + math.sin(theta1) * side
            reach = 1 if float((targets[f] - pf.base_translation) @ e_x) >= 0 else -1
            omega = distal_angle_keeping_beta(hand, f, targets[f], com, grasp.betas[f], reach)
            sol = closed_form(hand, f, targets[f], omega, q_near=q_prev).solution
            q[list(finger.q_indices)] = sol.q
            branches[f] = (sol.reach, sol.elbow)
    except GraspoptError as exc:
        return type(exc), str(exc)
    return q, branches


def _fast_step(kit: PlanSteps, targets: dict, com: np.ndarray, q_prev: np.ndarray):  # noqa: ANN202
    try:
        q, branches, unchecked = kit.closed_form(targets, com, q_prev)
        kit.checked(kit.frames(q), targets, unchecked)
    except GraspoptError as exc:
        return type(exc), str(exc)
    return q, branches


def test_targets_are_the_displacements_bit_for_bit(hand: go.Hand, starts: dict) -> None:
    rng = np.random.default_rng(1)
    for grasp in starts.values():
        for _ in range(20):
            disp = go.Displacement(translation=rng.uniform(-0.02, 0.02, 3), rotation_vector=rng.uniform(-0.5, 0.5, 3))
            kit = _kit(hand, grasp, disp)
            for s in (0.0, 1e-3, 0.37, 1.0, float(rng.uniform())):
                com, targets = kit.at(s)
                step = disp.fraction(s)
                np.testing.assert_array_equal(com, grasp.com + step.translation)
                for f in grasp.fingers:
                    np.testing.assert_array_equal(targets[f], step.apply(grasp.contacts[f], grasp.com))


def test_the_closed_form_step_is_the_public_calls(hand: go.Hand, starts: dict) -> None:
    """Same q (to 1e-12 rad, in fact bit for bit here), branches and errors, edge cases included."""
    rng = np.random.default_rng(7)
    solved = failed = 0
    for grasp in starts.values():
        for q_prev in plan_starts(hand, grasp, rng):
            prev = dict(zip(grasp.fingers, hand.tip_geometry(q_prev, grasp.fingers).values(), strict=True))
            # small steps; the large ones reach the workspace's edge, a limit, and beyond
            for scale in (1e-4, 1e-4, 1e-3, 1e-3, 3e-3, 0.05, 0.3):
                disp = go.Displacement(
                    translation=rng.uniform(-scale, scale, 3), rotation_vector=rng.uniform(-scale, scale, 3) * 5
                )
                kit = _kit(hand, grasp, disp)
                com, targets = kit.at(1.0)
                # targets from the start's own contacts moved: q_prev's contacts, not the grasp's
                targets = {f: targets[f] - grasp.contacts[f] + prev[f][0] for f in grasp.fingers}
                ref, fast = _reference_step(hand, grasp, targets, com, q_prev), _fast_step(kit, targets, com, q_prev)
                if isinstance(ref[0], type):
                    assert fast == ref
                    failed += 1
                    continue
                assert fast[1] == ref[1]
                np.testing.assert_allclose(fast[0], ref[0], rtol=0, atol=1e-12)
                solved += 1
    assert solved > 60 and failed > 60, (solved, failed)  # both kinds were met


def test_the_record_is_tip_geometry_and_beta_of_tip(hand: go.Hand, starts: dict) -> None:
    rng = np.random.default_rng(3)
    for grasp in starts.values():
        kit = _kit(hand, grasp, go.Displacement(translation=(0.0, 0.0, 0.01)))
        for q in plan_starts(hand, grasp, rng):
            com = grasp.com + rng.uniform(-0.01, 0.01, 3)
            contacts, beta_error, in_domain = kit.measures(kit.frames(q), com, q)
            tips = hand.tip_geometry(q, grasp.fingers)
            for f in grasp.fingers:
                np.testing.assert_allclose(contacts[f], tips[f][0], rtol=0, atol=1e-15)
                ref = math.remainder(beta_of_tip(tips[f], com, f) - grasp.betas[f], 2 * math.pi)
                assert beta_error[f] == pytest.approx(ref, abs=1e-14)
                j = hand.finger(f).q_indices[0]
                domain = analytic_domain(hand, grasp, go.resolve_contact("ecoflex-00-30"), f)
                assert in_domain[f] == domain.sub_contains(q[j] - grasp.q[j])


@pytest.fixture(scope="module")
def rounded() -> tuple[go.Hand, go.Grasp]:
    """A hand written with 1.5707 for π/2: fingers that are not exact (polished by closed_form)."""
    from graspopt.model.generator import HandParameters

    h = go.load_hand(HandParameters(angle_decimals=4))
    return h, go.initial_grasp(h, go.Sphere())


def test_a_plan_is_re_solved_step_by_step_by_the_public_calls(hand: go.Hand, starts: dict, rounded) -> None:  # noqa: ANN001
    """Each step's q and branch again from the previous step's q by the reference path; a failed plan's error too."""
    cases = [(hand, g) for g in starts.values()] + [rounded]
    assert not rounded[0].paper_finger("A").exact
    motions = [
        go.Displacement(translation=(0.0, 0.0, 0.010), rotation_vector=(0.0, 0.26, 0.0)),
        go.Displacement(translation=(0.012, -0.003, 0.004), rotation_vector=(0.0, -0.1, 0.2)),
        go.Displacement(translation=(0.200, 0.0, 0.0)),  # runs into the workspace's edge
        go.Displacement(translation=(0.005, 0.0, 0.003)),
    ]
    for hand, grasp in cases:  # noqa: PLR1704
        for disp in motions if hand.paper_finger("A").exact else motions[2:]:  # rounded: its contact line is not x
            p = plan(hand, grasp, disp, "ecoflex-00-30", steps=12, redundancy="fixed-beta", adaptive=False)
            q = grasp.q
            for st in p.steps:
                step = disp.fraction(st.fraction)
                targets = {f: step.apply(grasp.contacts[f], grasp.com) for f in grasp.fingers}
                ref_q, ref_branches = _reference_step(hand, grasp, targets, grasp.com + step.translation, q)
                np.testing.assert_allclose(st.q, ref_q, rtol=0, atol=1e-12)
                assert dict(st.branch) == ref_branches
                q = st.q
            if p.status == "failed":
                s = p.failed_step / p.n_steps
                step = disp.fraction(s)
                targets = {f: step.apply(grasp.contacts[f], grasp.com) for f in grasp.fingers}
                kind, message = _reference_step(hand, grasp, targets, grasp.com + step.translation, q)
                assert p.reason.startswith(message), (p.reason, message)


def test_plans_in_threads_are_the_serial_plans(hand: go.Hand, starts: dict) -> None:
    disp = go.Displacement(translation=(0.004, -0.002, 0.008), rotation_vector=(0.0, 0.2, 0.05))
    serial = {o: plan(hand, g, disp, "ecoflex-00-30", steps=30).q for o, g in starts.items()}
    got: dict[int, list[tuple[str, np.ndarray]]] = {}

    def work(t: int) -> None:
        got[t] = [(o, plan(hand, g, disp, "ecoflex-00-30", steps=30).q) for _ in range(3) for o, g in starts.items()]

    run_threads(work, 4)
    for results in got.values():
        for o, q in results:
            np.testing.assert_array_equal(q, serial[o])


def test_the_trusted_move_of_an_object_is_moved_to() -> None:
    rng = np.random.default_rng(4)
    from helpers import random_rotation

    for obj in (go.Sphere(diameter=0.05), go.Cube(size=0.04, rotation=random_rotation(rng))):
        com = rng.uniform(-0.05, 0.05, 3)
        fast, ref = obj._moved_trusted(com), obj.moved_to(com)  # noqa: SLF001
        assert type(fast) is type(ref) and fast.__dict__.keys() == ref.__dict__.keys()
        for k, v in ref.__dict__.items():
            np.testing.assert_array_equal(getattr(fast, k), v)
        np.testing.assert_array_equal(obj.com, np.zeros(3))  # the original stays where it was
