"""Closed-form positioning of a paper-structured finger (problem 1, eqs. (1)–(10)).

Given a contact point ``c`` in the world frame and the distal angle ω, the four joint values
of a finger follow in closed form. Every length, offset, zero angle and axis sign is read from
the finger's Pinocchio model (:mod:`graspopt.model.structure`), so the same code serves the
prototype and the Allegro index, middle and ring fingers.

What the printed equations get wrong, settled here by FK round trips
(``tests/test_positioning.py``):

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
import threading
import weakref
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from .. import checks
from ..errors import InvalidInput, OutsideJointLimits, UnreachableTarget
from ..model.chain import frame_chain
from ..model.grasp import check_hand
from ..model.hand import Finger, Hand
from ..model.kinematics import forward
from .polish import check, fk_residual, polish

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
#: Largest |coordinate| of a target [m]: far beyond any hand (a target there is garbage or a
#: unit slip), and small enough that the squared distances of the formulas stay finite (a
#: coordinate of 1.3e154 m would make the distance outside the workspace inf).
MAX_COORDINATE = 1e6
_INV_TWO_PI = 1.0 / _TWO_PI
#: Added to the cost of a branch outside the pool (> 4π², the largest cost of a wrapped branch).
_OUT_OF_POOL = 100.0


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

    @classmethod
    def _trusted(
        cls, finger: str, joint_names: tuple[str, ...], q: np.ndarray, reach: int, elbow: int, within_limits: bool
    ) -> FingerSolution:
        """Build from values the solver made (no frozen-dataclass ``__init__``: 5x faster)."""
        obj = object.__new__(cls)
        obj.__dict__.update(
            finger=finger, joint_names=joint_names, q=q, reach=reach, elbow=elbow, within_limits=within_limits
        )
        return obj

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
        omega: The target distal angle [rad], reduced to [−π, π].
        solution: The chosen branch: within limits (unless limits were not respected) and
            nearest ``q_near`` (or the middle of the joint ranges when no ``q_near`` is given);
            checked by Pinocchio FK, and for a finger whose axes are parallel only within
            :data:`~graspopt.model.structure.AXIS_ANGLE_TOLERANCE`, polished by Newton steps
            on the true model (:mod:`graspopt.solvers.polish`).
        branches: Every branch that reaches the target, in :data:`BRANCHES` order (the
            closed form's values, unpolished).
        residual: Distance of the solution's contact point (Pinocchio FK) from ``point`` [m],
            at most :data:`~graspopt.solvers.polish.FK_TOLERANCE`.
        newton_steps: Newton steps taken on the true model (0 for an exact finger).
    """

    point: np.ndarray
    omega: float
    solution: FingerSolution
    branches: tuple[FingerSolution, ...]
    residual: float = 0.0
    newton_steps: int = 0

    @classmethod
    def _trusted(
        cls,
        point: np.ndarray,
        omega: float,
        solution: FingerSolution,
        branches: tuple[FingerSolution, ...],
        residual: float,
        newton_steps: int,
    ) -> ClosedFormResult:
        """Build from values the solver made (no frozen-dataclass ``__init__``)."""
        obj = object.__new__(cls)
        obj.__dict__.update(
            point=point, omega=omega, solution=solution, branches=branches, residual=residual, newton_steps=newton_steps
        )
        return obj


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
        residual: Distance of each chosen answer's contact point (batched FK of the finger's
            chain) from its target ``(N,)`` [m], 0 for unreachable rows; at most
            :data:`~graspopt.solvers.polish.FK_TOLERANCE` (rows of a finger that is not exact
            are polished one by one, as :func:`closed_form` does).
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
    residual: np.ndarray | None = None


#: How "nearest q_near" is read: each angle takes the 2π-representative nearest q_near's value
#: brought within that joint's limits (q_near itself when it is within them). A q_near more
#: than π outside a limit would otherwise hide an in-limits representative behind a false
#: OutsideJointLimits. The branch cost is measured from the same point.
_NEAREST = "q_near clipped to the joint limits"


def _wrap_scalar(a: float, centre: float) -> float:
    """The 2π-representative of ``a`` nearest ``centre`` [rad]."""
    return centre + math.remainder(a - centre, _TWO_PI)


def _wrap_into(a: np.ndarray, centre: np.ndarray, out: np.ndarray, scratch: np.ndarray) -> None:
    """``out[:] =`` the 2π-representative of ``a`` nearest ``centre`` (arrays, in place) [rad]."""
    np.subtract(a, centre, out=scratch)
    scratch *= _INV_TWO_PI
    np.rint(scratch, out=scratch)
    scratch *= _TWO_PI
    np.subtract(a, scratch, out=out)


def _where_array(condition: np.ndarray, a: object, b: np.ndarray) -> np.ndarray:
    """``np.where(condition, a, b)``, without the copy when the condition holds nowhere."""
    return np.where(condition, a, b) if condition.any() else b


