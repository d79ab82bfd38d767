"""The planner: every step meets its targets by FK and keeps β; failures end the plan cleanly."""

from __future__ import annotations

import math
import re

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from graspopt.errors import InvalidInput, UnknownMaterial, UnsupportedFingerStructure
from graspopt.interface.report import achieved_motion
from graspopt.model.generator import PROTOTYPE
from graspopt.model.hand import load_hand
from graspopt.model.objects import Displacement, Sphere
from graspopt.planning.planner import (
    DEFAULT_STEP_ANGLE,
    DEFAULT_STEP_LENGTH,
    MAX_FAILED_ATTEMPTS,
    default_steps,
    plan,
)
from graspopt.planning.start import initial_grasp
from graspopt.planning.stops import STOP_CAUSES

from helpers import MATERIALS, beta_by_fk, fk, rodrigues

SETTINGS = settings(derandomize=True, max_examples=40, deadline=None)


def moved(grasp, disp: Displacement, s: float) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """COM and contacts after the fraction s of a displacement, by Rodrigues written here."""
    R = rodrigues(s * disp.rotation_vector)
    t = s * disp.translation
    return grasp.com + t, {f: grasp.com + R @ (grasp.contacts[f] - grasp.com) + t for f in grasp.fingers}


def check_steps(hand, grasp, p, tol: float = 1e-9) -> None:
    assert [s.index for s in p.steps] == list(range(1, len(p.steps) + 1))
    for s in p.steps:
        assert s.fraction == pytest.approx(s.index / p.n_steps, abs=1e-15)
        com, targets = moved(grasp, p.displacement, s.fraction)
        np.testing.assert_allclose(s.com, com, atol=1e-15)
        for f in grasp.fingers:
            np.testing.assert_allclose(s.targets[f], targets[f], atol=1e-14)
            c, _, _ = fk(hand, f, s.q)
            np.testing.assert_allclose(c, targets[f], atol=tol)
            np.testing.assert_allclose(s.contacts[f], c, atol=1e-15)
            assert beta_by_fk(hand, f, s.q, com) == pytest.approx(grasp.betas[f], abs=tol)
            assert abs(s.beta_error[f]) <= tol
        assert hand.within_limits(s.q).all()


small_t = st.floats(-0.008, 0.008)
small_w = st.floats(-0.2, 0.2)


@SETTINGS
@given(
    t=st.tuples(small_t, small_t, small_t),
    # No turn about world x, the line through the contacts at the start: the planner refuses
    # it (two point contacts cannot impose it; see the test below).
    w=st.tuples(st.just(0.0), small_w, small_w),
    steps=st.integers(1, 6),
    obj=st.sampled_from(("sphere", "cube")),
    material=st.sampled_from(MATERIALS),
)
def test_random_small_displacements_meet_targets_and_keep_beta(hand, starts, t, w, steps, obj, material) -> None:
    g = starts[obj]
    d = Displacement(translation=t, rotation_vector=w)
    p = plan(hand, g, d, material, solver="closed-form", steps=steps)
    assert p.status == "ok", p.reason
    assert p.ok and p.failed_step is None and p.reason is None and len(p.steps) == steps == p.n_steps
    check_steps(hand, g, p)
    np.testing.assert_array_equal(p.final_q, p.steps[-1].q)
    trans, rot = achieved_motion(p)
    np.testing.assert_allclose(trans, d.translation, atol=1e-9)
    np.testing.assert_allclose(rot, d.rotation_vector, atol=1e-9)


@pytest.mark.parametrize("w", [(0.1, 0.0, 0.0), (0.05, 0.2, 0.0), (-1e-6, 0.0, 0.1)])
def test_a_turn_about_the_contact_line_is_refused_with_the_nearest_achievable(hand, starts, w) -> None:
    g = starts["sphere"]
    with pytest.raises(
        InvalidInput, match=r"turn about the line through the contacts of 'A' and 'B'.*nearest achievable"
    ):
        plan(hand, g, Displacement(rotation_vector=w), "ecoflex-00-30")
    # Without that component the same motion plans (and nothing is clamped silently).
    rest = np.array(w) * np.array([0.0, 1.0, 1.0])
    assert plan(hand, g, Displacement(rotation_vector=rest), "ecoflex-00-30").ok


def test_zero_displacement_is_one_step_that_stays(hand, starts) -> None:
    g = starts["sphere"]
    p = plan(hand, g, Displacement(), "ecoflex-00-30")
    assert p.ok and p.n_steps == 1 and len(p.steps) == 1
    np.testing.assert_allclose(p.steps[0].q, g.q, atol=1e-12)
    assert p.holds_throughout


