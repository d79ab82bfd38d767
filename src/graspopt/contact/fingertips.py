"""Fingertip contact frames of a hand at a configuration, batched (hand → contact).

For each finger, at a configuration q (or a batch of them), in the world frame:

- c: the contact point, origin of the finger's contact frame [m];
- d: the distal direction, unit vector from the last finger joint to c (= tangent t1);
- n: the pad normal ``s a × d`` normalised, ``a`` the last joint's axis, ``s`` the finger's
  ``closing_sign`` (see
  :meth:`graspopt.model.hand.Hand.pad_normal`), perpendicular to d, facing the object;
- t2 = n × t1.

One chain walk per finger: the contact frame is rigidly attached to the finger's last joint
(it is the joint's child frame, ``frames[contact].parentJoint`` is that joint), so with the
joint's placement ``(R, p)`` in W and the contact frame's constant placement ``t`` in the
joint's frame, ``c = p + R t``, and ``d, n, t2`` are ``R`` times constant unit vectors
``t/|t|``, ``unit(a × t)``, ``n × d`` of the joint's frame, computed once per hand. A batch
runs the compiled forward kinematics of :mod:`graspopt.model.kinematics` on the fingers'
tapes (each finger's chain ended by its ``(3, 4)`` constants; checked against Pinocchio
there, these frames against Pinocchio's placements in ``tests/contact/test_equilibrium.py``):
no Python loop over configurations. The frames are built without re-validation (their
vectors are unit and orthogonal by construction) and laid out components-first, the layout
the 16-line kernel of :mod:`graspopt.contact.lines` reads.

A single configuration ``(nq,)`` takes one Pinocchio forward-kinematics pass instead (no
numba import for one configuration), with the same constants; the two paths agree to
round-off (~1e-16), checked in ``tests/contact/test_equilibrium.py``. :func:`hand_tape` gives
the tape of a set of fingers, for the compiled equilibrium of :mod:`graspopt.contact.lines`.
"""

from __future__ import annotations

import threading
import weakref
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from .. import checks
from ..errors import UnsupportedFingerStructure
from ..model import kinematics
from ..model.chain import FrameChain, frame_chain
from ..model.hand import Hand
from ..model.structure import joint_axis
from .frames import ContactFrame

__all__ = ["contact_frames"]

#: Shortest distal link that still has a direction [m] (1 nm; links are centimetres).
_MIN_DISTAL_LENGTH = 1e-9


@dataclass(frozen=True, eq=False)
class _FingerTip:
    """Per finger, what the batched contact frame needs (all constants in the joint's frame)."""

    joint_id: int  # the last joint
    chain: FrameChain  # W -> the last joint's frame (after its motion)
    local: np.ndarray  # (3, 4): columns t [m], d, n, t2 in the last joint's frame
    tape: np.ndarray  # the chain ended by ``local``: kinematics.tape(chain, local)


#: Per hand, per finger: the constants of its contact frame. Read without a lock; an entry is
#: built under :data:`_LOCK` (two threads would build equal ones, but the dict is not theirs to race).
_CACHE: weakref.WeakKeyDictionary[Hand, dict[str, _FingerTip]] = weakref.WeakKeyDictionary()
_LOCK = threading.Lock()


def _tip(hand: Hand, name: str) -> _FingerTip:
    found = _CACHE.get(hand)
    tip = None if found is None else found.get(name)
    if tip is not None:
        return tip
    with _LOCK:
        cache = _CACHE.setdefault(hand, {})
        if name not in cache:
            cache[name] = _build_tip(hand, name)
        return cache[name]


def _build_tip(hand: Hand, name: str) -> _FingerTip:
    model = hand.model
    f = hand.finger(name)
    j = f.distal_joint
    jname = model.names[j]
    contact = model.frames[f.contact_frame_id]
    if contact.parentJoint != j:  # cannot happen for a discovered finger: the tip's joint is its last
        raise UnsupportedFingerStructure(f.name, jname, f"does not carry the contact frame {f.contact_frame!r}")
    joint_frame = next(i for i, fr in enumerate(model.frames) if fr.parentJoint == j and fr.name == model.names[j])
    t = np.array(contact.placement.translation, dtype=float)
    length = float(np.linalg.norm(t))
    if length < _MIN_DISTAL_LENGTH:
        raise UnsupportedFingerStructure(f.name, jname, "coincides with the contact frame")
    d = t / length
    if f.contact_normal is not None:  # a contact placed on the tip sphere (graspopt.model.placed)
        n = np.asarray(f.contact_normal, dtype=float)
        d = (t - (t @ n) * n) / np.linalg.norm(t - (t @ n) * n)
    else:
        n = f.closing_sign * np.cross(joint_axis(model, j), d)
    sin = float(np.linalg.norm(n))
    if sin < 1e-9:
        raise UnsupportedFingerStructure(
            f.name,
            jname,
            "turns about the distal link itself (its axis is parallel to joint -> contact), "
            "so the pad normal a x d is undefined",
        )
    n = n / sin
    local = np.stack([t, d, n, np.cross(n, d)], axis=1)
    local.setflags(write=False)
    chain = frame_chain(model, joint_frame)
    return _FingerTip(j, chain, local, kinematics.tape(chain, local))


