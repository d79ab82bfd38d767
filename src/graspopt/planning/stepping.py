"""A plan's steps with what they share checked and prepared once per plan.

:func:`graspopt.planning.planner.plan` checks its hand, grasp and displacement once; every
step then runs on values it made itself, so a step does no argument checks: the targets of a
fraction of the displacement (:meth:`PlanSteps.at`, the arithmetic of
:meth:`Displacement.fraction` and :meth:`Displacement.apply`), each exact finger's closed form
from the previous configuration (:meth:`PlanSteps.closed_form`: the branch
:func:`graspopt.solvers.closed_form.closed_form` chooses, before its FK check), one
forward-kinematics pass at the step's configuration (:meth:`PlanSteps.frames`: the contact
frames of :func:`graspopt.contact.fingertips.columns_at`), and from that pass's frames the
contacts, the FK check, β (:func:`graspopt.model.grasp.beta_of_floats`) and the equilibrium.

The same numbers as the checked calls, up to the order of three-term dot products (summed
left to right here, by BLAS in numpy): ``tests/planning/test_stepping.py`` compares them.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
import pinocchio as pin

from .. import checks
from ..contact.fingertips import columns_at
from ..model.grasp import Grasp, beta_of_floats, omega_keeping_beta
from ..model.hand import Hand
from ..model.objects import Displacement
from ..solvers.closed_form import closed_form, finger_solver, nearest_branch
from ..solvers.polish import check
from .domain import Theta1Domain

__all__ = ["PlanSteps", "reach_of"]

_TWO_PI = 2.0 * math.pi


class PlanSteps:
    """The constants of one plan's steps (built by the plan; read-only afterwards).

    Args:
        hand: The hand (checked by the plan).
        grasp: The initial grasp (checked by the plan against ``hand``).
        displacement: The displacement (a checked :class:`Displacement`).
        domains: Finger -> analytic θ1 domain, for the fingers that have one.
        closed_form: Whether the steps are solved by the closed form (every grasping finger
            paper-structured).
    """

    def __init__(
        self,
        hand: Hand,
        grasp: Grasp,
        displacement: Displacement,
        domains: Mapping[str, Theta1Domain],
        closed_form: bool,
    ) -> None:
        self.hand = hand
        self.names = tuple(grasp.fingers)
        fingers = [hand.finger(f) for f in self.names]
        self.fingers = fingers
        self.translation = displacement.translation
        self.rotation_vector = displacement.rotation_vector
        self.com0 = grasp.com
        # c − m of each initial contact: the first operation of Displacement.apply, done once
        self.relative0 = [grasp.contacts[f] - grasp.com for f in self.names]
        self.betas = [float(grasp.betas[f]) for f in self.names]
        # (finger, index of θ1 in q, θ1 at the start, domain) of the fingers with a domain
        start = grasp.q.tolist()
        self.domains = [
            (f.name, f.q_indices[0], start[f.q_indices[0]], domains[f.name]) for f in fingers if f.name in domains
        ]
        self.solvers = [finger_solver(hand, f) for f in fingers] if closed_form else []

    def at(self, s: float) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """``(com, targets)`` at the fraction ``s`` of the displacement [m].

        The centre of mass and the initial contacts (finger -> (3,)) moved by
        ``displacement.fraction(s)``, in the arithmetic of :meth:`Displacement.apply`.
        """
        t = self.translation * s
        rotation = self.rotation_at(s)
        m = self.com0
        targets = {f: m + rotation.dot(rel) + t for f, rel in zip(self.names, self.relative0, strict=True)}
        return m + t, targets

    def rotation_at(self, s: float) -> np.ndarray:
        """The object's rotation at the fraction ``s``, ``exp3`` of the rotation vector times s (a fresh (3, 3) array).

        ``rotation.dot(c − m)`` is :meth:`Displacement.apply`'s ``(c − m) @ R.T`` bit for bit
        (the same BLAS product; tested).
        """
        return pin.exp3(self.rotation_vector * s)

    def closed_form(
        self, targets: Mapping[str, np.ndarray], com: np.ndarray, q_prev: np.ndarray
    ) -> tuple[np.ndarray, dict[str, tuple[int, int]], list[int]]:
        """Every finger by the closed form from ``q_prev`` [rad], keeping its β and its reach branch.

        Returns:
            ``(q, branches, unchecked)``: the configuration, finger -> (reach, elbow), and the
            indices of the exact fingers, whose answers wait for the FK check of
            :meth:`checked` (a finger that is not exact is polished and checked by
            :func:`closed_form` here).

        Raises:
            UnreachableTarget, OutsideJointLimits, SolverFailed: as :func:`closed_form`.
        """
        q = q_prev.copy()
        previous = q_prev.tolist()
        m = com.tolist()
        branches = {}
        unchecked = []
        for i, (f, s) in enumerate(zip(self.names, self.solvers, strict=True)):
            target = targets[f]
            c = target.tolist()
            reach = reach_of(s.axes_f, s.base_f, c, previous[s.q_idx[0]])  # θ1 continuity
            omega = omega_keeping_beta(s.axes_f, s.base_f, c, m, self.betas[i], reach)
            if s.exact:
                if not -math.pi <= omega <= math.pi:
                    omega = checks.reduce_angle(omega)
                cols = s.q_cols  # the finger's columns of q: a slice when consecutive
                centre = s.centre(previous[cols] if type(cols) is slice else [previous[j] for j in cols])
                qb, r, e, _ = nearest_branch(s, target, c, omega, centre)
                unchecked.append(i)
            else:
                sol = closed_form(self.hand, f, target, omega, q_near=q).solution
                qb, r, e = sol.q, sol.reach, sol.elbow
            q[s.q_cols] = qb
            branches[f] = (r, e)
        return q, branches, unchecked

    def frames(self, q: np.ndarray) -> list[np.ndarray]:
        """One forward-kinematics pass at ``q`` [rad]: per finger its contact frame's (3, 4) columns c [m], d, n, t2."""
        return columns_at(self.hand, q, self.names)

    def checked(self, frames: list[np.ndarray], targets: Mapping[str, np.ndarray], unchecked: list[int]) -> None:
        """The closed form's FK check of the fingers ``unchecked``, from the frames of the step's pass.

        Raises:
            SolverFailed: a contact further than ``FK_TOLERANCE`` from its target.
        """
        for i in unchecked:
            f = self.names[i]
            c = frames[i][:, 0].tolist()
            check(math.dist(c, targets[f].tolist()), self.fingers[i], targets[f], 0)

    def measures(
        self, frames: list[np.ndarray], com: np.ndarray, q: np.ndarray
    ) -> tuple[dict[str, np.ndarray], dict[str, float], dict[str, bool]]:
        """``(contacts, beta_error, theta1_in_domain)`` of a step at ``q`` from its pass's ``frames``.

        Contacts [m] and β − β at the start [rad, in [−π, π]] per finger, and whether θ1 stays
        in its analytic sub domain, per finger that has one.
        """
        m = com.tolist()
        contacts, beta_error = {}, {}
        for f, cols, beta1 in zip(self.names, frames, self.betas, strict=True):
            c, d, n, _ = cols.T.tolist()
            contacts[f] = np.array(c)
            beta_error[f] = math.remainder(beta_of_floats(c, d, n, m, f) - beta1, _TWO_PI)
        values = q.tolist()
        in_domain = {f: d.sub_contains(values[j] - start) for f, j, start, d in self.domains}
        return contacts, beta_error, in_domain


def reach_of(axes, base, c, theta1):  # noqa: ANN001, ANN201
    """The reach branch (+1 / -1) that keeps θ1 continuous: ``c`` in front of the finger plane at ``theta1``, or behind.

    ``axes``: the finger's e_x, e_y, e_z at θ1 = 0 (world); ``base`` [m]; ``c`` the target [m];
    ``theta1`` the previous θ1 [rad]. The one computation: :meth:`PlanSteps.closed_form` and the
    compiled step (:mod:`graspopt.planning.step_kernel`) call it.
    """
    (x0, x1, x2), (y0, y1, y2), _ = axes
    ct, st = math.cos(theta1), math.sin(theta1)
    b0, b1, b2 = base
    ahead = (c[0] - b0) * (ct * x0 + st * y0) + (c[1] - b1) * (ct * x1 + st * y1)
    return 1 if ahead + (c[2] - b2) * (ct * x2 + st * y2) >= 0.0 else -1
