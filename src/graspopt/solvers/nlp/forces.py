"""The n-finger equilibrium as NLP rows: fingertip forces at box corners, inside shrunk pyramids.

:class:`ForceEquilibrium` is the equilibrium constraint of the synthesis NLP
(:class:`~graspopt.planning.synthesis.problem.SynthesisNLP`, ``equilibrium=``) for three and four
fingers (and for two fingers against a wrench). It lives with the solvers (it was
``planning/synthesis/nfinger.py``) so that the planner's step NLP can use the same rows. It writes issue 11's model
(:mod:`graspopt.contact.wrench`) with the forces as decision variables, so that a point the NLP
accepts is a solution of the model that :func:`graspopt.equilibrium` then confirms.

Formulation
-----------
Per fingertip i, with its contact frame ``(c_i, n_i, t1_i, t2_i)`` (CasADi expressions of the
joints: :mod:`graspopt.solvers.nlp.expressions`; ``t1`` the distal direction, ``t2 = n × t1``,
the frame of :mod:`graspopt.contact.frames`), new variables are ``α_ij >= 0`` (j = 0..E−1,
E = :data:`EDGES`) and one ``s`` (the margin [rad]) for the whole grasp; θ = λ − s::

    f_i = Σ_j α_ij g_ij,   g_ij = cos θ n_i + sin θ (cos φ_j t1_i + sin φ_j t2_i),   φ_j = 2π j / E
    p_i = c_i + r (σ_i1 t1_i + σ_i2 t2_i)                    σ_i a corner of the box (a parameter)
    Σ_i f_i + F = 0                                          force balance [N]
    Σ_i (p_i − m) × f_i = 0                                  torque balance about the centre m
    no load:   Σ_i n_i·f_i = 1,       n_i·f_i >= ς / n       (scale-free squeeze)
    a load F:  ς F_grip / n <= n_i·f_i <= F_grip             (the grip bound of issue 11)
    u_i · f_i >= cos θ |f_i|,   u_i = unit(m − c_i)              also inside the cone about the surface normal
    m_min + guard <= s <= λ
    |c_i − c_j| >= 2 ρ_max                                   contacts apart (ρ the fingertip radius)

F is the external force: 0, or the object's weight ``m g ĝ`` at its centre (then its torque about
m is 0, and the torque row is the world-origin balance of :mod:`graspopt.contact.wrench`
rewritten about m). The point is bilinear in the joints and the force (a torque ``(p − m) × f``):
fine in an NLP. The rows are scaled by the grip force (forces) and the sphere's radius (torques).
The measure's margin term is ``s / λ``.

Where it is exact, and where conservative
-----------------------------------------
- **The same cones as** :func:`~graspopt.contact.wrench.wrench_equilibrium`: the E-edge inscribed
  pyramid with the same generators (same φ_j, same t1, t2; E = its ``DEFAULT_EDGES``). At the
  NLP's solution, ``(α, θ)`` is a feasible point of that model's LP for the corner choice σ, so
  its branch and bound (exact over corner choices up to its tolerance) finds θ* <= θ: the
  margin it reports is >= s − tolerance. :data:`GUARD` keeps the confirmed margin >= ``m_min``.
  The inscribed pyramid is itself inside the round cone (low by <= 0.22° at 35°, see
  :mod:`graspopt.contact.wrench`).
- **One fixed corner per fingertip** (σ_i, chosen per start): :func:`graspopt.equilibrium`
  searches every corner choice, so it can only find more. Conservative against the model by the
  corner choice only; the joints and the object move so that the chosen corners work. (Points
  free inside the box would be a relaxation — the continuous box holds more than its four
  corners — and could accept what the model refuses, as the two-finger NLP's docstring notes.)
- **Both cones.** The model's cone is about the pad normal n_i; the object's inward surface
  normal u_i is the contact normal of a round fingertip on a sphere, and the facing tolerance
  lets the two differ by up to 25° (:data:`~graspopt.planning.synthesis.sets.SET_FACING_TOLERANCE`).
  Each force must lie in both cones (a smooth row, ``sqrt(|f|² + ε²)`` for |f|). Without the
  second, pads tilted against each other "held" a 500 mm sphere by three fingertips pushing
  sideways (seen on the Allegro). Conservative: the model has only the first.
- **Every fingertip presses** with at least ``ς/n`` of the squeeze (ς = :data:`MIN_SHARE`), so a
  three-finger grasp is not a pinch with an idle finger; the model has no such row, so this is
  conservative too.
- **Contacts apart:** two fingertips of radius ρ that touch the object less than 2ρ apart
  would overlap (:func:`least_apart`). The two-finger NLP keeps them a half-width apart
  instead, against a near-zero corner line of the 16-line test; here no such line exists (each
  fingertip presses into the object inside its own cone), and a half-width is more than the
  Allegro's index and middle fingers can keep on a 60 mm sphere with their pads facing it
  (measured: 0 of 6 starts feasible at 30 mm, 4 of 6 at 28 mm).
- **Scale:** without a load the model is homogeneous and the normalisation loses nothing; with a
  load the grip bound is the model's own.

So "the NLP's rows hold" implies "``equilibrium()`` holds with margin >= m_min"; the converse
fails only where the model's solution needs another corner choice or an idle fingertip
(``tests/planning/test_synthesis_nfinger.py`` checks both directions on seeded grasps).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import casadi as ca
import numpy as np

from ...contact.frames import CORNER_SIGNS
from ...contact.materials import SoftContact
from ...contact.wrench import DEFAULT_EDGES

__all__ = ["EDGES", "GUARD", "MIN_SHARE", "START_MARGIN", "ForceEquilibrium", "least_apart"]

#: Generators per cone: the same pyramid as :func:`graspopt.contact.wrench.wrench_equilibrium`.
EDGES = DEFAULT_EDGES
#: Extra margin the NLP keeps above ``min_margin`` [rad], so that :func:`graspopt.equilibrium`
#: confirms ``margin >= min_margin``. Chosen: 2e-4 rad (0.011°), far above the rows' accept
#: tolerance (1e-8, :data:`~graspopt.planning.synthesis.synthesize.ACCEPT_TOLERANCE`) and the
#: model's own tolerance (:data:`~graspopt.contact.wrench.DEFAULT_TOLERANCE`), and small against
#: any margin that matters.
GUARD = 2e-4
#: Least share of the squeeze per fingertip, as a fraction of an equal share [-]. Chosen: 1/4 —
#: every finger of a tripod presses with at least 1/12 of the squeeze (no idle finger), and the
#: force distribution stays free enough that the cones decide, not this row.
MIN_SHARE = 0.25
#: The margin the NLP's ``s`` starts at [rad] (about 6°; IPOPT moves it).
START_MARGIN = 0.1


def least_apart(tip_radii: Sequence[float]) -> float:
    """The least distance between two contacts [m]: twice the largest fingertip radius ρ [m]."""
    return 2.0 * float(max(tip_radii))


_PHI = 2.0 * math.pi * np.arange(EDGES) / EDGES


class ForceEquilibrium:
    """The n-finger equilibrium rows of the synthesis NLP (module docstring).

    Args:
        n: The number of fingertips (>= 2).
        loaded: Whether an external force acts (the weight); without it, the scale-free squeeze.
        share: Least share of the squeeze per fingertip, as a fraction of an equal share [-]
            (default :data:`MIN_SHARE`; 0 lets a fingertip idle, as the model does).
        surface: Add the rows "inside the cone about the surface normal" (a sphere's inward
            normal at the contact; default True). Without them, and with ``share=0``, the rows at
            fixed corners are exactly the model's LP at those corners.
        apart: Add the "contacts apart" rows (default True).
        moment: Add a parameter: an external torque about the object's centre [N m] (default
            False: the load acts at the centre, the weight).

    The NLP calls :meth:`build` once while it is built; the caller appends :meth:`values` to the
    NLP's parameters per solve. The synthesis uses the defaults; the planner's step
    (:mod:`graspopt.solvers.nlp.step_forces`) ``share=0, surface=False, apart=False, moment=True``.
    """

    def __init__(
        self,
        n: int,
        loaded: bool,
        *,
        share: float = MIN_SHARE,
        surface: bool = True,
        apart: bool = True,
        moment: bool = False,
    ) -> None:
        self.n = int(n)
        self.loaded = bool(loaded)
        self.share = float(share)
        self.surface = bool(surface)
        self.apart = bool(apart)
        self.moment = bool(moment)
        self.n_variables = self.n * EDGES + 1

    @property
    def key(self) -> tuple:
        """What distinguishes one built form from another (for the NLP cache)."""
        return ("forces", self.n, self.loaded, EDGES, self.share, self.surface, self.apart, self.moment)

    def build(self, geo: Sequence, m: ca.SX, size: ca.SX, add: Callable) -> tuple[ca.SX, ca.SX, ca.SX]:
        """Add the rows through ``add(name, expr, lower, upper)``; returns (margin / λ, variables, parameters).

        Args:
            geo: Per fingertip its contact geometry (``c``, ``n``, ``d`` = t1, ``t2``), CasADi.
            m: The object's centre [m] (CasADi).
            size: The sphere's radius [m] (CasADi parameter): the torque rows' scale.
            add: The NLP's row adder.
        """
        n = self.n
        alpha = ca.SX.sym("alpha", n * EDGES)
        s = ca.SX.sym("margin")
        lam = ca.SX.sym("lambda")
        r = ca.SX.sym("r")
        sigma = ca.SX.sym("corner", 2 * n)
        scale = ca.SX.sym("grip")  # 1 without a load, F_grip [N] with one
        load = ca.SX.sym("load", 3)  # the external force [N] (0 without a load)
        floor = ca.SX.sym("least_margin")  # m_min + GUARD [rad]
        apart = ca.SX.sym("apart")  # least distance between two contacts [m]
        extra = ca.SX.sym("moment", 3 if self.moment else 0)  # external torque about m [N m]
        theta = lam - s
        cos_t, sin_t = ca.cos(theta), ca.sin(theta)
        cphi, sphi = ca.DM(np.cos(_PHI)), ca.DM(np.sin(_PHI))
        force = load
        torque = extra if self.moment else ca.SX.zeros(3)
        normals = []
        for i, g in enumerate(geo):
            a = alpha[i * EDGES : (i + 1) * EDGES]
            total = ca.sum1(a)
            f = cos_t * total * g.n + sin_t * (ca.dot(cphi, a) * g.d + ca.dot(sphi, a) * g.t2)
            p = g.c + r * (sigma[2 * i] * g.d + sigma[2 * i + 1] * g.t2)
            force = force + f
            torque = torque + ca.cross(p - m, f)
            normals.append(cos_t * total)  # n_i · f_i (n ⟂ t1, t2)
            if self.surface:
                inward = (m - g.c) / ca.norm_2(m - g.c)  # the object's inward normal at the contact
                spread = ca.sqrt(ca.dot(f, f) + (1e-9 * scale) ** 2)
                add(f"contact_cone[{i}]", (ca.dot(f, inward) - cos_t * spread) / scale, 0.0)
        for i, nf in enumerate(normals):
            add(f"press[{i}]", nf / scale - self.share / n, 0.0, 1.0 if self.loaded else math.inf)
        for k, axis in enumerate("xyz"):
            add(f"force[{axis}]", force[k] / scale, 0.0, 0.0)
        for k, axis in enumerate("xyz"):
            add(f"torque[{axis}]", torque[k] / (scale * size), 0.0, 0.0)
        if not self.loaded:
            add("squeeze", ca.sum1(ca.vertcat(*normals)) - 1.0, 0.0, 0.0)
        for i in range(n if self.apart else 0):
            for j in range(i + 1, n):
                w = geo[j].c - geo[i].c
                add(f"apart[{i},{j}]", (ca.dot(w, w) - apart**2) / size**2, 0.0)
        add("margin", s - floor, 0.0)
        add("cone", theta, 0.0)
        return s / lam, ca.vertcat(alpha, s), ca.vertcat(lam, r, sigma, scale, load, floor, apart, extra)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Bounds of the form's variables ``(α, s)``: α >= 0, s in [0, π/2]."""
        lo = np.zeros(self.n_variables)
        hi = np.full(self.n_variables, math.inf)
        hi[-1] = math.pi / 2
        return lo, hi

    def start(self) -> np.ndarray:
        """A start of ``(α, s)``: equal shares of the unit squeeze along every generator."""
        alpha = np.full(self.n * EDGES, 1.0 / (self.n * EDGES * math.cos(0.5)))
        return np.concatenate([alpha, [START_MARGIN]])

    def values(
        self,
        contact: SoftContact,
        corners: Sequence[int],
        min_margin: float,
        grip: float = 1.0,
        load: np.ndarray | None = None,
        apart: float = 0.0,
        *,
        friction_angle: float | None = None,
        moment: np.ndarray | None = None,
    ) -> np.ndarray:
        """The form's parameters: λ, r, the corner signs, the scale, the load [N], the least margin.

        Args:
            contact: The soft contact (μ, r).
            corners: Per fingertip its corner index (order of
                :data:`graspopt.contact.frames.CORNER_SIGNS`).
            min_margin: Least margin [rad].
            grip: The grip force F_grip [N] with a load (ignored without one: the scale is 1).
            load: The external force [N] ``(3,)`` (None without a load).
            apart: The least distance between two contacts [m] (:func:`least_apart`).
            friction_angle: λ [rad] (default: the contact's).
            moment: With ``moment=True``, the external torque about the object's centre [N m]
                ``(3,)`` (None: 0).
        """
        signs = CORNER_SIGNS[np.asarray(corners, dtype=int)].reshape(-1)
        f = np.zeros(3) if load is None else np.asarray(load, dtype=float)
        scale = float(grip) if self.loaded else 1.0
        lam = contact.friction_angle if friction_angle is None else float(friction_angle)
        tail = [np.zeros(3) if moment is None else np.asarray(moment, dtype=float)] if self.moment else []
        return np.concatenate(
            [
                [lam, contact.clearance_radius],
                signs,
                [scale],
                f,
                [float(min_margin) + GUARD, float(apart)],
                *tail,
            ]
        )
