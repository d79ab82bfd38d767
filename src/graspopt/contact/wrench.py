"""Equilibrium of n >= 2 soft fingertips against an external wrench (generalises section II).

The paper's 16-line test (:mod:`graspopt.contact.cones`) asks whether two soft fingertips can
squeeze an object that carries no load. This module asks the same of ``n >= 2`` fingertips,
with or without an external wrench on the object (its weight, or any 6-vector).

The model
---------
Fingertip ``i`` has the contact frame ``(c_i, n_i, t1_i, t2_i)`` of
:mod:`graspopt.contact.frames` (world frame W) and the paper's clearance box with the paper's
four interval points ``p_ik = c_i ± r t1_i ± r t2_i`` (corner order ``k`` of
:data:`graspopt.contact.frames.CORNER_SIGNS`). A *grasp holds at cone half-angle θ* when there
are forces ``f_i`` [N] on the object such that

1. ``f_i`` acts through one interval point ``p_i,k_i`` of fingertip i (the paper's discrete
   reading of "the true contact lies in the box": the 16 lines of the paper are exactly the
   corner-to-corner choices of two fingers);
2. ``f_i`` lies in the one-sided friction cone about ``n_i`` of half-angle θ,
   ``n_i · f_i >= cos θ |f_i|``: it pushes into the object (``n_i`` points from the fingertip
   at the object) and stays within friction; a fingertip may carry no force;
3. the forces balance the external wrench ``w = (F, τ)`` (force [N] and torque about the
   world origin [N m] that the rest of the world applies to the object):
   ``Σ f_i + F = 0`` and ``Σ p_i × f_i + τ = 0``;
4. the scale: without a wrench the problem is homogeneous (scale-free) and the squeeze must be
   non-trivial, ``Σ n_i · f_i > 0``; with a wrench each fingertip presses at most with the
   grip force, ``n_i · f_i <= F_grip`` [N] (the squeeze a hand can give is bounded: without
   that bound any squeeze would beat any weight, and gravity would never decide anything).

``holds`` is "holds at θ = λ = atan μ". ``margin`` [rad] is ``λ − θ*``, θ* the smallest θ at
which the grasp holds: the largest angle by which every cone can shrink with a solution still
existing (>= 0 iff it holds); negative, it is how much the cones would have to widen. The search
covers θ ∈ [0, π/2] (a cone of half-angle π/2 is the half-space of all pushing forces): a grasp
that not even pushing forces without friction limit can hold reports the floor ``λ − π/2``
(:func:`margin_floor`); without a wrench and with two fingers the closed form below covers
θ ∈ [0, π] and has no floor of its own, but it is floored the same way so that both paths agree.

Monotone by construction: a larger μ widens the cones (holds stays True); a larger mass scales
the gravity wrench, and a solution for mass m2 scaled by m1/m2 < 1 solves m1 within the same
grip bound, so a heavier object never holds where a lighter one fails.

How it is solved, and where it is exact
---------------------------------------
**Two fingers, no wrench (exact, closed form).** Two forces in equilibrium with no load are
equal and opposite along the line through their points: ``f_B = −f_A = σ s u``, ``u`` the unit
direction from ``p_A,i`` to ``p_B,j``, ``s > 0``, ``σ = ±1``. For each of the 16 lines and each
sign the smallest θ is ``max(angle(−σu, n_A), angle(σu, n_B))`` (angles by ``atan2``), and θ*
is the smallest over the 32 choices. Where the pads face each other along every line
(``(u · n_A)(u · n_B) <= 0``, which is the case in every grasp where each pad faces the
other contact) this is the 16-line test's ``max(acos|u · n_A|, acos|u · n_B|)`` exactly; the
16-line test's double-sided cones also accept the other sign, a "squeeze" that pulls on both
fingertips, which this model rejects (``tests/contact/test_wrench.py`` pins both).

**Two fingers with a wrench (exact up to a 1-D search).** Moments about ``p_A`` give
``d × f_B = −τ_A``, ``d = p_B − p_A``, ``τ_A = τ − p_A × F``: solvable iff the wrench has no
torque about the line, ``u · τ_A = 0`` (two point contacts without torsional friction cannot
resist it; tested with a relative tolerance of :data:`TORQUE_TOLERANCE` for round-off), and then
``f_B = u × τ_A / |d| + s u``, ``f_A = −F − f_B`` with one free ``s`` [N]. The grip bounds
``0 <= n · f <= F_grip`` cut an interval of s; on it both angles are quasi-convex in s (each
cone is convex, so each sublevel set is an interval), so their maximum is too and a
golden-section search (:data:`GOLDEN_STEPS` steps) finds θ* to round-off. Vectorised over the
batch and the 16 lines.

**Three or more fingers (exact corner choice, polygonal cones).** The point choice makes the
torque bilinear (point × force). With the force of fingertip i spread over its four corners,
``f_i = Σ_k f_ik`` at ``p_ik``, the torque is linear; one binary ``z_ik`` per corner with
``Σ_k z_ik = 1`` and ``n_i · f_ik <= M z_ik`` (M = 1 under the normalisation
``Σ n_i · f_i = 1`` without a wrench, M = F_grip with one) makes the spread exact: one corner
per fingertip, the model above. Each round cone is replaced by the inscribed pyramid of
``edges`` generators ``cos θ n + sin θ (cos φ_j t1 + sin φ_j t2)``, an inner approximation:
"holds" found with it also holds with the round cone, and the margin is low by at most
``θ − atan(cos(π/edges) tan θ)`` (0.22° at θ = 35°, 24 edges). At a fixed θ this is one small
mixed-integer LP; solved as such by HiGHS it takes seconds per grasp, so it is solved by branch
and bound over the corners (:mod:`graspopt.contact.wrench_many`): a node fixes the corners of
the first fingertips and spreads the others' forces over their four corners (a relaxation of
every choice below it), nodes that cannot beat the best θ found by more than ``tolerance`` are
cut, and θ* of a leaf is found exactly (to round-off) as a generalized linear-fractional
program, a few LPs of the Crouzeix–Ferland–Schaible method. The search and its LPs run
compiled by numba, each LP answered by a small dense simplex (:mod:`graspopt.contact.wrench_lp`),
or in CPython with HiGHS through CasADi (``backend="highs"``, the reference: the same code, LPs
and search). Without the
binaries (the root node) the problem is the *spread relaxation*: the force may pass through any
point of the box face and the face may carry a torsional moment (a contact patch); it contains
every choice of one point per face (a force at ``Σ w_k p_ik`` is the sum of the forces
``w_k f`` at the corners), so it bounds the continuous-point model from above, as the corner
model bounds it from below. Without a wrench, every pair's closed-form squeeze (the other
fingertips idle) is a corner solution too: the n-finger margin is never below the best pair's
(that pair's θ is the round cones'; every other choice's is its pyramids'). ``relaxation=
"spread"`` stops at the root (bisection to ``tolerance`` rad, an LP per step).

So for n >= 3 the margin is exact for the choice it reports (to ~1e-12 rad, in the pyramid
model), and no choice is better by more than ``tolerance`` (default 1e-10 rad).

The cost: the closed forms are vectorised (µs per grasp, ``studies/bench_equilibrium.py``);
the n >= 3 path solves 40–60 small LPs per grasp (``studies/bench_wrench.py``).

Thread safety: see :mod:`graspopt.contact.wrench_many` (the compiled path shares no state).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields

import numpy as np
from numpy.typing import ArrayLike

from .. import checks
from ..errors import InvalidInput
from ..model.objects import Cube, GraspedObject, Sphere
from .frames import CORNER_SIGNS, ContactFrame, as_batch_scalar
from .materials import STANDARD_GRAVITY
from .wrench_many import BACKENDS, search_many

__all__ = [
    "DEFAULT_DENSITY",
    "DEFAULT_EDGES",
    "DEFAULT_GRAVITY_DIRECTION",
    "GOLDEN_STEPS",
    "MIN_CONTACT_DISTANCE",
    "TORQUE_TOLERANCE",
    "WrenchEquilibrium",
    "as_wrench",
    "gravity_wrench",
    "margin_floor",
    "object_mass",
    "wrench_equilibrium",
]

#: Default object density [kg/m³]: PLA, 1.24 g/cm³ (NatureWorks Ingeo 4043D datasheet), the
#: solid 3-D printed test object of :data:`graspopt.contact.materials.DEFAULT_OBJECT_MASS`.
DEFAULT_DENSITY = 1240.0
#: Default direction of gravity in the world frame W: −z. The prototype's URDF base has z up
#: (its fingers stand along +z) and MuJoCo's gravity is (0, 0, −9.81) in that frame
#: (:mod:`graspopt.sim.model` places the hand's base at MuJoCo's world origin).
DEFAULT_GRAVITY_DIRECTION = (0.0, 0.0, -1.0)
#: Generators of each polygonal cone in the n >= 3 solver (chosen: margin error <= 0.22° at
#: θ = 35°, see the module docstring; 16 edges give 0.53°, 32 give 0.13°).
DEFAULT_EDGES = 24
#: Golden-section steps of the two-finger wrench search: 0.618^50 ≈ 3.5e-11 of the s interval.
GOLDEN_STEPS = 50
#: Relative tolerance on the torque about the line of two contacts, ``|u · τ_A|`` against
#: ``|τ_A| + |F| |d|`` (chosen: round-off of hand-sized numbers is ~1e-16; 1e-9 of a 2 N weight
#: on a 70 mm line is 1.4e-10 N m, far below any physical torsional friction).
TORQUE_TOLERANCE = 1e-9
#: Shortest distance between two contact centres [m] (1 nm, as cones.MIN_LINE_LENGTH).
MIN_CONTACT_DISTANCE = 1e-9
#: The n >= 3 search skips a corner choice that cannot beat the best found by more than this
#: [rad] (chosen: the two LP engines' margins then agree to 3.0e-10 on 50 Allegro four-finger
#: grasps, 3.0e-9 at 1e-9, where round-off takes them down different branches; LPs per grasp
#: unchanged, 78.7 -> 79.5 on 100 four-finger ring grasps; each leaf is exact anyway).
DEFAULT_TOLERANCE = 1e-10

_GOLD = (math.sqrt(5.0) - 1.0) / 2.0


def margin_floor(friction_angle: ArrayLike) -> np.ndarray:
    """The lowest margin reported, ``λ − π/2`` [rad]: not even half-space cones hold."""
    return np.asarray(friction_angle, dtype=float) - math.pi / 2


# --------------------------------------------------------------------------------------------
# Wrenches
# --------------------------------------------------------------------------------------------


def object_mass(obj: GraspedObject, density: float = DEFAULT_DENSITY) -> float:
    """Mass of a solid :class:`Sphere` or :class:`Cube` of ``density`` [kg/m³], in kg.

    Raises:
        InvalidInput: a density that is not finite and > 0, or an object of another shape.
    """
    rho = _positive("density", density, "kg/m³")
    if isinstance(obj, Sphere):
        return rho * math.pi / 6.0 * obj.diameter**3
    if isinstance(obj, Cube):
        return rho * obj.size**3
    raise InvalidInput(f"object: expected a Sphere or a Cube to take a mass from, got {type(obj).__name__}")


def gravity_wrench(mass: float, com: ArrayLike, direction: ArrayLike = DEFAULT_GRAVITY_DIRECTION) -> np.ndarray:
    """The object's weight as a wrench ``(F, τ)`` on it, world frame: ``F = m g ĝ``, ``τ = com × F``.

    Args:
        mass: m [kg], > 0.
        com: Centre of mass [m], ``(3,)`` or a batch ``(N, 3)``, world frame.
        direction: Direction of gravity ĝ in W (normalised here), default −z.

    Returns:
        ``(6,)`` or ``(N, 6)``: force [N] then torque about the world origin [N m].

    Raises:
        InvalidInput: mass not finite and > 0, a com not of shape (3,) / (N, 3), a zero or
            non-finite direction.
    """
    m = _positive("mass", mass, "kg")
    g = np.asarray(direction, dtype=float)
    if g.shape != (3,) or not np.all(np.isfinite(g)) or float(np.linalg.norm(g)) < 1e-12:
        raise InvalidInput(f"gravity direction: expected a finite non-zero 3-vector, got {direction!r}")
    c = np.asarray(com, dtype=float)
    if c.shape[-1:] != (3,) or c.ndim > 2 or not np.all(np.isfinite(c)):
        raise InvalidInput(f"com: expected a finite (3,) or (N, 3) array [m], got shape {c.shape}")
    force = m * STANDARD_GRAVITY * g / np.linalg.norm(g)
    f = np.broadcast_to(force, c.shape)
    return np.concatenate([f, np.cross(c, f)], axis=-1)


def as_wrench(wrench: ArrayLike | None, batch_shape: tuple[int, ...] = ()) -> np.ndarray | None:
    """Check an external wrench: None, or ``(6,)`` / ``batch_shape + (6,)`` [N, N m] finite.

    Returns None for None or an all-zero wrench (the scale-free squeeze), else the array
    broadcast to ``batch_shape + (6,)``.

    Raises:
        InvalidInput: wrong shape or non-finite entries.
    """
    if wrench is None:
        return None
    w = np.asarray(wrench, dtype=float)
    if w.shape[-1:] != (6,):
        raise InvalidInput(
            f"wrench: expected a (6,) force [N] + torque [N m] vector (or a batch ... x 6), got shape {w.shape}"
        )
    if not np.all(np.isfinite(w)):
        raise InvalidInput("wrench: expected finite entries, got NaN or inf")
    try:
        w = np.broadcast_to(w, batch_shape + (6,))
    except ValueError:
        raise InvalidInput(f"wrench: expected shape (6,) or {batch_shape + (6,)}, got {w.shape}") from None
    return None if not np.any(w) else w


# --------------------------------------------------------------------------------------------
# Result
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class WrenchEquilibrium:
    """Equilibrium of n fingertips against a wrench, over a batch ``B``.

    Attributes:
        holds: Whether the grasp holds at λ, ``B``.
        margin: λ − θ* [rad], ``B`` (>= 0 iff holds; floor λ − π/2, :func:`margin_floor`).
        forces: The forces on the object at θ* (the best solution found), ``B + (n, 3)`` [N],
            world frame. Without a wrench scaled so the largest normal force is ``grip_force``;
            with a wrench they balance it within ``grip_force`` per fingertip. Where no
            solution exists even at θ = π/2 (margin at the floor), zeros.
        points: The interval point each force acts through, ``B + (n, 3)`` [m], world frame.
        corners: Its corner index (order of ``CORNER_SIGNS``), ``B + (n,)``; −1 where the
            spread relaxation spreads it or the fingertip carries no force (its point is then
            the contact centre, or the centre of pressure when spread).
        friction_angle: λ = atan μ, ``B`` [rad].
        method: ``"closed-form"`` (two fingers), ``"milp"`` (corner choice) or ``"spread"``.
    """

    holds: np.ndarray
    margin: np.ndarray
    forces: np.ndarray
    points: np.ndarray
    corners: np.ndarray
    friction_angle: np.ndarray
    method: str

    def __post_init__(self) -> None:
        for f in fields(self):
            a = getattr(self, f.name)
            if isinstance(a, np.ndarray) and a.flags.writeable:
                a.setflags(write=False)

    @property
    def batch_shape(self) -> tuple[int, ...]:
        """The batch shape ``B``."""
        return self.margin.shape


# --------------------------------------------------------------------------------------------
# Input checks
# --------------------------------------------------------------------------------------------


def _positive(name: str, value: object, unit: str) -> float:
    return checks.positive(name, value, unit)  # bools, strings, NaN, inf and <= 0 refused by name


def _frames(frames: Sequence[ContactFrame]) -> list[ContactFrame]:
    if isinstance(frames, (str, bytes)) or not isinstance(frames, Sequence):
        raise InvalidInput(f"frames: expected a sequence of ContactFrames, got {type(frames).__name__}")
    out = list(frames)
    if len(out) < 2:
        raise InvalidInput(f"frames: expected at least two fingertips, got {len(out)}")
    for i, f in enumerate(out):
        if not isinstance(f, ContactFrame):
            raise InvalidInput(f"frames[{i}]: expected a ContactFrame, got {type(f).__name__}")
    return out


def _check_distinct(points: np.ndarray) -> None:
    """Coincident contact centres have no line between them: refuse them (points ``M x n x 3``)."""
    n = points.shape[1]
    for i in range(n):
        for j in range(i + 1, n):
            dist = np.linalg.norm(points[:, j] - points[:, i], axis=-1)
            bad = ~(dist >= MIN_CONTACT_DISTANCE)
            if bad.any():
                k = int(np.flatnonzero(bad)[0])
                raise InvalidInput(
                    f"contacts {i} and {j}: expected contact points at least {MIN_CONTACT_DISTANCE:g} m apart, "
                    f"got {float(dist[k])!r} m at flat batch index {k} (coincident contacts)"
                )


# --------------------------------------------------------------------------------------------
# Two fingers: closed forms
# --------------------------------------------------------------------------------------------


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


def _angle(f: np.ndarray, n: np.ndarray) -> np.ndarray:
    """Angle between force ``f`` and axis ``n`` [rad] in [0, π], ``atan2(|f × n|, f · n)``; 0 for f = 0."""
    return np.arctan2(np.linalg.norm(np.cross(f, n), axis=-1), _dot(f, n))


def _corners(c: np.ndarray, t1: np.ndarray, t2: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Interval points ``(M, 4, 3)`` from ``(M, 3)`` frames and ``(M,)`` radii."""
    s = CORNER_SIGNS
    return c[:, None] + r[:, None, None] * (s[None, :, 0, None] * t1[:, None] + s[None, :, 1, None] * t2[:, None])


