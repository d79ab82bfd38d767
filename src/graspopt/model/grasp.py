"""A grasp, and the fixed-β constraint (model.md, "Keeping the initial grasp").

β is the angle between the distal link L4 and the vector from the contact c to the centre of
mass m, measured in the distal link's motion plane (spanned by the distal direction d and the
pad normal n) in the in-plane angle sense of :mod:`graspopt.model.structure`:
``β = atan2(−n·u, d·u)`` with ``u = m − c``. On a paper-structured finger that plane is the
finger plane, so the in-plane angle of ``u`` is ``ω + β``; keeping β while the object moves
gives the distal angle of position 2 as ``ω2 = ang2(m2 − c2) − β1`` (the general form of
eq. (1), ``ω = β1 + α1``), with ``ang2`` taken in the finger plane at position 2's θ1. On a
finger of another structure (the Allegro thumb) the same definition keeps the distal link's
angle to the contact-to-COM vector in the plane the last joint moves the link in.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from .. import checks
from ..errors import InvalidInput
from .hand import Finger, Hand
from .objects import GraspedObject
from .placed import PlacedHand

__all__ = [
    "Grasp",
    "assemble_grasp",
    "beta",
    "beta_of_floats",
    "beta_parts",
    "beta_of_tip",
    "check_grasp",
    "check_hand",
    "grasping_finger",
    "hand_of",
    "distal_angle_keeping_beta",
    "distinct_fingers",
    "omega_keeping_beta",
    "grasp_from_configuration",
]


#: A centre of mass closer than this to a contact leaves β undefined [m] (a nanometre: objects
#: are centimetres, so the COM of a real grasp is never within it).
COINCIDENT_COM = 1e-9


def check_hand(hand: object, name: str = "hand") -> Hand:
    """``hand`` if it is a :class:`Hand`, else InvalidInput naming the argument."""
    return checks.instance(name, hand, Hand, "a graspopt.Hand (from graspopt.load_hand)")  # type: ignore[return-value]


def beta(hand: Hand, finger: str | Finger, q: object, com: object) -> float:
    """β of a finger at ``q`` for a centre of mass ``com`` (world frame, [m]) [rad].

    Raises:
        InvalidInput: ``com`` within :data:`COINCIDENT_COM` of the contact (β is undefined),
            bad shapes or types.
    """
    check_hand(hand)
    f = hand.finger(finger)
    return beta_of_tip(hand.tip_geometry(q, [f])[f.name], com, f.name)


def beta_of_tip(tip: tuple[np.ndarray, np.ndarray, np.ndarray], com: object, finger: str = "") -> float:
    """β [rad] of a fingertip ``(c, d, n)`` (:meth:`Hand.tip_geometry`) for a centre of mass ``com`` [m].

    Raises:
        InvalidInput: as :func:`beta` (``finger`` names the fingertip in the message).
    """
    c, d, n = tip
    m = checks.array("com", com, "a point (3,) [m]")
    if m.shape != (3,) or not np.isfinite(m).all():
        raise InvalidInput(f"com: expected 3 finite values [m], got {com!r}")
    return beta_of_floats(c.tolist(), d.tolist(), n.tolist(), m.tolist(), finger)


def beta_of_floats(c: list[float], d: list[float], n: list[float], m: list[float], finger: str = "") -> float:
    """β [rad] of a contact ``c`` [m], distal direction ``d`` and pad normal ``n`` for a COM ``m`` [m], as floats.

    The one computation of β (:func:`beta_of_tip` checks ``com`` and calls it; the planner's
    step calls it with the frames of its one FK pass): ``atan2(−n·u, d·u)``, ``u = m − c``,
    each dot product summed left to right.

    Raises:
        InvalidInput: ``m`` within :data:`COINCIDENT_COM` of ``c`` (β is undefined).
    """
    length, value = beta_parts(c, d, n, m)
    if length < COINCIDENT_COM:
        raise InvalidInput(
            f"com: expected a centre of mass away from finger {finger!r}'s contact, got one "
            f"{length:.3g} m from it; β (the angle of the contact-to-COM vector) is undefined"
        )
    return value


def beta_parts(c, d, n, m):  # noqa: ANN001, ANN201 - floats in CPython, compiled by numba too
    """``(|m − c| [m], β [rad])`` of :func:`beta_of_floats`, unchecked: its arithmetic, plain Python.

    The planner's compiled step (:mod:`graspopt.planning.step_kernel`) runs it too; ``c``,
    ``d``, ``n``, ``m`` are 3 numbers each (lists, tuples or arrays). β is meaningless when the
    distance is below :data:`COINCIDENT_COM`.
    """
    u0, u1, u2 = m[0] - c[0], m[1] - c[1], m[2] - c[2]
    length = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
    return length, math.atan2(-(n[0] * u0 + n[1] * u1 + n[2] * u2), d[0] * u0 + d[1] * u1 + d[2] * u2)


def distal_angle_keeping_beta(
    hand: Hand, finger: str | Finger, contact: object, com: object, beta1: float, reach: int = 1
) -> float:
    """ω of position 2 that keeps β = ``beta1``, for a contact target and COM [rad].

    Uses the finger plane at the θ1 that eq. (10) gives for ``contact`` on the ``reach``
    branch (+1: contact in front of the yaw axis). Paper-structured fingers only.
    """
    pf = hand.paper_finger(finger)
    axes = [e.tolist() for e in pf.world_axes]
    c = np.asarray(contact, dtype=float).tolist()
    m = np.asarray(com, dtype=float).tolist()
    return omega_keeping_beta(axes, pf.base_translation.tolist(), c, m, float(beta1), reach)


def omega_keeping_beta(
    axes: list[list[float]], base: list[float], c: list[float], m: list[float], beta1: float, reach: int
) -> float:
    """:func:`distal_angle_keeping_beta` on floats [rad].

    ``axes``: the finger's e_x, e_y, e_z at θ1 = 0 in the world frame
    (:attr:`PaperFinger.world_axes`); ``base``: its base [m]; ``c``, ``m``: the contact and the
    centre of mass [m].

    The one computation of ω (the public function converts and calls it; the planner's step
    calls it with values prepared once per plan, and its compiled step,
    :mod:`graspopt.planning.step_kernel`, with tuples). Each dot product is summed left to right.
    """
    (x0, x1, x2), (y0, y1, y2), (z0, z1, z2) = axes
    r0, r1, r2 = c[0] - base[0], c[1] - base[1], c[2] - base[2]
    theta1 = math.atan2(r0 * y0 + r1 * y1 + r2 * y2, r0 * x0 + r1 * x1 + r2 * x2)
    ct, st = math.cos(theta1), math.sin(theta1)
    ex0, ex1, ex2 = reach * (ct * x0 + st * y0), reach * (ct * x1 + st * y1), reach * (ct * x2 + st * y2)
    u0, u1, u2 = m[0] - c[0], m[1] - c[1], m[2] - c[2]
    return math.atan2(u0 * z0 + u1 * z1 + u2 * z2, u0 * ex0 + u1 * ex1 + u2 * ex2) - beta1


@dataclass(frozen=True, eq=False)
class Grasp:
    """A grasp: a hand configuration holding an object.

    Attributes:
        hand: The hand.
        obj: The object, with its centre of mass at the start.
        q: Hand configuration [rad] (all joints, Pinocchio order).
        fingers: Names of the fingers in contact.
        contacts: Finger -> contact point, world frame [m] (FK of ``q``).
        betas: Finger -> β at ``q`` [rad].
        synthesis: How the grasp was found when grasp synthesis made it (a
            :class:`graspopt.planning.synthesis.SynthesisReport`: the measure, the pair
            chosen and why), else None.
    """

    hand: Hand
    obj: GraspedObject
    q: np.ndarray
    fingers: tuple[str, ...]
    contacts: Mapping[str, np.ndarray]
    betas: Mapping[str, float]
    synthesis: object | None = None

    @property
    def com(self) -> np.ndarray:
        """The object's centre of mass at the start, world frame [m]."""
        return self.obj.com

    def __repr__(self) -> str:
        com = np.round(self.com, 6).tolist()
        return f"Grasp({self.obj.label} at {com} m, fingers={list(self.fingers)}, hand={self.hand!r})"


