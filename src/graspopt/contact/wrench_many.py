"""Three or more fingertips: the corner choice by branch and bound, each leaf solved exactly.

The model and its reasoning are in :mod:`graspopt.contact.wrench`: one interval point per
fingertip, the inscribed pyramid of ``edges`` generators for each cone, θ* the smallest cone
half-angle that holds. This module finds θ* of each grasp of a batch with two kinds of LP:

- *feasible* ``(choice, θ)``: do forces on the pyramids' generators at half-angle θ, each
  fingertip's through its chosen corner or spread over its four corners, balance the wrench?
  (``A x = b, x >= 0``; rows: the wrench, then ``Σ n · f = 1`` without a load or
  ``n_i · f_i <= F_grip`` with one.)
- *ratio* ``(leaf, s, D)``: one step of the Crouzeix–Ferland–Schaible method for the smallest
  ``s = tan θ`` of a leaf. With ``f_i = u_i n_i + Σ_j v_ij e_ij`` (``u, v >= 0``, ``e_ij`` the
  unit tangent directions of the generators), fingertip i lies in the pyramid of ``tan θ = s``
  iff ``Σ_j v_ij <= s u_i`` for some such v, so ``tan θ*`` of the leaf is the generalized
  linear-fractional program ``min max_i Σ_j v_ij / u_i``. A step solves
  ``min t  s.t.  Σ_j v_ij − s u_i <= t D_i`` (+ the wrench and scale / grip rows) with
  ``D_i > 0`` the previous step's normal forces: value ``t >= 0`` proves that no forces of the
  leaf hold below s (for any D >= 0), else the new forces' pyramid level is below s and is the
  next s. It converges superlinearly: 2–6 steps to round-off (``RATIO_STOP``).

The search (one grasp, :func:`_search`)
---------------------------------------
A *node* fixes the corners of the first fingertips and spreads the others' forces over their
four corners: its feasibility relaxes every choice below it (a force at ``Σ w_k p_k`` is the
sum of the forces ``w_k f`` at the corners); the root spreads all, a leaf fixes all.

1. The first level: without a wrench, the best pair's closed-form squeeze (a corner solution
   with the other fingertips idle) less ``tolerance``; the root infeasible there proves the
   pair optimal in one LP. With a wrench, λ (then π/2 if nothing holds at λ).
2. Depth first over the corners, the most loaded corner of the parent's LP solution first; a
   node (a leaf too) infeasible at the level ``min(incumbent − tolerance, cap)`` is cut
   (nothing below it beats the incumbent by more than ``tolerance``); a feasible leaf gets its
   exact θ* by ratio steps from its forces' own level down; after a better leaf the root is
   asked again at the new level, and its infeasibility ends the search.

Every node's LP is the root's at the same θ with the columns of the corners it does not choose
fixed at zero, in one moment frame per grasp, so a node starts from its parent's final basis:
phase 1 then only drives the dropped columns out (1–2 pivots where the node is feasible, 6–8
where not, against 18–24 from the all-artificial basis), and a leaf's ratio steps start from the
previous step's basis. The simplex checks that a start is a feasible basis of the LP asked (a
level that changed since may have made it infeasible) and otherwise starts cold.

So θ* is exact (to round-off) for the leaf it reports, and no other leaf is better by more than
``tolerance``.

One implementation, two LP engines
----------------------------------
The search, the LPs' assembly and the simplex are plain Python written for numba (loops over
scalars and preallocated arrays). :func:`search_many` runs them compiled (``backend="auto"``
or ``"compiled"``): numba compiles :func:`_search_batch` on first use in a process and caches
the machine code (``cache=True``, as :mod:`graspopt.contact.lines`), and every LP is answered
by :func:`graspopt.contact.wrench_lp.simplex`. With ``backend="highs"`` the very same Python
runs in CPython and :func:`_lp` hands each LP to HiGHS through CasADi's ``conic``: the
reference path, the same LPs and the same search (``tests/contact/test_wrench_many.py`` and
``studies/wrench_engines.py`` compare the two). :func:`_lp` is that switch: in CPython it calls
HiGHS, compiled it is overloaded by the simplex. A grasp on which the simplex hits its pivot
limit (never seen) is searched again on HiGHS. numba's cache is keyed on this file's
modification time only: after an edit of :mod:`graspopt.contact.wrench_lp` alone, touch this
file (an install writes both anew).

Thread safety: the compiled search allocates its scratch arrays per call and releases the GIL
(``nogil``); the compilation runs once under a lock; the HiGHS solver objects are cached per
problem shape and each solve holds a lock, so threads share them safely (and serialise on them).
"""

from __future__ import annotations

import math
import threading
from types import SimpleNamespace
from typing import Any

import numpy as np

from ..errors import SolverFailed
from . import wrench_lp
from .wrench_lp import INFEASIBLE, OPTIMAL, UNSOLVED, _workspace, simplex

