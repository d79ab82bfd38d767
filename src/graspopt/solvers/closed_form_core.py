"""The closed form's scalar core: plain Python on floats, compiled by numba (:mod:`graspopt.model.jit`).

One implementation of eqs. (2)–(10) (corrected: :mod:`graspopt.solvers.closed_form`) for one
target and all four branches, the 2π-representative of each angle nearest a centre, the joint
limits, the branch costs, the nearest branch and the distance outside the workspace. The same
functions run in CPython (the reference the tests compare against, bit for bit) and compiled,
inlined into these kernels:

- :data:`SOLVE`: :func:`solve_at` alone (the planner's step, whose inputs are checked once);
- :data:`ONE`: :func:`one_at`, the single :func:`~graspopt.solvers.closed_form.closed_form`
  call: its numeric checks, the centre from ``q_near``, the core and the FK check of the answer
  (:data:`SINGLE`, which the call runs, is :func:`one_at` with an accepted answer encoded in its status);
- :data:`MANY`: :func:`many_at`, a chunk of :func:`~graspopt.solvers.closed_form.closed_form_batch`.

A finger is described by one float64 array of :data:`SIZE` constants (:func:`constants`; the
indices below name its entries) and, for the FK check, its contact frame's kinematics tape with
the finger's joints renumbered 0–3 (:func:`local_tape`). Every result is written into an array
the caller passes (:data:`OUT` floats a target; the indices below), statuses are returned.

Arithmetic: IEEE double, no fused multiply-add (no fastmath), the operations of the Python
source in their order; ``math.sin``, ``cos``, ``atan2``, ``sqrt`` are libm's in both CPython and
numba. ``math.remainder`` (which numba lacks) is :func:`remainder_2pi`, the exact remainder
(IEEE 754: ``x − n·2π`` with ``n`` the nearest integer, ties to even), equal to CPython's bit for
bit (``tests/solvers/test_closed_form_core.py``).
"""

from __future__ import annotations

import math

import numpy as np

from ..model import kinematics
from ..model.jit import Kernel, source_stamp
from ..model.kinematics import FIXED, chain_at
from ..model.kinematics import HELPERS as _FK_HELPERS
from . import polish
from .polish import FK_TOLERANCE

__all__ = [
    "HELPERS",
    "MANY",
    "ONE",
    "OUT",
    "SIZE",
    "SINGLE",
    "SOLVE",
    "centre_at",
    "constants",
    "local_at",
    "local_tape",
    "many_at",
    "one_at",
    "remainder_2pi",
    "residual_at",
    "single_at",
    "solve_at",
]

#: How far the acos argument of eq. (4) may leave [−1, 1] and still count as reachable.
ACOS_TOLERANCE = 1e-12
#: Slack on joint limits when deciding whether a branch is within them [rad].
LIMIT_TOLERANCE = 1e-12
#: Radial reach [m] below which the contact lies on the yaw axis: θ1 is then free and keeps
#: its reference value (the centre's) instead of atan2's noise.
AXIS_TOLERANCE = 1e-12
#: Largest |coordinate| of a target [m] (see :data:`graspopt.solvers.closed_form.MAX_COORDINATE`).
MAX_COORDINATE = 1e6

_PI = math.pi
_TWO_PI = 2.0 * math.pi
_FOUR_PI = 4.0 * math.pi  # = 2 · _TWO_PI exactly

# ------------------------------------------------------------------ the constants array of a finger
#: base p (3) [m]; the rows e_x, e_y, e_z of the finger axes in W at θ1 = 0 (9, row-major)
BASE, AXES = 0, 3
#: joint 2 in the finger plane (u2, v2) [m]; the lengths L2, L3, L4 [m]
U2, V2, L2, L3, L4 = 12, 13, 14, 15, 16
#: ψ2, ψ3 − ψ2, ψ4 − ψ3 [rad]; the axis signs s2, s3, s4 (±1)
PSI2, PSI32, PSI43, S2, S3, S4 = 17, 18, 19, 20, 21, 22
#: eq. (4)'s κ = (r² − K_SUM) / K_DEN, K_SUM = L2² + L3², K_DEN = 2 L2 L3; the annulus radii L2 + L3, |L2 − L3| [m]
K_SUM, K_DEN, OUTER, INNER = 23, 24, 25, 26
#: joint limits (4 each) [rad]: exact, then with LIMIT_TOLERANCE of slack; the middle of the ranges
LOWER, UPPER, LOWER_SLACK, UPPER_SLACK, MIDDLE = 27, 31, 35, 39, 43
#: the finger's 4 columns of the hand's q (as floats); 1.0 when the finger is exact (else 0.0)
Q_IDX, EXACT = 47, 51
SIZE = 52