@pytest.mark.parametrize(
    "disp",
    [
        Displacement(translation=(0.006, -0.004, 0.005), rotation_vector=(0.0, 0.1, -0.05)),
        Displacement(rotation_vector=(0.0, math.radians(15), 0.0), translation=(0.0, 0.0, 0.010)),
    ],
)
def test_end_pose_is_independent_of_the_step_count(hand, starts, disp) -> None:
    g = starts["sphere"]
    ends = [plan(hand, g, disp, "dragon-skin-30", steps=n) for n in (1, 3, 17)]
    for p in ends:
        assert p.ok, p.reason
    last = [p.steps[-1] for p in ends]
    for s in last[1:]:
        np.testing.assert_allclose(s.com, last[0].com, atol=1e-15)
        for f in g.fingers:
            np.testing.assert_allclose(s.targets[f], last[0].targets[f], atol=1e-15)
            np.testing.assert_allclose(s.contacts[f], last[0].contacts[f], atol=1e-12)
        np.testing.assert_allclose(s.q, last[0].q, atol=1e-9)


def _outside_distance(hand, finger: str, target: np.ndarray) -> float:
    """How far the wrist for a vertical distal link (ω = π/2, pure x translation) is outside L2 + L3."""
    model = hand.model
    data = model.createData()
    q0 = np.zeros(hand.nq)
    pin.framesForwardKinematics(model, data, q0)
    f = hand.finger(finger)
    j2, j3, j4 = (data.oMi[model.getJointId(n)].translation for n in f.joint_names[1:])
    c0 = data.oMf[model.getFrameId(f.contact_frame)].translation
    L2, L3, L4 = (float(np.linalg.norm(b - a)) for a, b in ((j2, j3), (j3, j4), (j4, c0)))
    wrist = target - L4 * np.array([0.0, 0.0, 1.0])
    return float(np.linalg.norm(wrist - j2)) - (L2 + L3)


def test_unreachable_displacement_ends_the_plan_without_raising(hand, starts) -> None:
    g = starts["sphere"]
    d = Displacement(translation=(0.200, 0.0, 0.0))
    p = plan(hand, g, d, "ecoflex-00-30", steps=40, redundancy="fixed-beta", adaptive=False)  # 5 mm a step
    assert p.status == "failed" and not p.ok
    assert p.failed_step is not None and 1 < p.failed_step <= 40
    assert len(p.steps) == p.failed_step - 1
    check_steps(hand, g, p)  # the solved steps are kept, and they are right
    np.testing.assert_array_equal(p.final_q, p.steps[-1].q)
    m = re.search(r"finger '(\w+)': target \(.*\) mm is unreachable, ([0-9.]+) mm outside the workspace", p.reason)
    assert m, p.reason
    finger, distance_mm = m.group(1), float(m.group(2))
    _, targets = moved(g, d, p.failed_step / p.n_steps)
    assert distance_mm == pytest.approx(1e3 * _outside_distance(hand, finger, targets[finger]), abs=6e-4)
    assert distance_mm > 0


def test_adaptive_steps_and_the_min_beta_fallback_reach_further_and_report_it(hand, starts) -> None:
    g = starts["sphere"]
    d = Displacement(translation=(0.200, 0.0, 0.0))
    fixed = plan(hand, g, d, "ecoflex-00-30", steps=40, redundancy="fixed-beta", adaptive=False)
    adaptive = plan(hand, g, d, "ecoflex-00-30", steps=40)
    assert adaptive.status == "failed"
    assert "of the nominal step" in adaptive.reason or "MAX_FAILED_ATTEMPTS" in adaptive.reason
    assert adaptive.stopped_because in STOP_CAUSES and fixed.stopped_because == "workspace-edge"
    assert 0 < adaptive.failed_attempts <= MAX_FAILED_ATTEMPTS
    assert adaptive.fraction_reached > fixed.fraction_reached == fixed.steps[-1].fraction
    fractions = [s.fraction for s in adaptive.steps]
    assert fractions == sorted(fractions) and any(abs(f * 40 - round(f * 40)) > 1e-9 for f in fractions)  # halved
    for s in adaptive.steps:  # contacts on their targets (Pinocchio FK), β deviation reported per step
        _, targets = moved(g, d, s.fraction)
        fk = hand.contact_points(s.q)
        assert max(np.linalg.norm(fk[f] - targets[f]) for f in g.fingers) <= 1e-9
        if s.redundancy == "fixed-beta":
            assert max(abs(v) for v in s.beta_error.values()) <= 1e-9
    assert {s.redundancy for s in adaptive.steps} >= {"fixed-beta"}


