"""The grasp the manipulation starts from: the user's configuration or the paper's start.

The paper's start (sec. IV-A) places the object between two opposed paper-structured fingers
with the distal phalanges parallel, at the height farthest from the workspace's edges; the
grasp type and β are in :mod:`graspopt.model.grasp`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .. import checks
from ..contact.materials import Material, SoftContact
from ..errors import GraspoptError, InvalidInput, UnsupportedFingerStructure
from ..model.grasp import Grasp, assemble_grasp, check_hand, distinct_fingers, grasp_from_configuration
from ..model.hand import Hand
from ..model.objects import GraspedObject, Sphere
from ..model.structure import AXIS_ANGLE_TOLERANCE
from ..solvers.closed_form import closed_form

__all__ = ["DEFAULT_MATERIAL", "initial_grasp"]

#: The material a synthesised start assumes when none is given: the CLI's default, the softest
#: built-in material (its friction angle and clearance radius enter the equilibrium constraint).
DEFAULT_MATERIAL = "ecoflex-00-30"


def _opposed(hand: Hand, names: Sequence[str]) -> bool:
    """Whether the paper's start exists: two paper-structured fingers facing each other."""
    if len(names) != 2 or not all(hand.is_paper_structured(f) for f in names):
        return False
    pa, pb = (hand.paper_finger(f) for f in names)
    fronts = [pf.base_rotation @ pf.e_x for pf in (pa, pb)]
    ups = [pf.base_rotation @ pf.e_z for pf in (pa, pb)]
    gap = pb.base_translation - pa.base_translation
    span = float(np.linalg.norm(gap))
    tol = AXIS_ANGLE_TOLERANCE  # unit vectors: the angle between them, to first order
    return bool(
        span > 0
        and np.allclose(fronts[0], gap / span, atol=tol)
        and np.allclose(fronts[1], -gap / span, atol=tol)
        and np.allclose(ups[0], ups[1], atol=tol)
    )


def initial_grasp(
    hand: Hand,
    obj: GraspedObject | None = None,
    *,
    q: object = None,
    fingers: Sequence[str] | None = None,
    height: float | None = None,
    contact_tolerance: float = 1e-6,
    material: str | Material | SoftContact | None = None,
    synthesis: bool = True,
) -> Grasp:
    """The grasp the manipulation starts from.

    Three ways:

    - ``q`` given: the user's configuration; ``obj.com`` must be where the object's centre
      of mass is. Each contact must lie on the object's surface to ``contact_tolerance`` [m].
    - ``q`` not given: the paper's start (sec. IV-A) for two paper-structured fingers facing
      each other (the prototype): the object between the fingertips, distal phalanges
      parallel (along each finger's yaw axis, ω = π/2), the centre of mass midway between
      the fingertips on the line joining the finger bases, raised by ``height`` [m] above
      them. Without ``height``, the height whose start is farthest from the workspace's edges
      is used: it maximises the smaller of (a) each joint's distance to its limits and (b)
      each wrist's distance to the edges of its L2–L3 annulus, both as fractions of their
      ranges — so the object can move the most in every direction.
    - ``q`` not given and no paper's start (fingers without the paper's structure, not facing
      each other, or not two of them — any real hand): grasp synthesis,
      :func:`graspopt.planning.synthesis.synthesize_grasp` with ``material`` (default
      :data:`DEFAULT_MATERIAL`) and ``fingers`` (None: the best pair). The prototype keeps the
      paper's start.

    Args:
        hand: The hand.
        obj: The object (default: the paper's 70 mm sphere). Its ``com`` is ignored for the
            paper's start and replaced by the computed one.
        q: A user-given configuration [rad], or None for the paper's start.
        fingers: The fingers in contact (default: all fingers of the hand).
        height: COM height above the finger bases for the paper's start [m].
        contact_tolerance: Accepted distance of a user-given contact from the surface [m].
        material: The fingertip material a synthesised start is made for.
        synthesis: Fall back to grasp synthesis where the paper's start does not exist
            (``False``: raise as before).

    Raises:
        UnsupportedFingerStructure: the paper's start asked of fingers that do not have the
            paper's structure or do not face each other.
        InvalidInput: a contact off the object's surface, a finger named twice, bad shapes.
        UnreachableTarget / OutsideJointLimits: the paper's start is out of reach.
        GraspNotFound: grasp synthesis found no grasp (its message says what to change).
    """
    check_hand(hand)
    obj = Sphere() if obj is None else checks.instance("obj", obj, GraspedObject, "a graspopt.Sphere or graspopt.Cube")
    names = distinct_fingers(hand, fingers)
    if q is not None:
        return grasp_from_configuration(hand, obj, q, names, contact_tolerance=contact_tolerance)
    if synthesis and not _opposed(hand, names):
        from .synthesis import synthesize_grasp  # CasADi is loaded only where a start is synthesised

        chosen = material if material is not None else DEFAULT_MATERIAL
        return synthesize_grasp(hand, obj, chosen, fingers=None if fingers is None else names)
    if len(names) != 2:
        raise InvalidInput(f"the paper's start needs two fingers, got {len(names)} ({', '.join(names)}); give q")
    pa, pb = (hand.paper_finger(f) for f in names)
    fronts = [pf.base_rotation @ pf.e_x for pf in (pa, pb)]
    ups = [pf.base_rotation @ pf.e_z for pf in (pa, pb)]
    if not _opposed(hand, names):
        raise UnsupportedFingerStructure(
            names[1],
            hand.finger(names[1]).joint_names[0],
            f"does not face finger {names[0]!r} across a common yaw direction; the paper's start needs two "
            "opposed fingers (give q for other hands)",
        )
    up = ups[0]
    middle = 0.5 * (pa.base_translation + pb.base_translation)
    w = obj.half_width

    def start(h: float) -> np.ndarray:
        com = middle + h * up
        qq = hand.neutral()
        for f, front in zip(names, fronts, strict=True):
            sol = closed_form(hand, f, com - w * front, math.pi / 2, q_near=qq).solution
            qq = sol.apply(hand, qq)
        return qq

    height = _best_height(hand, names, start) if height is None else checks.real("height", height, "m")
    qq = start(float(height))
    return assemble_grasp(hand, obj.moved_to(middle + float(height) * up), qq, names)


