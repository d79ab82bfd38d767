"""Solving the built NLP: warm start, restarts from more starts, the result of each call.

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
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from dataclasses import replace

import casadi as ca
import numpy as np

from . import newton
from .builder import _Builder
from .results import StepResult, _Extra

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

#: Sub-steps of the continuation start of a restart (see :meth:`graspopt.solvers.nlp.StepProblem.solve`).
#: Chosen: a 1 mm step split in 4 keeps each sub-step's joint move well inside the basin of
#: the branch being followed on both hands (studies/crossval.py).
CONTINUATION_STEPS = 4

#: Statuses that mean "x stopped moving" without the dual tolerance: a converged point when
#: every constraint is met (checked), since the fixed-β problem's solutions are isolated
#: points of the constraints; sqpmethod ends so when the multipliers of an ill-conditioned
#: constraint Jacobian (near a fold) cannot reach ``tol_du``.
_STATIONARY = frozenset({"Search_Direction_Becomes_Too_Small"})
#: IPOPT's return statuses of a problem it refuses before its first iteration: CasADi's
#: ``iter_count`` is then never written and reads as whatever memory held (measured: casadi
#: 3.8.2, "Not_Enough_Degrees_Of_Freedom" gave -665891408, 1108299184, 1374622640 in three runs).
PRE_ITERATION = frozenset(
    {"Not_Enough_Degrees_Of_Freedom", "Invalid_Problem_Definition", "Invalid_Option", "Insufficient_Memory"}
)


def iterations_of(stats: dict) -> int:
    """The iterations a CasADi solve made, from its ``stats()``: 0 where IPOPT refused the problem first."""
    if str(stats.get("return_status", "")) in PRE_ITERATION:
        return 0
    return int(stats.get("iter_count", 0))


#: An iterate this far outside the bounds [rad] has diverged (an SQP whose QP failed, seen at
#: 1e12 rad; it may even report success): a failure, and not reported as "the best point
#: reached". Nearer iterates are kept, even a little outside the bounds (qrqp ends so, 0.01
#: rad out, next to a fold), since their reflection is a useful restart.
_DIVERGED = 1.0

#: Statuses without a usable iterate (no second start from them).
_NO_ITERATE = frozenset({"casadi_error", "non_finite_iterate", "empty_bounds", "theta1_outside_limits"})


def _in_mm_or_deg(value: float, unit: str) -> str:
    """`` = 50.6 mm`` / `` = 2.3 deg`` beside a residual in m / rad, for people who typed mm and deg."""
    if unit == "m":
        return f" = {1e3 * value:.3g} mm"
    if unit == "rad":
        return f" = {np.degrees(value):.3g} deg"
    return ""


def _inside(values: list[float], lower: list[float], upper: list[float]) -> bool:
    """Every value within its bounds (False for NaN), in floats: faster than numpy for a few numbers."""
    return all(lo <= v <= hi for v, lo, hi in zip(values, lower, upper, strict=True))


def _largest_move(a: list[float], b: list[float]) -> float:
    """Max |a − b| in floats, as numpy's for finite values (q is: a non-finite iterate is reported at q_prev)."""
    return max(abs(u - v) for u, v in zip(a, b, strict=True))


