"""Fingertip contact frames of a hand at a configuration, batched (hand → contact).

For each finger, at a configuration q (or a batch of them), in the world frame:

- c: the contact point, origin of the finger's contact frame [m];
- d: the distal direction, unit vector from the last finger joint to c (= tangent t1);
- n: the pad normal ``a × d`` normalised, ``a`` the last joint's axis (see
  :meth:`graspopt.hand.Hand.pad_normal`), perpendicular to d, facing the object;
- t2 = n × t1.

One chain walk per finger: the contact frame is rigidly attached to the finger's last joint
(it is the joint's child frame, ``frames[contact].parentJoint`` is that joint), so with the
joint's placement ``(R, p)`` in W and the contact frame's constant placement ``t`` in the
joint's frame, ``c = p + R t``, and ``d, n, t2`` are ``R`` times constant unit vectors
``t/|t|``, ``unit(a × t)``, ``n × d`` of the joint's frame, computed once per hand. The walk
is the batched numpy forward kinematics of :mod:`graspopt.kinematics` (checked against
Pinocchio there; these frames against Pinocchio's placements in
``tests/test_grasp_equilibrium.py``) — no Python loop over configurations. The frames are
built without re-validation (their vectors are unit and orthogonal by construction) and laid
out components-first, the layout the 16-line kernel of :mod:`graspopt.cones` reads.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np

from .chain import FrameChain, frame_chain
from .contact import ContactFrame
from .errors import UnsupportedFingerStructure
from .hand import Hand
from .kinematics import _walk
from .structure import joint_axis

__all__ = ["contact_frames"]

#: Shortest distal link that still has a direction [m] (1 nm; links are centimetres).
_MIN_DISTAL_LENGTH = 1e-9

#: Configurations per block of the chain walk (the walk's temporaries stay in the CPU cache);
#: as :data:`graspopt.kinematics._BLOCK`, for the same reason.
_BLOCK = 8192


@dataclass(frozen=True, eq=False)
class _FingerTip:
    """Per finger, what the batched contact frame needs (all constants in the joint's frame)."""

    chain: FrameChain  # W -> the last joint's frame (after its motion)
    local: np.ndarray  # (3, 4): columns t [m], d, n, t2 in the last joint's frame


_TIPS: weakref.WeakKeyDictionary[Hand, dict[str, _FingerTip]] = weakref.WeakKeyDictionary()


def _tip(hand: Hand, name: str) -> _FingerTip:
    cache = _TIPS.setdefault(hand, {})
    if name not in cache:
        model = hand.model
        f = hand.finger(name)
        j = f.joint_ids[-1]
        contact = model.frames[f.contact_frame_id]
        if contact.parentJoint != j:  # cannot happen for a discovered finger: the tip's joint is its last
            raise UnsupportedFingerStructure(
                f.name, f.joint_names[-1], f"does not carry the contact frame {f.contact_frame!r}"
            )
        joint_frame = next(i for i, fr in enumerate(model.frames) if fr.parentJoint == j and fr.name == model.names[j])
        t = np.array(contact.placement.translation, dtype=float)
        length = float(np.linalg.norm(t))
        if length < _MIN_DISTAL_LENGTH:
            raise UnsupportedFingerStructure(f.name, f.joint_names[-1], "coincides with the contact frame")
        d = t / length
        n = np.cross(joint_axis(model, j), d)
        sin = float(np.linalg.norm(n))
        if sin < 1e-9:
            raise UnsupportedFingerStructure(
                f.name,
                f.joint_names[-1],
                "turns about the distal link itself (its axis is parallel to joint -> contact), "
                "so the pad normal a x d is undefined",
            )
        n = n / sin
        local = np.stack([t, d, n, np.cross(n, d)], axis=1)
        local.setflags(write=False)
        cache[name] = _FingerTip(frame_chain(model, joint_frame), local)
    return cache[name]


def _frames_columns(tip: _FingerTip, q: np.ndarray) -> np.ndarray:
    """``(4, 3, N)``: c [m], d, n, t2 in W for a batch ``q`` (N, nq), components first."""
    n_q = q.shape[0]
    out = np.empty((4, 3, n_q))
    local = tip.local
    for s in range(0, n_q, _BLOCK):
        rot, pos, _ = _walk(tip.chain, q[s : s + _BLOCK], False)
        blk = out[:, :, s : s + _BLOCK]
        for k in range(4):
            for i in range(3):
                acc: float | np.ndarray = pos[i] if k == 0 else 0.0
                for j in range(3):
                    m = float(local[j, k])
                    if m != 0.0:  # the structural zeros of the frame cost nothing
                        x = rot[i][j]
                        acc = acc + (x if m == 1.0 else x * m)
                blk[k, i] = acc
    return out


def contact_frames(hand: Hand, q: object, fingers: tuple[str, ...] | None = None) -> dict[str, ContactFrame]:
    """The contact frames of the fingers at ``q``.

    Args:
        hand: The hand.
        q: Configuration ``(nq,)`` or batch ``(N, nq)`` [rad].
        fingers: Which fingers (default: all).

    Returns:
        Finger -> :class:`~graspopt.contact.ContactFrame` with batch shape ``()`` or ``(N,)``,
        world frame.

    Raises:
        InvalidInput: bad shape or non-finite q.
        FrameNotFound: an unknown finger name.
        UnsupportedFingerStructure: a finger whose distal link has zero length, or whose last
            joint turns about the distal link (no pad normal).
    """
    qq = hand.check_q(q, batch=True)
    single = qq.ndim == 1
    qb = qq[None, :] if single else qq
    out = {}
    for name in fingers if fingers is not None else tuple(f.name for f in hand.fingers):
        key = hand.finger(name).name
        cols = _frames_columns(_tip(hand, key), qb)
        cols.setflags(write=False)  # read-only already: _trusted keeps the views, copies nothing
        if single:
            cols = cols[:, :, 0]
        # (3, N) blocks seen as (N, 3): no copy here nor in the kernel's components-first read
        c, d, n, t2 = (cols[k].T for k in range(4))
        out[key] = ContactFrame._trusted(c, n, d, t2)
    return out
