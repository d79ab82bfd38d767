"""Many small LPs at once: a batched two-phase revised simplex in numpy.

The n-finger equilibrium (:mod:`graspopt.contact.wrench_many`) asks, many times per grasp and
for many grasps, small LPs in standard form ``min c · x  s.t.  A x = b, x >= 0`` with ``A`` of
7 to 14 rows and about a hundred columns. One HiGHS call through CasADi takes ~1.6 ms for such
a problem, nearly all of it set-up. :func:`solve` answers a whole batch ``A (B, R, m)``,
``b (B, R)``, ``c (B, m)`` in lockstep with the textbook revised simplex:

- phase 1: ``min 1 · a  s.t.  A x + D a = b, x, a >= 0``, ``D = diag(sign b)``, from the
  all-artificial basis (``a = |b|``). ``1 · a = 0`` at its optimum iff the LP is feasible;
  otherwise the simplex multipliers ``y = c_B B⁻¹`` are a Farkas certificate (``y · A_j <= 0``
  for every column, ``y · b > 0``);
- phase 2 (when ``c`` is given, on the feasible ones): ``min c · x`` from phase 1's basis,
  artificials barred from entering and pivoted out wherever their row is touched.

Pricing: Dantzig's rule (most negative reduced cost) for the first :data:`DANTZIG_STEPS`
pivots of a phase, then Bland's rule (lowest index; lowest basic index on ties), which cannot
cycle, so every phase ends in finitely many pivots. The basis inverse is updated in product
form and refactorised every :data:`REFACTOR_EVERY` pivots; finished problems leave the working
set. A problem still pivoting after ``max_pivots`` (never seen on these LPs) is reported
unsolved for the caller to hand to an exact fallback. Tolerances are absolute, for columns and
right-hand sides of order one (the caller scales them so).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["DANTZIG_STEPS", "PIVOT_TOLERANCE", "REFACTOR_EVERY", "LPBatch", "solve"]

#: Pivots priced by Dantzig's rule before switching to Bland's (chosen: the LPs here end in
#: 7–30 pivots; Bland's rule alone takes about twice as many).
DANTZIG_STEPS = 40
#: Refactorise the basis inverse from its columns every this many pivots.
REFACTOR_EVERY = 16
#: Smallest pivot element and reduced cost that count as non-zero (columns are O(1)).
PIVOT_TOLERANCE = 1e-11
#: Phase-1 optimum below which an LP counts as feasible, relative to ``1 + max |b|``.
FEASIBILITY = 1e-10


@dataclass(frozen=True)
class LPBatch:
    """The answers for a batch of ``min c · x, A x = b, x >= 0``.

    Attributes:
        feasible: ``(B,)`` whether a solution exists.
        x: ``(B, m)`` the optimum (a feasible point without ``c``) where feasible, clipped at 0.
        y: ``(B, R)`` simplex multipliers: the phase-1 Farkas certificate where infeasible,
            the phase-2 duals where optimal.
        value: ``(B,)`` ``c · x`` where feasible (0 without ``c``), else the phase-1 optimum
            ``1 · a > 0`` (how far from feasible).
        solved: ``(B,)`` False where a phase hit the pivot limit (the answer is then unknown).
    """

    feasible: np.ndarray
    x: np.ndarray
    y: np.ndarray
    value: np.ndarray
    solved: np.ndarray


def _phase(full, rhs, basis, binv, cost, barred, max_pivots):  # noqa: ANN001, ANN202
    """Pivot every problem of the batch to optimality of ``cost``; in place on basis/binv.

    ``barred`` (m,) columns (or None) may not enter, and leave the basis wherever their row is
    touched. Returns ``(xb (B, R), y (B, R), solved (B,))``.
    """
    nb, rows, _ = full.shape
    xb_out, y_out = np.zeros((nb, rows)), np.zeros((nb, rows))
    solved = np.zeros(nb, dtype=bool)
    ids = np.arange(nb)
    f, r_, co, bas, bi = full, rhs, cost, basis.copy(), binv.copy()
    xb = np.einsum("brs,bs->br", bi, r_)
    cb = np.take_along_axis(co, bas, axis=1)
    big = np.iinfo(basis.dtype).max
    for step in range(max_pivots + 1):
        if step % REFACTOR_EVERY == REFACTOR_EVERY - 1:
            try:
                bi = np.linalg.inv(np.take_along_axis(f, bas[:, None, :], axis=2))
            except np.linalg.LinAlgError:  # keep the product-form inverse of a singular one
                pass
            xb = np.einsum("brs,bs->br", bi, r_)
        y = np.matmul(cb[:, None, :], bi)[:, 0]
        reduced = co - np.matmul(y[:, None, :], f)[:, 0]
        if barred is not None:
            reduced[:, barred] = np.inf
        enter = np.argmin(reduced, axis=1) if step < DANTZIG_STEPS else np.argmax(reduced < -PIVOT_TOLERANCE, axis=1)
        k = ids.size
        rk = np.arange(k)
        done = reduced[rk, enter] >= -PIVOT_TOLERANCE
        col = np.einsum("brs,bs->br", bi, f[rk, :, enter])
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(col > PIVOT_TOLERANCE, np.maximum(xb, 0.0) / col, np.inf)
        if barred is not None:  # a barred column in the basis leaves where the entering one touches it
            ratio = np.where(barred[bas] & (np.abs(col) > PIVOT_TOLERANCE), 0.0, ratio)
        best = ratio.min(axis=1)
        stop = done | ~np.isfinite(best) | (step == max_pivots)  # unbounded: impossible in phase 1
        if stop.any():
            out = ids[stop]
            solved[out] = done[stop] & (step < max_pivots)
            xb_out[out], y_out[out] = xb[stop], y[stop]
            basis[out], binv[out] = bas[stop], bi[stop]
            go = ~stop
            if not go.any():
                break
            ids, f, r_, co, bas, bi, xb, cb = ids[go], f[go], r_[go], co[go], bas[go], bi[go], xb[go], cb[go]
            col, ratio, best, enter = col[go], ratio[go], best[go], enter[go]
            rk = np.arange(ids.size)
        # on ties, the lowest basic index leaves (Bland's rule; harmless under Dantzig)
        ties = ratio <= best[:, None] * (1.0 + 1e-12) + 1e-300
        leave = np.argmin(np.where(ties, bas, big), axis=1)
        row_r = bi[rk, leave] / col[rk, leave][:, None]
        bi -= col[:, :, None] * row_r[:, None, :]
        bi[rk, leave] = row_r
        xr = xb[rk, leave] / col[rk, leave]
        xb -= col * xr[:, None]
        xb[rk, leave] = xr
        bas[rk, leave] = enter
        cb[rk, leave] = co[rk, enter]
    return xb_out, y_out, solved


def solve(a: np.ndarray, b: np.ndarray, c: np.ndarray | None = None, *, max_pivots: int = 400) -> LPBatch:
    """Solve ``min c · x, A x = b, x >= 0`` for a batch (module docstring).

    Args:
        a: The constraint matrices ``(B, R, m)``.
        b: The right-hand sides ``(B, R)``.
        c: The costs ``(B, m)``, or None (feasibility only: phase 1).
        max_pivots: Per phase; a problem past it is reported unsolved.
    """
    nb, rows, m = a.shape
    sign = np.where(b >= 0.0, 1.0, -1.0)
    full = np.concatenate([a, sign[:, :, None] * np.eye(rows)[None]], axis=2)  # (B, R, m + R)
    basis = np.broadcast_to(m + np.arange(rows), (nb, rows)).copy()
    binv = sign[:, :, None] * np.eye(rows)[None]  # D⁻¹ = D
    cost1 = np.broadcast_to(np.concatenate([np.zeros(m), np.ones(rows)]), (nb, m + rows))
    xb, y, solved = _phase(full, b, basis, binv, cost1, None, max_pivots)
    infeasibility = np.einsum("br,br->b", y, b)  # = 1 · a at the phase-1 optimum (duality)
    feasible = solved & (infeasibility <= FEASIBILITY * (1.0 + np.abs(b).max(axis=1)))
    value = np.where(feasible, 0.0, infeasibility)
    if c is not None and feasible.any():
        f = np.flatnonzero(feasible)
        cost2 = np.concatenate([c[f], np.zeros((f.size, rows))], axis=1)
        barred = np.concatenate([np.zeros(m, dtype=bool), np.ones(rows, dtype=bool)])
        bas2, binv2 = basis[f], binv[f]
        xb2, y2, ok2 = _phase(full[f], b[f], bas2, binv2, cost2, barred, max_pivots)
        basis[f], xb[f], y[f] = bas2, xb2, y2
        solved[f] &= ok2
        value[f] = np.einsum("br,br->b", np.take_along_axis(cost2, bas2, axis=1), np.maximum(xb2, 0.0))
    x = np.zeros((nb, m + rows))
    np.put_along_axis(x, basis, np.maximum(xb, 0.0), axis=1)
    return LPBatch(feasible=feasible, x=x[:, :m], y=y, value=value, solved=solved)