# ------------------------------------------------------------------ one target's output (OUT floats)
#: status (SOLVED, UNREACHABLE, OUTSIDE_LIMITS, INVALID); the chosen branch's index into BRANCHES
STATUS, BRANCH = 0, 1
#: the chosen branch's q (4) [rad]; 1.0 if it is within the limits; distance outside the workspace [m]
Q, WITHIN, DISTANCE = 2, 6, 7
#: every branch's q (4 x 4, branch-major) [rad] (the centre for a branch that does not reach);
#: per branch 1.0 if it reaches; per branch 1.0 if its q is within the limits (0.0 if it does not reach)
BRANCH_Q, REACH, INSIDE = 8, 24, 28
#: ONE only: the FK distance of the chosen branch's contact point from the target [m]; FK scratch (5);
#: the target point (3) [m]
RESIDUAL, FK_Q, TARGET = 32, 33, 38
OUT = 41

#: A branch was chosen (within the limits, or any reaching branch when limits are not respected).
SOLVED = 0
#: No branch reaches the target: ``out[DISTANCE]`` is how far it lies outside the workspace.
UNREACHABLE = 1
#: Limits respected and every reaching branch leaves them: the chosen entries hold the nearest.
OUTSIDE_LIMITS = 2
#: :func:`one_at` only: an input is not finite, a coordinate exceeds MAX_COORDINATE or ω is not reduced.
INVALID = 3
#: :func:`single_at` only: the first code of an answer ready to return (``ACCEPTED + 2 * branch + within``).
ACCEPTED = 4


def constants(pf, lower, upper, q_idx, exact):  # noqa: ANN001, ANN201
    """The :data:`SIZE` constants of a finger, read-only (see the indices above).

    Args:
        pf: Its :class:`~graspopt.model.structure.PaperFinger`.
        lower: Its 4 lower joint limits [rad].
        upper: Its 4 upper joint limits [rad].
        q_idx: Its 4 columns of the hand's configuration.
        exact: Whether the paper structure is the finger itself.
    """
    k = np.zeros(SIZE)
    k[BASE : BASE + 3] = pf.base_translation
    k[AXES : AXES + 9] = np.stack(
        [pf.base_rotation @ pf.e_x, pf.base_rotation @ pf.e_y, pf.base_rotation @ pf.e_z]
    ).reshape(9)
    k[U2], k[V2] = pf.p2
    k[L2], k[L3], k[L4] = pf.lengths
    psi2, psi3, psi4 = (float(v) for v in pf.zero_angles)
    k[PSI2], k[PSI32], k[PSI43] = psi2, psi3 - psi2, psi4 - psi3
    k[S2], k[S3], k[S4] = pf.signs
    l2, l3 = float(k[L2]), float(k[L3])
    k[K_SUM], k[K_DEN] = l2 * l2 + l3 * l3, 2.0 * l2 * l3
    k[OUTER], k[INNER] = l2 + l3, abs(l2 - l3)
    lo, hi = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    k[LOWER : LOWER + 4], k[UPPER : UPPER + 4] = lo, hi
    k[LOWER_SLACK : LOWER_SLACK + 4] = [float(v) - LIMIT_TOLERANCE for v in lo]
    k[UPPER_SLACK : UPPER_SLACK + 4] = [float(v) + LIMIT_TOLERANCE for v in hi]
    k[MIDDLE : MIDDLE + 4] = 0.5 * (lo + hi)
    k[Q_IDX : Q_IDX + 4] = q_idx
    k[EXACT] = 1.0 if exact else 0.0
    k.setflags(write=False)
    return k


