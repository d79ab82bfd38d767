"""Why a plan stopped: one cause word per plan (``Plan.stopped_because``); the impossibility test.

The first-order test (:func:`first_order_gap`) proves a motion impossible for a finger.

The causes, in :data:`STOP_CAUSES`:

- ``"impossible-motion"``: some grasping finger's contact cannot move the way the object's motion
  carries it, to first order, and never can (:func:`first_order_gap`): its contact Jacobian in its
  independent joints has rank < 3 by structure (fewer than three joints, or planar joints whose
  third singular value is 0 to :data:`RANK_TOLERANCE`), and the contact velocity the motion asks
  for has a part outside the Jacobian's range larger than :data:`GAP_TOLERANCE`. The reachable
  contacts then form a surface or a curve that the target's path leaves at once, whatever the
  planner does.
- ``"joint-limit"``: a position row of the failed step is violated and a joint of that finger
  sits on its limit (within :data:`AT_LIMIT`) at the best point the solver reached.
- ``"workspace-edge"``: a position row is violated with every joint of that finger inside its
  limits: the contact cannot reach the target from there (a stretched or singular finger).
- ``"equilibrium-margin"``: the positions are met but the NLP's equilibrium row is not (no line
  of the 16-line test keeps the asked margin).
- ``"beta"``: only a β row is violated (fixed β without the min-β-change fallback).
- ``"solver"``: no row is violated at the returned point, but the solver did not converge
  (its status, e.g. ``Maximum_Iterations_Exceeded``, is in ``Plan.reason``).
- ``"equilibrium-lost"``: a step was solved but :func:`graspopt.equilibrium` says the grasp no
  longer holds there.
- ``"work-cap"``: the plan spent :data:`graspopt.planning.planner.MAX_FAILED_ATTEMPTS` failed step
  attempts (halvings included) and stopped, bounding the work of one plan.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from ..errors import OutsideJointLimits, UnreachableTarget
from ..model.grasp import Grasp
from ..model.hand import Hand
from ..model.objects import Displacement

__all__ = [
    "AT_LIMIT",
    "GAP_TOLERANCE",
    "RANK_TOLERANCE",
    "STOP_CAUSES",
    "first_order_gap",
    "impossible_fingers",
    "step_cause",
]

STOP_CAUSES = (
    "impossible-motion",
    "joint-limit",
    "workspace-edge",
    "equilibrium-margin",
    "beta",
    "solver",
    "equilibrium-lost",
    "work-cap",
)

#: A joint this close to a limit counts as on it [rad].
AT_LIMIT = 1e-6

#: A contact Jacobian's third singular value below this fraction of its first is structurally
#: zero [-] (planar fingers give ~1e-16; the Allegro's most stretched synthesised grasps 1e-2).
RANK_TOLERANCE = 1e-9

#: The part of the asked contact velocity outside the Jacobian's range, relative to the velocity,
#: above which the motion is impossible for that finger [-]. Chosen: far above the numerical
#: noise of the SVD (1e-15) and below any motion that moves a contact off a plane by 0.1 %.
GAP_TOLERANCE = 1e-3

#: Central-difference step of the contact Jacobian in the independent joints [rad].
_H = 1e-6


def _jacobian(hand: Hand, finger: str, q: np.ndarray) -> np.ndarray:
    """The contact's (3, n) Jacobian in the finger's independent joints [m/rad].

    By central differences of the hand's FK (mimic joints follow their leader there).
    """
    idx = list(hand.finger(finger).q_indices)
    cols = []
    for i in idx:
        qp, qm = q.copy(), q.copy()
        qp[i] += _H
        qm[i] -= _H
        cols.append((hand.contact_points(qp)[finger] - hand.contact_points(qm)[finger]) / (2 * _H))
    return np.stack(cols, axis=1) if cols else np.zeros((3, 0))


def first_order_gap(
    hand: Hand, grasp: Grasp, displacement: Displacement, q: np.ndarray, com: np.ndarray, fraction: float = 0.0
) -> dict[str, float]:
    """Per rank-deficient grasping finger, the part of its asked contact velocity its joints cannot give.

    Relative to that velocity [-], at ``fraction`` of the motion from configuration ``q``. Only
    fingers whose Jacobian is structurally rank-deficient are in the result: fingers of full rank
    can follow any motion to first order.

    The asked velocity of finger f's contact is ``t + ω × (c_f − m)`` (the displacement per unit
    of the motion's fraction; ``c_f`` the contact at ``fraction``, ``m`` the centre ``com`` there).
    """
    out = {}
    step = displacement.fraction(fraction)
    for f in grasp.fingers:
        jac = _jacobian(hand, f, np.asarray(q, dtype=float))
        sv = np.linalg.svd(jac, compute_uv=False) if jac.size else np.zeros(0)
        rank3 = len(sv) >= 3 and sv[2] > RANK_TOLERANCE * max(sv[0], 1e-300)
        if rank3:
            continue
        c = step.apply(grasp.contacts[f], grasp.com)
        v = displacement.translation + np.cross(displacement.rotation_vector, c - com)
        nv = float(np.linalg.norm(v))
        if nv == 0.0:
            continue
        if jac.size:
            sol, *_ = np.linalg.lstsq(jac, v, rcond=None)
            gap = float(np.linalg.norm(jac @ sol - v)) / nv
        else:
            gap = 1.0
        out[f] = gap
    return out


def impossible_fingers(gaps: dict[str, float]) -> list[str]:
    """The fingers whose gap exceeds :data:`GAP_TOLERANCE`."""
    return [f for f, g in gaps.items() if g > GAP_TOLERANCE]


def _names(violated: Iterable[str], head: str) -> list[str]:
    return [n[len(head) + 1 : -1] for n in violated if n.startswith(head + "[")]


def step_cause(hand: Hand, outcome: object) -> str:
    """The cause word of one failed step from its outcome (a StepResult, or the closed form's exception)."""
    if isinstance(outcome, UnreachableTarget):
        return "workspace-edge"
    if isinstance(outcome, OutsideJointLimits):
        return "joint-limit"
    violated = tuple(getattr(outcome, "violated", ()))
    q = getattr(outcome, "q", None)
    positions = _names(violated, "position")
    if positions:
        if q is not None:
            for f in positions:
                idx = list(hand.finger(f).q_indices)
                if np.any(q[idx] <= hand.lower[idx] + AT_LIMIT) or np.any(q[idx] >= hand.upper[idx] - AT_LIMIT):
                    return "joint-limit"
        return "workspace-edge"
    if any(n.startswith("limit[") for n in violated):
        return "joint-limit"
    if any(n == "equilibrium" or n.startswith(("cone[", "equilibrium:")) for n in violated):
        return "equilibrium-margin"
    if _names(violated, "beta"):
        return "beta"
    return "solver"
