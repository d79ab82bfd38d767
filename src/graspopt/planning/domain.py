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
  (a) that the contact does not move while θ1 turns (then the partner's cone test does not
  change either, so only the finger's cone matters), and (b) that the pad normal and the lines
  lie in the plane perpendicular to the yaw axis, so that the projected angle γ_i − δ is the
  true angle between the turned normal and the line. :class:`AnalyticPremise` measures both at
  the grasp: how far the normal and the lines leave that plane (``normal_tilt``,
  ``line_tilt``) and how far the contact sits from the yaw axis (``lever``: the contact's
  sideways travel is ``lever·δ``). At the paper's start the tilts are 0 (normal) and γ0-sized
  (lines) and the lever is 40 mm. At a synthesised grasp on a real hand (the Allegro) the yaw
  axis is the abduction axis, which runs nearly along the pad normal (tilt ≈ 80°): the
  projection is then degenerate, turning θ1 mostly slides the contact instead of turning the
  normal, and the formula's numbers mean nothing — :attr:`Theta1Domain.applicable` is False
  and only the continuation answers.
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

__all__ = [
    "ANALYTIC_MAX_TILT",
    "CONTAINS_TOLERANCE",
    "AnalyticPremise",
    "Theta1Domain",
    "analytic_domain",
    "analytic_premise",
    "line_gammas",
]

#: Largest tilt [rad] of the pad normal or of a holding line out of the plane perpendicular to
#: the yaw axis for which :func:`analytic_domain` is called applicable (15°). With a tilt τ the
#: planar angle that the formula compares with λ and the true 3D angle differ by a factor of up
#: to 1/cos τ (3.5 % at 15°, about 1.2° on a 35° cone half-angle): small beside the formula's
#: own neglect of the contact's travel (the paper's start: analytic ±42° vs continuation ±23.8°).
ANALYTIC_MAX_TILT = math.radians(15.0)
#: Slack of :meth:`Theta1Domain.sub_contains` / ``main_contains`` at a domain's ends [rad]
#: (the round-off of a domain end computed by the formula or by continuation).
CONTAINS_TOLERANCE = 1e-12


@dataclass(frozen=True)
class AnalyticPremise:
    """How well a grasp meets the premises of the paper's θ1 formula (module docstring).

    Attributes:
        normal_tilt: Angle of the pad normal out of the plane perpendicular to the yaw axis [rad].
        line_tilt: Largest such angle over the holding lines [rad] (0 with none).
        lever: Distance of the contact from the yaw axis [m]; the contact travels ``lever·δ``
            while θ1 turns by δ, which the formula neglects.
    """

    normal_tilt: float
    line_tilt: float
    lever: float

    @property
    def applicable(self) -> bool:
        """Whether both tilts are within :data:`ANALYTIC_MAX_TILT`."""
        return self.normal_tilt <= ANALYTIC_MAX_TILT and self.line_tilt <= ANALYTIC_MAX_TILT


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
        premise: The analytic formula's premises at the grasp (analytic only, else None).
    """

    finger: str
    method: str
    sub: tuple[float, float] | None
    main: tuple[float, float] | None
    gammas: tuple[float, ...]
    friction_angle: float
    premise: AnalyticPremise | None = None

    @property
    def applicable(self) -> bool:
        """False for an analytic domain whose premises fail (:class:`AnalyticPremise`); else True."""
        return self.premise is None or self.premise.applicable

    def sub_contains(self, delta: float, tol: float = CONTAINS_TOLERANCE) -> bool:
        """Whether a θ1 change ``delta`` [rad] lies in the sub domain."""
        return self.sub is not None and bool(self.sub[0] - tol <= delta <= self.sub[1] + tol)

    def main_contains(self, delta: float, tol: float = CONTAINS_TOLERANCE) -> bool:
        """Whether a θ1 change ``delta`` [rad] lies in the main domain."""
        return self.main is not None and bool(self.main[0] - tol <= delta <= self.main[1] + tol)


def _partner(grasp: Grasp, finger: str) -> str:
    others = [f for f in grasp.fingers if f != finger]
    if not others:
        raise InvalidInput(f"finger {finger!r}: the θ1 domain needs a second grasping finger, got {grasp.fingers}")
    return others[0]


def _lines(hand: Hand, grasp: Grasp, contact: SoftContact, finger: str, other: str) -> tuple:
    """The pair's frames, its equilibrium at the grasp and the finger's yaw axis (world)."""
    frames = contact_frames(hand, grasp.q, (finger, other))
    eq = pair_equilibrium(frames[finger], frames[other], contact.friction_coefficient, contact.clearance_radius)
    _, _, e_z = hand.finger_axes(finger, grasp.q)
    return frames, eq, e_z


def _gammas(frames: dict, eq: object, e_z: np.ndarray, finger: str) -> np.ndarray:
    d = eq.differences - np.outer(eq.differences @ e_z, e_z)
    n = frames[finger].normal
    n = n - (n @ e_z) * e_z
    return np.arctan2(np.cross(n, d) @ e_z, d @ n)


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
    frames, eq, e_z = _lines(hand, grasp, contact, finger, other)
    return _gammas(frames, eq, e_z, finger), np.asarray(eq.holding)


def _tilt(v: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """Angle of the rows of ``v`` out of the plane perpendicular to the unit ``axis`` [rad]."""
    v = np.atleast_2d(v)
    s = np.abs(v @ axis) / np.linalg.norm(v, axis=1)
    return np.arcsin(np.minimum(s, 1.0))  # |s| <= 1 up to rounding; 1 + 1e-16 is still 90°


def _premise(hand: Hand, grasp: Grasp, frames: dict, eq: object, e_z: np.ndarray, finger: str) -> AnalyticPremise:
    holding = np.asarray(eq.holding)
    lines = eq.differences[holding]
    line_tilt = float(_tilt(lines, e_z).max()) if lines.shape[0] else 0.0
    joint = hand.model.names[hand.finger(finger).joint_ids[0]]
    origin = hand.frame_placement(joint, grasp.q).translation
    arm = frames[finger].point - origin
    lever = float(np.linalg.norm(arm - (arm @ e_z) * e_z))
    return AnalyticPremise(float(_tilt(frames[finger].normal, e_z)[0]), line_tilt, lever)


def analytic_premise(
    hand: Hand, grasp: Grasp, material: str | Material | SoftContact, finger: str, other: str | None = None
) -> AnalyticPremise:
    """The premises of the paper's θ1 formula at ``grasp`` (:class:`AnalyticPremise`).

    Raises:
        UnsupportedFingerStructure: the finger has no yaw joint of the paper's structure.
        InvalidInput: as :func:`analytic_domain`.
    """
    check_grasp(hand, grasp)
    contact = resolve_contact(material)
    name = grasping_finger(hand, grasp, finger)
    other = _partner(grasp, name) if other is None else grasping_finger(hand, grasp, other, "other")
    frames, eq, e_z = _lines(hand, grasp, contact, name, other)
    return _premise(hand, grasp, frames, eq, e_z, name)


def analytic_domain(
    hand: Hand, grasp: Grasp, material: str | Material | SoftContact, finger: str, other: str | None = None
) -> Theta1Domain:
    """The paper's analytic θ1 domain of ``finger`` at the initial grasp (module docstring).

    The result carries the formula's :class:`AnalyticPremise`; where it fails
    (``result.applicable`` is False: the yaw axis is far from perpendicular to the pad normal
    or the lines, as on the Allegro) the numbers are the formula's, not the hand's: use
    :func:`graspopt.planning.continuation.continuation_domain`.

    Raises:
        UnsupportedFingerStructure: the finger has no yaw joint of the paper's structure.
        InvalidInput: the grasp has no second finger, a finger that is not grasping, a grasp
            of another hand.
    """
    check_grasp(hand, grasp)
    contact = resolve_contact(material)
    lam = contact.friction_angle
    name = grasping_finger(hand, grasp, finger)
    other = _partner(grasp, name) if other is None else grasping_finger(hand, grasp, other, "other")
    frames, eq, e_z = _lines(hand, grasp, contact, name, other)
    premise = _premise(hand, grasp, frames, eq, e_z, name)
    holding = np.asarray(eq.holding)
    g = _gammas(frames, eq, e_z, name)[holding]
    if g.size == 0:
        return Theta1Domain(finger, "analytic", None, None, (), lam, premise)
    lo_sub, hi_sub = float(g.max() - lam), float(g.min() + lam)
    sub = (lo_sub, hi_sub) if lo_sub <= hi_sub else None
    main = (float(g.min() - lam), float(g.max() + lam))
    return Theta1Domain(finger, "analytic", sub, main, tuple(float(x) for x in g), lam, premise)


def paper_half_widths(contact: SoftContact, distance: float) -> tuple[float, float]:
    """The closed forms of the paper's start: ``(λ − γ0, λ + γ0)``, γ0 = atan(2r/d) [rad]."""
    g0 = math.atan2(2.0 * contact.clearance_radius, distance)
    return contact.friction_angle - g0, contact.friction_angle + g0
