"""Batched numpy forward kinematics and positional Jacobians along a :class:`FrameChain`.

Evaluates the steps of a :class:`~graspopt.model.chain.FrameChain` (see :mod:`graspopt.model.chain`
for the convention) for a whole batch of configurations at once, with no Python loop over
configurations: the rotation and the position are held entry by entry, each entry a constant
shared by the batch or a (B,) array, and each chain step is a handful of vectorised
operations on those arrays (constants folded, so the zeros of a finger's structure cost
nothing). Large batches are cut into blocks of ``_BLOCK`` (8192) configurations so that the
arrays stay in the CPU cache. Per step:

- a fixed step multiplies by a constant rotation (skipped when it is the identity) and adds
  the rotated constant translation;
- a revolute joint about ±e_k (RX/RY/RZ, or an "unaligned" axis that is exactly ±e_k, like
  the Allegro thumb's ``-1 0 0``) mixes two columns of the rotation with cos q, sin q;
- any other revolute axis a applies Rodrigues' ``Rot(a, q) = c I + s [a]× + (1 − c) a aᵀ``;
- a prismatic joint adds ``q · R a`` to the position.

All results are in the world frame W (the model's root frame): rotations map frame axes to W
axes, positions are in metres, Jacobians are world-aligned (Pinocchio's
``LOCAL_WORLD_ALIGNED``) and their columns are indexed by the model's tangent index ``idx_v``.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..errors import InvalidInput
from .chain import FixedStep, FrameChain, JointStep

__all__ = ["FramePoses", "forward", "frame_jacobian", "walk"]


class FramePoses(NamedTuple):
    """Placements of one frame in the world frame W, for a batch of configurations.

    Unpacks as ``R, p = forward(chain, q)``.

    Attributes:
        rotation: (N, 3, 3) rotation matrices, frame axes in W (``(3, 3)`` for a single q).
        position: (N, 3) frame origins in W [m] (``(3,)`` for a single q).
    """

    rotation: np.ndarray
    position: np.ndarray


def _as_batch(chain: FrameChain, q: object) -> tuple[np.ndarray, bool]:
    """Return q as a float (N, nq) array and whether the input was a single (nq,) vector."""
    arr = np.asarray(q, dtype=float)
    if arr.ndim not in (1, 2) or arr.shape[-1] != chain.nq:
        raise InvalidInput(
            f"q for frame {chain.frame_name!r}: expected shape ({chain.nq},) or (N, {chain.nq}), got {arr.shape}"
        )
    if not np.isfinite(arr).all():
        bad = tuple(int(i) for i in np.argwhere(~np.isfinite(arr))[0])
        raise InvalidInput(f"q for frame {chain.frame_name!r} has a non-finite value at index {bad}: {arr[bad]}")
    single = arr.ndim == 1
    if single:
        arr = arr[None, :]
    return arr, single


#: One entry of a batched 3-vector or 3x3 matrix: a constant (float) shared by the whole batch,
#: or an (N,) array. Constants are folded (0·x = 0, 1·x = x, x + 0 = x, all exact in IEEE
#: arithmetic for finite x), so structural zeros of the chain cost nothing.
_Entry = float | np.ndarray


def _scale(x: _Entry, c: float) -> _Entry:
    if c == 0.0:
        return 0.0
    if c == 1.0:
        return x
    if c == -1.0:
        return -x
    return x * c


def _mul(x: _Entry, y: _Entry) -> _Entry:
    if not isinstance(x, np.ndarray):
        return _scale(y, float(x))
    if not isinstance(y, np.ndarray):
        return _scale(x, float(y))
    return x * y


def _add(x: _Entry, y: _Entry) -> _Entry:
    if not isinstance(x, np.ndarray) and x == 0.0:
        return y
    if not isinstance(y, np.ndarray) and y == 0.0:
        return x
    return x + y


def _sub(x: _Entry, y: _Entry) -> _Entry:
    if not isinstance(y, np.ndarray) and y == 0.0:
        return x
    if not isinstance(x, np.ndarray) and x == 0.0:
        return -y
    return x - y


def _lincomb(xs: list[_Entry], cs: list[_Entry]) -> _Entry:
    acc: _Entry = 0.0
    for x, c in zip(xs, cs, strict=True):
        acc = _add(acc, _mul(x, c))
    return acc


_Mat = list[list[_Entry]]  # rows of entries
_Vec = list[_Entry]


def _signed_axis(axis: np.ndarray) -> tuple[int, float] | None:
    """(k, ±1) if ``axis`` is exactly ±e_k, else None."""
    nz = np.flatnonzero(axis)
    if nz.size == 1 and abs(axis[nz[0]]) == 1.0:
        return int(nz[0]), float(np.sign(axis[nz[0]]))
    return None


def _rotate_about_basis_axis(rot: _Mat, k: int, c: _Entry, s: _Entry) -> _Mat:
    """R · Rot(e_k, q) given c = cos q, s = sin q: mixes columns a = k+1, b = k+2 (mod 3)."""
    a, b = (k + 1) % 3, (k + 2) % 3
    out: _Mat = []
    for row in rot:
        new = [0.0, 0.0, 0.0]
        new[k] = row[k]
        new[a] = _add(_mul(row[a], c), _mul(row[b], s))
        new[b] = _sub(_mul(row[b], c), _mul(row[a], s))
        out.append(new)
    return out


def _rotate_about_axis(rot: _Mat, axis: np.ndarray, c: np.ndarray, s: np.ndarray) -> _Mat:
    """R · Rot(a, q) with Rodrigues' Rot = c I + s [a]x + (1 - c) a aᵀ, a a unit vector."""
    ax = [float(v) for v in axis]
    skew = [[0.0, -ax[2], ax[1]], [ax[2], 0.0, -ax[0]], [-ax[1], ax[0], 0.0]]
    one_c = 1.0 - c
    m = [
        [_add(_add(c if j == k else 0.0, _mul(s, skew[j][k])), _mul(one_c, ax[j] * ax[k])) for k in range(3)]
        for j in range(3)
    ]
    return [[_lincomb(row, [m[j][k] for j in range(3)]) for k in range(3)] for row in rot]


