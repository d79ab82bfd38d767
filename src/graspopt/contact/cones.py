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
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, fields
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidInput
from . import lines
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

    @classmethod
    def _trusted(cls, **arrays: np.ndarray) -> PairEquilibrium:
        """Build from read-only arrays the kernel made (no ``__post_init__`` pass over the fields)."""
        obj = object.__new__(cls)
        obj.__dict__.update(arrays)
        return obj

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


def _columns(a: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """``a`` broadcast to ``shape + (3,)`` as a ``(3, M)`` array (components first; a view when it can be)."""
    if a.shape == shape + (3,):
        return a.reshape(-1, 3).T
    return np.broadcast_to(a, shape + (3,)).reshape(-1, 3).T


def _evaluate(
    frame_a: ContactFrame,
    frame_b: ContactFrame,
    lam: np.ndarray,
    radius: np.ndarray,
    shape: tuple[int, ...],
) -> PairEquilibrium:
    """The 16-line test on broadcast, checked inputs: :func:`graspopt.contact.lines.grasp_lines`.

    One grasp (batch shape ``()``) runs it in CPython floats; a batch runs it compiled by numba
    over the grasps, components first (``(3, M)`` views of the frames), no loop in Python (a
    small batch in CPython until the kernel is loaded, bit for bit: :data:`graspopt.contact.lines.SMALL_BATCH`).
    """
    if shape == ():
        va = [v.tolist() for v in (frame_a.point, frame_a.tangent1, frame_a.tangent2, frame_a.normal)]
        vb = [v.tolist() for v in (frame_b.point, frame_b.tangent1, frame_b.tangent2, frame_b.normal)]
        return _one(va, vb, frame_a.normal, frame_b.normal, lam, radius, lambda: (frame_a, frame_b))
    fa = tuple(_columns(x, shape) for x in (frame_a.point, frame_a.tangent1, frame_a.tangent2, frame_a.normal))
    fb = tuple(_columns(x, shape) for x in (frame_b.point, frame_b.tangent1, frame_b.tangent2, frame_b.normal))
    m = math.prod(shape)
    lam_f = lam.reshape(1) if lam.size == 1 else np.ascontiguousarray(np.broadcast_to(lam, shape)).reshape(-1)
    r = radius.reshape(1) if radius.size == 1 else np.ascontiguousarray(np.broadcast_to(radius, shape)).reshape(-1)
    out = lines.evaluate(fa, fb, lam_f, r, m, MIN_LINE_LENGTH**2, _NEG_TINY)
    if len(out) == 2:
        raise _short_line(frame_a, frame_b, r, shape, *out)
    for a in out:
        a.setflags(write=False)
    pa, pb, in_a, in_b, holding, margin, holds, best = out
    friction = lam if lam.shape == shape else np.array(np.broadcast_to(lam, shape))
    friction.setflags(write=False)
    return PairEquilibrium._trusted(
        points_a=pa.reshape(shape + (4, 3)),
        points_b=pb.reshape(shape + (4, 3)),
        normal_a=_full(frame_a.normal, shape),
        normal_b=_full(frame_b.normal, shape),
        friction_angle=friction,
        in_cone_a=in_a.reshape(shape + (16,)),
        in_cone_b=in_b.reshape(shape + (16,)),
        holding=holding.reshape(shape + (16,)),
        margin=margin.reshape(shape),
        holds=holds.reshape(shape),
        best_line=best.reshape(shape),
    )


def _one(
    va: list[list[float]],
    vb: list[list[float]],
    normal_a: np.ndarray,
    normal_b: np.ndarray,
    lam: np.ndarray,
    radius: np.ndarray,
    frames: Callable[[], tuple[ContactFrame, ContactFrame]],
) -> PairEquilibrium:
    """The 16-line test of one grasp in CPython floats: ``va`` = A's (c, t1, t2, n) as lists, ``vb`` B's.

    ``frames()`` gives the two frames, for the message of a short line only.
    """
    out = lines.evaluate_one(va, vb, float(lam), float(radius), MIN_LINE_LENGTH**2, _NEG_TINY)
    if len(out) == 2:
        raise _short_line(*frames(), radius.reshape(1), (), *out)
    pa, pb, in_a, in_b, holding, x, h, bi = out
    margin, holds, best = np.array(x), np.array(h), np.array(bi, dtype=np.intp)
    for a in (pa, pb, in_a, in_b, holding, margin, holds, best, lam):
        a.setflags(write=False)
    return PairEquilibrium._trusted(
        points_a=pa,
        points_b=pb,
        normal_a=normal_a,
        normal_b=normal_b,
        friction_angle=lam,
        in_cone_a=in_a,
        in_cone_b=in_b,
        holding=holding,
        margin=margin,
        holds=holds,
        best_line=best,
    )


def _full(a: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    """A frame's vectors ``a`` with the whole batch shape (a read-only view)."""
    return a if a.shape[:-1] == shape else np.broadcast_to(a, shape + (3,))


def _short_line(
    frame_a: ContactFrame, frame_b: ContactFrame, r: np.ndarray, shape: tuple[int, ...], line: int, col: int
) -> InvalidInput:
    """The error naming line ``line`` of grasp ``col`` (flat index), too short or not finite."""
    where = tuple(int(i) for i in np.unravel_index(col, shape))
    rr = r[col if r.size > 1 else 0]
    i, j = (int(x) for x in LINE_CORNERS[line])
    pa, pb = (
        f.broadcast_to(shape).interval_points(rr)[where] if shape else f.interval_points(rr) for f in (frame_a, frame_b)
    )
    d = pb[j] - pa[i]
    length = float(np.sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]))
    return InvalidInput(
        f"expected interval points of A and B at least {MIN_LINE_LENGTH:g} m apart "
        f"(and finite), got a line of length {length!r} m at batch index {where}, line {line}"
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


def prepared_pair(
    friction_coefficient: float, clearance_radius: float
) -> Callable[[np.ndarray, np.ndarray], PairEquilibrium]:
    """:func:`pair_equilibrium` of one grasp at a time for fixed μ and r, their checks done once.

    The returned function takes A's and B's contact frames as ``(3, 4)`` columns c [m], t1, n,
    t2 (world frame; :func:`graspopt.contact.fingertips.columns_after_fk`, trusted) and gives
    what ``pair_equilibrium`` gives for those frames, μ and r.
    """
    lam = friction_angle(friction_coefficient)
    r = as_batch_scalar("clearance radius", clearance_radius, positive=False, unit="m")
    if lam.ndim or r.ndim:
        raise InvalidInput(
            f"expected one friction coefficient and one clearance radius, got shapes {lam.shape}, {r.shape}"
        )

    def evaluate(cols_a: np.ndarray, cols_b: np.ndarray) -> PairEquilibrium:
        (ca, t1a, na, t2a), (cb, t1b, nb, t2b) = cols_a.T.tolist(), cols_b.T.tolist()

        def frames() -> tuple[ContactFrame, ContactFrame]:
            return tuple(ContactFrame._trusted(c[:, 0], c[:, 2], c[:, 1], c[:, 3]) for c in (cols_a, cols_b))

        return _one([ca, t1a, t2a, na], [cb, t1b, t2b, nb], cols_a[:, 2], cols_b[:, 2], lam, r, frames)

    return evaluate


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
