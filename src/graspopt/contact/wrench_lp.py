"""Small dense LPs, one at a time: a two-phase revised simplex written for numba.

The n-finger equilibrium (:mod:`graspopt.contact.wrench_many`) asks, 20–80 times per grasp,
small LPs in standard form ``min c · x  s.t.  A x = b, x >= 0`` with 7 to 14 rows and about a
hundred to four hundred columns. One HiGHS call through CasADi takes ~1.6 ms for such a problem,
nearly all of it set-up; :func:`simplex` is the textbook revised simplex on a dense ``A``,
compiled by numba inside the search (:func:`graspopt.contact.wrench_many.search_many`), where
it costs microseconds:

- phase 1: ``min 1 · a  s.t.  A x + D a = b, x, a >= 0``, ``D = diag(sign b)``, from the
  all-artificial basis (``a = |b|``). ``1 · a = 0`` at its optimum iff the LP is feasible;
  otherwise the simplex multipliers ``y = c_B B⁻¹`` are a Farkas certificate (``y · A_j <= 0``
  for every column, ``y · b > 0``);
- phase 2 (when a cost is given, on a feasible LP): ``min c · x`` from phase 1's basis,
  artificials barred from entering and pivoted out wherever their row is touched.

Pricing: Dantzig's rule (most negative reduced cost) for the first :data:`DANTZIG_STEPS`
pivots of a phase, then Bland's rule (lowest index; lowest basic index on ties), which cannot
cycle, so every phase ends in finitely many pivots. The basis inverse is updated in product
form and recomputed from the basis columns (Gauss–Jordan, partial pivoting) every
:data:`REFACTOR_EVERY` pivots. An LP still pivoting after ``max_pivots`` (never seen on these
LPs) is reported unsolved for the caller to hand to HiGHS. Tolerances are absolute, for columns
and right-hand sides of order one (the caller scales them so).

The matrix ``at`` is ``A`` row-major (a row is contiguous: pricing runs along it). Every
function here is plain Python that numba compiles (``register_jitable`` in
:mod:`graspopt.contact.wrench_many`); :func:`solve` runs it on a batch for the tests.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["DANTZIG_STEPS", "PIVOT_TOLERANCE", "REFACTOR_EVERY", "LPBatch", "simplex", "solve"]

#: Pivots priced by Dantzig's rule before switching to Bland's (chosen: the LPs here end in
#: 7–30 pivots; Bland's rule alone takes about twice as many).
DANTZIG_STEPS = 40
#: Recompute the basis inverse from its columns every this many pivots.
REFACTOR_EVERY = 16
#: Smallest pivot element and reduced cost that count as non-zero (columns are O(1)).
PIVOT_TOLERANCE = 1e-11
#: Phase-1 optimum below which an LP counts as feasible, relative to ``1 + max |b|``.
FEASIBILITY = 1e-10
#: Pivots per phase after which an LP is reported unsolved.
MAX_PIVOTS = 400

# the answer of simplex(): infeasible, feasible (optimal with a cost), pivot limit
INFEASIBLE, OPTIMAL, UNSOLVED = 0, 1, 2


def _workspace(rows, cols):  # noqa: ANN001, ANN202
    """The scratch arrays of :func:`simplex` for up to rows x cols (numba-compatible).

    Basis (rows,), B⁻¹ (rows, rows), the Gauss–Jordan matrix (rows, 2 rows), per row (basic
    values, multipliers, entering column, signs) (4, rows), per column (reduced costs, costs)
    (2, cols + rows), which columns may enter (cols + rows,), the pivots made (a counter, (1,)).
    """
    return (
        np.zeros(rows, dtype=np.int64),
        np.zeros((rows, rows)),
        np.zeros((rows, 2 * rows)),
        np.zeros((4, rows)),
        np.zeros((2, cols + rows)),
        np.zeros(cols + rows, dtype=np.int8),
        np.zeros(1, dtype=np.int64),
    )


def _column(at, sign, cols, j, r):  # noqa: ANN001, ANN202
    """Entry r of column j of ``[A, D]`` (D the artificials' signs)."""
    if j < cols:
        return at[r, j]
    return sign[r] if j - cols == r else 0.0


def _refactor(at, sign, rows, cols, basis, binv, mat):  # noqa: ANN001, ANN202
    """Binv = B⁻¹ of the basis columns by Gauss–Jordan with partial pivoting; False if singular."""
    for r in range(rows):
        for s in range(rows):
            mat[r, s] = _column(at, sign, cols, basis[s], r)
            mat[r, rows + s] = 1.0 if r == s else 0.0
    for p in range(rows):
        best, piv = -1.0, p
        for r in range(p, rows):
            if abs(mat[r, p]) > best:
                best, piv = abs(mat[r, p]), r
        if best <= PIVOT_TOLERANCE:
            return False
        if piv != p:
            for s in range(2 * rows):
                mat[p, s], mat[piv, s] = mat[piv, s], mat[p, s]
        inv = 1.0 / mat[p, p]
        for s in range(2 * rows):
            mat[p, s] *= inv
        for r in range(rows):
            if r != p and mat[r, p] != 0.0:
                f = mat[r, p]
                for s in range(2 * rows):
                    mat[r, s] -= f * mat[p, s]
    for r in range(rows):
        for s in range(rows):
            binv[r, s] = mat[r, rows + s]
    return True


def _phase(at, b, sign, rows, cols, purge, max_pivots, ws):  # noqa: ANN001, ANN202
    """Pivot to optimality of ``cost`` (ws); True if solved.

    Only columns marked in ``ws[5]`` may enter; with ``purge`` the unmarked ones in the basis
    leave wherever the entering one touches them.
    """
    basis, binv, mat, per_row, per_col, ok, pivots = ws
    xb, y, col = per_row[0], per_row[1], per_row[2]
    reduced, cost = per_col[0], per_col[1]
    total = cols + rows
    for step in range(max_pivots + 1):
        if step % REFACTOR_EVERY == REFACTOR_EVERY - 1 and _refactor(at, sign, rows, cols, basis, binv, mat):
            for r in range(rows):
                acc = 0.0
                for s in range(rows):
                    acc += binv[r, s] * b[s]
                xb[r] = acc
        for s in range(rows):  # y = c_B B⁻¹
            acc = 0.0
            for r in range(rows):
                acc += cost[basis[r]] * binv[r, s]
            y[s] = acc
        for j in range(total):  # reduced costs c_j − y · A_j, row by row (contiguous)
            reduced[j] = cost[j]
        for r in range(rows):
            yr = y[r]
            if yr != 0.0:
                row = at[r]
                for j in range(cols):
                    reduced[j] -= yr * row[j]
            reduced[cols + r] -= yr * sign[r]
        enter, low = -1, -PIVOT_TOLERANCE
        for j in range(total):
            if ok[j] == 0:
                continue
            d = reduced[j]
            if d < low:
                enter = j
                if step >= DANTZIG_STEPS:
                    break  # Bland: the lowest index
                low = d  # Dantzig: the most negative (the first of equal ones)
        if enter < 0:
            return True
        if step == max_pivots:
            return False
        for r in range(rows):
            acc = 0.0
            for s in range(rows):
                acc += binv[r, s] * _column(at, sign, cols, enter, s)
            col[r] = acc
        best = math.inf
        for r in range(rows):
            if purge and ok[basis[r]] == 0 and abs(col[r]) > PIVOT_TOLERANCE:
                ratio = 0.0  # a barred column in the basis leaves where the entering one touches it
            elif col[r] > PIVOT_TOLERANCE:
                ratio = max(xb[r], 0.0) / col[r]
            else:
                continue
            reduced[r] = ratio
            if ratio < best:
                best = ratio
        if best == math.inf:
            return False  # unbounded: impossible in phase 1 and on these LPs
        leave, low_basis = -1, total + 1
        for r in range(rows):  # on ties, the lowest basic index leaves (Bland's rule)
            if purge and ok[basis[r]] == 0 and abs(col[r]) > PIVOT_TOLERANCE:
                ratio = 0.0
            elif col[r] > PIVOT_TOLERANCE:
                ratio = reduced[r]
            else:
                continue
            if ratio <= best * (1.0 + 1e-12) + 1e-300 and basis[r] < low_basis:
                leave, low_basis = r, basis[r]
        pivots[0] += 1
        piv = col[leave]
        for s in range(rows):
            binv[leave, s] /= piv
        xr = xb[leave] / piv
        for r in range(rows):
            if r != leave and col[r] != 0.0:
                f = col[r]
                for s in range(rows):
                    binv[r, s] -= f * binv[leave, s]
                xb[r] -= f * xr
        xb[leave] = xr
        basis[leave] = enter
    return False


def simplex(at, b, c, rows, cols, with_cost, x, ws, allowed, warm):  # noqa: ANN001, ANN201
    """``min c · x, A x = b, x >= 0`` on the leading ``rows`` x ``cols`` of ``at``.

    Args:
        at: ``(>= rows, >= cols)`` the constraint matrix ``A``.
        b: ``(>= rows,)`` the right-hand side.
        c: ``(>= cols,)`` the cost (read only if ``with_cost``).
        rows: The number of rows.
        cols: The number of columns.
        with_cost: False: phase 1 only (feasibility).
        x: Written: ``(>= cols,)`` the optimum (a feasible point without a cost), clipped at 0.
        ws: :func:`_workspace` arrays for at least rows x cols.
        allowed: ``(>= cols,)`` int8, 0 where the column is fixed at zero (the LP is that of the
            other columns).
        warm: Start from the basis in ``ws[0]`` (basic column indices, ``cols + r`` for row r's
            artificial), a feasible basis of the LP of more columns: phase 1 then drives the
            barred columns out of it (a child node from its parent's basis). A singular or
            infeasible one is ignored.

    Returns:
        ``(status, value)``: :data:`OPTIMAL` with ``c · x`` (0 without a cost),
        :data:`INFEASIBLE` with the phase-1 optimum ``> 0`` (the barred columns' and artificials'
        least sum), or :data:`UNSOLVED` (pivot limit) with 0.
    """
    basis, binv, per_row, cost, ok = ws[0], ws[1], ws[3], ws[4][1], ws[5]
    xb, sign = per_row[0], per_row[3]
    scale = 0.0
    for r in range(rows):
        sign[r] = 1.0 if b[r] >= 0.0 else -1.0
        scale = max(scale, abs(b[r]))
    total = cols + rows
    if warm and _refactor(at, sign, rows, cols, basis, binv, ws[2]):
        for r in range(rows):
            acc = 0.0
            for s in range(rows):
                acc += binv[r, s] * b[s]
            xb[r] = acc
            if acc < -FEASIBILITY * (1.0 + scale):
                warm = False  # not a feasible basis of this LP: start cold
    else:
        warm = False
    if not warm:
        for r in range(rows):
            basis[r] = cols + r
            xb[r] = abs(b[r])
            for s in range(rows):
                binv[r, s] = sign[r] if r == s else 0.0
    for j in range(total):  # phase 1: min the sum of the barred columns and the artificials
        free = j < cols and allowed[j] != 0
        cost[j] = 0.0 if free else 1.0
        ok[j] = 1 if free or (j >= cols and not warm) else 0
    if not _phase(at, b, sign, rows, cols, False, MAX_PIVOTS, ws):
        return UNSOLVED, 0.0
    infeasibility = 0.0
    for r in range(rows):
        infeasibility += cost[basis[r]] * max(xb[r], 0.0)
    if infeasibility > FEASIBILITY * (1.0 + scale):
        return INFEASIBLE, infeasibility
    value = 0.0
    if with_cost:
        for j in range(total):
            free = j < cols and allowed[j] != 0
            cost[j] = c[j] if free else 0.0
            ok[j] = 1 if free else 0
        if not _phase(at, b, sign, rows, cols, True, MAX_PIVOTS, ws):
            return UNSOLVED, 0.0
    if _refactor(at, sign, rows, cols, basis, binv, ws[2]):  # the solution from a fresh inverse
        for r in range(rows):
            acc = 0.0
            for s in range(rows):
                acc += binv[r, s] * b[s]
            xb[r] = acc
    for j in range(cols):
        x[j] = 0.0
    for r in range(rows):
        if basis[r] < cols and allowed[basis[r]] != 0:
            x[basis[r]] = max(xb[r], 0.0)
    if with_cost:
        for j in range(cols):
            value += c[j] * x[j]
    return OPTIMAL, value


def _solve_batch(at, b, c, with_cost, x, status, value, y):  # noqa: ANN001, ANN202
    """:func:`simplex` on each LP of a batch (compiled by :func:`solve`)."""
    rows, cols = b.shape[1], at.shape[2]
    ws = _workspace(rows, cols)
    allowed = np.ones(cols, dtype=np.int8)
    for k in range(b.shape[0]):
        st, v = simplex(at[k], b[k], c[k], rows, cols, with_cost, x[k], ws, allowed, False)
        status[k], value[k] = st, v
        y[k, :] = ws[3][1]


@dataclass(frozen=True)
class LPBatch:
    """The answers for a batch of ``min c · x, A x = b, x >= 0`` (:func:`solve`).

    Attributes:
        feasible: ``(B,)`` whether a solution exists.
        x: ``(B, m)`` the optimum (a feasible point without ``c``) where feasible, clipped at 0.
        y: ``(B, R)`` simplex multipliers: the phase-1 Farkas certificate where infeasible.
        value: ``(B,)`` ``c · x`` where feasible (0 without ``c``), else the phase-1 optimum.
        solved: ``(B,)`` False where a phase hit the pivot limit (the answer is then unknown).
    """

    feasible: np.ndarray
    x: np.ndarray
    y: np.ndarray
    value: np.ndarray
    solved: np.ndarray


def solve(a: np.ndarray, b: np.ndarray, c: np.ndarray | None = None) -> LPBatch:
    """:func:`simplex` (compiled) on a batch ``A (B, R, m)``, ``b (B, R)``, ``c (B, m)`` or None."""
    from .wrench_many import compiled

    nb, rows, m = a.shape
    at = np.ascontiguousarray(a, dtype=float)
    cc = np.zeros((nb, m)) if c is None else np.ascontiguousarray(c, dtype=float)
    x, y = np.zeros((nb, m)), np.zeros((nb, rows))
    status, value = np.zeros(nb, dtype=np.int64), np.zeros(nb)
    compiled().solve_batch(at, np.ascontiguousarray(b, dtype=float), cc, c is not None, x, status, value, y)
    return LPBatch(feasible=status == OPTIMAL, x=x, y=y, value=value, solved=status != UNSOLVED)