def assemble_grasp(hand: Hand, obj: GraspedObject, q: np.ndarray, fingers: Sequence[str]) -> Grasp:
    """The :class:`Grasp` of ``q`` [rad]: contacts and β from FK, no checks (callers check)."""
    contacts = hand.contact_points(q)
    return Grasp(
        hand=hand,
        obj=obj,
        q=q,
        fingers=tuple(fingers),
        contacts=MappingProxyType({f: contacts[f] for f in fingers}),
        betas=MappingProxyType({f: beta(hand, f, q, obj.com) for f in fingers}),
    )


def distinct_fingers(hand: Hand, fingers: Sequence[str] | None) -> tuple[str, ...]:
    """The names of ``fingers`` (default: all of the hand's), each checked to appear once."""
    given = [f.name for f in hand.fingers] if fingers is None else checks.names("fingers", fingers)
    names = tuple(hand.finger(f).name for f in given)
    twice = sorted({f for f in names if names.count(f) > 1})
    if twice:
        raise InvalidInput(
            f"fingers: expected distinct fingers, got {', '.join(map(repr, twice))} more than once in {list(names)}"
        )
    return names


def grasp_from_configuration(
    hand: Hand,
    obj: GraspedObject,
    q: object,
    fingers: Sequence[str] | None = None,
    *,
    contact_tolerance: float = 1e-6,
) -> Grasp:
    """The grasp of a user-given configuration ``q`` [rad] holding ``obj`` where ``obj.com`` is.

    Each contact must lie on the object's surface to ``contact_tolerance`` [m].

    Raises:
        InvalidInput: a contact off the object's surface, a finger named twice, bad shapes.
    """
    check_hand(hand)
    checks.instance("obj", obj, GraspedObject, "a graspopt.Sphere or graspopt.Cube")
    tolerance = checks.non_negative("contact_tolerance", contact_tolerance, "m")
    names = distinct_fingers(hand, fingers)
    qq = hand.check_q(q)
    contacts = hand.contact_points(qq)
    for f in names:
        gap = float(obj.surface_distance(contacts[f]))
        if abs(gap) > tolerance:
            raise InvalidInput(
                f"finger {f!r}: contact is {1e3 * gap:+.3f} mm from the {obj.label}'s surface; expected "
                f"within {1e3 * tolerance:g} mm (move the object's com or the configuration)"
            )
    return assemble_grasp(hand, obj, qq, names)