def hand_tape(hand: Hand, fingers: tuple[str, ...]) -> np.ndarray:
    """The fingers' contact frames as one kinematics tape (read-only), in the order given.

    :func:`graspopt.model.kinematics.frames` of it at ``q`` gives per finger the columns c [m],
    d (= t1), n, t2 in W: what :func:`contact_frames` gives. ``fingers`` are names of the
    hand's fingers (not checked again).
    """
    tapes = [_tip(hand, name).tape for name in fingers]
    out = np.concatenate(tapes) if len(tapes) > 1 else tapes[0]
    out.setflags(write=False)
    return out


def _columns_of(data: pin.Data, tip: _FingerTip) -> np.ndarray:
    """A finger's contact frame from the joint placements in ``data``: ``(3, 4)`` columns c [m], d = t1, n, t2."""
    placement = data.oMi[tip.joint_id]
    cols = placement.rotation @ tip.local  # (3, 4): columns c - p, d, n, t2
    cols[:, 0] += placement.translation
    cols.setflags(write=False)
    return cols


def _from_placements(data: pin.Data, names: list[str], tips: list[_FingerTip]) -> dict[str, ContactFrame]:
    """The contact frames from the joint placements of one forward-kinematics pass in ``data``."""
    out = {}
    for name, tip in zip(names, tips, strict=True):
        cols = _columns_of(data, tip)
        out[name] = ContactFrame._trusted(cols[:, 0], cols[:, 2], cols[:, 1], cols[:, 3])
    return out


def columns_after_fk(hand: Hand, fingers: tuple[str, ...]) -> list[np.ndarray]:
    """The contact frames at the configuration of this thread's last forward-kinematics pass on ``hand``.

    For a caller that has just run one (:meth:`Hand.tip_geometry`, say) and wants the frames
    of the same pass, without a second: per finger the ``(3, 4)`` columns c [m], t1 (= d),
    n, t2 (world frame) of what :func:`contact_frames` gives for that configuration, the same
    numbers. ``fingers`` are names of the hand's fingers (not checked again).
    """
    data = hand.data()
    return [_columns_of(data, _tip(hand, name)) for name in fingers]


def columns_at(hand: Hand, q: np.ndarray, fingers: tuple[str, ...]) -> list[np.ndarray]:
    """:func:`columns_after_fk` after one forward-kinematics pass at ``q`` (``(nq,)``, checked) [rad]."""
    data = hand.data()  # this thread's: joint placements only, read right below
    pin.forwardKinematics(hand.model, data, q)
    return [_columns_of(data, _tip(hand, name)) for name in fingers]


def contact_frames(hand: Hand, q: object, fingers: tuple[str, ...] | None = None) -> dict[str, ContactFrame]:
    """The contact frames of the fingers at ``q``.

    Args:
        hand: The hand.
        q: Configuration ``(nq,)`` or batch ``(N, nq)`` [rad].
        fingers: Which fingers (default: all).

    Returns:
        Finger -> :class:`~graspopt.contact.frames.ContactFrame` with batch shape ``()`` or ``(N,)``,
        world frame.

    Raises:
        InvalidInput: bad shape or non-finite q; ``fingers`` not a list of names.
        FrameNotFound: an unknown finger name.
        UnsupportedFingerStructure: a finger whose distal link has zero length, or whose last
            joint turns about the distal link (no pad normal).
    """
    qq = hand.check_q(q, batch=True)
    chosen = checks.names("fingers", fingers) if fingers is not None else [f.name for f in hand.fingers]
    names = [hand.finger(name).name for name in chosen]
    tips = [_tip(hand, name) for name in names]
    out = {}
    if qq.ndim == 1:
        data = hand.data()  # this thread's: joint placements only, read right below
        pin.forwardKinematics(hand.model, data, qq)
        return _from_placements(data, names, tips)
    every = kinematics.frames(hand_tape(hand, tuple(names)), qq)
    every.setflags(write=False)  # read-only: _trusted keeps the views, copies nothing
    for name, cols in zip(names, every, strict=True):
        # (3, N) blocks seen as (N, 3): no copy here nor in the kernel's components-first read
        c, d, n, t2 = (cols[k].T for k in range(4))
        out[name] = ContactFrame._trusted(c, n, d, t2)
    return out