def _interval(c0: np.ndarray, c1: np.ndarray, hi: np.ndarray, big: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The s with ``0 <= c0 + c1 s <= hi``, as ``[lo, up]`` clipped to ``[−big, big]`` (lo > up: none)."""
    tiny = 1e-12 * (np.abs(c0) + hi)
    free = np.abs(c1) <= tiny
    with np.errstate(divide="ignore", invalid="ignore"):
        a = np.where(free, -big, -c0 / c1)
        b = np.where(free, big, (hi - c0) / c1)
    lo, up = np.minimum(a, b), np.maximum(a, b)
    ok = ~free | ((c0 >= 0.0) & (c0 <= hi))
    lo = np.where(ok, np.maximum(lo, -big), np.inf)
    up = np.where(ok, np.minimum(up, big), -np.inf)
    return lo, up


def _two_fingers(
    fa: ContactFrame, fb: ContactFrame, lam: np.ndarray, r: np.ndarray, w: np.ndarray | None, grip: np.ndarray
) -> tuple[np.ndarray, ...]:
    """Two fingers, flat batch M: (θ*, forces (M, 2, 3), points (M, 2, 3), corners (M, 2))."""
    pa = _corners(fa.point, fa.tangent1, fa.tangent2, r)  # (M, 4, 3)
    pb = _corners(fb.point, fb.tangent1, fb.tangent2, r)
    a = np.repeat(pa, 4, axis=1)  # line k = 4 i + j: A's corner i, B's corner j
    b = np.tile(pb, (1, 4, 1))
    d = b - a  # (M, 16, 3)
    length = np.linalg.norm(d, axis=-1)
    if not np.all(length >= MIN_CONTACT_DISTANCE):
        k = int(np.flatnonzero(~(length >= MIN_CONTACT_DISTANCE).all(axis=1))[0])
        raise InvalidInput(
            f"contacts 0 and 1: expected interval points at least {MIN_CONTACT_DISTANCE:g} m apart, got "
            f"{float(length[k].min())!r} m at flat batch index {k} (coincident contacts)"
        )
    u = d / length[..., None]
    na, nb = fa.normal[:, None], fb.normal[:, None]
    if w is None:
        # f_B = σ u, f_A = −σ u (scale-free): the best of the two signs per line
        angle_a, angle_b = _angle(u, na), _angle(u, nb)  # angle(−u, n) = π − angle(u, n)
        plus = np.maximum(math.pi - angle_a, angle_b)
        minus = np.maximum(angle_a, math.pi - angle_b)
        theta = np.minimum(plus, minus)
        sigma = np.where(plus <= minus, 1.0, -1.0)
        line = np.argmin(theta, axis=1)
        rows = np.arange(len(line))
        th = theta[rows, line]
        ub = sigma[rows, line, None] * u[rows, line]
        forces = np.stack([-ub, ub], axis=1) * grip[:, None, None]
        feasible = np.ones(len(line), dtype=bool)
    else:
        force, tau = w[:, None, :3], w[:, None, 3:]
        tau_a = tau - np.cross(a, force)  # external torque about p_A
        scale = np.linalg.norm(tau_a, axis=-1) + np.linalg.norm(force, axis=-1) * length
        free_torque = np.abs(_dot(u, tau_a)) <= TORQUE_TOLERANCE * scale
        gb = np.cross(u, tau_a) / length[..., None]
        ga = -force - gb
        g16 = grip[:, None]
        big = 1e6 * (g16 + np.linalg.norm(force, axis=-1))
        lo_a, up_a = _interval(_dot(na, ga), -_dot(u, na), g16, big)  # n_A · (g_A − s u)
        lo_b, up_b = _interval(_dot(nb, gb), _dot(u, nb), g16, big)  # n_B · (g_B + s u)
        lo, up = np.maximum(lo_a, lo_b), np.minimum(up_a, up_b)
        ok = free_torque & (lo <= up)
        # the search runs only on the lines that can hold at all (torque-free, grip interval)
        sel = np.nonzero(ok)
        lo, up = lo[sel], up[sel]
        uu, gA, gB = u[sel], ga[sel], gb[sel]
        nA, nB = np.broadcast_to(na, u.shape)[sel], np.broadcast_to(nb, u.shape)[sel]
        # f_A = g_A − s u, f_B = g_B + s u: each cosine to its normal from five numbers per line
        al_a, be_a, g2_a, x_a = _dot(gA, nA), _dot(uu, nA), _dot(gA, gA), _dot(gA, uu)
        al_b, be_b, g2_b, x_b = _dot(gB, nB), _dot(uu, nB), _dot(gB, gB), _dot(gB, uu)

        def worst(s: np.ndarray) -> np.ndarray:
            """−min(cos angle_A, cos angle_B): the larger angle, as a number to minimise."""
            la = g2_a - 2.0 * s * x_a + s * s
            lb = g2_b + 2.0 * s * x_b + s * s
            ca = np.where(la > 1e-300, (al_a - s * be_a) / np.sqrt(np.maximum(la, 1e-300)), 1.0)
            cb = np.where(lb > 1e-300, (al_b + s * be_b) / np.sqrt(np.maximum(lb, 1e-300)), 1.0)
            return -np.minimum(ca, cb)

        def angles(s: np.ndarray) -> np.ndarray:
            sv = s[:, None] * uu
            return np.maximum(_angle(gA - sv, nA), _angle(gB + sv, nB))

        x1 = up - _GOLD * (up - lo)
        x2 = lo + _GOLD * (up - lo)
        w1, w2 = worst(x1), worst(x2)
        for _ in range(GOLDEN_STEPS):
            left = w1 <= w2  # the minimum lies in [lo, x2]: drop (x2, up]; else drop [lo, x1)
            up = np.where(left, x2, up)
            lo = np.where(left, lo, x1)
            new = np.where(left, up - _GOLD * (up - lo), lo + _GOLD * (up - lo))
            wn = worst(new)
            x1, x2 = np.where(left, new, x2), np.where(left, x1, new)
            w1, w2 = np.where(left, wn, w2), np.where(left, w1, wn)
        s_best = np.zeros(ok.shape)
        s_best[sel] = 0.5 * (lo + up)
        theta = np.full(ok.shape, math.pi / 2)
        theta[sel] = np.minimum(angles(s_best[sel]), math.pi / 2)
        line = np.argmin(np.where(ok, theta, np.inf), axis=1)
        line = np.where(ok.any(axis=1), line, 0)
        rows = np.arange(len(line))
        th = theta[rows, line]
        feasible = ok[rows, line]
        sv = s_best[rows, line, None] * u[rows, line]
        forces = np.stack([ga[rows, line] - sv, gb[rows, line] + sv], axis=1)
        forces = np.where(feasible[:, None, None], forces, 0.0)
    th = np.minimum(th, math.pi / 2)
    points = np.stack([a[rows, line], b[rows, line]], axis=1)
    corners = np.stack([line // 4, line % 4], axis=1)
    return th, forces, points, corners, feasible


def _pair_bounds(c: np.ndarray, nn: np.ndarray, t1: np.ndarray, t2: np.ndarray, lam: np.ndarray, r: np.ndarray):  # noqa: ANN202
    """Every pair's closed-form squeeze (no wrench), per grasp: the other fingertips carry nothing.

    Returns ``(pairs, θ* (M, P), forces (M, P, 2, 3), corners (M, P, 2))``.
    """
    n = c.shape[1]
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    out = []
    for i, j in pairs:
        fr = [ContactFrame._trusted(c[:, k], nn[:, k], t1[:, k], t2[:, k]) for k in (i, j)]
        out.append(_two_fingers(fr[0], fr[1], lam, r, None, np.ones(len(lam))))
    theta = np.stack([o[0] for o in out], axis=1)
    forces = np.stack([o[1] for o in out], axis=1)
    corners = np.stack([o[3] for o in out], axis=1)
    return pairs, theta, forces, corners


def _pair_solution(bounds, b: int, n: int) -> tuple[float, np.ndarray, tuple[int, ...]]:  # noqa: ANN001
    """The best pair of grasp b as an n-finger corner solution (θ, forces (n, 4, 3), corners)."""
    pairs, theta, forces, corners = bounds
    p = int(np.argmin(theta[b]))
    f4 = np.zeros((n, 4, 3))
    choice = [0] * n
    for side, i in enumerate(pairs[p]):
        k = int(corners[b, p, side])
        f4[i, k] = forces[b, p, side]
        choice[i] = k
    return float(theta[b, p]), f4, tuple(choice)


# --------------------------------------------------------------------------------------------
# The public function
# --------------------------------------------------------------------------------------------


def wrench_equilibrium(
    frames: Sequence[ContactFrame],
    friction_coefficient: ArrayLike,
    clearance_radius: ArrayLike,
    wrench: ArrayLike | None = None,
    *,
    grip_force: ArrayLike | None = None,
    relaxation: str = "corners",
    edges: int = DEFAULT_EDGES,
    tolerance: float = DEFAULT_TOLERANCE,
    backend: str = "auto",
) -> WrenchEquilibrium:
    """Whether n >= 2 soft fingertips hold an object against ``wrench`` (module docstring).

    Array level: the frames, μ, r, the wrench and the grip force broadcast to one batch shape.

    Args:
        frames: The fingertips' contact frames (world frame W), at least two.
        friction_coefficient: μ > 0; the cone half-angle is λ = atan μ.
        clearance_radius: r >= 0 [m], the same for every fingertip (the paper's box).
        wrench: None (no load: the scale-free squeeze) or the external wrench on the object,
            ``(6,)`` or ``B + (6,)``: force [N] and torque about the world origin [N m], W
            (:func:`gravity_wrench` gives the weight). An all-zero wrench is None.
        grip_force: The largest normal force of one fingertip [N] with a wrench, and the scale
            of the forces reported without one; default
            :data:`graspopt.contact.materials.DEFAULT_GRIP_FORCE`.
        relaxation: ``"corners"`` (the model: one interval point per fingertip) or
            ``"spread"`` (n >= 3: the convex upper bound, force spread over the box face).
        edges: Generators of each polygonal cone (n >= 3), >= 3.
        tolerance: n >= 3: no corner choice beats the reported θ* by more than this [rad]
            (the spread relaxation's bisection tolerance).
        backend: The LP engine of n >= 3: ``"compiled"`` or ``"auto"`` (the search compiled
            by numba with the simplex of :mod:`graspopt.contact.wrench_lp`; the first call of a
            process compiles it or loads numba's cache), ``"highs"`` (the same search in
            CPython, each LP on HiGHS through CasADi: the reference). The engines' margins agree
            to ~1e-8 rad (HiGHS's feasibility tolerance).

    Returns:
        A :class:`WrenchEquilibrium` with batch shape ``B``.

    Raises:
        InvalidInput: fewer than two frames, a non-frame, μ <= 0, r < 0, a wrench not of
            shape (6,) / B + (6,), a grip force <= 0, coincident contacts, shapes that do not
            broadcast, an unknown relaxation, edges < 3.
        SolverFailed: HiGHS answered neither optimal nor infeasible.
    """
    from .materials import DEFAULT_GRIP_FORCE

    items = _frames(frames)
    n = len(items)
    if relaxation not in ("corners", "spread"):
        raise InvalidInput(f"relaxation: expected 'corners' or 'spread', got {relaxation!r}")
    if backend not in BACKENDS:
        raise InvalidInput(f"backend: expected one of {', '.join(BACKENDS)}, got {backend!r}")
    if isinstance(edges, bool) or not isinstance(edges, int) or edges < 3:
        raise InvalidInput(f"edges: expected an int >= 3, got {edges!r}")
    tol = _positive("tolerance", tolerance, "rad")
    mu = as_batch_scalar("friction coefficient", friction_coefficient, positive=True, unit="-")
    lam = np.arctan(mu)
    r = as_batch_scalar("clearance radius", clearance_radius, positive=False, unit="m")
    grip = as_batch_scalar(
        "grip force", DEFAULT_GRIP_FORCE if grip_force is None else grip_force, positive=True, unit="N"
    )
    if np.any(grip <= 0.0):
        raise InvalidInput(f"grip force: expected values > 0 [N], got {grip_force!r}")
    w_raw = None if wrench is None else np.asarray(wrench, dtype=float)
    if w_raw is not None and w_raw.shape[-1:] != (6,):
        raise InvalidInput(
            f"wrench: expected a (6,) force [N] + torque [N m] vector (or a batch ... x 6), got shape {w_raw.shape}"
        )
    shapes = [f.batch_shape for f in items] + [lam.shape, r.shape, grip.shape]
    if w_raw is not None:
        shapes.append(w_raw.shape[:-1])
    try:
        shape = tuple(np.broadcast_shapes(*shapes))
    except ValueError:
        raise InvalidInput(f"expected broadcastable batch shapes, got {shapes}") from None
    w = as_wrench(w_raw, shape)
    full = [f.broadcast_to(shape) for f in items]

    c = np.stack([np.broadcast_to(f.point, shape + (3,)).reshape(-1, 3) for f in full], axis=1)  # (M, n, 3)
    nn = np.stack([np.broadcast_to(f.normal, shape + (3,)).reshape(-1, 3) for f in full], axis=1)
    t1 = np.stack([np.broadcast_to(f.tangent1, shape + (3,)).reshape(-1, 3) for f in full], axis=1)
    t2 = np.stack([np.broadcast_to(f.tangent2, shape + (3,)).reshape(-1, 3) for f in full], axis=1)
    lam_f = np.broadcast_to(lam, shape).reshape(-1)
    r_f = np.broadcast_to(r, shape).reshape(-1)
    grip_f = np.broadcast_to(grip, shape).reshape(-1)
    w_f = None if w is None else w.reshape(-1, 6)
    _check_distinct(c)
    m = len(lam_f)
    if n == 2:
        fr = [ContactFrame._trusted(c[:, i], nn[:, i], t1[:, i], t2[:, i]) for i in range(2)]
        theta, forces, points, corner_ix, _ = _two_fingers(fr[0], fr[1], lam_f, r_f, w_f, grip_f)
        method = "closed-form"
    else:
        theta = np.empty(m)
        forces = np.zeros((m, n, 3))
        points = np.empty((m, n, 3))
        corner_ix = np.full((m, n), -1, dtype=np.intp)
        corners = relaxation == "corners"
        pairs = _pair_bounds(c, nn, t1, t2, lam_f, r_f) if w_f is None and corners else None
        known = None if pairs is None else [_pair_solution(pairs, b, n) for b in range(m)]
        pts_all = np.stack([_corners(c[:, i], t1[:, i], t2[:, i], r_f) for i in range(n)], axis=1)  # (M, n, 4, 3)
        found = search_many(pts_all, nn, t1, t2, lam_f, w_f, grip_f, edges, corners, tol, known, backend)
        for b in range(m):
            pts = pts_all[b]
            wb = None if w_f is None else w_f[b]
            th, f4, chosen = found[b]
            theta[b] = th
            if f4 is None:
                points[b] = c[b]
                continue
            per = f4.sum(axis=1)
            if wb is None:
                per = per * (grip_f[b] / max(float(np.max(_dot(per, nn[b]))), 1e-300))
            forces[b] = per
            if chosen is not None:
                idle = np.linalg.norm(per, axis=-1) == 0.0  # a fingertip that carries nothing
                corner_ix[b] = np.where(idle, -1, chosen)
                points[b] = np.where(idle[:, None], c[b], pts[np.arange(n), list(chosen)])
            else:
                normal_k = _dot(f4, nn[b][:, None])  # centre of pressure of the spread force
                weight = normal_k / np.maximum(normal_k.sum(axis=1, keepdims=True), 1e-300)
                points[b] = np.einsum("ik,ikc->ic", weight, pts)
        method = "milp" if corners else "spread"
    theta = np.minimum(theta, math.pi / 2)
    margin = lam_f - theta
    return WrenchEquilibrium(
        holds=(margin >= 0.0).reshape(shape),
        margin=margin.reshape(shape),
        forces=forces.reshape(shape + (n, 3)),
        points=points.reshape(shape + (n, 3)),
        corners=corner_ix.reshape(shape + (n,)),
        friction_angle=lam_f.reshape(shape),
        method=method,
    )
