"""The θ1 domain by continuation (model.md, "The θ1 domain"; problem 2 without the shortcut).

Turn θ1 of one finger away from its value at the initial grasp in steps of ``step``; at each
step the CasADi problem :class:`graspopt.solvers.nlp.FingerProblem` re-solves that finger's other
joints, warm-started from the last step, so that its contact stays on the object's surface
with β fixed (the fingertip slides over the object, as the experiment's cylindrical pad
does); the 16 lines are re-tested with the new contact point and pad normal against the
other (unmoved) finger. The first failing step is bisected to ``tolerance``.

Two predicates give the two semantics of :class:`graspopt.planning.domain.Theta1Domain`:

- ``main``: some line still lies in both friction cones (some equilibrium remains);
- ``sub``: every line that held at the initial grasp still does (the initial grasp
  equilibrium is kept).

A step the optimiser cannot solve (the contact cannot stay on the object with β fixed, or a
joint limit) also ends the domain there; :class:`ContinuationDomain` says which it was.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from .. import checks
from ..contact.cones import pair_equilibrium
from ..contact.fingertips import contact_frames
from ..contact.materials import Material, SoftContact, resolve_contact
from ..errors import InvalidInput
from ..model.grasp import Grasp, check_grasp, grasping_finger
from ..model.hand import Hand
from .domain import Theta1Domain

__all__ = ["ContinuationDomain", "continuation_boundary", "continuation_domain"]

#: The re-solve strategies of :func:`continuation_domain`.
SOLVERS = ("auto", "sqp", "ipopt")
#: Default θ1 step [rad] (1°) and bisection tolerance [rad] (0.01°, the issue's resolution).
DEFAULT_STEP = math.radians(1.0)
DEFAULT_TOLERANCE = math.radians(0.01)


@dataclass(frozen=True)
class Boundary:
    """One end of a continuation domain.

    Attributes:
        angle: θ1 change at the boundary [rad] (the last angle where the predicate held).
        reason: ``"equilibrium"`` (the lines left the cones), ``"solver"`` (the finger could
            not follow the object: the message is in ``detail``) or ``"limit"`` (the sweep
            reached ``max_angle`` or θ1's joint limit; ``detail`` says which).
        detail: The solver's message, or "".
        solves: Optimiser calls spent on this boundary.
    """

    angle: float
    reason: str
    detail: str
    solves: int


@dataclass(frozen=True)
class ContinuationDomain:
    """The θ1 domain of a finger by continuation, with how each end was found.

    Attributes:
        domain: The :class:`Theta1Domain` (method ``"continuation"``).
        main_ends: (lower, upper) :class:`Boundary` of the main domain.
        sub_ends: (lower, upper) :class:`Boundary` of the sub domain (None if not swept).
    """

    domain: Theta1Domain
    main_ends: tuple[Boundary, Boundary]
    sub_ends: tuple[Boundary, Boundary] | None

    @property
    def main(self) -> tuple[float, float] | None:
        """The main domain [rad]."""
        return self.domain.main

    @property
    def sub(self) -> tuple[float, float] | None:
        """The sub domain [rad]."""
        return self.domain.sub


class _Tracker:
    """Re-solves one finger at a θ1 and tests the lines; remembers the last good point."""

    def __init__(self, hand: Hand, grasp: Grasp, contact: SoftContact, finger: str, other: str, solver: str) -> None:
        from ..solvers.nlp import FingerProblem  # the optimiser; built once for the whole sweep

        if solver not in SOLVERS:
            raise InvalidInput(f"solver: expected one of {', '.join(SOLVERS)}, got {solver!r}")
        self.hand, self.grasp, self.contact = hand, grasp, contact
        self.finger, self.other = finger, other
        # "auto": SQP (fast, warm-started) first, IPOPT (robust near folds) when SQP fails.
        first = "sqp" if solver == "auto" else solver
        self.problem = FingerProblem(hand, grasp, finger, solver=first)
        self.fallback = FingerProblem(hand, grasp, finger, solver="ipopt") if solver == "auto" else None
        self.index = hand.finger(finger).q_indices[0]
        self.theta0 = float(grasp.q[self.index])
        # How far θ1 may turn each way before its joint limit [rad] (>= 0: the grasp is checked).
        self.room = {-1: self.theta0 - float(hand.lower[self.index]), 1: float(hand.upper[self.index]) - self.theta0}
        frames = contact_frames(hand, grasp.q, (finger, other))
        self.frame_other = frames[other]
        start = pair_equilibrium(frames[finger], frames[other], contact.friction_coefficient, contact.clearance_radius)
        self.initially = np.asarray(start.holding)
        self.solves = 0

    def evaluate(self, delta: float, q_from: np.ndarray) -> tuple[bool, np.ndarray | None, np.ndarray | None, str]:
        """Solve at θ1 = θ1_0 + delta from ``q_from``: (solved, q, holding lines, message)."""
        self.solves += 1
        result = self.problem.solve(self.theta0 + delta, q_from)
        if not result.success and self.fallback is not None:
            self.solves += 1
            result = self.fallback.solve(self.theta0 + delta, q_from)
        if not result.success:
            return False, None, None, result.message
        frame = contact_frames(self.hand, result.q, (self.finger,))[self.finger]
        eq = pair_equilibrium(frame, self.frame_other, self.contact.friction_coefficient, self.contact.clearance_radius)
        return True, result.q, np.asarray(eq.holding), ""


def _sweep_parameters(step: object, tolerance: object, max_angle: object) -> tuple[float, float, float]:
    """``step``, ``tolerance`` > 0 and ``max_angle`` in (0, π] [rad], finite (NaN refused)."""
    values = (
        checks.positive("step", step, "rad"),
        checks.positive("tolerance", tolerance, "rad"),
        checks.positive("max_angle", max_angle, "rad"),
    )
    if values[2] > math.pi:
        raise InvalidInput(f"max_angle: expected a value in (0, π] [rad], got {values[2]!r}")
    return values


def continuation_boundary(
    tracker: _Tracker,
    direction: int,
    predicate: Callable[[np.ndarray], bool],
    *,
    step: float = DEFAULT_STEP,
    tolerance: float = DEFAULT_TOLERANCE,
    max_angle: float = math.radians(89.0),
) -> Boundary:
    """Walk θ1 in ``direction`` (±1) until ``predicate(holding lines)`` fails; bisect the end."""
    step, tolerance, max_angle = _sweep_parameters(step, tolerance, max_angle)
    room = max(tracker.room[direction], 0.0)
    if room < max_angle:  # θ1's joint limit comes first: the sweep ends on it ("limit")
        max_angle = room
    start_solves = tracker.solves
    good, q_good = 0.0, tracker.grasp.q.copy()
    bad, reason, detail = None, "limit", ""
    while abs(good) < max_angle:
        trial = direction * min(abs(good) + step, max_angle)
        ok, q, holding, msg = tracker.evaluate(trial, q_good)
        if ok and predicate(holding):
            good, q_good = trial, q
            continue
        bad = trial
        reason, detail = ("equilibrium", "") if ok else ("solver", msg)
        break
    if bad is None:
        detail = "theta1's joint limit" if max_angle == room else "max_angle"
        return Boundary(good, "limit", detail, tracker.solves - start_solves)
    while abs(bad - good) > tolerance:
        mid = 0.5 * (good + bad)
        ok, q, holding, msg = tracker.evaluate(mid, q_good)
        if ok and predicate(holding):
            good, q_good = mid, q
        else:
            bad = mid
            reason, detail = ("equilibrium", "") if ok else ("solver", msg)
    return Boundary(good, reason, detail, tracker.solves - start_solves)


def continuation_domain(
    hand: Hand,
    grasp: Grasp,
    material: str | Material | SoftContact,
    finger: str,
    *,
    other: str | None = None,
    step: float = DEFAULT_STEP,
    tolerance: float = DEFAULT_TOLERANCE,
    max_angle: float = math.radians(89.0),
    solver: str = "auto",
    include_sub: bool = True,
    progress: Callable[[], None] | None = None,
) -> ContinuationDomain:
    """The θ1 domain of ``finger`` by continuation (module docstring).

    Args:
        hand: The hand.
        grasp: The initial grasp.
        material: Fingertip material or resolved contact.
        finger: The finger whose θ1 turns.
        other: The finger it grasps against (default: the other grasping finger).
        step: θ1 step of the sweep [rad] (> 0).
        tolerance: Bisection tolerance on the boundary [rad] (> 0).
        max_angle: Largest |θ1 change| swept [rad], in (0, π].
        solver: ``"auto"`` (SQP, and IPOPT where SQP fails: the speed of the one and the
            robustness of the other near the fold where the finger plane leaves the object),
            ``"sqp"`` or ``"ipopt"`` for the re-solves.
        include_sub: Also sweep the sub domain (``False``: main only, sub left None).
        progress: Called once per boundary found (for a progress bar).

    Returns:
        A :class:`ContinuationDomain` (angles relative to θ1 at the initial grasp).

    Raises:
        InvalidInput: NaN, negative or zero ``step`` / ``tolerance`` / ``max_angle``; a grasp
            of another hand; a finger that is not grasping.
    """
    check_grasp(hand, grasp)
    _sweep_parameters(step, tolerance, max_angle)
    contact = resolve_contact(material)
    name = grasping_finger(hand, grasp, finger)
    partner = (
        next((f for f in grasp.fingers if f != name), None) if other is None else grasping_finger(hand, grasp, other)
    )
    if partner is None:
        raise InvalidInput(f"finger {name!r}: the θ1 domain needs a second grasping finger, got {grasp.fingers}")
    tracker = _Tracker(hand, grasp, contact, name, partner, solver)

    def some(holding: np.ndarray) -> bool:
        return bool(holding.any())

    def every(holding: np.ndarray) -> bool:
        return bool(np.all(holding[tracker.initially]))

    ends = {}
    sweeps = (("main", some), ("sub", every)) if include_sub else (("main", some),)
    for label, predicate in sweeps:
        pair = []
        for direction in (-1, 1):
            pair.append(
                continuation_boundary(
                    tracker, direction, predicate, step=step, tolerance=tolerance, max_angle=max_angle
                )
            )
            if progress is not None:
                progress()
        ends[label] = (pair[0], pair[1])
    domain = Theta1Domain(
        finger=name,
        method="continuation",
        sub=(ends["sub"][0].angle, ends["sub"][1].angle) if include_sub else None,
        main=(ends["main"][0].angle, ends["main"][1].angle),
        gammas=(),
        friction_angle=contact.friction_angle,
    )
    return ContinuationDomain(domain, ends["main"], ends.get("sub"))
