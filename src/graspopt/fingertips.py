"""Fingertip contact frames of a hand at a configuration, batched (hand → contact).

For each finger, at a configuration q (or a batch of them), in the world frame:

- c: the contact point, origin of the finger's contact frame [m];
- d: the distal direction, unit vector from the last finger joint to c (= tangent t1);
- n: the pad normal ``a × d`` normalised, ``a`` the last joint's axis (see
  :meth:`graspopt.hand.Hand.pad_normal`), perpendicular to d, facing the object.

Computed with the batched numpy forward kinematics of :mod:`graspopt.kinematics` (checked
against Pinocchio there) — no Python loop over configurations.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np

from .chain import FrameChain, frame_chain
from .contact import ContactFrame
from .errors import UnsupportedFingerStructure
from .hand import Hand
from .kinematics import forward
from .structure import joint_axis

__all__ = ["contact_frames"]


@dataclass(frozen=True, eq=False)
class _FingerChains:
    contact: FrameChain
    last_joint: FrameChain
    axis: np.ndarray  # last joint's axis in its own frame


_CHAINS: weakref.WeakKeyDictionary[Hand, dict[str, _FingerChains]] = weakref.WeakKeyDictionary()


def _chains(hand: Hand) -> dict[str, _FingerChains]:
    if hand not in _CHAINS:
        model = hand.model
        out = {}
        for f in hand.fingers:
            j = f.joint_ids[-1]
            joint_frame = next(i for i, fr in enumerate(model.frames) if fr.parentJoint == j and fr.name == model.names[j])
            out[f.name] = _FingerChains(frame_chain(model, f.contact_frame_id), frame_chain(model, joint_frame), joint_axis(model, j))
        _CHAINS[hand] = out
    return _CHAINS[hand]


def contact_frames(hand: Hand, q: object, fingers: tuple[str, ...] | None = None) -> dict[str, ContactFrame]:
    """The contact frames of the fingers at ``q``.

    Args:
        hand: The hand.
        q: Configuration ``(nq,)`` or batch ``(N, nq)`` [rad].
        fingers: Which fingers (default: all).

    Returns:
        Finger -> :class:`~graspopt.contact.ContactFrame` with batch shape ``()`` or ``(N,)``.

    Raises:
        InvalidInput: bad shape or non-finite q.
        UnsupportedFingerStructure: a finger whose distal link has zero length.
    """
    qq = hand.check_q(q, batch=True)
    chains = _chains(hand)
    out = {}
    for name in fingers if fingers is not None else tuple(f.name for f in hand.fingers):
        ch = chains[hand.finger(name).name]
        _, c = forward(ch.contact, qq)
        R, p = forward(ch.last_joint, qq)
        d = c - p
        length = np.linalg.norm(d, axis=-1, keepdims=True)
        if np.any(length < 1e-9):
            raise UnsupportedFingerStructure(name, hand.finger(name).joint_names[-1], "coincides with the contact frame")
        d = d / length
        a = R @ ch.axis
        n = np.cross(a, d)
        n /= np.linalg.norm(n, axis=-1, keepdims=True)
        out[name] = ContactFrame(point=c, normal=n, tangent1=d)
    return out
