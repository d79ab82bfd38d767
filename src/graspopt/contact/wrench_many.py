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
  next s. It converges superlinearly: 2–6 steps to round-off (``RATIO_STOP``), where the
  previous code bisected each leaf to 1e-4 rad in ~14 feasibility LPs.

The search (one grasp, :func:`_search`)
---------------------------------------
A *node* fixes the corners of the first fingertips and spreads the others' forces over their
four corners: its feasibility relaxes every choice below it (a force at ``Σ w_k p_k`` is the
sum of the forces ``w_k f`` at the corners); the root spreads all, a leaf fixes all.

1. The first level: without a wrench, the best pair's closed-form squeeze (a corner solution
   with the other fingertips idle) less ``tolerance``; the root infeasible there proves the
   pair optimal in one LP. With a wrench, λ (then π/2 if nothing holds at λ).
2. Depth first over the corners, the most loaded corner of the parent's LP solution first; a
   node infeasible at the level ``min(incumbent − tolerance, cap)`` is cut (nothing below it
   beats the incumbent by more than ``tolerance``); a leaf gets its exact θ* by ratio steps
   from the level down; after a better leaf the root is asked again at the new level, and its
   infeasibility ends the search.

So θ* is exact (to round-off) for the leaf it reports, and no other leaf is better by more than
``tolerance``.

The answers (a batch, :func:`search_many`)
------------------------------------------
Each grasp's search is a generator that yields its next question and receives the answer; the
driver gathers the questions of every unfinished grasp, builds their LPs as arrays (padded to
one width per kind) and answers them with one call of the batched simplex
(:func:`graspopt.contact.wrench_lp.solve`). A question the simplex leaves unsolved (pivot
limit, not seen), and every question when ``backend="highs"``, goes to HiGHS through CasADi's
``conic``: the reference path, the same LPs and the same search.
``tests/contact/test_wrench_many.py`` compares the two on seeded grasps.

Thread safety: the HiGHS solver objects are cached per problem shape; each solve holds a lock,
so threads share them safely (and serialise on them); the numpy path shares no state.
"""

from __future__ import annotations

import math
import threading
from collections.abc import Generator
from typing import Any

import numpy as np

from ..errors import SolverFailed
from .wrench_lp import solve

__all__ = ["BACKENDS", "search_many"]

#: The LP engines: ``"auto"`` (the numpy simplex for a round of at least :data:`NUMPY_MIN`
#: questions of a kind, HiGHS for fewer), the batched numpy simplex, HiGHS through CasADi.
BACKENDS = ("auto", "numpy", "highs")
#: Questions of one kind in a round from which ``"auto"`` takes the numpy simplex (chosen, on
#: LPs captured from a four-finger search, load ~8: per LP, numpy 2.0 / 2.2 / 1.1 / 0.27 ms at
#: batch 1 / 4 / 16 / 256 against HiGHS's 2.0–2.7 ms at any; a three-finger plan, which asks
#: one grasp at a time, took 408 ms per step numpy-only and 124 ms on HiGHS).
NUMPY_MIN = 8

_MIN_LENGTH = 1e-9  # [m] the shortest moment arm scale (as wrench.MIN_CONTACT_DISTANCE)
#: Most Crouzeix–Ferland–Schaible steps per leaf (seen: 2–6 to round-off).
RATIO_STEPS = 30
#: A step that improves tan θ by less than this (relative), or an LP value above −this, ends them.
RATIO_STOP = 1e-12
#: Smallest first denominator of a ratio step, relative to the largest (any positive one keeps
#: the step's certificate valid; zero would pin an idle fingertip at the level).
LOAD_FLOOR = 1e-3

# questions: ("feasible", choice, θ) or ("ratio", leaf, s, D); answers: (True, forces per
# fingertip and point) or (False, φ: the phase-1 infeasibility, None from HiGHS) to the first,
# (LP value t, forces or None) to the second
Answer = tuple[Any, Any]


# --------------------------------------------------------------------------------------------
# The LPs of a node, built for a group of questions of one shape, and their two engines
# --------------------------------------------------------------------------------------------


def _frame(allp: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Moments about the points' centroid o per length ρ (rows of one size): (o, ρ) per batch row."""
    o = allp.mean(axis=-2)
    rho = np.maximum(np.linalg.norm(allp - o[..., None, :], axis=-1).max(axis=-1), _MIN_LENGTH)
    return o, rho


