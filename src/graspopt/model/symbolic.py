"""CasADi expressions of frame placements, evaluated along a :class:`FrameChain`.

PyPI's ``pin`` wheels ship no ``pinocchio.casadi``, so the symbolic forward kinematics is
built here from the same :class:`~graspopt.model.chain.FrameChain` that :mod:`graspopt.model.kinematics`
evaluates numerically (see :mod:`graspopt.model.chain` for the convention). Every result is in the
world frame W: rotations map frame axes to W axes, positions are in metres, position
Jacobians are world-aligned with columns indexed by the model's tangent index ``idx_v``
(Pinocchio's ``LOCAL_WORLD_ALIGNED`` translational rows).

Build a :class:`casadi.Function` once with :func:`fk_function` and call it (or its
``.map(N)``) many times; do not rebuild expressions per sample.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import casadi as ca
import numpy as np
import pinocchio as pin

from ..errors import InvalidInput
from .chain import FixedStep, FrameChain, frame_chain

__all__ = ["SymbolicPlacement", "fk_function", "frame_jacobian_sx", "frame_placement_sx"]


class SymbolicPlacement(NamedTuple):
    """A frame's placement in the world frame W as CasADi expressions of q.

    Unpacks as ``R, p = frame_placement_sx(chain, q)``.

    Attributes:
        rotation: 3×3 rotation matrix, frame axes in W.
        position: 3×1 frame origin in W [m].
    """

    rotation: ca.SX | ca.MX
    position: ca.SX | ca.MX


def _check_q(chain: FrameChain, q: ca.SX | ca.MX) -> None:
    if not isinstance(q, (ca.SX, ca.MX)):
        raise InvalidInput(
            f"q for frame {chain.frame_name!r}: expected a casadi SX or MX column of size "
            f"{chain.nq}, got {type(q).__name__}"
        )
    if q.shape != (chain.nq, 1):
        raise InvalidInput(f"q for frame {chain.frame_name!r}: expected shape ({chain.nq}, 1), got {q.shape}")


def _axis_rotation(axis: np.ndarray, qi: ca.SX | ca.MX) -> ca.SX | ca.MX:
    """Rotation by qi [rad] about the unit vector ``axis`` (Rodrigues)."""
    c, s = ca.cos(qi), ca.sin(qi)
    nz = np.flatnonzero(axis)
    if nz.size == 1 and abs(axis[nz[0]]) == 1.0:  # ±e_k: exact entries, structural zeros
        k = int(nz[0])
        s = s if axis[k] > 0 else -s
        a, b = (k + 1) % 3, (k + 2) % 3
        rot = ca.SX.eye(3) if isinstance(qi, ca.SX) else ca.MX.eye(3)
        rot[a, a] = c
        rot[b, b] = c
        rot[b, a] = s
        rot[a, b] = -s
        return rot
    ax = ca.DM(axis.reshape(3, 1))
    skew = ca.DM([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return c * ca.DM.eye(3) + s * skew + (1 - c) * ca.mtimes(ax, ax.T)


def frame_placement_sx(chain: FrameChain, q: ca.SX | ca.MX) -> SymbolicPlacement:
    """Symbolic placement of the chain's frame in the world frame W.

    Args:
        chain: The frame's chain (:func:`graspopt.model.chain.frame_chain`).
        q: The configuration, a casadi SX (or MX) column of size ``chain.nq`` [rad, m].

    Returns:
        The rotation (3×3) and the position (3×1) [m] of the frame in W, expressions of q.

    Raises:
        InvalidInput: ``q`` is not a casadi SX/MX of shape (nq, 1).
    """
    _check_q(chain, q)
    rot: ca.DM | ca.SX | ca.MX = ca.DM.eye(3)
    pos: ca.DM | ca.SX | ca.MX = ca.DM.zeros(3, 1)
    for step in chain.steps:
        if isinstance(step, FixedStep):
            pos = pos + ca.mtimes(rot, ca.DM(step.translation.reshape(3, 1)))
            rot = ca.mtimes(rot, ca.DM(step.rotation))
            continue
        qi = q[step.idx_q]
        if step.scaling != 1.0 or step.offset != 0.0:  # a mimic joint follows its leader
            qi = step.scaling * qi + step.offset
        if step.kind == "prismatic":
            pos = pos + ca.mtimes(rot, ca.DM(step.axis.reshape(3, 1))) * qi
        else:
            rot = ca.mtimes(rot, _axis_rotation(step.axis, qi))
    kind = type(q)
    return SymbolicPlacement(kind(rot), kind(pos))


def _q_to_v(chains: Sequence[FrameChain]) -> ca.DM:
    """nq×nv selection: column idx_v of a chain joint picks its coordinate idx_q."""
    sel = ca.DM(chains[0].nq, chains[0].nv)
    for chain in chains:
        for step in chain.joints:
            sel[step.idx_q, step.idx_v] = 1.0
    return sel


def frame_jacobian_sx(chain: FrameChain, q: ca.SX | ca.MX) -> ca.SX | ca.MX:
    """Symbolic world-aligned positional Jacobian of the chain's frame origin.

    Computed with ``casadi.jacobian`` of :func:`frame_placement_sx`'s position; its columns
    are ordered by the tangent index ``idx_v`` (all chain joints have nq = nv = 1, so
    d p / d q[idx_q] is the column idx_v).

    Args:
        chain: The frame's chain (:func:`graspopt.model.chain.frame_chain`).
        q: A casadi SX (or MX) *symbol* of shape (nq, 1) [rad, m].

    Returns:
        3×nv Jacobian [m/rad or m/m].

    Raises:
        InvalidInput: ``q`` is not a casadi symbol of shape (nq, 1).
    """
    _check_q(chain, q)
    if not q.is_valid_input():
        raise InvalidInput(
            f"q for frame {chain.frame_name!r} must be a purely symbolic vector "
            f"(e.g. casadi.SX.sym('q', {chain.nq})) to differentiate with respect to it"
        )
    _, pos = frame_placement_sx(chain, q)
    return ca.mtimes(ca.jacobian(pos, q), _q_to_v([chain]))


def fk_function(
    model: pin.Model,
    frames: Sequence[str | int],
    *,
    jacobian: bool = False,
    name: str = "fk",
) -> ca.Function:
    """A CasADi Function giving the placements (and Jacobians) of several frames.

    The Function maps ``q`` (nq×1, [rad, m]) to, with K = ``len(frames)`` and rows
    ``3k .. 3k+2`` belonging to ``frames[k]``:

    - ``p``: 3K×1 stacked positions in W [m];
    - ``R``: 3K×3 stacked rotation matrices (frame axes in W);
    - ``J`` (only with ``jacobian=True``): 3K×nv stacked world-aligned positional Jacobians
      (``d p / dt = J v``).

    ``f.map(N)`` evaluates N configurations given as columns of an nq×N matrix; its outputs
    are the per-sample outputs side by side (p: 3K×N, R: 3K×3N, J: 3K×nv·N).

    Args:
        model: The Pinocchio model.
        frames: Frame names or ids.
        jacobian: Also output ``J``.
        name: Name of the Function.

    Returns:
        The casadi.Function (SX-based), inputs ``["q"]``, outputs ``["p", "R"]`` or
        ``["p", "R", "J"]``.

    Raises:
        InvalidInput: ``frames`` is empty or an id is out of range.
        FrameNotFound: A frame name is not in the model.
        HandModelError: A chain holds an unsupported joint (see :func:`frame_chain`).
    """
    if isinstance(frames, (str, int)) or len(frames) == 0:
        raise InvalidInput(f"frames must be a non-empty sequence of frame names or ids, got {frames!r}")
    chains = [frame_chain(model, f) for f in frames]
    q = ca.SX.sym("q", model.nq)
    placements = [frame_placement_sx(ch, q) for ch in chains]
    p = ca.vertcat(*[pl.position for pl in placements])
    rot = ca.vertcat(*[pl.rotation for pl in placements])
    outputs = [p, rot]
    names = ["p", "R"]
    if jacobian:
        jq = ca.jacobian(p, q)  # d p / d q; chain joints have nq = nv = 1
        outputs.append(ca.mtimes(jq, _q_to_v(chains)))
        names.append("J")
    return ca.Function(name, [q], outputs, ["q"], names)
