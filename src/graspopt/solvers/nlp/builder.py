"""The NLP built once: variables, parameters, constraints, solvers and the report function.

**Solvers.** ``"ipopt"`` (default) and ``"sqp"`` (CasADi's ``sqpmethod``; QP solver daqp by
default, qpOASES or qrqp selectable — all three ship in the casadi wheel). Built once per
problem, on first use (with ``jit=True`` at construction); targets, COM, previous
configuration, β values, λ and the bounds are inputs of each call, never a rebuild. Each solve
starts from the previous configuration (primal warm start) and, for SQP, from the last
successful solve's multipliers (dual warm start; IPOPT's interior-point multipliers are not
reused: IPOPT converges in 3 iterations from the primal start alone).
The Hessian of the Lagrangian leaves out the inequalities' curvature (exact where they are
inactive; see ``_Builder._hessian``).

Solver output is silenced by the solvers' own print options (IPOPT ``print_level`` 0 and
``sb``, ``print_time`` off; sqpmethod's header, iterations and status off; the QP solvers'
printing off), never by touching the process's file descriptors, which other threads share.
One exception no option reaches: qpOASES prints its licence banner to stdout from its C++
constructor, whatever ``printLevel`` says, each time a problem with ``qpsol="qpoases"``
builds its solver (at its first solve). Choose daqp (the default) or qrqp where stdout must stay clean (``--json``).
"""

from __future__ import annotations

import threading
from collections.abc import Mapping, Sequence
from types import MappingProxyType

import casadi as ca
import numpy as np

from ... import checks
from ...errors import InvalidInput
from ...model.grasp import check_hand
from ...model.hand import Hand
from .checks import _finite
from .newton import step_function
from .numeric import Buffered
from .results import _Table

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

#: The QP solver of the second, robust SQP instance that every restart uses (for IPOPT
#: problems too). Why: daqp (the fast default) can fail on the near-singular QPs at a fold,
#: where qrqp's QR factorisation does not, and an interior-point solver stops on a joint limit
#: it cannot leave, where qrqp's SQP ends a little beyond it, whose reflection leads to the
#: mirror branch (studies/crossval.py, seed 0, Allegro fingers: SQP 31 -> 0 disagreements,
#: IPOPT 14 -> 1).
ROBUST_QPSOL = "qrqp"

#: QP solvers of CasADi's sqpmethod that ship in the casadi wheel, with their quiet options
#: (qpOASES still prints its licence banner when built: see the module docstring).
QP_SOLVERS: Mapping[str, Mapping[str, object]] = MappingProxyType(
    {
        "daqp": {"error_on_fail": False},
        "qpoases": {"printLevel": "none", "error_on_fail": False},
        "qrqp": {"print_iter": False, "print_header": False, "print_info": False, "error_on_fail": False},
    }
)


