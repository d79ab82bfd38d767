"""Forward kinematics and positional Jacobians along a :class:`FrameChain`, compiled (numba).

Evaluates the steps of a :class:`~graspopt.model.chain.FrameChain` (see :mod:`graspopt.model.chain`
for the convention) for a whole batch of configurations at once. The chain is turned once into
a *tape* (:func:`tape`: one row of 16 numbers a step, built once per chain and cached) that a
compiled loop (:mod:`graspopt.model.jit`) interprets configuration by configuration, the
rotation and the position held in twelve scalars. Per step:

- a fixed step adds the rotated constant translation to the position and multiplies the
  rotation by a constant one (skipped when it is the identity);
- a revolute joint about ±e_k (RX/RY/RZ, or an "unaligned" axis that is exactly ±e_k, like
  the Allegro thumb's ``-1 0 0``) mixes two columns of the rotation with cos q, sin q;
- any other revolute axis a applies Rodrigues' ``Rot(a, q) = c I + s [a]× + (1 − c) a aᵀ``;
- a prismatic joint adds ``q · R a`` to the position;
- a mimic joint moves by ``scaling · q[idx_q] + offset``;
- a *columns* row (:func:`tape` with ``columns``) ends a chain: it gives ``p + R t`` and
  ``R v`` for a frame's constant point ``t`` and vectors ``v`` (a fingertip's contact frame,
  :mod:`graspopt.contact.fingertips`), and the next chain of the tape starts from W again.

Each sum is taken left to right in double precision with no fused multiply-add: the
arithmetic of the numpy walk this kernel replaced (which folded the structural zeros away;
adding or multiplying by an exact 0 or 1 changes no bit but the sign of a zero). Results are
checked against Pinocchio on every frame of the prototype, both Allegro hands, the vendored
third-party hands and generated hands (``tests/model/test_kinematics.py``, 1e-12).

All results are in the world frame W (the model's root frame): rotations map frame axes to W
axes, positions are in metres, Jacobians are world-aligned (Pinocchio's
``LOCAL_WORLD_ALIGNED``) and their columns are indexed by the model's tangent index ``idx_v``.
"""

from __future__ import annotations

import math
import threading
import weakref
from typing import NamedTuple

import numpy as np

from ..errors import InvalidInput
from . import workers
from .chain import FixedStep, FrameChain
from .jit import Kernel

__all__ = ["FramePoses", "forward", "frame_jacobian", "frames", "tape"]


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


#: The tape's row width and kinds. A fixed row: ``[FIXED, is_identity, R (9, row-major), t (3)]``;
#: a joint row: ``[REVOLUTE or PRISMATIC, idx_q, is_mimic, scaling, offset, k, sign, a (3), idx_v]``
#: with ``k`` the basis axis (``a = sign · e_k``) or -1 for a general unit axis ``a``; a columns
#: row: ``[COLUMNS, v (3 x 4, column-major)]``, column 0 a point [m], columns 1-3 vectors.
WIDTH = 16
FIXED, REVOLUTE, PRISMATIC, COLUMNS = 0.0, 1.0, 2.0, 3.0

_TAPES: weakref.WeakKeyDictionary[FrameChain, np.ndarray] = weakref.WeakKeyDictionary()
_LOCK = threading.Lock()


def _signed_axis(axis: np.ndarray) -> tuple[int, float] | None:
    """(k, ±1) if ``axis`` is exactly ±e_k, else None."""
    nz = np.flatnonzero(axis)
    if nz.size == 1 and abs(axis[nz[0]]) == 1.0:
        return int(nz[0]), float(np.sign(axis[nz[0]]))
    return None