__all__ = ["BACKENDS", "compiled", "search_many"]

#: The LP engines: ``"auto"`` (the compiled simplex), ``"compiled"`` (the same), ``"highs"``
#: (HiGHS through CasADi, the reference).
BACKENDS = ("auto", "compiled", "highs")

_MIN_LENGTH = 1e-9  # [m] the shortest moment arm scale (as wrench.MIN_CONTACT_DISTANCE)
#: Most Crouzeix–Ferland–Schaible steps per leaf (seen: 2–6 to round-off).
RATIO_STEPS = 30
#: A step that improves tan θ by less than this (relative), or an LP value above −this, ends them.
RATIO_STOP = 1e-12
#: Smallest first denominator of a ratio step, relative to the largest (any positive one keeps
#: the step's certificate valid; zero would pin an idle fingertip at the level).
LOAD_FLOOR = 1e-3

#: A leaf is first asked the feasibility LP at the level (warm, from its parent's basis) where
#: ``tan(level) <=`` this; above it (θ > 89.94°, the LP's grip rows have coefficients
#: ``cos θ < 1e-3``, and at π/2 − 1e-9 HiGHS answered "optimal" with forces 0.19 N off balance)
#: the ratio steps start from the parent's loads, as they do on a failing check's level anyway.
LEAF_CHECK = 1e3

_TOP = math.pi / 2 - 1e-9  # the highest level asked: cos θ > 0 (the normalisation and grip need it)


# --------------------------------------------------------------------------------------------
# The LPs of a node, assembled column-major into scratch arrays
# --------------------------------------------------------------------------------------------


def _frame(pts, count, w, loaded, wb):  # noqa: ANN001, ANN202
    """Moments about the points' centroid o per length ρ; the wrench rows ``wb`` in that frame.

    Returns ``(o0, o1, o2, ρ)``; ``wb[:6]`` = ``−(F, (τ − o × F) / ρ)`` (zeros without a load).
    """
    o0, o1, o2 = 0.0, 0.0, 0.0
    for p in range(count):
        o0 += pts[p, 0]
        o1 += pts[p, 1]
        o2 += pts[p, 2]
    o0, o1, o2 = o0 / count, o1 / count, o2 / count
    rho = 0.0
    for p in range(count):
        d0, d1, d2 = pts[p, 0] - o0, pts[p, 1] - o1, pts[p, 2] - o2
        rho = max(rho, math.sqrt(d0 * d0 + d1 * d1 + d2 * d2))
    rho = max(rho, _MIN_LENGTH)
    for r in range(6):
        wb[r] = 0.0
    if loaded:
        f0, f1, f2 = w[0], w[1], w[2]
        wb[0], wb[1], wb[2] = -f0, -f1, -f2
        wb[3] = -(w[3] - (o1 * f2 - o2 * f1)) / rho
        wb[4] = -(w[4] - (o2 * f0 - o0 * f2)) / rho
        wb[5] = -(w[5] - (o0 * f1 - o1 * f0)) / rho
    return o0, o1, o2, rho


def _column(at, j, g0, g1, g2, a0, a1, a2):  # noqa: ANN001, ANN202
    """Column j's wrench rows: a force g at arm a (moment per ρ)."""
    at[0, j], at[1, j], at[2, j] = g0, g1, g2
    at[3, j] = a1 * g2 - a2 * g1
    at[4, j] = a2 * g0 - a0 * g2
    at[5, j] = a0 * g1 - a1 * g0


def _feasibility_lp(g, theta, sc):  # noqa: ANN001, ANN202
    """The root's LP at θ: forces on the pyramids' generators balance the wrench, ``A x = b, x >= 0``.

    Columns: (fingertip i, corner q, edge j) generators ``cos θ n_i + sin θ e_ij`` at column
    ``(4 i + q) m + j``, then a grip slack per fingertip (loaded). Rows: the wrench (force,
    moment about the centroid of all interval points per ρ), then ``Σ n · f = 1`` (no load) or
    ``n_i · f_i + slack_i = F_grip`` (loaded). A node's LP is this one with the columns of the
    corners it does not choose fixed at zero (:func:`_ask`), so a child can start from its
    parent's basis. Built once per θ (kept in ``sc[12]``). Returns ``(rows, cols)``.
    """
    points, axes, w, loaded, grip, phis = g
    normal, t1, t2, cphi, sphi = axes[0], axes[1], axes[2], phis[0], phis[1]
    at, b, pts, memo = sc[0], sc[1][0], sc[2], sc[12]
    n, edges = points.shape[0], cphi.shape[0]
    rows = 6 + (n if loaded else 1)
    gens = 4 * n * edges
    cols = gens + (n if loaded else 0)
    if memo[0] == theta:
        return rows, cols
    memo[0] = theta
    for i in range(n):
        for q in range(4):
            for c in range(3):
                pts[4 * i + q, c] = points[i, q, c]
    o0, o1, o2, rho = _frame(pts, 4 * n, w, loaded, b)
    cos, sin = math.cos(theta), math.sin(theta)
    for p in range(4 * n):
        i = p // 4
        a0, a1, a2 = (pts[p, 0] - o0) / rho, (pts[p, 1] - o1) / rho, (pts[p, 2] - o2) / rho
        for m in range(edges):
            j = p * edges + m
            e0 = cphi[m] * t1[i, 0] + sphi[m] * t2[i, 0]
            e1 = cphi[m] * t1[i, 1] + sphi[m] * t2[i, 1]
            e2 = cphi[m] * t1[i, 2] + sphi[m] * t2[i, 2]
            g0, g1, g2 = cos * normal[i, 0] + sin * e0, cos * normal[i, 1] + sin * e1, cos * normal[i, 2] + sin * e2
            _column(at, j, g0, g1, g2, a0, a1, a2)
            for r in range(6, rows):
                at[r, j] = 0.0
            at[6 + i if loaded else 6, j] = cos
    if loaded:
        for i in range(n):
            for r in range(rows):
                at[r, gens + i] = 0.0
            at[6 + i, gens + i] = 1.0
            b[6 + i] = grip
    else:
        b[6] = 1.0
    return rows, cols


