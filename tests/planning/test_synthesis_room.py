"""Motion room in grasp synthesis: every contact keeps reach ±room along each world axis.

Independent paths: Pinocchio forward kinematics (written here) of the auxiliary configurations
the synthesis returns, and the closed form (graspopt.closed_form) moving the Allegro's thumb
contact 5 mm along each axis from the synthesised grasp.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

import graspopt as go
from graspopt.contact.materials import resolve_contact
from graspopt.planning.synthesis.problem import ROOM_DIRECTIONS
from graspopt.planning.synthesis.synthesize import LIMIT_MARGIN, MOTION_MARGIN, ROOM, _problem

MATERIAL = "ecoflex-00-30"
SPHERE = go.Sphere(diameter=0.060)


def _contact_fk(hand, q, finger):
    model, data = hand.model, hand.model.createData()
    pin.framesForwardKinematics(model, data, q)
    return data.oMf[hand.finger(finger).contact_frame_id].translation.copy()


@pytest.fixture(scope="module")
def room_grasp(allegro):
    # index+thumb: the pair fingers=None chooses (with the room NLP's warm start; middle+thumb kept
    # the room before it, and now falls back to the grasp without room)
    return go.synthesize_grasp(allegro, SPHERE, MATERIAL, fingers=("index", "thumb"), room=ROOM)


def test_every_auxiliary_target_is_reached_by_pinocchio_fk_within_the_limit_margin(allegro, room_grasp):
    g, rep = room_grasp, room_grasp.synthesis
    assert rep.room == ROOM and set(rep.room_q) == {"index", "thumb"}
    assert "room" in rep.why
    lo, hi = allegro.lower, allegro.upper
    delta = LIMIT_MARGIN * (hi - lo)
    for f, qs in rep.room_q.items():
        assert qs.shape == (len(ROOM_DIRECTIONS), allegro.nq)
        c = _contact_fk(allegro, g.q, f)
        own = list(allegro.finger(f).q_indices)
        others = np.setdiff1d(np.arange(allegro.nq), own)
        for e, qk in zip(ROOM_DIRECTIONS, qs, strict=True):
            assert np.linalg.norm(_contact_fk(allegro, qk, f) - (c + ROOM * e)) <= 1e-7
            assert np.all(qk[own] >= lo[own] + delta[own] - 1e-9) and np.all(qk[own] <= hi[own] - delta[own] + 1e-9)
            assert np.array_equal(qk[others], g.q[others])  # only the finger's own joints move


def _move_contact(hand, q0, finger, target, iters=200):
    """Damped least squares on Pinocchio's frame Jacobian, from q0, inside the joint limits."""
    model, data = hand.model, hand.model.createData()
    fid = hand.finger(finger).contact_frame_id
    cols = [int(model.joints[j].idx_v) for j in hand.finger(finger).joint_ids]
    q = np.array(q0, dtype=float)
    for _ in range(iters):
        pin.framesForwardKinematics(model, data, q)
        err = target - data.oMf[fid].translation
        if np.linalg.norm(err) <= 1e-10:
            break
        jac = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)[:3, cols]
        step = jac.T @ np.linalg.solve(jac @ jac.T + 1e-8 * np.eye(3), err)
        q[cols] = np.clip(q[cols] + step, hand.lower[cols], hand.upper[cols])
    return q


def test_the_allegro_thumb_moves_5_mm_along_each_axis_from_the_grasp(allegro, room_grasp):
    """From the synthesised grasp itself (not the witnesses), a local solver reaches c ± 5 mm."""
    g = room_grasp
    c = _contact_fk(allegro, g.q, "thumb")
    for e in ROOM_DIRECTIONS:
        q = _move_contact(allegro, g.q, "thumb", c + ROOM * e)
        assert np.linalg.norm(_contact_fk(allegro, q, "thumb") - (c + ROOM * e)) <= 1e-7
        assert np.all(q >= allegro.lower) and np.all(q <= allegro.upper)


def test_without_room_the_allegro_thumb_cannot_move_along_every_axis(allegro):
    """The check above can fail: the grasp synthesised without room misses some direction."""
    g = go.synthesize_grasp(allegro, SPHERE, MATERIAL, fingers=("middle", "thumb"), room=0.0)
    c = _contact_fk(allegro, g.q, "thumb")
    misses = [
        np.linalg.norm(_contact_fk(allegro, _move_contact(allegro, g.q, "thumb", c + ROOM * e), "thumb") - c - ROOM * e)
        for e in ROOM_DIRECTIONS
    ]
    assert max(misses) > 1e-6


