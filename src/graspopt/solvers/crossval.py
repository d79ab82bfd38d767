"""Cross-validation of the redundancy-resolution NLP against the closed form (issue 4 §4).

For a paper-structured finger both methods solve the same step: the closed form fixes the
contact point and the distal angle ω (4 equations, 4 joints, up to 4 branches) and picks the
branch nearest the previous configuration; the NLP (:class:`graspopt.solvers.nlp.StepProblem`) fixes
the contact point and β. With ω given by the fixed-β rule
(:func:`graspopt.model.grasp.distal_angle_keeping_beta`) the two constraint sets have the same
solutions, so the NLP's feasible set is the same finite set of branches and its objective
(squared distance to the previous configuration) ranks them as the closed form does. The NLP
is a local solver started at the previous configuration: for a small step it converges to
the branch that continues the previous one, which is the nearest unless two branches nearly
meet (a stretched or folded elbow). Every sample where the two differ is listed with its
inputs, not averaged away.

A random reachable step of one finger:

1. ``q_prev``: the finger's joints uniform within their limits shrunk by ``limit_margin`` of
   each range at both ends (the other joints at the middle of their ranges);
2. its contact c1 (forward kinematics) and a centre of mass m1 in front of the pad:
   ``m1 = c1 + ρ unit(n + 0.5 g)``, ρ uniform in ``com_distance`` [m], g a standard normal
   3-vector (so u = m1 − c1 leaves the finger plane too), n the pad normal; β1 its β;
3. a small displacement of the object about m1: a translation uniform in a ball of radius
   ``step_length`` [m] and a rotation by an angle uniform in [0, ``step_angle``] [rad] about
   a uniform random axis; target ``c2 = m1 + R (c1 − m1) + t``, ``m2 = m1 + t``;
4. ω2 from the fixed-β rule on the reach branch of ``q_prev`` (as the planner does).

A step is *reachable* when some closed-form branch reaches c2 with ω2, limits aside
(otherwise it is redrawn and counted in ``rejected``); joint limits are then part of the
comparison: a method succeeds when it returns a configuration within them.

What remains after the NLP's restarts (:mod:`graspopt.solvers.nlp.program`, "Restarts"), measured by
``studies/crossval.py`` (1000 steps per finger, seeds 0–2, both solvers): where both succeed
they agree to <= 1e-10 rad; the disagreements are all ``closed_form_only`` (2 to 8 of 5000
steps a run): the previous configuration's branch leaves a joint limit within the step (an
elbow almost straight next to its limit, or a contact near the yaw axis), and the closed
form jumps to another branch 0.24–1.44 rad away, which a local method started at the
previous configuration does not reach; the NLP then reports the violated constraint instead.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from types import MappingProxyType

import numpy as np

from .. import checks
from ..contact.materials import SoftContact, resolve_contact
from ..errors import GraspoptError, InvalidInput, OutsideJointLimits, UnreachableTarget
from ..model.grasp import beta, check_hand, distal_angle_keeping_beta, grasp_from_configuration
from ..model.hand import Hand
from ..model.objects import Sphere
from .closed_form import BRANCHES, closed_form
from .nlp import SOLVERS, StepProblem

__all__ = [
    "AGREEMENT_GOAL",
    "CrossValidation",
    "CrossValSample",
    "CrossValSummary",
    "cross_validate",
]

#: Goal on the largest joint difference where both methods succeed [rad] (issue 4 §4).
AGREEMENT_GOAL = 1e-8


@dataclass(frozen=True, eq=False)
class CrossValSample:
    """One random step solved both ways. Joint vectors are the finger's, in joint order.

    Attributes:
        finger: Finger name.
        index: Sample number within the finger (0-based).
        q_prev: Previous finger configuration [rad].
        target: Target contact point c2, world frame [m].
        com: Centre of mass m2 after the step, world frame [m].
        beta: β kept [rad].
        omega: ω2 from the fixed-β rule [rad].
        closed_form_ok: The closed form returned a branch within the limits.
        closed_form_q: Its joint values [rad] (``q_prev`` when it failed).
        closed_form_branch: Index of its branch into :data:`graspopt.solvers.closed_form.BRANCHES`
            (-1 when it failed).
        closed_form_error: Why it failed ("" when it did not).
        closed_form_position_residual: |FK(closed_form_q) − c2| [m] (Pinocchio), 0 on failure.
        closed_form_beta_residual: |β(closed_form_q) − β| [rad] (Pinocchio), 0 on failure.
        nlp_ok: The NLP succeeded (:attr:`graspopt.solvers.nlp.StepResult.success`).
        nlp_q: Its joint values [rad].
        nlp_status: The solver's status.
        nlp_iterations: Solver iterations.
        nlp_time: Solver wall time [s].
        nlp_max_residual: Largest constraint violation at ``nlp_q`` [m or rad].
        nlp_violated: Names of the constraints the NLP's answer violates.
        nlp_starts: Solver starts the NLP used (> 1 after a restart).
        joint_diff: max |nlp_q − closed_form_q| [rad] where both succeed, else None.
    """

    finger: str
    index: int
    q_prev: np.ndarray
    target: np.ndarray
    com: np.ndarray
    beta: float
    omega: float
    closed_form_ok: bool
    closed_form_q: np.ndarray
    closed_form_branch: int
    closed_form_error: str
    closed_form_position_residual: float
    closed_form_beta_residual: float
    nlp_ok: bool
    nlp_q: np.ndarray
    nlp_status: str
    nlp_iterations: int
    nlp_time: float
    nlp_max_residual: float
    nlp_violated: tuple[str, ...]
    nlp_starts: int
    joint_diff: float | None

    @property
    def agrees(self) -> bool:
        """Both fail, or both succeed within :data:`AGREEMENT_GOAL`."""
        return self.kind == "agree"

    @property
    def kind(self) -> str:
        """How the two methods compare on this sample.

        ``"agree"``, ``"closed_form_only"`` (the NLP failed), ``"nlp_only"`` (the closed form
        failed) or ``"different_branch"`` (both succeeded, joints differ beyond
        :data:`AGREEMENT_GOAL`).
        """
        if self.closed_form_ok and not self.nlp_ok:
            return "closed_form_only"
        if self.nlp_ok and not self.closed_form_ok:
            return "nlp_only"
        if self.joint_diff is not None and self.joint_diff > AGREEMENT_GOAL:
            return "different_branch"
        return "agree"

    @property
    def closed_form_move(self) -> float:
        """How far the closed form's branch jumps: max |closed_form_q − q_prev| [rad]."""
        return float(np.max(np.abs(self.closed_form_q - self.q_prev)))