def _ratio_lp(g, choice, s, load, sc):  # noqa: ANN001, ANN202
    """One Crouzeix–Ferland–Schaible step of a leaf: ``min t`` over forces through one point each.

    Force ``f_i = u_i n_i + Σ_j v_ij e_ij`` (u, v >= 0), constraints ``Σ_j v_ij − s u_i <= t
    D_i`` (as ``(Σ_j v_ij − s u_i) / (1 + s) <= t' D_i``, ``t' = t / (1 + s)``: entries of
    order one) with ``D_i = load[i]`` and the wrench / scale / grip rows of
    :func:`_feasibility_lp`.
    Columns: u (n), v (n m), ratio slacks (n), grip slacks (n, loaded), t⁺, t⁻; rows: wrench
    (6), scale (1) or grip (n), ratio (n). Returns ``(rows, cols)``.
    """
    points, axes, w, loaded, grip, phis = g
    normal, t1, t2, cphi, sphi = axes[0], axes[1], axes[2], phis[0], phis[1]
    at, b, c, pts = sc[10], sc[11][0], sc[11][1], sc[2]
    n, edges = points.shape[0], cphi.shape[0]
    for i in range(n):
        for q in range(3):
            pts[i, q] = points[i, choice[i], q]
    o0, o1, o2, rho = _frame(pts, n, w, loaded, b)
    nv = n * edges
    r0 = 6 + (n if loaded else 1)
    rows = r0 + n
    cols = 3 * n + nv + (n if loaded else 0) + 2
    # the ratio rows scaled to O(1) entries (s reaches tan(π/2 − 1e-9) = 1e9), t with them: the
    # LP's t is the step's t / (1 + s), of the same sign, and of order one
    scale = 1.0 / (1.0 + s)
    for j in range(cols):
        c[j] = 0.0
        for r in range(rows):
            at[r, j] = 0.0
    for i in range(n):
        a0, a1, a2 = (pts[i, 0] - o0) / rho, (pts[i, 1] - o1) / rho, (pts[i, 2] - o2) / rho
        _column(at, i, normal[i, 0], normal[i, 1], normal[i, 2], a0, a1, a2)
        at[6 + i if loaded else 6, i] = 1.0
        at[r0 + i, i] = -s * scale
        for m in range(edges):
            j = n + i * edges + m
            e0 = cphi[m] * t1[i, 0] + sphi[m] * t2[i, 0]
            e1 = cphi[m] * t1[i, 1] + sphi[m] * t2[i, 1]
            e2 = cphi[m] * t1[i, 2] + sphi[m] * t2[i, 2]
            _column(at, j, e0, e1, e2, a0, a1, a2)
            at[r0 + i, j] = scale
        at[r0 + i, n + nv + i] = scale
        if loaded:
            at[6 + i, 2 * n + nv + i] = 1.0
            b[6 + i] = grip
        at[r0 + i, cols - 2] = -load[i]
        at[r0 + i, cols - 1] = load[i]
        b[r0 + i] = 0.0
    if not loaded:
        b[6] = 1.0
    c[cols - 2], c[cols - 1] = 1.0, -1.0
    return rows, cols


def _lp(at, b, c, rows, cols, with_cost, x, ws, allowed, warm):  # noqa: ANN001, ANN202, ARG001
    """One LP, :func:`graspopt.contact.wrench_lp.simplex`'s arguments and answer: here HiGHS.

    This is the CPython body (the reference engine: the LP of the allowed columns, no warm
    start); in compiled code :func:`compiled` overloads it with the simplex. HiGHS gives no
    phase-1 value: an infeasible answer's is −1.
    """
    keep = np.flatnonzero(allowed[:cols])
    a = np.ascontiguousarray(at[:rows, keep])
    feasible, xs, value = _highs(a, b[:rows].copy(), c[keep].copy() if with_cost else None)
    if not feasible:
        return INFEASIBLE, -1.0
    x[:cols] = 0.0
    x[keep] = xs
    return OPTIMAL, value if with_cost else 0.0


