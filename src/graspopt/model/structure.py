"""Recognise a paper-structured finger in a Pinocchio model and read its geometry.

A paper-structured finger (model.md, "A paper-structured finger") has exactly four revolute
joints on a fixed base: joint 1 turns about the yaw axis ``e_z``; joints 2–4 turn about axes
parallel to one flexion axis ``e_y`` perpendicular to ``e_z``; joints 2, 3, 4 and the contact
point all lie in the finger plane spanned by ``e_z`` and ``e_x = e_y × e_z`` (no sideways
offset along ``e_y``). Everything the closed form needs is read here from the model — link
lengths, offsets, zero angles, axis signs — never from constants.

Conventions (all in the *finger frame* F, which is joint 1's frame, yawed by θ1):

- ``e_z``: joint 1's axis as written in the model (so θ1 > 0 turns e_x towards e_y).
- ``e_y``: joint 2's axis as written in the model, times the finger's closing sign (so
  ``s2 = +1`` but on a mirrored URDF, where ``s2 = −1``); ``e_x = e_y × e_z``.
  A positive turn about ``e_y`` moves ``e_z`` towards ``e_x``: the *front* of the finger
  (the side it flexes towards, where its pad faces) is ``+e_x``.
- In-plane angles are measured in the (e_x, e_z) plane from ``e_x`` towards ``e_z``.
  A joint k whose axis is ``s_k e_y`` (s_k = ±1) changes them by ``−s_k θ_k``; so the angle of
  link L_k is ``ψ_k − Σ_{j<=k} s_j θ_j`` with ``ψ_k`` its angle at zero joint values.
- ω, the distal angle of eqs. (1)–(3), is the in-plane angle of L4 (joint 4 → contact).
  With this convention eq. (8) ``θ4 = −ω − θ2 − θ3`` of the paper holds for links that stand
  along +z at zero angles only up to the constant ``ψ4 = π/2``: the general form is
  ``θ4 = s4 (ψ4 − ω − θ2 − s3 θ3)`` (see :mod:`graspopt.solvers.closed_form`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import pinocchio as pin

from ..errors import UnsupportedFingerStructure
from .chain import mimic_secondary

__all__ = ["AXIS_ANGLE_TOLERANCE", "EXACT_ANGLE", "PaperFinger", "analyse_paper_finger", "joint_axis", "line_angle"]

#: Tolerance on lateral offsets when recognising the structure [m].
_TOL = 1e-9

#: Largest angle [rad] by which a finger's flexion axes may differ from parallel (and joint 2's
#: axis from perpendicular to the yaw axis) for the closed form to take it: 1e-3 rad covers a
#: URDF's rounding (``1.5707`` for π/2 tilts an axis by 9.6e-5 rad, ``1.571`` by 2.0e-4 rad) and
#: refuses any real misalignment (0.057°). Within it the closed form answers for the finger's
#: nominal geometry and :mod:`graspopt.solvers.polish` finishes on the true model.
AXIS_ANGLE_TOLERANCE = 1e-3

#: Largest angle [rad] still counted as exact: round-off of the placements' rotation matrices.
EXACT_ANGLE = 1e-12

_REVOLUTE = {"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned"}


@dataclass(frozen=True, eq=False)
class PaperFinger:
    """The geometry of a paper-structured finger, read from its Pinocchio model.

    Attributes:
        name: Finger name.
        base_rotation: Rotation of joint 1's frame at θ1 = 0 in the world frame (3, 3).
        base_translation: Origin of joint 1's frame in the world frame (3,) [m].
        e_x: Front (radial) axis of the finger plane, in joint 1's frame (3,).
        e_y: Flexion axis (joint 2's axis), in joint 1's frame (3,).
        e_z: Yaw axis (joint 1's axis), in joint 1's frame (3,).
        p2: Joint 2's position in the finger plane, ``(u, v)`` along (e_x, e_z) [m].
        lengths: ``(L2, L3, L4)`` [m].
        zero_angles: ``(ψ2, ψ3, ψ4)``, in-plane angles of L2, L3, L4 at zero joints [rad].
        signs: ``(s2, s3, s4)``, sign of joints 2–4's axes along ``e_y`` (s2 is the finger's
            closing sign: +1 but on a mirrored URDF).
        axis_deviation: The largest measured angle between the finger's axes and the paper's
            structure (flexion axes parallel, joint 2's axis perpendicular to the yaw axis)
            [rad]; at most :data:`AXIS_ANGLE_TOLERANCE`.
        lateral_deviation: The largest offset of a joint or the contact point from the finger
            plane [m].
    """

    name: str
    base_rotation: np.ndarray
    base_translation: np.ndarray
    e_x: np.ndarray
    e_y: np.ndarray
    e_z: np.ndarray
    p2: tuple[float, float]
    lengths: tuple[float, float, float]
    zero_angles: tuple[float, float, float]
    signs: tuple[int, int, int]
    axis_deviation: float = 0.0
    lateral_deviation: float = 0.0

    @property
    def exact(self) -> bool:
        """Whether the finger has the paper's structure to round-off (the closed form is then exact)."""
        return self.axis_deviation <= EXACT_ANGLE and self.lateral_deviation <= _TOL

    @cached_property
    def world_axes(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(e_x, e_y, e_z)`` in the world frame at θ1 = 0 (``base_rotation @ e``), computed once."""
        R = self.base_rotation
        return R @ self.e_x, R @ self.e_y, R @ self.e_z


def line_angle(u: np.ndarray, v: np.ndarray) -> float:
    """The angle between the lines along ``u`` and ``v``, in [0, π/2] [rad].

    ``atan2(|u × v|, |u · v|)``: accurate for small angles, where ``acos`` of a dot product
    loses half the digits (a tilt of 4.5e-5 rad changes the cosine by only 1e-9).
    """
    return math.atan2(float(np.linalg.norm(np.cross(u, v))), abs(float(u @ v)))


def joint_axis(model: pin.Model, joint_id: int) -> np.ndarray:
    """Unit axis of a revolute joint in its own frame, read from the model.

    A mimic joint gives the axis of the joint it moves (its own ``<axis>``; the coupling's
    multiplier is not folded in).
    """
    joint = model.joints[joint_id]
    short = joint.shortname()
    if short == "JointModelMimic":
        return mimic_secondary(model, joint_id)[1]
    if short == "JointModelRevoluteUnaligned":
        axis = np.asarray(joint.extract().axis, dtype=float)
    else:
        axis = np.zeros(3)
        axis["XYZ".index(short[-1])] = 1.0
    return axis / np.linalg.norm(axis)


def analyse_paper_finger(
    model: pin.Model, name: str, joint_ids: tuple[int, ...], contact_frame_id: int, closing_sign: int = 1
) -> PaperFinger:
    """Read the paper structure of one finger, or raise why it does not have it.

    Args:
        model: The hand's Pinocchio model.
        name: Finger name (for messages).
        joint_ids: The finger's joint ids from the base outwards.
        contact_frame_id: The contact frame's id.
        closing_sign: +1 if the finger closes by positive turns of joint 2 as written, −1 for
            a mirrored URDF (:attr:`graspopt.model.hand.Finger.closing_sign`): ``e_y`` is joint
            2's axis times it, so that the front ``e_x`` is the side the finger closes to.

    Raises:
        UnsupportedFingerStructure: naming the joint that breaks the structure.
    """
    names = [model.names[j] for j in joint_ids]
    if len(joint_ids) != 4:
        last = names[-1] if names else model.frames[contact_frame_id].name
        raise UnsupportedFingerStructure(
            name,
            last,
            f"ends a chain of {len(joint_ids)} joints ({', '.join(names)}); "
            "the closed form needs exactly 4 revolute joints",
        )
    for j, jn in zip(joint_ids, names, strict=True):
        if model.joints[j].shortname() not in _REVOLUTE:
            raise UnsupportedFingerStructure(
                name, jn, f"is a {model.joints[j].shortname()}; the closed form needs revolute joints"
            )
    j1 = joint_ids[0]
    if model.parents[j1] != 0:
        raise UnsupportedFingerStructure(
            name,
            names[0],
            f"is mounted on the moving joint {model.names[model.parents[j1]]!r}; "
            "the closed form needs a finger on a fixed base",
        )
    for a, b in zip(joint_ids[:-1], joint_ids[1:], strict=True):
        if model.parents[b] != a:
            raise UnsupportedFingerStructure(name, model.names[b], "is not the child of the previous finger joint")

    # Placements of joints 2..4 and the contact frame in joint 1's frame F, at zero angles.
    placements = [pin.SE3.Identity()]
    for j in joint_ids[1:]:
        placements.append(placements[-1] * model.jointPlacements[j])
    frame = model.frames[contact_frame_id]
    if frame.parentJoint != joint_ids[-1]:
        raise UnsupportedFingerStructure(
            name,
            model.names[frame.parentJoint],
            f"carries the contact frame {frame.name!r} instead of the last finger joint",
        )
    p_contact = (placements[-1] * frame.placement).translation

    e_z = joint_axis(model, j1)
    axes = [placements[k].rotation @ joint_axis(model, joint_ids[k]) for k in range(1, 4)]
    e_y = (1.0 if closing_sign >= 0 else -1.0) * axes[0]
    off_perpendicular = math.pi / 2 - line_angle(e_y, e_z)
    if off_perpendicular > AXIS_ANGLE_TOLERANCE:
        raise UnsupportedFingerStructure(
            name,
            names[1],
            f"has an axis at {math.degrees(math.pi / 2 - off_perpendicular):.4f} deg to the yaw axis of {names[0]!r} "
            f"({off_perpendicular:.3g} rad from perpendicular); the closed form needs it perpendicular within "
            f"{AXIS_ANGLE_TOLERANCE:g} rad",
        )
    deviation = off_perpendicular
    # The finger plane's axes, orthonormal: e_y without its (tolerated) component along e_z.
    e_y = e_y - float(e_y @ e_z) * e_z
    e_y = e_y / np.linalg.norm(e_y)
    signs = [1 if closing_sign >= 0 else -1]
    for k in (1, 2):
        angle = line_angle(axes[k], axes[0])
        if angle > AXIS_ANGLE_TOLERANCE:
            raise UnsupportedFingerStructure(
                name,
                names[k + 1],
                f"has an axis at {angle:.3g} rad ({math.degrees(angle):.4f} deg) to the flexion axis of "
                f"{names[1]!r}; the closed form needs the flexion axes parallel within {AXIS_ANGLE_TOLERANCE:g} rad",
            )
        deviation = max(deviation, angle)
        signs.append(1 if float(axes[k] @ e_y) > 0 else -1)
    e_x = np.cross(e_y, e_z)

    points = [placements[k].translation for k in range(1, 4)] + [p_contact]
    labels = names[1:] + [frame.name]
    lateral_max = 0.0
    for point, label in zip(points, labels, strict=True):
        lateral = float(point @ e_y)
        # A tolerated tilt moves points off the plane by up to the tilt times their distance.
        allowed = _TOL + (AXIS_ANGLE_TOLERANCE * float(np.linalg.norm(point)) if deviation > EXACT_ANGLE else 0.0)
        if abs(lateral) > allowed:
            raise UnsupportedFingerStructure(
                name,
                label,
                f"lies {1e3 * lateral:.6f} mm off the finger plane along the flexion axis; "
                f"the closed form needs 0 mm (at most {1e3 * allowed:.6f} mm; the finger plane must contain the "
                "yaw axis)",
            )
        lateral_max = max(lateral_max, abs(lateral))
    uv = [(float(p @ e_x), float(p @ e_z)) for p in points]
    lengths, zeros = [], []
    for k in range(3):
        du, dv = uv[k + 1][0] - uv[k][0], uv[k + 1][1] - uv[k][1]
        length = math.hypot(du, dv)
        if length < 1e-6:
            raise UnsupportedFingerStructure(
                name,
                labels[k + 1],
                f"is {1e3 * length:.6f} mm from {labels[k]!r}; "
                "the closed form needs links of non-zero length (>= 0.001 mm)",
            )
        lengths.append(length)
        zeros.append(math.atan2(dv, du))

    base = model.jointPlacements[j1]
    return PaperFinger(
        name=name,
        base_rotation=np.array(base.rotation),
        base_translation=np.array(base.translation),
        e_x=e_x,
        e_y=e_y,
        e_z=e_z,
        p2=uv[0],
        lengths=(lengths[0], lengths[1], lengths[2]),
        zero_angles=(zeros[0], zeros[1], zeros[2]),
        signs=(signs[0], signs[1], signs[2]),
        axis_deviation=deviation,
        lateral_deviation=lateral_max,
    )