@dataclass(frozen=True)
class CrossValSummary:
    """Aggregate figures over a set of samples (one hand or one finger).

    Attributes:
        hand: Hand label.
        fingers: Fingers included.
        solver: NLP solver.
        n_steps: Number of samples.
        rejected: Unreachable draws that were redrawn.
        success_rate_nlp: Fraction where the NLP succeeded.
        success_rate_closed_form: Fraction where the closed form succeeded.
        n_both: Samples where both succeeded.
        max_joint_diff_rad: Largest joint difference where both succeeded [rad] (0 if none).
        median_joint_diff_rad: Median of those differences [rad] (0 if none).
        max_nlp_residual: Largest constraint violation of a successful NLP [m or rad].
        max_closed_form_position_residual_m: Largest FK error of a closed-form success [m].
        max_closed_form_beta_residual_rad: Largest β error of a closed-form success [rad].
        solve_time_median_ms: Median NLP solve time [ms].
        solve_time_p95_ms: 95th percentile [ms].
        solve_time_max_ms: Largest [ms].
        median_iterations: Median NLP iterations.
        n_disagreements: Samples that do not agree (:attr:`CrossValSample.agrees`).
        n_closed_form_only: Disagreements where only the closed form succeeded.
        n_nlp_only: Disagreements where only the NLP succeeded.
        n_different_branch: Both succeeded on different branches.
        goal_met: ``max_joint_diff_rad <= AGREEMENT_GOAL`` (issue 4 §4: where both succeed).
    """

    hand: str
    fingers: tuple[str, ...]
    solver: str
    n_steps: int
    rejected: int
    success_rate_nlp: float
    success_rate_closed_form: float
    n_both: int
    max_joint_diff_rad: float
    median_joint_diff_rad: float
    max_nlp_residual: float
    max_closed_form_position_residual_m: float
    max_closed_form_beta_residual_rad: float
    solve_time_median_ms: float
    solve_time_p95_ms: float
    solve_time_max_ms: float
    median_iterations: float
    n_disagreements: int
    n_closed_form_only: int
    n_nlp_only: int
    n_different_branch: int
    goal_met: bool

    def as_dict(self) -> dict[str, object]:
        """The summary as plain JSON-ready values."""
        d = asdict(self)
        d["fingers"] = list(self.fingers)
        return d