def _ask(g, choice, k, theta, out, sc, stats, start, warm):  # noqa: ANN001, ANN202
    """Feasibility of the node (first k corners fixed) at θ; its forces into ``out (n, 4, 3)``.

    Fingertip i < k's force goes to ``out[i, 0]``, the others' to their corners. With ``warm``
    the simplex starts from the basis ``start`` (the parent's, at the same θ). Returns
    ``(feasible, φ)``: φ the phase-1 infeasibility (−1 where unknown); the LP's final basis is
    left in the simplex's workspace.
    """
    at, b, c, x, ws, allowed = sc[0], sc[1][0], sc[1][1], sc[1][2], sc[4], sc[13]
    n, edges = g[0].shape[0], g[5].shape[1]
    rows, cols = _feasibility_lp(g, theta, sc)
    for i in range(n):
        for q in range(4):
            on = 1 if i >= k or q == choice[i] else 0
            for m in range(edges):
                allowed[(4 * i + q) * edges + m] = on
    for j in range(4 * n * edges, cols):
        allowed[j] = 1
    if warm:
        for r in range(rows):
            ws[0][r] = start[r]
    stats[0] += 1
    status, value = _lp(at, b, c, rows, cols, False, x, ws, allowed, warm)
    if status == UNSOLVED:
        stats[1] += 1  # the grasp is searched again on HiGHS; meanwhile: infeasible
    if status != OPTIMAL:
        return False, value if status == INFEASIBLE else -1.0
    for i in range(n):
        for q in range(4):
            if i < k and q != choice[i]:
                continue
            f0, f1, f2 = 0.0, 0.0, 0.0
            for m in range(edges):
                j = (4 * i + q) * edges + m
                f0 += x[j] * at[0, j]
                f1 += x[j] * at[1, j]
                f2 += x[j] * at[2, j]
            slot = 0 if i < k else q
            out[i, slot, 0], out[i, slot, 1], out[i, slot, 2] = f0, f1, f2
    return True, 0.0


def _ask_ratio(g, choice, s, load, out, sc, stats, warm):  # noqa: ANN001, ANN202
    """One ratio step of a leaf: ``(feasible, LP value t)``, the forces into ``out[:, 0]``.

    With ``warm`` the simplex starts from the basis the last LP left (the leaf's previous step).
    """
    at, b, c, x, ws, allowed = sc[10], sc[11][0], sc[11][1], sc[11][2], sc[4], sc[14]
    n, edges = g[0].shape[0], g[5].shape[1]
    rows, cols = _ratio_lp(g, choice, s, load, sc)
    stats[0] += 1
    status, value = _lp(at, b, c, rows, cols, True, x, ws, allowed, warm)
    if status == UNSOLVED:
        stats[1] += 1
    if status != OPTIMAL:
        return False, math.inf
    for i in range(n):
        for q in range(3):
            acc = x[i] * at[q, i]
            for m in range(edges):
                j = n + i * edges + m
                acc += x[j] * at[q, j]
            out[i, 0, q] = acc
    return True, value


# --------------------------------------------------------------------------------------------
# One grasp's search
# --------------------------------------------------------------------------------------------


def _dot3(f, v):  # noqa: ANN001, ANN202
    return f[0] * v[0] + f[1] * v[1] + f[2] * v[2]


def _level_of(g, forces, k):  # noqa: ANN001, ANN202
    """The tangent of the smallest θ whose pyramids hold ``forces`` (fingertip i < k: one row)."""
    normal, t1, t2 = g[1][0], g[1][1], g[1][2]
    n, edges = normal.shape[0], g[5].shape[1]
    scale = 1e-300
    for i in range(n):
        for q in range(1 if i < k else 4):
            for c in range(3):
                scale = max(scale, abs(forces[i, q, c]))
    worst = 0.0
    shrink = math.cos(math.pi / edges)
    for i in range(n):
        for q in range(1 if i < k else 4):
            f = forces[i, q]
            fn = _dot3(f, normal[i])
            if fn > 1e-12 * scale:
                x1, x2 = _dot3(f, t1[i]), _dot3(f, t2[i])
                reach = -math.inf
                for m in range(edges):  # the pyramids' facets, between generators
                    reach = max(reach, g[5][2, m] * x1 + g[5][3, m] * x2)
                worst = max(worst, max(reach, 0.0) / (shrink * fn))
    return worst


