"""The kinematic chain from the world to one frame of a Pinocchio model, as elementary steps.

One walk of a :class:`pinocchio.Model` turns a frame into a :class:`FrameChain`: an
alternating sequence of constant placements (:class:`FixedStep`) and one-degree-of-freedom
joint motions (:class:`JointStep`). The chain knows nothing of Pinocchio afterwards; it is the
single source that :mod:`graspopt.model.kinematics` (compiled, batched) and :mod:`graspopt.model.symbolic`
(CasADi SX) both evaluate, so the two cannot drift apart.

Convention (Pinocchio's): the placement of the frame in the world frame W is ::

    oMf = S_0 · S_1 · ... · S_k

where a fixed step is the constant transform ``x_parent = rotation @ x_child + translation``
(lengths in metres) and a joint step is a rotation by ``q[idx_q]`` [rad] about ``axis``
(revolute) or a translation by ``q[idx_q]`` [m] along ``axis`` (prismatic), ``axis`` a unit
vector in the joint's own frame (equal before and after the motion). The fixed steps come from
``model.jointPlacements`` (joint frame in its parent joint's frame) and the frame's
``placement`` (frame in its parent joint's frame); Pinocchio's URDF parser has already folded
fixed URDF joints into that placement. Consecutive fixed steps are composed into one, and
exact identities are dropped.

Supported joints: revolute ``JointModelRX/RY/RZ`` and ``JointModelRevoluteUnaligned``,
prismatic ``JointModelPX/PY/PZ`` and ``JointModelPrismaticUnaligned`` (all nq = nv = 1), and
``JointModelMimic`` of one of them (a URDF ``<mimic>`` parsed with ``mimic=True``): its
coordinate is ``scaling · q[idx_q] + offset``, ``idx_q`` (and ``idx_v``) being its leader's,
so a chain can hold two steps on one coordinate. Anything else on the chain (free-flyer,
planar, spherical, translation, continuous ``RUBX``/``RevoluteUnboundedUnaligned`` with its
(cos, sin) coordinates, helical, universal, composite) raises
:class:`~graspopt.errors.HandModelError` naming the joint and its type. Joints of the model
that are not on the chain are not inspected.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..errors import FrameNotFound, HandModelError, InvalidInput

__all__ = ["FixedStep", "FrameChain", "JointStep", "frame_chain", "mimic_secondary"]

#: Pinocchio joint types read by :func:`frame_chain`: shortname -> (kind, axis index or None).
#: An axis index k means the axis is +e_k of the joint frame; None means "read it from the
#: joint model" (the unaligned types).
_SUPPORTED: dict[str, tuple[str, int | None]] = {
    "JointModelRX": ("revolute", 0),
    "JointModelRY": ("revolute", 1),
    "JointModelRZ": ("revolute", 2),
    "JointModelRevoluteUnaligned": ("revolute", None),
    "JointModelPX": ("prismatic", 0),
    "JointModelPY": ("prismatic", 1),
    "JointModelPZ": ("prismatic", 2),
    "JointModelPrismaticUnaligned": ("prismatic", None),
}

#: What the unsupported types are, and what to write instead, for the error message.
_UNSUPPORTED_HINT: dict[str, str] = {
    "JointModelFreeFlyer": "a floating joint (6 dof); fix the base (no root free-flyer, no 'floating' URDF joint)",
    "JointModelPlanar": "a planar joint (3 dof); use revolute/prismatic joints",
    "JointModelSpherical": "a spherical joint (3 dof); use three revolute joints",
    "JointModelSphericalZYX": "a spherical ZYX joint (3 dof); use three revolute joints",
    "JointModelTranslation": "a 3-dof translation joint; use three prismatic joints",
    "JointModelRUBX": "a continuous joint (unbounded, nq = 2); use a 'revolute' joint with limits",
    "JointModelRUBY": "a continuous joint (unbounded, nq = 2); use a 'revolute' joint with limits",
    "JointModelRUBZ": "a continuous joint (unbounded, nq = 2); use a 'revolute' joint with limits",
    "JointModelRevoluteUnboundedUnaligned": "a continuous joint (unbounded, nq = 2); use a "
    "'revolute' joint with limits",
    "JointModelHX": "a helical joint; use a revolute and a prismatic joint",
    "JointModelHY": "a helical joint; use a revolute and a prismatic joint",
    "JointModelHZ": "a helical joint; use a revolute and a prismatic joint",
    "JointModelHelicalUnaligned": "a helical joint; use a revolute and a prismatic joint",
    "JointModelUniversal": "a universal joint (2 dof); use two revolute joints",
    "JointModelComposite": "a composite joint; use one joint per degree of freedom",
}

_AXIS_NORM_TOL = 1e-9  # relative; Pinocchio stores unaligned axes normalised


def _frozen(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)  # a private copy
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class FixedStep:
    """A constant placement of a child frame in its parent frame.

    ``x_parent = rotation @ x_child + translation``.

    Attributes:
        rotation: (3, 3) rotation matrix, child axes in the parent frame (read-only).
        translation: (3,) child origin in the parent frame [m] (read-only).
    """

    rotation: np.ndarray
    translation: np.ndarray


@dataclass(frozen=True, eq=False)
class JointStep:
    """A one-degree-of-freedom joint motion, expressed in the joint's own frame.

    Revolute: a right-handed rotation by ``q[idx_q]`` [rad] about ``axis``; prismatic: a
    translation by ``q[idx_q]`` [m] along ``axis``. ``axis`` is the same vector before and
    after the motion.

    Attributes:
        name: Joint name in the model.
        joint_id: Joint index in the model (``model.joints[joint_id]``).
        joint_type: Pinocchio's shortname, e.g. ``"JointModelRY"``.
        kind: ``"revolute"`` or ``"prismatic"``.
        axis: (3,) unit axis in the joint frame (read-only).
        axis_index: k if ``axis`` is exactly +e_k (the RX/RY/RZ, PX/PY/PZ types), else None.
        idx_q: Index of the joint's coordinate in the configuration vector q (a mimic
            joint: its leader's).
        idx_v: Index of the joint's velocity in the tangent vector v (columns of Jacobians).
        scaling: The joint's value is ``scaling · q[idx_q] + offset`` (1 and 0 but for a
            mimic joint) [-], [rad or m].
        offset: See ``scaling``.
    """

    name: str
    joint_id: int
    joint_type: str
    kind: str
    axis: np.ndarray
    axis_index: int | None
    idx_q: int
    idx_v: int
    scaling: float = 1.0
    offset: float = 0.0


@dataclass(frozen=True, eq=False)
class FrameChain:
    """The chain of placements and joint motions from the world frame W to one frame.

    Attributes:
        frame_name: Name of the frame.
        frame_id: Its index in ``model.frames``.
        steps: The steps, world side first; composing them left to right gives the frame's
            placement in W.
        nq: Size of the model's configuration vector q.
        nv: Size of the model's tangent vector v (number of Jacobian columns).
    """

    frame_name: str
    frame_id: int
    steps: tuple[FixedStep | JointStep, ...]
    nq: int
    nv: int

    @property
    def joints(self) -> tuple[JointStep, ...]:
        """The joint steps, world side first."""
        return tuple(s for s in self.steps if isinstance(s, JointStep))

    @property
    def q_indices(self) -> tuple[int, ...]:
        """Indices into q of the chain's joints, world side first, each once.

        A mimic joint reads its leader's index.
        """
        return tuple(dict.fromkeys(s.idx_q for s in self.joints))

    @property
    def v_indices(self) -> tuple[int, ...]:
        """Indices into v (Jacobian columns) of the chain's joints, world side first (each once)."""
        return tuple(dict.fromkeys(s.idx_v for s in self.joints))