@dataclass(frozen=True, eq=False)
class CrossValidation:
    """The result of :func:`cross_validate`.

    Attributes:
        summary: Over all fingers.
        per_finger: Finger -> summary of that finger's samples.
        samples: Every sample, finger by finger.
        seed: The seed.
    """

    summary: CrossValSummary
    per_finger: Mapping[str, CrossValSummary]
    samples: tuple[CrossValSample, ...]
    seed: int

    @property
    def disagreements(self) -> tuple[CrossValSample, ...]:
        """The samples that do not agree, with their inputs."""
        return tuple(s for s in self.samples if not s.agrees)


def _summarise(
    label: str, fingers: Sequence[str], solver: str, samples: Sequence[CrossValSample], rejected: int
) -> CrossValSummary:
    n = len(samples)
    diffs = np.array([s.joint_diff for s in samples if s.joint_diff is not None])
    times = np.array([s.nlp_time for s in samples]) * 1e3
    ok_nlp = [s for s in samples if s.nlp_ok]
    ok_cf = [s for s in samples if s.closed_form_ok]
    n_dis = sum(not s.agrees for s in samples)
    max_diff = float(diffs.max()) if diffs.size else 0.0
    return CrossValSummary(
        hand=label,
        fingers=tuple(fingers),
        solver=solver,
        n_steps=n,
        rejected=rejected,
        success_rate_nlp=len(ok_nlp) / n if n else 0.0,
        success_rate_closed_form=len(ok_cf) / n if n else 0.0,
        n_both=int(diffs.size),
        max_joint_diff_rad=max_diff,
        median_joint_diff_rad=float(np.median(diffs)) if diffs.size else 0.0,
        max_nlp_residual=max((s.nlp_max_residual for s in ok_nlp), default=0.0),
        max_closed_form_position_residual_m=max((s.closed_form_position_residual for s in ok_cf), default=0.0),
        max_closed_form_beta_residual_rad=max((s.closed_form_beta_residual for s in ok_cf), default=0.0),
        solve_time_median_ms=float(np.median(times)) if n else 0.0,
        solve_time_p95_ms=float(np.percentile(times, 95)) if n else 0.0,
        solve_time_max_ms=float(times.max()) if n else 0.0,
        median_iterations=float(np.median([s.nlp_iterations for s in samples])) if n else 0.0,
        n_disagreements=n_dis,
        n_closed_form_only=sum(s.kind == "closed_form_only" for s in samples),
        n_nlp_only=sum(s.kind == "nlp_only" for s in samples),
        n_different_branch=sum(s.kind == "different_branch" for s in samples),
        goal_met=max_diff <= AGREEMENT_GOAL,
    )


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v)