def _sincos_array(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(sin a, cos a)`` from the half-angle tangent t: ``2t / (1 + t²)``, ``(1 − t²) / (1 + t²)``.

    numpy's float64 ``sin`` and ``cos`` are scalar libm loops (about 10 ns a value here), its
    ``tan`` is vectorised (about 1.5 ns); the result is within 2.3e-16 of ``math.sin`` /
    ``math.cos`` (``tan`` within 1 ulp of ``math.tan``), also at a = ±π where t is 1.6e16.
    """
    t = np.tan(0.5 * a)
    t2 = t * t
    u = 1.0 / (1.0 + t2)
    return 2.0 * t * u, (1.0 - t2) * u


#: The two arithmetic back-ends the one kernel below runs on: plain floats and numpy arrays.
_SCALAR = SimpleNamespace(
    atan2=math.atan2,
    sincos=lambda a: (math.sin(a), math.cos(a)),
    sqrt=math.sqrt,
    clip=lambda v: min(1.0, max(-1.0, v)),
    where=lambda c, a, b: a if c else b,
)
_ARRAY = SimpleNamespace(
    atan2=np.arctan2, sincos=_sincos_array, sqrt=np.sqrt, clip=lambda v: np.clip(v, -1.0, 1.0), where=_where_array
)
#: Radial reach [m] below which the contact lies on the yaw axis: θ1 is then free and keeps
#: its reference value (``q_near``'s, or the middle of its range) instead of atan2's noise.
AXIS_TOLERANCE = 1e-12


class _Solver:
    """Constants of one finger's closed form, read once from the model."""

    def __init__(self, hand: Hand, finger: Finger) -> None:
        pf = hand.paper_finger(finger)
        self.pf = pf
        self.exact = pf.exact
        self.finger = finger
        self.chain = frame_chain(hand.model, finger.contact_frame_id)
        self.p_base = pf.base_translation
        # Rows: the finger axes e_x, e_y, e_z in the world frame at θ1 = 0 (the base is fixed).
        self.axes_world = np.stack([pf.base_rotation @ pf.e_x, pf.base_rotation @ pf.e_y, pf.base_rotation @ pf.e_z])
        self.u2, self.v2 = pf.p2
        self.L2, self.L3, self.L4 = pf.lengths
        self.psi2, self.psi3, self.psi4 = pf.zero_angles
        self.s2, self.s3, self.s4 = pf.signs
        # Eq. (4)'s acos argument κ = (r² − (L2² + L3²)) / (2 L2 L3).
        self.k_sum = self.L2 * self.L2 + self.L3 * self.L3
        self.k_den = 2.0 * self.L2 * self.L3
        idx = list(finger.q_indices)
        self.lower = hand.lower[idx]
        self.upper = hand.upper[idx]
        self.middle = 0.5 * (self.lower + self.upper)
        # Plain-float copies for the single-target path (no numpy call per scalar).
        self.limits_f = [
            (float(lo) - LIMIT_TOLERANCE, float(hi) + LIMIT_TOLERANCE)
            for lo, hi in zip(self.lower, self.upper, strict=True)
        ]
        self.middle_f = [float(v) for v in self.middle]
        self.lower_x = [float(v) for v in self.lower]  # exact limits (no slack) as floats: clipping q_near
        self.upper_x = [float(v) for v in self.upper]
        self.base_f = [float(v) for v in self.p_base]
        self.axes_f = [[float(v) for v in row] for row in self.axes_world]
        self.local_terms = [[(i, a) for i, a in enumerate(row) if a != 0.0] for row in self.axes_f]
        self.q_idx = list(finger.q_indices)
        self.nq = hand.nq
        # The finger's columns of q: a slice when they are consecutive (a view, not a copy).
        i0 = self.q_idx[0]
        self.q_cols = slice(i0, i0 + 4) if self.q_idx == list(range(i0, i0 + 4)) else self.q_idx
        # For the batch path: limits with their slack, the middle as a (4, 1) centre.
        self.lower_f = [lo for lo, _ in self.limits_f]
        self.upper_f = [hi for _, hi in self.limits_f]
        self.middle_col = self.middle[:, None]

    def centre(self, q: list[float]) -> list[float]:
        """The finger's joint values ``q`` (4 floats [rad]) clipped to its limits: the centre of the branch costs."""
        # Plain floats: clipping against numpy scalars made the whole kernel run on np.float64.
        (a, b, c, d), (l0, l1, l2, l3), (h0, h1, h2, h3) = q, self.lower_x, self.upper_x
        return [
            a if l0 <= a <= h0 else (l0 if a < l0 else h0),
            b if l1 <= b <= h1 else (l1 if b < l1 else h1),
            c if l2 <= c <= h2 else (l2 if c < l2 else h2),
            d if l3 <= d <= h3 else (l3 if d < l3 else h3),
        ]

    def local(self, p):  # noqa: ANN001, ANN201
        """A target ``p = (p_x, p_y, p_z)`` (floats or arrays) in the finger's base frame [m].

        Returns x, y, z along e_x, e_y, e_z: ``Σ_i A[k, i] (p_i − base_i)``, summed over the
        nonzero ``A[k, i]`` only, with no product for ±1 and no difference for a zero base
        coordinate (a palm-aligned finger has mostly those): the same numbers as the full
        sums, in fewer operations. Both paths call it, so they feed the kernel the same numbers.
        """
        d = [p[i] - b if b else p[i] for i, b in enumerate(self.base_f)]
        out = []
        for terms in self.local_terms:
            acc = None
            for i, a in terms:
                t = d[i] if a == 1.0 else (-d[i] if a == -1.0 else a * d[i])
                acc = t if acc is None else acc + t
            out.append(acc)
        return out

    def kernel(self, xp: SimpleNamespace, x, y, z, omega, theta1_ref):  # noqa: ANN001, ANN201
        """Eqs. (2)–(10), corrected (module docstring), for all four branches.

        Runs on floats (``xp = _SCALAR``) or on arrays of targets (``xp = _ARRAY``), so the
        single call and the batch share one formula.

        Args:
            xp: :data:`_SCALAR` or :data:`_ARRAY`.
            x: Target along the base frame's e_x [m].
            y: Target along e_y [m].
            z: Target along e_z [m].
            omega: Distal angle [rad].
            theta1_ref: θ1 to keep when the target lies on the yaw axis [rad].

        Returns:
            ``(joints, kappa, r2)``: ``joints[b]`` = (θ1, θ2, θ3, θ4) of branch ``BRANCHES[b]``
            [rad], each some 2π-representative (the caller wraps them); the two elbows of a
            reach share their θ1 object. ``kappa[i]`` is the acos argument of eq. (4) and
            ``r2[i]`` the squared wrist distance from joint 2 [m²], for reach ``+1`` (i = 0)
            and ``−1`` (i = 1).
        """
        L2, L3, L4 = self.L2, self.L3, self.L4
        s2, s3, s4 = self.s2, self.s3, self.s4
        atan2, sqrt, clip = xp.atan2, xp.sqrt, xp.clip
        psi2, psi32, k_sum, k_den = self.psi2, self.psi3 - self.psi2, self.k_sum, self.k_den
        rho = sqrt(x * x + y * y)
        psi = xp.where(rho < AXIS_TOLERANCE, theta1_ref, atan2(y, x))  # eq. (10) as atan2
        sin_w, cos_w = xp.sincos(omega)
        wv = z - L4 * sin_w - self.v2  # eq. (3): wrist height over joint 2
        wv2 = wv * wv
        l4c = L4 * cos_w + self.u2
        psi43 = (self.psi4 - self.psi3) - omega
        joints, kappas, r2s = [], [], []
        for reach in (1.0, -1.0):
            # Eq. (2) with sign(c2x) as the reach branch; θ1 + π for reach −1.
            t1 = psi if reach > 0 else psi + math.pi
            wu = rho - l4c if reach > 0 else -rho - l4c
            r2 = wu * wu + wv2
            kappa = (r2 - k_sum) / k_den
            k = clip(kappa)
            sq = sqrt(1.0 - k * k)
            acos_k = atan2(sq, k)  # eqs. (4)-(5): |δ| = acos κ, δ = φ3 − φ2
            gamma = atan2(L3 * sq, L2 + L3 * k)  # eqs. (6)-(7)
            base = atan2(wv, wu)
            for elbow in (1.0, -1.0):
                # Flexion lowers in-plane angles: branch a (elbow +1) has δ = −acos κ < 0.
                phi2, delta = (base + gamma, -acos_k) if elbow > 0 else (base - gamma, acos_k)
                # s_k (...) for an axis sign of ±1: a negation, not a product (inlined: 12 a target)
                t2 = psi2 - phi2 if s2 > 0 else -(psi2 - phi2)
                t3 = psi32 - delta if s3 > 0 else -(psi32 - delta)
                t4 = psi43 + (phi2 + delta) if s4 > 0 else -(psi43 + (phi2 + delta))  # eq. (8), corrected
                joints.append((t1, t2, t3, t4))
            kappas.append(kappa)
            r2s.append(r2)
        return joints, kappas, r2s

    def distance(self, kappa, r2):  # noqa: ANN001, ANN201
        """Distance outside the L2–L3 annulus of a wrist at ``r2`` = r² [m²] from joint 2 [m] (0 inside)."""
        outer, inner = self.L2 + self.L3, abs(self.L2 - self.L3)
        if isinstance(r2, float):
            r = math.sqrt(r2)
            return r - outer if kappa > 1.0 else (inner - r if kappa < -1.0 else 0.0)
        r = np.sqrt(r2)
        return np.where(kappa > 1.0, r - outer, np.where(kappa < -1.0, inner - r, 0.0))


_SOLVERS: weakref.WeakKeyDictionary[Hand, dict[str, _Solver]] = weakref.WeakKeyDictionary()


def _solver(hand: Hand, finger: str | Finger) -> _Solver:
    try:
        per_hand = _SOLVERS.get(hand)
    except TypeError:  # not weak-referenceable or unhashable: not a Hand
        check_hand(hand)
        raise
    if per_hand is None:
        check_hand(hand)
        per_hand = _SOLVERS.setdefault(hand, {})
    # A Finger (or anything but a name) is checked to be one of this hand's.
    key = finger if isinstance(finger, str) else hand.finger(finger).name
    solver = per_hand.get(key)
    if solver is None:
        f = hand.finger(key)  # raises FrameNotFound for an unknown name
        solver = per_hand[f.name] = _Solver(hand, f)
    return solver


def _finite(values: list[float]) -> bool:
    """Whether every value is finite: their sum is, unless it overflowed (then one by one)."""
    return math.isfinite(sum(values)) or all(map(math.isfinite, values))


def _check_targets(point: object, omega: object, *, finite: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Targets as arrays ``(N, 3)``, ``(N,)``; ``finite=False`` leaves the NaN check to the caller."""
    p = checks.array("point", point, "target points (N, 3) [m]")
    w = checks.array("omega", omega, "distal angles (N,) [rad]")
    if p.ndim != 2 or p.shape[1] != 3 or w.shape != (p.shape[0],):
        raise InvalidInput(f"point, omega: expected shapes (N, 3) and (N,), got {p.shape} and {w.shape}")
    if finite and not (np.all(np.isfinite(p)) and np.all(np.isfinite(w))):
        raise InvalidInput("point, omega: expected finite values, got NaN or inf")
    if finite and p.size and float(np.abs(p).max()) > MAX_COORDINATE:
        raise _far(p[np.argmax(np.abs(p).max(axis=1))])
    return p, w


def _far(point: object) -> InvalidInput:
    return InvalidInput(
        f"point: expected coordinates within ±{MAX_COORDINATE:g} m (MAX_COORDINATE), got {np.asarray(point).tolist()}"
    )


def _reduced(omega: np.ndarray) -> np.ndarray:
    """``omega`` with every angle outside [−π, π] reduced modulo 2π exactly (a copy if any is)."""
    big = np.abs(omega) > math.pi
    if not big.any():
        return omega
    out = omega.copy()
    out[big] = [checks.reduce_angle(float(v)) for v in omega[big]]
    return out


def _check_q_near(hand: Hand, s: _Solver, q_near: object, n: int | None, *, finite: bool = True) -> np.ndarray:
    """Validate ``q_near``: the whole hand's configuration ``(nq,)`` or, for a batch, ``(n, nq)``.

    ``finite=False`` leaves the NaN check of an ``(n, nq)`` array to the caller.
    """
    qn = checks.array("q_near", q_near, f"a configuration of the hand ({hand.nq} values [rad])")
    if qn.ndim >= 1 and qn.shape[-1] != hand.nq:
        raise InvalidInput(
            f"q_near: expected the whole hand's configuration ({hand.nq} values, joints "
            f"{', '.join(hand.joint_names)}), got {qn.shape[-1]} values; finger "
            f"{s.finger.name!r} reads q[{list(s.finger.q_indices)}]"
        )
    if finite or qn.ndim != 2:
        hand.check_q(qn, batch=n is not None)
    if n is not None and qn.ndim == 2 and qn.shape[0] != n:
        raise InvalidInput(f"q_near: expected ({hand.nq},) or ({n}, {hand.nq}), got {qn.shape}")
    return qn


#: Targets solved per pass of the batch solver: small enough that its arrays stay in cache.
_CHUNK = 12288


def _usable_cpus() -> int:
    """Logical CPUs this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        return os.cpu_count() or 1


#: Threads the batch solver spreads its chunks over: one per physical core, taking two
#: hardware threads per core as on most x86 machines. The kernel is SIMD-bound numpy code,
#: which gains nothing from a core's second hardware thread: on the 2-vCPU benchmark machine
#: two threads were 12 % slower than one (studies/bench_closed_form.py).
_WORKERS = max(1, min(4, _usable_cpus() // 2))
_POOL: ThreadPoolExecutor | None = None
_POOL_LOCK = threading.Lock()


def _thread_pool() -> ThreadPoolExecutor:
    """The batch solver's worker threads, started on first use and kept for the next batches."""
    global _POOL
    with _POOL_LOCK:
        if _POOL is None:
            _POOL = ThreadPoolExecutor(_WORKERS, thread_name_prefix="graspopt-closed-form")
        return _POOL


class _BatchBuffers:
    """Output arrays of a batch, target-last: (joint, branch, target) and (branch, target)."""

    def __init__(self, n: int, branches: bool) -> None:
        self.bq = np.empty((4, 4, n)) if branches else None
        self.reach = np.empty((4, n), dtype=bool)
        self.valid = np.empty((4, n), dtype=bool)
        self.chosen = np.empty((4, n))
        self.branch = np.empty(n, dtype=np.intp)
        self.within = np.empty(n, dtype=bool)
        self.distance = np.zeros(n)  # written only where a target is unreachable
        #: The one centre ``(4, 1)`` of every target, when there is one (else per chunk).
        self.centre: np.ndarray | None = None
        #: What unreachable rows hold (the unclipped q_near, or the middle), when shared.
        self.fill: np.ndarray | None = None


def _solve_chunk(
    s: _Solver,
    sl: slice,
    point: np.ndarray,
    omega: np.ndarray,
    q_near: np.ndarray | None,
    respect_limits: bool,
    out: _BatchBuffers,
) -> bool:
    """Solve the targets ``sl`` of a batch and write them into ``out``; False if an input is not finite.

    ``q_near`` is the validated ``(N, nq)`` configuration of every target, or ``None`` when
    one centre (a shared ``q_near`` or the middle of the ranges) serves all targets: it is
    then ``out.centre``. Masked copies (``np.copyto(..., where=)``) are slow in numpy: the
    branch choice is a gather instead.
    """
    m = sl.stop - sl.start
    pt, w = point[sl], omega[sl]
    if not (np.isfinite(pt).all() and np.isfinite(w).all() and (q_near is None or np.isfinite(q_near[sl]).all())):
        return False
    if float(np.abs(pt).max()) > MAX_COORDINATE:
        return False  # raised by the caller's _check_targets
    w = _reduced(w)
    if q_near is None:
        c = out.centre  # (4, 1), broadcast over the targets
        fill = out.fill
    else:
        fill = np.ascontiguousarray(q_near[sl, s.q_cols].T)  # (4, m): what unreachable rows hold
        c = np.clip(fill, s.lower[:, None], s.upper[:, None])  # see _NEAREST
    x, y, z = s.local((pt[:, 0], pt[:, 1], pt[:, 2]))
    joints, kappas, r2s = s.kernel(_ARRAY, x, y, z, w, c[0])

    # Every branch's joints, wrapped nearest the centre, straight into their (joint, branch) rows:
    # the result's branch_q when asked for, else a scratch block.
    if out.bq is not None:
        q, flat, first = out.bq[:, :, sl], out.bq.reshape(4, -1), sl.start
    else:
        q = np.empty((4, 4, m))
        flat, first = q.reshape(4, -1), 0
    stride = flat.shape[1] // 4  # of the branch axis in `flat`
    scratch = np.empty(m)
    for b in range(4):
        if b % 2:  # the second elbow shares the reach's θ1
            q[0, b] = q[0, b - 1]
        for j in range(b % 2, 4):
            _wrap_into(joints[b][j], c[j], q[j, b], scratch)

    reach = out.reach[:, sl]
    for i in range(2):
        np.less_equal(np.abs(kappas[i]), 1.0 + ACOS_TOLERANCE, out=reach[2 * i])
        reach[2 * i + 1] = reach[2 * i]
    ok = reach[0] | reach[2]
    inside = np.empty((4, m), dtype=bool)  # (branch, target)
    for i in range(2):  # θ1's test is shared by the two elbows of a reach
        theta1_inside = (q[0, 2 * i] >= s.lower_f[0]) & (q[0, 2 * i] <= s.upper_f[0])
        for b in (2 * i, 2 * i + 1):
            row = inside[b]
            np.copyto(row, theta1_inside)
            for j in range(1, 4):
                row &= q[j, b] >= s.lower_f[j]
                row &= q[j, b] <= s.upper_f[j]
    valid = np.logical_and(reach, inside, out=out.valid[:, sl])
    usable = valid if respect_limits else reach
    anyusable = usable[0] | usable[1] | usable[2] | usable[3]
    pool = usable if anyusable.all() else usable | (reach & ~anyusable)

    # The branch of the pool nearest the centre (squared joint distance); ties go to the
    # first branch, as with np.argmin. Every wrapped joint lies within π of the centre, so a
    # cost is at most 4π² and a penalty of _OUT_OF_POOL > 4π² keeps branches outside the pool
    # behind every branch in it.
    cost = np.empty((4, m))
    d = np.empty((3, m))
    for i in range(2):  # θ1's term is shared by the two elbows of a reach
        theta1_cost = np.square(q[0, 2 * i] - c[0])
        for b in (2 * i, 2 * i + 1):
            np.subtract(q[1:, b], c[1:], out=d)
            np.square(d, out=d)
            np.add(theta1_cost, d[0], out=cost[b])
            cost[b] += d[1]
            cost[b] += d[2]
    if not pool.all():
        cost += np.logical_not(pool) * _OUT_OF_POOL
    best = out.branch[sl]
    np.less(cost[1], cost[0], out=best, casting="unsafe")
    low = np.minimum(cost[0], cost[1])
    for b in (2, 3):
        better = cost[b] < low
        np.copyto(best, np.where(better, b, best))
        np.minimum(low, cost[b], out=low)
    # Gather the chosen branch's joints and limit flag.
    pick = best * stride + np.arange(first, first + m)
    chosen = out.chosen[:, sl]
    np.take(flat, pick, axis=1, out=chosen, mode="clip")
    within = out.within[sl]
    if respect_limits:  # the pool is the valid branches whenever there is one
        np.copyto(within, anyusable)
    else:
        np.take(inside.reshape(-1), best * m + np.arange(m), out=within, mode="clip")
    if not ok.all():  # unreachable targets: the centre, no branch, their distance outside
        lost = np.flatnonzero(~ok)
        best[lost] = 0
        chosen[:, lost] = fill if fill.shape[1] == 1 else fill[:, lost]
        within[lost] = False
        out.distance[sl][lost] = np.minimum(
            s.distance(kappas[0][lost], r2s[0][lost]), s.distance(kappas[1][lost], r2s[1][lost])
        )
    if out.bq is not None:  # no stale values in unreachable branches
        for i in range(2):
            if not reach[2 * i].all():
                miss = np.flatnonzero(~reach[2 * i])
                for b in (2 * i, 2 * i + 1):
                    q[:, b, miss] = fill if fill.shape[1] == 1 else fill[:, miss]
    return True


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
        omega: Target distal angles ``(N,)`` [rad] (see :meth:`Hand.distal_angle`), reduced
            modulo 2π exactly.
        q_near: Hand configuration ``(nq,)`` or ``(N, nq)`` to choose the nearest branch to.
        respect_limits: Choose only among branches within the joint limits (when any is).
        branches: Also return every branch's joint values (``branch_q``, 128 bytes a target).

    Returns:
        A :class:`ClosedFormBatch`; unreachable targets are masked, never NaN.

    Raises:
        UnsupportedFingerStructure: the finger does not have the paper's structure.
        InvalidInput: wrong shapes or types, non-finite values, a coordinate beyond
            :data:`MAX_COORDINATE`.
    """
    s = _solver(hand, finger)
    # Shapes now; NaN and inf chunk by chunk in the workers (a serial pass over 10^6 targets
    # would cost as much as a tenth of the solve), raised below before any result is returned.
    p, w = _check_targets(point, omega, finite=False)
    n = len(w)
    # Stored target-last so that every chunk writes contiguous slices; the result exposes
    # target-first views.
    out = _BatchBuffers(n, branches)
    rows = None
    if q_near is None:
        out.centre = out.fill = s.middle_col
    else:
        qn = _check_q_near(hand, s, q_near, n, finite=False)
        if qn.ndim == 2:
            rows = qn
        else:
            out.fill = qn[s.q_idx][:, None]
            out.centre = np.clip(out.fill, s.lower[:, None], s.upper[:, None])  # see _NEAREST
    chunks = [slice(a, min(n, a + _CHUNK)) for a in range(0, n, _CHUNK)]

    def work(sl: slice) -> bool:
        return _solve_chunk(s, sl, p, w, rows, respect_limits, out)

    if len(chunks) > 1 and _WORKERS > 1:
        # numpy releases the GIL inside ufuncs: chunks run in parallel on the cores.
        finite = all(list(_thread_pool().map(work, chunks)))
    else:
        finite = all([work(sl) for sl in chunks])
    if not finite:
        _check_targets(p, w)
        if rows is not None:
            _check_q_near(hand, s, rows, n)
    reachable = out.reach[0] | out.reach[2]
    residual = _batch_residual(hand, s, out.chosen, p, reachable, w, out.within)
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
        residual=residual,
    )


def _batch_residual(
    hand: Hand,
    s: _Solver,
    chosen: np.ndarray,
    point: np.ndarray,
    reachable: np.ndarray,
    omega: np.ndarray,
    within: np.ndarray,
) -> np.ndarray:
    """FK distance of every reachable row's contact from its target [m]; polishes a non-exact finger's rows.

    ``chosen`` is (4, N) and is updated in place where a row is polished (``within`` too).
    """
    n = chosen.shape[1]
    residual = np.zeros(n)
    block = np.zeros((min(n, _CHUNK), s.nq))
    for a in range(0, n, _CHUNK):
        b = min(n, a + _CHUNK)
        qb = block[: b - a]
        qb[:, s.q_idx] = chosen[:, a:b].T
        pos = forward(s.chain, qb).position
        err = [pos[:, i] - point[a:b, i] for i in range(3)]
        residual[a:b] = np.sqrt(err[0] * err[0] + err[1] * err[1] + err[2] * err[2])
    residual[~reachable] = 0.0
    if not s.exact:
        full = np.zeros(s.nq)
        for i in np.flatnonzero(reachable):
            full[s.q_idx] = chosen[:, i]
            q, residual[i], steps = polish(hand, s.finger, s.pf, full, point[i], float(omega[i]))
            chosen[:, i] = q[s.q_idx]
            within[i] = bool(np.all(chosen[:, i] >= s.lower_f) and np.all(chosen[:, i] <= s.upper_f))
    worst = int(np.argmax(residual)) if n else 0
    if n:
        check(float(residual[worst]), s.finger, point[worst], 0)
    return residual


def _outside(s: _Solver, sol: FingerSolution, why: str) -> OutsideJointLimits:
    """The limit error naming the joint of ``sol`` furthest outside its range."""
    j = int(np.argmax(np.maximum(s.lower - sol.q, sol.q - s.upper)))
    return OutsideJointLimits(
        s.finger.joint_names[j], sol.q[j], s.lower[j], s.upper[j], f"finger {s.finger.name!r}: {why}"
    )


def _checked(
    hand: Hand, s: _Solver, sol: FingerSolution, point: np.ndarray, omega: float
) -> tuple[FingerSolution, float, int]:
    """The solution checked by Pinocchio FK (polished first on a finger that is not exact)."""
    full = np.zeros(s.nq)
    full[s.q_cols] = sol.q
    if s.exact:
        residual, steps = fk_residual(hand, s.finger, full, point), 0
    else:
        full, residual, steps = polish(hand, s.finger, s.pf, full, point, omega)
        q = full[s.q_idx]
        inside = all(lo <= v <= hi for v, (lo, hi) in zip(q.tolist(), s.limits_f, strict=True))
        sol = FingerSolution(sol.finger, sol.joint_names, q, sol.reach, sol.elbow, inside)
    check(residual, s.finger, point, steps)
    return sol, residual, steps


def _inputs(
    hand: Hand, s: _Solver, point: object, omega: object, q_near: object
) -> tuple[np.ndarray, list[float], float, list[float]]:
    """:func:`closed_form`'s inputs checked: ``(point, target, omega, centre)``.

    ``target`` is the point as three floats [m], ``omega`` reduced to [−π, π] [rad], ``centre``
    the four joint values the branch costs are measured from (``q_near`` clipped to the
    limits, or the middle of the ranges) [rad].

    Raises:
        InvalidInput: as :func:`closed_form`.
    """
    p = (
        point
        if type(point) is np.ndarray and point.dtype == np.float64
        else checks.array("point", point, "a point (3,) [m]")
    )
    if p.shape != (3,):
        raise InvalidInput(f"point: expected shape (3,), got {p.shape}; use closed_form_batch for (N, 3)")
    # a float or a numpy float64 (what Hand.distal_angle and numpy arithmetic give) as it is
    om = float(omega) if type(omega) is float or type(omega) is np.float64 else checks.real("omega", omega, "rad")
    target = p.tolist()
    if not (math.isfinite(om) and _finite(target)):
        raise InvalidInput(f"point, omega: expected finite values, got {target} and {om}")
    if not -math.pi <= om <= math.pi:
        om = checks.reduce_angle(om)
    if max(abs(target[0]), abs(target[1]), abs(target[2])) > MAX_COORDINATE:
        raise _far(target)
    if q_near is None:
        return p, target, om, s.middle_f
    is_float_array = type(q_near) is np.ndarray and q_near.dtype == np.float64
    qn = q_near if is_float_array else checks.array("q_near", q_near, f"a configuration ({s.nq} values [rad])")
    values = qn.tolist()
    if qn.shape != (s.nq,) or not _finite(values):
        _check_q_near(hand, s, qn, None)  # raises the documented InvalidInput
    cols = s.q_cols  # a slice when the finger's columns are consecutive
    return p, target, om, s.centre(values[cols] if type(cols) is slice else [values[j] for j in cols])


def _branches(
    s: _Solver, target: list[float], om: float, centre: list[float]
) -> tuple[list[tuple[list[float], int, int, bool]], list[float], float]:
    """Every branch that reaches ``target`` (floats [m]) at ``om`` (in [−π, π] [rad]), checked inputs.

    The scalar core of :func:`closed_form` (and of the planner's step, whose inputs are
    checked once per plan): the kernel :meth:`_Solver.kernel` on floats, each angle wrapped
    to its 2π-representative nearest ``centre``, the limits and the cost of each branch.

    Returns:
        ``(solutions, costs, distance)``: the reaching branches in :data:`BRANCHES` order as
        ``(q, reach, elbow, within_limits)``, each one's squared joint distance from the
        centre, and how far the target lies outside the workspace [m] when none reaches it.
    """
    x, y, z = s.local(target)
    solutions: list[tuple[list[float], int, int, bool]] = []
    costs: list[float] = []
    distance = math.inf
    joints, kappas, r2s = s.kernel(_SCALAR, x, y, z, om, centre[0])
    c0, c1, c2, c3 = centre
    (lo0, hi0), (lo1, hi1), (lo2, hi2), (lo3, hi3) = s.limits_f
    remainder = math.remainder
    for i, rs in ((0, 1), (1, -1)):  # the two elbows of a reach share κ and θ1
        kappa = kappas[i]
        if abs(kappa) > 1.0 + ACOS_TOLERANCE:
            distance = min(distance, s.distance(kappa, r2s[i]))
            continue
        # Each angle's 2π-representative nearest the centre (as _wrap_scalar, inlined).
        q0 = c0 + remainder(joints[2 * i][0] - c0, _TWO_PI)
        inside0 = lo0 <= q0 <= hi0
        cost0 = (q0 - c0) ** 2
        for es, (_, t1, t2, t3) in ((1, joints[2 * i]), (-1, joints[2 * i + 1])):
            qb = [q0, c1 + remainder(t1 - c1, _TWO_PI), c2 + remainder(t2 - c2, _TWO_PI)]
            qb.append(c3 + remainder(t3 - c3, _TWO_PI))
            inside = inside0 and lo1 <= qb[1] <= hi1 and lo2 <= qb[2] <= hi2 and lo3 <= qb[3] <= hi3
            solutions.append((qb, rs, es, inside))
            costs.append(cost0 + (qb[1] - c1) ** 2 + (qb[2] - c2) ** 2 + (qb[3] - c3) ** 2)
    return solutions, costs, distance


def _unreachable(s: _Solver, point: object, distance: float, om: float) -> UnreachableTarget:
    return UnreachableTarget(s.finger.name, point, distance, f"distal angle {om:.6f} rad = {math.degrees(om):.3f} deg")


def _solutions(
    hand: Hand, s: _Solver, point: object, omega: object, q_near: object
) -> tuple[np.ndarray, float, list[tuple[list[float], int, int, bool]], list[float]]:
    """:func:`closed_form`'s inputs checked, and every branch that reaches the target with its cost.

    Returns ``(point, omega reduced, solutions, costs)`` (:func:`_branches`).

    Raises:
        UnreachableTarget, InvalidInput: as :func:`closed_form`.
    """
    p, target, om, centre = _inputs(hand, s, point, omega, q_near)
    solutions, costs, distance = _branches(s, target, om, centre)
    if not solutions:
        raise _unreachable(s, p, distance, om)
    return p, om, solutions, costs


def nearest_branch(
    s: _Solver, point: np.ndarray, target: list[float], omega: float, centre: list[float]
) -> tuple[list[float], int, int, bool]:
    """:func:`unchecked_solution`'s branch for inputs checked by the caller, as ``(q, reach, elbow, within)``.

    For the planner's step, which checks its inputs once per plan: ``s`` from
    :func:`finger_solver`, ``point`` the target (3,) [m] and ``target`` the same as floats,
    ``omega`` in [−π, π] [rad] and ``centre`` from :meth:`_Solver.centre` of the previous
    configuration. The same numbers and errors as :func:`unchecked_solution`.

    Raises:
        UnreachableTarget, OutsideJointLimits: as :func:`closed_form`.
    """
    solutions, costs, distance = _branches(s, target, omega, centre)
    if not solutions:
        raise _unreachable(s, point, distance, omega)
    return solutions[_nearest(s, solutions, costs, True)]


def finger_solver(hand: Hand, finger: str | Finger) -> _Solver:
    """The closed form's constants of one finger (built once per hand and finger, then shared).

    Raises:
        UnsupportedFingerStructure, FrameNotFound, InvalidInput: as :func:`closed_form`.
    """
    return _solver(hand, finger)


def _solution(s: _Solver, branch: tuple[list[float], int, int, bool]) -> FingerSolution:
    """A branch ``(q, reach, elbow, within_limits)`` of :func:`_solutions` as a :class:`FingerSolution`."""
    qb, rs, es, inside = branch
    return FingerSolution._trusted(s.finger.name, s.finger.joint_names, np.array(qb), rs, es, inside)


def _nearest(s: _Solver, solutions: list[tuple], costs: list[float], respect_limits: bool) -> int:
    """Index of the branch nearest the centre among those within the limits (all, unless ``respect_limits``).

    Raises:
        OutsideJointLimits: no branch is within them; names the nearest branch's worst joint.
    """
    best = -1  # the first of the smallest cost, as min() picks it
    for i, sol in enumerate(solutions):
        if (sol[3] or not respect_limits) and (best < 0 or costs[i] < costs[best]):
            best = i
    if best < 0:
        nearest = _solution(s, solutions[min(range(len(solutions)), key=costs.__getitem__)])
        raise _outside(
            s, nearest, f"every branch leaves the limits; nearest is reach={nearest.reach:+d} elbow={nearest.elbow:+d}"
        )
    return best


def unchecked_solution(
    hand: Hand, finger: str | Finger, point: object, omega: float, q_near: object = None
) -> FingerSolution | None:
    """The branch :func:`closed_form` chooses (``respect_limits=True``), before its FK check.

    For a caller that runs one forward-kinematics pass over several fingers anyway (the
    planner's step) and checks each answer there with :func:`graspopt.solvers.polish.check`:
    an exact finger's answer is not changed by the check, only accepted or refused.

    Returns:
        The :class:`FingerSolution`, or None for a finger that is not exact (its answer is
        polished on the true model: call :func:`closed_form`).

    Raises:
        As :func:`closed_form`, but never :class:`~graspopt.errors.SolverFailed`.
    """
    s = _solver(hand, finger)
    if not s.exact:
        return None
    _, _, solutions, costs = _solutions(hand, s, point, omega, q_near)
    return _solution(s, solutions[_nearest(s, solutions, costs, True)])


def closed_form(
    hand: Hand, finger: str | Finger, point: object, omega: float, q_near: object = None, *, respect_limits: bool = True
) -> ClosedFormResult:
    """The joint values that put a finger's contact point at ``point`` with distal angle ω.

    Args:
        hand: The hand.
        finger: A paper-structured finger (name or :class:`Finger`).
        point: Target contact point ``(3,)`` in the world frame [m].
        omega: Target distal angle [rad] (see :meth:`Hand.distal_angle`); any finite value,
            reduced modulo 2π exactly (:func:`graspopt.checks.reduce_angle`).
        q_near: Hand configuration ``(nq,)`` [rad]; the branch nearest it is chosen (and each
            angle is given the 2π-representative nearest it, read within the joint's limits:
            see ``_NEAREST``). Without it, the middle of the
            joint ranges plays that role.
        respect_limits: Choose only among branches within the joint limits.

    Returns:
        A :class:`ClosedFormResult` with the chosen branch and every reaching branch.

    Raises:
        UnreachableTarget: no branch reaches the point (with the distance outside the workspace).
        OutsideJointLimits: every reaching branch violates a limit (``respect_limits=True``);
            names the joint of the nearest branch.
        UnsupportedFingerStructure: the finger does not have the paper's structure.
        InvalidInput: wrong shapes or types, non-finite values, a coordinate beyond
            :data:`MAX_COORDINATE`.
    """
    s = _solver(hand, finger)
    p, target, om, centre = _inputs(hand, s, point, omega, q_near)
    raw, costs, distance = _branches(s, target, om, centre)
    if not raw:
        raise _unreachable(s, p, distance, om)
    name, joints = s.finger.name, s.finger.joint_names
    rows = np.array([branch[0] for branch in raw])  # one array for every branch, a row each
    solutions = tuple(FingerSolution._trusted(name, joints, rows[i], r, e, ok) for i, (_, r, e, ok) in enumerate(raw))
    chosen, residual, steps = _checked(hand, s, solutions[_nearest(s, raw, costs, respect_limits)], p, om)
    if respect_limits and not chosen.within_limits:  # polishing moved it past a limit
        raise _outside(s, chosen, "the answer polished on the true model leaves the limits")
    return ClosedFormResult._trusted(p.copy(), om, chosen, solutions, residual, steps)