def _frame_id(model: pin.Model, frame: str | int) -> int:
    if isinstance(frame, (bool, np.bool_)) or not isinstance(frame, (str, int, np.integer)):
        raise InvalidInput(f"frame must be a frame name (str) or id (int), got {frame!r}")
    if isinstance(frame, str):
        if not model.existFrame(frame):
            raise FrameNotFound("frame", frame, {f.name for f in model.frames})
        return int(model.getFrameId(frame))
    fid = int(frame)
    if not 0 <= fid < model.nframes:
        raise InvalidInput(
            f"frame id {fid} is out of range: the model has {model.nframes} frames (ids 0..{model.nframes - 1})"
        )
    return fid


def mimic_secondary(model: pin.Model, j: int) -> tuple[str, np.ndarray, float, float]:
    """What a ``JointModelMimic`` moves: ``(kind, unit axis, scaling, offset)``.

    Pinocchio's Python bindings do not expose the mimicking joint's own model, so its axis is
    read from the motion subspace: ``S = scaling · S_secondary`` (angular part for a revolute
    joint, linear part for a prismatic one).

    Raises:
        HandModelError: a zero multiplier (the joint is then fixed: lock it or make it fixed),
            or a mimicked motion that is neither a pure rotation nor a pure translation.
    """
    jm = model.joints[j]
    ext = jm.extract()
    scaling, offset = float(ext.scaling), float(ext.offset)
    name = model.names[j]
    if not (np.isfinite(scaling) and np.isfinite(offset)) or scaling == 0.0:
        raise HandModelError(
            f"mimic joint {name!r} has multiplier {scaling} and offset {offset}; expected a finite, "
            "non-zero multiplier (a zero multiplier fixes the joint: make it a 'fixed' joint)"
        )
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    motion = np.array(data.joints[j].S, dtype=float).reshape(6) / scaling
    lin, ang = motion[:3], motion[3:]
    if np.linalg.norm(lin) == 0.0 and np.linalg.norm(ang) > 0.0:
        kind, axis = "revolute", ang
    elif np.linalg.norm(ang) == 0.0 and np.linalg.norm(lin) > 0.0:
        kind, axis = "prismatic", lin
    else:
        raise HandModelError(
            f"mimic joint {name!r} moves by twist {motion.tolist()}; graspopt supports mimic "
            "joints that are one revolute or one prismatic joint"
        )
    return kind, axis / np.linalg.norm(axis), scaling, offset