def _rows(chain: FrameChain) -> np.ndarray:
    rows = np.zeros((len(chain.steps), WIDTH))
    for row, step in zip(rows, chain.steps, strict=True):
        if isinstance(step, FixedStep):
            row[0] = FIXED
            row[1] = float(np.array_equal(step.rotation, np.eye(3)))
            row[2:11] = step.rotation.reshape(9)
            row[11:14] = step.translation
            continue
        signed = _signed_axis(step.axis)
        row[0] = PRISMATIC if step.kind == "prismatic" else REVOLUTE
        row[1] = step.idx_q
        row[2] = float(step.scaling != 1.0 or step.offset != 0.0)
        row[3:5] = step.scaling, step.offset
        row[5:7] = signed if signed is not None else (-1.0, 1.0)
        row[7:10] = step.axis
        row[10] = step.idx_v
    return rows


def tape(chain: FrameChain, columns: np.ndarray | None = None) -> np.ndarray:
    """The chain as the compiled kernel's tape, ``(steps, WIDTH)``, read-only (cached per chain).

    Args:
        chain: The chain.
        columns: Optionally a frame's constants ``(3, 4)`` in the chain's last frame: a point
            [m] and three vectors; the tape then ends with a columns row (the frame's point and
            vectors in W). Not cached.
    """
    rows = _TAPES.get(chain)
    if rows is None:
        with _LOCK:
            rows = _TAPES.get(chain)
            if rows is None:
                rows = _rows(chain)
                rows.setflags(write=False)
                _TAPES[chain] = rows
    if columns is None:
        return rows
    last = np.zeros((1, WIDTH))
    last[0, 0] = COLUMNS
    last[0, 1:13] = np.asarray(columns, dtype=float).T.reshape(12)
    out = np.concatenate([rows, last])
    out.setflags(write=False)
    return out


# ---------------------------------------------------------------------------- the compiled steps
# Plain Python, compiled inline into the kernels below (and into those of
# graspopt.contact.lines); ``q`` is one configuration (nq,), already checked.


def chain_at(tape, start, stop, q, g, joints):  # noqa: ANN001, ANN201
    """Run rows ``start`` to ``stop`` (excluded) of ``tape`` at configuration ``q[g]``.

    The rotation ``r`` and position ``p`` [m] start at the identity (W). Unless ``joints`` is
    None (numba then compiles the recording away), each joint row's unit axis and origin in W
    before its motion are written into ``joints``, one row ``(w (3), origin (3), tape row)`` a
    joint.

    Returns:
        ``r00, ..., r22, p0, p1, p2`` (row-major).
    """
    r00, r01, r02, r10, r11, r12, r20, r21, r22 = 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0
    p0, p1, p2 = 0.0, 0.0, 0.0
    nj = 0
    for i in range(start, stop):  # a for loop: 123 ns a prototype chain, 145 as a while up to the columns row
        kind = tape[i, 0]
        if kind == FIXED:
            t0, t1, t2 = tape[i, 11], tape[i, 12], tape[i, 13]
            p0 = p0 + (r00 * t0 + r01 * t1 + r02 * t2)
            p1 = p1 + (r10 * t0 + r11 * t1 + r12 * t2)
            p2 = p2 + (r20 * t0 + r21 * t1 + r22 * t2)
            if tape[i, 1] == 0.0:  # not the identity
                r00, r01, r02, r10, r11, r12, r20, r21, r22 = times_at(
                    r00, r01, r02, r10, r11, r12, r20, r21, r22,
                    tape[i, 2], tape[i, 3], tape[i, 4], tape[i, 5], tape[i, 6],
                    tape[i, 7], tape[i, 8], tape[i, 9], tape[i, 10],
                )  # fmt: skip
            continue
        x = q[g, int(tape[i, 1])]
        if tape[i, 2] != 0.0:  # a mimic joint follows its leader
            x = tape[i, 3] * x + tape[i, 4]
        if joints is not None or kind == PRISMATIC:
            w0, w1, w2 = joint_axis_at(tape, i, r00, r01, r02, r10, r11, r12, r20, r21, r22)
            if joints is not None:
                joints[nj, 0], joints[nj, 1], joints[nj, 2] = w0, w1, w2
                joints[nj, 3], joints[nj, 4], joints[nj, 5] = p0, p1, p2
                joints[nj, 6] = float(i)
                nj += 1
            if kind == PRISMATIC:
                p0, p1, p2 = p0 + w0 * x, p1 + w1 * x, p2 + w2 * x
                continue
        k = tape[i, 5]
        c, s = math.cos(x), math.sin(x)
        if k < 0.0:
            r00, r01, r02, r10, r11, r12, r20, r21, r22 = rodrigues_at(
                tape, i, c, s, r00, r01, r02, r10, r11, r12, r20, r21, r22
            )
            continue
        s = s if tape[i, 6] > 0.0 else -s  # about -e_k
        if k == 0.0:
            r01, r02 = r01 * c + r02 * s, r02 * c - r01 * s
            r11, r12 = r11 * c + r12 * s, r12 * c - r11 * s
            r21, r22 = r21 * c + r22 * s, r22 * c - r21 * s
        elif k == 1.0:
            r02, r00 = r02 * c + r00 * s, r00 * c - r02 * s
            r12, r10 = r12 * c + r10 * s, r10 * c - r12 * s
            r22, r20 = r22 * c + r20 * s, r20 * c - r22 * s
        else:
            r00, r01 = r00 * c + r01 * s, r01 * c - r00 * s
            r10, r11 = r10 * c + r11 * s, r11 * c - r10 * s
            r20, r21 = r20 * c + r21 * s, r21 * c - r20 * s
    return r00, r01, r02, r10, r11, r12, r20, r21, r22, p0, p1, p2