def _exact(g, choice, load, s, best, sc, stats):  # noqa: ANN001, ANN202
    """θ* of a leaf below the level ``tan θ = s`` by ratio steps (−1: none); forces in ``best[:, 0]``.

    ``load`` holds the normal forces of a solution nearby (the parent's), the first
    denominators. A step's LP value >= 0 proves that no forces of the leaf hold below its level.
    """
    n = g[0].shape[0]
    got, d = sc[5][0], sc[9][0, :n]
    found, level = -1.0, s
    for step in range(RATIO_STEPS):
        top = 0.0
        for i in range(n):
            top = max(top, load[i])
        for i in range(n):
            d[i] = max(load[i] / top, LOAD_FLOOR) if top > 0.0 else 1.0
        ok, value = _ask_ratio(g, choice, level, d, got, sc, stats, step > 0)
        if not ok or value >= -RATIO_STOP:
            break  # no forces of the leaf at all, or none below its level
        s_new = _level_of(g, got, n)
        if s_new >= level:
            break  # no progress (round-off)
        found, s_old, level = math.atan(s_new), level, s_new
        for i in range(n):
            best[i, 0, :] = got[i, 0, :]
            load[i] = _dot3(got[i, 0], g[1][0, i])
        if not s_old - s_new > RATIO_STOP * (1.0 + s_new):
            break
    return found


def _bisect(g, lo, hi, best, tol, sc, stats):  # noqa: ANN001, ANN202
    """The spread relaxation's θ* in (lo, hi]: halving, or the secant of the infeasibility."""
    got = sc[5][1]
    hi = min(hi, math.atan(_level_of(g, best, 0)))
    ta, pa, tb, pb, seen = 0.0, 0.0, 0.0, 0.0, 0  # the last two (θ, φ > 0) of infeasible answers
    halve = False
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        if not halve and seen >= 2 and pa > pb > 0.0 and tb > ta:
            root = tb + pb * (tb - ta) / (pa - pb)
            mid = min(max(root + 0.5 * tol, lo + 0.5 * tol), hi - 0.5 * tol)
        width = hi - lo
        ok, phi = _ask(g, sc[8][0], 0, mid, got, sc, stats, sc[8][3], False)
        if ok:
            best[:] = got
            hi = min(mid, math.atan(_level_of(g, got, 0)))
        else:
            lo = mid
            if phi >= 0.0:
                ta, pa, tb, pb, seen = tb, pb, mid, phi, seen + 1
        halve = hi - lo > 0.5 * width  # little progress: halve next
    return hi


