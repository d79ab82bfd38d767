"""Friction cones and the 16 lines: equilibrium of two soft fingertips from their contact frames (sec. II).

Array level: the inputs are :class:`~graspopt.contact.frames.ContactFrame` s (points, pad normals,
tangents in the world frame W, any batch shape), a friction coefficient μ and a clearance
radius r, as numbers or arrays broadcastable to the batch. Nothing here knows about hands or
materials; the hand-level ``graspopt.equilibrium(hand, q, material)`` is built on top.

The test, per model.md:

- each fingertip has four interval points ``p_X,i = c_X ± r t1_X ± r t2_X``
  (:func:`graspopt.contact.frames.interval_points`, corner order ``i = 0..3`` documented there);
- the 16 lines join ``p_A,i`` to ``p_B,j``; line ``k = 4 i + j`` (:data:`LINE_CORNERS`),
  direction ``u = unit(p_B,j − p_A,i)``;
- the double-sided friction cone at X has half-angle ``λ = atan μ``; the line lies in it when
  ``|u · n_X| >= cos λ``, i.e. when ``angle_X = acos |u · n_X| <= λ``;
- a line holds when it lies in both cones; the grasp holds when at least one line holds.

Signed margin [rad]: per line ``λ − max(angle_A, angle_B)`` (>= 0 inside both cones), and for
the grasp the maximum over the 16 lines (the best line's). It is how far the best line may
turn before it leaves a cone; with r = 0 all 16 lines are the line c_A → c_B and the test is
the classic two-finger antipodal test.

Edge and tolerance: the cones are closed — a line exactly on a cone's edge holds — and no
tolerance is added. A caller who wants a safety margin compares :attr:`PairEquilibrium.margin`
with it. The boolean decisions are made on squared cosines, ``(d · n)² / |d|² >= cos²λ``
for ``d = p_B,j − p_A,i`` (no acos, no square root), and the margin from
``atan2(|d × n|, |d · n|)``, accurate at all angles (acos loses ~1e-8 rad near 0). Where
float rounding makes the two disagree in sign — at round-off level, ~1e-15 rad from a cone
edge — the margin is set to ``0.0`` (holds) or to the largest negative float (fails), so
that ``holds == (margin >= 0)`` always, for the grasp and for each line.

Degenerate input: a line shorter than :data:`MIN_LINE_LENGTH` has no direction; it raises
:class:`~graspopt.errors.InvalidInput` rather than returning NaN.

Not monotone in r: a larger μ never turns a holding grasp into a failing one (the cones
only widen), but a larger r can, in general. The corners of a larger box are not a superset
of the corners of a smaller one, and every corner line tilts away from ``c_A → c_B`` unless
some corner offset ``r (b_j − a_i)`` is parallel to it. In mirror-symmetric grasps (the
paper's start and Fig. 7: one fingertip the mirror image of the other through the bisector
plane of the contacts) the lines ``j = i ^ 1`` (corner (s1, s2) to its mirror (s1, −s2)) are
parallel to ``c_A → c_B`` for every r, so a grasp that holds at r = 0 holds at every r there
and its margin never drops below the r = 0 margin. ``tests/test_equilibrium_core.py``
pins both facts.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidInput
from .frames import ContactFrame, as_batch_scalar

__all__ = [
    "LINE_CORNERS",
    "MIN_LINE_LENGTH",
    "PairEquilibrium",
    "PairwiseEquilibrium",
    "friction_angle",
    "pair_equilibrium",
    "pairwise_equilibrium",
]

#: ``LINE_CORNERS[k] = (i, j)``: line ``k`` joins A's interval point i to B's point j, k = 4i + j.
LINE_CORNERS = np.array([(i, j) for i in range(4) for j in range(4)], dtype=np.intp)
LINE_CORNERS.setflags(write=False)

#: Shortest line that still has a direction [m]. Chosen: 1 nm, far below any fingertip
#: geometry (mm) and far above float64 round-off on hand-sized coordinates (~1e-17 m).
MIN_LINE_LENGTH = 1e-9

#: The margin given to a failing grasp whose float margin rounded to >= 0 (see module doc).
_NEG_TINY = float(np.nextafter(0.0, -1.0))


def friction_angle(friction_coefficient: ArrayLike) -> np.ndarray:
    """The friction cone's half-angle ``λ = atan μ`` [rad].

    Args:
        friction_coefficient: μ > 0 (dimensionless), a number or an array.

    Returns:
        λ in (0, π/2), same shape as μ.

    Raises:
        InvalidInput: If μ <= 0 or is not finite.
    """
    mu = as_batch_scalar("friction coefficient", friction_coefficient, positive=True, unit="-")
    return np.arctan(mu)


def _sign_consistent(margin: np.ndarray, holds: np.ndarray) -> np.ndarray:
    """Make ``margin >= 0`` agree with ``holds`` (differences are at round-off level)."""
    return np.where(holds, np.maximum(margin, 0.0), np.minimum(margin, _NEG_TINY))


def _angle(d: np.ndarray, n: np.ndarray) -> np.ndarray:
    """Angle between the line along ``d`` and the double-sided axis ``n`` [rad], in [0, π/2].

    Components first: ``d`` and ``n`` have shape ``(3, ...)``.

    ``atan2(|d × n|, |d · n|)``: accurate at every angle, unlike ``acos`` near 0.
    """
    d0, d1, d2 = d[0], d[1], d[2]
    n0, n1, n2 = n[0], n[1], n[2]
    sin = np.sqrt((d1 * n2 - d2 * n1) ** 2 + (d2 * n0 - d0 * n2) ** 2 + (d0 * n1 - d1 * n0) ** 2)
    cos = np.abs(d0 * n0 + d1 * n1 + d2 * n2)
    return np.arctan2(sin, cos)


@dataclass(frozen=True, eq=False)
class PairEquilibrium:
    """The two-finger equilibrium test of fingertips A and B, vectorised over a batch.

    All arrays lead with the batch shape ``B`` (broadcast of the frames', μ's and r's).
    Line ``k`` joins A's interval point ``LINE_CORNERS[k][0]`` to B's ``LINE_CORNERS[k][1]``.

    Attributes:
        points_a: A's four interval points, ``B + (4, 3)`` [m], world frame.
        points_b: B's four interval points, ``B + (4, 3)`` [m], world frame.
        normal_a: A's unit pad normal, ``B + (3,)``, world frame.
        normal_b: B's unit pad normal, ``B + (3,)``, world frame.
        friction_angle: λ = atan μ, ``B`` [rad].
        in_cone_a: Line lies in A's double-sided cone, ``|u · n_A| >= cos λ``, ``B + (16,)``.
        in_cone_b: Line lies in B's double-sided cone, ``B + (16,)``.
        holding: ``in_cone_a & in_cone_b``, ``B + (16,)``.
        margin: The best line's ``λ − max(angle_A, angle_B)``, ``B`` [rad]; >= 0 iff holds.
        holds: At least one line holds, ``B`` (== ``holding.any(-1)`` == ``margin >= 0``).
        best_line: Index ``k`` of the line with the largest margin, ``B`` (ties: lowest k).
    """

    points_a: np.ndarray
    points_b: np.ndarray
    normal_a: np.ndarray
    normal_b: np.ndarray
    friction_angle: np.ndarray
    in_cone_a: np.ndarray
    in_cone_b: np.ndarray
    holding: np.ndarray
    margin: np.ndarray
    holds: np.ndarray
    best_line: np.ndarray

    def __post_init__(self) -> None:
        for f in fields(self):
            a = getattr(self, f.name)
            if isinstance(a, np.ndarray) and a.flags.writeable:
                a.setflags(write=False)

    @property
    def batch_shape(self) -> tuple[int, ...]:
        """The batch shape ``B``."""
        return self.margin.shape

    @cached_property
    def differences(self) -> np.ndarray:
        """``p_B,j − p_A,i`` per line, ``B + (16, 3)`` [m], world frame."""
        d = self.points_b[..., None, :, :] - self.points_a[..., :, None, :]
        return d.reshape(d.shape[:-3] + (16, 3))

    @cached_property
    def lines(self) -> np.ndarray:
        """Endpoints ``(p_A,i, p_B,j)`` of the 16 lines, ``B + (16, 2, 3)`` [m], world frame."""
        pa = self.points_a[..., LINE_CORNERS[:, 0], :]
        pb = self.points_b[..., LINE_CORNERS[:, 1], :]
        return np.stack([pa, pb], axis=-2)

    @cached_property
    def directions(self) -> np.ndarray:
        """Unit directions ``u`` from A to B of the 16 lines, ``B + (16, 3)``, world frame."""
        d = self.differences
        return d / np.linalg.norm(d, axis=-1, keepdims=True)

    @cached_property
    def angle_a(self) -> np.ndarray:
        """``acos |u · n_A|`` per line, ``B + (16,)`` [rad] (computed with atan2)."""
        n = np.moveaxis(self.normal_a, -1, 0)[..., None]
        return _angle(np.moveaxis(self.differences, -1, 0), n)

    @cached_property
    def angle_b(self) -> np.ndarray:
        """``acos |u · n_B|`` per line, ``B + (16,)`` [rad] (computed with atan2)."""
        n = np.moveaxis(self.normal_b, -1, 0)[..., None]
        return _angle(np.moveaxis(self.differences, -1, 0), n)

    @cached_property
    def line_margin(self) -> np.ndarray:
        """``λ − max(angle_A, angle_B)`` per line, ``B + (16,)`` [rad]; >= 0 iff it holds."""
        m = self.friction_angle[..., None] - np.maximum(self.angle_a, self.angle_b)
        return _sign_consistent(m, self.holding)

    def select(self, index: Any) -> PairEquilibrium:
        """The result for part of the batch: ``index`` applied to the leading batch axes."""
        if not self.batch_shape:
            raise InvalidInput("expected a batched result to select from, got batch shape ()")
        return PairEquilibrium(**{f.name: getattr(self, f.name)[index] for f in fields(self)})


#: Grasps per block in :func:`_evaluate`. The kernel is memory-bound; blocks this size keep
#: its temporaries (16 x 3 doubles per grasp each) in the CPU cache. Chosen by timing batches
#: of 1e5 on a 2-core machine (1024 to 4096 are equally good there; 8192 is slower).
_BLOCK = 2048


def _cos2(d: np.ndarray, n: np.ndarray, len2: np.ndarray) -> np.ndarray:
    """cos² of each line's angle to the normal, ``(d · n)² / |d|²``: one new array, updated in place.

    ``d``: lines ``(3, 16, b)``; ``n``: normals ``(3, b)``; ``len2``: ``|d|²`` ``(16, b)``.
    """
    n0, n1, n2 = n
    q = d[0] * n0
    q += d[1] * n1
    q += d[2] * n2
    q *= q
    q /= len2
    return q


def _columns(a: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """``a`` broadcast to ``shape + (3,)`` as a contiguous ``(3, M)`` array (components first)."""
    return np.ascontiguousarray(np.broadcast_to(a, shape + (3,)).reshape(-1, 3).T)


def _corner_columns(c: np.ndarray, t1: np.ndarray, t2: np.ndarray, r: np.ndarray, out: np.ndarray) -> None:
    """Interval points in ``(3, 4, m)`` layout, corner order of :data:`contact.CORNER_SIGNS`."""
    rt1 = r * t1
    rt2 = r * t2
    lo = c - rt1
    hi = c + rt1
    np.subtract(lo, rt2, out=out[:, 0])  # (-, -)
    np.add(lo, rt2, out=out[:, 1])  # (-, +)
    np.subtract(hi, rt2, out=out[:, 2])  # (+, -)
    np.add(hi, rt2, out=out[:, 3])  # (+, +)


def _evaluate(
    frame_a: ContactFrame,
    frame_b: ContactFrame,
    lam: np.ndarray,
    radius: np.ndarray,
    shape: tuple[int, ...],
) -> PairEquilibrium:
    """The 16-line test on broadcast, checked inputs.

    Works on the flattened batch in blocks of :data:`_BLOCK` grasps, components first
    (``(3, 16, m)`` arrays, so numpy's inner loops run along the batch); no loop per grasp.
    One grasp (batch shape ``()``) goes to :func:`_evaluate_one` (back here to name a short line).
    """
    one = _evaluate_one(frame_a, frame_b, lam, radius) if shape == () else None
    if one is not None:
        return one
    ca, t1a, t2a, na = (_columns(x, shape) for x in (frame_a.point, frame_a.tangent1, frame_a.tangent2, frame_a.normal))
    cb, t1b, t2b, nb = (_columns(x, shape) for x in (frame_b.point, frame_b.tangent1, frame_b.tangent2, frame_b.normal))
    lam_f = np.ascontiguousarray(np.broadcast_to(lam, shape)).reshape(-1)
    r = np.ascontiguousarray(np.broadcast_to(radius, shape)).reshape(-1)
    kappa2 = np.cos(lam_f) ** 2  # cos² λ
    m = lam_f.shape[0]
    pa = np.empty((3, 4, m))
    pb = np.empty((3, 4, m))
    in_a = np.empty((16, m), dtype=bool)
    in_b = np.empty((16, m), dtype=bool)
    best = np.empty(m, dtype=np.intp)
    holds = np.empty(m, dtype=bool)
    margin = np.empty(m)
    for s in range(0, m, _BLOCK):
        e = slice(s, s + _BLOCK)
        _corner_columns(ca[:, e], t1a[:, e], t2a[:, e], r[e], pa[:, :, e])
        _corner_columns(cb[:, e], t1b[:, e], t2b[:, e], r[e], pb[:, :, e])
        d = pb[:, None, :, e] - pa[:, :, None, e]  # (3, 4 [i], 4 [j], b): line k = 4 i + j
        d = d.reshape(3, 16, -1)
        len2 = d[0] * d[0]
        len2 += d[1] * d[1]
        len2 += d[2] * d[2]
        ok = (len2 >= MIN_LINE_LENGTH**2) & np.isfinite(len2)
        if not ok.all():
            line, col = (int(i[0]) for i in np.nonzero(~ok))
            where = tuple(int(i) for i in np.unravel_index(s + col, shape))
            raise InvalidInput(
                f"expected interval points of A and B at least {MIN_LINE_LENGTH:g} m apart "
                f"(and finite), got a line of length {float(np.sqrt(len2[line, col]))!r} m at "
                f"batch index {where}, line {line}"
            )
        qa = _cos2(d, na[:, e], len2)
        qb = _cos2(d, nb[:, e], len2)
        k2 = kappa2[e]
        np.greater_equal(qa, k2, out=in_a[:, e])
        np.greater_equal(qb, k2, out=in_b[:, e])
        worst = np.minimum(qa, qb)  # cos² of the larger of the two angles, per line
        bi = np.argmax(worst, axis=0)
        best[e] = bi
        cols = np.arange(bi.shape[0])
        # exact: holding.any() <=> max_k min(qa_k, qb_k) >= cos² λ
        h = worst[bi, cols] >= k2
        holds[e] = h
        db = d[:, bi, cols]
        mg = lam_f[e] - np.maximum(_angle(db, na[:, e]), _angle(db, nb[:, e]))
        margin[e] = _sign_consistent(mg, h)
    return PairEquilibrium(
        points_a=pa.transpose(2, 1, 0).reshape(shape + (4, 3)),
        points_b=pb.transpose(2, 1, 0).reshape(shape + (4, 3)),
        normal_a=na.T.reshape(shape + (3,)),
        normal_b=nb.T.reshape(shape + (3,)),
        friction_angle=lam_f.reshape(shape),
        in_cone_a=in_a.T.reshape(shape + (16,)),
        in_cone_b=in_b.T.reshape(shape + (16,)),
        holding=(in_a & in_b).T.reshape(shape + (16,)),
        margin=margin.reshape(shape),
        holds=holds.reshape(shape),
        best_line=best.reshape(shape),
    )


def _corners_of(frame: ContactFrame, r: float) -> list[tuple[float, float, float]]:
    """One fingertip's four interval points as floats, as :func:`_corner_columns` computes them."""
    (c0, c1, c2), (a0, a1, a2), (b0, b1, b2) = frame.point.tolist(), frame.tangent1.tolist(), frame.tangent2.tolist()
    u0, u1, u2 = r * a0, r * a1, r * a2  # r t1
    v0, v1, v2 = r * b0, r * b1, r * b2  # r t2
    l0, l1, l2 = c0 - u0, c1 - u1, c2 - u2
    h0, h1, h2 = c0 + u0, c1 + u1, c2 + u2
    return [
        (l0 - v0, l1 - v1, l2 - v2),
        (l0 + v0, l1 + v1, l2 + v2),
        (h0 - v0, h1 - v1, h2 - v2),
        (h0 + v0, h1 + v1, h2 + v2),
    ]


def _evaluate_one(
    frame_a: ContactFrame, frame_b: ContactFrame, lam: np.ndarray, radius: np.ndarray
) -> PairEquilibrium | None:
    """The 16-line test of one grasp in plain floats: :func:`_evaluate`'s operations in its order.

    For one grasp the batch kernel's cost is its per-call set-up (broadcasts, blocks,
    transposes: about 100 numpy calls of about a microsecond each); the 16 lines in Python floats
    take a seventh of that. Each number is the same IEEE operation on the same operands in the
    same order as there (sums left to right, squares as products; the one transcendental,
    atan2, is numpy's as there), so the two agree bit for bit
    (``tests/test_fast_paths.py``). None when a line is too short or not finite: the batch
    kernel then names it.
    """
    lam_f = np.reshape(lam, 1)
    kappa2 = np.cos(lam_f) ** 2  # cos² λ, as the batch kernel computes it
    k2 = float(kappa2[0])
    r = float(radius)
    pa, pb = _corners_of(frame_a, r), _corners_of(frame_b, r)
    na0, na1, na2 = frame_a.normal.tolist()
    nb0, nb1, nb2 = frame_b.normal.tolist()
    shortest = MIN_LINE_LENGTH**2
    in_a, in_b = [], []
    best, bi, db = -1.0, 0, (0.0, 0.0, 0.0)
    for x0, x1, x2 in pa:  # line k = 4 i + j
        for y0, y1, y2 in pb:
            d0, d1, d2 = y0 - x0, y1 - x1, y2 - x2
            len2 = d0 * d0 + d1 * d1 + d2 * d2
            if not (shortest <= len2 < math.inf):
                return None
            qa = d0 * na0 + d1 * na1 + d2 * na2
            qa = qa * qa / len2
            qb = d0 * nb0 + d1 * nb1 + d2 * nb2
            qb = qb * qb / len2
            in_a.append(qa >= k2)
            in_b.append(qb >= k2)
            worst = qa if qa < qb else qb  # cos² of the larger angle
            if worst > best:  # the first of equal maxima, as np.argmax
                best, bi, db = worst, len(in_a) - 1, (d0, d1, d2)
    h = np.array([best >= k2])
    d0, d1, d2 = db
    sines, cosines = [], []
    for n0, n1, n2 in ((na0, na1, na2), (nb0, nb1, nb2)):  # _angle of the best line
        e0, e1, e2 = d1 * n2 - d2 * n1, d2 * n0 - d0 * n2, d0 * n1 - d1 * n0
        sines.append(math.sqrt(e0 * e0 + e1 * e1 + e2 * e2))
        cosines.append(abs(d0 * n0 + d1 * n1 + d2 * n2))
    angles = np.arctan2(sines, cosines)
    mg = lam_f - np.maximum(angles[:1], angles[1:])
    in_cone_a, in_cone_b = np.array(in_a), np.array(in_b)
    return PairEquilibrium(
        points_a=np.array(pa),
        points_b=np.array(pb),
        normal_a=frame_a.normal,
        normal_b=frame_b.normal,
        friction_angle=lam_f.reshape(()),
        in_cone_a=in_cone_a,
        in_cone_b=in_cone_b,
        holding=in_cone_a & in_cone_b,
        margin=_sign_consistent(mg, h).reshape(()),
        holds=h.reshape(()),
        best_line=np.array(bi, dtype=np.intp),
    )


def _check_frame(name: str, frame: object) -> ContactFrame:
    if not isinstance(frame, ContactFrame):
        raise InvalidInput(f"expected {name} as a graspopt.contact.frames.ContactFrame, got {type(frame).__name__}")
    return frame


def _batch_shape(what: str, shapes: Sequence[tuple[int, ...]], names: Sequence[str]) -> tuple[int, ...]:
    try:
        return tuple(np.broadcast_shapes(*shapes))
    except ValueError as exc:
        listed = ", ".join(f"{n} {s}" for n, s in zip(names, shapes, strict=True))
        raise InvalidInput(f"expected {what} of broadcastable batch shapes, got {listed}") from exc


def pair_equilibrium(
    frame_a: ContactFrame,
    frame_b: ContactFrame,
    friction_coefficient: ArrayLike,
    clearance_radius: ArrayLike,
) -> PairEquilibrium:
    """Whether two soft fingertips hold an object: the 16-line test of section II.

    Vectorised: the frames, μ and r broadcast to one batch shape; no Python loop over it.

    Args:
        frame_a: Fingertip A's contact frame(s), world frame.
        frame_b: Fingertip B's contact frame(s), world frame.
        friction_coefficient: μ > 0 (dimensionless), number or array broadcastable to the
            batch; the cone half-angle is λ = atan μ.
        clearance_radius: r >= 0 [m] of both fingertips' clearance spheres, number or array
            broadcastable to the batch.

    Returns:
        A :class:`PairEquilibrium` (see the module docstring for the edge convention).

    Raises:
        InvalidInput: If a frame is not a :class:`~graspopt.contact.frames.ContactFrame`, μ <= 0,
            r < 0, μ or r not finite, shapes do not broadcast, or a line is shorter than
            :data:`MIN_LINE_LENGTH` (coincident interval points).
    """
    fa = _check_frame("frame_a", frame_a)
    fb = _check_frame("frame_b", frame_b)
    lam = friction_angle(friction_coefficient)
    r = as_batch_scalar("clearance radius", clearance_radius, positive=False, unit="m")
    if fa.point.ndim == 1 and fb.point.ndim == 1 and lam.ndim == 0 and r.ndim == 0:
        return _evaluate(fa, fb, lam, r, ())  # one grasp: nothing to broadcast
    shape = _batch_shape(
        "frame_a, frame_b, friction coefficient and clearance radius",
        [fa.batch_shape, fb.batch_shape, lam.shape, r.shape],
        ["frame_a", "frame_b", "friction coefficient", "clearance radius"],
    )
    return _evaluate(fa, fb, lam, r, shape)


@dataclass(frozen=True, eq=False)
class PairwiseEquilibrium:
    """The two-finger test for every pair of fingertips of a hand.

    Attributes:
        names: The fingertips' names, in the order given.
        pairs: The pairs ``(a, b)`` tested, ``itertools.combinations`` of ``names``; pair
            ``p`` takes ``a`` as fingertip A and ``b`` as B.
        per_pair: One :class:`PairEquilibrium` with batch shape ``(P,) + B``: pair first.
        holds: Whether each pair holds, ``B + (P,)``.
        margin: Each pair's margin, ``B + (P,)`` [rad].
        any_holds: Whether at least one pair holds, ``B``.
        best_pair: Index of the pair with the largest margin, ``B`` (ties: lowest index).
    """

    names: tuple[str, ...]
    pairs: tuple[tuple[str, str], ...]
    per_pair: PairEquilibrium
    holds: np.ndarray
    margin: np.ndarray
    any_holds: np.ndarray
    best_pair: np.ndarray

    def pair(self, a: str, b: str) -> PairEquilibrium:
        """The result of pair ``(a, b)`` (A = a, B = b as tested).

        Raises:
            InvalidInput: If ``(a, b)`` is not one of :attr:`pairs` (its reverse is named).
        """
        try:
            p = self.pairs.index((a, b))
        except ValueError:
            hint = " (tested as " + repr((b, a)) + ")" if (b, a) in self.pairs else ""
            raise InvalidInput(f"expected one of the tested pairs {list(self.pairs)}, got {(a, b)!r}{hint}") from None
        return self.per_pair.select(p)


def pairwise_equilibrium(
    frames: Mapping[str, ContactFrame] | Sequence[ContactFrame],
    friction_coefficient: ArrayLike,
    clearance_radius: ArrayLike,
) -> PairwiseEquilibrium:
    """The two-finger equilibrium test of :func:`pair_equilibrium` for every pair of fingertips.

    All pairs are evaluated in one vectorised call (pairs stacked as a leading axis).

    What this guarantees: a pair that holds can, under the model (rigid object, soft contacts
    as spherical joints with clearance, Coulomb friction with μ, the true contacts at the
    interval points), squeeze the object between its two fingertips along a holding line with
    forces inside both friction cones — the object is in equilibrium when held by that pair
    alone and no other load acts.

    What it does NOT guarantee:

    - force closure of the whole hand, or resistance to an external wrench (gravity, a push):
      a squeeze along one line resists no force across it beyond what friction adds, and no
      torque about the line itself (the model has no torsional friction);
    - anything about grasps that need three or more fingers together: a grasp that only holds
      with all fingers reports every pair as failing;
    - that the other fingers do not disturb the pair (their contacts are ignored);
    - that the forces are reachable with the joints' torque limits;
    - robustness for every possible true contact point in the clearance spheres: with r > 0
      the 16 corner lines are the paper's discrete test, not a bound over the whole box.

    Args:
        frames: The fingertips' contact frames, by name (a mapping) or in order (a sequence;
            names ``"0"``, ``"1"``, ...). At least two; batch shapes must broadcast.
        friction_coefficient: μ > 0, number or array broadcastable to the batch.
        clearance_radius: r >= 0 [m], number or array broadcastable to the batch.

    Returns:
        A :class:`PairwiseEquilibrium`.

    Raises:
        InvalidInput: Fewer than two frames, a non-frame entry, or anything
            :func:`pair_equilibrium` rejects.
    """
    if isinstance(frames, Mapping):
        names = tuple(str(k) for k in frames)
        items = [_check_frame(f"frames[{k!r}]", v) for k, v in frames.items()]
    elif isinstance(frames, Sequence) and not isinstance(frames, (str, bytes)):
        names = tuple(str(i) for i in range(len(frames)))
        items = [_check_frame(f"frames[{i}]", v) for i, v in enumerate(frames)]
    else:
        raise InvalidInput(f"expected a mapping or sequence of ContactFrames, got {type(frames).__name__}")
    if len(items) < 2:
        raise InvalidInput(f"expected at least two fingertip frames, got {len(items)}")
    lam = friction_angle(friction_coefficient)
    r = as_batch_scalar("clearance radius", clearance_radius, positive=False, unit="m")
    shape = _batch_shape(
        "frames, friction coefficient and clearance radius",
        [f.batch_shape for f in items] + [lam.shape, r.shape],
        [f"frame {n}" for n in names] + ["friction coefficient", "clearance radius"],
    )
    index_pairs = list(itertools.combinations(range(len(items)), 2))
    full = [f.broadcast_to(shape) for f in items]

    def stacked(side: int) -> ContactFrame:
        chosen = [full[p[side]] for p in index_pairs]
        names_ = ("point", "normal", "tangent1", "tangent2")
        return ContactFrame._trusted(*(np.stack([getattr(f, a) for f in chosen]) for a in names_))

    per_pair = _evaluate(stacked(0), stacked(1), lam, r, (len(index_pairs),) + shape)
    holds = np.moveaxis(per_pair.holds, 0, -1)
    margin = np.moveaxis(per_pair.margin, 0, -1)
    return PairwiseEquilibrium(
        names=names,
        pairs=tuple((names[i], names[j]) for i, j in index_pairs),
        per_pair=per_pair,
        holds=holds,
        margin=margin,
        any_holds=holds.any(axis=-1),
        best_pair=np.argmax(margin, axis=-1),
    )