def _joint_step(model: pin.Model, j: int, frame_name: str) -> JointStep:
    jm = model.joints[j]
    name = model.names[j]
    short = jm.shortname()
    scaling, offset = 1.0, 0.0
    if short == "JointModelMimic":
        kind, axis, scaling, offset = mimic_secondary(model, j)
        basis = np.flatnonzero(axis)
        axis_index = int(basis[0]) if basis.size == 1 and axis[basis[0]] == 1.0 else None
    elif short not in _SUPPORTED:
        hint = _UNSUPPORTED_HINT.get(short, "a joint type graspopt does not support")
        raise HandModelError(
            f"joint {name!r} on the chain to frame {frame_name!r} has type {short}: {hint}. "
            f"Supported: revolute (RX, RY, RZ, RevoluteUnaligned) and prismatic "
            f"(PX, PY, PZ, PrismaticUnaligned) joints"
        )
    else:
        kind, axis_index = _SUPPORTED[short]
        if axis_index is not None:
            axis = np.zeros(3)
            axis[axis_index] = 1.0
        else:
            axis = np.array(jm.extract().axis, dtype=float).reshape(3)
            norm = float(np.linalg.norm(axis))
            if not np.isfinite(norm) or norm == 0.0:
                raise HandModelError(
                    f"joint {name!r} ({short}) on the chain to frame {frame_name!r} has axis "
                    f"{axis.tolist()}, which has no direction; give it a non-zero <axis xyz>"
                )
            if abs(norm - 1.0) > _AXIS_NORM_TOL:
                axis = axis / norm
        if jm.nq != 1 or jm.nv != 1:  # cannot happen for the supported types; guards new versions
            raise HandModelError(f"joint {name!r} ({short}) has nq={jm.nq}, nv={jm.nv}; expected 1, 1")
    return JointStep(
        name=name,
        joint_id=j,
        joint_type=short,
        kind=kind,
        axis=_frozen(axis),
        axis_index=axis_index,
        idx_q=int(jm.idx_q),
        idx_v=int(jm.idx_v),
        scaling=scaling,
        offset=offset,
    )


def _is_identity(rotation: np.ndarray, translation: np.ndarray) -> bool:
    return bool(np.array_equal(rotation, np.eye(3)) and not np.any(translation))


def frame_chain(model: pin.Model, frame: str | int) -> FrameChain:
    """Extract the chain of steps from the world frame to a frame of a Pinocchio model.

    Args:
        model: The Pinocchio model (e.g. from ``pinocchio.buildModelFromUrdf``).
        frame: Frame name, or index into ``model.frames``.

    Returns:
        The frame's :class:`FrameChain`: fixed placements and joint motions from W to the
        frame, consecutive fixed placements composed into one.

    Raises:
        FrameNotFound: No frame has that name.
        InvalidInput: ``frame`` is neither a str nor an int, or an id out of range.
        HandModelError: A joint on the chain is not a supported 1-dof revolute/prismatic
            joint (the message names the joint, its Pinocchio type and what to use instead),
            or an unaligned joint has a zero axis.
    """
    fid = _frame_id(model, frame)
    fr = model.frames[fid]
    raw: list[FixedStep | JointStep] = []
    for j in list(model.supports[fr.parentJoint])[1:]:  # [0] is the universe
        placement = model.jointPlacements[j]
        raw.append(FixedStep(np.array(placement.rotation), np.array(placement.translation)))
        raw.append(_joint_step(model, j, fr.name))
    raw.append(FixedStep(np.array(fr.placement.rotation), np.array(fr.placement.translation)))

    steps: list[FixedStep | JointStep] = []
    pending: tuple[np.ndarray, np.ndarray] | None = None  # composed run of fixed steps
    for step in raw:
        if isinstance(step, FixedStep):
            if pending is None:
                pending = (step.rotation, step.translation)
            else:
                rot, trans = pending
                pending = (rot @ step.rotation, rot @ step.translation + trans)
            continue
        if pending is not None and not _is_identity(*pending):
            steps.append(FixedStep(_frozen(pending[0]), _frozen(pending[1])))
        pending = None
        steps.append(step)
    if pending is not None and not _is_identity(*pending):
        steps.append(FixedStep(_frozen(pending[0]), _frozen(pending[1])))

    return FrameChain(
        frame_name=fr.name,
        frame_id=fid,
        steps=tuple(steps),
        nq=int(model.nq),
        nv=int(model.nv),
    )
