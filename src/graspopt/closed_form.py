"""Closed-form positioning of a paper-structured finger (problem 1, eqs. (1)–(10)).

Given a contact point ``c`` in the world frame and the distal angle ω, the four joint values
of a finger follow in closed form. Every length, offset, zero angle and axis sign is read from
the finger's Pinocchio model (:mod:`graspopt.structure`), so the same code serves the
prototype and the Allegro index, middle and ring fingers.

What the printed equations get wrong, settled here by FK round trips
(``tests/test_closed_form.py``):

- Eq. (10) ``θ1 = atan(c2y / c2x)`` is ``atan2`` *and* a second branch ``θ1 + π`` with a
  negative radial reach; the paper's "sign(c2x)" in eq. (2) and "add π to θ2 when a_x < 0"
  are these two branches. We return both (``reach = +1`` / ``−1``).
- Eqs. (2)–(3) measure ω from the finger's x axis towards z, but eq. (8)
  ``θ4 = −ω − θ2 − θ3`` belongs to the opposite sense. With right-handed flexion axes a
  positive joint turn moves +z towards +x, i.e. *decreases* the in-plane angle. With ω
  measured from ``e_x`` towards ``e_z`` (as :meth:`Hand.distal_angle` does) the correct
  relation is ``θ4 = s4 (ψ4 − ψ3 + φ3 − ω)``, where ``φ3`` is the in-plane angle of L3; for
  links standing along +z at zero angles (ψ = π/2, s = +1) that is
  ``θ4 = π/2 − ω − θ2 − θ3``, eq. (8) up to the constant π/2 and the sign of ω.
- Eqs. (4)–(7) take ``acos`` of a number that leaves [−1, 1] when the target is out of
  reach. We report such a target with its distance outside the workspace (for the given ω)
  and never clamp beyond ``ACOS_TOLERANCE``.

Branches: ``elbow = +1`` is the paper's branch *a* (eq. (4), L3 flexed with respect to L2),
``elbow = −1`` branch *b* (eq. (5)). Branch order in every array is
:data:`BRANCHES` = ((+1, +1), (+1, −1), (−1, +1), (−1, −1)) as (reach, elbow).
"""

from __future__ import annotations

import math
import os
import weakref
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from .errors import InvalidInput, OutsideJointLimits, UnreachableTarget
from .hand import Finger, Hand

__all__ = [
    "ACOS_TOLERANCE",
    "BRANCHES",
    "ClosedFormBatch",
    "ClosedFormResult",
    "FingerSolution",
    "closed_form",
    "closed_form_batch",
]

#: How far the acos argument of eq. (4) may leave [−1, 1] and still count as reachable.
ACOS_TOLERANCE = 1e-12
#: Slack on joint limits when deciding whether a branch is within them [rad].
LIMIT_TOLERANCE = 1e-12
#: (reach, elbow) of the four branches, in the order of every branch axis.
BRANCHES: tuple[tuple[int, int], ...] = ((1, 1), (1, -1), (-1, 1), (-1, -1))
_REACH = np.array([1.0, 1.0, -1.0, -1.0])
_ELBOW = np.array([1.0, -1.0, 1.0, -1.0])
_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class FingerSolution:
    """One closed-form branch of one finger.

    Attributes:
        finger: Finger name.
        joint_names: Joint names of ``q``.
        q: Finger joint values in ``joint_names`` order [rad].
        reach: +1 when the contact lies in front of the yaw axis, −1 for the θ1 + π branch.
        elbow: +1 for the paper's branch a (eq. 4), −1 for branch b (eq. 5).
        within_limits: Whether every joint is within its limits.
    """

    finger: str
    joint_names: tuple[str, ...]
    q: np.ndarray
    reach: int
    elbow: int
    within_limits: bool

    def apply(self, hand: Hand, q: object) -> np.ndarray:
        """Return a copy of the hand configuration ``q`` with this finger's joints set."""
        out = hand.check_q(q).copy()
        out[list(hand.finger(self.finger).q_indices)] = self.q
        return out