def local_tape(tape, q_idx):  # noqa: ANN001, ANN201
    """A frame's kinematics tape reading one finger's joints as q[0..3] and every other joint as q[4] (= 0).

    The FK of ``q`` (4,) followed by a 0 equals the tape's FK of the hand's configuration that
    holds ``q`` in the finger's columns and 0 elsewhere (a mimic joint of another finger moves
    by its offset, as there). Read-only.
    """
    out = np.array(tape, dtype=float)
    where = {int(j): float(i) for i, j in enumerate(q_idx)}
    for row in out:
        if row[0] != FIXED:
            row[1] = where.get(int(row[1]), 4.0)
    out.setflags(write=False)
    return out


# ------------------------------------------------------------------ the scalar core


def remainder_2pi(x):  # noqa: ANN001, ANN201
    """``math.remainder(x, 2π)`` for a finite ``x``, bit for bit (numba has no ``math.remainder``).

    ``|x| <= π``: x itself. ``π < |x| <= 4π``: ``|x| − 2π`` (exact by Sterbenz's lemma) and, when
    that exceeds π, 2π less again (exact too); at exactly π the even multiple wins (−π). Both
    candidates are computed and one is selected (no branch on the data: a mispredicted branch
    costs more than two subtractions). Beyond 4π: CPython's own algorithm (``m_remainder``,
    ``fmod`` as ``%`` of non-negative operands, which is exact).
    """
    ax = abs(x)
    if ax <= _FOUR_PI:
        d = ax - _TWO_PI
        e = d - _TWO_PI
        r = math.copysign(1.0, x) * (d if d < _PI else e)
        return x if ax <= _PI else r
    m = ax % _TWO_PI
    c = _TWO_PI - m
    if m < c:
        r = m
    elif m > c:
        r = -c
    else:  # half-way: the even multiple
        r = m - 2.0 * ((0.5 * (ax - m)) % _TWO_PI)
    return math.copysign(1.0, x) * r


def local_at(k, p0, p1, p2):  # noqa: ANN001, ANN201
    """A target (W) [m] in the finger's base frame: ``x, y, z`` along e_x, e_y, e_z [m].

    ``Σ_i A[row, i] (p_i − base_i)`` over the nonzero ``A[row, i]`` only, with no product for
    ±1 and no difference for a zero base coordinate (a palm-aligned finger has mostly those).
    """
    d0 = p0 - k[BASE] if k[BASE] != 0.0 else p0
    d1 = p1 - k[BASE + 1] if k[BASE + 1] != 0.0 else p1
    d2 = p2 - k[BASE + 2] if k[BASE + 2] != 0.0 else p2
    x = _row_at(k, AXES, d0, d1, d2)
    y = _row_at(k, AXES + 3, d0, d1, d2)
    z = _row_at(k, AXES + 6, d0, d1, d2)
    return x, y, z


def _row_at(k, i, d0, d1, d2):  # noqa: ANN001, ANN202
    """``Σ_j k[i + j] d_j`` over the nonzero coefficients, left to right."""
    acc = 0.0
    first = True
    for j in range(3):
        a = k[i + j]
        if a != 0.0:
            d = d0 if j == 0 else (d1 if j == 1 else d2)
            t = d if a == 1.0 else (-d if a == -1.0 else a * d)
            if first:
                acc = t
                first = False
            else:
                acc = acc + t
    return acc


def _clip_unit(v):  # noqa: ANN001, ANN202
    """``min(1.0, max(-1.0, v))``."""
    m = v if v > -1.0 else -1.0
    return m if m < 1.0 else 1.0


def centre_at(k, a, b, c, d):  # noqa: ANN001, ANN201
    """The finger's joint values (4 floats [rad]) clipped to its exact limits: the centre of the branch costs."""
    l0, l1, l2, l3 = k[LOWER], k[LOWER + 1], k[LOWER + 2], k[LOWER + 3]
    h0, h1, h2, h3 = k[UPPER], k[UPPER + 1], k[UPPER + 2], k[UPPER + 3]
    return (
        a if l0 <= a <= h0 else (l0 if a < l0 else h0),
        b if l1 <= b <= h1 else (l1 if b < l1 else h1),
        c if l2 <= c <= h2 else (l2 if c < l2 else h2),
        d if l3 <= d <= h3 else (l3 if d < l3 else h3),
    )


