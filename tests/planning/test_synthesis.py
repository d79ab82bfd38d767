"""graspopt.synthesize_grasp: grasps found by optimisation, checked by independent paths.

Independent paths: Pinocchio forward kinematics (contacts, pad normals from the last joint's
axis), the object's surface written here, and the 16-line test of graspopt.contact.cones on
frames built here.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

import graspopt as go
from graspopt.contact.cones import pair_equilibrium
from graspopt.contact.frames import ContactFrame
from graspopt.contact.materials import resolve_contact
from graspopt.planning.synthesis.synthesize import FACING_TOLERANCE, LIMIT_MARGIN

MATERIAL = "ecoflex-00-30"


def _fk_frames(hand, q, fingers):
    """Contact point, pad normal and distal direction per finger by Pinocchio FK."""
    model, data = hand.model, hand.model.createData()
    pin.framesForwardKinematics(model, data, q)
    out = {}
    for f in fingers:
        fo = hand.finger(f)
        j = fo.joint_ids[-1]
        c = data.oMf[fo.contact_frame_id].translation.copy()
        d = c - data.oMi[j].translation
        d /= np.linalg.norm(d)
        axis = model.joints[j].extract().shortname()[-1].lower()  # JointModelR{X,Y,Z}
        a = data.oMi[j].rotation[:, "xyz".index(axis)] if axis in "xyz" else None
        n = np.cross(a, d)
        out[f] = (c, n / np.linalg.norm(n), d)
    return out


def _check_grasp(hand, grasp, obj_kind):
    frames = _fk_frames(hand, grasp.q, grasp.fingers)
    obj = grasp.obj
    for c, n, _ in frames.values():
        if obj_kind == "sphere":
            assert abs(np.linalg.norm(c - obj.com) - obj.diameter / 2) <= 1e-8
            inward = (obj.com - c) / np.linalg.norm(obj.com - c)
        else:
            local = obj.rotation.T @ (c - obj.com)
            k = int(np.argmax(np.abs(local)))
            assert abs(abs(local[k]) - obj.size / 2) <= 1e-8  # on a face ...
            assert np.all(np.abs(np.delete(local, k)) < obj.size / 2)  # ... inside its edges
            inward = -np.sign(local[k]) * obj.rotation[:, k]
        assert math.acos(min(1.0, float(n @ inward))) <= FACING_TOLERANCE + 1e-6
    idx = [i for f in grasp.fingers for i in hand.finger(f).q_indices]
    lo, hi = hand.lower[idx], hand.upper[idx]
    delta = LIMIT_MARGIN * (hi - lo)
    assert np.all(grasp.q[idx] >= lo + delta - 1e-9) and np.all(grasp.q[idx] <= hi - delta + 1e-9)
    contact = resolve_contact(MATERIAL)
    a, b = (ContactFrame(*frames[f]) for f in grasp.fingers)
    eq = pair_equilibrium(a, b, contact.friction_coefficient, contact.clearance_radius)
    assert eq.holds and float(eq.margin) == pytest.approx(grasp.synthesis.margin, abs=1e-12)


def test_allegro_grasps_are_on_the_surface_facing_it_within_limits_and_in_equilibrium(allegro):
    g = go.synthesize_grasp(allegro, go.Sphere(diameter=0.060), MATERIAL, fingers=("index", "thumb"))
    _check_grasp(allegro, g, "sphere")
    assert g.synthesis.fingers == ("index", "thumb") and g.synthesis.margin > math.radians(5)
    _outside(allegro, g)


def _outside(allegro, g):
    # no part of the fingers through the object: joint origins outside (Pinocchio FK)
    data = allegro.model.createData()
    pin.forwardKinematics(allegro.model, data, g.q)
    for f in g.fingers:
        for j in allegro.finger(f).joint_ids[:-1]:
            assert float(g.obj.surface_distance(data.oMi[j].translation)) >= 0.002 - 1e-7


def test_allegro_cube_contacts_lie_where_the_faces_meet_the_tip_spheres(allegro):
    """The cube grasp's contacts by Pinocchio FK: on the 12 mm tip sphere, along the face normal,
    on the sphere's exposed quarter, in equilibrium about the face normals, and planned on."""
    cube = go.Cube(size=0.050)
    g = go.synthesize_grasp(allegro, cube, MATERIAL, fingers=("thumb", "ring"))
    assert g.hand.original is allegro and g.synthesis.room > 0 and g.synthesis.margin > math.radians(5)
    pads = _fk_frames(allegro, g.q, g.fingers)  # the tip spheres' centres and the fixed pads
    data = g.hand.model.createData()
    pin.framesForwardKinematics(g.hand.model, data, g.q)
    frames = []
    for f in g.fingers:
        centre, n_pad, d = pads[f]
        c = data.oMf[g.hand.finger(f).contact_frame_id].translation
        assert abs(float(np.linalg.norm(c - centre)) - 0.012) <= 1e-12  # on the tip sphere
        local = g.obj.rotation.T @ (c - g.obj.com)
        k = int(np.argmax(np.abs(local)))
        assert abs(abs(local[k]) - cube.size / 2) <= 1e-8 and np.all(np.abs(np.delete(local, k)) < cube.size / 2)
        inward = -np.sign(local[k]) * g.obj.rotation[:, k]
        assert np.allclose((c - centre) / 0.012, inward, atol=1e-7)  # along the face normal
        assert float(inward @ d) >= -1e-9 and float(inward @ n_pad) >= -1e-9  # beyond the link, pad side
        t1 = d - (d @ inward) * inward
        frames.append(ContactFrame(c, inward, t1 / np.linalg.norm(t1)))
    contact = resolve_contact(MATERIAL)
    eq = pair_equilibrium(*frames, contact.friction_coefficient, contact.clearance_radius)
    assert eq.holds and float(eq.margin) == pytest.approx(g.synthesis.margin, abs=1e-9)
    _outside(allegro, g)
    disp = go.Displacement(translation=(0.0, 0.0, 0.005))
    p = go.plan(allegro, g, disp, MATERIAL)  # planned on the grasp's placed contacts
    assert p.ok
    for s in p.steps:
        pin.framesForwardKinematics(g.hand.model, data, s.q)
        for f in g.fingers:
            target = disp.fraction(s.fraction).apply(g.contacts[f], g.com)
            assert np.linalg.norm(data.oMf[g.hand.finger(f).contact_frame_id].translation - target) <= 1e-6