class _Builder:
    """An NLP built once: variables, parameters, constraints, solver, report function.

    Subclasses add constraints with :meth:`_add` (solver rows, scaled, and one unscaled
    report scalar per named constraint), then call :meth:`_finish` with the parameters;
    :class:`~graspopt.solvers.nlp.program._Program` adds the solving.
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
        newton: bool = True,
    ) -> None:
        check_hand(hand)
        if solver not in SOLVERS:
            raise InvalidInput(f"solver: expected one of {', '.join(SOLVERS)}, got {solver!r}")
        if qpsol not in QP_SOLVERS:
            raise InvalidInput(f"qpsol: expected one of {', '.join(QP_SOLVERS)}, got {qpsol!r}")
        self.qpsol = qpsol
        self.restart = bool(restart)
        self.newton = bool(newton)
        tol = checks.positive("tolerance", tolerance, "m or rad")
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
        self._qa = np.array(self.q_indices, dtype=np.intp)  # the same, for numpy's fast indexing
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
        # Auxiliary variables after the joints (none by default; StepProblem's force rows add
        # theirs with _add_variables): their bounds and the start of a solve without warm state.
        self._aux = ca.SX(0, 1)
        self._aux_lower = np.zeros(0)
        self._aux_upper = np.zeros(0)
        self._aux_start = np.zeros(0)
        self._aux_warm: np.ndarray | None = None

    @property
    def weights(self) -> dict[str, float]:
        """Joint name -> weight of the objective's squared joint steps (1 where none was given)."""
        return dict(zip(self.joint_names, self._w.tolist(), strict=True))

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

    def _add_variables(self, z: ca.SX, lower: np.ndarray, upper: np.ndarray, start: np.ndarray) -> None:
        """Append auxiliary variables ``z`` (not joints: no limit row, not in the objective's move)."""
        self._aux = ca.vertcat(self._aux, z)
        self._aux_lower = np.concatenate([self._aux_lower, lower])
        self._aux_upper = np.concatenate([self._aux_upper, upper])
        self._aux_start = np.concatenate([self._aux_start, start])

    def _bounds_dm(self, lbx: np.ndarray, ubx: np.ndarray) -> tuple:
        """The solver's bounds for joint bounds ``lbx``, ``ubx`` (the auxiliary variables' appended)."""
        if lbx is self._lower and ubx is self._upper:
            return self._lbx_dm, self._ubx_dm
        if self._aux_start.size:
            return np.concatenate([lbx, self._aux_lower]), np.concatenate([ubx, self._aux_upper])
        return lbx, ubx

    def _jit_options(self) -> dict:
        if not self.jit:
            return {}
        # -O1: compiles in about a third of -O2's time and runs as fast on these small functions.
        return {"jit": True, "compiler": "shell", "jit_options": {"flags": ["-O1"], "verbose": False}}

    def _finish(self, params: Sequence[ca.SX], extra_objective: ca.SX | None = None) -> None:
        joints = self._x
        x = ca.vertcat(joints, self._aux) if self._aux_start.size else joints  # the solver's variables
        self._p = ca.vertcat(*params)
        xp = self._q_prev[self._qi]
        f = ca.sum1(ca.DM(self._w) * (joints - xp) ** 2)
        if extra_objective is not None:  # e.g. StepProblem's β change [rad²]
            f = f + extra_objective
        g = ca.vertcat(*self._g_rows) if self._g_rows else ca.SX(0, 1)
        lbg, ubg = np.array(self._lbg), np.array(self._ubg)
        self._nlp = {"x": x, "p": self._p, "f": f, "g": g}
        self._eq_rows = np.flatnonzero(lbg == ubg)
        # The rows whose curvature enters the Hessian (_hessian): the equalities; every row when
        # auxiliary variables are present (the force rows' inequalities are active at the optimum).
        self._curved_rows = np.arange(lbg.size) if self._aux_start.size else self._eq_rows
        self._nlp_x = x
        # The solvers are built on first use (~22 ms of a 47 ms problem on the prototype,
        # mostly for steps that Newton's method takes): _solver(); with JIT now, so that a
        # compiler error is raised here.
        self._nlpsol: ca.Function | None = None
        self._robust: ca.Function | None = None
        self._solver_lock = threading.Lock()
        if self.jit:
            self._solver(False)
            self._solver(True)
        folds = self._fold()
        folds_prev = ca.substitute(folds, joints, xp)  # the same ratios at the previous configuration
        ineq = np.flatnonzero(lbg != ubg)
        outs = [ca.vertcat(*self._report_rows), f, folds, folds_prev, g[ineq.tolist()]]
        self._report_fn = ca.Function("report", [x, self._p], outs, self._jit_options())
        # The same function on numpy buffers (numeric.py): the result of every solve reads it.
        self._report = Buffered(
            ca.Function("report_dense", [x, self._p], [ca.densify(o) for o in outs], self._jit_options())
        )
        self._g_ineq_bounds = (lbg[ineq].tolist(), ubg[ineq].tolist())
        # Newton's method on square equalities (newton.py): IPOPT problems only (SQP keeps
        # its multipliers between solves, which a Newton answer has not).
        eq = np.flatnonzero(lbg == ubg)
        self._newton = None
        if self.newton and self.solver == "ipopt" and eq.size == x.shape[0] and not self._aux_start.size:
            self._newton = step_function(x, self._p, g[eq.tolist()] - ca.DM(lbg[eq]), self._jit_options())
        self._lbg_dm, self._ubg_dm = ca.DM(lbg), ca.DM(ubg)
        self._lbx_dm = ca.DM(np.concatenate([self._lower, self._aux_lower]))
        self._ubx_dm = ca.DM(np.concatenate([self._upper, self._aux_upper]))
        self._table = _Table(
            tuple(n for n, _, _ in self._names) + tuple(f"limit[{j}]" for j in self.joint_names),
            np.array([e for _, e, _ in self._names] + [False] * len(self.joint_names)),
            tuple(u for _, _, u in self._names) + ("rad",) * len(self.joint_names),
        )
        self.n_constraints = int(g.shape[0])
        #: Names of the constraints reported in every result, in order (θ1 rows come last).
        self.constraint_names: tuple[str, ...] = self._table.names

    def _solver(self, robust: bool) -> ca.Function:
        """The chosen solver, or (``robust``) the SQP/qrqp instance of the restarts; built on first use."""
        if self.solver == "sqp" and self.qpsol == ROBUST_QPSOL:
            robust = False  # the chosen solver is the robust one
        solver = self._robust if robust else self._nlpsol
        if solver is not None:
            return solver
        with self._solver_lock:
            solver = self._robust if robust else self._nlpsol
            if solver is None:
                solver = self._build_solver(robust)
                if robust:
                    self._robust = solver
                else:
                    self._nlpsol = solver
        return solver

    def _build_solver(self, robust: bool) -> ca.Function:
        f, g = self._nlp["f"], self._nlp["g"]
        if robust:
            opts = dict(_SQP_OPTIONS, qpsol=ROBUST_QPSOL, qpsol_options=dict(QP_SOLVERS[ROBUST_QPSOL]))
            kind, plugin, name = "sqp", "sqpmethod", "graspopt_step_robust"
        elif self.solver == "ipopt":
            opts = dict(_IPOPT_OPTIONS)
            kind, plugin, name = "ipopt", "ipopt", "graspopt_step"
        else:
            opts = dict(_SQP_OPTIONS, qpsol=self.qpsol, qpsol_options=dict(QP_SOLVERS[self.qpsol]))
            kind, plugin, name = "sqp", "sqpmethod", "graspopt_step"
        opts.update(self._jit_options())
        opts["hess_lag"] = self._hessian(f, g, self._curved_rows, solver=kind)
        try:
            return ca.nlpsol(name, plugin, self._nlp, opts)
        except RuntimeError as exc:  # pragma: no cover - e.g. a JIT compiler that is missing
            raise InvalidInput(
                f"CasADi could not build the {self.solver} problem: {str(exc).strip().splitlines()[-1]}"
                + (" (try jit=False)" if self.jit else "")
            ) from exc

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
        hess = ca.hessian(lag, self._nlp_x)[0]
        if (solver or self.solver) == "ipopt":
            hess, out = ca.triu(hess), "triu_hess_gamma_x_x"
        else:
            out = "hess_gamma_x_x"
        return ca.Function(
            "nlp_hess_l",
            [self._nlp_x, self._p, lam_f, lam_g],
            [hess],
            ["x", "p", "lam_f", "lam_g"],
            [out],
            self._jit_options(),
        )

    # -- input checks
    def _check_x0(self, x0: object, q_prev: np.ndarray) -> np.ndarray:
        if x0 is None:
            return q_prev[self._qi]
        return self.hand.check_q(x0)[self._qi]