#: How far a grasp's stored contacts may lie from the FK of its ``q`` on the hand it is used
#: with [m]: rounding only (FK reproduces them to ~1e-16 m on the hand that made them).
PAIRING_TOLERANCE = 1e-9


def check_grasp(hand: Hand, grasp: object) -> Grasp:
    """``grasp`` if it is a :class:`Grasp` that belongs to ``hand``; else InvalidInput.

    A grasp belongs to a hand when it was made on it, or when the hand reproduces it: same
    configuration size, the grasping fingers exist, and FK of ``grasp.q`` puts every contact
    where the grasp says to :data:`PAIRING_TOLERANCE` (the same URDF loaded twice passes; a
    grasp of the prototype planned on a generated hand of other lengths does not).
    """
    check_hand(hand)
    checks.instance("grasp", grasp, Grasp, "a graspopt.Grasp (from graspopt.initial_grasp)")
    if grasp.hand is hand:
        return grasp  # type: ignore[return-value]
    where = f"the grasp was made on {grasp.hand!r}, not on {hand!r}"
    if isinstance(grasp.hand, PlacedHand) and grasp.hand.original is hand:
        where = "its contacts are placed on the tip spheres of this hand (graspopt.model.placed): pass grasp.hand"
    if np.shape(grasp.q) != (hand.nq,) or any(f not in {g.name for g in hand.fingers} for f in grasp.fingers):
        raise InvalidInput(f"grasp: expected a grasp of this hand; {where} (other joints or fingers)")
    contacts = hand.contact_points(grasp.q)
    worst = max(float(np.linalg.norm(contacts[f] - grasp.contacts[f])) for f in grasp.fingers)
    if not worst <= PAIRING_TOLERANCE:
        raise InvalidInput(
            f"grasp: expected a grasp of this hand; {where}, whose FK puts the contacts up to "
            f"{1e3 * worst:.3f} mm from the grasp's (build the grasp on this hand)"
        )
    turned = max(
        abs(math.remainder(beta(hand, f, grasp.q, grasp.com) - grasp.betas[f], 2 * math.pi)) for f in grasp.fingers
    )
    if not turned <= PAIRING_TOLERANCE:
        raise InvalidInput(
            f"grasp: expected a grasp of this hand; {where}, on which β differs by up to {turned:.3g} rad "
            "(build the grasp on this hand)"
        )
    return grasp  # type: ignore[return-value]


def hand_of(hand: Hand, grasp: object) -> Hand:
    """The hand to plan ``grasp`` on: ``grasp.hand`` if it is ``hand`` with contacts placed, else ``hand``.

    A synthesised cube grasp on spherical fingertips is made on ``hand`` with its contacts
    placed on the tip spheres (:func:`graspopt.model.placed.place_contacts`, same joints).
    """
    placed = getattr(grasp, "hand", None)
    return placed if isinstance(placed, PlacedHand) and placed.original is hand else hand


def grasping_finger(hand: Hand, grasp: Grasp, finger: object, name: str = "finger") -> str:
    """The name of ``finger`` (a name or a Finger of ``hand``), checked to be one of the grasp's."""
    f = hand.finger(finger).name  # type: ignore[arg-type]
    if f not in grasp.fingers:
        raise InvalidInput(f"{name}: expected one of the grasping fingers {', '.join(grasp.fingers)}, got {f!r}")
    return f