def _geometry(group: list[dict], per: tuple[int, ...], edges: int) -> dict:
    """Stacked arrays of a group: points (G, P, 3) and per point its normal, edge directions, arm."""
    owner = np.repeat(np.arange(len(per)), per)
    allp = np.stack([q["points"] for q in group])
    normal = np.stack([q["normal"] for q in group])
    t1 = np.stack([q["t1"] for q in group])[:, owner]
    t2 = np.stack([q["t2"] for q in group])[:, owner]
    o, rho = _frame(allp)
    phi = 2.0 * math.pi * np.arange(edges) / edges
    e = np.cos(phi)[None, None, :, None] * t1[:, :, None] + np.sin(phi)[None, None, :, None] * t2[:, :, None]
    out = {"owner": owner, "normal": normal[:, owner], "e": e, "arm": (allp - o[:, None]) / rho[:, None, None]}
    if group[0]["w"] is not None:
        w = np.stack([q["w"] for q in group])
        out["w"] = np.concatenate([w[:, :3], (w[:, 3:] - np.cross(o, w[:, :3])) / rho[:, None]], axis=1)
        out["grip"] = np.array([q["grip"] for q in group])
    return out


def _wrench_rows(arm: np.ndarray, d: np.ndarray) -> np.ndarray:
    """The six equilibrium rows of forces along ``d (G, P, K, 3)`` at ``arm (G, P, 3)``: (G, 6, P K)."""
    g = d.shape[0]
    rows = np.concatenate([d, np.cross(arm[:, :, None], d)], axis=-1)  # (G, P, K, 6)
    return rows.reshape(g, -1, 6).transpose(0, 2, 1)