def test_room_off_builds_no_auxiliary_variables_and_returns_none(allegro):
    contact = resolve_contact(MATERIAL)
    small = _problem(allegro, ("index", "thumb"), "sphere", contact, 3, False)
    large = _problem(allegro, ("index", "thumb"), "sphere", contact, 3, True)
    n_room = sum(1 for r in large.row_names if r.startswith("room["))
    assert not any(r.startswith("room[") for r in small.row_names)
    assert n_room == 2 * 6 * 3 and len(large.row_names) == len(small.row_names) + n_room
    assert large.aux_indices and not small.aux_indices


def test_room_that_no_grasp_keeps_falls_back_to_the_grasp_without_it_and_says_so(proto):
    g = go.synthesize_grasp(proto, go.Sphere(diameter=0.070), MATERIAL, room=0.09, seed=3)
    assert g.synthesis.room == 0.0 and g.synthesis.room_q == {}
    assert "no grasp keeps 90 mm of motion room" in g.synthesis.why and "without room" in g.synthesis.why


@pytest.mark.parametrize("bad", [-0.001, 0.5, float("nan"), True, "5mm"])
def test_bad_room_is_invalid_input(allegro, bad):
    with pytest.raises(go.InvalidInput, match="room"):
        go.synthesize_grasp(allegro, SPHERE, MATERIAL, room=bad)


def test_the_room_grasp_keeps_the_motion_margin_by_the_16_line_test(allegro, room_grasp):
    g = room_grasp
    eq = go.equilibrium(allegro, g.q, MATERIAL, fingers=g.fingers)  # the independent path
    assert eq.holds and float(eq.margin) >= MOTION_MARGIN - 1e-9 and g.synthesis.room == ROOM
    assert f"{math.degrees(MOTION_MARGIN):g} deg of margin" in g.synthesis.why
    more = math.radians(8.0)
    g = go.synthesize_grasp(allegro, SPHERE, MATERIAL, fingers=("middle", "thumb"), motion_margin=more)
    margin = float(go.equilibrium(allegro, g.q, MATERIAL, fingers=g.fingers).margin)
    assert margin >= more - 1e-9 if g.synthesis.room > 0 else "without room" in g.synthesis.why


def test_a_motion_margin_no_grasp_keeps_falls_back_to_the_grasp_with_min_margin(proto):
    lam = resolve_contact(MATERIAL).friction_angle  # within 1e-4 rad of λ: below the smooth test's 0.1°
    g = go.synthesize_grasp(proto, go.Sphere(diameter=0.070), MATERIAL, motion_margin=lam - 1e-4, seed=3)
    assert g.synthesis.room == 0.0 and "without room" in g.synthesis.why
    assert go.equilibrium(proto, g.q, MATERIAL, fingers=g.fingers).holds


@pytest.mark.parametrize("bad", [-0.1, 1.0, float("nan"), True])
def test_bad_motion_margin_is_invalid_input(allegro, bad):
    with pytest.raises(go.InvalidInput, match="motion_margin"):
        go.synthesize_grasp(allegro, SPHERE, MATERIAL, motion_margin=bad)


def test_the_room_nlp_warm_starts_on_the_rows_of_the_nlp_without_room(allegro):
    contact = resolve_contact(MATERIAL)
    small = _problem(allegro, ("index", "thumb"), "sphere", contact, 3, False)
    large = _problem(allegro, ("index", "thumb"), "sphere", contact, 3, True)
    assert tuple(np.array(large.row_names)[large._shared_rows]) == small.row_names  # the multipliers' rows


def test_a_room_grasp_is_the_same_from_a_fresh_hand_and_the_same_seed(room_grasp):
    fresh = go.load_hand("allegro-right")
    again = go.synthesize_grasp(fresh, SPHERE, MATERIAL, fingers=("index", "thumb"), room=ROOM)
    assert np.array_equal(again.q, room_grasp.q) and np.array_equal(again.com, room_grasp.com)
    assert again.synthesis.measure == room_grasp.synthesis.measure and again.synthesis.room == ROOM
    for f, qs in again.synthesis.room_q.items():
        assert np.array_equal(qs, room_grasp.synthesis.room_q[f])
