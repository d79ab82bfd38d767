"""The n-finger equilibrium of a plan step: the force rows of :mod:`~graspopt.solvers.nlp.forces`.

A :class:`~graspopt.solvers.nlp.step.StepProblem` whose grasp has three fingers or more writes
its equilibrium constraint as issue 11's model (:mod:`graspopt.contact.wrench`), not as the
pairs' some-line test: a grasp whose fingers hold the object only together (no pair holds on
its own) then plans. Per fingertip 24 generator weights of the model's inscribed pyramid,
shrunk by one margin variable s [rad]; the force acts at a fixed corner of the fingertip's
clearance box (a parameter); force and torque balance against the plan's load (none, the
weight, or a 6-vector wrench); without a load the squeeze is normalised, with one each pad
presses at most with the grip force; and ``s >= min_margin + GUARD``
(:data:`~graspopt.solvers.nlp.forces.GUARD`).

Against the synthesis's use of the same rows, the step leaves out what the model has not:
no least share per pad (``share=0``: a fingertip may idle, as in the model), no cone about the
surface normal, no "apart" rows (the contacts follow fixed targets on the object). So at fixed
corners the rows are exactly the model's LP at those corners: the step's point is a feasible
point of :func:`~graspopt.contact.wrench.wrench_equilibrium` for that corner choice, whose
branch and bound over every choice finds a margin ``>= s`` (to its tolerance). The objective
adds ``−MARGIN_WEIGHT · s``, so s is the largest margin of the chosen corners at the step's
configuration (the row ``equilibrium`` reports ``s − min_margin − GUARD`` [rad]), at a
negligible pull on the joints (:data:`MARGIN_WEIGHT`).

**Corners.** The choice is a parameter of each solve (``StepProblem.solve(corners=...)``):

- the planner passes the corners of :func:`graspopt.equilibrium`'s certificate at the previous
  accepted step (``GraspEquilibrium.wrench.corners``); the first step uses the certificate at
  the grasp itself (:attr:`StepForces.initial_corners`, computed once per problem);
- a fingertip that carries no force in the certificate (corner −1) takes corner 0;
- **re-choice:** each solve first solves the same step without the equilibrium rows (a twin
  problem with ``cones=False``, built once: its Newton step and restarts pick the joints'
  branch, as for two fingers), then the step with the rows from the twin's joints, without
  restarts of its own. When that fails, :func:`graspopt.equilibrium` is evaluated at the twin's
  joints; if its certificate holds with ``margin >= min_margin + GUARD`` and names other
  corners, the step is solved once more with them (:meth:`StepForces.rechoose`). Measured on the
  study's two set-only rows (``studies/any_hand.py``, 115 solves): 17 failed, 3 of them were
  re-chosen and held; the rest had lost the equilibrium at every corner choice or could not
  meet their positions. Branch first, then forces: restarts with the force rows as
  variables cost 4-6 solves of ~100 variables a step on the Allegro tripod (the restarts' SQP/qrqp
  ran out of its 50 iterations in 3 of 4; with IPOPT instead, 145 ms CPU a solve; now 55 ms).

Every step the planner accepts is then confirmed by :func:`graspopt.equilibrium` with the
grasp's fingers and the plan's wrench (the independent path) and by Pinocchio FK.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import casadi as ca
import numpy as np

from ...contact.equilibrium import equilibrium
from ...contact.materials import SoftContact
from ...contact.wrench import gravity_wrench, object_mass
from ...errors import InvalidInput
from ...model.grasp import Grasp
from ...model.hand import Hand
from .forces import GUARD, ForceEquilibrium

__all__ = ["MARGIN_WEIGHT", "StepForces", "wrench_key"]

#: Weight of the margin s in the step's objective [rad² per rad] (−MARGIN_WEIGHT · s is added to
#: the joints' squared move). Chosen: 1e-3 — s is then the largest margin of the chosen corners to
#: 1e-6 rad (with 1e-6 the interior point left the idle generator weights ~1e-5 off their bound and
#: s 6e-6 rad short of it, measured on the Allegro set of tests/solvers/test_nlp_step_forces.py);
#: a min-β-change step trades β for it only at d(100 β²)/dβ = 200 β = 1e-3 ds/dβ, i.e. ~1e-5 rad
#: of β per rad/rad of margin sensitivity; fixed-β steps' joints are fixed by their equalities.
MARGIN_WEIGHT = 1e-3


def wrench_key(wrench: object) -> object:
    """The plan's wrench as a hashable option (the problem cache's key): None, "gravity" or a 6-tuple."""
    if wrench is None or isinstance(wrench, str):
        return wrench
    w = np.asarray(wrench, dtype=float)
    if w.shape != (6,) or not np.isfinite(w).all():
        raise InvalidInput(f"wrench: expected None, 'gravity' or a finite (6,) wrench [N, N m], got {wrench!r}")
    return tuple(float(v) for v in w)


class StepForces:
    """The force rows of one step problem, their per-solve values and the corner choice.

    Args:
        hand: The hand.
        grasp: The step problem's initial grasp (its fingers, object and configuration).
        contact: The soft contact (μ, r; its grip force bounds each pad under a load).
        wrench: None (the squeeze), ``"gravity"`` (the object's weight at the step's centre) or
            a ``(6,)`` wrench (force [N], torque about the world origin [N m]), world frame, as
            :func:`graspopt.equilibrium` takes it.
        min_margin: Least margin [rad].
    """

    def __init__(self, hand: Hand, grasp: Grasp, contact: SoftContact, wrench: object, min_margin: float) -> None:
        self.hand = hand
        self.grasp = grasp
        self.contact = contact
        self.wrench = wrench_key(wrench)
        if isinstance(self.wrench, str) and self.wrench != "gravity":
            raise InvalidInput(f"wrench: expected None, 'gravity' or a (6,) array, got {wrench!r}")
        self.min_margin = float(min_margin)
        self.form = ForceEquilibrium(
            len(grasp.fingers), self.wrench is not None, share=0.0, surface=False, apart=False, moment=True
        )
        self.mass = object_mass(grasp.obj) if self.wrench == "gravity" else None
        self._twin = None  # the same step without equilibrium rows (rechoose), built on first use
        cert = self.certificate(grasp.q, grasp.com)
        #: Per finger the corner of :func:`graspopt.equilibrium`'s certificate at the grasp (0 for an idle one).
        self.initial_corners = self.corners_of(cert)

    def build(self, geo: Sequence, com: ca.SX, add: Callable) -> tuple[ca.SX, ca.SX]:
        """Add the rows through ``add(name, equality, unit, expr, lower, upper)``; returns (variables, parameters).

        The torque rows are scaled by the grasp's size: the largest distance from its centre to a
        contact [m].
        """
        size = max(float(np.linalg.norm(self.grasp.contacts[f] - self.grasp.com)) for f in self.grasp.fingers)

        def adder(name: str, expr: ca.SX, lower: float, upper: float = math.inf) -> None:
            label = "equilibrium" if name == "margin" else f"equilibrium:{name}"
            unit = "rad" if name in ("margin", "cone") else "-"
            add(label, lower == upper, unit, expr, [lower], [upper], expr)

        _, z, params = self.form.build(geo, com, max(size, 1e-3), adder)
        return z, params

    def load(self, com: np.ndarray) -> tuple[np.ndarray | None, np.ndarray | None]:
        """The external force [N] and its torque about the centre ``com`` [N m], or (None, None)."""
        if self.wrench is None:
            return None, None
        w = gravity_wrench(self.mass, com) if self.wrench == "gravity" else np.asarray(self.wrench)
        force = w[:3]
        return force, w[3:] - np.cross(com, force)

    def values(self, corners: Sequence[int], com: np.ndarray, friction_angle: float) -> np.ndarray:
        """The rows' parameters of one solve: corners, load at ``com`` [m], λ [rad]."""
        force, moment = self.load(com)
        return self.form.values(
            self.contact,
            corners,
            self.min_margin,
            self.contact.grip_force,
            force,
            friction_angle=friction_angle,
            moment=moment,
        )

    def check_corners(self, corners: object) -> tuple[int, ...]:
        """Corner indices, one per finger, each in 0..3 (−1, an idle fingertip, becomes 0)."""
        c = np.asarray(corners)
        n = len(self.grasp.fingers)
        if c.shape != (n,) or not np.issubdtype(c.dtype, np.integer) or np.any((c < -1) | (c > 3)):
            raise InvalidInput(
                f"corners: expected {n} corner indices in 0..3 (or -1 for an idle fingertip), one per finger of "
                f"{list(self.grasp.fingers)}, got {corners!r}"
            )
        return tuple(max(int(k), 0) for k in c)

    def certificate(self, q: np.ndarray, com: np.ndarray):  # noqa: ANN201 - a GraspEquilibrium
        """:func:`graspopt.equilibrium` at ``q`` with the grasp's fingers and the wrench, the object at ``com``."""
        wrench = self.wrench if self.wrench is None or isinstance(self.wrench, str) else np.asarray(self.wrench)
        return equilibrium(
            self.hand, q, self.contact, fingers=self.grasp.fingers, wrench=wrench, obj=self.grasp.obj.moved_to(com)
        )

    def corners_of(self, eq) -> tuple[int, ...]:  # noqa: ANN001 - a GraspEquilibrium
        """The certificate's corners (0 for an idle fingertip)."""
        return self.check_corners(np.asarray(eq.wrench.corners, dtype=int))

    def _twin_of(self, problem):  # noqa: ANN001, ANN202 - the StepProblem without equilibrium rows
        if self._twin is None:
            from .step import StepProblem  # the twin is a step problem too (step.py imports this module)

            self._twin = StepProblem(
                problem.hand,
                problem.grasp,
                problem.contact,
                solver=problem.solver,
                fix_beta=problem.fix_beta,
                cones=False,
                weights=problem.weights,
                tolerance=problem.tolerance,
                qpsol=problem.qpsol,
                restart=problem.restart,
                redundancy=problem.redundancy,
                min_margin=problem.min_margin,
                newton=problem.newton,
            )
        return self._twin

    def rechoose(self, free, p, corners):  # noqa: ANN001, ANN201
        """Other corners after a failed solve, from the twin's answer ``free``, or None (module docstring)."""
        if free.violated:
            return None
        nf = len(self.grasp.fingers)
        eq = self.certificate(free.q, p[3 * nf : 3 * nf + 3])
        if not eq.holds or float(eq.margin) < self.min_margin + GUARD:
            return None
        better = self.corners_of(eq)
        return better if better != tuple(corners) else None

    # -- solving (StepProblem.solve and .evaluate with the force rows)
    def _params(self, p: np.ndarray, corners: Sequence[int]) -> np.ndarray:
        nf = len(self.grasp.fingers)
        return np.concatenate([p, self.values(corners, p[3 * nf : 3 * nf + 3], float(p[-2]))])

    def solve(self, problem, p, q_prev, x0, lbx, ubx, extra, strict, warm, corners):  # noqa: ANN001, ANN201, PLR0913
        """One step of ``problem`` at the given (or initial) corners, re-chosen once on failure."""
        chosen = self.initial_corners if corners is None else self.check_corners(corners)
        # the joints' branch first, by the twin without equilibrium rows (its Newton step and restarts)
        free = self._twin_of(problem)._run(p, q_prev, x0, lbx, ubx, extra, False, warm)  # noqa: SLF001
        start = x0 if free.violated else free.q[list(problem.q_indices)]
        res = problem._run(self._params(p, chosen), q_prev, start, lbx, ubx, extra, False, warm, restart=False)  # noqa: SLF001
        other = None if res.success else self.rechoose(free, p, chosen)
        if other is not None:
            res = problem._run(self._params(p, other), q_prev, start, lbx, ubx, extra, False, warm, restart=False)  # noqa: SLF001
        if strict:
            res.raise_for_status()
        return res

    def evaluate(self, problem, q, p, lbx, ubx, extra):  # noqa: ANN001, ANN201
        """The step's constraints at ``q``, the forces solved for with the joints held at ``q``."""
        pf = self._params(p, self.initial_corners)
        x = q[list(problem.q_indices)]
        res, _ = problem._attempt(x, (pf, ca.DM(pf)), problem._bounds_dm(x, x), q, lbx, ubx, extra, False)  # noqa: SLF001
        return res