def _search(g, lam, corners, tol, known, known_f4, known_choice, sol, chosen, sc, stats):  # noqa: ANN001, ANN202, C901, PLR0912, PLR0915
    """One grasp (module docstring): θ* and a status, the solution into ``sol``/``chosen``.

    ``known`` is the best pair's θ (< 0: none) with its forces ``known_f4 (n, 4, 3)`` and corners.
    Status: 1 a corner solution (``sol[i, chosen[i]]``), 2 the spread relaxation's forces
    (``sol (n, 4, 3)``), 0 none at all (θ* = π/2).
    """
    n = g[0].shape[0]
    spread, got, best, parent = sc[5][2], sc[5][3], sc[5][4], sc[5][5]
    st, st_par, root, cur, load = sc[6], sc[7], sc[8][0, :n], sc[8][1, :n], sc[9][1, :n]
    st_basis, st_level, basis, ws_basis, root_basis = sc[3], sc[15], sc[8][3], sc[4][0], sc[8][4]
    rows = basis.shape[0]
    sc[12][0] = -1.0  # no feasibility LP of this grasp built yet
    have = known >= 0.0 and corners
    upper = known if have else math.pi / 2
    if have:
        sol[:] = known_f4
        chosen[:] = known_choice
    lower = 0.0
    if have:
        cap = min(upper - tol, _TOP)
        if cap <= 0.0:
            return upper, 1
        ok, _ = _ask(g, root, 0, cap, spread, sc, stats, basis, False)
        if not ok:
            return upper, 1  # the root (every choice) cannot beat the pair by the tolerance
    else:
        ok, _ = _ask(g, root, 0, lam, spread, sc, stats, basis, False)
        cap = lam
        if not ok:
            lower = lam
            ok, _ = _ask(g, root, 0, _TOP, spread, sc, stats, basis, False)
            if not ok:
                return math.pi / 2, 0
            cap = _TOP
        if not corners:
            theta = _bisect(g, lower, cap, spread, tol, sc, stats)
            sol[:] = spread
            return theta, 2
    while True:
        # depth first over the corners below the level min(incumbent − tolerance, cap), the most
        # loaded corner of the parent's solution first; a stacked leaf carries its parent's forces
        top = 1
        st[0, n], st[0, n + 1] = 0, 1  # the stack: choice, its length, whether it carries forces
        st_par[0] = spread
        st_basis[0, :rows] = ws_basis[:rows]  # the root's basis at cap: its LP was the last asked
        root_basis[:] = ws_basis[:rows]
        st_level[0] = cap
        while top > 0:
            top -= 1
            k, has = st[top, n], st[top, n + 1] == 1
            cur[:] = st[top, :n]
            if has:
                parent[:] = st_par[top]
            level = min(upper - tol, cap)
            # start from the parent's basis (the simplex checks that it is feasible at this level)
            warm = st_level[top] >= 0.0
            basis[:] = st_basis[top, :rows]
            if level <= lower:
                break
            if k == n:  # a leaf: feasible at the level (from its parent's basis), then its exact θ*
                s0 = math.tan(level)
                checked = s0 <= LEAF_CHECK
                if checked:
                    ok, _ = _ask(g, cur, n, level, got, sc, stats, basis, warm)
                    if not ok:
                        continue
                    s0 = min(_level_of(g, got, n), s0)
                    for j in range(n):
                        best[j, 0] = got[j, 0]
                        load[j] = _dot3(got[j, 0], g[1][0, j])
                else:  # near π/2: ratio steps from the parent's loads
                    for j in range(n):
                        load[j] = _dot3(parent[j, 0 if j < n - 1 else cur[n - 1]], g[1][0, j])
                th = _exact(g, cur, load, s0, best, sc, stats)
                if th < 0.0 and checked:
                    th = math.atan(s0)  # no ratio step went below the leaf's own forces
                if 0.0 <= th < upper:
                    upper, have = th, True
                    sol[:] = 0.0
                    for i in range(n):
                        sol[i, cur[i]] = best[i, 0]
                    chosen[:] = cur
                    st[top, n], st[top, n + 1] = 0, 0  # the root at the new level: it may end the search
                    st_basis[top, :rows] = root_basis  # from its last basis
                    st_level[top] = level
                    top += 1
                continue
            if k == 0 and has and level == cap:
                ok = True  # the root held at this very level already
                got[:] = parent
            else:
                ok, _ = _ask(g, cur, k, level, got, sc, stats, basis, warm)
                basis[:] = ws_basis[:rows]
                warm = True  # the children start from this node's basis
                if ok and k == 0:
                    root_basis[:] = basis
            if not ok:
                if k == 0:
                    break  # no choice beats the incumbent by more than the tolerance
                continue
            if k == 0 and not has:
                continue  # a check of the root at a new level: the stack goes on
            loads, order = sc[9][2, :4], sc[8][2, :4]
            for q in range(4):
                loads[q] = _dot3(got[k, q], g[1][0, k])
            _ascending(loads, order)
            for q in order:
                st[top, :n] = cur
                st[top, k] = q
                st[top, n], st[top, n + 1] = k + 1, 1 if k == n - 1 else 0
                if k == n - 1:  # leaves carry this node's solution
                    st_par[top] = got
                st_basis[top, :rows] = basis  # and the other nodes its basis
                st_level[top] = level if warm else -1.0
                top += 1
        if have or cap >= _TOP:
            break
        # no choice holds at λ: θ* is above it, search the rest up to π/2
        ok, _ = _ask(g, root, 0, _TOP, spread, sc, stats, basis, False)
        if not ok:
            break
        lower, cap = max(lower, cap), _TOP
    if not have:
        return math.pi / 2, 0
    return upper, 1


def _ascending(v, order):  # noqa: ANN001, ANN202
    """Indices sorting v ascending into ``order``, equal values in index order (insertion sort)."""
    for i in range(v.shape[0]):
        j = i
        while j > 0 and v[order[j - 1]] > v[i]:
            order[j] = order[j - 1]
            j -= 1
        order[j] = i


def _angles(edges):  # noqa: ANN001, ANN202
    """(cos, sin) of the generators' angles 2π j / m, then of the facets' 2π (j + ½) / m: (4, m)."""
    phis = np.zeros((4, edges))
    for j in range(edges):
        phis[0, j], phis[1, j] = math.cos(2.0 * math.pi * j / edges), math.sin(2.0 * math.pi * j / edges)
        phis[2, j] = math.cos(2.0 * math.pi * (j + 0.5) / edges)
        phis[3, j] = math.sin(2.0 * math.pi * (j + 0.5) / edges)
    return phis


