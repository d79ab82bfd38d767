"""The θ1 domain: how far the out-of-plane joint may turn (problem 2, Tables I and II).

Two methods, two semantics (model.md, "The θ1 domain"):

- **Analytic** (the paper's): in the plane perpendicular to the finger's yaw axis (the
  paper's XY plane), each line that holds the initial grasp makes a signed angle γ_i with the
  pad normal N. Turning θ1 by δ turns N by δ about the yaw axis, so the line stays in the
  finger's friction cone while ``|γ_i − δ| <= λ``: per line ``δ ∈ [γ_i − λ, γ_i + λ]``.
  The **sub domain** (intersection over the holding lines) keeps the initial grasp
  equilibrium — every line that held still holds; the **main domain** (union) keeps some
  equilibrium — at least one of them still holds. In the paper's start the corner lines have
  γ ∈ {−γ0, 0, +γ0}, γ0 = atan(2r/d): main = ±(λ + γ0), sub = ±(λ − γ0). The formula assumes
  that the contact does not move while θ1 turns and that only the finger's cone matters.
- **Continuation** (:func:`continuation_domain`): turns θ1 in small steps, re-solves the
  finger's other joints so that its contact stays on the object's surface with β fixed
  (:class:`graspopt.solvers.nlp.FingerProblem`), re-tests the 16 lines with the new contact points
  and normals, and bisects the boundary. It accounts for what the formula neglects: the
  contact's sideways travel over the object and the other finger's cone.

All angles are relative to θ1 at the initial grasp [rad].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..contact.cones import pair_equilibrium
from ..contact.fingertips import contact_frames
from ..contact.materials import Material, SoftContact, resolve_contact
from ..errors import InvalidInput
from ..model.grasp import Grasp, check_grasp, grasping_finger
from ..model.hand import Hand

__all__ = ["Theta1Domain", "analytic_domain", "line_gammas"]


@dataclass(frozen=True)
class Theta1Domain:
    """A θ1 domain of one finger, relative to its θ1 at the initial grasp.

    Attributes:
        finger: The finger whose θ1 turns.
        method: ``"analytic"`` or ``"continuation"``.
        sub: ``(lo, hi)`` keeping the initial grasp equilibrium [rad], or None if empty.
        main: ``(lo, hi)`` keeping some equilibrium [rad], or None if empty.
        gammas: The holding lines' γ_i [rad] (analytic), empty for continuation.
        friction_angle: λ [rad].
    """

    finger: str
    method: str
    sub: tuple[float, float] | None
    main: tuple[float, float] | None
    gammas: tuple[float, ...]
    friction_angle: float

    def sub_contains(self, delta: float, tol: float = 1e-12) -> bool:
        """Whether a θ1 change ``delta`` [rad] lies in the sub domain."""
        return self.sub is not None and bool(self.sub[0] - tol <= delta <= self.sub[1] + tol)

    def main_contains(self, delta: float, tol: float = 1e-12) -> bool:
        """Whether a θ1 change ``delta`` [rad] lies in the main domain."""
        return self.main is not None and bool(self.main[0] - tol <= delta <= self.main[1] + tol)


def _partner(grasp: Grasp, finger: str) -> str:
    others = [f for f in grasp.fingers if f != finger]
    if not others:
        raise InvalidInput(f"finger {finger!r}: the θ1 domain needs a second grasping finger, got {grasp.fingers}")
    return others[0]


def line_gammas(
    hand: Hand, grasp: Grasp, contact: SoftContact, finger: str, other: str | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """γ_i of the 16 lines and which hold, at the initial grasp.

    γ_i is the signed angle, about the finger's yaw axis, from the pad normal N to the line
    (from this finger's interval point to the other's), both projected onto the plane
    perpendicular to the yaw axis [rad].

    Returns:
        ``(gamma (16,), holding (16,) bool)``.
    """
    other = _partner(grasp, finger) if other is None else other
    frames = contact_frames(hand, grasp.q, (finger, other))
    eq = pair_equilibrium(frames[finger], frames[other], contact.friction_coefficient, contact.clearance_radius)
    _, _, e_z = hand.finger_axes(finger, grasp.q)
    d = eq.differences - np.outer(eq.differences @ e_z, e_z)
    n = frames[finger].normal
    n = n - (n @ e_z) * e_z
    gamma = np.arctan2(np.cross(n, d) @ e_z, d @ n)
    return gamma, np.asarray(eq.holding)


def analytic_domain(
    hand: Hand, grasp: Grasp, material: str | Material | SoftContact, finger: str, other: str | None = None
) -> Theta1Domain:
    """The paper's analytic θ1 domain of ``finger`` at the initial grasp (module docstring).

    Raises:
        UnsupportedFingerStructure: the finger has no yaw joint of the paper's structure.
        InvalidInput: the grasp has no second finger, a finger that is not grasping, a grasp
            of another hand.
    """
    check_grasp(hand, grasp)
    contact = resolve_contact(material)
    lam = contact.friction_angle
    name = grasping_finger(hand, grasp, finger)
    other = None if other is None else grasping_finger(hand, grasp, other, "other")
    gamma, holding = line_gammas(hand, grasp, contact, name, other)
    g = gamma[holding]
    if g.size == 0:
        return Theta1Domain(finger, "analytic", None, None, (), lam)
    lo_sub, hi_sub = float(g.max() - lam), float(g.min() + lam)
    sub = (lo_sub, hi_sub) if lo_sub <= hi_sub else None
    main = (float(g.min() - lam), float(g.max() + lam))
    return Theta1Domain(finger, "analytic", sub, main, tuple(float(x) for x in g), lam)


def paper_half_widths(contact: SoftContact, distance: float) -> tuple[float, float]:
    """The closed forms of the paper's start: ``(λ − γ0, λ + γ0)``, γ0 = atan(2r/d) [rad]."""
    g0 = math.atan2(2.0 * contact.clearance_radius, distance)
    return contact.friction_angle - g0, contact.friction_angle + g0
