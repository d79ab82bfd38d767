"""Redundancy resolution as a CasADi NLP: one displacement step of the grasped object.

Problem (issue 4 §2; model.md, "Keeping the initial grasp"). For the grasping fingers F of a
:class:`~graspopt.grasp.Grasp`, with x the joint values of those fingers (every other joint
of the hand stays at its previous value), solve ::

    min_x   Σ_j w_j (x_j − q_prev,j)²                          [rad²]
    s.t.    c_f(x) = target_f                  f ∈ F           3 per finger   [m]
            β_f(x) = β_f,1                     f ∈ F           1 per finger   [rad]
            line ℓ inside both friction cones  ℓ holding at the initial grasp
            lower ≤ x ≤ upper (joint limits, optionally narrowed by θ1 bounds)

Geometry, all in the world frame W (the lead's definitions, :mod:`graspopt.hand` and
:mod:`graspopt.grasp`): ``c`` the contact point (the contact frame's origin), ``a`` the last
joint's world axis, ``d`` the unit distal direction last joint → contact, the pad normal
``n = unit(a × d)``, tangents ``t1 = d`` and ``t2 = n × t1``; ``u = com − c`` and
``β = atan2(−n·u, d·u)``.

**The fixed-β constraint** is written as ::

    atan2( sin β1 (d·u) + cos β1 (n·u) ,  cos β1 (d·u) − sin β1 (n·u) )  =  0 ... (*)

with the first argument negated, i.e. ``atan2(sin(β − β1), cos(β − β1)) = 0`` scaled by the
in-plane length ``ρ = |u projected on (d, n)|`` in both arguments. Why this form:

- its value is the β error wrapped to (−π, π] in radians, the very quantity the planner
  checks, so the solver's feasibility tolerance and the report mean the same thing;
- the spurious root of the bare equality ``sin β1 (d·u) + cos β1 (n·u) = 0`` (β = β1 + π, u
  pointing the other way along the same line) is *not* a root of (*) (its value there is
  ±π), so no extra half-plane inequality is needed;
- it is analytic everywhere except on the half line ``cos(β − β1) < 0, sin(β − β1) = 0``,
  which lies π away from the feasible set; ``tests/test_nlp.py`` checks it against the
  bare-equality-plus-half-plane form and against :func:`graspopt.grasp.beta`.

The definition needs no finger structure: for a paper-structured finger (d, n) span the
finger plane and β is the paper's angle between L4 and the contact-to-COM vector; for any
other finger (the Allegro thumb, whose joints do not have the paper's structure) it keeps the
distal link's angle to the contact-to-COM vector *in the plane the last joint moves the link
in* (u projected on that plane). It degenerates only where u is normal to that plane (ρ = 0).

**Friction cones.** At construction the 16-line test of :mod:`graspopt.cones` is run at
``grasp.q`` for every pair of grasping fingers; each line that holds there becomes two
inequalities, one per end X ∈ {A, B}::

    σ_X (w · n_X) / |w|  −  cos λ  ≥  0,       w = p_B,j − p_A,i

with the interval points ``p = c ± r t1 ± r t2`` in :data:`graspopt.contact.CORNER_SIGNS`
order, and ``σ_X = sign(w · n_X)`` at the initial grasp. This is the smooth (square-free)
form of the double-sided test ``|w · n_X| ≥ cos λ |w|``: a line that stays inside a
double-sided cone along a continuous motion cannot change nappe (that would take it through
90° > λ from the axis), so fixing the nappe loses no solution. The set of lines is fixed at
construction (for the contact's μ); λ is a parameter of each solve. With β fixed these
constraints are implied at the optimum for the paper's start, but they are explicit, so a
step that would lose the initial grasp equilibrium is reported as infeasible, naming the
line. With ``fix_beta=False`` the cones alone keep the grasp and resolve the redundancy
together with the objective (the cones then become active).

**Solvers.** ``"ipopt"`` (default) and ``"sqp"`` (CasADi's ``sqpmethod``; QP solver daqp by
default, qpOASES or qrqp selectable — all three ship in the casadi wheel; qpOASES's licence
banner is silenced). Built once per problem; targets, COM, previous configuration, β values,
λ and the bounds are inputs of each call, never a rebuild. Each solve starts from the
previous configuration (primal warm start) and, for SQP, from the last successful solve's
multipliers (dual warm start; IPOPT's interior-point multipliers are not reused: IPOPT
converges in 3 iterations from the primal start alone). The Hessian of the Lagrangian leaves
out the inequalities' curvature (exact where they are inactive; see ``_Program._hessian``).
Solver output is silenced.

**Restarts: finding the nearest branch.** With β fixed the problem has as many equations as
unknowns (4 per finger), so its feasible set is a finite set of branches — for a
paper-structured finger the closed form's (up to 4) — and the objective picks the nearest.
A local solver finds the branch its start leads to, which is the nearest except near a fold,
where two branches meet (an elbow almost straight, a contact almost on the yaw axis): there a
small step moves the joints far, and the solver may land on the farther branch or stop at a
joint limit. So an answer that failed, moved some joint by more than :data:`RESTART_MOVE`,
lies across a fold from the previous configuration (:attr:`StepResult.crossed_fold`) or near
one (:attr:`StepResult.fold_measure` below :data:`RESTART_FOLD`) is re-sought
from more starts by a second, robust solver instance — SQP with the qrqp QP solver
(:data:`ROBUST_QPSOL`), whichever solver was chosen: the same start, a continuation along the
previous configuration's branch in :data:`CONTINUATION_STEPS` sub-steps, and the reflection
of the first answer through the previous configuration (where a fold's mirror branch lies) —
and the successful answer nearest the previous configuration is kept. The planner's smooth
steps rarely trigger it; ``studies/crossval.py`` measures what it buys.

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

from __future__ import annotations

import math
import os
import sys
import time
from collections.abc import Iterator, Mapping, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from functools import cached_property
from itertools import combinations
from types import MappingProxyType

import casadi as ca
import numpy as np
import pinocchio as pin

from ..chain import frame_chain
from ..cones import LINE_CORNERS, pair_equilibrium
from ..contact import CORNER_SIGNS, ContactFrame
from ..errors import InvalidInput, SolverFailed
from ..grasp import Grasp
from ..hand import Finger, Hand
from ..materials import SoftContact
from ..objects import Cube, Sphere
from ..structure import joint_axis
from ..symbolic import frame_placement_sx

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

#: The selectable solvers.
SOLVERS = ("ipopt", "sqp")

#: A constraint counts as violated when its violation exceeds this, in its own unit (m for
#: positions, rad for angles). Chosen: three orders of magnitude above what both solvers
#: reach (~1e-13, measured by studies/crossval.py), three below the hands' dimensions' mm.
DEFAULT_TOLERANCE = 1e-9

# Solver settings. The problem is tiny (4–8 variables); the constraints fix the solution (4
# equations per finger, 4 joints), so the tolerances below are what makes the NLP optimum and
# the closed form agree to 1e-8 rad (issue 4 §4): IPOPT's scaled tolerance 1e-12 ends, by its
# last Newton step, with constraint residuals ~1e-15. Interior-point pushes from the bounds
# are made small so that a warm start at the previous configuration is kept.
_IPOPT_OPTIONS = {
    "ipopt.print_level": 0,
    "ipopt.sb": "yes",
    "ipopt.tol": 1e-12,
    "ipopt.constr_viol_tol": 1e-12,
    "ipopt.acceptable_iter": 0,  # never stop on "acceptable": converge or report
    "ipopt.max_iter": 100,
    "ipopt.bound_push": 1e-9,
    "ipopt.bound_frac": 1e-9,
    "ipopt.mu_init": 1e-6,
    "ipopt.mu_strategy": "monotone",
    "ipopt.hessian_approximation": "exact",
    "print_time": False,
    "show_eval_warnings": False,  # a failed evaluation is reported in the result instead
}
_SQP_OPTIONS = {
    "hessian_approximation": "exact",
    "convexify_strategy": "regularize",
    "max_iter": 50,
    "tol_pr": 1e-13,
    "tol_du": 1e-9,
    "min_step_size": 1e-16,
    "print_header": False,
    "print_iteration": False,
    "print_status": False,
    "print_time": False,
    "error_on_fail": False,
    "show_eval_warnings": False,  # a failed evaluation is reported in the result instead
}

#: An answer that moves some joint by more than this from the previous configuration [rad]
#: (or a failed one) is re-sought from more starts (module docstring, "Restarts"). Chosen
#: between two measurements: the largest joint move of one planner step (1 mm / 1°) in the
#: paper's four tasks from the paper's start, 0.063 rad (task d), and the smallest move of a
#: single-start disagreement with the closed form in studies/crossval.py that the fold
#: measure does not catch, 0.087 rad.
RESTART_MOVE = 0.08

#: An answer whose :attr:`StepResult.fold_measure` is below this is also re-sought: it lies
#: near a fold, where the other branch may be nearer even after a small move. Chosen: the 1 %
#: quantile of the fold measure over the Allegro samples of studies/crossval.py (the median
#: is 0.13), above the one single-start disagreement with a small move (0.004).
RESTART_FOLD = 0.01

#: Sub-steps of the continuation start of a restart (see :meth:`StepProblem.solve`).
#: Chosen: a 1 mm step split in 4 keeps each sub-step's joint move well inside the basin of
#: the branch being followed on both hands (studies/crossval.py).
CONTINUATION_STEPS = 4

#: Statuses that mean "x stopped moving" without the dual tolerance: a converged point when
#: every constraint is met (checked), since the fixed-β problem's solutions are isolated
#: points of the constraints; sqpmethod ends so when the multipliers of an ill-conditioned
#: constraint Jacobian (near a fold) cannot reach ``tol_du``.
_STATIONARY = frozenset({"Search_Direction_Becomes_Too_Small"})

#: An iterate this far outside the bounds [rad] has diverged (an SQP whose QP failed, seen at
#: 1e12 rad; it may even report success): a failure, and not reported as "the best point
#: reached". Nearer iterates are kept, even a little outside the bounds (qrqp ends so, 0.01
#: rad out, next to a fold), since their reflection is a useful restart.
_DIVERGED = 1.0

#: The QP solver of the second, robust SQP instance that every restart uses (for IPOPT
#: problems too). Why: daqp (the fast default) can fail on the near-singular QPs at a fold,
#: where qrqp's QR factorisation does not, and an interior-point solver stops on a joint limit
#: it cannot leave, where qrqp's SQP ends a little beyond it, whose reflection leads to the
#: mirror branch (studies/crossval.py, seed 0, Allegro fingers: SQP 31 -> 0 disagreements,
#: IPOPT 14 -> 1).
ROBUST_QPSOL = "qrqp"

#: Statuses without a usable iterate (no second start from them).
_NO_ITERATE = frozenset({"casadi_error", "non_finite_iterate", "empty_bounds", "theta1_outside_limits"})

#: QP solvers of CasADi's sqpmethod that ship in the casadi wheel, with their quiet options.
QP_SOLVERS: Mapping[str, Mapping[str, object]] = MappingProxyType(
    {
        "daqp": {"error_on_fail": False},
        "qpoases": {"printLevel": "none", "error_on_fail": False},
        "qrqp": {"print_iter": False, "print_header": False, "print_info": False, "error_on_fail": False},
    }
)


@contextmanager
def _quiet_stdout() -> Iterator[None]:
    """Silence file descriptor 1 (qpOASES prints its licence banner from C++ when built)."""
    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            try:
                yield
            finally:
                os.dup2(saved, 1)
    finally:
        os.close(saved)


# ------------------------------------------------------------------------------------ results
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
            ``"converged_but_infeasible"`` (the solver reported success, a constraint is
            violated beyond ``tolerance``), ``"casadi_error"`` (CasADi raised; the message
            says what), ``"non_finite_iterate"``, ``"empty_bounds"`` (θ1 bounds that miss the
            joint limits), ``"theta1_outside_limits"`` (:class:`FingerProblem`),
            ``"evaluated"`` (:meth:`StepProblem.evaluate`, no solve).
        message: One line saying what happened, naming the violated constraints.
        q: The whole hand's configuration [rad] (Pinocchio order): the optimum on success,
            otherwise the solver's last iterate — the best point it reached, *not* a solution
            — or the previous configuration when the solver produced no finite iterate or its
            iterate diverged out of the bounds.
        iterations: Solver iterations.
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
        starts: Solver calls: 1, more when the answer was re-sought from more starts (module
            docstring, "Restarts"); ``iterations`` and ``solve_time`` count them all.
        fold_measure: How far ``q`` is from a fold of the equality constraints, where two
            solution branches meet: the smallest over fingers of ``|det J| / Π |J_i|`` of
            the finger's equality Jacobian J (rows as the solver scales them; the Hadamard
            ratio ``sqrt(det(J Jᵀ)) / Π |J_i|`` when J is not square), 1 for orthogonal rows,
            0 on the fold.
        crossed_fold: Some finger's ``det J`` has the opposite sign at ``q`` and at the
            previous configuration: ``q`` is on another branch than the previous one, across
            a fold.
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

    def __post_init__(self) -> None:
        for a in (self.q, self.constraint_values, self.constraint_violations):
            a.setflags(write=False)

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


# ------------------------------------------------------------------------------------ geometry
def _joint_frame_id(model: pin.Model, joint_id: int) -> int:
    """The id of the JOINT frame Pinocchio attaches to a joint (placement = the joint's)."""
    for i, fr in enumerate(model.frames):
        if fr.type == pin.FrameType.JOINT and fr.parentJoint == joint_id:
            return i
    raise InvalidInput(f"joint {model.names[joint_id]!r} has no JOINT frame in the model")  # pragma: no cover


@dataclass(frozen=True)
class _FingerSX:
    """Symbolic contact geometry of one finger (world frame)."""

    c: ca.SX  # contact point [m]
    d: ca.SX  # unit distal direction
    n: ca.SX  # unit pad normal
    t2: ca.SX  # n × d


def _finger_sx(hand: Hand, finger: Finger, qs: ca.SX) -> _FingerSX:
    model = hand.model
    j_last = finger.joint_ids[-1]
    rot_j, p_j = frame_placement_sx(frame_chain(model, _joint_frame_id(model, j_last)), qs)
    _, c = frame_placement_sx(frame_chain(model, finger.contact_frame_id), qs)
    a = ca.mtimes(rot_j, ca.DM(joint_axis(model, j_last)))
    dv = c - p_j
    d = dv / ca.norm_2(dv)
    nn = ca.cross(a, d)
    n = nn / ca.norm_2(nn)
    return _FingerSX(c=c, d=d, n=n, t2=ca.cross(n, d))


def _beta_error_sx(g: _FingerSX, com: ca.SX, beta1: ca.SX) -> ca.SX:
    """β − β1 wrapped to (−π, π], as atan2 of in-plane-scaled sin and cos [rad]."""
    u = com - g.c
    x = ca.dot(g.d, u)  # ρ cos β
    y = -ca.dot(g.n, u)  # ρ sin β
    cb, sb = ca.cos(beta1), ca.sin(beta1)
    return ca.atan2(y * cb - x * sb, x * cb + y * sb)


def _finger_numeric(hand: Hand, f: str, q: np.ndarray) -> ContactFrame:
    return ContactFrame(hand.contact_points(q)[f], hand.pad_normal(f, q), hand.distal_direction(f, q))


# ------------------------------------------------------------------------------------ program
#: A bound-type row added per call: (name, "equality" | "inequality", variable index).
_Extra = tuple[str, str, int]


class _Program:
    """An NLP built once: variables, parameters, constraints, solver, report function.

    Subclasses add constraints with :meth:`_add` (solver rows, scaled, and one unscaled
    report scalar per named constraint), then call :meth:`_finish` with the parameters.
    """

    def __init__(
        self,
        hand: Hand,
        fingers: Sequence[str],
        solver: str,
        weights: Mapping[str, float] | None,
        tolerance: float,
        jit: bool,
        qpsol: str,
        restart: bool,
    ) -> None:
        if solver not in SOLVERS:
            raise InvalidInput(f"solver: expected one of {', '.join(SOLVERS)}, got {solver!r}")
        if qpsol not in QP_SOLVERS:
            raise InvalidInput(f"qpsol: expected one of {', '.join(QP_SOLVERS)}, got {qpsol!r}")
        self.qpsol = qpsol
        self.restart = bool(restart)
        tol = float(tolerance)
        if not (math.isfinite(tol) and tol > 0):
            raise InvalidInput(f"tolerance: expected a finite value > 0 [m or rad], got {tolerance!r}")
        self.hand = hand
        self.solver = solver
        self.tolerance = tol
        self.jit = bool(jit)
        self.fingers: tuple[str, ...] = tuple(hand.finger(f).name for f in fingers)
        if len(set(self.fingers)) != len(self.fingers):
            raise InvalidInput(f"fingers: expected distinct names, got {list(fingers)}")
        self._finger_objs = [hand.finger(f) for f in self.fingers]
        self.q_indices: tuple[int, ...] = tuple(i for f in self._finger_objs for i in f.q_indices)
        self._qi = list(self.q_indices)
        self.joint_names: tuple[str, ...] = tuple(hand.joint_names[i] for i in self.q_indices)
        self._w = self._weights(weights)
        self._x = ca.SX.sym("x", len(self.q_indices))
        self._q_prev = ca.SX.sym("q_prev", hand.nq)
        # The hand configuration as a function of x and the previous configuration.
        pos = {i: k for k, i in enumerate(self.q_indices)}
        self._qs = ca.vertcat(*[self._x[pos[i]] if i in pos else self._q_prev[i] for i in range(hand.nq)])
        self._lower = hand.lower[self._qi]
        self._upper = hand.upper[self._qi]
        self._g_rows: list[ca.SX] = []
        self._lbg: list[float] = []
        self._ubg: list[float] = []
        self._report_rows: list[ca.SX] = []
        self._names: list[tuple[str, bool, str]] = []
        self._lam_x: ca.DM | None = None
        self._lam_g: ca.DM | None = None
        self._fold_rows: dict[str, list[ca.SX]] = {}

    def _weights(self, weights: Mapping[str, float] | None) -> np.ndarray:
        w = np.ones(len(self.q_indices))
        if weights is None:
            return w
        if not isinstance(weights, Mapping):
            raise InvalidInput(f"weights: expected a mapping joint name -> weight, got {type(weights).__name__}")
        for name, value in weights.items():
            if name not in self.joint_names:
                raise InvalidInput(
                    f"weights: unknown joint {name!r}; the problem's joints are {', '.join(self.joint_names)}"
                )
            v = _finite(f"weights[{name!r}]", value, "")
            if v <= 0:
                raise InvalidInput(f"weights[{name!r}]: expected a finite value > 0, got {value!r}")
            w[self.joint_names.index(name)] = v
        return w

    # -- building
    def _add(
        self,
        name: str,
        equality: bool,
        unit: str,
        rows: ca.SX,
        lower: Sequence[float],
        upper: Sequence[float],
        report: ca.SX,
        finger: str | None = None,
    ) -> None:
        if finger is not None:
            self._fold_rows.setdefault(finger, []).append(rows)
        self._g_rows.append(rows)
        self._lbg.extend(float(v) for v in lower)
        self._ubg.extend(float(v) for v in upper)
        self._report_rows.append(report)
        self._names.append((name, equality, unit))

    def _jit_options(self) -> dict:
        if not self.jit:
            return {}
        # -O1: compiles in about a third of -O2's time and runs as fast on these small functions.
        return {"jit": True, "compiler": "shell", "jit_options": {"flags": ["-O1"], "verbose": False}}

    def _finish(self, params: Sequence[ca.SX]) -> None:
        x = self._x
        self._p = ca.vertcat(*params)
        xp = self._q_prev[self._qi]
        f = ca.sum1(ca.DM(self._w) * (x - xp) ** 2)
        g = ca.vertcat(*self._g_rows) if self._g_rows else ca.SX(0, 1)
        lbg, ubg = np.array(self._lbg), np.array(self._ubg)
        if self.solver == "ipopt":
            opts = dict(_IPOPT_OPTIONS)
        else:
            opts = dict(_SQP_OPTIONS, qpsol=self.qpsol, qpsol_options=dict(QP_SOLVERS[self.qpsol]))
        opts.update(self._jit_options())
        opts["hess_lag"] = self._hessian(f, g, np.flatnonzero(lbg == ubg))
        plugin = "ipopt" if self.solver == "ipopt" else "sqpmethod"
        nlp = {"x": x, "p": self._p, "f": f, "g": g}
        try:
            with _quiet_stdout():
                self._nlpsol = ca.nlpsol("graspopt_step", plugin, nlp, opts)
                self._robust = self._nlpsol
                if self.solver == "ipopt" or self.qpsol != ROBUST_QPSOL:
                    ropts = dict(_SQP_OPTIONS, qpsol=ROBUST_QPSOL, qpsol_options=dict(QP_SOLVERS[ROBUST_QPSOL]))
                    ropts.update(self._jit_options())
                    ropts["hess_lag"] = self._hessian(f, g, np.flatnonzero(lbg == ubg), solver="sqp")
                    self._robust = ca.nlpsol("graspopt_step_robust", "sqpmethod", nlp, ropts)
        except RuntimeError as exc:  # pragma: no cover - e.g. a JIT compiler that is missing
            raise InvalidInput(
                f"CasADi could not build the {self.solver} problem: {str(exc).strip().splitlines()[-1]}"
                + (" (try jit=False)" if self.jit else "")
            ) from exc
        folds = self._fold()
        folds_prev = ca.substitute(folds, x, xp)  # the same ratios at the previous configuration
        self._report_fn = ca.Function(
            "report", [x, self._p], [ca.vertcat(*self._report_rows), f, folds, folds_prev], self._jit_options()
        )
        self._lbg_dm, self._ubg_dm = ca.DM(lbg), ca.DM(ubg)
        self._lbx_dm, self._ubx_dm = ca.DM(self._lower), ca.DM(self._upper)
        self._table = _Table(
            tuple(n for n, _, _ in self._names) + tuple(f"limit[{j}]" for j in self.joint_names),
            np.array([e for _, e, _ in self._names] + [False] * len(self.joint_names)),
            tuple(u for _, _, u in self._names) + ("rad",) * len(self.joint_names),
        )
        self.n_constraints = int(g.shape[0])
        #: Names of the constraints reported in every result, in order (θ1 rows come last).
        self.constraint_names: tuple[str, ...] = self._table.names

    def _fold(self) -> ca.SX:
        """Per finger, the signed fold ratio of its equality Jacobian (an SX column).

        For a finger whose equality Jacobian J (rows scaled as the solver sees them) is square
        — the fixed-β problem, 4 equations for 4 joints — ``det(J) / Π |J_i|``; otherwise the
        Hadamard ratio ``sqrt(det(J Jᵀ)) / Π |J_i|`` (>= 0). Its magnitude is in [0, 1]: 1
        for orthogonal rows, 0 where J loses rank — a fold, where two solution branches meet;
        the sign of the square case flips across a fold.
        """
        ratios = []
        offset = 0
        for fo in self._finger_objs:
            n = len(fo.q_indices)
            rows = self._fold_rows.get(fo.name)
            if rows:
                jac = ca.jacobian(ca.vertcat(*rows), self._x[offset : offset + n])
                norms2 = ca.sum2(jac * jac)
                prod = norms2[0]
                for i in range(1, norms2.shape[0]):
                    prod = prod * norms2[i]
                prod = ca.fmax(prod, 1e-300)
                if jac.shape[0] == jac.shape[1]:
                    ratios.append(ca.det(jac) / ca.sqrt(prod))
                else:
                    ratios.append(ca.sqrt(ca.fmax(ca.det(ca.mtimes(jac, jac.T)), 0.0) / prod))
            offset += n
        return ca.vertcat(*ratios) if ratios else ca.SX(1, 1) + 1.0

    def _hessian(self, f: ca.SX, g: ca.SX, eq: np.ndarray, solver: str | None = None) -> ca.Function:
        """The Hessian of the Lagrangian without the curvature of the inequality rows.

        Exact wherever the inequalities are inactive (their multipliers are 0) — at every
        optimum of the fixed-β problem, whose equalities fix the solution while the cone rows
        only accept or reject it. With active cone rows (``fix_beta=False``) the SQP steps
        stay feasible-descent but converge linearly instead of quadratically. The cones'
        second derivatives would make the Hessian 5x larger (measured on the prototype: 22929
        against 4359 SX instructions) and dominate an SQP iteration.
        """
        lam_f = ca.SX.sym("lam_f")
        lam_g = ca.SX.sym("lam_g", g.shape[0])
        lag = lam_f * f
        if eq.size:
            rows = eq.tolist()
            lag = lag + ca.dot(lam_g[rows], g[rows])
        hess = ca.hessian(lag, self._x)[0]
        if (solver or self.solver) == "ipopt":
            hess, out = ca.triu(hess), "triu_hess_gamma_x_x"
        else:
            out = "hess_gamma_x_x"
        return ca.Function(
            "nlp_hess_l",
            [self._x, self._p, lam_f, lam_g],
            [hess],
            ["x", "p", "lam_f", "lam_g"],
            [out],
            self._jit_options(),
        )

    def reset(self) -> None:
        """Forget the multipliers kept for warm-starting the next solve."""
        self._lam_x = None
        self._lam_g = None

    # -- solving
    def _run(
        self,
        p: np.ndarray,
        q_prev: np.ndarray,
        x0: np.ndarray,
        lbx: np.ndarray,
        ubx: np.ndarray,
        extra: Sequence[_Extra],
        strict: bool,
        warm: bool,
    ) -> StepResult:
        if np.any(lbx > ubx):
            k = int(np.argmax(lbx > ubx))
            msg = (
                f"the bounds of {self.joint_names[k]!r} are empty: [{lbx[k]:.6f}, {ubx[k]:.6f}] rad "
                f"(its joint limits are [{self._lower[k]:.6f}, {self._upper[k]:.6f}] rad)"
            )
            return self._result(False, "empty_bounds", msg, q_prev.copy(), 0, 0.0, p, lbx, ubx, extra, strict)
        # numpy -> DM costs ~15 µs an array: convert p once (reused by the report), and keep
        # the default bounds as DM.
        pd = ca.DM(p)
        bx = (self._lbx_dm, self._ubx_dm) if lbx is self._lower and ubx is self._upper else (lbx, ubx)
        duals = warm and self._lam_g is not None and self.solver == "sqp"
        best, out = self._attempt(x0, pd, bx, q_prev, lbx, ubx, extra, duals)
        if self.restart and best.status not in _NO_ITERATE:
            xp = q_prev[self._qi]
            x_first = best.q[self._qi]
            if (
                not best.success
                or best.crossed_fold
                or best.fold_measure < RESTART_FOLD
                or float(np.max(np.abs(x_first - xp))) > RESTART_MOVE
            ):
                best, out = self._restart(best, out, p, pd, bx, q_prev, lbx, ubx, extra)
        if best.success and out is not None:
            self._lam_x, self._lam_g = out[3], out[4]
        if strict:
            best.raise_for_status()
        return best

    def _restart(
        self,
        first: StepResult,
        out: list | None,
        p: np.ndarray,
        pd: ca.DM,
        bx: tuple,
        q_prev: np.ndarray,
        lbx: np.ndarray,
        ubx: np.ndarray,
        extra: Sequence[_Extra],
    ) -> tuple[StepResult, list | None]:
        """Re-seek a far or failed answer from two more starts; keep the nearest success.

        The starts (see :data:`RESTART_MOVE`): (1) continuation — the step is split into
        :data:`CONTINUATION_STEPS` sub-steps from the previous configuration's own targets
        (where it is exactly feasible), each warm-started from the last, which follows the
        previous configuration's branch; (2) the reflection of the first answer through the
        previous configuration, where the mirror branch of a fold lies.
        """
        xp = q_prev[self._qi]
        candidates = [(first, out)]
        tally = [first.iterations, first.solve_time, 1]

        def attempt(x0: np.ndarray, pk: ca.DM) -> tuple[StepResult, list | None]:
            res, o = self._attempt(x0, pk, bx, q_prev, lbx, ubx, extra, False, robust=True)
            tally[0] += res.iterations
            tally[1] += res.solve_time
            tally[2] += 1
            return res, o

        # (0) SQP: the same start with the robust QP solver
        if self._robust is not self._nlpsol:
            candidates.append(attempt(xp, pd))
        # (1) continuation along the previous configuration's branch
        x = xp
        for k in range(1, CONTINUATION_STEPS + 1):
            s = k / CONTINUATION_STEPS
            res, o = attempt(x, pd if k == CONTINUATION_STEPS else ca.DM(self._homotopy(p, xp, s)))
            if not res.success:
                break
            x = res.q[self._qi]
        else:
            candidates.append((res, o))
        # (2) reflection of the first answer through the previous configuration (of the
        # robust re-run's answer when the first diverged: its q is then q_prev itself)
        answers = [c[0].q[self._qi] for c in candidates[:2]]
        x_ref = next((a for a in answers if not np.array_equal(a, xp)), None)
        if x_ref is not None:
            candidates.append(attempt(np.clip(2.0 * xp - x_ref, lbx, ubx), pd))
        ok = [c for c in candidates if c[0].success]
        best, best_out = min(ok, key=lambda c: c[0].objective) if ok else (first, out)
        return replace(best, iterations=tally[0], solve_time=tally[1], starts=tally[2]), best_out

    def _homotopy(self, p: np.ndarray, x_prev: np.ndarray, s: float) -> np.ndarray:  # pragma: no cover
        """Parameters of the fraction ``s`` of the step from the previous state (subclasses)."""
        raise NotImplementedError

    def _attempt(
        self,
        x0: np.ndarray,
        pd: ca.DM,
        bx: tuple,
        q_prev: np.ndarray,
        lbx: np.ndarray,
        ubx: np.ndarray,
        extra: Sequence[_Extra],
        duals: bool,
        robust: bool = False,
    ) -> tuple[StepResult, list | None]:
        """One solver call from ``x0``, turned into a (non-strict) result."""
        q_out = q_prev.copy()
        solver = self._robust if robust else self._nlpsol
        args = [
            ca.DM(x0),
            pd,
            bx[0],
            bx[1],
            self._lbg_dm,
            self._ubg_dm,
            self._lam_x if duals else 0,
            self._lam_g if duals else 0,
        ]
        t0 = time.perf_counter()
        try:
            out = solver.call(args)
        except RuntimeError as exc:  # CasADi reports evaluation errors (NaN, inf) this way
            elapsed = time.perf_counter() - t0
            text = str(exc).strip()
            last = text.splitlines()[-1] if text else type(exc).__name__
            return self._result(
                False,
                "casadi_error",
                f"CasADi's {self.solver} raised: {last}",
                q_out,
                0,
                elapsed,
                pd,
                lbx,
                ubx,
                extra,
                False,
            ), None
        elapsed = time.perf_counter() - t0
        stats = solver.stats()
        status = str(stats.get("return_status", "unknown"))
        iterations = int(stats.get("iter_count", 0))
        x = np.array(out[0].elements())
        if not np.isfinite(x).all():
            return self._result(
                False,
                "non_finite_iterate",
                f"the solver ({status}) returned non-finite joint values; q is the previous configuration",
                q_out,
                iterations,
                elapsed,
                pd,
                lbx,
                ubx,
                extra,
                False,
            ), None
        converged = bool(stats.get("success", False)) or status in _STATIONARY
        outside = float(np.max(np.maximum(lbx - x, x - ubx)))
        if outside > _DIVERGED:
            return self._result(
                False,
                status,
                f"{status} after {iterations} iterations: the last iterate left the "
                f"bounds by {outside:.3g} rad (diverged); q is the previous configuration",
                q_out,
                iterations,
                elapsed,
                pd,
                lbx,
                ubx,
                extra,
                False,
            ), None
        q_out[self._qi] = x
        return self._result(
            converged, status, "", q_out, iterations, elapsed, pd, lbx, ubx, extra, False, x_dm=out[0]
        ), out

    def _result(
        self,
        converged: bool,
        status: str,
        message: str,
        q: np.ndarray,
        iterations: int,
        elapsed: float,
        p: np.ndarray | ca.DM,
        lbx: np.ndarray,
        ubx: np.ndarray,
        extra: Sequence[_Extra],
        strict: bool,
        x_dm: ca.DM | None = None,
    ) -> StepResult:
        x = q[self._qi]
        rep, fval, fold, fold_prev = self._report_fn.call([x if x_dm is None else x_dm, p])
        ratios, ratios_prev = np.array(fold.elements()), np.array(fold_prev.elements())
        finite = np.isfinite(ratios).all() and np.isfinite(ratios_prev).all()
        fold_measure = float(min(np.min(np.abs(ratios)), 1.0)) if finite else 0.0
        crossed = bool(finite and np.any(np.sign(ratios) * np.sign(ratios_prev) < 0))
        values = np.concatenate([rep.elements(), np.minimum(x - self._lower, self._upper - x)])
        if extra:
            idx = [e[2] for e in extra]
            eq = np.array([e[1] == "equality" for e in extra])
            xe = x[idx]
            values = np.concatenate([values, np.where(eq, xe - lbx[idx], np.minimum(xe - lbx[idx], ubx[idx] - xe))])
        table = self._table.extended(extra)
        values = np.where(np.isfinite(values), values, -math.inf)
        violations = np.where(table.equality, np.abs(values), np.maximum(0.0, -values))
        bad = ~(violations <= self.tolerance)
        violated = tuple(n for n, b in zip(table.names, bad, strict=True) if b)
        objective = float(fval.elements()[0]) if fval.numel() else 0.0
        success = converged and not violated
        if message:
            if violated:
                message += f"; violated: {', '.join(violated)}"
        elif success:
            message = (
                f"every constraint met to {self.tolerance:g} at the given q"
                if status == "evaluated"
                else f"{status} in {iterations} iterations: every constraint met to {self.tolerance:g}"
            )
        else:
            if status == "evaluated":
                head = "at the given q"
            elif converged:
                status = "converged_but_infeasible"
                head = "the solver converged to a point that violates constraints"
            else:
                head = f"{status} after {iterations} iterations"
            if violated:
                k = int(np.argmax(violations))
                message = (
                    f"{head}; violated: {', '.join(violated)} (largest: {table.names[k]} by "
                    f"{violations[k]:.3g} {table.units[k]})"
                )
            else:
                message = f"{head}; no constraint is violated at the returned point, but it is not a certified optimum"
        result = StepResult(
            success=success,
            status=status,
            message=message,
            q=q,
            iterations=iterations,
            solve_time=elapsed,
            objective=objective if math.isfinite(objective) else math.inf,
            constraint_names=table.names,
            constraint_values=values,
            constraint_violations=violations,
            violated=violated,
            solver=self.solver,
            tolerance=self.tolerance,
            starts=1,
            fold_measure=fold_measure,
            crossed_fold=crossed,
            _table=table,
        )
        if strict:
            result.raise_for_status()
        return result

    # -- input checks
    def _check_x0(self, x0: object, q_prev: np.ndarray) -> np.ndarray:
        if x0 is None:
            return q_prev[self._qi]
        return self.hand.check_q(x0)[self._qi]


def _finite(name: str, value: object, unit: str) -> float:
    if isinstance(value, bool):
        raise InvalidInput(f"{name}: expected a finite number{unit}, got {value!r}")
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError) as exc:
        raise InvalidInput(f"{name}: expected a finite number{unit}, got {value!r}") from exc
    if not math.isfinite(v):
        raise InvalidInput(f"{name}: expected a finite number{unit}, got {value!r}")
    return v


