"""Near-parallel axes: the closed form, checked by FK and polished on the true model (issue 10 §1, issue 14 §1).

Independent path: Pinocchio FK on a fresh ``Data`` of the hand's model (not the polish's).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from graspopt.errors import SolverFailed, UnsupportedFingerStructure
from graspopt.model.generator import PROTOTYPE, HandParameters, hand_urdf
from graspopt.model.hand import Hand, load_hand
from graspopt.model.structure import AXIS_ANGLE_TOLERANCE
from graspopt.solvers import polish
from graspopt.solvers.closed_form import closed_form, closed_form_batch


def tilted(angle: float) -> Hand:
    """The prototype with finger A's joint 3 axis turned by ``angle`` [rad] about z."""
    text = hand_urdf(PROTOTYPE)
    head, sep, tail = text.partition('<joint name="A_joint3"')
    axis = f'<axis xyz="{math.sin(angle)!r} {math.cos(angle)!r} 0.0"/>'
    tail = tail.replace('<axis xyz="0.0 1.0 0.0"/>', axis, 1)
    return load_hand(head + sep + tail)


def targets(hand: Hand, n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    qs = np.random.default_rng(seed).uniform(hand.lower, hand.upper, size=(n, hand.nq))
    points = hand.contact_points(qs)["A"]
    omegas = np.array([hand.distal_angle("A", q) for q in qs])
    return qs, points, omegas


def fk(hand: Hand, q: np.ndarray) -> np.ndarray:
    data = hand.model.createData()
    pin.framesForwardKinematics(hand.model, data, q)
    return np.array(data.oMf[hand.finger("A").contact_frame_id].translation)


@pytest.mark.parametrize(
    ("hand_of", "angle"),
    [
        (lambda: load_hand(HandParameters(angle_decimals=4)), math.pi / 2 - 1.5707),  # 9.6e-5 rad
        (lambda: load_hand(HandParameters(angle_decimals=3)), math.pi / 2 - 1.570),  # 8.0e-4 rad
        (lambda: tilted(4.5e-5), 4.5e-5),  # passed as exact before, plans 0.3-4.4 um off
        (lambda: tilted(2e-6), 2e-6),
    ],
)
def test_near_parallel_axes_are_solved_by_the_closed_form_and_polished(hand_of, angle: float) -> None:
    hand = hand_of()
    pf = hand.paper_finger("A")
    assert not pf.exact and pf.axis_deviation == pytest.approx(angle, rel=1e-6)
    qs, points, omegas = targets(hand, 30, seed=1)
    unpolished = []
    for q, c, w in zip(qs, points, omegas, strict=True):
        r = closed_form(hand, "A", c, w, q_near=q)
        full = r.solution.apply(hand, q)
        err = float(np.linalg.norm(fk(hand, full) - c))
        assert err <= 1e-10 and r.residual == pytest.approx(err, abs=1e-15)
        assert abs(math.remainder(hand.distal_angle("A", full) - w, 2 * math.pi)) <= 1e-10
        assert 1 <= r.newton_steps <= polish.MAX_NEWTON_STEPS
        first = next(b for b in r.branches if (b.reach, b.elbow) == (r.solution.reach, r.solution.elbow))
        unpolished.append(float(np.linalg.norm(fk(hand, first.apply(hand, q)) - c)))
    assert max(unpolished) > 1e-8  # the closed form alone is off: the polish is what gets there
    batch = closed_form_batch(hand, "A", points, omegas, q_near=qs)
    assert batch.reachable.all() and batch.residual.max() <= 1e-10
    for i, q in enumerate(qs):
        full = q.copy()
        full[list(hand.finger("A").q_indices)] = batch.q[i]
        assert np.linalg.norm(fk(hand, full) - points[i]) <= 1e-10


def test_exact_fingers_are_fk_checked_without_newton() -> None:
    hand = load_hand("prototype")
    assert hand.paper_finger("A").exact
    qs, points, omegas = targets(hand, 10, seed=2)
    for q, c, w in zip(qs, points, omegas, strict=True):
        r = closed_form(hand, "A", c, w, q_near=q)
        assert r.newton_steps == 0 and r.residual <= 1e-15
    assert closed_form_batch(hand, "A", points, omegas, q_near=qs).residual.max() <= 1e-15


@pytest.mark.parametrize(("angle", "shown"), [(2e-3, r"0\.002 rad \(0\.1146 deg\)"), (0.0708, r"0\.0708 rad")])
def test_beyond_the_tolerance_the_refusal_names_the_joint_pair_and_the_angle(angle: float, shown: str) -> None:
    assert angle > AXIS_ANGLE_TOLERANCE
    hand = tilted(angle)
    with pytest.raises(
        UnsupportedFingerStructure, match=rf"joint 'A_joint3' has an axis at {shown}.*flexion axis of 'A_joint2'"
    ):
        hand.paper_finger("A")
    assert not hand.is_paper_structured("A") and hand.is_paper_structured("B")


def test_a_yaw_axis_off_perpendicular_is_named() -> None:
    text = hand_urdf(PROTOTYPE)
    head, sep, tail = text.partition('<joint name="A_joint2"')
    tail = tail.replace('<axis xyz="0.0 1.0 0.0"/>', '<axis xyz="0.0 0.99 0.14"/>', 1)
    with pytest.raises(UnsupportedFingerStructure, match=r"'A_joint2' has an axis at 81\.9\d+ deg to the yaw axis"):
        load_hand(head + sep + tail).paper_finger("A")


def test_an_answer_that_misses_is_not_returned(monkeypatch) -> None:
    hand = tilted(4.5e-5)
    _, points, omegas = targets(hand, 3, seed=3)
    monkeypatch.setattr(polish, "MAX_NEWTON_STEPS", 0)
    with pytest.raises(SolverFailed, match=r"fk-check-failed.*finger 'A' within 1e-09 m.*misses by"):
        closed_form(hand, "A", points[0], omegas[0])
    with pytest.raises(SolverFailed, match="fk-check-failed"):
        closed_form_batch(hand, "A", points, omegas)


def test_the_papers_start_and_a_plan_on_a_hand_written_with_1_5707() -> None:
    from graspopt.model.objects import Displacement, Sphere
    from graspopt.planning.planner import plan
    from graspopt.planning.start import initial_grasp

    hand = load_hand(HandParameters(angle_decimals=4))
    grasp = initial_grasp(hand, Sphere(diameter=0.070))
    points = hand.contact_points(grasp.q)
    for name in "AB":
        assert np.linalg.norm(points[name] - grasp.contacts[name]) <= 1e-10
        assert abs(np.linalg.norm(points[name] - grasp.obj.com) - 0.035) <= 1e-10
    p = plan(hand, grasp, Displacement(translation=np.array([0.005, 0.0, 0.003])), "ecoflex-00-30")
    assert p.ok and p.solver == "closed-form"
    for step in p.steps:
        assert step.max_contact_error <= 1e-9