@dataclass(frozen=True)
class ClosedFormResult:
    """The closed-form solutions for one target.

    Attributes:
        point: The target contact point, world frame [m].
        omega: The target distal angle [rad].
        solution: The chosen branch: within limits (unless limits were not respected) and
            nearest ``q_near`` (or the middle of the joint ranges when no ``q_near`` is given).
        branches: Every branch that reaches the target, in :data:`BRANCHES` order.
    """

    point: np.ndarray
    omega: float
    solution: FingerSolution
    branches: tuple[FingerSolution, ...]


@dataclass(frozen=True)
class ClosedFormBatch:
    """Closed-form solutions for N targets of one finger.

    Rows that are unreachable hold the reference configuration (``q_near`` or the middle of
    the joint ranges) in ``q`` and ``branch_q``: check ``reachable`` before using them.

    Attributes:
        finger: Finger name.
        joint_names: Joint names of the last axis of ``q``.
        q: Chosen branch's joint values ``(N, 4)`` [rad].
        branch: Index of the chosen branch into :data:`BRANCHES`, ``(N,)``.
        reachable: Whether the target is reachable, ``(N,)``.
        within_limits: Whether the chosen branch is within the joint limits, ``(N,)``.
        distance: How far an unreachable target lies outside the workspace [m], 0 otherwise.
        branch_q: Joint values of every branch ``(N, 4 branches, 4 joints)`` [rad], or ``None``
            unless asked for (``branches=True``).
        branch_reachable: Whether each branch reaches its target ``(N, 4)``.
        branch_valid: Reachable and within limits, per branch ``(N, 4)``.
    """

    finger: str
    joint_names: tuple[str, ...]
    q: np.ndarray
    branch: np.ndarray
    reachable: np.ndarray
    within_limits: np.ndarray
    distance: np.ndarray
    branch_q: np.ndarray | None
    branch_reachable: np.ndarray
    branch_valid: np.ndarray


def _wrap_scalar(a: float, centre: float) -> float:
    return centre + math.remainder(a - centre, _TWO_PI)


def _wrap_array(a: np.ndarray, centre: np.ndarray) -> np.ndarray:
    return a - _TWO_PI * np.rint((a - centre) / _TWO_PI)


#: The two arithmetic back-ends the one kernel below runs on: plain floats and numpy arrays.
_SCALAR = SimpleNamespace(hypot=math.hypot, atan2=math.atan2, cos=math.cos, sin=math.sin, sqrt=math.sqrt,
                          clip=lambda v: min(1.0, max(-1.0, v)), wrap=_wrap_scalar,
                          where=lambda c, a, b: a if c else b)
_ARRAY = SimpleNamespace(hypot=np.hypot, atan2=np.arctan2, cos=np.cos, sin=np.sin, sqrt=np.sqrt,
                         clip=lambda v: np.clip(v, -1.0, 1.0), wrap=_wrap_array, where=np.where)
#: Radial reach [m] below which the contact lies on the yaw axis: θ1 is then free and keeps
#: its reference value (``q_near``'s, or the middle of its range) instead of atan2's noise.
AXIS_TOLERANCE = 1e-12