def _vector3(name: str, value: object) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInput(f"{name}: expected 3 finite values [m], got {value!r}") from exc
    if arr.shape != (3,) or not np.isfinite(arr).all():
        raise InvalidInput(f"{name}: expected 3 finite values [m], got {value!r}")
    return arr


def _per_finger(name: str, mapping: object, fingers: Sequence[str], *, required: bool) -> dict[str, object]:
    if mapping is None:
        if required:
            raise InvalidInput(f"{name}: expected a mapping finger -> value for {', '.join(fingers)}, got None")
        return {}
    if not isinstance(mapping, Mapping):
        raise InvalidInput(f"{name}: expected a mapping finger -> value, got {type(mapping).__name__}")
    unknown = [k for k in mapping if k not in fingers]
    if unknown:
        raise InvalidInput(f"{name}: unknown finger(s) {unknown}; the problem's fingers are {', '.join(fingers)}")
    if required and len(mapping) != len(fingers):
        missing = [f for f in fingers if f not in mapping]
        raise InvalidInput(f"{name}: missing finger(s) {missing}; expected one entry for each of {', '.join(fingers)}")
    return mapping  # type: ignore[return-value]


# ------------------------------------------------------------------------------------ step
@dataclass(frozen=True)
class ConeLine:
    """A line of the 16-line test that holds at the initial grasp, kept inside both cones.

    Attributes:
        finger_a: Fingertip A of the pair.
        finger_b: Fingertip B of the pair.
        line: Line index k = 4 i + j (:data:`graspopt.cones.LINE_CORNERS`).
        sign_a: Nappe σ_A = sign(w · n_A) at the initial grasp (w from A's point to B's).
        sign_b: Nappe σ_B = sign(w · n_B) at the initial grasp.
    """

    finger_a: str
    finger_b: str
    line: int
    sign_a: int
    sign_b: int