def _wrist_margin(hand: Hand, finger: str, q: np.ndarray) -> float:
    """Distance of the wrist (joint 4) to the edges of the L2–L3 annulus, as a fraction."""
    pf = hand.paper_finger(finger)
    L2, L3, _ = pf.lengths
    f = hand.finger(finger)
    # Pinocchio names each joint's frame after the joint: joint 4 (the wrist) and joint 2.
    wrist, knuckle = (hand.frame_placement(f.joint_names[k], q).translation for k in (3, 1))
    r = float(np.linalg.norm(wrist - knuckle))
    inner, outer = abs(L2 - L3), L2 + L3
    return min(r - inner, outer - r) / (outer - inner)


def _best_height(hand: Hand, names: Sequence[str], start) -> float:  # noqa: ANN001
    """The COM height whose start is farthest from the workspace's edges (golden section)."""
    idx = [i for f in names for i in hand.finger(f).q_indices]
    lo_q, hi_q = hand.lower[idx], hand.upper[idx]

    def margin(h: float) -> float:
        try:
            q = start(h)
        except GraspoptError:  # unreachable or out of limits at this height: no margin
            return -math.inf
        limits = float(np.min(np.minimum(q[idx] - lo_q, hi_q - q[idx]) / (hi_q - lo_q)))
        return min(limits, *(_wrist_margin(hand, f, q) for f in names))

    grid = np.linspace(0.0, 0.5, 101)  # [m]: up to half a metre above the bases, 5 mm apart
    values = [margin(h) for h in grid]
    k = int(np.argmax(values))
    if not math.isfinite(values[k]):
        raise InvalidInput("the paper's start is out of reach at every height from 0 to 0.5 m; give q")
    a, b = grid[max(k - 1, 0)], grid[min(k + 1, len(grid) - 1)]
    g = (math.sqrt(5.0) - 1.0) / 2.0
    for _ in range(30):  # 10 mm bracket shrunk by 0.618^30: below 1e-8 m
        c, d = b - g * (b - a), a + g * (b - a)
        if margin(c) >= margin(d):
            b = d
        else:
            a = c
    return 0.5 * (a + b)