def rodrigues_at(tape, i, c, s, r00, r01, r02, r10, r11, r12, r20, r21, r22):  # noqa: ANN001, ANN201, PLR0913
    """``R · Rot(a, q)`` for row ``i``'s general unit axis a, given c = cos q, s = sin q (Rodrigues).

    ``Rot_jk = (c δ_jk + s [a]x_jk) + (1 - c) a_j a_k``.
    """
    a0, a1, a2 = tape[i, 7], tape[i, 8], tape[i, 9]
    one_c = 1.0 - c
    m00, m01, m02 = c + one_c * (a0 * a0), s * -a2 + one_c * (a0 * a1), s * a1 + one_c * (a0 * a2)
    m10, m11, m12 = s * a2 + one_c * (a1 * a0), c + one_c * (a1 * a1), s * -a0 + one_c * (a1 * a2)
    m20, m21, m22 = s * -a1 + one_c * (a2 * a0), s * a0 + one_c * (a2 * a1), c + one_c * (a2 * a2)
    return times_at(r00, r01, r02, r10, r11, r12, r20, r21, r22, m00, m01, m02, m10, m11, m12, m20, m21, m22)


def times_at(r00, r01, r02, r10, r11, r12, r20, r21, r22, m00, m01, m02, m10, m11, m12, m20, m21, m22):  # noqa: ANN001, ANN201, PLR0913
    """The product ``R M`` of two rotations (row-major), each entry summed left to right."""
    return (
        r00 * m00 + r01 * m10 + r02 * m20, r00 * m01 + r01 * m11 + r02 * m21, r00 * m02 + r01 * m12 + r02 * m22,
        r10 * m00 + r11 * m10 + r12 * m20, r10 * m01 + r11 * m11 + r12 * m21, r10 * m02 + r11 * m12 + r12 * m22,
        r20 * m00 + r21 * m10 + r22 * m20, r20 * m01 + r21 * m11 + r22 * m21, r20 * m02 + r21 * m12 + r22 * m22,
    )  # fmt: skip


def joint_axis_at(tape, i, r00, r01, r02, r10, r11, r12, r20, r21, r22):  # noqa: ANN001, ANN201
    """A joint row's unit axis in W, ``R a``, for the rotation ``r`` of its frame."""
    if tape[i, 5] >= 0.0:
        if tape[i, 5] == 0.0:
            return r00 * tape[i, 6], r10 * tape[i, 6], r20 * tape[i, 6]
        if tape[i, 5] == 1.0:
            return r01 * tape[i, 6], r11 * tape[i, 6], r21 * tape[i, 6]
        return r02 * tape[i, 6], r12 * tape[i, 6], r22 * tape[i, 6]
    a0, a1, a2 = tape[i, 7], tape[i, 8], tape[i, 9]
    return r00 * a0 + r01 * a1 + r02 * a2, r10 * a0 + r11 * a1 + r12 * a2, r20 * a0 + r21 * a1 + r22 * a2