class StepProblem(_Program):
    """The redundancy-resolution NLP for one displacement step, built once and reused.

    Constraint names in results: ``position[f]`` [m], ``beta[f]`` [rad],
    ``cone[a-b:k]@x`` [rad] (line k of pair (a, b), at fingertip x), ``limit[joint]`` [rad]
    and, when θ1 bounds are given, ``theta1[f]`` [rad].

    Args:
        hand: The hand.
        grasp: The initial grasp: its fingers are the problem's fingers (any structure, the
            Allegro thumb included), its β values the default β targets, and the lines holding
            at ``grasp.q`` the cone constraints.
        contact: The soft contact (clearance radius r [m], friction coefficient μ); r is
            fixed, λ = atan μ is the default of each solve and selects the holding lines.
        solver: ``"ipopt"`` (default) or ``"sqp"``.
        fix_beta: Keep β of each finger (the paper's rule, default). ``False`` drops the β
            equalities: the cones alone then keep the grasp.
        cones: Add the friction-cone inequalities of the lines that hold at the start.
        weights: Joint name -> weight of its squared distance to the previous configuration
            (default 1 for every joint).
        tolerance: Violation threshold for success [m for positions, rad for angles].
        jit: Compile the problem's functions to C with the system compiler (CasADi "shell"
            JIT): faster function evaluations for seconds of build time.
        qpsol: The QP solver of ``"sqp"``: ``"daqp"`` (default), ``"qpoases"`` or ``"qrqp"``
            (:data:`QP_SOLVERS`; all ship in the casadi wheel).
        restart: Re-seek a failed, far or near-fold answer from more starts (module
            docstring, "Restarts"; :data:`RESTART_MOVE`, :data:`RESTART_FOLD`).

    Raises:
        InvalidInput: An unknown solver or QP solver, bad weights or tolerance, a grasp or
            contact of the wrong type.
        FrameNotFound: A grasp finger the hand does not have.

    Attributes:
        fingers: The grasping fingers.
        q_indices: Indices into q of the problem's variables, finger by finger.
        joint_names: Their joint names.
        cone_lines: The lines held inside both cones (empty for one finger or when no line
            holds at the initial grasp).
        constraint_names: The names every result reports (before any ``theta1[f]`` rows).
    """

    def __init__(
        self,
        hand: Hand,
        grasp: Grasp,
        contact: SoftContact,
        *,
        solver: str = "ipopt",
        fix_beta: bool = True,
        cones: bool = True,
        weights: Mapping[str, float] | None = None,
        tolerance: float = DEFAULT_TOLERANCE,
        jit: bool = False,
        qpsol: str = "daqp",
        restart: bool = True,
    ) -> None:
        if not isinstance(grasp, Grasp):
            raise InvalidInput(f"grasp: expected a graspopt.grasp.Grasp, got {type(grasp).__name__}")
        if not isinstance(contact, SoftContact):
            raise InvalidInput(
                f"contact: expected a graspopt.materials.SoftContact (see resolve_contact), got "
                f"{type(contact).__name__}"
            )
        super().__init__(hand, grasp.fingers, solver, weights, tolerance, jit, qpsol, restart)
        self.grasp = grasp
        self.contact = contact
        self.fix_beta = bool(fix_beta)
        nf = len(self.fingers)
        targets = ca.SX.sym("targets", 3 * nf)
        com = ca.SX.sym("com", 3)
        betas = ca.SX.sym("betas", nf)
        lam = ca.SX.sym("lam")
        geo = {f: _finger_sx(hand, fo, self._qs) for f, fo in zip(self.fingers, self._finger_objs, strict=True)}
        data = hand.model.createData()
        pin.framesForwardKinematics(hand.model, data, grasp.q)
        for k, (f, fo) in enumerate(zip(self.fingers, self._finger_objs, strict=True)):
            # Position rows divided by the finger's reach (joint 1 to contact at the grasp) so
            # that the solver's tolerances compare radian-like numbers.
            tip = data.oMf[fo.contact_frame_id].translation
            reach = float(np.linalg.norm(tip - data.oMi[fo.joint_ids[0]].translation))
            err = geo[f].c - targets[3 * k : 3 * k + 3]
            self._add(
                f"position[{f}]", True, "m", err / max(reach, 1e-3), [0.0] * 3, [0.0] * 3, ca.norm_2(err), finger=f
            )
            if self.fix_beta:
                e = _beta_error_sx(geo[f], com, betas[k])
                self._add(f"beta[{f}]", True, "rad", e, [0.0], [0.0], e, finger=f)
        self.cone_lines: tuple[ConeLine, ...] = self._cone_lines(grasp, contact) if cones and nf >= 2 else ()
        r = contact.clearance_radius
        for ln in self.cone_lines:
            ga, gb = geo[ln.finger_a], geo[ln.finger_b]
            i, j = LINE_CORNERS[ln.line]
            sa, sb = CORNER_SIGNS[i], CORNER_SIGNS[j]
            w = (gb.c + r * (sb[0] * gb.d + sb[1] * gb.t2)) - (ga.c + r * (sa[0] * ga.d + sa[1] * ga.t2))
            wn = ca.norm_2(w)
            for end, gx, sign in ((ln.finger_a, ga, ln.sign_a), (ln.finger_b, gb, ln.sign_b)):
                wn_dot = sign * ca.dot(w, gx.n)
                margin = lam - ca.atan2(ca.norm_2(ca.cross(w, gx.n)), wn_dot)  # λ − angle, accurate at 0
                self._add(
                    f"cone[{ln.finger_a}-{ln.finger_b}:{ln.line}]@{end}",
                    False,
                    "rad",
                    wn_dot / wn - ca.cos(lam),
                    [0.0],
                    [math.inf],
                    margin,
                )
        self._finish([targets, com, self._q_prev, betas, lam])
        # The state of a configuration (contacts, β) for the continuation start of a restart.
        state = []
        for f in self.fingers:
            u = com - geo[f].c
            state.extend([geo[f].c, ca.atan2(-ca.dot(geo[f].n, u), ca.dot(geo[f].d, u))])
        self._state_fn = ca.Function("state", [self._x, self._p], [ca.vertcat(*state)])
        self._nf = nf

    def _homotopy(self, p: np.ndarray, x_prev: np.ndarray, s: float) -> np.ndarray:
        """Parameters of the fraction ``s`` of the step.

        Targets and β are moved from the previous configuration's own contacts and β (at this
        step's COM) towards this step's.
        """
        nf = self._nf
        state = np.array(self._state_fn(x_prev, p)).reshape(nf, 4)
        out = p.copy()
        tgt = p[: 3 * nf].reshape(nf, 3)
        out[: 3 * nf] = (state[:, :3] + s * (tgt - state[:, :3])).reshape(-1)
        k = 3 * nf + 3 + self.hand.nq
        b1 = p[k : k + nf]
        out[k : k + nf] = state[:, 3] + s * np.remainder(b1 - state[:, 3] + math.pi, 2 * math.pi) - s * math.pi
        return out

    def _cone_lines(self, grasp: Grasp, contact: SoftContact) -> tuple[ConeLine, ...]:
        frames = {f: _finger_numeric(self.hand, f, grasp.q) for f in self.fingers}
        lines = []
        for fa, fb in combinations(self.fingers, 2):
            eq = pair_equilibrium(frames[fa], frames[fb], contact.friction_coefficient, contact.clearance_radius)
            w = eq.differences
            sa, sb = np.sign(w @ frames[fa].normal), np.sign(w @ frames[fb].normal)
            lines.extend(ConeLine(fa, fb, int(k), int(sa[k]), int(sb[k])) for k in np.flatnonzero(eq.holding))
        return tuple(lines)

    def solve(
        self,
        targets: Mapping[str, object],
        com: object,
        q_prev: object,
        *,
        betas: Mapping[str, float] | None = None,
        friction_angle: float | None = None,
        theta1_bounds: Mapping[str, tuple[float, float]] | None = None,
        x0: object = None,
        warm_start: bool = True,
        strict: bool = False,
    ) -> StepResult:
        """Solve one step.

        Args:
            targets: Finger -> target contact point (3,), world frame [m]; one per finger.
            com: The object's centre of mass at this step (3,), world frame [m].
            q_prev: The previous hand configuration (nq,) [rad]: the objective's reference,
                the values of the joints that are not variables, and the initial guess.
            betas: Finger -> β to keep [rad] (default: the grasp's β at its start).
            friction_angle: λ [rad] of the cone constraints, in (0, π/2) (default: atan μ
                of the contact).
            theta1_bounds: Finger -> (lower, upper) bounds of the finger's first joint θ1
                [rad], absolute joint values, intersected with its joint limits.
            x0: Initial guess, a whole-hand configuration (nq,) [rad] (default ``q_prev``).
            warm_start: Start SQP from the multipliers of the last successful solve (IPOPT
                is warm-started from ``x0`` only; see the module docstring).
            strict: Raise :class:`~graspopt.errors.SolverFailed` instead of returning a
                failure.

        Returns:
            A :class:`StepResult` (``success`` False on failure; never NaN).

        Raises:
            InvalidInput: Missing/unknown fingers, wrong shapes, non-finite values, θ1 bounds
                with lower > upper, λ outside (0, π/2).
            SolverFailed: Only with ``strict=True``, when the step fails.
        """
        p, qp, lbx, ubx, extra = self._inputs(targets, com, q_prev, betas, friction_angle, theta1_bounds)
        return self._run(p, qp, self._check_x0(x0, qp), lbx, ubx, extra, strict, warm_start)

    def evaluate(
        self,
        q: object,
        targets: Mapping[str, object],
        com: object,
        *,
        q_prev: object = None,
        betas: Mapping[str, float] | None = None,
        friction_angle: float | None = None,
        theta1_bounds: Mapping[str, tuple[float, float]] | None = None,
    ) -> StepResult:
        """Every constraint of the step at a given configuration, without solving.

        Args:
            q: The hand configuration to evaluate (nq,) [rad].
            targets: Finger -> target contact point (3,), world frame [m].
            com: The object's centre of mass (3,), world frame [m].
            q_prev: The objective's reference (default ``q``: objective 0).
            betas: Finger -> β to keep [rad] (default: the grasp's).
            friction_angle: λ [rad] (default: atan μ of the contact).
            theta1_bounds: Finger -> (lower, upper) θ1 bounds [rad], as for :meth:`solve`.

        Returns:
            A :class:`StepResult` with status ``"evaluated"``, ``q`` as given, ``success``
            True when no constraint is violated beyond ``tolerance``.

        Raises:
            InvalidInput: As for :meth:`solve`.
        """
        qq = self.hand.check_q(q)
        ref = qq if q_prev is None else q_prev
        p, _, lbx, ubx, extra = self._inputs(targets, com, ref, betas, friction_angle, theta1_bounds)
        return self._result(True, "evaluated", "", qq.copy(), 0, 0.0, p, lbx, ubx, extra, False)

    def _inputs(
        self,
        targets: Mapping[str, object],
        com: object,
        q_prev: object,
        betas: Mapping[str, float] | None,
        friction_angle: float | None,
        theta1_bounds: Mapping[str, tuple[float, float]] | None,
    ) -> tuple:
        """Check the inputs of a step; return (p, q_prev, lbx, ubx, extra rows)."""
        tg = _per_finger("targets", targets, self.fingers, required=True)
        tvec = np.concatenate([_vector3(f"targets[{f!r}]", tg[f]) for f in self.fingers])
        m = _vector3("com", com)
        qp = self.hand.check_q(q_prev)
        if betas is None:
            bvec = [self.grasp.betas[f] for f in self.fingers]
        else:
            bt = _per_finger("betas", betas, self.fingers, required=False)
            bvec = [_finite(f"betas[{f!r}]", bt[f], " [rad]") if f in bt else self.grasp.betas[f] for f in self.fingers]
        if friction_angle is None:
            lam = self.contact.friction_angle
        else:
            lam = _finite("friction_angle", friction_angle, " [rad]")
            if not 0.0 < lam < math.pi / 2:
                raise InvalidInput(f"friction_angle: expected a value in (0, pi/2) rad, got {lam!r}")
        lbx, ubx = self._lower, self._upper
        extra: list[_Extra] = []
        if theta1_bounds is not None:
            lbx, ubx = lbx.copy(), ubx.copy()
            bounds = _per_finger("theta1_bounds", theta1_bounds, self.fingers, required=False)
            offset = 0
            for fo in self._finger_objs:
                if fo.name in bounds:
                    lo, hi = _bounds_pair(f"theta1_bounds[{fo.name!r}]", bounds[fo.name])
                    lbx[offset] = max(lbx[offset], lo)
                    ubx[offset] = min(ubx[offset], hi)
                    extra.append((f"theta1[{fo.name}]", "inequality", offset))
                offset += len(fo.q_indices)
        return np.concatenate([tvec, m, qp, bvec, [lam]]), qp, lbx, ubx, extra