def _scratch(n, edges):  # noqa: ANN001, ANN202
    """The scratch arrays of one grasp's search (numba-compatible; indices as used above)."""
    rows = 6 + 2 * n
    cols = max(4 * n * edges + n, 4 * n + n * edges + 2)
    depth = 4 * n + 4
    memo = np.zeros(1)
    memo[0] = -1.0  # no feasibility LP built yet
    return (
        np.zeros((rows, cols)),  # 0 the feasibility LP
        np.zeros((3, cols)),  # 1 its right-hand side, cost, solution
        np.zeros((4 * n, 3)),  # 2 the points of an LP
        np.zeros((depth, rows), dtype=np.int64),  # 3 the stack's bases
        _workspace(rows, cols),  # 4 the simplex's
        np.zeros((6, n, 4, 3)),  # 5 forces: ratio step, bisection step, root, node, a leaf's best, parent
        np.zeros((depth, n + 2), dtype=np.int64),  # 6 the stack: choices, lengths, whether they carry forces
        np.zeros((depth, n, 4, 3)),  # 7 the stack's forces
        np.zeros(
            (5, max(n, rows)), dtype=np.int64
        ),  # 8 the root's (empty) choice, the popped one, an order, a basis, the root's
        np.zeros((3, max(n, 4))),  # 9 a ratio step's denominators, a leaf's loads, a node's
        np.zeros((rows, cols)),  # 10 the ratio LP
        np.zeros((3, cols)),  # 11 its right-hand side, cost, solution
        memo,  # 12 the θ of the feasibility LP built
        np.ones(cols, dtype=np.int8),  # 13 the feasibility LP's allowed columns
        np.ones(cols, dtype=np.int8),  # 14 the ratio LP's (all)
        np.zeros(depth),  # 15 the θ at which the stack's bases were found (−1: none)
    )


def _search_batch(
    points, axes, lam, loaded, w, grip, edges, corners, tol, known, kf4, kch, theta, status, sol, chosen, stats
):  # noqa: ANN001, ANN202, D417, E501
    """:func:`_search` on every grasp of a batch (the compiled entry point; arrays as search_many)."""
    m, n = points.shape[0], points.shape[1]
    phis = _angles(edges)
    sc = _scratch(n, edges)
    for b in range(m):
        g = (points[b], axes[b], w[b], loaded, grip[b], phis)
        sc[4][6][0] = 0
        th, st = _search(g, lam[b], corners, tol, known[b], kf4[b], kch[b], sol[b], chosen[b], sc, stats[b])
        theta[b], status[b] = th, st
        stats[b, 2] = sc[4][6][0]  # the simplex's pivots


# --------------------------------------------------------------------------------------------
# HiGHS, the reference engine
# --------------------------------------------------------------------------------------------

_HIGHS: dict[tuple[int, int, bool], Any] = {}
_HIGHS_LOCK = threading.Lock()


def _highs(a: np.ndarray, b: np.ndarray, c: np.ndarray | None) -> tuple[bool, np.ndarray, float]:
    """HiGHS through CasADi's conic on one ``min c · x, A x = b, x >= 0``: (feasible, x, c · x)."""
    import casadi as ca  # the core's solver dependency; imported where it is used

    rows, cols = a.shape
    key = (rows, cols, c is not None)
    with _HIGHS_LOCK:
        if key not in _HIGHS:
            sp = {"a": ca.Sparsity.dense(rows, cols), "h": ca.Sparsity(cols, cols)}
            # presolve off, dual simplex: on these small dense LPs half the time of HiGHS's defaults;
            # feasibility to 1e-10 (HiGHS's default 1e-7 let a leaf's forces beat the optimum by 3e-9 rad)
            highs = {
                "output_flag": False,
                "presolve": "off",
                "solver": "simplex",
                "simplex_strategy": 1,
                "primal_feasibility_tolerance": 1e-10,
                "dual_feasibility_tolerance": 1e-10,
            }
            _HIGHS[key] = (
                ca.conic("wrench_lp", "highs", sp, {"error_on_fail": False, "highs": highs}),
                threading.Lock(),
            )
        fn, lock = _HIGHS[key]
    g = np.zeros(cols) if c is None else c
    with lock:
        out = fn(g=g, a=a, lba=b, uba=b, lbx=np.zeros(cols), ubx=np.full(cols, np.inf))
        status = fn.stats()["return_status"]
    if status in ("Infeasible", "Primal infeasible or unbounded"):
        return False, np.zeros(cols), math.inf
    x = np.maximum(np.asarray(out["x"]).reshape(-1), 0.0)
    if status == "Unknown":
        # HiGHS stopped without a verdict (seen on near-degenerate problems): accept its point
        # only if it satisfies the constraints, else count the problem as infeasible (a
        # conservative answer: it can only lower the margin)
        if not np.all(np.abs(a @ x - b) <= 1e-9 * (1.0 + np.abs(b).max())):
            return False, np.zeros(cols), math.inf
    elif status != "Optimal":
        raise SolverFailed(f"HiGHS on an equilibrium LP: {status}")
    return True, x, float(g @ x)


# --------------------------------------------------------------------------------------------
# Compilation and the driver
# --------------------------------------------------------------------------------------------

_COMPILED = None
_LOCK = threading.Lock()


def compiled() -> SimpleNamespace:
    """The compiled entry points (``search_batch``, ``solve_batch``).

    Compiled, or loaded from numba's cache, on first use in a process, under a lock.
    """
    global _COMPILED
    if _COMPILED is None:
        with _LOCK:
            if _COMPILED is None:
                _COMPILED = _compile()
    return _COMPILED


