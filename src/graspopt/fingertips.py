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
import pinocchio as pin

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
    names = fingers if fingers is not None else tuple(f.name for f in hand.fingers)
    if qq.ndim == 1:
        # One configuration: one Pinocchio FK pass serves every finger (cheaper than the
        # batch walker's set-up); the batch path below is checked against it in the tests.
        return _single(hand, qq, names, chains)
    out = {}
    for name in names:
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


def _single(hand: Hand, q: np.ndarray, names: tuple[str, ...], chains: dict[str, _FingerChains]) -> dict[str, ContactFrame]:
    model = hand.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    out = {}
    for name in names:
        f = hand.finger(name)
        c = np.array(data.oMf[f.contact_frame_id].translation)
        joint = data.oMi[f.joint_ids[-1]]
        d = c - joint.translation
        length = float(np.linalg.norm(d))
        if length < 1e-9:
            raise UnsupportedFingerStructure(name, f.joint_names[-1], "coincides with the contact frame")
        d = d / length
        n = np.cross(joint.rotation @ chains[f.name].axis, d)
        out[name] = ContactFrame(point=c, normal=n / np.linalg.norm(n), tangent1=d)
    return out