class _Solver:
    """Constants of one finger's closed form, read once from the model."""

    def __init__(self, hand: Hand, finger: Finger) -> None:
        pf = hand.paper_finger(finger)
        self.finger = finger
        self.p_base = pf.base_translation
        # Rows: the finger axes e_x, e_y, e_z in the world frame at θ1 = 0 (the base is fixed).
        self.axes_world = np.stack([pf.base_rotation @ pf.e_x, pf.base_rotation @ pf.e_y, pf.base_rotation @ pf.e_z])
        self.u2, self.v2 = pf.p2
        self.L2, self.L3, self.L4 = pf.lengths
        self.psi2, self.psi3, self.psi4 = pf.zero_angles
        _, self.s3, self.s4 = pf.signs
        idx = list(finger.q_indices)
        self.lower = hand.lower[idx]
        self.upper = hand.upper[idx]
        self.middle = 0.5 * (self.lower + self.upper)
        # Plain-float copies for the single-target path (no numpy call per scalar).
        self.limits_f = [(float(lo) - LIMIT_TOLERANCE, float(hi) + LIMIT_TOLERANCE) for lo, hi in zip(self.lower, self.upper, strict=True)]
        self.middle_f = [float(v) for v in self.middle]
        self.base_f = [float(v) for v in self.p_base]
        self.axes_f = [[float(v) for v in row] for row in self.axes_world]
        self.q_idx = list(finger.q_indices)

    def local(self, point: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Targets ``(N, 3)`` in the finger's base frame: x, y, z along e_x, e_y, e_z [m]."""
        d = [point[..., i] - self.p_base[i] for i in range(3)]
        A = self.axes_world
        return tuple(A[k, 0] * d[0] + A[k, 1] * d[1] + A[k, 2] * d[2] for k in range(3))  # type: ignore[return-value]

    def kernel(self, xp: SimpleNamespace, x, y, z, omega, centre):  # noqa: ANN001, ANN201
        """Eqs. (2)–(10), corrected (module docstring), for all four branches.

        Runs on floats (``xp = _SCALAR``) or on arrays of targets (``xp = _ARRAY``), so the
        single call and the batch share one formula.

        Args:
            xp: :data:`_SCALAR` or :data:`_ARRAY`.
            x, y, z: Target in the base frame [m].
            omega: Distal angle [rad].
            centre: Four joint values each result is wrapped nearest to [rad].

        Returns:
            ``(joints, kappa, r)``: ``joints[b]`` = (θ1, θ2, θ3, θ4) of branch ``BRANCHES[b]``
            [rad]; ``kappa[i]`` the acos argument of eq. (4) and ``r[i]`` the wrist distance from
            joint 2 [m] for reach ``+1`` (i = 0) and ``−1`` (i = 1).
        """
        L2, L3, w = self.L2, self.L3, xp.wrap
        rho = xp.hypot(x, y)
        psi = xp.where(rho < AXIS_TOLERANCE, centre[0], xp.atan2(y, x))  # eq. (10) as atan2
        wv = z - self.L4 * xp.sin(omega) - self.v2  # eq. (3): wrist height over joint 2
        l4c = self.L4 * xp.cos(omega) + self.u2
        joints, kappas, radii = [], [], []
        for reach in (1.0, -1.0):
            # Eq. (2) with sign(c2x) as the reach branch; θ1 + π for reach −1.
            t1 = w(psi if reach > 0 else psi + math.pi, centre[0])
            wu = reach * rho - l4c
            r2 = wu * wu + wv * wv
            kappa = (r2 - (L2 * L2 + L3 * L3)) / (2.0 * L2 * L3)
            k = xp.clip(kappa)
            sq = xp.sqrt(1.0 - k * k)
            acos_k = xp.atan2(sq, k)  # eqs. (4)-(5): |δ| = acos κ, δ = φ3 − φ2
            gamma = xp.atan2(L3 * sq, L2 + L3 * k)  # eqs. (6)-(7)
            base = xp.atan2(wv, wu)
            for elbow in (1.0, -1.0):
                delta = -elbow * acos_k  # flexion lowers in-plane angles: branch a has δ < 0
                phi2 = base + elbow * gamma
                t2 = self.psi2 - phi2
                t3 = self.s3 * (self.psi3 - self.psi2 - delta)
                t4 = self.s4 * (self.psi4 - self.psi3 + phi2 + delta - omega)  # eq. (8), corrected
                joints.append((t1, w(t2, centre[1]), w(t3, centre[2]), w(t4, centre[3])))
            kappas.append(kappa)
            radii.append(xp.sqrt(r2))
        return joints, kappas, radii

    def distance(self, kappa, r):  # noqa: ANN001, ANN201
        """Distance outside the L2–L3 annulus of a wrist at distance ``r`` [m] (0 inside)."""
        outer, inner = self.L2 + self.L3, abs(self.L2 - self.L3)
        if isinstance(r, float):
            return r - outer if kappa > 1.0 else (inner - r if kappa < -1.0 else 0.0)
        return np.where(kappa > 1.0, r - outer, np.where(kappa < -1.0, inner - r, 0.0))


_SOLVERS: weakref.WeakKeyDictionary[Hand, dict[str, _Solver]] = weakref.WeakKeyDictionary()


def _solver(hand: Hand, finger: str | Finger) -> _Solver:
    f = hand.finger(finger)
    per_hand = _SOLVERS.setdefault(hand, {})
    if f.name not in per_hand:
        per_hand[f.name] = _Solver(hand, f)
    return per_hand[f.name]


def _check_targets(point: object, omega: object) -> tuple[np.ndarray, np.ndarray]:
    p = np.asarray(point, dtype=float)
    w = np.asarray(omega, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3 or w.shape != (p.shape[0],):
        raise InvalidInput(f"point, omega: expected shapes (N, 3) and (N,), got {p.shape} and {w.shape}")
    if not (np.all(np.isfinite(p)) and np.all(np.isfinite(w))):
        raise InvalidInput("point, omega: expected finite values, got NaN or inf")
    return p, w


def _centre(hand: Hand, s: _Solver, q_near: object, n: int | None) -> np.ndarray:
    """The finger joint values each angle is wrapped nearest to, ``(4,)`` or ``(n, 4)``."""
    if q_near is None:
        return s.middle if n is None else np.broadcast_to(s.middle, (n, 4))
    qn = np.asarray(q_near, dtype=float)
    if qn.ndim >= 1 and qn.shape[-1] != hand.nq:
        raise InvalidInput(
            f"q_near: expected the whole hand's configuration ({hand.nq} values, joints "
            f"{', '.join(hand.joint_names)}), got {qn.shape[-1]} values; finger "
            f"{s.finger.name!r} reads q[{list(s.finger.q_indices)}]"
        )
    hand.check_q(qn, batch=n is not None)
    if n is None:
        return qn[list(s.finger.q_indices)]
    if qn.ndim == 2 and qn.shape[0] != n:
        raise InvalidInput(f"q_near: expected ({hand.nq},) or ({n}, {hand.nq}), got {qn.shape}")
    return np.broadcast_to(qn[..., list(s.finger.q_indices)], (n, 4))


#: Targets solved per pass of the batch solver: small enough that its arrays stay in cache.
_CHUNK = 16384
#: Threads the batch solver spreads its chunks over.
_WORKERS = max(1, min(4, os.cpu_count() or 1))


class _BatchBuffers:
    """Output arrays of a batch, target-last: (joint, branch, target) and (branch, target)."""

    def __init__(self, n: int, branches: bool) -> None:
        self.bq = np.empty((4, 4, n)) if branches else None
        self.reach = np.empty((4, n), dtype=bool)
        self.valid = np.empty((4, n), dtype=bool)
        self.chosen = np.empty((4, n))
        self.branch = np.empty(n, dtype=np.intp)
        self.within = np.empty(n, dtype=bool)
        self.distance = np.empty(n)


def _solve_chunk(
    s: _Solver, sl: slice, x: np.ndarray, y: np.ndarray, z: np.ndarray, w: np.ndarray,
    centre_t: np.ndarray, respect_limits: bool, out: _BatchBuffers,
) -> None:
    """Solve the targets ``sl`` of a batch and write them into ``out``."""
    c = centre_t[:, sl]
    joints, kappas, radii = s.kernel(_ARRAY, x[sl], y[sl], z[sl], w[sl], c)
    q = np.empty((4, 4, sl.stop - sl.start))  # (joint, branch, target)
    for b in range(4):
        for j in range(4):
            q[j, b] = joints[b][j]
    reach = out.reach[:, sl]
    for i in range(2):
        reach[2 * i] = reach[2 * i + 1] = np.abs(kappas[i]) <= 1.0 + ACOS_TOLERANCE
    ok = reach[0] | reach[2]
    lo, hi = s.lower[:, None, None] - LIMIT_TOLERANCE, s.upper[:, None, None] + LIMIT_TOLERANCE
    inside = np.all((q >= lo) & (q <= hi), axis=0)  # (branch, m)
    valid = np.logical_and(reach, inside, out=out.valid[:, sl])
    usable = valid if respect_limits else reach
    pool = np.where(np.any(usable, axis=0), usable, reach)
    cost = np.where(pool, np.sum((q - c[:, None, :]) ** 2, axis=0), np.inf)
    best = np.argmin(cost, axis=0)
    picked = np.take_along_axis(q, best[None, None, :], axis=1)[:, 0]
    out.chosen[:, sl] = np.where(ok, picked, c)
    out.branch[sl] = best
    out.within[sl] = ok & np.take_along_axis(inside, best[None, :], axis=0)[0]
    dist = np.minimum(s.distance(kappas[0], radii[0]), s.distance(kappas[1], radii[1]))
    out.distance[sl] = np.where(ok, 0.0, dist)
    if out.bq is not None:
        out.bq[:, :, sl] = np.where(reach, q, c[:, None, :])  # no stale values in unreachable branches


def closed_form_batch(
    hand: Hand,
    finger: str | Finger,
    point: object,
    omega: object,
    q_near: object = None,
    *,
    respect_limits: bool = True,
    branches: bool = False,
) -> ClosedFormBatch:
    """Solve N targets of one finger in one vectorised call.

    Args:
        hand: The hand.
        finger: A paper-structured finger (name or :class:`Finger`).
        point: Target contact points ``(N, 3)`` in the world frame [m].
        omega: Target distal angles ``(N,)`` [rad] (see :meth:`Hand.distal_angle`).
        q_near: Hand configuration ``(nq,)`` or ``(N, nq)`` to choose the nearest branch to.
        respect_limits: Choose only among branches within the joint limits (when any is).
        branches: Also return every branch's joint values (``branch_q``, 128 bytes a target).

    Returns:
        A :class:`ClosedFormBatch`; unreachable targets are masked, never NaN.

    Raises:
        UnsupportedFingerStructure: the finger does not have the paper's structure.
        InvalidInput: wrong shapes or non-finite values.
    """
    s = _solver(hand, finger)
    p, w = _check_targets(point, omega)
    n = len(w)
    centre = _centre(hand, s, q_near, n)
    x_all, y_all, z_all = s.local(p)
    # Stored target-last so that every chunk writes contiguous slices; the result exposes
    # target-first views.
    out = _BatchBuffers(n, branches)
    centre_t = centre.T  # (4, n)
    chunks = [slice(a, min(n, a + _CHUNK)) for a in range(0, n, _CHUNK)]

    def work(sl: slice) -> None:
        _solve_chunk(s, sl, x_all, y_all, z_all, w, centre_t, respect_limits, out)

    if len(chunks) > 1 and _WORKERS > 1:
        # numpy releases the GIL inside ufuncs: chunks run in parallel on the cores.
        with ThreadPoolExecutor(_WORKERS) as pool:
            list(pool.map(work, chunks))
    else:
        for sl in chunks:
            work(sl)
    return ClosedFormBatch(
        finger=s.finger.name,
        joint_names=s.finger.joint_names,
        q=out.chosen.T,
        branch=out.branch,
        reachable=out.reach[0] | out.reach[2],
        within_limits=out.within,
        distance=out.distance,
        branch_q=None if out.bq is None else out.bq.transpose(2, 1, 0),
        branch_reachable=out.reach.T,
        branch_valid=out.valid.T,
    )


def closed_form(
    hand: Hand, finger: str | Finger, point: object, omega: float, q_near: object = None, *, respect_limits: bool = True
) -> ClosedFormResult:
    """The joint values that put a finger's contact point at ``point`` with distal angle ω.

    Args:
        hand: The hand.
        finger: A paper-structured finger (name or :class:`Finger`).
        point: Target contact point ``(3,)`` in the world frame [m].
        omega: Target distal angle [rad] (see :meth:`Hand.distal_angle`).
        q_near: Hand configuration ``(nq,)`` [rad]; the branch nearest it is chosen (and each
            angle is given the 2π-representative nearest it). Without it, the middle of the
            joint ranges plays that role.
        respect_limits: Choose only among branches within the joint limits.

    Returns:
        A :class:`ClosedFormResult` with the chosen branch and every reaching branch.

    Raises:
        UnreachableTarget: no branch reaches the point (with the distance outside the workspace).
        OutsideJointLimits: every reaching branch violates a limit (``respect_limits=True``);
            names the joint of the nearest branch.
        UnsupportedFingerStructure: the finger does not have the paper's structure.
        InvalidInput: wrong shapes or non-finite values.
    """
    s = _solver(hand, finger)
    p = np.asarray(point, dtype=float)
    if p.shape != (3,):
        raise InvalidInput(f"point: expected shape (3,), got {p.shape}; use closed_form_batch for (N, 3)")
    om = float(omega)
    if not (math.isfinite(om) and np.isfinite(p).all()):
        raise InvalidInput(f"point, omega: expected finite values, got {p.tolist()} and {om}")
    if q_near is None:
        centre = s.middle_f
    else:
        centre = _centre(hand, s, q_near, None).tolist()
    d = [float(p[i]) - s.base_f[i] for i in range(3)]
    x, y, z = (a[0] * d[0] + a[1] * d[1] + a[2] * d[2] for a in s.axes_f)
    solutions: list[FingerSolution] = []
    costs: list[float] = []
    distance = math.inf
    joints, kappas, radii = s.kernel(_SCALAR, x, y, z, om, centre)
    for b, (rs, es) in enumerate(BRANCHES):
        kappa, qb = kappas[b // 2], joints[b]
        if abs(kappa) > 1.0 + ACOS_TOLERANCE:
            distance = min(distance, s.distance(kappa, radii[b // 2]))
            continue
        inside = all(lo <= v <= hi for v, (lo, hi) in zip(qb, s.limits_f, strict=True))
        solutions.append(FingerSolution(s.finger.name, s.finger.joint_names, np.array(qb), rs, es, inside))
        costs.append(sum((v - cv) ** 2 for v, cv in zip(qb, centre, strict=True)))
    if not solutions:
        raise UnreachableTarget(s.finger.name, p, distance, f"distal angle {om:.6f} rad")
    pool = [i for i, sol in enumerate(solutions) if sol.within_limits or not respect_limits]
    if not pool:
        nearest = solutions[min(range(len(solutions)), key=costs.__getitem__)]
        j = int(np.argmax(np.maximum(s.lower - nearest.q, nearest.q - s.upper)))
        raise OutsideJointLimits(
            s.finger.joint_names[j], nearest.q[j], s.lower[j], s.upper[j],
            f"finger {s.finger.name!r}: every branch leaves the limits; nearest is reach={nearest.reach:+d} "
            f"elbow={nearest.elbow:+d}",
        )
    chosen = solutions[min(pool, key=costs.__getitem__)]
    return ClosedFormResult(point=p.copy(), omega=om, solution=chosen, branches=tuple(solutions))