def _signed(s, v):  # noqa: ANN001, ANN202
    """``s · v`` for an axis sign s = ±1: a negation, not a product."""
    return v if s > 0.0 else -v


def solve_at(k, p0, p1, p2, omega, c0, c1, c2, c3, respect_limits, out, o):  # noqa: ANN001, ANN201, PLR0913
    """The closed form of one target, every branch, written into ``out[o : o + 32]``; returns the status.

    Args:
        k: The finger's constants (:func:`constants`).
        p0: Target contact point, W, x [m] (finite, ``|p_i| <= MAX_COORDINATE``).
        p1: y [m].
        p2: z [m].
        omega: Distal angle [rad], in [−π, π].
        c0: Centre of the branch costs (:func:`centre_at`) for θ1 [rad]; also θ1 when the
            target lies on the yaw axis.
        c1: for θ2 [rad].
        c2: for θ3 [rad].
        c3: for θ4 [rad].
        respect_limits: Choose among the branches within the limits only.
        out: Output (float64), :data:`OUT` entries from ``o`` (the first 32 written).
        o: Offset into ``out``.

    Returns:
        :data:`SOLVED`, :data:`UNREACHABLE` or :data:`OUTSIDE_LIMITS` (also in ``out[o + STATUS]``).
    """
    x, y, z = local_at(k, p0, p1, p2)
    l2, l3, l4 = k[L2], k[L3], k[L4]
    psi2, psi32, k_sum, k_den = k[PSI2], k[PSI32], k[K_SUM], k[K_DEN]
    s2, s3, s4 = k[S2], k[S3], k[S4]
    rho = math.sqrt(x * x + y * y)
    psi = c0 if rho < AXIS_TOLERANCE else math.atan2(y, x)  # eq. (10) as atan2
    sin_w = math.sin(omega)
    cos_w = math.cos(omega)
    wv = z - l4 * sin_w - k[V2]  # eq. (3): wrist height over joint 2
    wv2 = wv * wv
    l4c = l4 * cos_w + k[U2]
    psi43 = k[PSI43] - omega
    lo0, lo1, lo2, lo3 = k[LOWER_SLACK], k[LOWER_SLACK + 1], k[LOWER_SLACK + 2], k[LOWER_SLACK + 3]
    hi0, hi1, hi2, hi3 = k[UPPER_SLACK], k[UPPER_SLACK + 1], k[UPPER_SLACK + 2], k[UPPER_SLACK + 3]
    distance = math.inf
    best = -1  # the first of the smallest cost in the pool
    best_cost = 0.0
    near = -1  # the first of the smallest cost among the reaching branches
    near_cost = 0.0
    for i in range(2):  # reach +1, −1; the two elbows of a reach share κ and θ1
        # Eq. (2) with sign(c2x) as the reach branch; θ1 + π for reach −1.
        t1 = psi if i == 0 else psi + math.pi
        wu = rho - l4c if i == 0 else -rho - l4c
        r2 = wu * wu + wv2
        kappa = (r2 - k_sum) / k_den
        if abs(kappa) > 1.0 + ACOS_TOLERANCE:
            r = math.sqrt(r2)  # the wrist outside the L2–L3 annulus
            d = r - k[OUTER] if kappa > 1.0 else (k[INNER] - r if kappa < -1.0 else 0.0)
            distance = d if d < distance else distance
            for b in range(2 * i, 2 * i + 2):
                out[o + BRANCH_Q + 4 * b] = c0
                out[o + BRANCH_Q + 4 * b + 1] = c1
                out[o + BRANCH_Q + 4 * b + 2] = c2
                out[o + BRANCH_Q + 4 * b + 3] = c3
                out[o + REACH + b] = 0.0
                out[o + INSIDE + b] = 0.0
            continue
        kc = _clip_unit(kappa)
        sq = math.sqrt(1.0 - kc * kc)
        acos_k = math.atan2(sq, kc)  # eqs. (4)-(5): |δ| = acos κ, δ = φ3 − φ2
        gamma = math.atan2(l3 * sq, l2 + l3 * kc)  # eqs. (6)-(7)
        base = math.atan2(wv, wu)
        # Each angle's 2π-representative nearest the centre.
        q0 = c0 + remainder_2pi(t1 - c0)
        inside0 = (lo0 <= q0) & (q0 <= hi0)  # & on bools: no branch on the data
        e0 = q0 - c0
        cost0 = e0 * e0
        for j in range(2):  # elbow +1 (the paper's branch a: δ = −acos κ < 0), −1
            b = 2 * i + j
            phi2 = base + gamma if j == 0 else base - gamma
            delta = -acos_k if j == 0 else acos_k
            t2 = _signed(s2, psi2 - phi2)
            t3 = _signed(s3, psi32 - delta)
            t4 = _signed(s4, psi43 + (phi2 + delta))  # eq. (8), corrected
            q1 = c1 + remainder_2pi(t2 - c1)
            q2 = c2 + remainder_2pi(t3 - c2)
            q3 = c3 + remainder_2pi(t4 - c3)
            inside = inside0 & (lo1 <= q1) & (q1 <= hi1) & (lo2 <= q2) & (q2 <= hi2) & (lo3 <= q3) & (q3 <= hi3)
            e1, e2, e3 = q1 - c1, q2 - c2, q3 - c3
            cost = cost0 + e1 * e1 + e2 * e2 + e3 * e3
            out[o + BRANCH_Q + 4 * b] = q0
            out[o + BRANCH_Q + 4 * b + 1] = q1
            out[o + BRANCH_Q + 4 * b + 2] = q2
            out[o + BRANCH_Q + 4 * b + 3] = q3
            out[o + REACH + b] = 1.0
            out[o + INSIDE + b] = 1.0 if inside else 0.0
            # the first of the smallest cost: selected, not branched on
            nearer = (near < 0) | (cost < near_cost)
            near = b if nearer else near
            near_cost = cost if nearer else near_cost
            better = (inside | (not respect_limits)) & ((best < 0) | (cost < best_cost))
            best = b if better else best
            best_cost = cost if better else best_cost
    if near < 0:
        status = UNREACHABLE
        out[o + BRANCH] = 0.0
        out[o + Q], out[o + Q + 1], out[o + Q + 2], out[o + Q + 3] = c0, c1, c2, c3
        out[o + WITHIN] = 0.0
        out[o + DISTANCE] = distance
    else:
        status = SOLVED
        if best < 0:
            status = OUTSIDE_LIMITS
            best = near
        out[o + BRANCH] = float(best)
        for j in range(4):
            out[o + Q + j] = out[o + BRANCH_Q + 4 * best + j]
        out[o + WITHIN] = out[o + INSIDE + best]
        out[o + DISTANCE] = 0.0
    out[o + STATUS] = float(status)
    return status