class _Program(_Builder):
    """An NLP built once (:class:`~graspopt.solvers.nlp.builder._Builder`) and solved per call.

    Subclasses give the parameters of a fraction of the step (:meth:`_homotopy`) for the
    continuation start of a restart.
    """

    def reset(self) -> None:
        """Forget the multipliers kept for warm-starting the next solve."""
        self._lam_x = None
        self._lam_g = None
        self._aux_warm = None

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
        restart: bool = True,
    ) -> StepResult:
        if np.any(lbx > ubx):
            k = int(np.argmax(lbx > ubx))
            msg = (
                f"the bounds of {self.joint_names[k]!r} are empty: [{lbx[k]:.6f}, {ubx[k]:.6f}] rad "
                f"(its joint limits are [{self._lower[k]:.6f}, {self._upper[k]:.6f}] rad)"
            )
            return self._result(False, "empty_bounds", msg, q_prev.copy(), 0, 0.0, p, lbx, ubx, extra, strict)
        if self._newton is not None:
            fast = self._newton_step(x0, p, q_prev, lbx, ubx, extra)
            if fast is not None:
                return fast
        # numpy -> DM costs ~15 µs an array: convert p once (the report reads the numpy p), and
        # keep the default bounds as DM.
        pp = (p, ca.DM(p))
        bx = self._bounds_dm(lbx, ubx)
        duals = warm and self._lam_g is not None and self.solver == "sqp"
        best, out = self._attempt(x0, pp, bx, q_prev, lbx, ubx, extra, duals)
        if restart and self.restart and best.status not in _NO_ITERATE and self._needs_restart(best, q_prev):
            best, out = self._restart(best, out, pp, bx, q_prev, lbx, ubx, extra)
        if best.success and out is not None:
            self._lam_x, self._lam_g = out[3], out[4]
            if self._aux_start.size:  # the auxiliary variables' start of the next solve
                self._aux_warm = best.aux
        if strict:
            best.raise_for_status()
        return best

    def _needs_restart(self, best: StepResult, q_prev: np.ndarray) -> bool:
        """A failed answer, or one that moved far or lies near or across a fold (module docstring)."""
        return (
            not best.success
            or best.crossed_fold
            or best.fold_measure < RESTART_FOLD
            or _largest_move(best.q[self._qa].tolist(), q_prev[self._qa].tolist()) > RESTART_MOVE
        )

    def _newton_step(
        self,
        x0: np.ndarray,
        p: np.ndarray,
        q_prev: np.ndarray,
        lbx: np.ndarray,
        ubx: np.ndarray,
        extra: Sequence[_Extra],
    ) -> StepResult | None:
        """The step by Newton's method on the square equalities, or None where the solver must take it.

        None unless the root is inside the bounds, meets every inequality row as the solver
        sees it and every constraint to the tolerance, and needs no restart
        (:mod:`graspopt.solvers.nlp.newton`).
        """
        t0 = time.perf_counter()
        x, iterations = newton.solve(self._newton, x0, p)
        elapsed = time.perf_counter() - t0
        if x is None or not all(
            lo <= v <= hi for v, lo, hi in zip(x.tolist(), lbx.tolist(), ubx.tolist(), strict=True)
        ):
            return None
        evaluated = self._report(x, p)
        if not all(lo <= v <= hi for v, lo, hi in zip(evaluated[4].tolist(), *self._g_ineq_bounds, strict=True)):
            return None
        q = q_prev.copy()
        q[self._qa] = x
        res = self._result(True, newton.STATUS, "", q, iterations, elapsed, p, lbx, ubx, extra, False, evaluated)
        return None if self._needs_restart(res, q_prev) else res

    def _restart(
        self,
        first: StepResult,
        out: list | None,
        pp: tuple[np.ndarray, ca.DM],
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
        p = pp[0]
        xp = q_prev[self._qi]
        candidates = [(first, out)]
        tally = [first.iterations, first.solve_time, 1]

        def attempt(x0: np.ndarray, pk: tuple[np.ndarray, ca.DM]) -> tuple[StepResult, list | None]:
            res, o = self._attempt(x0, pk, bx, q_prev, lbx, ubx, extra, False, robust=True)
            tally[0] += res.iterations
            tally[1] += res.solve_time
            tally[2] += 1
            return res, o

        # (0) SQP: the same start with the robust QP solver
        if self._solver(True) is not self._solver(False):
            candidates.append(attempt(xp, pp))
        # (1) continuation along the previous configuration's branch
        x = xp
        for k in range(1, CONTINUATION_STEPS + 1):
            s = k / CONTINUATION_STEPS
            ph = None if k == CONTINUATION_STEPS else self._homotopy(p, xp, s)
            res, o = attempt(x, pp if ph is None else (ph, ca.DM(ph)))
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
            candidates.append(attempt(np.clip(2.0 * xp - x_ref, lbx, ubx), pp))
        ok = [c for c in candidates if c[0].success]
        best, best_out = min(ok, key=lambda c: c[0].objective) if ok else (first, out)
        return replace(best, iterations=tally[0], solve_time=tally[1], starts=tally[2]), best_out

    def _homotopy(self, p: np.ndarray, x_prev: np.ndarray, s: float) -> np.ndarray:  # pragma: no cover
        """Parameters of the fraction ``s`` of the step from the previous state (subclasses)."""
        raise NotImplementedError

    def _attempt(
        self,
        x0: np.ndarray,
        pp: tuple[np.ndarray, ca.DM],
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
        p, pd = pp
        solver = self._solver(robust)
        if self._aux_start.size:  # the auxiliary variables start where the last success left them
            x0 = np.concatenate([x0, self._aux_start if self._aux_warm is None else self._aux_warm])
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
                p,
                lbx,
                ubx,
                extra,
                False,
            ), None
        elapsed = time.perf_counter() - t0
        stats = solver.stats()
        status = str(stats.get("return_status", "unknown"))
        iterations = iterations_of(stats)
        x = np.array(out[0].elements())
        aux = None
        if self._aux_start.size:
            x, aux = x[: len(self._qi)], x[len(self._qi) :]
            if not np.isfinite(aux).all():
                aux = None

        def failed(why: str, message: str):  # noqa: ANN202 - a failure result at the previous q
            return self._result(False, why, message, q_out, iterations, elapsed, p, lbx, ubx, extra, False), None

        if not np.isfinite(x).all():
            return failed(
                "non_finite_iterate",
                f"the solver ({status}) returned non-finite joint values; q is the previous configuration",
            )
        converged = bool(stats.get("success", False)) or status in _STATIONARY
        outside = float(np.max(np.maximum(lbx - x, x - ubx)))
        if outside > _DIVERGED:
            return failed(
                status,
                f"{status} after {iterations} iterations: the last iterate left the "
                f"bounds by {outside:.3g} rad (diverged); q is the previous configuration",
            )
        q_out[self._qi] = x
        return self._result(converged, status, "", q_out, iterations, elapsed, p, lbx, ubx, extra, False, aux=aux), out

    def _result(
        self,
        converged: bool,
        status: str,
        message: str,
        q: np.ndarray,
        iterations: int,
        elapsed: float,
        p: np.ndarray,
        lbx: np.ndarray,
        ubx: np.ndarray,
        extra: Sequence[_Extra],
        strict: bool,
        evaluated: list[np.ndarray] | None = None,
        aux: np.ndarray | None = None,
    ) -> StepResult:
        x = q[self._qa]
        if self._aux_start.size:  # the report reads the auxiliary variables too (their start if none)
            aux = self._aux_start if aux is None else aux
            evaluated = self._report(np.concatenate([x, aux]), p) if evaluated is None else evaluated
        rep, fval, ratios, ratios_prev, _ = self._report(x, p) if evaluated is None else evaluated
        # The fold ratios (one a finger) in floats: a few numpy calls on 1–4 numbers cost more.
        rl, rp = ratios.tolist(), ratios_prev.tolist()
        finite = all(map(math.isfinite, rl)) and all(map(math.isfinite, rp))
        fold_measure = min(min(abs(v) for v in rl), 1.0) if finite else 0.0
        crossed = finite and any((a > 0.0 and b < 0.0) or (a < 0.0 and b > 0.0) for a, b in zip(rl, rp, strict=True))
        values = np.concatenate([rep, np.minimum(x - self._lower, self._upper - x)])
        if extra:
            idx = [e[2] for e in extra]
            eq = np.array([e[1] == "equality" for e in extra])
            xe = x[idx]
            values = np.concatenate([values, np.where(eq, xe - lbx[idx], np.minimum(xe - lbx[idx], ubx[idx] - xe))])
        table = self._table.extended(extra)
        values = np.where(np.isfinite(values), values, -math.inf)
        violations = np.where(table.equality, np.abs(values), np.maximum(0.0, -values))
        bad = ~(violations <= self.tolerance)
        violated = tuple(n for n, b in zip(table.names, bad.tolist(), strict=True) if b) if bad.any() else ()
        objective = float(fval[0]) if fval.size else 0.0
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
                    f"{violations[k]:.3g} {table.units[k]}{_in_mm_or_deg(violations[k], table.units[k])})"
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
            aux=None if aux is None else aux.copy(),
        )
        if strict:
            result.raise_for_status()
        return result