def _bounds_pair(name: str, value: object) -> tuple[float, float]:
    try:
        lo, hi = value  # type: ignore[misc]
    except (TypeError, ValueError) as exc:
        raise InvalidInput(f"{name}: expected (lower, upper) [rad], got {value!r}") from exc
    lo, hi = _finite(name, lo, " [rad]"), _finite(name, hi, " [rad]")
    if lo > hi:
        raise InvalidInput(f"{name}: expected lower <= upper [rad], got ({lo!r}, {hi!r})")
    return lo, hi


# ------------------------------------------------------------------------------------ finger
class FingerProblem(_Program):
    """One finger with θ1 held fixed: the contact slides on the object, β kept (issue 5 §2).

    For the θ1-domain continuation (model.md, "The θ1 domain"): θ1 of ``finger`` is set to a
    given value; the finger's other joints are solved so that its contact point stays on the
    object's surface at the grasp's pose (sphere: ``|c − m| = R``; cube: on the face it
    touches at the start, ``s (c − m)_k = size/2``, and inside that face's square) with β
    equal to its initial value, nearest the previous configuration. The fingertip slides over
    the object as the cylindrical pad of the experiment does. No cone constraint: the caller
    re-tests the 16 lines on the result. Warm-start it along θ1 by passing the last result's
    ``q`` as ``q_prev``.

    The object keeps its start orientation (a cube's faces stay world-parallel); its centre
    of mass is a parameter (default ``grasp.com``).

    Constraint names in results: ``surface[f]`` [m], ``face[f]`` [m] (cube only: distance
    inside the face's nearest edge), ``beta[f]`` [rad], ``limit[joint]`` [rad],
    ``theta1[f]`` [rad] (θ1 minus its set value).

    Args:
        hand: The hand.
        grasp: The initial grasp (gives the object, its COM, β and the starting face).
        finger: The finger whose θ1 is turned (one of ``grasp.fingers``).
        solver: ``"ipopt"`` (default) or ``"sqp"``.
        weights: Joint name -> weight in the objective (default 1).
        tolerance: Violation threshold for success [m or rad].
        jit: Compile the functions to C (see :class:`StepProblem`).
        qpsol: The QP solver of ``"sqp"`` (see :class:`StepProblem`).

    Raises:
        InvalidInput: The finger is not in the grasp, the object is neither a
            :class:`~graspopt.objects.Sphere` nor a :class:`~graspopt.objects.Cube`, bad
            solver, weights or tolerance.
        FrameNotFound: A finger the hand does not have.
    """

    def __init__(
        self,
        hand: Hand,
        grasp: Grasp,
        finger: str,
        *,
        solver: str = "ipopt",
        weights: Mapping[str, float] | None = None,
        tolerance: float = DEFAULT_TOLERANCE,
        jit: bool = False,
        qpsol: str = "daqp",
    ) -> None:
        if not isinstance(grasp, Grasp):
            raise InvalidInput(f"grasp: expected a graspopt.grasp.Grasp, got {type(grasp).__name__}")
        name = hand.finger(finger).name
        if name not in grasp.fingers:
            raise InvalidInput(f"finger: {name!r} is not grasping; the grasp's fingers are {', '.join(grasp.fingers)}")
        obj = grasp.obj
        if not isinstance(obj, (Sphere, Cube)):
            raise InvalidInput(f"object: expected a Sphere or a Cube for the continuation, got {type(obj).__name__}")
        super().__init__(hand, [name], solver, weights, tolerance, jit, qpsol, False)
        self.finger = name
        self.grasp = grasp
        com = ca.SX.sym("com", 3)
        beta1 = ca.SX.sym("beta1")
        g = _finger_sx(hand, self._finger_objs[0], self._qs)
        rel = g.c - com
        h = obj.half_width
        #: The face a cube's contact stays on, ``(axis k, sign s)``; None for a sphere.
        self.face: tuple[int, int] | None = None
        if isinstance(obj, Sphere):
            dist = ca.norm_2(rel) - h
            self._add(f"surface[{name}]", True, "m", dist / h, [0.0], [0.0], dist, finger=name)
        else:
            r0 = grasp.contacts[name] - grasp.com
            k = int(np.argmax(np.abs(r0)))
            s = 1 if r0[k] >= 0 else -1
            self.face = (k, s)
            dist = s * rel[k] - h
            self._add(f"surface[{name}]", True, "m", dist / h, [0.0], [0.0], dist, finger=name)
            rows = ca.vertcat(*[h - sg * rel[i] for i in range(3) if i != k for sg in (1, -1)])
            self._add(f"face[{name}]", False, "m", rows / h, [0.0] * 4, [math.inf] * 4, ca.mmin(rows))
        e = _beta_error_sx(g, com, beta1)
        self._add(f"beta[{name}]", True, "rad", e, [0.0], [0.0], e, finger=name)
        self._finish([com, self._q_prev, beta1])

    def solve(
        self,
        theta1: float,
        q_prev: object,
        *,
        com: object = None,
        beta: float | None = None,
        x0: object = None,
        warm_start: bool = True,
        strict: bool = False,
    ) -> StepResult:
        """Solve the finger's joints for a fixed θ1.

        Args:
            theta1: The value θ1 is held at [rad] (absolute joint value). A value within
                ``tolerance`` outside a joint limit is taken as that limit.
            q_prev: The previous hand configuration (nq,) [rad]: the objective's reference,
                the other joints' values and the initial guess (with θ1 replaced).
            com: The object's centre of mass (3,), world frame [m] (default ``grasp.com``).
            beta: β to keep [rad] (default: the finger's β at the grasp).
            x0: Initial guess, a whole-hand configuration (nq,) [rad] (default ``q_prev``).
            warm_start: Start SQP from the multipliers of the last successful solve.
            strict: Raise :class:`~graspopt.errors.SolverFailed` instead of returning a
                failure.

        Returns:
            A :class:`StepResult`; a θ1 outside the joint limits is a failure
            (``"theta1_outside_limits"``) naming the limit.

        Raises:
            InvalidInput: Wrong shapes or non-finite values.
            SolverFailed: Only with ``strict=True``, when the solve fails.
        """
        t1 = _finite("theta1", theta1, " [rad]")
        qp = self.hand.check_q(q_prev)
        m = self.grasp.com if com is None else _vector3("com", com)
        b = self.grasp.betas[self.finger] if beta is None else _finite("beta", beta, " [rad]")
        x0v = self._check_x0(x0, qp).copy()
        p = np.concatenate([m, qp, [b]])
        extra = [(f"theta1[{self.finger}]", "equality", 0)]
        lo, hi = float(self._lower[0]), float(self._upper[0])
        lbx, ubx = self._lower.copy(), self._upper.copy()
        if not lo - self.tolerance <= t1 <= hi + self.tolerance:
            q = qp.copy()
            q[self.q_indices[0]] = t1
            lbx[0] = ubx[0] = t1
            msg = f"theta1 = {t1:.6f} rad is outside the limits of {self.joint_names[0]!r} [{lo:.6f}, {hi:.6f}] rad"
            return self._result(False, "theta1_outside_limits", msg, q, 0, 0.0, p, lbx, ubx, extra, strict)
        t1 = min(max(t1, lo), hi)  # documented: within tolerance of a limit means on it
        lbx[0] = ubx[0] = x0v[0] = t1
        return self._run(p, qp, x0v, lbx, ubx, extra, strict, warm_start)
