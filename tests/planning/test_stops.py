"""Why a plan stops (``Plan.stopped_because``), the first-order impossibility test and the work cap."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import graspopt as go
from graspopt.model.generator import HandParameters
from graspopt.planning import planner
from graspopt.planning.stops import GAP_TOLERANCE, STOP_CAUSES, first_order_gap, step_cause

MATERIAL = "ecoflex-00-30"


@pytest.fixture(scope="module")
def planar():
    """The generated hand with three-joint (planar) fingers and its synthesised 60 mm pinch."""
    hand = go.load_hand(HandParameters(name="three_joint", finger_joints=3))
    return hand, go.synthesize_grasp(hand, go.Sphere(diameter=0.060), MATERIAL, room=0.0)


def _plane_normal(hand: go.Hand, finger: str, rng: np.random.Generator) -> np.ndarray:
    """The normal of the plane that every reachable contact of ``finger`` lies in (Pinocchio FK of random q)."""
    model, data = hand.model, hand.model.createData()
    idx = list(hand.finger(finger).q_indices)
    pts = []
    for _ in range(30):
        q = pin.neutral(model)
        q[idx] = rng.uniform(hand.lower[idx], hand.upper[idx])
        pin.framesForwardKinematics(model, data, q)
        pts.append(data.oMf[hand.finger(finger).contact_frame_id].translation.copy())
    pts = np.array(pts) - np.mean(pts, axis=0)
    _, sv, vt = np.linalg.svd(pts)
    assert sv[2] < 1e-12 * sv[0]  # the reachable contacts are coplanar: the test's premise
    return vt[2]


def test_a_motion_out_of_planar_fingers_plane_is_impossible_and_said_so(planar) -> None:
    hand, g = planar
    rng = np.random.default_rng(3)
    normals = {f: _plane_normal(hand, f, rng) for f in g.fingers}
    for axis in range(3):
        d = go.Displacement(translation=0.005 * np.eye(3)[axis])
        gaps = first_order_gap(hand, g, d, g.q, g.com)
        for f in g.fingers:  # the gap is the velocity's part along the plane's normal, from FK alone
            v = d.translation / np.linalg.norm(d.translation)
            assert gaps[f] == pytest.approx(abs(float(v @ normals[f])), abs=1e-6)
        out = [f for f in g.fingers if gaps[f] > GAP_TOLERANCE]
        p = go.plan(hand, g, d, MATERIAL)
        if out:
            assert not p.ok and p.stopped_because == "impossible-motion"
            assert "impossible" in p.reason and all(repr(f) in p.reason for f in out)
        else:
            assert p.ok and p.stopped_because is None


def test_step_cause_names_each_kind_of_failure(planar) -> None:
    hand, g = planar

    class Outcome:  # a StepResult's two fields that step_cause reads
        def __init__(self, violated, q):
            self.violated, self.q = violated, q

    f = g.fingers[0]
    at_limit = g.q.copy()
    at_limit[hand.finger(f).q_indices[1]] = hand.upper[hand.finger(f).q_indices[1]]
    assert step_cause(hand, Outcome((f"position[{f}]",), at_limit)) == "joint-limit"
    assert step_cause(hand, Outcome((f"position[{f}]",), g.q)) == "workspace-edge"
    assert step_cause(hand, Outcome(("equilibrium",), g.q)) == "equilibrium-margin"
    assert step_cause(hand, Outcome((f"beta[{f}]",), g.q)) == "beta"
    assert step_cause(hand, Outcome((), g.q)) == "solver"
    assert all(c in STOP_CAUSES for c in ("joint-limit", "workspace-edge", "equilibrium-margin", "beta", "solver"))


def test_the_work_of_a_plan_is_capped(monkeypatch) -> None:
    hand = go.load_hand("prototype")
    g = go.initial_grasp(hand, go.Sphere(diameter=0.070))
    d = go.Displacement(translation=(0.200, 0.0, 0.0))  # leaves the workspace at about 22 %
    monkeypatch.setattr(planner, "MAX_FAILED_ATTEMPTS", 3)
    p = go.plan(hand, g, d, MATERIAL, steps=40)
    assert p.status == "failed" and p.stopped_because == "work-cap" and p.failed_attempts == 3
    assert "MAX_FAILED_ATTEMPTS = 3" in p.reason
    p = go.plan(hand, g, d, MATERIAL, steps=40, adaptive=False)  # fixed steps: one failure ends it
    assert p.failed_attempts == 1 and p.stopped_because == "workspace-edge"


def test_an_uncertified_min_beta_change_step_is_kept_only_when_feasible_and_near() -> None:
    class Result:  # the three StepResult fields planner._feasible reads
        def __init__(self, status, violated, q):
            self.status, self.violated, self.q = status, violated, q

    q0 = np.zeros(4)
    near = q0 + 0.5 * planner.FEASIBLE_MOVE
    far = q0 + 2.0 * planner.FEASIBLE_MOVE
    assert planner._feasible(Result("Maximum_Iterations_Exceeded", (), near), q0)
    assert not planner._feasible(Result("Maximum_Iterations_Exceeded", ("position[A]",), near), q0)
    assert not planner._feasible(Result("Maximum_Iterations_Exceeded", (), far), q0)  # another branch
    assert not planner._feasible(Result("casadi_error", (), near), q0)
