"""Contacts placed on the tip spheres (graspopt.model.placed), against Pinocchio FK and CasADi."""

from __future__ import annotations

from pathlib import Path

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

import graspopt as go
from graspopt.contact.fingertips import contact_frames
from graspopt.model.placed import PlacedHand, place_contacts
from graspopt.model.tips import sphere_at_contact
from graspopt.solvers.nlp.expressions import _finger_sx

TRIFINGER = Path(__file__).resolve().parents[1] / "data" / "trifinger_pro" / "trifingerpro.urdf"
RHO = 0.012  # the Allegro's link_*_tip collision sphere radius [m] (example-robot-data URDF)


def _random_q(hand, rng):
    return hand.lower + rng.random(hand.nq) * (hand.upper - hand.lower)


def _unit(rng):
    v = rng.normal(size=3)
    return v / np.linalg.norm(v)


def test_every_allegro_tip_is_a_sphere_on_its_contact_frame_and_the_trifinger_is_not(allegro):
    assert all(f.tip_sphere for f in allegro.fingers)
    tri = go.load_hand(TRIFINGER, tips={f"f{k}": f"finger_tip_link_{k}" for k in (0, 120, 240)})
    assert not any(f.tip_sphere for f in tri.fingers)
    assert not sphere_at_contact(allegro.model, allegro.finger("index").contact_frame_id, {})  # no geometry given


def test_placed_contact_is_on_the_tip_sphere_and_moves_with_the_finger_by_pinocchio_fk(allegro):
    rng = np.random.default_rng(7)
    for _ in range(5):
        q0 = _random_q(allegro, rng)
        normals = {"index": _unit(rng), "thumb": _unit(rng)}
        placed = place_contacts(allegro, q0, normals)
        assert isinstance(placed, PlacedHand) and placed.original is allegro and placed.nq == allegro.nq
        data0, data = allegro.model.createData(), placed.model.createData()
        for q in (q0, _random_q(allegro, rng)):
            pin.framesForwardKinematics(allegro.model, data0, q)
            pin.framesForwardKinematics(placed.model, data, q)
            for f, u0 in normals.items():
                fo, po = allegro.finger(f), placed.finger(f)
                j = fo.distal_joint
                # the normal turns with the distal joint: R_j(q) R_j(q0)^T u0
                d0 = allegro.model.createData()
                pin.framesForwardKinematics(allegro.model, d0, q0)
                turn = data0.oMi[j].rotation @ d0.oMi[j].rotation.T
                u = turn @ u0
                centre = data0.oMf[fo.contact_frame_id].translation
                assert np.allclose(data.oMf[po.contact_frame_id].translation, centre + RHO * u, atol=1e-12)
                c, d, n = placed.tip_geometry(q, [f])[f]
                assert np.allclose(n, u, atol=1e-12) and abs(float(d @ n)) < 1e-12
                assert np.allclose(c, centre + RHO * u, atol=1e-12)
            # the other fingers keep their contact frames
            assert np.allclose(placed.contact_points(q)["middle"], allegro.contact_points(q)["middle"], atol=0)


def test_placed_contact_frames_agree_batched_symbolic_and_numeric(allegro):
    rng = np.random.default_rng(11)
    placed = place_contacts(allegro, _random_q(allegro, rng), {"index": _unit(rng)})
    qs = np.stack([_random_q(allegro, rng) for _ in range(6)])
    batch = contact_frames(placed, qs, ("index",))["index"]
    qsym = ca.SX.sym("q", allegro.nq)
    g = _finger_sx(placed, placed.finger("index"), qsym)
    fun = ca.Function("placed", [qsym], [g.c, g.d, g.n])
    for k, q in enumerate(qs):
        c, d, n = placed.tip_geometry(q, ["index"])["index"]
        assert np.allclose(batch.point[k], c, atol=1e-12) and np.allclose(batch.normal[k], n, atol=1e-12)
        assert np.allclose(batch.tangent1[k], d, atol=1e-12)
        cs, ds, ns = (np.array(v).reshape(-1) for v in fun(q))
        assert np.allclose(cs, c, atol=1e-12) and np.allclose(ds, d, atol=1e-12) and np.allclose(ns, n, atol=1e-12)
    assert not placed.is_paper_structured("index") and placed.is_paper_structured("middle")


def test_place_contacts_refuses_what_it_cannot_place(allegro):
    tri = go.load_hand(TRIFINGER, tips={f"f{k}": f"finger_tip_link_{k}" for k in (0, 120, 240)})
    with pytest.raises(go.InvalidInput, match="no collision sphere on its contact frame"):
        place_contacts(tri, tri.neutral(), {"f0": np.array([1.0, 0.0, 0.0])})
    with pytest.raises(go.InvalidInput, match="finite unit vector"):
        place_contacts(allegro, allegro.neutral(), {"index": np.array([1.0, 1.0, 0.0])})
    with pytest.raises(go.InvalidInput, match="finite unit vector"):
        place_contacts(allegro, allegro.neutral(), {"index": np.array([np.nan, 0.0, 0.0])})


def test_a_placed_grasp_names_grasp_hand_where_the_original_hand_cannot_take_it(allegro):
    from graspopt.model.grasp import assemble_grasp, check_grasp, hand_of

    q = allegro.neutral()
    placed = place_contacts(allegro, q, {"index": np.array([1.0, 0.0, 0.0])})
    g = assemble_grasp(placed, go.Sphere(diameter=0.06).moved_to((0.2, 0.0, 0.1)), q, ("index", "thumb"))
    assert hand_of(allegro, g) is placed and hand_of(placed, g) is placed
    other = go.load_hand("allegro-right")  # the same URDF loaded again: not the hand the contacts were placed on
    assert hand_of(other, g) is other
    with pytest.raises(go.InvalidInput, match="pass grasp.hand"):
        check_grasp(allegro, g)