def walk(
    chain: FrameChain, q: np.ndarray, record_joints: bool
) -> tuple[_Mat, _Vec, list[tuple[JointStep, _Vec, _Vec]]]:
    """Compose the chain's steps for a batch q (N, nq), entry by entry (the kernel of :func:`forward`).

    For callers that combine entries themselves without building (N, 3, 3) arrays (e.g.
    :mod:`graspopt.contact.fingertips`). Each entry is a float shared by the batch or an (N,) array.

    Returns:
        The frame's rotation (3 × 3 entries) and position (3 entries) [m] in W, and, if
        ``record_joints``, for each joint step its unit axis and its origin in W [m].
    """
    rot: _Mat = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    pos: _Vec = [0.0, 0.0, 0.0]
    joints: list[tuple[JointStep, _Vec, _Vec]] = []
    for step in chain.steps:
        if isinstance(step, FixedStep):
            t = [float(v) for v in step.translation]
            pos = [_add(pos[i], _lincomb(rot[i], t)) for i in range(3)]
            if not np.array_equal(step.rotation, np.eye(3)):
                cols = [[float(v) for v in step.rotation[:, k]] for k in range(3)]
                rot = [[_lincomb(row, cols[k]) for k in range(3)] for row in rot]
            continue
        qi = np.ascontiguousarray(q[:, step.idx_q])
        if step.scaling != 1.0 or step.offset != 0.0:  # a mimic joint follows its leader
            qi = step.scaling * qi + step.offset
        signed = _signed_axis(step.axis)
        if signed is not None:
            k, sign = signed
            axis_w: _Vec = [_scale(rot[i][k], sign) for i in range(3)]
        else:
            axis_w = [_lincomb(rot[i], [float(v) for v in step.axis]) for i in range(3)]
        if record_joints:
            joints.append((step, axis_w, list(pos)))
        if step.kind == "prismatic":
            pos = [_add(pos[i], _mul(axis_w[i], qi)) for i in range(3)]
            continue
        # revolute: the origin stays, the world axis is the same before and after.
        if signed is not None:
            c, s = np.cos(qi), np.sin(qi)
            rot = _rotate_about_basis_axis(rot, k, c, s if sign > 0 else -s)
        else:
            rot = _rotate_about_axis(rot, step.axis, np.cos(qi), np.sin(qi))
    return rot, pos, joints


