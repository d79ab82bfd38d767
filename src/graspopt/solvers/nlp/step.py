"""The redundancy-resolution NLP of one displacement step (:class:`StepProblem`).

**Equilibrium** (``equilibrium=``, issue 10 §3). The paper's condition: *some* line of the
16-line test lies in both friction cones.

- ``"some-line"`` (default): one smooth inequality over every line of every pair of grasping
  fingers, ``g >= 0`` with g the smooth lower bound of
  :func:`graspopt.solvers.nlp.some_line.some_line_sx` at ``cos²(λ − min_margin)``. It implies
  the 16-line test with margin >= ``min_margin`` (so a step the NLP accepts is one
  :func:`graspopt.equilibrium` accepts; ``tests/solvers/test_some_line.py``), and any line may
  take over from the lines that held at the start. Its constraint row ``equilibrium`` reports
  ``g / sin 2λ`` [rad, approximately the margin left beyond ``min_margin``, on the
  conservative side by at most :func:`~graspopt.solvers.nlp.some_line.conservatism` / sin 2λ].
- Three fingers or more, ``"some-line"``: the n-finger model of :mod:`graspopt.contact.wrench`
  as force rows at box corners, with the plan's load (``wrench=``) and ``min_margin``
  (:mod:`graspopt.solvers.nlp.step_forces`; the corners are a parameter of each solve). Its
  rows are ``equilibrium`` (the margin beyond ``min_margin`` [rad]) and ``equilibrium:...``
  (balance, squeeze, grip); a fingers set where no pair holds on its own plans.
- ``"initial-lines"`` (the former rule, kept for comparison): each line that holds at
  ``grasp.q`` becomes two inequalities, one per end X ∈ {A, B}::

      σ_X (w · n_X) / |w|  −  cos λ  ≥  0,       w = p_B,j − p_A,i

  with the interval points ``p = c ± r t1 ± r t2`` in :data:`graspopt.contact.frames.CORNER_SIGNS`
  order, and ``σ_X = sign(w · n_X)`` at the initial grasp (a line that stays inside a
  double-sided cone along a continuous motion cannot change nappe). Every one of them must
  keep holding, which is more than equilibrium needs.

**Redundancy** (``redundancy=``). ``"fixed-beta"`` (the paper's rule, default): β of each finger
is an equality. ``"min-beta-change"``: no β equality; the objective adds
``BETA_WEIGHT Σ_f (β_f − β_f,1)²`` to the joints' squared move, so β stays as close to its
target as the finger allows — exactly fixed β where that is feasible (a four-joint finger has
one free joint after its three position equations), the nearest β otherwise (three-joint
fingers, a finger whose fixed-β solution leaves its joint limits). ``fix_beta=False`` (β neither
fixed nor in the objective) remains.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from itertools import combinations

import casadi as ca
import numpy as np
import pinocchio as pin

from ...contact.cones import LINE_CORNERS, pair_equilibrium
from ...contact.frames import CORNER_SIGNS
from ...contact.materials import SoftContact
from ...errors import InvalidInput
from ...model.grasp import Grasp, check_grasp
from ...model.hand import Hand
from .builder import DEFAULT_TOLERANCE
from .checks import _bounds_pair, _finite, _per_finger, _vector3
from .expressions import _beta_error_sx, _finger_numeric, _finger_sx
from .program import _Program
from .results import StepResult, _Extra
from .some_line import some_line_sx
from .step_forces import MARGIN_WEIGHT, StepForces

#: The rules of :class:`StepProblem`'s two choices (module docstring).
EQUILIBRIUM_RULES = ("some-line", "initial-lines")
REDUNDANCY_RULES = ("fixed-beta", "min-beta-change")

#: Weight of the squared β change against the joints' squared move [rad² per rad²] in
#: ``"min-beta-change"``. Chosen: 100, so that 0.01 rad of β costs as much as a 0.1 rad joint
#: move — β first, the nearest configuration among equal β second.
BETA_WEIGHT = 100.0


@dataclass(frozen=True)
class ConeLine:
    """A line of the 16-line test that holds at the initial grasp, kept inside both cones.

    Attributes:
        finger_a: Fingertip A of the pair.
        finger_b: Fingertip B of the pair.
        line: Line index k = 4 i + j (:data:`graspopt.contact.cones.LINE_CORNERS`).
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

    Constraint names in results: ``position[f]`` [m], ``beta[f]`` [rad] (fixed β),
    ``equilibrium`` [rad] (``"some-line"``) or ``cone[a-b:k]@x`` [rad] (``"initial-lines"``: line
    k of pair (a, b), at fingertip x), ``limit[joint]`` [rad]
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
        restart: Re-seek a failed, far or near-fold answer from more starts
            (:mod:`graspopt.solvers.nlp.program`; :data:`RESTART_MOVE`, :data:`RESTART_FOLD`).
        equilibrium: ``"some-line"`` (default) or ``"initial-lines"`` (module docstring).
        redundancy: ``"fixed-beta"`` (default) or ``"min-beta-change"`` (module docstring).
        min_margin: Least equilibrium margin a step keeps with ``"some-line"`` [rad], in
            [0, λ).
        newton: With ``"ipopt"`` and square equalities (fixed β, four joints a finger), take
            a step by Newton's method where its root is IPOPT's optimum, to round-off
            (:mod:`graspopt.solvers.nlp.newton`; status ``"newton_converged"``).
        wrench: The load of a grasp of three fingers or more, as :func:`graspopt.equilibrium`
            takes it: None (the squeeze), ``"gravity"`` or a ``(6,)`` wrench (a tuple);
            ignored with two fingers (the 16-line test has no load).

    Raises:
        InvalidInput: An unknown solver or QP solver, bad weights or tolerance, a grasp or
            contact of the wrong type.
        FrameNotFound: A grasp finger the hand does not have.

    Attributes:
        fingers: The grasping fingers.
        q_indices: Indices into q of the problem's variables, finger by finger.
        joint_names: Their joint names.
        cone_lines: With ``"initial-lines"``, the lines held inside both cones (empty for one
            finger, when no line holds at the initial grasp, or with ``"some-line"``).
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
        equilibrium: str = "some-line",
        redundancy: str = "fixed-beta",
        min_margin: float = 0.0,
        newton: bool = True,
        wrench: object = None,
    ) -> None:
        check_grasp(hand, grasp)  # a Grasp, of this hand
        if not isinstance(contact, SoftContact):
            raise InvalidInput(
                f"contact: expected a graspopt.contact.materials.SoftContact (see resolve_contact), got "
                f"{type(contact).__name__}"
            )
        if equilibrium not in EQUILIBRIUM_RULES:
            raise InvalidInput(f"equilibrium: expected one of {', '.join(EQUILIBRIUM_RULES)}, got {equilibrium!r}")
        if redundancy not in REDUNDANCY_RULES:
            raise InvalidInput(f"redundancy: expected one of {', '.join(REDUNDANCY_RULES)}, got {redundancy!r}")
        mm = _finite("min_margin", min_margin, " [rad]")
        if not 0.0 <= mm < contact.friction_angle:
            raise InvalidInput(
                f"min_margin: expected a value in [0, {contact.friction_angle:.6f}) rad (the friction angle), "
                f"got {min_margin!r}"
            )
        super().__init__(hand, grasp.fingers, solver, weights, tolerance, jit, qpsol, restart, newton)
        self.grasp = grasp
        self.contact = contact
        self.equilibrium = equilibrium
        self.redundancy = redundancy
        self.min_margin = mm
        self.fix_beta = bool(fix_beta) and redundancy == "fixed-beta"
        nf = len(self.fingers)
        targets = ca.SX.sym("targets", 3 * nf)
        com = ca.SX.sym("com", 3)
        betas = ca.SX.sym("betas", nf)
        lam = ca.SX.sym("lam")
        thr = ca.SX.sym("cos2_threshold")  # cos²(λ − min_margin)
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
        beta_change = []
        if redundancy == "min-beta-change":
            beta_change = [_beta_error_sx(geo[f], com, betas[k]) ** 2 for k, f in enumerate(self.fingers)]
        initial = equilibrium == "initial-lines"
        self.cone_lines: tuple[ConeLine, ...] = (
            self._cone_lines(grasp, contact) if cones and nf >= 2 and initial else ()
        )
        #: The n-finger force rows (three fingers or more, "some-line"), else None.
        self.forces = StepForces(hand, grasp, contact, wrench, mm) if cones and nf >= 3 and not initial else None
        force_params = []
        if self.forces is not None:
            z, fp = self.forces.build([geo[f] for f in self.fingers], com, self._add)
            self._add_variables(z, *self.forces.form.bounds(), self.forces.form.start())
            force_params = [fp]
        elif cones and nf >= 2 and not initial:
            pairs = [(geo[a], geo[b]) for a, b in combinations(self.fingers, 2)]
            g = some_line_sx(pairs, contact.clearance_radius, thr)
            self._add("equilibrium", False, "rad", g, [0.0], [math.inf], g / ca.sin(2.0 * lam))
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
        extra = BETA_WEIGHT * ca.sum1(ca.vertcat(*beta_change)) if beta_change else None
        if self.forces is not None:  # s, the largest margin of the chosen corners (step_forces.py)
            extra = -MARGIN_WEIGHT * self._aux[-1] + (0.0 if extra is None else extra)
        self._finish([targets, com, self._q_prev, betas, lam, thr, *force_params], extra)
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
        corners: object = None,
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
                is warm-started from ``x0`` only; see :mod:`graspopt.solvers.nlp.builder`).
            strict: Raise :class:`~graspopt.errors.SolverFailed` instead of returning a
                failure.
            corners: With the n-finger rows (:attr:`forces`), per finger the corner of its
                clearance box its force acts at (order of
                :data:`graspopt.contact.frames.CORNER_SIGNS`; −1, an idle fingertip, is 0);
                default: :attr:`StepForces.initial_corners`. A failed solve is re-tried once
                with the corners of :func:`graspopt.equilibrium` at the step's joints found
                without the equilibrium rows (:mod:`graspopt.solvers.nlp.step_forces`).

        Returns:
            A :class:`StepResult` (``success`` False on failure; never NaN).

        Raises:
            InvalidInput: Missing/unknown fingers, wrong shapes, non-finite values, θ1 bounds
                with lower > upper, λ outside (0, π/2), corners of the wrong shape or range or
                given to a problem without the n-finger rows.
            SolverFailed: Only with ``strict=True``, when the step fails.
        """
        p, qp, lbx, ubx, extra = self._inputs(targets, com, q_prev, betas, friction_angle, theta1_bounds)
        if self.forces is not None:
            return self.forces.solve(self, p, qp, self._check_x0(x0, qp), lbx, ubx, extra, strict, warm_start, corners)
        if corners is not None:
            raise InvalidInput("corners: only a step of three fingers or more with 'some-line' takes corners")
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
            True when no constraint is violated beyond ``tolerance``. With the n-finger rows
            (:attr:`forces`) the forces are the NLP's own variables: they are solved for with
            the joints held at ``q`` (at the initial corners), and the status is the solver's.

        Raises:
            InvalidInput: As for :meth:`solve`.
        """
        qq = self.hand.check_q(q)
        ref = qq if q_prev is None else q_prev
        p, _, lbx, ubx, extra = self._inputs(targets, com, ref, betas, friction_angle, theta1_bounds)
        if self.forces is not None:  # the forces are variables: solved with the joints held at q
            return self.forces.evaluate(self, qq, p, lbx, ubx, extra)
        return self._result(True, "evaluated", "", qq.copy(), 0, 0.0, p, lbx, ubx, extra, False)

    def _plain_inputs(self, targets: object, com: object, q_prev: object) -> tuple | None:
        """:meth:`_inputs` of a step given as the planner gives it, or None for the full checks.

        The planner's case: a dict of one float64 (3,) array per finger, the same for ``com``, a float64 (nq,)
        ``q_prev``, all finite, no optional argument. The same ``p`` as the full checks, in one
        concatenation and one finiteness test; anything else (including a value the checks
        would refuse, which they then name) goes through them.
        """
        if type(targets) is not dict or len(targets) != len(self.fingers):
            return None
        arrays = [targets.get(f) for f in self.fingers]
        arrays.append(com)
        for a in arrays:
            if type(a) is not np.ndarray or a.dtype != np.float64 or a.shape != (3,):
                return None
        if type(q_prev) is not np.ndarray or q_prev.dtype != np.float64 or q_prev.shape != self.grasp.q.shape:
            return None
        lam = self.contact.friction_angle
        thr = math.cos(max(lam - self.min_margin, 0.0)) ** 2
        p = np.concatenate([*arrays, q_prev, [self.grasp.betas[f] for f in self.fingers], [lam, thr]])
        if not np.isfinite(p).all():
            return None
        return p, q_prev, self._lower, self._upper, []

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
        if betas is None and friction_angle is None and theta1_bounds is None:
            plain = self._plain_inputs(targets, com, q_prev)
            if plain is not None:
                return plain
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
        thr = math.cos(max(lam - self.min_margin, 0.0)) ** 2
        return np.concatenate([tvec, m, qp, bvec, [lam, thr]]), qp, lbx, ubx, extra
