"""A start for hands whose fingers stand on a ring and face its centre (generated hands).

The paper's start (:func:`graspopt.planning.start.initial_grasp`) needs two opposed fingers.
A hand from :class:`graspopt.model.generator.HandParameters` with ``n_fingers >= 3`` has its
fingers evenly on a circle, each facing the palm centre. :func:`ring_grasp` puts the object's
centre of mass on the palm axis at ``height`` above the finger bases and every fingertip on the
object's surface, distal phalanges parallel to the axis (ω = π/2), by the closed form per finger:
the n-finger analogue of the paper's start, used by the n-finger equilibrium studies and tests.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ..errors import UnsupportedFingerStructure
from ..model.grasp import Grasp, assemble_grasp, distinct_fingers
from ..model.hand import Hand
from ..model.objects import GraspedObject, Sphere
from ..solvers.closed_form import closed_form

__all__ = ["ring_grasp"]


def ring_grasp(
    hand: Hand,
    obj: GraspedObject | None = None,
    *,
    fingers: Sequence[str] | None = None,
    height: float = 0.10,
) -> Grasp:
    """The object on the palm axis, every fingertip on its surface (module docstring).

    Args:
        hand: A hand whose fingers' yaw axes are parallel and whose fingers face a common axis.
        obj: The object (default: the paper's 70 mm sphere); its ``com`` is replaced.
        fingers: The fingers in contact (default: all).
        height: Centre of mass above the centroid of the finger bases, along the yaw axis [m].

    Raises:
        UnsupportedFingerStructure: fingers that are not paper-structured or whose yaw axes
            differ.
        UnreachableTarget / OutsideJointLimits: a fingertip cannot reach the surface.
    """
    obj = Sphere() if obj is None else obj
    names = distinct_fingers(hand, fingers)
    pfs = [hand.paper_finger(f) for f in names]
    up = pfs[0].base_rotation @ pfs[0].e_z
    for f, pf in zip(names, pfs, strict=True):
        if not np.allclose(pf.base_rotation @ pf.e_z, up, atol=1e-9):
            raise UnsupportedFingerStructure(
                f, hand.finger(f).joint_names[0], "its yaw axis is not parallel to the first finger's"
            )
    com = np.mean([pf.base_translation for pf in pfs], axis=0) + float(height) * up
    q = hand.neutral()
    for f, pf in zip(names, pfs, strict=True):
        towards = com - pf.base_translation
        towards -= (towards @ up) * up
        front = towards / np.linalg.norm(towards)
        target = com - _reach(obj.moved_to(com), com, front) * front
        q = closed_form(hand, f, target, math.pi / 2, q_near=q).solution.apply(hand, q)
    return assemble_grasp(hand, obj.moved_to(com), q, names)


def _reach(obj: GraspedObject, com: np.ndarray, front: np.ndarray) -> float:
    """Distance from the centre to the surface along −front [m] (bisection to 1e-12 m)."""
    lo, hi = 0.0, 2.0 * obj.half_width * math.sqrt(3.0)  # inside at 0, outside at hi for a sphere or cube
    while hi - lo > 1e-12:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if float(obj.surface_distance(com - mid * front)) < 0.0 else (lo, mid)
    return 0.5 * (lo + hi)
