"""Every closed-form answer checked by forward kinematics, and polished on the true model.

The closed form (:mod:`graspopt.solvers.closed_form`) solves a finger's *nominal* paper
structure. For an exact finger that is the finger itself and the answer is exact to round-off;
for a finger whose axes are parallel only to within
:data:`~graspopt.model.structure.AXIS_ANGLE_TOLERANCE` (a URDF writing ``1.5707`` for π/2) it
is a start ~1e-4 rad away. Here, on Pinocchio's model of the finger:

- :func:`fk_residual` measures how far the answer's contact point is from its target [m];
- :func:`polish` runs Newton steps on the 4-D task (contact point [m], distal angle ω [rad],
  Jacobian by central differences) from the closed-form answer until the contact is within
  :data:`POLISH_TOLERANCE` of the target and ω within the same number in radians, at most
  :data:`MAX_NEWTON_STEPS` steps.

An answer further than :data:`FK_TOLERANCE` from its target after this is not returned as a
success (:class:`~graspopt.errors.SolverFailed`). Pinocchio ``Data`` is one per thread and hand.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from ..errors import SolverFailed
from ..model.hand import Finger, Hand
from ..model.structure import PaperFinger

__all__ = ["FK_TOLERANCE", "MAX_NEWTON_STEPS", "POLISH_TOLERANCE", "check", "fk_residual", "polish"]

#: Largest FK distance [m] between a returned closed-form answer's contact point and its
#: target: 1 nm, ~10^7 times the round-off of an exact answer (~1e-16 m) and 10^4 times the
#: polished one's.
FK_TOLERANCE = 1e-9

#: Where Newton stops: contact within 1e-12 m of the target, ω within 1e-12 rad.
POLISH_TOLERANCE = 1e-12

#: Most Newton steps: from the ~1e-4 rad of a rounded URDF, quadratic convergence reaches
#: 1e-12 in 3–4 steps; 8 leaves room for a start near a singular configuration.
MAX_NEWTON_STEPS = 8

#: Central-difference step for the Jacobian [rad]: its error (~h² |q'''|, 1e-14) is far below
#: what Newton needs (it only slows convergence, never moves the fixed point).
_H = 1e-7


def _task(hand: Hand, finger: Finger, pf: PaperFinger, q: np.ndarray, data: pin.Data) -> tuple[np.ndarray, float]:
    """Contact point [m] and distal angle ω [rad] of ``finger`` at the hand configuration ``q``."""
    pin.framesForwardKinematics(hand.model, data, q)
    c = np.array(data.oMf[finger.contact_frame_id].translation)
    rot = data.oMi[finger.joint_ids[0]].rotation
    d = c - data.oMi[finger.distal_joint].translation
    return c, math.atan2(float(d @ (rot @ pf.e_z)), float(d @ (rot @ pf.e_x)))


def fk_residual(hand: Hand, finger: Finger, q: np.ndarray, point: np.ndarray) -> float:
    """Distance [m] from ``point`` to the finger's contact point at the hand configuration ``q`` (Pinocchio FK)."""
    data = hand.data()  # this thread's (graspopt.model.hand.Hand.data)
    pin.forwardKinematics(hand.model, data, q)
    # updateFramePlacement returns the placement: reading data.oMf[i] copies a proxy (4 us here).
    c = pin.updateFramePlacement(hand.model, data, finger.contact_frame_id).translation
    return math.dist(c.tolist(), point.tolist())


def polish(
    hand: Hand, finger: Finger, pf: PaperFinger, q: np.ndarray, point: np.ndarray, omega: float
) -> tuple[np.ndarray, float, int]:
    """Newton steps on Pinocchio's model from the closed-form answer ``q`` (the whole hand's).

    Args:
        hand: The hand.
        finger: The finger (its joints are the unknowns).
        pf: Its paper structure (for ω's axes).
        q: Hand configuration holding the closed-form answer [rad]; not modified.
        point: Target contact point, world frame [m].
        omega: Target distal angle [rad].

    Returns:
        ``(q, residual, steps)``: the polished configuration, its contact point's distance
        from ``point`` [m], and the Newton steps taken.
    """
    data = hand.data()  # this thread's (graspopt.model.hand.Hand.data)
    idx = list(finger.q_indices)
    x = np.array(q, dtype=float)

    def error(qq: np.ndarray) -> np.ndarray:
        c, w = _task(hand, finger, pf, qq, data)
        return np.array([*(c - point), math.remainder(w - omega, 2.0 * math.pi)])

    r = error(x)
    steps = 0
    while steps < MAX_NEWTON_STEPS and not (
        np.linalg.norm(r[:3]) <= POLISH_TOLERANCE and abs(r[3]) <= POLISH_TOLERANCE
    ):
        jac = np.empty((4, len(idx)))
        for k, i in enumerate(idx):
            plus, minus = x.copy(), x.copy()
            plus[i] += _H
            minus[i] -= _H
            diff = error(plus) - error(minus)
            diff[3] = math.remainder(diff[3], 2.0 * math.pi)
            jac[:, k] = diff / (2.0 * _H)
        x[idx] -= np.linalg.lstsq(jac, r, rcond=None)[0]
        r = error(x)
        steps += 1
    return x, float(np.linalg.norm(r[:3])), steps


def check(residual: float, finger: Finger, point: np.ndarray, steps: int) -> None:
    """Raise :class:`SolverFailed` unless ``residual`` [m] is within :data:`FK_TOLERANCE`."""
    if not residual <= FK_TOLERANCE:
        raise SolverFailed(
            "fk-check-failed",
            (
                f"contact of finger {finger.name!r} within {FK_TOLERANCE:g} m of its target "
                f"{np.round(point, 9).tolist()} m: it misses by {residual:.3g} m after {steps} Newton steps on the "
                "true model; solve it with the NLP (solver='casadi')",
            ),
        )
