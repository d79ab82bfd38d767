"""The analytic θ1 formula's premises at any grasp, against Pinocchio and the continuation.

The premises (planning/domain.py): the pad normal and the holding lines lie in the plane
perpendicular to the yaw axis (tilts), and the contact's distance from that axis (the lever
its sideways travel scales with). Checked against the yaw axis taken from Pinocchio's joint
Jacobian (not from ``Hand.finger_axes``), on the paper's start and on seeded synthesised
grasps of the prototype and of the Allegro, and against the continuation domain.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

import graspopt as go
from graspopt.contact.cones import pair_equilibrium
from graspopt.contact.fingertips import contact_frames
from graspopt.contact.materials import resolve_contact
from graspopt.planning.continuation import DEFAULT_TOLERANCE, continuation_domain
from graspopt.planning.domain import ANALYTIC_MAX_TILT, analytic_domain, analytic_premise

MATERIAL = "ecoflex-00-30"


@pytest.fixture(scope="module")
def grasps(proto, allegro):  # noqa: ANN001, ANN201
    """name -> (hand, grasp): the paper's start, and synthesised grasps (seed 0)."""
    return {
        "start": (proto, go.initial_grasp(proto, go.Sphere(diameter=0.070))),
        "proto-synth": (proto, go.synthesize_grasp(proto, go.Sphere(diameter=0.070), MATERIAL, seed=0)),
        "allegro": (
            allegro,
            go.synthesize_grasp(allegro, go.Sphere(diameter=0.060), MATERIAL, fingers=("thumb", "middle"), seed=0),
        ),
    }


def pinocchio_premise(hand, grasp, finger: str, other: str) -> tuple[float, float, float]:  # noqa: ANN001
    """(normal tilt, line tilt [rad], lever [m]) with the yaw axis from Pinocchio's Jacobian."""
    model, data = hand.model, hand.model.createData()
    f = hand.finger(finger)
    pin.computeJointJacobians(model, data, grasp.q)
    pin.framesForwardKinematics(model, data, grasp.q)
    jac = pin.getJointJacobian(model, data, f.joint_ids[0], pin.LOCAL_WORLD_ALIGNED)
    axis = jac[3:, model.joints[f.joint_ids[0]].idx_v]
    axis = axis / np.linalg.norm(axis)
    origin = data.oMi[f.joint_ids[0]].translation
    c = data.oMf[f.contact_frame_id].translation
    arm = c - origin
    lever = float(np.linalg.norm(np.cross(axis, arm)))
    n = hand.pad_normal(finger, grasp.q)
    normal_tilt = math.asin(min(1.0, abs(float(n @ axis))))
    contact = resolve_contact(MATERIAL)
    frames = contact_frames(hand, grasp.q, (finger, other))
    eq = pair_equilibrium(frames[finger], frames[other], contact.friction_coefficient, contact.clearance_radius)
    lines = eq.differences[np.asarray(eq.holding)]
    tilts = [math.asin(min(1.0, abs(float(v @ axis)) / float(np.linalg.norm(v)))) for v in lines]
    return normal_tilt, max(tilts, default=0.0), lever


@pytest.mark.parametrize("name", ["start", "proto-synth", "allegro"])
def test_premise_agrees_with_pinocchio(grasps, name: str) -> None:  # noqa: ANN001
    hand, grasp = grasps[name]
    for finger in grasp.fingers:
        if not hand.is_paper_structured(finger):
            continue
        other = next(o for o in grasp.fingers if o != finger)
        got = analytic_premise(hand, grasp, MATERIAL, finger)
        want = pinocchio_premise(hand, grasp, finger, other)
        # two FK paths of the same chain: rounding only (1e-12 rad, 1e-12 m)
        np.testing.assert_allclose([got.normal_tilt, got.line_tilt, got.lever], want, atol=1e-12)
        assert analytic_domain(hand, grasp, MATERIAL, finger).premise == got


def test_paper_start_meets_the_premises(grasps) -> None:  # noqa: ANN001
    hand, grasp = grasps["start"]
    p = analytic_premise(hand, grasp, MATERIAL, "A")
    assert p.normal_tilt <= 1e-12 and p.applicable
    # the corner lines leave the plane by the clearance box's height: about γ0-sized (7.65°)
    assert 0.0 < p.line_tilt < ANALYTIC_MAX_TILT
    assert p.lever == pytest.approx(0.040, abs=1e-12)  # the contact sits 40 mm in front of the yaw axis


def test_the_allegro_breaks_the_premises_and_the_formula_contradicts_itself(grasps) -> None:  # noqa: ANN001
    """The Allegro's yaw (abduction) axis runs nearly along the pad normal at its sphere grasp:
    the projected angles are meaningless, so the formula's main domain even misses θ1 = 0 where
    the grasp holds; the flag says so, and the continuation (which contains 0) answers."""
    hand, grasp = grasps["allegro"]
    a = analytic_domain(hand, grasp, MATERIAL, "middle")
    assert not a.applicable and a.premise.normal_tilt > math.radians(45.0)
    assert go.equilibrium(hand, grasp.q, MATERIAL, fingers=grasp.fingers).holds
    assert not a.main_contains(0.0)  # what the formula gives where its premises fail
    c = continuation_domain(hand, grasp, MATERIAL, "middle", include_sub=False)
    assert c.main[0] < 0.0 < c.main[1] and c.main[1] - c.main[0] < math.radians(30.0)


@pytest.mark.parametrize("name", ["start", "proto-synth"])
def test_where_applicable_the_formula_bounds_the_continuation(grasps, name: str) -> None:  # noqa: ANN001
    """Where its premises hold, the formula neglects only the contact's sideways travel
    (lever·δ), which tilts the lines against the partner's cone too: measured, the continuation
    domain lies inside the analytic one (to the bisection tolerance) on these grasps, and the
    contact's travel is what separates them (prototype: ±42° vs ±23.76°, lever 40 mm)."""
    hand, grasp = grasps[name]
    for finger in grasp.fingers:
        a = analytic_domain(hand, grasp, MATERIAL, finger)
        assert a.applicable, a.premise
        assert a.main_contains(0.0) and a.sub_contains(0.0)
        c = continuation_domain(hand, grasp, MATERIAL, finger, include_sub=False)
        assert a.main[0] - DEFAULT_TOLERANCE <= c.main[0] < 0.0 < c.main[1] <= a.main[1] + DEFAULT_TOLERANCE
        assert min(a.main[1] - c.main[1], c.main[0] - a.main[0]) > math.radians(5.0)  # the travel matters