def _rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues: rotation by ``angle`` [rad] about the unit ``axis``."""
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    return np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * (k @ k)


def _finger_problem(hand: Hand, finger: str, contact: SoftContact, solver: str, q_ref: np.ndarray) -> StepProblem:
    """A one-finger StepProblem.

    Its grasp (a sphere touching the pad at ``q_ref``) only serves to build it: targets, COM
    and β are given per solve.
    """
    c = hand.contact_points(q_ref)[finger]
    radius = 0.035  # [m]: the paper's 70 mm sphere; irrelevant to the one-finger problem
    obj = Sphere(diameter=2 * radius, com=c + radius * hand.pad_normal(finger, q_ref))
    grasp = grasp_from_configuration(hand, obj, q_ref, [finger])
    return StepProblem(hand, grasp, contact, solver=solver)


def _check_range(name: str, value: object, unit: str, *, positive: bool = True) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in value)  # type: ignore[union-attr]
    except (TypeError, ValueError) as exc:
        raise InvalidInput(f"{name}: expected (low, high) {unit}, got {value!r}") from exc
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo <= hi):
        raise InvalidInput(f"{name}: expected finite 0 < low <= high {unit}, got ({lo!r}, {hi!r})")
    return lo, hi


def cross_validate(
    hand: Hand,
    fingers: Sequence[str] | None = None,
    n: int = 1000,
    seed: int = 0,
    *,
    solver: str = "ipopt",
    contact: SoftContact | None = None,
    limit_margin: float = 0.05,
    com_distance: tuple[float, float] = (0.02, 0.05),
    step_length: float = 0.001,
    step_angle: float = math.radians(1.0),
    label: str | None = None,
) -> CrossValidation:
    """Compare the NLP optimum with the closed-form branch nearest the previous configuration.

    Args:
        hand: The hand.
        fingers: Paper-structured fingers to test (default: every paper-structured finger).
        n: Random reachable steps per finger (>= 1).
        seed: Seed of ``numpy.random.default_rng``; the same seed gives the same samples.
        solver: The NLP solver, ``"ipopt"`` or ``"sqp"``.
        contact: Soft contact for the problem (irrelevant with one finger: no cones);
            default the Dragon Skin 30 of :func:`graspopt.contact.materials.resolve_contact`.
        limit_margin: Fraction of each joint range kept clear at both ends when drawing
            ``q_prev`` (0 <= margin < 0.5).
        com_distance: Range of the COM's distance from the contact [m].
        step_length: Largest translation of a step [m] (default 1 mm, the planner's step).
        step_angle: Largest rotation of a step [rad] (default 1°, the planner's step).
        label: Hand label in the summary (default: the URDF's file stem).

    Returns:
        A :class:`CrossValidation` (summary, per-finger summaries, every sample).

    Raises:
        InvalidInput: Bad counts, ranges or solver.
        UnsupportedFingerStructure: A finger the closed form cannot solve.
    """
    check_hand(hand)
    checks.integer("n", n, 1)
    if solver not in SOLVERS:
        raise InvalidInput(f"solver: expected one of {', '.join(SOLVERS)}, got {solver!r}")
    margin = checks.real("limit_margin", limit_margin)
    if not 0.0 <= margin < 0.5:
        raise InvalidInput(f"limit_margin: expected 0 <= margin < 0.5, got {limit_margin!r}")
    rho = _check_range("com_distance", com_distance, "[m]")
    step_len = checks.non_negative("step_length", step_length, "m")
    step_ang = checks.non_negative("step_angle", step_angle, "rad")
    names = (
        [f.name for f in hand.fingers if hand.is_paper_structured(f)]
        if fingers is None
        else [hand.finger(f).name for f in checks.names("fingers", fingers)]
    )
    if not names:
        raise InvalidInput("fingers: the hand has no paper-structured finger to cross-validate")
    for f in names:
        hand.paper_finger(f)  # raises, naming the joint, for a finger the closed form cannot solve
    contact = resolve_contact("dragon-skin-30") if contact is None else contact
    label = label or (hand.urdf.stem if hand.urdf is not None else "hand")
    rng = np.random.default_rng(seed)
    samples: list[CrossValSample] = []
    per_finger: dict[str, CrossValSummary] = {}
    rejected_total = 0
    for f in names:
        finger = hand.finger(f)
        idx = list(finger.q_indices)
        pf = hand.paper_finger(f)
        lo, hi = hand.lower[idx], hand.upper[idx]
        span = hi - lo
        problem = _finger_problem(hand, f, contact, solver, hand.neutral())
        own: list[CrossValSample] = []
        rejected = 0
        while len(own) < n:
            q1 = hand.neutral()
            q1[idx] = rng.uniform(lo + margin * span, hi - margin * span)
            c1 = hand.contact_points(q1)[f]
            nrm = hand.pad_normal(f, q1)
            m1 = c1 + rng.uniform(*rho) * _unit(nrm + 0.5 * rng.standard_normal(3))
            beta1 = beta(hand, f, q1, m1)
            t = rng.standard_normal(3)
            t *= step_len * rng.uniform() ** (1 / 3) / np.linalg.norm(t)
            rot = _rotation(_unit(rng.standard_normal(3)), rng.uniform(0.0, step_ang))
            c2 = m1 + rot @ (c1 - m1) + t
            m2 = m1 + t
            theta1 = q1[idx[0]]
            front, side = pf.base_rotation @ pf.e_x, pf.base_rotation @ pf.e_y
            e_x_prev = math.cos(theta1) * front + math.sin(theta1) * side
            reach = 1 if float((c2 - pf.base_translation) @ e_x_prev) >= 0.0 else -1
            omega = distal_angle_keeping_beta(hand, f, c2, m2, beta1, reach)
            try:
                closed_form(hand, f, c2, omega, q_near=q1, respect_limits=False)
            except UnreachableTarget:
                rejected += 1
                continue
            own.append(_sample(hand, problem, f, len(own), q1, c2, m2, beta1, omega))
        samples.extend(own)
        rejected_total += rejected
        per_finger[f] = _summarise(f"{label}:{f}", [f], solver, own, rejected)
    return CrossValidation(
        summary=_summarise(label, names, solver, samples, rejected_total),
        per_finger=MappingProxyType(per_finger),
        samples=tuple(samples),
        seed=int(seed),
    )


def _sample(
    hand: Hand,
    problem: StepProblem,
    f: str,
    index: int,
    q1: np.ndarray,
    c2: np.ndarray,
    m2: np.ndarray,
    beta1: float,
    omega: float,
) -> CrossValSample:
    idx = list(hand.finger(f).q_indices)
    cf_ok, cf_q, branch, error = False, q1[idx].copy(), -1, ""
    pos_res = beta_res = 0.0
    try:
        sol = closed_form(hand, f, c2, omega, q_near=q1).solution
        cf_ok, cf_q, branch = True, sol.q.copy(), BRANCHES.index((sol.reach, sol.elbow))
        q_cf = sol.apply(hand, q1)
        pos_res = float(np.linalg.norm(hand.contact_points(q_cf)[f] - c2))
        beta_res = abs(math.remainder(beta(hand, f, q_cf, m2) - beta1, 2 * math.pi))
    except (OutsideJointLimits, UnreachableTarget) as exc:
        error = str(exc)
    problem.reset()  # samples are independent: no multipliers from another sample
    try:
        res = problem.solve({f: c2}, m2, q1, betas={f: beta1}, warm_start=False)
    except GraspoptError as exc:  # pragma: no cover - inputs are valid by construction
        raise InvalidInput(f"cross-validation sample {index} of finger {f!r}: {exc}") from exc
    nlp_q = res.q[idx].copy()
    diff = float(np.max(np.abs(nlp_q - cf_q))) if (cf_ok and res.success) else None
    return CrossValSample(
        finger=f,
        index=index,
        q_prev=q1[idx].copy(),
        target=c2,
        com=m2,
        beta=beta1,
        omega=omega,
        closed_form_ok=cf_ok,
        closed_form_q=cf_q,
        closed_form_branch=branch,
        closed_form_error=error,
        closed_form_position_residual=pos_res,
        closed_form_beta_residual=beta_res,
        nlp_ok=res.success,
        nlp_q=nlp_q,
        nlp_status=res.status,
        nlp_iterations=res.iterations,
        nlp_time=res.solve_time,
        nlp_max_residual=res.max_residual,
        nlp_violated=res.violated,
        nlp_starts=res.starts,
        joint_diff=diff,
    )