def residual_at(tape, fq, p0, p1, p2):  # noqa: ANN001, ANN201
    """The FK distance [m] of a configuration's contact point from the target ``(p0, p1, p2)`` [m].

    Args:
        tape: The finger's contact frame tape (:func:`local_tape`).
        fq: ``(1, 5)``: the finger's 4 joint values [rad], then 0.0 (every other joint).
        p0: Target x [m].
        p1: y [m].
        p2: z [m].
    """
    _, _, _, _, _, _, _, _, _, c0, c1, c2 = chain_at(tape, 0, tape.shape[0], fq, 0, None)
    e0, e1, e2 = c0 - p0, c1 - p1, c2 - p2
    return math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)


def one_at(k, tape, p, omega, q_near, respect_limits, out):  # noqa: ANN001, ANN201
    """A single closed form: the inputs' numbers checked, the centre, :func:`solve_at` and the FK check.

    Args:
        k: The finger's constants (:func:`constants`).
        tape: Its contact frame's tape (:func:`local_tape`).
        p: Target contact point (3,), W [m].
        omega: Distal angle [rad], in [−π, π] (else INVALID).
        q_near: The hand's configuration (nq,) [rad], or an empty array (the centre is then the
            middle of the ranges).
        respect_limits: As :func:`solve_at`.
        out: Output (:data:`OUT` floats): :func:`solve_at`'s, the target at ``TARGET`` and, when
            SOLVED and the finger is exact, the FK check's distance at ``RESIDUAL``.

    Returns:
        A status of :func:`solve_at`, or :data:`INVALID` (nothing written) when a coordinate or
        ω is not finite, a coordinate exceeds MAX_COORDINATE, ω is outside [−π, π] or
        ``q_near`` has a non-finite value.
    """
    p0, p1, p2 = p[0], p[1], p[2]
    if not (math.isfinite(p0) and math.isfinite(p1) and math.isfinite(p2) and -_PI <= omega <= _PI):
        return INVALID
    if abs(p0) > MAX_COORDINATE or abs(p1) > MAX_COORDINATE or abs(p2) > MAX_COORDINATE:
        return INVALID
    if q_near.shape[0] == 0:
        c0, c1, c2, c3 = k[MIDDLE], k[MIDDLE + 1], k[MIDDLE + 2], k[MIDDLE + 3]
    else:
        for j in range(q_near.shape[0]):
            if not math.isfinite(q_near[j]):
                return INVALID
        c0, c1, c2, c3 = centre_at(
            k, q_near[int(k[Q_IDX])], q_near[int(k[Q_IDX + 1])], q_near[int(k[Q_IDX + 2])], q_near[int(k[Q_IDX + 3])]
        )
    status = solve_at(k, p0, p1, p2, omega, c0, c1, c2, c3, respect_limits, out, 0)
    out[TARGET], out[TARGET + 1], out[TARGET + 2] = p0, p1, p2
    if status == SOLVED and k[EXACT] != 0.0:
        fq = out[FK_Q : FK_Q + 5].reshape((1, 5))
        for j in range(4):
            fq[0, j] = out[Q + j]
        fq[0, 4] = 0.0
        out[RESIDUAL] = residual_at(tape, fq, p0, p1, p2)
    return status