def frame_columns_at(tape, start, stop, q, g):  # noqa: ANN001, ANN201
    """Run rows ``start`` to ``stop`` of ``tape`` at ``q[g]`` (row ``stop``: the columns); the frame's 12 numbers.

    Returns column by column (the point ``p + R t`` [m], then ``R v`` for each vector), each 3
    components in W, as a tuple (no array: 40 ns a grasp less than writing into one).
    """
    r00, r01, r02, r10, r11, r12, r20, r21, r22, p0, p1, p2 = chain_at(tape, start, stop, q, g, None)
    i = stop
    t0, t1, t2 = tape[i, 1], tape[i, 2], tape[i, 3]
    c0 = p0 + r00 * t0 + r01 * t1 + r02 * t2  # the point: p + R t, left to right
    c1 = p1 + r10 * t0 + r11 * t1 + r12 * t2
    c2 = p2 + r20 * t0 + r21 * t1 + r22 * t2
    t0, t1, t2 = tape[i, 4], tape[i, 5], tape[i, 6]
    u0, u1, u2 = r00 * t0 + r01 * t1 + r02 * t2, r10 * t0 + r11 * t1 + r12 * t2, r20 * t0 + r21 * t1 + r22 * t2
    t0, t1, t2 = tape[i, 7], tape[i, 8], tape[i, 9]
    v0, v1, v2 = r00 * t0 + r01 * t1 + r02 * t2, r10 * t0 + r11 * t1 + r12 * t2, r20 * t0 + r21 * t1 + r22 * t2
    t0, t1, t2 = tape[i, 10], tape[i, 11], tape[i, 12]
    w0, w1, w2 = r00 * t0 + r01 * t1 + r02 * t2, r10 * t0 + r11 * t1 + r12 * t2, r20 * t0 + r21 * t1 + r22 * t2
    return c0, c1, c2, u0, u1, u2, v0, v1, v2, w0, w1, w2


def columns_rows(tape):  # noqa: ANN001, ANN201
    """The indices of a tape's columns rows (an int array): frame f is rows ``stops[f-1] + 1`` to ``stops[f]``."""
    n = 0
    for i in range(tape.shape[0]):
        if tape[i, 0] == COLUMNS:
            n += 1
    stops = np.empty(n, dtype=np.intp)
    n = 0
    for i in range(tape.shape[0]):
        if tape[i, 0] == COLUMNS:
            stops[n] = i
            n += 1
    return stops


def _poses(tape, q, rot, pos, jac, joints):  # noqa: ANN001, ANN202, D103 - compiled by _POSES
    jac_wanted = jac.shape[0] > 0
    for g in range(q.shape[0]):
        if jac_wanted:
            r00, r01, r02, r10, r11, r12, r20, r21, r22, p0, p1, p2 = chain_at(tape, 0, tape.shape[0], q, g, joints)
        else:
            r00, r01, r02, r10, r11, r12, r20, r21, r22, p0, p1, p2 = chain_at(tape, 0, tape.shape[0], q, g, None)
        rot[g, 0, 0], rot[g, 0, 1], rot[g, 0, 2] = r00, r01, r02
        rot[g, 1, 0], rot[g, 1, 1], rot[g, 1, 2] = r10, r11, r12
        rot[g, 2, 0], rot[g, 2, 1], rot[g, 2, 2] = r20, r21, r22
        pos[g, 0], pos[g, 1], pos[g, 2] = p0, p1, p2
        if not jac_wanted:
            continue
        for j in range(joints.shape[0]):  # column idx_v: w x (p - origin) (revolute) or w (prismatic), times scaling
            i = int(joints[j, 6])
            w0, w1, w2 = joints[j, 0], joints[j, 1], joints[j, 2]
            if tape[i, 0] == PRISMATIC:
                c0, c1, c2 = w0, w1, w2
            else:
                d0, d1, d2 = p0 - joints[j, 3], p1 - joints[j, 4], p2 - joints[j, 5]
                c0, c1, c2 = w1 * d2 - w2 * d1, w2 * d0 - w0 * d2, w0 * d1 - w1 * d0
            v = int(tape[i, 10])
            jac[g, 0, v] += c0 * tape[i, 3]
            jac[g, 1, v] += c1 * tape[i, 3]
            jac[g, 2, v] += c2 * tape[i, 3]


