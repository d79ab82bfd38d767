"""One finger with θ1 held fixed, its contact sliding on the object (:class:`FingerProblem`).

:class:`FingerProblem` is the single-finger variant of the θ1-domain continuation (model.md,
"The θ1 domain"): θ1 of one finger is held at a given value, the contact must stay on the
object's surface, β is fixed, and the configuration nearest the previous one is sought.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import casadi as ca
import numpy as np

from ...errors import InvalidInput
from ...model.grasp import Grasp, check_grasp
from ...model.hand import Hand
from ...model.objects import Cube, Sphere
from .builder import DEFAULT_TOLERANCE
from .checks import _finite, _vector3
from .expressions import _beta_error_sx, _finger_sx
from .program import _Program
from .results import StepResult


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
            :class:`~graspopt.model.objects.Sphere` nor a :class:`~graspopt.model.objects.Cube`, bad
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
        check_grasp(hand, grasp)  # a Grasp, of this hand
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
