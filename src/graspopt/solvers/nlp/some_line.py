"""The paper's equilibrium condition as one smooth CasADi constraint: *some* line holds.

Section II's test holds a grasp when at least one of the 16 lines joining the corners of the
two clearance boxes (``p = c ± r t1 ± r t2``, :data:`graspopt.contact.frames.CORNER_SIGNS`)
lies inside both double-sided friction cones. For an NLP that is a disjunction; this module
writes it as one smooth inequality that **implies** the discrete test (a smooth maximum over
the 16 lines), so that a solution the NLP accepts is a grasp :func:`graspopt.equilibrium`
accepts — never the other way round.

Per line k and end X ∈ {A, B}, with ``w = p_B,j − p_A,i``::

    v_kX = (w · n_X)² / |w|²  −  cos²(λ − m)            (>= 0 iff the line is within λ − m of n_X)

squared, as the 16-line kernel of :mod:`graspopt.contact.cones` decides (smooth everywhere but
on a zero-length line; the double-sided cone needs no sign). ``m`` is the minimum margin [rad]
asked for. Then, with the sharpness ``k``::

    softmin_k(a, b) = −log(e^{−k a} + e^{−k b}) / k          <=  min(a, b)
    g = log Σ_lines e^{k softmin_k(v_kA, v_kB)} / k  −  log(16 P) / k   <=  max_k min_X v_kX

(P pairs of fingers; for more than two fingers the lines of every pair enter the one maximum,
the "some pair holds" rule of :func:`graspopt.contact.cones.pairwise_equilibrium`). Both
bounds are exact inequalities, so ``g >= 0`` ⇒ some line has ``v_kA, v_kB >= 0`` ⇒ the
16-line test holds with margin >= m. The price is conservatism: g lies below the true
``max_k min_X v_kX`` by at most ``(log 2 + log 16 P) / k`` — with :data:`SHARPNESS` = 2000,
1.7e-3 in cos² units for one pair, i.e. about 0.1° of margin at λ ≈ 30°
(``d cos²θ / dθ = −sin 2θ``). ``tests/solvers/test_some_line.py`` checks the implication and the
bound against :func:`graspopt.equilibrium` on seeded random grasps.

Why this rather than the line's endpoints as decision variables inside the boxes: endpoints
anywhere in the boxes' faces describe a *larger* set of lines than the paper's 16 corner
lines, so that relaxation can accept a grasp the 16-line test rejects; the smooth maximum
stays inside the paper's test and adds no variables.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import casadi as ca

from ...contact.cones import LINE_CORNERS
from ...contact.frames import CORNER_SIGNS
from .expressions import _FingerSX

__all__ = ["SHARPNESS", "conservatism", "some_line_sx"]

#: Sharpness k of the smooth minimum and maximum [1 / cos² unit]. Chosen: large enough that
#: the conservatism stays near 0.1° of margin (module docstring), small enough that the
#: exponentials' curvature (k times the line's) keeps IPOPT's and SQP's steps well-scaled
#: (k = 1e4 made the planner's steps on the Allegro take 2-3x more iterations).
SHARPNESS = 2000.0


def conservatism(n_pairs: int = 1, sharpness: float = SHARPNESS) -> float:
    """The largest gap between :func:`some_line_sx` and the true best line [cos² units]."""
    return (math.log(2.0) + math.log(16.0 * n_pairs)) / sharpness


def _corners(g: _FingerSX, r: float | ca.SX) -> list[ca.SX]:
    return [g.c + r * (s[0] * g.d + s[1] * g.t2) for s in CORNER_SIGNS]


def some_line_sx(
    pairs: Sequence[tuple[_FingerSX, _FingerSX]],
    clearance_radius: float | ca.SX,
    cos2_threshold: ca.SX | float,
    sharpness: float = SHARPNESS,
) -> ca.SX:
    """The smooth lower bound g of the best line's cone value (module docstring); g >= 0 holds.

    Args:
        pairs: The finger pairs (A, B) whose 16 lines enter the maximum (their symbolic
            contact geometry, world frame).
        clearance_radius: r [m] of the clearance boxes.
        cos2_threshold: ``cos²(λ − m)``: λ the cone's half-angle, m the minimum margin [rad].
        sharpness: k of the smooth minimum and maximum.

    Returns:
        A scalar SX [cos² units]; ``g >= 0`` implies the 16-line test holds with margin >= m.
    """
    k = float(sharpness)
    values = []
    for ga, gb in pairs:
        pa, pb = _corners(ga, clearance_radius), _corners(gb, clearance_radius)
        for i, j in LINE_CORNERS:
            w = pb[j] - pa[i]
            w2 = ca.dot(w, w)
            va = ca.dot(w, ga.n) ** 2 / w2 - cos2_threshold
            vb = ca.dot(w, gb.n) ** 2 / w2 - cos2_threshold
            # softmin(a, b) = min(a, b) − log(1 + e^{−k |a − b|}) / k, written without overflow
            values.append(ca.fmin(va, vb) - ca.log1p(ca.exp(-k * ca.fabs(va - vb))) / k)
    v = ca.vertcat(*values)
    top = ca.mmax(v)
    return top + ca.log(ca.sum1(ca.exp(k * (v - top)))) / k - math.log(16.0 * len(pairs)) / k