def test_prototype_synthesis_meets_the_checks_and_is_deterministic(proto):
    g1 = go.synthesize_grasp(proto, go.Sphere(diameter=0.070), MATERIAL, seed=3)
    g2 = go.synthesize_grasp(proto, go.Sphere(diameter=0.070), MATERIAL, seed=3)
    _check_grasp(proto, g1, "sphere")
    assert np.array_equal(g1.q, g2.q) and np.array_equal(g1.com, g2.com)
    assert g1.synthesis.why.startswith("A+B")


def test_best_pair_is_chosen_and_explained(allegro):
    g = go.synthesize_grasp(allegro, go.Sphere(diameter=0.060), MATERIAL)
    rep = g.synthesis
    assert "thumb" in rep.fingers  # only the thumb opposes the other fingers
    assert len(rep.pairs) == 6 and rep.pairs[0].fingers == rep.fingers and rep.pairs[0].reason.startswith("chosen")
    solved = [o for o in rep.pairs if o.found]
    assert all(rep.measure >= o.measure for o in solved)
    assert rep.why.startswith("+".join(rep.fingers))


def test_impossible_objects_and_fingers_raise_named_errors(allegro, proto):
    with pytest.raises(go.GraspNotFound, match="too big: make it smaller than") as info:
        go.synthesize_grasp(allegro, go.Sphere(diameter=0.5), MATERIAL)
    assert info.value.hint.startswith("the object is too big")
    with pytest.raises(go.GraspNotFound, match="too small"):
        go.synthesize_grasp(proto, go.Sphere(diameter=0.005), MATERIAL)
    with pytest.raises(go.GraspNotFound, match="index\\+middle") as info:
        go.synthesize_grasp(allegro, go.Sphere(diameter=0.060), MATERIAL, fingers=("index", "middle"))
    assert math.isfinite(info.value.residual) and info.value.residual > 1e-8


def test_bad_arguments_raise_invalid_input(allegro):
    s = go.Sphere(diameter=0.06)
    with pytest.raises(go.InvalidInput, match="two fingers or more, at most 4, got 1"):
        go.synthesize_grasp(allegro, s, MATERIAL, fingers=("index",))
    with pytest.raises(go.InvalidInput, match="more than once"):
        go.synthesize_grasp(allegro, s, MATERIAL, fingers=("index", "index"))
    with pytest.raises(go.InvalidInput, match="Sphere or"):
        go.synthesize_grasp(allegro, object(), MATERIAL)
    with pytest.raises(go.InvalidInput, match="seed"):
        go.synthesize_grasp(allegro, s, MATERIAL, seed=-1)
    with pytest.raises(go.InvalidInput, match="min_margin"):
        go.synthesize_grasp(allegro, s, MATERIAL, min_margin=1.0)
    with pytest.raises(go.UnknownMaterial):
        go.synthesize_grasp(allegro, s, "rubber?")


def test_a_hand_with_one_finger_is_refused_with_the_fix():
    hand = go.load_hand("prototype", tips={"A": "A_contact"})
    with pytest.raises(go.HandModelError, match="two fingers or more.*tips="):
        go.synthesize_grasp(hand, go.Sphere(diameter=0.06), MATERIAL)


def test_a_finger_without_a_pad_normal_is_refused_naming_it():
    from graspopt.model.generator import hand_urdf

    text = hand_urdf()
    i = text.index('<joint name="A_contact_joint"')
    head, tail = text[:i], text[i:]
    # the tip on the last joint's axis (y): the pad normal a x d is undefined
    tail = tail.replace('<origin xyz="0.0 0.0 0.03"', '<origin xyz="0.0 0.03 0.0"', 1)
    hand = go.load_hand(head + tail)
    with pytest.raises(go.HandModelError, match="grasp synthesis cannot use finger 'A'.*distal link"):
        go.synthesize_grasp(hand, go.Sphere(diameter=0.06), MATERIAL)


def test_an_impossible_motion_is_a_plan_status_with_a_reason_never_nan(allegro):
    g = go.synthesize_grasp(allegro, go.Sphere(diameter=0.060), MATERIAL, fingers=("index", "thumb"))
    p = go.plan(allegro, g, go.Displacement(translation=(0.0, 0.0, 0.3)), MATERIAL, steps=3)
    assert p.status == "failed" and p.reason and 0.0 <= p.fraction_reached < 1.0
    assert all(np.isfinite(s.q).all() and math.isfinite(float(s.equilibrium.margin)) for s in p.steps)
    assert p.best_partial is None or np.isfinite(p.best_partial).all()


@pytest.mark.parametrize("seed", range(6))
def test_the_partial_sort_of_the_starts_is_numpys_stable_sort(seed) -> None:
    from graspopt.planning.synthesis.starts import _best_first

    rng = np.random.default_rng(seed)
    score = rng.random(20_000)
    if seed % 2:
        score = np.round(score, 2)  # many ties: broken by index, as the stable sort does
    k = int(rng.integers(1, 3000))
    assert np.array_equal(np.array(list(_best_first(score, k))), np.argsort(score, kind="stable"))