def _compile() -> SimpleNamespace:
    import numba  # lazily: `import graspopt` and the HiGHS engine never load it
    from numba.extending import overload, register_jitable

    for fn in (
        wrench_lp._workspace, wrench_lp._column, wrench_lp._refactor, wrench_lp._phase, simplex,
        _frame, _column, _feasibility_lp, _ratio_lp, _ask, _ask_ratio, _dot3, _level_of, _exact,
        _bisect, _search, _ascending, _angles, _scratch,
    ):  # fmt: skip
        register_jitable(fn)  # compiled inline where the entry points call them

    @overload(_lp)
    def _lp_compiled(at, b, c, rows, cols, with_cost, x, ws, allowed, warm):  # noqa: ANN001, ANN202, ARG001
        return simplex  # in compiled code, the LP is the simplex's

    options = {"nogil": True, "error_model": "numpy"}

    def jit(fn):  # noqa: ANN001, ANN202
        try:
            return numba.njit(cache=True, **options)(fn)
        except RuntimeError:  # no cache location is writable (read-only install and home): this process only
            return numba.njit(cache=False, **options)(fn)

    return SimpleNamespace(search_batch=jit(_search_batch), solve_batch=jit(wrench_lp._solve_batch))


def search_many(  # noqa: D417 (the arrays are described together)
    points: np.ndarray,
    normal: np.ndarray,
    t1: np.ndarray,
    t2: np.ndarray,
    lam: np.ndarray,
    w: np.ndarray | None,
    grip: np.ndarray,
    edges: int,
    corners: bool,
    tolerance: float,
    known: list | None,
    backend: str = "auto",
    lp_counts: np.ndarray | None = None,
    pivot_counts: np.ndarray | None = None,
) -> list[tuple[float, np.ndarray | None, tuple[int, ...] | None]]:
    """θ* per grasp of a flat batch M (module docstring).

    Args:
        points: ``(M, n, 4, 3)`` interval points [m]; normal, t1, t2: ``(M, n, 3)``.
        lam: ``(M,)`` λ [rad]; w: ``(M, 6)`` or None; grip: ``(M,)`` [N].
        known: per grasp None or a corner solution (θ, forces (n, 4, 3), corners).
        backend: ``"auto"``, ``"compiled"`` or ``"highs"`` (:data:`BACKENDS`).
        lp_counts: ``(M,)`` int, written if given: the LPs asked per grasp.
        pivot_counts: ``(M,)`` int, written if given: the compiled simplex's pivots per grasp
            (0 on HiGHS).

    Returns:
        Per grasp (θ*, forces per fingertip and corner ``(n, 4, 3)`` or None, the corner
        choice or None).
    """
    m, n = points.shape[:2]
    f64 = np.ascontiguousarray
    pts, axes = f64(points, dtype=float), f64(np.stack([normal, t1, t2], axis=1), dtype=float)
    lam_f = f64(lam, dtype=float)
    loaded = w is not None
    w_f = f64(w, dtype=float) if loaded else np.zeros((m, 6))
    kt, kf, kc = np.full(m, -1.0), np.zeros((m, n, 4, 3)), np.zeros((m, n), dtype=np.int64)
    for b, kb in enumerate(known or []):
        if kb is not None:
            kt[b], kf[b], kc[b] = kb[0], kb[1], kb[2]
    theta, status = np.zeros(m), np.zeros(m, dtype=np.int64)
    sol, chosen = np.zeros((m, n, 4, 3)), np.zeros((m, n), dtype=np.int64)
    stats = np.zeros((m, 3), dtype=np.int64)  # LPs, LPs unsolved, pivots
    grip_f = f64(grip, dtype=float)
    if backend == "highs":
        redo = np.arange(m)
    else:
        inputs = (pts, axes, lam_f, loaded, w_f, grip_f, edges, corners, tolerance, kt, kf, kc)
        compiled().search_batch(*inputs, theta, status, sol, chosen, stats)
        redo = np.flatnonzero(stats[:, 1] > 0)  # the simplex's pivot limit: the reference engine
    if redo.size:
        phis = _angles(edges)
        sc = _scratch(n, edges)
        for b in redo:
            stats[b] = 0
            g = (pts[b], axes[b], w_f[b], loaded, float(grip_f[b]), phis)
            theta[b], status[b] = _search(
                g, float(lam_f[b]), corners, tolerance, kt[b], kf[b], kc[b], sol[b], chosen[b], sc, stats[b]
            )
    if lp_counts is not None:
        lp_counts[:] = stats[:, 0]
    if pivot_counts is not None:
        pivot_counts[:] = stats[:, 2]
    out: list = []
    for b in range(m):
        if status[b] == 0:
            out.append((float(theta[b]), None, None))
        else:
            out.append((float(theta[b]), sol[b].copy(), tuple(int(k) for k in chosen[b]) if status[b] == 1 else None))
    return out