def test_failure_at_the_first_step_keeps_the_initial_configuration(hand, starts) -> None:
    g = starts["cube"]
    p = plan(hand, g, Displacement(translation=(0.0, 0.0, 0.3)), "dragon-skin-30", steps=1, adaptive=False)
    assert p.status == "failed" and p.failed_step == 1 and p.steps == ()
    assert p.reason
    np.testing.assert_array_equal(p.final_q, g.q)


def test_bad_inputs_raise(hand, starts) -> None:
    g = starts["sphere"]
    d = Displacement(translation=(0.001, 0.0, 0.0))
    with pytest.raises(InvalidInput, match=r"solver: expected one of auto, closed-form, casadi, got 'newton'"):
        plan(hand, g, d, "dragon-skin-30", solver="newton")
    for bad in (0, -3):
        with pytest.raises(InvalidInput, match=rf"steps: expected an integer >= 1, got {bad}"):
            plan(hand, g, d, "dragon-skin-30", steps=bad)
    for bad in (2.5, True, "3"):  # not rounded or coerced silently
        with pytest.raises(InvalidInput, match=r"steps: expected an integer >= 1, got"):
            plan(hand, g, d, "dragon-skin-30", steps=bad)
    assert plan(hand, g, d, "dragon-skin-30", steps=np.int64(2)).n_steps == 2
    with pytest.raises(InvalidInput, match=r"displacement: expected a graspopt.Displacement, got tuple"):
        plan(hand, g, (0.001, 0.0, 0.0), "dragon-skin-30")
    with pytest.raises(UnknownMaterial, match=r"unknown material 'rubber'; known materials: dragon-skin-30"):
        plan(hand, g, d, "rubber")


def test_closed_form_refuses_a_thumb_like_finger() -> None:
    allegro = load_hand("allegro-right")
    q = allegro.neutral()
    c = allegro.contact_points(q)
    mid = 0.5 * (c["index"] + c["thumb"])
    obj = Sphere(diameter=float(np.linalg.norm(c["index"] - c["thumb"])), com=mid)
    g = initial_grasp(allegro, obj, q=q, fingers=("index", "thumb"))
    with pytest.raises(UnsupportedFingerStructure, match=r"finger 'thumb': joint 'joint_1[2-5]\.0'"):
        plan(allegro, g, Displacement(translation=(0.001, 0.0, 0.0)), "dragon-skin-30", solver="closed-form")


@pytest.mark.parametrize(
    ("t", "w", "expected"),
    [
        ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 1),
        ((0.020, 0.0, 0.0), (0.0, 0.0, 0.0), 20),
        ((0.0, 0.0, 0.015), (0.0, 0.0, 0.0), 15),
        ((0.0, 0.0, 0.0), (0.0, math.radians(15), 0.0), 15),
        ((0.0, 0.0, 0.010), (0.0, math.radians(15), 0.0), 15),
        ((0.003, 0.004, 0.0), (0.0, 0.0, 0.0), 5),
        ((0.0105, 0.0, 0.0), (0.0, 0.0, 0.0), 11),
        ((0.001, 0.0, 0.0), (0.0, 0.0, 0.0), 1),
        ((0.0, 0.0, 0.0), (math.radians(2.5), 0.0, 0.0), 3),
        # float division lands a hair above the integer: 29° / 1° = 29.000000000000004
        ((0.0, 0.0, 0.0), (0.0, 0.0, math.radians(29)), 29),
    ],
)
def test_default_steps(t, w, expected) -> None:
    d = Displacement(translation=t, rotation_vector=w)
    assert default_steps(d) == expected
    assert DEFAULT_STEP_LENGTH == 0.001 and DEFAULT_STEP_ANGLE == pytest.approx(math.pi / 180)


def test_default_step_count_is_used(hand, starts) -> None:
    p = plan(hand, starts["sphere"], Displacement(translation=(0.0, 0.0, 0.004)), "ecoflex-00-50")
    assert p.n_steps == 4 and len(p.steps) == 4 and p.ok


def test_another_opposed_pair_of_a_generated_hand() -> None:
    """Fingers B and D of a four-finger hand face each other along world y: same guarantees."""
    four = load_hand(PROTOTYPE.with_(n_fingers=4, name="four_finger_hand"))
    g = initial_grasp(four, Sphere(), fingers=("B", "D"))
    np.testing.assert_allclose(g.contacts["D"] - g.contacts["B"], [0.0, 0.070, 0.0], atol=1e-12)
    d = Displacement(translation=(0.004, 0.006, -0.003), rotation_vector=(0.1, 0.0, 0.1))
    p = plan(four, g, d, "ecoflex-00-50", steps=4)
    assert p.ok, p.reason
    check_steps(four, g, p)
    trans, rot = achieved_motion(p)
    np.testing.assert_allclose(trans, d.translation, atol=1e-9)
    np.testing.assert_allclose(rot, d.rotation_vector, atol=1e-9)
