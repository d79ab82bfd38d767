"""The in-hand manipulation planner: carry a grasped object along a displacement.

The displacement is split into ``steps`` equal fractions. Each step's contact targets follow
the object rigidly from the *initial* grasp (``c = m1 + R(s)(c1 − m1) + s t``), so errors do
not accumulate; each step is solved from the previous step's configuration, which picks the
branch (closed form) or warm-starts the optimiser (CasADi). Every step is checked by forward
kinematics of its joints: the contacts FK gives, the β error per finger, and the grasp
equilibrium of :func:`graspopt.contact.equilibrium.equilibrium`.

A step that cannot be solved ends the plan: the :class:`Plan` then says which step, why, and
keeps every step solved before it. Nothing raises from inside the planner except bad input.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

from .. import checks
from ..contact.equilibrium import GraspEquilibrium, PairAfterFK, equilibrium
from ..contact.materials import Material, SoftContact, resolve_contact
from ..errors import GraspoptError, InvalidInput
from ..model.grasp import Grasp, check_grasp, hand_of
from ..model.hand import Hand
from ..model.objects import Displacement
from .domain import Theta1Domain, analytic_domain
from .step_kernel import CompiledSteps
from .stepping import PlanSteps

__all__ = [
    "DEFAULT_STEP_ANGLE",
    "DEFAULT_STEP_LENGTH",
    "GROW_AFTER",
    "MAX_FAILED_ATTEMPTS",
    "MAX_PLAN_BYTES",
    "MAX_STEPS",
    "Plan",
    "PlanStep",
    "default_steps",
    "estimated_bytes",
    "plan",
]

#: Largest translation of one default step [m] and largest rotation [rad]: 1 mm and 1°, small
#: against the 70 mm object so that each step is "a small transformation T" (sec. III).
DEFAULT_STEP_LENGTH = 0.001
DEFAULT_STEP_ANGLE = math.radians(1.0)
SOLVERS = ("auto", "closed-form", "casadi")
REDUNDANCY = ("auto", "fixed-beta", "min-beta-change")

#: A step that fails is retried at half its size, at most this many times in a row before the
#: plan ends (adaptive steps): down to 1/16 of the default 1 mm / 1° step. After successes the
#: step doubles back towards its nominal size (:data:`GROW_AFTER`).
MAX_HALVINGS = 4

#: A halved step grows back (doubles, up to the nominal size) after this many successes in a row
#: at its size. Chosen: 2 — growing after every success made a step that holds only at 1/16 fail
#: at 1/8 after each success, one wasted failure per success.
GROW_AFTER = 2

#: Most failed step attempts one plan may spend, halvings included (each attempt is a bounded
#: solve: IPOPT capped at 100 iterations, its restarts and the min-β-change fallback at 50-100
#: each). Without it a motion that succeeds only at 1/16 of the step and fails at every larger
#: size crawls for 16 cycles of fail-and-halve per nominal step (a 5 mm plan on the Allegro ran
#: for more than 10 minutes so). Chosen: 40 — 8 full halving sequences; no plan of
#: studies/any_hand.py that completes spends more than 15 (/work/notes/complete.md). A plan that
#: reaches it ends with ``stopped_because == "work-cap"``.
MAX_FAILED_ATTEMPTS = 40

#: Most steps one plan may have: 100 m of 1 mm steps, or 278 turns of 1° steps — far beyond
#: an in-hand motion (at most ``MAX_TRANSLATION`` = 1 m), and about 90 s of closed-form
#: planning (0.84 ms a step on the prototype, measured on the shared 2-core machine).
MAX_STEPS = 100_000

#: Most memory a plan's steps may take [bytes] (1 GiB), estimated before planning by
#: :func:`estimated_bytes` (a step of the prototype holds 6.3 kB, measured with tracemalloc).
MAX_PLAN_BYTES = 1 << 30


def estimated_bytes(n_steps: int, n_fingers: int, nq: int) -> int:
    """An upper estimate of the memory the steps of a plan hold [bytes].

    Per step: 3 kB of fixed parts, 2 kB per pair of fingers (its 16-line equilibrium), 0.5 kB
    per finger (targets, contacts, β) and 16 B per joint; 6.1 kB for the prototype, whose
    measured steps hold 6.3 kB (tracemalloc, 400 steps).
    """
    pairs = n_fingers * (n_fingers - 1) // 2
    return n_steps * (3000 + 2000 * pairs + 500 * n_fingers + 16 * nq)


def default_steps(displacement: Displacement) -> int:
    """Number of steps so that none moves more than 1 mm or turns more than 1°."""
    n = max(
        float(np.linalg.norm(displacement.translation)) / DEFAULT_STEP_LENGTH,
        displacement.angle / DEFAULT_STEP_ANGLE,
    )
    return max(1, math.ceil(n - 1e-9))


@dataclass(frozen=True, eq=False)
class PlanStep:
    """One solved step of a plan.

    Attributes:
        index: Step number, 1 … steps.
        fraction: Fraction of the displacement reached at this step.
        q: Hand configuration [rad] (Pinocchio order).
        com: Target centre of mass, world frame [m].
        targets: Finger -> target contact point, world frame [m].
        contacts: Finger -> contact point by FK of ``q``, world frame [m].
        beta_error: Finger -> β(q) − β at the initial grasp [rad].
        branch: Finger -> (reach, elbow) of the closed-form branch, or None (CasADi).
        equilibrium: The grasp equilibrium at ``q``.
        theta1_in_domain: Finger -> whether θ1 stays in the analytic sub domain (keeps the
            initial grasp equilibrium), for paper-structured fingers.
        redundancy: The rule that solved the step: ``"fixed-beta"`` (closed form or NLP) or
            ``"min-beta-change"`` (NLP; ``beta_error`` says how far β moved).
    """

    index: int
    fraction: float
    q: np.ndarray
    com: np.ndarray
    targets: Mapping[str, np.ndarray]
    contacts: Mapping[str, np.ndarray]
    beta_error: Mapping[str, float]
    branch: Mapping[str, tuple[int, int] | None]
    equilibrium: GraspEquilibrium
    theta1_in_domain: Mapping[str, bool]
    redundancy: str = "fixed-beta"

    @classmethod
    def _trusted(cls, **fields: object) -> PlanStep:
        """Build from values the planner made (no frozen-dataclass ``__init__``: each field set once)."""
        obj = object.__new__(cls)
        obj.__dict__.update(fields)
        return obj

    def __repr__(self) -> str:
        eq = self.equilibrium
        return (
            f"PlanStep(index={self.index}, fraction={self.fraction:.6g}, holds={eq.holds}, "
            f"margin={math.degrees(float(eq.margin)):.3f} deg, max_contact_error={self.max_contact_error:.3g} m)"
        )

    @property
    def max_contact_error(self) -> float:
        """Largest distance between a target and its FK contact [m]."""
        return max(float(np.linalg.norm(self.targets[f] - self.contacts[f])) for f in self.targets)


@dataclass(frozen=True, eq=False)
class Plan:
    """A manipulation plan.

    Attributes:
        grasp: The initial grasp.
        displacement: The commanded displacement of the object.
        contact: The soft-contact parameters (r, μ) used.
        solver: The solver used per step (``closed-form`` or ``casadi``).
        steps: The solved steps, in order.
        n_steps: The number of steps asked for.
        status: ``"ok"``; ``"failed"`` (a step could not be solved: it is not in ``steps``) or
            ``"equilibrium-lost"`` (the last step in ``steps`` was solved but its grasp is no
            longer in equilibrium; the plan stops there).
        failed_step: The index of the step that could not be solved or lost the
            equilibrium, or None.
        reason: Why (the error's message), or None when the plan is ``"ok"``.
        best_partial: The best configuration found for the failed step, or None.
        domains: Finger -> analytic θ1 domain of the initial grasp.
        seconds: Wall time of the planning [s].
        fraction_reached: Fraction of the displacement the last solved step reached, in [0, 1]
            (1 when ``status == "ok"``).
        redundancy: The redundancy rule asked for (:func:`plan`).
        stopped_because: Why the plan stopped short, one word of
            :data:`graspopt.planning.stops.STOP_CAUSES` (``"impossible-motion"``,
            ``"joint-limit"``, ``"workspace-edge"``, ``"equilibrium-margin"``, ``"beta"``,
            ``"solver"``, ``"equilibrium-lost"``, ``"work-cap"``), or None when ``"ok"``.
        failed_attempts: Step attempts that failed (each then retried at half size), at most
            :data:`MAX_FAILED_ATTEMPTS`.
    """

    grasp: Grasp
    displacement: Displacement
    contact: SoftContact
    solver: str
    steps: tuple[PlanStep, ...]
    n_steps: int
    status: str
    failed_step: int | None
    reason: str | None
    best_partial: np.ndarray | None
    domains: Mapping[str, Theta1Domain]
    seconds: float
    fraction_reached: float = 0.0
    redundancy: str = "auto"
    stopped_because: str | None = None
    failed_attempts: int = 0

    @property
    def ok(self) -> bool:
        """Whether every step was solved."""
        return self.status == "ok"

    @property
    def final_q(self) -> np.ndarray:
        """The configuration of the last solved step (the initial one if none was)."""
        return self.steps[-1].q if self.steps else self.grasp.q

    @property
    def q(self) -> np.ndarray:
        """The trajectory: the initial configuration, then every solved step's [rad].

        Shape ``(len(steps) + 1, nq)``: ``(n_steps + 1, nq)`` for a plan that is ``"ok"`` and never
        halved a step (adaptive steps add the halves).
        """
        return np.vstack([self.grasp.q] + [s.q for s in self.steps])

    @property
    def holds_throughout(self) -> bool:
        """Whether the plan is ``"ok"`` and the grasp equilibrium holds at every step.

        False for a failed plan: the steps after the failure were never checked.
        """
        return self.ok and all(bool(s.equilibrium.holds) for s in self.steps)

    def __repr__(self) -> str:
        margin = (
            f", final margin {math.degrees(float(self.steps[-1].equilibrium.margin)):.3f} deg" if self.steps else ""
        )
        failed = f", failed at step {self.failed_step}" if self.failed_step is not None else ""
        return (
            f"Plan(status={self.status!r}, solver={self.solver!r}, fingers={list(self.grasp.fingers)}, "
            f"steps={len(self.steps)}/{self.n_steps}{failed}{margin}, seconds={self.seconds:.3f})"
        )


#: Largest rotation about the line through two contacts that is still "none" [rad].
UNCONTROLLED_TOLERANCE = 1e-9


def _check_controllable(grasp: Grasp, displacement: Displacement) -> None:
    """Refuse what the grasp cannot impose.

    Fewer than two fingers, or (two fingers) a turn about the line through the contacts, which
    point contacts leave free (no torsional friction in the model): the fingers would not move.
    """
    if len(grasp.fingers) < 2:
        raise InvalidInput(f"grasp: expected at least two grasping fingers, got {list(grasp.fingers)}")
    if len(grasp.fingers) == 2:
        a, b = (grasp.contacts[f] for f in grasp.fingers)
        axis = (b - a) / np.linalg.norm(b - a)
        about = float(displacement.rotation_vector @ axis)
        if abs(about) > UNCONTROLLED_TOLERANCE:
            rest = displacement.rotation_vector - about * axis
            raise InvalidInput(
                f"displacement: {math.degrees(about):.6f} deg of the rotation turn about the line through the "
                f"contacts of {grasp.fingers[0]!r} and {grasp.fingers[1]!r} (axis {np.round(axis, 6).tolist()}), "
                "which two point contacts cannot impose; the nearest achievable rotation vector is "
                f"{np.round(rest, 9).tolist()} rad ({np.round(np.degrees(rest), 6).tolist()} deg)"
            )


def _check_steps(steps: object, displacement: Displacement, n_fingers: int, nq: int) -> int:
    """The number of steps, bounded by :data:`MAX_STEPS` and :data:`MAX_PLAN_BYTES`."""
    # 2.5 steps is not rounded silently; numpy integers are fine, bools are not.
    if steps is None:
        wanted = max(
            float(np.linalg.norm(displacement.translation)) / DEFAULT_STEP_LENGTH,
            displacement.angle / DEFAULT_STEP_ANGLE,
        )
        if wanted > MAX_STEPS:
            raise InvalidInput(
                f"displacement: needs {math.ceil(wanted)} steps of 1 mm / 1 deg, more than MAX_STEPS = {MAX_STEPS}; "
                f"give a smaller displacement (the rotation turns {math.degrees(displacement.angle):.6g} deg)"
            )
        n = default_steps(displacement)
    else:
        n = checks.integer("steps", steps, 1, MAX_STEPS, " (MAX_STEPS)")
    need = estimated_bytes(n, n_fingers, nq)
    if need > MAX_PLAN_BYTES:
        raise InvalidInput(
            f"steps: {n} steps of {n_fingers} fingers would hold about {need / 2**30:.2f} GiB, more than "
            f"MAX_PLAN_BYTES = {MAX_PLAN_BYTES / 2**30:g} GiB; expected at most "
            f"{MAX_PLAN_BYTES // estimated_bytes(1, n_fingers, nq)} steps"
        )
    return n


def _pick_solver(hand: Hand, grasp: Grasp, solver: str) -> str:
    if solver not in SOLVERS:
        raise InvalidInput(f"solver: expected one of {', '.join(SOLVERS)}, got {solver!r}")
    if solver != "auto":
        if solver == "closed-form":
            for f in grasp.fingers:
                hand.paper_finger(f)  # raises, naming the joint, if the closed form cannot
        return solver
    return "closed-form" if all(hand.is_paper_structured(f) for f in grasp.fingers) else "casadi"


#: A min-β-change step the solver did not certify optimal (e.g. IPOPT's iteration cap) is kept when
#: every constraint is met to the problem's tolerance at its point — the contacts on their targets,
#: the joints in their limits, the equilibrium row held — and no joint moved more than this from
#: the previous step [rad]: its objective (β's change) is a preference, not a requirement. Chosen:
#: twice :data:`graspopt.solvers.nlp.RESTART_MOVE`, so that a jump to another branch is never kept.
FEASIBLE_MOVE = 0.16


def _feasible(result, q_prev: np.ndarray) -> bool:  # noqa: ANN001
    """Whether an uncertified min-β-change result is a valid step (:data:`FEASIBLE_MOVE`)."""
    return (
        result.status not in ("casadi_error", "non_finite_iterate", "empty_bounds", "theta1_outside_limits")
        and not result.violated
        and float(np.max(np.abs(result.q - q_prev))) <= FEASIBLE_MOVE
    )


def _stop_cause(hand, grasp, displacement, q, com, reached, outcome):  # noqa: ANN001, ANN202
    """The cause word of a failed plan (:mod:`graspopt.planning.stops`) and a note for its reason.

    A motion some finger provably cannot follow from the last solved configuration, else the
    failed step's own cause.
    """
    from .stops import first_order_gap, impossible_fingers, step_cause

    gaps = first_order_gap(hand, grasp, displacement, q, com, reached)
    bad = impossible_fingers(gaps)
    if bad:
        parts = ", ".join(f"{f!r} ({100 * gaps[f]:.1f} % of its contact's velocity)" for f in bad)
        return "impossible-motion", (
            f"; the motion is impossible for this grasp: the contact of {parts} would have to leave the "
            "surface its joints reach (contact Jacobian of rank < 3)"
        )
    first, fallback = outcome
    cause = step_cause(hand, fallback) if fallback is not None else "solver"
    # the fallback's own cause, unless it merely did not converge: then the first rule's
    return (cause if cause != "solver" else step_cause(hand, first)), ""


def plan(
    hand: Hand,
    grasp: Grasp,
    displacement: Displacement,
    material: str | Material | SoftContact,
    *,
    solver: str = "auto",
    steps: int | None = None,
    wrench: str | object | None = None,
    redundancy: str = "auto",
    min_margin: float = 0.0,
    adaptive: bool = True,
) -> Plan:
    """Plan the joint motion that carries the grasped object along ``displacement``.

    Args:
        hand: The hand.
        grasp: The initial grasp (:func:`graspopt.planning.start.initial_grasp`).
        displacement: The object's displacement, in its frame O (world-parallel axes, about
            the centre of mass).
        material: Fingertip material (name or :class:`Material`) or resolved contact.
        solver: ``"closed-form"`` (paper-structured fingers), ``"casadi"`` (any finger) or
            ``"auto"`` (closed form when every grasping finger allows it).
        steps: Number of equal steps (default :func:`default_steps`), at most
            :data:`MAX_STEPS`, and few enough that the plan fits :data:`MAX_PLAN_BYTES`.
        wrench: The load every step's equilibrium is checked against: None (the paper's
            squeeze), ``"gravity"`` (the object's weight at the step's centre of mass) or a
            ``(6,)`` wrench [N, N m] (:func:`graspopt.contact.equilibrium.equilibrium`).
            A step that fails is retried at half its size, up to :data:`MAX_HALVINGS` times in a
            row (adaptive steps); after :data:`GROW_AFTER` successes in a row the step size doubles
            back towards the nominal one.
        redundancy: ``"fixed-beta"`` (the paper's rule: β kept exactly), ``"min-beta-change"``
            (the CasADi step keeps β as close as the finger allows;
            :mod:`graspopt.solvers.nlp.step`) or ``"auto"`` (default): fixed β when every
            grasping finger has four joints or more, with min-beta-change as the fallback of a
            step whose fixed-β solution fails (a joint limit, the workspace's edge);
            min-beta-change from the start when a finger has fewer than four joints. Each step
            says which rule solved it and its β deviation (``PlanStep.beta_error``).
        min_margin: Least equilibrium margin the CasADi step keeps [rad] (the paper's "some
            line holds" with that margin; :mod:`graspopt.solvers.nlp.step`).
        adaptive: Retry a failed step at half size (default). ``False``: the first failure
            ends the plan (fixed steps).

    Returns:
        A :class:`Plan`; a step that cannot be solved ends it with ``status == "failed"``, a
        step whose grasp is no longer in equilibrium with ``status == "equilibrium-lost"``.

    Raises:
        InvalidInput: a bad solver name, step count or displacement; a ``hand`` that is not a
            Hand; a ``grasp`` made on another hand (:func:`graspopt.model.grasp.check_grasp`).
        UnknownMaterial: an unknown material name.
        UnsupportedFingerStructure: ``solver="closed-form"`` for a finger it cannot solve.
    """
    t0 = time.perf_counter()
    hand = hand_of(hand, grasp)  # a synthesised grasp may carry contacts placed on the tip spheres
    check_grasp(hand, grasp)
    contact = resolve_contact(material)
    chosen = _pick_solver(hand, grasp, solver)
    if not isinstance(displacement, Displacement):
        raise InvalidInput(f"displacement: expected a graspopt.Displacement, got {type(displacement).__name__}")
    n = _check_steps(steps, displacement, len(grasp.fingers), hand.nq)
    _check_controllable(grasp, displacement)
    domains = {f: analytic_domain(hand, grasp, contact, f) for f in grasp.fingers if hand.is_paper_structured(f)}
    if redundancy not in REDUNDANCY:
        raise InvalidInput(f"redundancy: expected one of {', '.join(REDUNDANCY)}, got {redundancy!r}")
    problems: dict[str, object] = {}

    def problem(rule: str):  # noqa: ANN202 - the optimiser, built once per plan and rule
        if rule not in problems:
            from ..solvers.nlp import cache  # built once per hand, grasp, contact and rule

            # min-beta-change without restarts: β in the objective picks the branch, and a failing
            # solve costs a sixth (6 starts to 1; studies/any_hand.py completes the same motions)
            options = {"redundancy": rule, "min_margin": float(min_margin)}
            if len(grasp.fingers) >= 3:  # the n-finger force rows carry the plan's load (step_forces.py)
                from ..solvers.nlp.step_forces import wrench_key

                options["wrench"] = wrench_key(wrench)
            if rule != "fixed-beta":
                options["restart"] = False
            problems[rule] = cache.borrow(hand, grasp, contact, **options)
        return problems[rule]

    short = [f for f in grasp.fingers if len(hand.finger(f).joint_names) < 4]
    first = "min-beta-change" if redundancy == "min-beta-change" or (redundancy == "auto" and short) else "fixed-beta"
    fallback = redundancy == "auto" and first == "fixed-beta"

    outcome: list[object] = [None, None]  # the last failed attempt's outcomes: first rule, fallback
    # n >= 3 fingers: the force rows' corners, from equilibrium()'s certificate at the last accepted step
    corners: list[object] = [None]

    def solve_step(targets, com, q):  # noqa: ANN001, ANN202 - (q, branches, frames or None, rule) or (None, why, None, best q)
        why, best = "", None
        if chosen == "closed-form" and first == "fixed-beta":
            try:  # every exact finger FK-checked by the step's one pass, the others by closed_form
                q_new, branches, unchecked = kit.closed_form(targets, com, q)
                frames = kit.frames(q_new)
                kit.checked(frames, targets, unchecked)
                return q_new, branches, frames, "fixed-beta"
            except GraspoptError as exc:
                why, outcome[:] = str(exc), [exc, None]
        else:
            result = problem(first).solve(targets, com, q, corners=corners[0])
            if result.success or (first == "min-beta-change" and _feasible(result, q)):
                return result.q, dict.fromkeys(grasp.fingers), None, first
            why, best, outcome[:] = result.message, result.q, [result, None]
        if fallback:  # fixed β met a limit (or the workspace's edge): keep β as close as the finger allows
            result = problem("min-beta-change").solve(targets, com, q, corners=corners[0])
            if result.success or _feasible(result, q):
                return result.q, dict.fromkeys(grasp.fingers), None, "min-beta-change"
            why, outcome[1] = f"{why}; with min-beta-change: {result.message}", result
        return None, why, None, best

    def recorded(k, s, q, com, targets, branches, frames, rule):  # noqa: ANN001, ANN202 - the reference record
        if frames is None:
            frames = kit.frames(q)
        # one FK pass at q (this thread's, in frames): contacts, β and the equilibrium from the same frames
        if pair is not None:
            eq = pair(frames)
        else:
            placed = grasp.obj._moved_trusted(com)  # noqa: SLF001 - the plan's checked object, at its step's com
            eq = equilibrium(hand, q, contact, fingers=grasp.fingers, wrench=wrench, obj=placed)
        contacts, beta_error, in_domain = kit.measures(frames, com, q)
        return PlanStep._trusted(
            index=k,
            fraction=s,
            q=q,
            com=com,
            targets=MappingProxyType(targets),
            contacts=MappingProxyType(contacts),
            beta_error=MappingProxyType(beta_error),
            branch=MappingProxyType(branches),
            equilibrium=eq,
            theta1_in_domain=MappingProxyType(in_domain),
            redundancy=rule,
        )

    pair = PairAfterFK(hand, contact, grasp.fingers) if wrench is None and len(grasp.fingers) == 2 else None
    kit = PlanSteps(hand, grasp, displacement, domains, chosen == "closed-form")
    # two fingers, no load: each step one compiled call (its failures rerun below by the reference path)
    solve = chosen == "closed-form" and first == "fixed-beta"
    fast = CompiledSteps(kit, contact, PlanStep, solve) if CompiledSteps.applies(kit, wrench, solve) else None
    q = grasp.q.copy()
    solved: list[PlanStep] = []
    failed, reason, partial, lost = None, None, None, False
    nominal = 1.0 / n
    size, reached, halvings, attempts, streak, cause = nominal, 0.0, 0, 0, 0, None
    while reached < 1.0:
        s = min(1.0, reached + size)
        if 1.0 - s < 1e-12:
            s = 1.0
        k = len(solved) + 1
        # the compiled step, or None: the reference path below (which also raises its errors)
        step = fast.step(k, s, q) if fast is not None and solve else None
        if step is None:
            com, targets = kit.at(s)
            q_new, branches, frames, rule = solve_step(targets, com, q)
            if q_new is None:
                attempts, streak = attempts + 1, 0
                capped = attempts >= MAX_FAILED_ATTEMPTS
                if adaptive and halvings < MAX_HALVINGS and not capped:
                    size, halvings = 0.5 * size, halvings + 1
                    continue
                failed, partial, reason = k, rule, branches
                com_at = grasp.com + displacement.fraction(reached).translation
                cause, note = _stop_cause(hand, grasp, displacement, q, com_at, reached, outcome)
                reason += note
                if capped and adaptive:
                    cause = "work-cap"
                    reason += (
                        f" (the plan spent its MAX_FAILED_ATTEMPTS = {MAX_FAILED_ATTEMPTS} failed step attempts; "
                        f"it stopped at {100 * reached:.2f} % of the motion)"
                    )
                elif adaptive:
                    reason += (
                        f" (the step from {100 * reached:.2f} % of the motion failed at every size down to "
                        f"1/{2**MAX_HALVINGS} of the nominal step)"
                    )
                break
            step = fast.record(k, s, q_new, com, targets, rule) if fast is not None and frames is None else None
            if step is None:
                step = recorded(k, s, q_new, com, targets, branches, frames, rule)
        halvings, streak = 0, streak + 1
        if streak >= GROW_AFTER:  # grow back only after GROW_AFTER successes in a row at this size
            size, streak = min(nominal, 2.0 * size), 0
        solved.append(step)
        q = step.q
        reached = s
        verdict = step.__dict__.get("_eq")  # a compiled step's (margin, holds, best line): its record is lazy
        if verdict is None:
            eq = step.equilibrium
            if eq.wrench is not None and len(grasp.fingers) >= 3:
                corners[0] = eq.wrench.corners
            margin, holds, loaded = float(eq.margin), bool(eq.holds), eq.wrench is not None
        else:
            margin, holds, loaded = verdict[0], verdict[1], False
        if not holds:
            # The object would drop here: later steps would plan a motion nobody can execute.
            failed, lost, cause = k, True, "equilibrium-lost"
            why = "no forces in the cones hold the load" if loaded else "no line lies in both friction cones"
            reason = f"equilibrium lost at step {k}: {why} (margin {math.degrees(margin):.3f} deg)"
            break
    if problems:
        from ..solvers.nlp import cache

        for nlp in problems.values():
            cache.give_back(nlp)
    return Plan(
        grasp=grasp,
        displacement=displacement,
        contact=contact,
        solver=chosen,
        steps=tuple(solved),
        n_steps=n,
        status="ok" if failed is None else ("equilibrium-lost" if lost else "failed"),
        failed_step=failed,
        reason=reason,
        best_partial=partial,
        domains=MappingProxyType(domains),
        seconds=time.perf_counter() - t0,
        fraction_reached=solved[-1].fraction if solved else 0.0,
        redundancy=redundancy,
        stopped_because=cause,
        failed_attempts=attempts,
    )