def _feasibility_lp(geo: dict, per: tuple[int, ...], theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Forces on the pyramids' generators at θ balance the wrench: ``A x = b, x >= 0``.

    Columns: (point, edge) generators ``cos θ n + sin θ e_j``, then a grip slack per fingertip
    (loaded). Rows: the wrench (force, moment about the centroid per ρ), then ``Σ n · f = 1``
    (no load) or ``n_i · f_i + slack_i = F_grip`` (loaded).
    """
    n = len(per)
    cos, sin = np.cos(theta), np.sin(theta)
    gen = cos[:, None, None, None] * geo["normal"][:, :, None] + sin[:, None, None, None] * geo["e"]
    count, points, edges = gen.shape[:3]
    cols = points * edges
    loaded = "w" in geo
    rows = 6 + (n if loaded else 1)
    a = np.zeros((count, rows, cols + (n if loaded else 0)))
    a[:, :6, :cols] = _wrench_rows(geo["arm"], gen)
    b = np.zeros((count, rows))
    if loaded:
        col_owner = np.repeat(geo["owner"], edges)
        b[:, :6], b[:, 6:] = -geo["w"], geo["grip"][:, None]
        for i in range(n):
            a[:, 6 + i, :cols] = np.where(col_owner == i, cos[:, None], 0.0)
            a[:, 6 + i, cols + i] = 1.0
    else:
        a[:, 6, :cols] = cos[:, None]
        b[:, 6] = 1.0
    return a, b


def _ratio_lp(geo: dict, s: np.ndarray, load: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One Crouzeix–Ferland–Schaible step of a leaf: ``min t`` over forces through one point each.

    Force ``f_i = u_i n_i + Σ_j v_ij e_ij`` (u, v >= 0; tangent part in ``Σ_j v_ij`` times the
    24-gon of the e_j), constraints ``Σ_j v_ij − s u_i <= t D_i`` with ``D_i = load[:, i]``
    (the previous step's normal forces) and the wrench / scale / grip rows of
    :func:`_feasibility_lp`. Columns: u (n), v (n m), ratio slacks (n), grip slacks (n, loaded),
    t⁺, t⁻; rows: wrench (6), scale (1) or grip (n), ratio (n).
    """
    normal, e = geo["normal"], geo["e"]
    count, n, edges = e.shape[:3]
    loaded = "w" in geo
    nv = n * edges
    grip_rows = n if loaded else 1
    rows = 6 + grip_rows + n
    cols = n + nv + n + (n if loaded else 0) + 2
    a = np.zeros((count, rows, cols))
    a[:, :6, :n] = _wrench_rows(geo["arm"], normal[:, :, None])
    a[:, :6, n : n + nv] = _wrench_rows(geo["arm"], e)
    b = np.zeros((count, rows))
    ix = np.arange(n)
    if loaded:
        b[:, :6], b[:, 6 : 6 + n] = -geo["w"], geo["grip"][:, None]
        a[:, 6 + ix, ix] = 1.0
        a[:, 6 + ix, 2 * n + nv + ix] = 1.0
    else:
        a[:, 6, :n] = 1.0
        b[:, 6] = 1.0
    r0 = 6 + grip_rows
    for i in range(n):
        a[:, r0 + i, i] = -s
        a[:, r0 + i, n + i * edges : n + (i + 1) * edges] = 1.0
        a[:, r0 + i, n + nv + i] = 1.0
    a[:, r0 : r0 + n, -2] = -load
    a[:, r0 : r0 + n, -1] = load
    c = np.zeros((count, cols))
    c[:, -2], c[:, -1] = 1.0, -1.0
    return a, b, c


_HIGHS: dict[tuple[int, int, bool], Any] = {}
_HIGHS_LOCK = threading.Lock()


def _highs(a: np.ndarray, b: np.ndarray, c: np.ndarray | None) -> tuple[bool, np.ndarray, float] | None:
    """HiGHS through CasADi's conic on one ``min c · x, A x = b, x >= 0``: (feasible, x, c · x)."""
    import casadi as ca  # the core's solver dependency; imported where it is used

    rows, cols = a.shape
    key = (rows, cols, c is not None)
    with _HIGHS_LOCK:
        if key not in _HIGHS:
            sp = {"a": ca.Sparsity.dense(rows, cols), "h": ca.Sparsity(cols, cols)}
            # presolve off, dual simplex: on these small dense LPs half the time of HiGHS's defaults
            highs = {"output_flag": False, "presolve": "off", "solver": "simplex", "simplex_strategy": 1}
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


def _answer(
    groups: list[tuple[tuple[int, ...], list[dict]]], edges: int, kind: str, backend: str
) -> list[list[Answer]]:
    """Answers to questions of one kind, grouped by shape: built as arrays, solved in one batch.

    The groups' LPs are padded with zero columns (which never enter a basis) to one width.
    """
    built = []
    for per, group in groups:
        geo = _geometry(group, per, edges)
        if kind == "feasible":
            theta = np.array([q["theta"] for q in group])
            a, b = _feasibility_lp(geo, per, theta)
            c = None
            cos, sin = np.cos(theta)[:, None, None, None], np.sin(theta)[:, None, None, None]
            extra = cos * geo["normal"][:, :, None] + sin * geo["e"]  # the generators
        else:
            a, b, c = _ratio_lp(geo, np.array([q["s"] for q in group]), np.stack([q["load"] for q in group]))
            extra = geo
        built.append((per, a, b, c, extra))
    width = max(a.shape[2] for _, a, _, _, _ in built)
    pad = [np.pad(a, ((0, 0), (0, 0), (0, width - a.shape[2]))) for _, a, _, _, _ in built]
    a_all, b_all = np.concatenate(pad), np.concatenate([b for _, _, b, _, _ in built])
    c_all = None
    if kind == "ratio":
        c_all = np.concatenate([np.pad(c, ((0, 0), (0, width - c.shape[1]))) for _, _, _, c, _ in built])
    count = len(a_all)
    numpy = backend == "numpy" or (backend == "auto" and count >= NUMPY_MIN)
    if numpy:
        res = solve(a_all, b_all, c_all)
        feasible, x, value, solved = res.feasible, res.x, res.value, res.solved
    else:
        feasible, x, value = np.zeros(count, dtype=bool), np.zeros((count, width)), np.zeros(count)
        solved = np.zeros(count, dtype=bool)
    for k in np.flatnonzero(~solved):  # the reference engine, or the simplex's pivot limit
        feasible[k], x[k], value[k] = _highs(a_all[k], b_all[k], None if c_all is None else c_all[k])
    out, at = [], 0
    for per, a, _, _, extra in built:
        g = len(a)
        sl = slice(at, at + g)
        at += g
        fe, xs, va = feasible[sl], x[sl], value[sl]
        split = np.cumsum(per)[:-1]
        if kind == "feasible":
            p = extra.shape[1]
            forces = np.einsum("gpm,gpmc->gpc", xs[:, : p * edges].reshape(g, p, edges), extra)
            phi = [float(va[k]) if numpy and solved[sl][k] else None for k in range(g)]  # HiGHS: no φ
            out.append([(True, np.split(forces[k], split)) if fe[k] else (False, phi[k]) for k in range(g)])
        else:
            n = len(per)
            u, v = xs[:, :n], xs[:, n : n + n * edges].reshape(g, n, edges)
            forces = u[:, :, None] * extra["normal"] + np.einsum("gim,gimc->gic", v, extra["e"])
            out.append([(float(va[k]), list(forces[k][:, None])) if fe[k] else (math.inf, None) for k in range(g)])
    return out


# --------------------------------------------------------------------------------------------
# One grasp's search, as a generator of questions
# --------------------------------------------------------------------------------------------


def _search(
    points: np.ndarray,
    normal: np.ndarray,
    t1: np.ndarray,
    t2: np.ndarray,
    lam: float,
    edges: int,
    corners: bool,
    tolerance: float,
    known: tuple[float, np.ndarray, tuple[int, ...]] | None,
) -> Generator[tuple, Any, tuple[float, np.ndarray | None, tuple[int, ...] | None]]:
    """One grasp (module docstring): yields questions, returns (θ*, forces (n, 4, 3), corners)."""
    n = points.shape[0]
    top = math.pi / 2 - 1e-9  # cos θ > 0: the normalisation and the grip bound need it
    phi = 2.0 * math.pi * (np.arange(edges) + 0.5) / edges  # the pyramids' facets, between generators

    def level_of(forces: list[np.ndarray]) -> float:
        """The tangent of the smallest θ whose pyramids hold ``forces`` (a feasible level)."""
        worst = 0.0
        scale = max(1e-300, max(float(np.abs(f).max()) for f in forces))
        for i, f in enumerate(forces):
            fn = f @ normal[i]
            reach = np.max(np.cos(phi) * (f @ t1[i])[:, None] + np.sin(phi) * (f @ t2[i])[:, None], axis=1)
            loaded = fn > 1e-12 * scale
            if loaded.any():
                tan = np.maximum(reach[loaded], 0.0) / (math.cos(math.pi / edges) * fn[loaded])
                worst = max(worst, float(tan.max()))
        return worst

    def exact(leaves: list[tuple[tuple[int, ...], np.ndarray]], s: float):  # noqa: ANN202
        """θ* of leaves below the level ``tan θ = s``, side by side: [(θ*, forces) or None].

        Crouzeix–Ferland–Schaible steps per leaf; ``leaves`` are (choice, normal forces of a
        solution nearby, the parent's), the first denominators. A step's LP value >= 0 proves
        that no forces of that leaf hold below its level.
        """
        out: list = [None] * len(leaves)
        level = [s] * len(leaves)
        load = [np.asarray(ld, dtype=float) for _, ld in leaves]
        live = list(range(len(leaves)))
        for _ in range(RATIO_STEPS):
            if not live:
                break
            asks = []
            for j in live:
                top_load = float(load[j].max(initial=0.0))
                d = np.maximum(load[j] / top_load, LOAD_FLOOR) if top_load > 0.0 else np.ones(n)
                asks.append(("ratio", leaves[j][0], level[j], d))
            answers = yield asks
            still = []
            for j, (value, got) in zip(live, answers, strict=True):
                if got is None or value >= -RATIO_STOP:
                    continue  # no forces of the leaf at all, or none below its level
                s_new = level_of(got)
                if s_new >= level[j]:
                    continue  # no progress (round-off)
                out[j], s_old, level[j] = (math.atan(s_new), got), level[j], s_new
                load[j] = np.array([float(f[0] @ normal[i]) for i, f in enumerate(got)])
                if s_old - s_new > RATIO_STOP * (1.0 + s_new):
                    still.append(j)
            live = still
        return out

    def bisect(lo: float, hi: float, best: list[np.ndarray]):  # noqa: ANN202
        """The spread relaxation's θ* in (lo, hi]: halving, or the secant of the infeasibility."""
        hi = min(hi, math.atan(level_of(best)))
        samples: list[tuple[float, float]] = []  # (θ, φ > 0) of infeasible answers
        halve = False
        while hi - lo > tolerance:
            mid = 0.5 * (lo + hi)
            if not halve and len(samples) >= 2:
                (ta, pa), (tb, pb) = samples[-2], samples[-1]
                if pa > pb > 0.0 and tb > ta:
                    root = tb + pb * (tb - ta) / (pa - pb)
                    mid = min(max(root + 0.5 * tolerance, lo + 0.5 * tolerance), hi - 0.5 * tolerance)
            width = hi - lo
            ((ok, got),) = yield [("feasible", (), mid)]
            if ok:
                best, hi = got, min(mid, math.atan(level_of(got)))
            else:
                lo = mid
                if got is not None:
                    samples.append((mid, got))
            halve = hi - lo > 0.5 * width  # little progress: halve next
        return hi, best

    def expand(forces: list[np.ndarray], choice: tuple[int, ...]) -> np.ndarray:
        out = np.zeros((n, 4, 3))
        for i, f in enumerate(forces):
            if i < len(choice):
                out[i, choice[i]] = f[0]
            else:
                out[i] = f
        return out

    upper, sol, chosen = known if known is not None and corners else (math.pi / 2, None, None)
    lower = 0.0
    if sol is not None:
        cap = min(upper - tolerance, top)
        if cap <= 0.0:
            return upper, sol, chosen
        ((ok, got),) = yield [("feasible", (), cap)]
        if not ok:
            return upper, sol, chosen  # the root (every choice) cannot beat the pair by the tolerance
        spread = got
    else:
        ((ok, got),) = yield [("feasible", (), lam)]
        if ok:
            spread, cap = got, lam
        else:
            lower = lam
            ((ok, got),) = yield [("feasible", (), top)]
            if not ok:
                return math.pi / 2, None, None
            spread, cap = got, top
        if not corners:
            theta, spread = yield from bisect(lower, cap, spread)
            return theta, expand(spread, ()), None
    while True:
        # depth first over the corners below the level min(incumbent − tolerance, cap), the most
        # loaded corner of the parent's solution first; a stacked node carries its parent's forces
        stack: list[tuple[tuple[int, ...], Any]] = [((), spread)]
        while stack:
            choice, parent = stack.pop()
            level = min(upper - tolerance, cap)
            if level <= lower:
                break
            if len(choice) == n:  # a leaf: its exact θ* below the level
                load = np.array([float(parent[j][0 if j < n - 1 else choice[-1]] @ normal[j]) for j in range(n)])
                (found,) = yield from exact([(choice, load)], math.tan(level))
                if found is not None and found[0] < upper:
                    upper, sol, chosen = found[0], expand(found[1], choice), choice
                    stack.append(((), None))  # the root at the new level: it may close the search
                continue
            if choice == () and parent is not None and level == cap:
                ok, got = True, parent  # the root held at this very level already
            else:
                ((ok, got),) = yield [("feasible", choice, level)]
            if not ok:
                if choice == ():
                    break  # no choice beats the incumbent by more than the tolerance
                continue
            if choice == () and parent is None:
                continue  # a check of the root at a new level: the stack goes on
            i = len(choice)
            if i == n - 1:  # leaves carry this node's solution
                stack.extend((choice + (int(k),), got) for k in np.argsort(got[i] @ normal[i]))
            else:
                stack.extend((choice + (int(k),), None) for k in np.argsort(got[i] @ normal[i]))
        if sol is not None or cap >= top:
            break
        # no choice holds at λ: θ* is above it, search the rest up to π/2
        ((ok, got),) = yield [("feasible", (), top)]
        if not ok:
            break
        lower, cap, spread = max(lower, cap), top, got
    if sol is None:
        return math.pi / 2, None, None
    return upper, sol, chosen


# --------------------------------------------------------------------------------------------
# The driver: every grasp's next question, answered together
# --------------------------------------------------------------------------------------------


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
) -> list[tuple[float, np.ndarray | None, tuple[int, ...] | None]]:
    """θ* per grasp of a flat batch M (module docstring).

    Args:
        points: ``(M, n, 4, 3)`` interval points [m]; normal, t1, t2: ``(M, n, 3)``.
        lam: ``(M,)`` λ [rad]; w: ``(M, 6)`` or None; grip: ``(M,)`` [N].
        known: per grasp None or a corner solution (θ, forces (n, 4, 3), corners).
        backend: ``"auto"``, ``"numpy"`` or ``"highs"`` (:data:`BACKENDS`).

    Returns:
        Per grasp (θ*, forces per fingertip and corner ``(n, 4, 3)`` or None, the corner
        choice or None).
    """
    m, n = points.shape[:2]
    gens = {}
    asks: dict[int, list[tuple]] = {}
    results: list = [None] * m
    for b in range(m):
        kb = None if known is None else known[b]
        gen = _search(points[b], normal[b], t1[b], t2[b], float(lam[b]), edges, corners, tolerance, kb)
        gens[b] = gen
        asks[b] = next(gen)
    while asks:
        answers: dict[tuple[int, int], Answer] = {}
        for kind in ("feasible", "ratio"):
            groups: dict[tuple[int, ...], list[tuple[int, int]]] = {}
            for b, questions in asks.items():
                for j, ask in enumerate(questions):
                    if ask[0] == kind:
                        k = len(ask[1])
                        groups.setdefault(tuple([1] * k + [4] * (n - k)), []).append((b, j))
            if not groups:
                continue
            batch = []
            for per, members in groups.items():
                qs = []
                for b, j in members:
                    ask = asks[b][j]
                    choice = ask[1]
                    k = len(choice)
                    q = {
                        "normal": normal[b],
                        "t1": t1[b],
                        "t2": t2[b],
                        "w": None if w is None else w[b],
                        "grip": grip[b],
                    }
                    q["points"] = np.concatenate([points[b, np.arange(k), list(choice)], points[b, k:].reshape(-1, 3)])
                    if kind == "feasible":
                        q["theta"] = ask[2]
                    else:
                        q["s"], q["load"] = ask[2], ask[3]
                    qs.append(q)
                batch.append((per, qs))
            got = _answer(batch, edges, kind, backend)
            for members, ans in zip(groups.values(), got, strict=True):
                for key, a in zip(members, ans, strict=True):
                    answers[key] = a
        for b in list(asks):
            try:
                asks[b] = gens[b].send([answers[b, j] for j in range(len(asks[b]))])
            except StopIteration as stop:
                results[b] = stop.value
                del asks[b]
    return results
