"""Fingertips: the contact frame of each finger, and the fingertip radius the hand gives.

A tip is a frame name (a link, usually the leaf link of a finger), or a link plus an offset
``(x, y, z)`` [m] in that link's frame, for hands whose tip link sits on the last joint (the
contact point is then the offset point; graspopt adds a frame ``<finger>_contact`` there, or
``graspopt_<finger>_contact`` if that name is taken).

The fingertip radius [m] is the radius of a collision sphere, capsule or cylinder of the tip
link, or else of a link rigidly attached to it (through fixed joints, which Pinocchio folds into
one body); with several, the one whose centre is nearest the contact point. A hand that gives
none gets :data:`DEFAULT_TIP_RADIUS`, and :attr:`~graspopt.model.hand.Finger.tip_radius_source`
says which it is.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np
import pinocchio as pin

from ..errors import FrameNotFound, HandModelError, InvalidInput
from .generator import PROTOTYPE
from .urdf_checks import CollisionPrimitive

__all__ = [
    "DEFAULT_TIP_RADIUS",
    "SPHERE_AT_CONTACT",
    "TipSpec",
    "frame_by_name",
    "resolve_tips",
    "sphere_at_contact",
    "tip_radius",
]

#: Fingertip radius of a hand whose tip link has no collision sphere, capsule or cylinder [m]:
#: the prototype's 10 mm pad (graspopt.model.generator.PROTOTYPE, where its choice is argued),
#: the same as graspopt.contact.materials.DEFAULT_FINGERTIP_RADIUS.
DEFAULT_TIP_RADIUS = PROTOTYPE.fingertip_radius

#: One tip: a frame name, or (link name, (x, y, z) offset in the link's frame [m]).
TipSpec = str | tuple[str, Sequence[float]]

_KIND = {pin.FrameType.BODY: "link", pin.FrameType.JOINT: "joint", pin.FrameType.FIXED_JOINT: "fixed joint"}


def frame_by_name(model: pin.Model, name: str, what: str = "frame") -> int:
    """The id of the frame of that name; a link (or an added frame) wins over a joint of the same name.

    Raises:
        FrameNotFound: no frame has that name.
        HandModelError: several frames of one kind share it (the message says how to fix it).
    """
    ids = [i for i, fr in enumerate(model.frames) if fr.name == name]
    if not ids:
        raise FrameNotFound(what, name, sorted({fr.name for fr in model.frames}))
    if len(ids) == 1:
        return ids[0]
    bodies = [i for i in ids if model.frames[i].type in (pin.FrameType.BODY, pin.FrameType.OP_FRAME)]
    if len(bodies) == 1:
        return bodies[0]
    kinds = ", ".join(_KIND.get(model.frames[i].type, str(model.frames[i].type)) for i in ids)
    raise HandModelError(
        f"{len(ids)} frames are named {name!r} ({kinds}); rename them in the URDF, or give the tip as a link "
        f"plus an offset, tips={{'finger': ('link', (0.0, 0.0, 0.0))}}, which adds a frame of its own"
    )


def _parse(tips: Mapping[str, TipSpec] | Sequence[TipSpec]) -> dict[str, TipSpec]:
    if isinstance(tips, str) or not isinstance(tips, (Mapping, Sequence)):
        raise InvalidInput(f"tips: expected frame names or a mapping finger -> frame name, got {tips!r}")
    if isinstance(tips, Mapping):
        named = dict(tips)
    else:
        named = {}
        for t in tips:
            key = t[0] if isinstance(t, tuple) and t else t
            if not isinstance(key, str):
                raise InvalidInput(f"tips: expected a frame name or (link, (x, y, z)), got {t!r}")
            named[key] = t
    for finger, spec in named.items():
        if not isinstance(finger, str) or not finger:
            raise InvalidInput(f"tips: finger names must be non-empty strings, got {finger!r}")
        if isinstance(spec, str):
            continue
        ok = isinstance(spec, tuple) and len(spec) == 2 and isinstance(spec[0], str)
        offset = np.asarray(spec[1], dtype=float) if ok and not isinstance(spec[1], str) else None
        if offset is None or offset.shape != (3,) or not np.isfinite(offset).all():
            raise InvalidInput(
                f"tips[{finger!r}]: expected a frame name or (link, (x, y, z)) with a finite offset [m], got {spec!r}"
            )
    return named


def resolve_tips(model: pin.Model, tips: Mapping[str, TipSpec] | Sequence[TipSpec]) -> dict[str, int]:
    """Finger name -> contact frame id, adding a frame for each link-plus-offset tip to ``model``.

    Raises:
        InvalidInput: a malformed tip.
        FrameNotFound: a tip names no frame.
        HandModelError: an ambiguous frame name (see :func:`frame_by_name`).
    """
    out = {}
    for finger, spec in _parse(tips).items():
        if isinstance(spec, str):
            out[finger] = frame_by_name(model, spec, "tip frame")
            continue
        link, offset = spec
        parent = frame_by_name(model, link, "tip link")
        pf = model.frames[parent]
        name = f"{finger}_contact"
        if model.existFrame(name):
            name = f"graspopt_{finger}_contact"
        placement = pf.placement * pin.SE3(np.eye(3), np.asarray(offset, dtype=float))
        out[finger] = int(model.addFrame(pin.Frame(name, pf.parentJoint, parent, placement, pin.FrameType.OP_FRAME)))
    return out


def _body_links(model: pin.Model, frame_id: int) -> list[int]:
    """The tip frame and the link frames rigidly attached with it to the same joint, tip side first."""
    fr = model.frames[frame_id]
    same = [
        i
        for i, other in enumerate(model.frames)
        if other.parentJoint == fr.parentJoint and other.type == pin.FrameType.BODY and i != frame_id
    ]
    return [frame_id, *same]


def _tip_primitive(
    model: pin.Model, frame_id: int, primitives: Mapping[str, tuple[CollisionPrimitive, ...]]
) -> tuple[CollisionPrimitive, float] | None:
    """The collision primitive that gives a contact frame its radius, and its centre's distance to the frame [m]."""
    frames = model.frames
    tip = frames[frame_id]
    p_tip = np.array(tip.placement.translation)  # in the parent joint's frame
    candidates = []
    for i in _body_links(model, frame_id):
        link = frames[i]
        link_name = frames[link.parentFrame].name if link.type == pin.FrameType.OP_FRAME else link.name
        owner = i if link.type == pin.FrameType.BODY else link.parentFrame
        for prim in primitives.get(link_name, ()):
            centre = frames[owner].placement * np.array(prim.centre)
            candidates.append((float(np.linalg.norm(centre - p_tip)), i != frame_id, prim))
    if not candidates:
        return None
    distance, _, prim = min(candidates, key=lambda c: (c[1], c[0]))
    return prim, distance


