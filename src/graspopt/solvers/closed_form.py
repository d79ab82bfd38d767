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
import weakref
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .. import checks
from ..errors import InvalidInput, OutsideJointLimits, UnreachableTarget
from ..model import workers
from ..model.chain import frame_chain
from ..model.grasp import check_hand
from ..model.hand import Finger, Hand
from ..model.kinematics import tape as kinematic_tape
from . import closed_form_core as core
from .closed_form_core import ACOS_TOLERANCE, MAX_COORDINATE
from .polish import check, polish

__all__ = [
    "ACOS_TOLERANCE",
    "BRANCHES",
    "ClosedFormBatch",
    "ClosedFormResult",
    "FingerSolution",
    "closed_form",
    "closed_form_batch",
]

#: (reach, elbow) of the four branches, in the order of every branch axis.
BRANCHES: tuple[tuple[int, int], ...] = ((1, 1), (1, -1), (-1, 1), (-1, -1))
# ACOS_TOLERANCE (how far eq. (4)'s acos argument may leave [−1, 1] and still count as
# reachable), LIMIT_TOLERANCE (the slack on joint limits [rad]), AXIS_TOLERANCE (the radial
# reach [m] below which θ1 keeps the centre's value) and MAX_COORDINATE (the largest
# |coordinate| of a target [m]: far beyond any hand, and small enough that the squared
# distances of the formulas stay finite) are the core's (graspopt.solvers.closed_form_core).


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
            checked by forward kinematics (the finger's compiled tape,
            :mod:`graspopt.model.kinematics`; Pinocchio's FK for a polished finger), and for a
            finger whose axes are parallel only within
            :data:`~graspopt.model.structure.AXIS_ANGLE_TOLERANCE`, polished by Newton steps
            on the true model (:mod:`graspopt.solvers.polish`).
        branches: Every branch that reaches the target, in :data:`BRANCHES` order (the
            closed form's values, unpolished).
        residual: Distance of the solution's contact point from ``point`` [m], at most
            :data:`~graspopt.solvers.polish.FK_TOLERANCE`: by the finger's compiled FK tape
            (equal to Pinocchio's :func:`~graspopt.solvers.polish.fk_residual` to round-off,
            ``tests/solvers/test_closed_form_core.py``), by Pinocchio for a polished finger.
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


#: Where branch b's q lies in the core's output (a slice per branch).
_BRANCH_Q = tuple(slice(core.BRANCH_Q + 4 * b, core.BRANCH_Q + 4 * b + 4) for b in range(4))


class _Solver:
    """Constants of one finger's closed form, read once from the model.

    ``k`` is the finger's constants array of the compiled core (:func:`core.constants`) and
    ``tape`` its contact frame's kinematics tape on the finger's four joints
    (:func:`core.local_tape`): the arguments of :data:`core.SOLVE`, :data:`core.ONE` and
    :data:`core.MANY`.
    """

    def __init__(self, hand: Hand, finger: Finger) -> None:
        pf = hand.paper_finger(finger)
        self.pf = pf
        self.exact = pf.exact
        self.finger = finger
        self.chain = frame_chain(hand.model, finger.contact_frame_id)
        idx = list(finger.q_indices)
        self.lower = hand.lower[idx]
        self.upper = hand.upper[idx]
        self.k = core.constants(pf, self.lower, self.upper, idx, pf.exact)
        self.tape = core.local_tape(kinematic_tape(self.chain), idx)
        self.middle = self.k[core.MIDDLE : core.MIDDLE + 4]
        # Plain-float copies for the callers' float paths (the planner's step reads them).
        self.limits_f = [(float(self.k[core.LOWER_SLACK + j]), float(self.k[core.UPPER_SLACK + j])) for j in range(4)]
        self.middle_f = self.middle.tolist()
        self.base_f = self.k[core.BASE : core.BASE + 3].tolist()
        self.axes_f = self.k[core.AXES : core.AXES + 9].reshape(3, 3).tolist()
        self.q_idx = idx
        self.nq = hand.nq
        self.q_shape = (hand.nq,)  # q_near's shape
        # The finger's columns of q: a slice when they are consecutive (a view, not a copy).
        i0 = self.q_idx[0]
        self.q_cols = slice(i0, i0 + 4) if self.q_idx == list(range(i0, i0 + 4)) else self.q_idx
        self.lower_f = [lo for lo, _ in self.limits_f]
        self.upper_f = [hi for _, hi in self.limits_f]
        #: Per branch, the fields of its FingerSolution that do not depend on the target.
        self.solution_fields = [
            {"finger": finger.name, "joint_names": finger.joint_names, "q": None, "reach": r, "elbow": e}
            for r, e in BRANCHES
        ]
        #: Per code of core.single_at (ACCEPTED + 2 * branch + within): the chosen branch's
        #: FingerSolution fields but q (None), and where its q lies in the core's output.
        self.accepted = [None] * core.ACCEPTED + [
            ({**self.solution_fields[b], "within_limits": w}, _BRANCH_Q[b]) for b in range(4) for w in (False, True)
        ]
        self.no_rows = np.empty((0, self.nq))  # a batch's q_near when none is given
        self.no_rows.setflags(write=False)

    def centre(self, q: list[float]) -> list[float]:
        """The finger's joint values ``q`` (4 floats [rad]) clipped to its limits: the centre of the branch costs."""
        return list(core.centre_at(self.k, *q))


_SOLVERS: weakref.WeakKeyDictionary[Hand, dict[str, _Solver]] = weakref.WeakKeyDictionary()


#: The solvers by ``(id(hand), finger name)`` with a weak reference to the hand: a plain dict
#: lookup (a WeakKeyDictionary's is ~0.3 µs of a 4 µs call); an entry leaves with its hand.
_BY_ID: dict[tuple[int, str], tuple[weakref.ref, _Solver]] = {}


def _forget(key: tuple[int, str]) -> Callable[[weakref.ref], None]:
    def forget(ref: weakref.ref) -> None:
        global _LAST
        entry = _BY_ID.get(key)
        if entry is not None and entry[0] is ref:
            del _BY_ID[key]
        if _LAST[0] is ref:  # the freed hand's solver goes with it
            _LAST = _NO_LAST

    return forget


#: The last ``(weak reference to the hand, finger name, solver)`` found by name: the single call
#: of a loop over one finger checks it first (a tuple, replaced whole: threads read one whole).
_NO_LAST: tuple[Callable[[], object], object, _Solver | None] = (lambda: None, object(), None)
_LAST = _NO_LAST


def _solver(hand: Hand, finger: str | Finger) -> _Solver:
    global _LAST
    if type(finger) is str:
        hit = _BY_ID.get((id(hand), finger))
        if hit is not None and hit[0]() is hand:
            _LAST = (hit[0], finger, hit[1])
            return hit[1]
    solver = _solver_of(hand, finger)
    if type(finger) is str:
        key = (id(hand), finger)
        ref = weakref.ref(hand, _forget(key))
        _BY_ID[key] = (ref, solver)
        _LAST = (ref, finger, solver)
    return solver


def _solver_of(hand: Hand, finger: str | Finger) -> _Solver:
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
    """``omega`` with every finite angle outside [−π, π] reduced modulo 2π exactly (a copy if any is).

    Returned unchanged when one of them is not finite (the kernel refuses it).
    """
    big = np.abs(omega) > math.pi
    if not big.any():
        return omega
    values = omega[big].tolist()
    if not _finite(values):
        return omega
    out = omega.copy()
    out[big] = [checks.reduce_angle(v) for v in values]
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


#: Threads the batch solver spreads its chunks over: the worker threads of the compiled batch
#: kernels (:data:`graspopt.model.workers.WORKERS`, one per usable CPU). The kernel is compiled
#: scalar code bound by libm's atan2 and sin/cos, and releases the GIL: on the benchmark machine
#: (2 vCPUs) two threads ran a 500 000 target batch in 318-321 ns a target against 469-489 for
#: one (02:45 UTC, load 1.4), and no faster than one when another job held a core.
_WORKERS = workers.WORKERS


def _chunk(
    s: _Solver,
    sl: slice,
    point: np.ndarray,
    omega: np.ndarray,
    q_near: np.ndarray,
    respect_limits: bool,
    out: ClosedFormBatch,
) -> int:
    """Solve the targets ``sl`` of a batch into ``out`` (:data:`core.MANY`); the row of the largest residual, or -1.

    -1: an input of the chunk is not finite or a coordinate exceeds :data:`MAX_COORDINATE`
    (raised by the caller).
    """
    w = _reduced(omega[sl])
    rows = q_near[sl] if q_near.shape[0] > 1 else q_near
    bq = _NO_BRANCHES if out.branch_q is None else out.branch_q[sl]
    bad, worst = core.MANY.get()(
        s.k, s.tape, point[sl], w, rows, respect_limits, out.q[sl], out.branch[sl], out.reachable[sl],
        out.within_limits[sl], out.distance[sl], bq, out.branch_reachable[sl], out.branch_valid[sl], out.residual[sl],
    )  # fmt: skip
    return -1 if bad else sl.start + worst


_NO_BRANCHES = np.empty((0, 4, 4))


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
    """Solve N targets of one finger in compiled chunks on the worker threads (:mod:`graspopt.model.workers`).

    Each target is :func:`closed_form`'s scalar core (:mod:`graspopt.solvers.closed_form_core`):
    row i equals ``closed_form(hand, finger, point[i], omega[i], q_near[i])`` bit for bit, the
    residual included.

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
    # Shapes now; NaN and inf chunk by chunk in the kernel (a serial pass over 10^6 targets
    # would cost a tenth of the solve), raised below before any result is returned.
    p, w = _check_targets(point, omega, finite=False)
    n = len(w)
    rows = None
    if q_near is None:
        qn = s.no_rows
    else:
        qn = _check_q_near(hand, s, q_near, n, finite=False)
        if qn.ndim == 2:
            rows = qn
        else:
            qn = qn[None, :]
    out = ClosedFormBatch(
        finger=s.finger.name,
        joint_names=s.finger.joint_names,
        q=np.empty((n, 4)),
        branch=np.empty(n, dtype=np.intp),
        reachable=np.empty(n, dtype=bool),
        within_limits=np.empty(n, dtype=bool),
        distance=np.empty(n),
        branch_q=np.empty((n, 4, 4)) if branches else None,
        branch_reachable=np.empty((n, 4), dtype=bool),
        branch_valid=np.empty((n, 4), dtype=bool),
        residual=np.empty(n),
    )
    chunks = [slice(a, min(n, a + _CHUNK)) for a in range(0, n, _CHUNK)]

    def work(sl: slice) -> int:
        return _chunk(s, sl, p, w, qn, True if respect_limits else False, out)

    # The kernel releases the GIL (nogil): chunks run in parallel on the cores.
    worst = workers.run(work, chunks, threads=_WORKERS)
    if -1 in worst:
        _check_targets(p, w)
        if rows is not None:
            _check_q_near(hand, s, rows, n)
        raise InvalidInput("point, omega: expected finite values and angles, got others")  # pragma: no cover
    _finish(hand, s, out, p, w, worst)
    return out


def _finish(hand: Hand, s: _Solver, out: ClosedFormBatch, p: np.ndarray, w: np.ndarray, worst: list[int]) -> None:
    """The batch's FK check: polishes a non-exact finger's reachable rows, raises SolverFailed beyond FK_TOLERANCE."""
    residual = out.residual
    if not s.exact:
        full = np.zeros(s.nq)
        for i in np.flatnonzero(out.reachable):
            full[s.q_idx] = out.q[i]
            q, residual[i], _ = polish(hand, s.finger, s.pf, full, p[i], checks.reduce_angle(float(w[i])))
            out.q[i] = q[s.q_idx]
            out.within_limits[i] = bool(np.all(out.q[i] >= s.lower_f) and np.all(out.q[i] <= s.upper_f))
        worst = [int(np.argmax(residual))] if len(residual) else []
    if worst:
        i = max(worst, key=lambda j: (residual[j], -j))  # the first row of the largest, as np.argmax
        check(float(residual[i]), s.finger, p[i], 0)


def _outside(s: _Solver, sol: FingerSolution, why: str) -> OutsideJointLimits:
    """The limit error naming the joint of ``sol`` furthest outside its range."""
    j = int(np.argmax(np.maximum(s.lower - sol.q, sol.q - s.upper)))
    return OutsideJointLimits(
        s.finger.joint_names[j], sol.q[j], s.lower[j], s.upper[j], f"finger {s.finger.name!r}: {why}"
    )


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


def _unreachable(s: _Solver, point: object, distance: float, om: float) -> UnreachableTarget:
    return UnreachableTarget(s.finger.name, point, distance, f"distal angle {om:.6f} rad = {math.degrees(om):.3f} deg")


_NEW = object.__new__


def _branch(s: _Solver, out: np.ndarray, b: int) -> FingerSolution:
    """Branch ``b`` of the core's output ``out`` as a :class:`FingerSolution` (its q a view of ``out``)."""
    sol = _NEW(FingerSolution)
    fields = sol.__dict__  # filled in place: no frozen __init__, no second dict
    fields.update(s.solution_fields[b])  # finger, joint_names, q (None), reach, elbow
    fields["q"] = out[_BRANCH_Q[b]]
    fields["within_limits"] = out.item(core.INSIDE + b) != 0.0
    return sol


def _failure(s: _Solver, status: int, out: np.ndarray, point: object, om: float) -> Exception:
    """The error of a core status other than SOLVED (and INVALID)."""
    if status == core.UNREACHABLE:
        return _unreachable(s, point, float(out[core.DISTANCE]), om)
    nearest = _branch(s, out, int(out[core.BRANCH]))
    why = f"every branch leaves the limits; nearest is reach={nearest.reach:+d} elbow={nearest.elbow:+d}"
    return _outside(s, nearest, why)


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
    out = np.empty(core.OUT)
    c0, c1, c2, c3 = centre
    status = core.SOLVE.get()(s.k, target[0], target[1], target[2], omega, c0, c1, c2, c3, True, out, 0)
    if status != core.SOLVED:
        raise _failure(s, status, out, point, omega)
    b = int(out[core.BRANCH])
    reach, elbow = BRANCHES[b]
    return out[core.Q : core.Q + 4].tolist(), reach, elbow, bool(out[core.WITHIN] != 0.0)


def finger_solver(hand: Hand, finger: str | Finger) -> _Solver:
    """The closed form's constants of one finger (built once per hand and finger, then shared).

    Its ``k`` and ``tape`` are the arguments of the compiled core (``/work/notes`` and
    :mod:`graspopt.solvers.closed_form_core`).

    Raises:
        UnsupportedFingerStructure, FrameNotFound, InvalidInput: as :func:`closed_form`.
    """
    return _solver(hand, finger)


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
    p, target, om, centre = _inputs(hand, s, point, omega, q_near)
    q, reach, elbow, within = nearest_branch(s, p, target, om, centre)
    return FingerSolution._trusted(s.finger.name, s.finger.joint_names, np.array(q), reach, elbow, within)


class _Made:
    """A field of :class:`_Result` made from the core's output on first read, then an instance attribute.

    A non-data descriptor: once the value is in the instance's ``__dict__`` it is read from there.
    """

    __slots__ = ("make", "name")

    def __init__(self, make: Callable[[dict], object]) -> None:
        self.make = make
        self.name = make.__name__.removeprefix("_made_")

    def __get__(self, obj: object, cls: type | None = None) -> object:
        if obj is None:
            return self
        d = obj.__dict__
        value = d[self.name] = self.make(d)  # two threads may both make it: equal values, either is kept
        return value


def _made_branches(d: dict) -> tuple[FingerSolution, ...]:
    out, s, chosen = d["_out"], d["_solver"], d["solution"]
    b = int(out.item(core.BRANCH))
    return tuple(chosen if i == b else _branch(s, out, i) for i in range(4) if out.item(core.REACH + i) != 0.0)


def _made_point(d: dict) -> np.ndarray:
    return d["_out"][core.TARGET : core.TARGET + 3]


def _made_residual(d: dict) -> float:
    return d["_out"].item(core.RESIDUAL)


class _Result(ClosedFormResult):
    """A :class:`ClosedFormResult` whose point, branches and residual are made from the core's output on first read.

    Its solution is made with it (what callers read).
    """

    point = _Made(_made_point)
    branches = _Made(_made_branches)
    residual = _Made(_made_residual)

    def __repr__(self) -> str:
        return ClosedFormResult.__repr__(self).replace(type(self).__qualname__, ClosedFormResult.__qualname__, 1)

    def __reduce__(self) -> tuple:
        """Pickled and copied as the plain :class:`ClosedFormResult` it reads as."""
        fields = (self.point, self.omega, self.solution, self.branches, self.residual, self.newton_steps)
        return ClosedFormResult._trusted, fields


_F8 = np.dtype(np.float64)
_SINGLE = None  # core.SINGLE compiled, once loaded
#: The entry point of core.SINGLE's one compiled signature: the machine code's wrapper, called
#: without numba's typing of the arguments (~0.4 µs of a 4 µs call). Only for arguments whose
#: types closed_form checked to be the signature's: plain ndarrays of numpy's own float64
#: descriptor, 1-D, a Python or numpy float (any other input goes through the dispatcher).
_ENTRY = None


def _compiled() -> Callable[..., int]:
    """:data:`core.SINGLE` compiled (or loaded from the cache) on the first single call."""
    global _SINGLE, _ENTRY
    single = core.SINGLE.get()
    _ENTRY = single.get_overload(single.signatures[0])
    _SINGLE = single
    return single


def _entry() -> Callable[..., int]:
    """:data:`_ENTRY`, loaded with :func:`_compiled` on the first single call."""
    _compiled()
    return _ENTRY


_PI = math.pi
_OUT, _RESIDUAL, _SOLVED, _ACCEPTED = core.OUT, core.RESIDUAL, core.SOLVED, core.ACCEPTED
_NDARRAY, _FLOAT64, _EMPTY, _SHAPE_3 = np.ndarray, np.float64, np.empty, (3,)
_NO_Q = np.empty(0)  # closed_form's q_near when none is given
_NO_Q.setflags(write=False)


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
    last = _LAST
    s = last[2] if last[1] is finger and last[0]() is hand else _solver(hand, finger)
    if (
        type(point) is _NDARRAY
        and point.dtype is _F8  # numpy's own float64 descriptor (any other: the full checks)
        and point.shape == _SHAPE_3
        and (type(omega) is float or type(omega) is _FLOAT64)
        and (q_near is None or (type(q_near) is _NDARRAY and q_near.dtype is _F8 and q_near.shape == s.q_shape))
    ):
        p, om = point, float(omega)
        if not -_PI <= om <= _PI and math.isfinite(om):
            om = checks.reduce_angle(om)
        out = _EMPTY(_OUT)
        # the types are the signature's (checked above): the compiled code's entry point directly
        qn = _NO_Q if q_near is None else q_near
        code = (_ENTRY or _entry())(s.k, s.tape, p, om, qn, True if respect_limits else False, out)
    else:  # the checks of other types and shapes, which raise by name; numba's dispatcher types the arrays
        p, _, om, _ = _inputs(hand, s, point, omega, q_near)
        qn = _NO_Q if q_near is None else checks.array("q_near", q_near, "")
        out = _EMPTY(_OUT)
        code = (_SINGLE or _compiled())(s.k, s.tape, p, om, qn, True if respect_limits else False, out)
    if code >= _ACCEPTED:  # solved, exact finger, FK-checked: the chosen branch's fields by code
        fields, where = s.accepted[code]
        sol = _NEW(FingerSolution)
        d = sol.__dict__
        d.update(fields)
        d["q"] = out[where]
        result = _NEW(_Result)
        d = result.__dict__
        d["omega"] = om
        d["newton_steps"] = 0
        d["_out"] = out
        d["_solver"] = s
        d["solution"] = sol
        return result
    status = code
    if status == _SOLVED:
        if s.exact:  # refused by the FK check
            residual = out.item(_RESIDUAL)
            check(residual, s.finger, p, 0)  # raises SolverFailed
            return _accepted(s, out, om, residual)  # pragma: no cover - check raised
        return _polished(hand, s, out, p, om, respect_limits)
    if status == core.INVALID:
        _inputs(hand, s, point, omega, q_near)  # raises the documented InvalidInput
    raise _failure(s, status, out, p, om)


def _accepted(s: _Solver, out: np.ndarray, om: float, residual: float) -> _Result:
    """The result of an exact finger's answer (the path of an answer the kernel did not accept)."""
    result = _NEW(_Result)
    d = result.__dict__
    d.update(omega=om, residual=residual, newton_steps=0, _out=out, _solver=s)
    d["solution"] = _branch(s, out, int(out.item(core.BRANCH)))
    return result


def _polished(
    hand: Hand, s: _Solver, out: np.ndarray, p: np.ndarray, om: float, respect_limits: bool
) -> ClosedFormResult:
    """The result of a finger that is not exact: the chosen branch polished by Newton steps on the true model."""
    solutions = tuple(_branch(s, out, b) for b in range(4) if out[core.REACH + b] != 0.0)
    full = np.zeros(s.nq)
    full[s.q_cols] = out[core.Q : core.Q + 4]
    full, residual, steps = polish(hand, s.finger, s.pf, full, p, om)
    q = full[s.q_idx]
    inside = all(lo <= v <= hi for v, (lo, hi) in zip(q.tolist(), s.limits_f, strict=True))
    reach, elbow = BRANCHES[int(out[core.BRANCH])]
    chosen = FingerSolution(s.finger.name, s.finger.joint_names, q, reach, elbow, inside)
    check(residual, s.finger, p, steps)
    if respect_limits and not chosen.within_limits:  # polishing moved it past a limit
        raise _outside(s, chosen, "the answer polished on the true model leaves the limits")
    return ClosedFormResult._trusted(p.copy(), om, chosen, solutions, residual, steps)