def _frames(tape, q, out, first, stop):  # noqa: ANN001, ANN202, D103 - compiled by _FRAMES
    stops = columns_rows(tape)
    for g in range(first, stop):
        start = 0
        for f in range(stops.shape[0]):
            v = frame_columns_at(tape, start, stops[f], q, g)
            start = stops[f] + 1
            for k in range(4):
                for c in range(3):
                    out[f, k, c, g] = v[3 * k + c]


def _poses_signature():  # noqa: ANN202
    from numba import types as t

    tape_t = t.Array(t.float64, 2, "C", readonly=True)
    q_t = t.Array(t.float64, 2, "A", readonly=True)
    return t.void(tape_t, q_t, t.float64[:, :, ::1], t.float64[:, ::1], t.float64[:, :, ::1], t.float64[:, ::1])


def _frames_signature():  # noqa: ANN202
    from numba import types as t

    tape_t = t.Array(t.float64, 2, "C", readonly=True)
    q_t = t.Array(t.float64, 2, "A", readonly=True)
    return t.void(tape_t, q_t, t.float64[:, :, :, ::1], t.intp, t.intp)


#: The helpers the kernels call (compiled inline where LLVM sees fit). One loop runs a chain: a
#: function a step cost 282 ns a prototype chain (8 rows), 170 inlined, 123 as this loop (of
#: which 64 ns are the four joints' cos and sin).
HELPERS = (chain_at, joint_axis_at, rodrigues_at, times_at, frame_columns_at, columns_rows)
_POSES = Kernel(_poses, _poses_signature, HELPERS)
_FRAMES = Kernel(_frames, _frames_signature, HELPERS)


def frames(tape_: np.ndarray, q: np.ndarray) -> np.ndarray:
    """The frames of a tape of columns-terminated chains, ``(F, 4, 3, N)`` [m, unit], components first.

    Args:
        tape_: Chains each ended by a columns row (:func:`tape` with ``columns``), concatenated.
        q: Checked configurations ``(N, nq)`` [rad, m] (finite; any memory layout).

    Returns:
        Per frame f, column k (the point, then the three vectors), component i: ``out[f, k, i]``
        over the batch, in W. A batch of more than :data:`graspopt.model.workers.CHUNK`
        configurations runs in chunks on the worker threads (the same numbers).
    """
    n_frames = int(np.count_nonzero(tape_[:, 0] == COLUMNS))
    n = q.shape[0]
    out = np.empty((n_frames, 4, 3, n))
    kernel = _FRAMES.get()
    # chunks of configurations on the worker threads (each writes its own columns of out)
    workers.run(lambda span: kernel(tape_, q, out, *span), workers.spans(n, workers.CHUNK))
    return out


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
    rot, pos = np.empty((n, 3, 3)), np.empty((n, 3))
    _POSES(tape(chain), qb, rot, pos, np.empty((0, 3, chain.nv)), np.empty((0, 7)))
    if single:
        return FramePoses(rot[0], pos[0])
    return FramePoses(rot, pos)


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
    n = qb.shape[0]
    jac = np.zeros((n, 3, chain.nv))
    joints = np.empty((len(chain.joints), 7))
    _POSES(tape(chain), qb, np.empty((n, 3, 3)), np.empty((n, 3)), jac, joints)
    return jac[0] if single else jac