def single_at(k, tape, p, omega, q_near, respect_limits, out):  # noqa: ANN001, ANN201
    """:func:`one_at`, with an answer ready to return encoded in the status (the single closed_form call).

    Returns:
        ``ACCEPTED + 2 * b + w`` when :func:`one_at` solved it, the finger is exact and the FK
        check's distance ``out[RESIDUAL]`` is within FK_TOLERANCE: ``b`` the chosen branch,
        ``w`` 1 if it is within the limits (``out[INSIDE + b]``); else :func:`one_at`'s status.
        ``out`` as :func:`one_at` writes it.
    """
    status = one_at(k, tape, p, omega, q_near, respect_limits, out)
    if status != SOLVED or k[EXACT] == 0.0 or not out[RESIDUAL] <= FK_TOLERANCE:
        return status
    b = int(out[BRANCH])
    return ACCEPTED + 2 * b + (1 if out[INSIDE + b] != 0.0 else 0)


def many_at(
    k, tape, p, w, q_near, respect_limits, q, branch, reachable, within, distance, bq, breach, bvalid, residual
):  # noqa: ANN001, ANN201, PLR0913, E501
    """A batch of closed forms (a chunk of :func:`~graspopt.solvers.closed_form.closed_form_batch`).

    Args:
        k: The finger's constants.
        tape: Its contact frame's tape (:func:`local_tape`).
        p: Targets (n, 3), W [m].
        w: Distal angles (n,) [rad], each in [−π, π] unless not finite.
        q_near: (n, nq) one configuration a target, (1, nq) one for all, or (0, nq): the middle
            of the ranges.
        respect_limits: As :func:`solve_at` (a row whose reaching branches all leave the limits
            gets the nearest of them, ``within`` False).
        q: Output (n, 4), the chosen branch [rad] (the unclipped q_near, or the middle, where
            no branch reaches).
        branch: Output (n,), its index into BRANCHES (0 where none reaches).
        reachable: Output (n,).
        within: Output (n,), the chosen branch within the limits.
        distance: Output (n,), outside the workspace [m] (0 where reachable).
        bq: Output (n, 4, 4) every branch's q (the fill where it does not reach), or
            (0, 4, 4): not written.
        breach: Output (n, 4), whether each branch reaches.
        bvalid: Output (n, 4), reaches and is within the limits.
        residual: Output (n,), the FK distance of the chosen branch's contact point from its
            target [m] (:func:`residual_at`), 0 where unreachable.

    Returns:
        ``(bad, worst)``: bad = 1 if a value is not finite, a coordinate exceeds
        MAX_COORDINATE or an ω is outside [−π, π] (the outputs are then incomplete), else 0;
        worst = the first row of the largest residual (0 for an empty batch).
    """
    n = p.shape[0]
    scratch = np.empty(OUT)
    fq = np.zeros((1, 5))
    nq = q_near.shape[1]
    per_row = q_near.shape[0] == n  # (1, nq) for one target: the same either way
    f0, f1, f2, f3 = k[MIDDLE], k[MIDDLE + 1], k[MIDDLE + 2], k[MIDDLE + 3]
    i0, i1, i2, i3 = int(k[Q_IDX]), int(k[Q_IDX + 1]), int(k[Q_IDX + 2]), int(k[Q_IDX + 3])
    if q_near.shape[0] > 0 and not per_row:
        for j in range(nq):
            if not math.isfinite(q_near[0, j]):
                return 1, 0
        f0, f1, f2, f3 = q_near[0, i0], q_near[0, i1], q_near[0, i2], q_near[0, i3]
    c0, c1, c2, c3 = centre_at(k, f0, f1, f2, f3)
    with_bq = bq.shape[0] > 0
    worst, worst_r = 0, -1.0
    for g in range(n):
        p0, p1, p2, om = p[g, 0], p[g, 1], p[g, 2], w[g]
        if not (math.isfinite(p0) and math.isfinite(p1) and math.isfinite(p2) and -_PI <= om <= _PI):
            return 1, 0
        if abs(p0) > MAX_COORDINATE or abs(p1) > MAX_COORDINATE or abs(p2) > MAX_COORDINATE:
            return 1, 0
        if per_row and nq > 0:
            for j in range(nq):
                if not math.isfinite(q_near[g, j]):
                    return 1, 0
            f0, f1, f2, f3 = q_near[g, i0], q_near[g, i1], q_near[g, i2], q_near[g, i3]
            c0, c1, c2, c3 = centre_at(k, f0, f1, f2, f3)
        status = solve_at(k, p0, p1, p2, om, c0, c1, c2, c3, respect_limits, scratch, 0)
        ok = status != UNREACHABLE
        reachable[g] = ok
        branch[g] = int(scratch[BRANCH])
        within[g] = scratch[WITHIN] != 0.0
        distance[g] = scratch[DISTANCE]
        for b in range(4):
            hit = scratch[REACH + b] != 0.0
            breach[g, b] = hit
            bvalid[g, b] = hit and scratch[INSIDE + b] != 0.0
            if with_bq:
                if hit:
                    for j in range(4):
                        bq[g, b, j] = scratch[BRANCH_Q + 4 * b + j]
                else:
                    bq[g, b, 0], bq[g, b, 1], bq[g, b, 2], bq[g, b, 3] = f0, f1, f2, f3
        if ok:
            for j in range(4):
                v = scratch[Q + j]
                q[g, j] = v
                fq[0, j] = v
            r = residual_at(tape, fq, p0, p1, p2)
        else:
            q[g, 0], q[g, 1], q[g, 2], q[g, 3] = f0, f1, f2, f3
            r = 0.0
        residual[g] = r
        if r > worst_r:
            worst, worst_r = g, r
    return 0, worst