#: How close a collision sphere's centre must be to the contact frame for the tip to count as
#: that sphere (:func:`sphere_at_contact`) [m]: rounding only.
SPHERE_AT_CONTACT = 1e-9


def sphere_at_contact(
    model: pin.Model, frame_id: int, primitives: Mapping[str, tuple[CollisionPrimitive, ...]]
) -> bool:
    """Whether the fingertip is a collision sphere centred on the contact frame (to :data:`SPHERE_AT_CONTACT`).

    Then a contact can lie anywhere on that sphere (:mod:`graspopt.model.placed`); the Allegro's
    tips (a 12 mm sphere on each ``link_*_tip``), the prototype's and the generated hands' are.
    """
    found = _tip_primitive(model, frame_id, primitives)
    return found is not None and found[0].kind == "sphere" and found[1] <= SPHERE_AT_CONTACT


def tip_radius(
    model: pin.Model, frame_id: int, primitives: Mapping[str, tuple[CollisionPrimitive, ...]]
) -> tuple[float, str]:
    """The fingertip radius the hand gives for a contact frame [m], and where it comes from.

    Returns:
        ``(radius, source)``, source e.g. ``"collision sphere of 'link_3.0_tip'"`` or
        ``"default (no collision sphere, capsule or cylinder on 'x')"``.
    """
    found = _tip_primitive(model, frame_id, primitives)
    if found is None:
        return (
            DEFAULT_TIP_RADIUS,
            f"default (no collision sphere, capsule or cylinder on {model.frames[frame_id].name!r})",
        )
    prim = found[0]
    if not math.isfinite(prim.radius):  # pragma: no cover - urdf_checks refuses these
        raise HandModelError(f"collision {prim.kind} of {prim.link!r} has radius {prim.radius}")
    return prim.radius, f"collision {prim.kind} of {prim.link!r}"
