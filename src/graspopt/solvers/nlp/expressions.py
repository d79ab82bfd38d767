"""The per-finger CasADi expressions of the NLP, from :mod:`graspopt.model.symbolic` (world frame W).

The contact point ``c``, the unit distal direction ``d`` and the pad normal ``n`` as functions
of the hand configuration (:mod:`graspopt.solvers.nlp` gives the definitions), the β error, and the
numeric contact frame the cone lines are selected with.

**The fixed-β constraint** is written as ::

    atan2( sin β1 (d·u) + cos β1 (n·u) ,  cos β1 (d·u) − sin β1 (n·u) )  =  0 ... (*)

with the first argument negated, i.e. ``atan2(sin(β − β1), cos(β − β1)) = 0`` scaled by the
in-plane length ``ρ = |u projected on (d, n)|`` in both arguments. Why this form:

- its value is the β error wrapped to (−π, π] in radians, the very quantity the planner
  checks, so the solver's feasibility tolerance and the report mean the same thing;
- the spurious root of the bare equality ``sin β1 (d·u) + cos β1 (n·u) = 0`` (β = β1 + π, u
  pointing the other way along the same line) is *not* a root of (*) (its value there is
  ±π), so no extra half-plane inequality is needed;
- it is analytic everywhere except on the half line ``cos(β − β1) < 0, sin(β − β1) = 0``,
  which lies π away from the feasible set; ``tests/test_nlp.py`` checks it against the
  bare-equality-plus-half-plane form and against :func:`graspopt.model.grasp.beta`.

The definition needs no finger structure: for a paper-structured finger (d, n) span the
finger plane and β is the paper's angle between L4 and the contact-to-COM vector; for any
other finger (the Allegro thumb, whose joints do not have the paper's structure) it keeps the
distal link's angle to the contact-to-COM vector *in the plane the last joint moves the link
in* (u projected on that plane). It degenerates only where u is normal to that plane (ρ = 0).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
import pinocchio as pin

from ...contact.frames import ContactFrame
from ...errors import InvalidInput
from ...model.chain import frame_chain
from ...model.hand import Finger, Hand
from ...model.structure import joint_axis
from ...model.symbolic import frame_placement_sx


def _joint_frame_id(model: pin.Model, joint_id: int) -> int:
    """The id of the JOINT frame Pinocchio attaches to a joint (placement = the joint's)."""
    for i, fr in enumerate(model.frames):
        if fr.type == pin.FrameType.JOINT and fr.parentJoint == joint_id:
            return i
    raise InvalidInput(f"joint {model.names[joint_id]!r} has no JOINT frame in the model")  # pragma: no cover


@dataclass(frozen=True)
class _FingerSX:
    """Symbolic contact geometry of one finger (world frame)."""

    c: ca.SX  # contact point [m]
    d: ca.SX  # unit distal direction
    n: ca.SX  # unit pad normal
    t2: ca.SX  # n × d


def _finger_sx(hand: Hand, finger: Finger, qs: ca.SX) -> _FingerSX:
    model = hand.model
    j_last = finger.distal_joint
    rot_j, p_j = frame_placement_sx(frame_chain(model, _joint_frame_id(model, j_last)), qs)
    _, c = frame_placement_sx(frame_chain(model, finger.contact_frame_id), qs)
    dv = c - p_j
    if finger.contact_normal is not None:  # a contact placed on the tip sphere (graspopt.model.placed)
        n = ca.mtimes(rot_j, ca.DM(finger.contact_normal))
        dv = dv - ca.dot(dv, n) * n
        return _FingerSX(c=c, d=dv / ca.norm_2(dv), n=n, t2=ca.cross(n, dv / ca.norm_2(dv)))
    a = ca.mtimes(rot_j, ca.DM(finger.closing_sign * joint_axis(model, j_last)))
    d = dv / ca.norm_2(dv)
    nn = ca.cross(a, d)
    n = nn / ca.norm_2(nn)
    return _FingerSX(c=c, d=d, n=n, t2=ca.cross(n, d))


def _beta_error_sx(g: _FingerSX, com: ca.SX, beta1: ca.SX) -> ca.SX:
    """β − β1 wrapped to (−π, π], as atan2 of in-plane-scaled sin and cos [rad]."""
    u = com - g.c
    x = ca.dot(g.d, u)  # ρ cos β
    y = -ca.dot(g.n, u)  # ρ sin β
    cb, sb = ca.cos(beta1), ca.sin(beta1)
    return ca.atan2(y * cb - x * sb, x * cb + y * sb)


def _finger_numeric(hand: Hand, f: str, q: np.ndarray) -> ContactFrame:
    return ContactFrame(hand.contact_points(q)[f], hand.pad_normal(f, q), hand.distal_direction(f, q))