# ------------------------------------------------------------------ the compiled kernels


def _solve_signature():  # noqa: ANN202
    from numba import types as t

    k_t = t.Array(t.float64, 1, "C", readonly=True)
    f = t.float64
    return t.int64(k_t, f, f, f, f, f, f, f, f, t.boolean, t.float64[::1], t.int64)


def _one_signature():  # noqa: ANN202
    from numba import types as t

    k_t = t.Array(t.float64, 1, "C", readonly=True)
    tape_t = t.Array(t.float64, 2, "C", readonly=True)
    v_t = t.Array(t.float64, 1, "A", readonly=True)
    return t.int64(k_t, tape_t, v_t, t.float64, v_t, t.boolean, t.float64[::1])


def _many_signature():  # noqa: ANN202
    from numba import types as t

    k_t = t.Array(t.float64, 1, "C", readonly=True)
    tape_t = t.Array(t.float64, 2, "C", readonly=True)
    m_t = t.Array(t.float64, 2, "A", readonly=True)
    w_t = t.Array(t.float64, 1, "A", readonly=True)
    b1, b2 = t.boolean[::1], t.boolean[:, ::1]
    return t.UniTuple(t.int64, 2)(
        k_t, tape_t, m_t, w_t, m_t, t.boolean,
        t.float64[:, ::1], t.intp[::1], b1, b1, t.float64[::1], t.float64[:, :, ::1], b2, b2, t.float64[::1],
    )  # fmt: skip


