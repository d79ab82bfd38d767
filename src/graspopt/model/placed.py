"""Contacts placed on spherical fingertips: the point where the object's surface meets the tip sphere.

A fingertip whose collision geometry is a sphere of radius ρ centred on the contact frame
(:attr:`~graspopt.model.hand.Finger.tip_sphere`; the Allegro's 12 mm ``link_*_tip`` spheres)
touches a flat face with outward normal e at ``c = s − ρ e``, s the sphere's centre, whatever
the fingertip's orientation: the contact point is where the face normal through the centre
meets the sphere, and the contact normal is the face's. This is the standard rigid-body model
of a sphere on a plane (Montana, "The kinematics of contact and grasp", IJRR 7(3), 1988: the
contact point of a sphere on a surface lies along the common normal through its centre).

The fixed-pad model of the paper (a point fixed on the finger, the friction cone about the pad
normal ``s a × d``) only fits a cube if the pad normal itself matches the face normal, which
asks two rows per finger more than a sphere does (the Allegro's 50 mm cube grasp sat on that
bound). With the contact placed on the sphere, the pad's orientation only has to keep the
contact on the sphere's exposed part.

Once placed, the contact stays fixed on the finger during a motion (the paper's sticking
contact, whose small slips the clearance sphere covers): :func:`place_contacts` returns a hand
whose contact frames are those points, each with its normal fixed in the distal joint's frame
(:attr:`~graspopt.model.hand.Finger.contact_normal`), so forward kinematics, the 16-line test,
the planner and every check run on it unchanged.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import replace

import numpy as np
import pinocchio as pin

from ..errors import InvalidInput
from .hand import Hand

__all__ = ["PlacedHand", "place_contacts"]

#: How far a placed contact may lie from its tip sphere [m] (rounding only).
ON_SPHERE = 1e-9


class PlacedHand(Hand):
    """A hand whose contacts were placed on its tip spheres (:func:`place_contacts`).

    Attributes:
        original: The hand the contacts were placed on (same joints, same ``q``).
    """

    original: Hand


def place_contacts(hand: Hand, q: object, normals: Mapping[str, np.ndarray]) -> PlacedHand:
    """The hand with each named finger's contact at ``s + ρ u`` on its tip sphere, u its normal.

    Args:
        hand: The hand (a :class:`PlacedHand` is placed from its original).
        q: The configuration the normals are given at [rad].
        normals: Finger -> unit contact normal u at ``q``, world frame, pointing from the tip
            sphere's centre into the object (−e on a face of outward normal e).

    Returns:
        A :class:`PlacedHand`: a copy of the model with a frame ``<finger>_placed_contact`` on
        each named finger's distal joint at ``s + ρ u``, and that finger's ``contact_normal`` =
        u in the distal joint's frame; the other fingers as they were.

    Raises:
        InvalidInput: a finger whose tip is not a sphere on its contact frame, or a normal that
            is not a finite unit vector (3,).
    """
    base = hand.original if isinstance(hand, PlacedHand) else hand
    qq = base.check_q(q)
    model = pin.Model(base.model)
    data = model.createData()
    pin.framesForwardKinematics(model, data, qq)
    fingers = []
    for f in base.fingers:
        if f.name not in normals:
            fingers.append(f)
            continue
        if not f.tip_sphere:
            raise InvalidInput(
                f"normals[{f.name!r}]: finger {f.name!r} has no collision sphere on its contact frame "
                f"({f.tip_radius_source}); only spherical fingertips take a placed contact"
            )
        u = np.asarray(normals[f.name], dtype=float)
        if u.shape != (3,) or not np.isfinite(u).all() or abs(float(np.linalg.norm(u)) - 1.0) > 1e-9:
            raise InvalidInput(f"normals[{f.name!r}]: expected a finite unit vector (3,), got {normals[f.name]!r}")
        joint = data.oMi[f.distal_joint]
        centre = data.oMf[f.contact_frame_id].translation
        local = joint.rotation.T @ (centre + f.tip_radius * u - joint.translation)
        name = f"{f.name}_placed_contact"
        frame = pin.Frame(name, f.distal_joint, f.contact_frame_id, pin.SE3(np.eye(3), local), pin.FrameType.OP_FRAME)
        fid = int(model.addFrame(frame))
        normal = joint.rotation.T @ u
        fingers.append(
            replace(
                f, contact_frame=name, contact_frame_id=fid, tip_sphere=False, contact_normal=tuple(normal.tolist())
            )
        )
    out = PlacedHand(model, fingers, base.urdf, base.locked, None)
    out.original = base
    return out
