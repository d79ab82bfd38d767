"""Redundancy resolution as a CasADi NLP: one displacement step of the grasped object.

Problem (issue 4 §2; model.md, "Keeping the initial grasp"). For the grasping fingers F of a
:class:`~graspopt.model.grasp.Grasp`, with x the joint values of those fingers (every other joint
of the hand stays at its previous value), solve ::

    min_x   Σ_j w_j (x_j − q_prev,j)²                          [rad²]
    s.t.    c_f(x) = target_f                  f ∈ F           3 per finger   [m]
            β_f(x) = β_f,1                     f ∈ F           1 per finger   [rad]
            line ℓ inside both friction cones  ℓ holding at the initial grasp
            lower ≤ x ≤ upper (joint limits, optionally narrowed by θ1 bounds)

Geometry, all in the world frame W (the lead's definitions, :mod:`graspopt.model.hand` and
:mod:`graspopt.model.grasp`): ``c`` the contact point (the contact frame's origin), ``a`` the last
joint's world axis, ``d`` the unit distal direction last joint → contact, the pad normal
``n = unit(a × d)``, tangents ``t1 = d`` and ``t2 = n × t1``; ``u = com − c`` and
``β = atan2(−n·u, d·u)``.

The parts, each next to its code (data flows down the list):

- :mod:`~graspopt.solvers.nlp.results`: :class:`StepResult` and :class:`ConstraintValue`.
- :mod:`~graspopt.solvers.nlp.expressions`: the per-finger CasADi expressions (contact point, distal
  direction, pad normal) and **the fixed-β constraint**.
- :mod:`~graspopt.solvers.nlp.checks`: the input checks of a solve.
- :mod:`~graspopt.solvers.nlp.builder`: the problem built once (variables, constraints, the report
  function, the fold ratio) and **the solvers** (IPOPT, SQP, their options).
- :mod:`~graspopt.solvers.nlp.numeric`: CasADi functions evaluated on numpy buffers (no DM).
- :mod:`~graspopt.solvers.nlp.newton`: **Newton's method on square steps** (fixed β, four joints
  a finger): IPOPT's optimum to round-off, where it is one.
- :mod:`~graspopt.solvers.nlp.program`: the solve (warm start, **restarts: finding the nearest
  branch**, the result).
- :mod:`~graspopt.solvers.nlp.step`: :class:`StepProblem` and **the friction cones**.
- :mod:`~graspopt.solvers.nlp.forces`: the n-finger equilibrium as force rows (synthesis and
  step); :mod:`~graspopt.solvers.nlp.step_forces`: the step's use of them (three fingers or more).
- :mod:`~graspopt.solvers.nlp.finger`: :class:`FingerProblem`.

**Results.** A failed step is a :class:`StepResult`, not an exception: the solver's status,
the value and violation of every named constraint at the returned point, which ones are
violated, and the best configuration reached. Nothing from CasADi's internals escapes;
``strict=True`` or :meth:`StepResult.raise_for_status` raise
:class:`~graspopt.errors.SolverFailed`. No NaN leaves: a non-finite solver iterate is
reported as a failure and ``q`` is then the previous configuration.

:class:`FingerProblem` is the single-finger variant of the θ1-domain continuation (model.md,
"The θ1 domain"): θ1 of one finger is held at a given value, the contact must stay on the
object's surface, β is fixed, and the configuration nearest the previous one is sought.
"""

from .builder import DEFAULT_TOLERANCE, QP_SOLVERS, ROBUST_QPSOL, SOLVERS
from .finger import FingerProblem
from .program import CONTINUATION_STEPS, RESTART_FOLD, RESTART_MOVE
from .results import ConstraintValue, StepResult
from .step import ConeLine, StepProblem

__all__ = [
    "DEFAULT_TOLERANCE",
    "QP_SOLVERS",
    "CONTINUATION_STEPS",
    "RESTART_FOLD",
    "RESTART_MOVE",
    "ROBUST_QPSOL",
    "SOLVERS",
    "ConeLine",
    "ConstraintValue",
    "FingerProblem",
    "StepProblem",
    "StepResult",
]