#: The helpers the kernels call, the FK's included: pass them to a :class:`~graspopt.model.jit.Kernel`
#: that calls :func:`solve_at` or :func:`residual_at` (registered with numba; LLVM inlines them
#: where it sees fit: numba's own IR inlining, ``"always"``, warns about its SSA here and compiles slower).
HELPERS = (*_FK_HELPERS, remainder_2pi, local_at, _row_at, _clip_unit, centre_at, _signed, solve_at, residual_at)


def _kernels(stamp: int):  # noqa: ANN202
    """:func:`solve_at`, :func:`one_at`, :func:`single_at` and :func:`many_at` as the kernels' own functions.

    ``stamp`` (:func:`graspopt.model.jit.source_stamp` of the FK helpers' module and of
    :mod:`~graspopt.solvers.polish`, whose ``FK_TOLERANCE`` the code holds as a constant) is a
    closure value: numba hashes it into the cache key, so an edit of either recompiles them
    (numba's own key is this file only).
    """

    def solve(k, p0, p1, p2, omega, c0, c1, c2, c3, respect_limits, out, o):  # noqa: ANN001, ANN202, PLR0913
        if stamp < 0:  # never: the stamp is >= 0 (it only keys numba's cache)
            return -1
        return solve_at(k, p0, p1, p2, omega, c0, c1, c2, c3, respect_limits, out, o)

    def one(k, tape, p, omega, q_near, respect_limits, out):  # noqa: ANN001, ANN202
        if stamp < 0:  # never, as above
            return -1
        return one_at(k, tape, p, omega, q_near, respect_limits, out)

    def single(k, tape, p, omega, q_near, respect_limits, out):  # noqa: ANN001, ANN202
        if stamp < 0:  # never, as above
            return -1
        return single_at(k, tape, p, omega, q_near, respect_limits, out)

    def many(
        k, tape, p, w, q_near, respect_limits, q, branch, reachable, within, distance, bq, breach, bvalid, residual
    ):  # noqa: ANN001, ANN202, PLR0913, E501
        if stamp < 0:  # never, as above
            return -1, -1
        return many_at(
            k, tape, p, w, q_near, respect_limits, q, branch, reachable, within, distance, bq, breach, bvalid, residual
        )  # noqa: E501

    return solve, one, single, many


_SOLVE, _ONE, _SINGLE, _MANY = _kernels(source_stamp([kinematics, polish]))
#: :func:`solve_at` compiled (nogil): ``SOLVE(k, p0, p1, p2, omega, c0, c1, c2, c3, respect_limits, out, o)``.
SOLVE = Kernel(_SOLVE, _solve_signature, HELPERS)
#: :func:`one_at` compiled (nogil).
ONE = Kernel(_ONE, _one_signature, (*HELPERS, one_at))
#: :func:`single_at` compiled (nogil): the single closed_form call.
SINGLE = Kernel(_SINGLE, _one_signature, (*HELPERS, one_at, single_at))
#: :func:`many_at` compiled (nogil).
MANY = Kernel(_MANY, _many_signature, (*HELPERS, many_at))
