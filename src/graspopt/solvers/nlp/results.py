"""The outcome of one solve: :class:`StepResult`, its :class:`ConstraintValue` rows.

A failed step is a result too (see :mod:`graspopt.solvers.nlp`, "Results"); the constraint table
names every row in report order.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from types import MappingProxyType

import numpy as np

from ...errors import SolverFailed

#: A bound-type row added per call: (name, "equality" | "inequality", variable index).
_Extra = tuple[str, str, int]


@dataclass(frozen=True)
class ConstraintValue:
    """One named constraint evaluated at a solver's returned point.

    Attributes:
        name: ``"position[A]"``, ``"beta[A]"``, ``"cone[A-B:5]@A"``, ``"limit[A_joint2]"``,
            ``"theta1[A]"``, ``"surface[A]"``, ``"face[A]"``.
        kind: ``"equality"`` (value should be 0) or ``"inequality"`` (value should be >= 0).
        value: Equality: the residual (position: distance to the target [m]; β: β − β1
            wrapped to (−π, π] [rad]; surface: signed distance to the surface [m]; θ1: θ1 −
            its set value [rad]). Inequality: the slack (cone: λ minus the line's angle to the
            pad normal [rad]; limit / θ1 bound: distance inside the nearer bound [rad]; face:
            distance inside the face's nearest edge [m]).
        violation: ``|value|`` for an equality, ``max(0, −value)`` for an inequality.
        unit: ``"m"`` or ``"rad"``.
    """

    name: str
    kind: str
    value: float
    violation: float
    unit: str


@dataclass(frozen=True)
class _Table:
    """Names, kinds and units of a problem's constraints, in report order (shared, static)."""

    names: tuple[str, ...]
    equality: np.ndarray  # bool per row
    units: tuple[str, ...]

    def extended(self, extra: Sequence[tuple[str, str, int]]) -> _Table:
        if not extra:
            return self
        return _Table(
            self.names + tuple(e[0] for e in extra),
            np.concatenate([self.equality, [e[1] == "equality" for e in extra]]),
            self.units + ("rad",) * len(extra),
        )


@dataclass(frozen=True, eq=False)
class StepResult:
    """The outcome of one solve. A failure is a result too.

    Attributes:
        success: The solver converged and no constraint is violated beyond ``tolerance``.
        status: The solver's return status (e.g. ``"Solve_Succeeded"``,
            ``"Infeasible_Problem_Detected"``), or one of graspopt's:
            ``"newton_converged"`` (a square IPOPT step taken by Newton's method,
            :mod:`graspopt.solvers.nlp.newton`), ``"converged_but_infeasible"`` (the solver
            reported success, a constraint is violated beyond ``tolerance``),
            ``"casadi_error"`` (CasADi raised; the message says what), ``"non_finite_iterate"``,
            ``"empty_bounds"`` (θ1 bounds that miss the joint limits),
            ``"theta1_outside_limits"`` (:class:`FingerProblem`),
            ``"evaluated"`` (:meth:`StepProblem.evaluate`, no solve).
        message: One line saying what happened, naming the violated constraints.
        q: The whole hand's configuration [rad] (Pinocchio order): the optimum on success,
            otherwise the solver's last iterate — the best point it reached, *not* a solution
            — or the previous configuration when the solver produced no finite iterate or its
            iterate diverged out of the bounds.
        iterations: Solver iterations (Newton iterations for ``"newton_converged"``).
        solve_time: Wall time of the solver call alone [s] (no input checks, no report).
        objective: Weighted squared distance to the previous configuration [rad²].
        constraint_names: Name of every constraint, in the order of the arrays below.
        constraint_values: Signed value of each (see :class:`ConstraintValue`) [m or rad];
            −inf for one that cannot be evaluated at ``q`` (never NaN).
        constraint_violations: Violation of each (>= 0) [m or rad].
        violated: Names of the constraints violated beyond ``tolerance``.
        solver: The selected solver, ``"ipopt"`` or ``"sqp"`` (a restart's answer may come
            from the robust SQP instance, :data:`ROBUST_QPSOL`).
        tolerance: The violation threshold used [m or rad].
        starts: Solver calls: 1, more when the answer was re-sought from more starts
            (:mod:`graspopt.solvers.nlp.program`); ``iterations`` and ``solve_time`` count them all.
        fold_measure: How far ``q`` is from a fold of the equality constraints, where two
            solution branches meet: the smallest over fingers of ``|det J| / Π |J_i|`` of
            the finger's equality Jacobian J (rows as the solver scales them; the Hadamard
            ratio ``sqrt(det(J Jᵀ)) / Π |J_i|`` when J is not square), 1 for orthogonal rows,
            0 on the fold.
        crossed_fold: Some finger's ``det J`` has the opposite sign at ``q`` and at the
            previous configuration: ``q`` is on another branch than the previous one, across
            a fold.
        aux: The auxiliary variables at ``q`` — the force rows' generator weights and margin
            (:mod:`graspopt.solvers.nlp.forces`, a step of three fingers or more) — or None.
    """

    success: bool
    status: str
    message: str
    q: np.ndarray
    iterations: int
    solve_time: float
    objective: float
    constraint_names: tuple[str, ...]
    constraint_values: np.ndarray
    constraint_violations: np.ndarray
    violated: tuple[str, ...]
    solver: str
    tolerance: float
    starts: int
    fold_measure: float
    crossed_fold: bool
    _table: _Table = field(repr=False)
    aux: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        for a in (self.q, self.constraint_values, self.constraint_violations):
            a.setflags(write=False)
        if self.aux is not None:
            self.aux.setflags(write=False)

    @cached_property
    def constraints(self) -> tuple[ConstraintValue, ...]:
        """Every constraint as a :class:`ConstraintValue`, evaluated at ``q``."""
        t = self._table
        return tuple(
            ConstraintValue(n, "equality" if e else "inequality", float(v), float(w), u)
            for n, e, u, v, w in zip(
                t.names, t.equality, t.units, self.constraint_values, self.constraint_violations, strict=True
            )
        )

    @property
    def residuals(self) -> Mapping[str, float]:
        """Constraint name -> violation (>= 0) at ``q`` [m or rad]."""
        return MappingProxyType(dict(zip(self.constraint_names, self.constraint_violations.tolist(), strict=True)))

    @property
    def values(self) -> Mapping[str, float]:
        """Constraint name -> signed value (residual or slack) at ``q`` [m or rad]."""
        return MappingProxyType(dict(zip(self.constraint_names, self.constraint_values.tolist(), strict=True)))

    @property
    def max_residual(self) -> float:
        """Largest violation over all constraints [m or rad] (0 when there is none)."""
        return float(self.constraint_violations.max(initial=0.0))

    def raise_for_status(self) -> StepResult:
        """Raise unless the solve succeeded; return ``self`` otherwise (for chaining).

        Raises:
            SolverFailed: With the status, the violated constraints and this result.
        """
        if not self.success:
            raise SolverFailed(self.status, self.violated, self)
        return self