#: Configurations per block: the walk's (B,) temporaries then stay in the CPU cache. On the
#: development machine (2 cores) 8192 gave 1.6x the speed of one block of 1e5 (prototype
#: fingertip, forward); 1024 and 16384 were slower. A block is a vectorised batch, not a loop
#: over configurations.
_BLOCK = 8192


def forward(chain: FrameChain, q: object) -> FramePoses:
    """Placement of the chain's frame in the world frame W for one or many configurations.

    Args:
        chain: The frame's chain (:func:`graspopt.model.chain.frame_chain`).
        q: Configuration(s), shape (nq,) or (N, nq), in the model's q layout [rad, m].

    Returns:
        The frame's rotations (N, 3, 3) and positions (N, 3) [m] in W, or (3, 3) and (3,)
        for a single q.

    Raises:
        InvalidInput: ``q`` has the wrong shape or a non-finite entry.
    """
    qb, single = _as_batch(chain, q)
    n = qb.shape[0]
    rot_arr, pos_arr = np.empty((n, 3, 3)), np.empty((n, 3))
    for start in range(0, n, _BLOCK):
        rot, pos, _ = walk(chain, qb[start : start + _BLOCK], record_joints=False)
        rot_blk, pos_blk = rot_arr[start : start + _BLOCK], pos_arr[start : start + _BLOCK]
        for i in range(3):
            pos_blk[:, i] = pos[i]
            for k in range(3):
                rot_blk[:, i, k] = rot[i][k]
    if single:
        return FramePoses(rot_arr[0], pos_arr[0])
    return FramePoses(rot_arr, pos_arr)


def frame_jacobian(chain: FrameChain, q: object) -> np.ndarray:
    """Positional Jacobian of the chain's frame origin, world-aligned.

    Column ``idx_v`` of joint j is ``w_j × (p_frame − p_j)`` for a revolute joint and ``w_j``
    for a prismatic one (a mimic joint adds ``scaling`` times its own to its leader's
    column), with ``w_j`` the joint's unit axis and ``p_j`` its origin, both in W.
    It equals the translational rows of Pinocchio's ``computeFrameJacobian(...,
    LOCAL_WORLD_ALIGNED)``: ``d p_frame / dt = J v``. Columns of joints not on the chain are 0.

    Args:
        chain: The frame's chain (:func:`graspopt.model.chain.frame_chain`).
        q: Configuration(s), shape (nq,) or (N, nq) [rad, m].

    Returns:
        J, shape (N, 3, nv) [m/rad or m/m], or (3, nv) for a single q.

    Raises:
        InvalidInput: ``q`` has the wrong shape or a non-finite entry.
    """
    qb, single = _as_batch(chain, q)
    jac = np.zeros((qb.shape[0], 3, chain.nv))
    for start in range(0, qb.shape[0], _BLOCK):
        _, pos, joints = walk(chain, qb[start : start + _BLOCK], record_joints=True)
        jac_blk = jac[start : start + _BLOCK]
        for step, w, origin in joints:
            if step.kind == "prismatic":
                col = w
            else:
                d = [_sub(pos[i], origin[i]) for i in range(3)]
                col = [
                    _sub(_mul(w[1], d[2]), _mul(w[2], d[1])),
                    _sub(_mul(w[2], d[0]), _mul(w[0], d[2])),
                    _sub(_mul(w[0], d[1]), _mul(w[1], d[0])),
                ]
            for i in range(3):  # += and scaling: a mimic joint adds to its leader's column
                jac_blk[:, i, step.idx_v] += _scale(col[i], step.scaling)
    return jac[0] if single else jac
