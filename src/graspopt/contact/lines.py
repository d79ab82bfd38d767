"""The compiled 16-line kernel of :mod:`graspopt.contact.cones` (numba), one grasp or a batch.

The one implementation of the two-finger test: :func:`graspopt.contact.cones.pair_equilibrium`
calls it for one grasp and for every batch. The arithmetic is the numpy kernel's that it
replaced, operation for operation (sums left to right, squares as products, libm's ``cos``,
``sqrt`` and ``atan2``, no fused multiply-add: numba compiles without ``fastmath``), so its
answers are those numbers bit for bit; ``tests/test_fast_paths.py`` checks that against a
numpy reference written in the test.

Two more kernels run it straight from configurations: the fingers' forward kinematics of
:mod:`graspopt.model.kinematics` (a tape of the two fingers' contact frames,
:func:`graspopt.contact.fingertips.hand_tape`) and the 16 lines in one compiled pass, for one
configuration (:func:`evaluate_one_fk`) or a batch (:func:`evaluate_fk`):
:mod:`graspopt.contact.pair_fk`.

Compilation (:class:`graspopt.model.jit.Kernel`): on first use in a process, the machine code
cached (``cache=True``) next to this file in ``__pycache__``, or, where the install is
read-only, in numba's user-wide cache directory (``NUMBA_CACHE_DIR`` if the user set it).
Nothing here sets an environment variable or any other process-wide state. The first call of
a process with a warm cache costs the numba import and the cache load
(``studies/bench_equilibrium.py`` prints it as ``first_call_s``), a cold cache the compilation.
"""

from __future__ import annotations

import math

import numpy as np

from ..model import kinematics, workers
from ..model.jit import Kernel, source_stamp
from ..model.kinematics import COLUMNS, columns_rows, frame_columns_at

__all__ = ["evaluate", "evaluate_fk", "evaluate_one", "evaluate_one_fk", "grasp_lines"]

#: Grasps per block: the first short line is looked for block by block, the lowest line of
#: the first block that has one (the order in which the numpy kernel, in blocks of 2048, named it).
_BLOCK = 2048

#: Until the compiled kernel is loaded, batches of at most this many grasps run
#: :func:`grasp_lines` in CPython (about 40 µs a grasp): the first compiled call of a process
#: costs numba's import and cache load (0.6-0.7 s of CPU, 1.6-1.9 s wall on this machine), which a
#: grasp synthesis paid to confirm one three-finger grasp (its 3 pairs; the compiled n >= 3 engine
#: now imports numba there too, the kernel's own cache load remains spared). Once the kernel is loaded
#: every batch runs compiled (faster, and without the GIL for other threads). Chosen: 8, the pairs
#: of four fingers (6) with room.
SMALL_BATCH = 8

#: The batch kernel once :func:`_compiled` loaded it (None before: small batches run in CPython).
_KERNEL = None


def grasp_lines(ca, t1a, t2a, na, cb, t1b, t2b, nb, lam, r, shortest, neg_tiny, pa, pb, ina, inb, hold):  # noqa: ANN001, ANN201
    """The 16-line test of one grasp: the one implementation, run by CPython or compiled by numba.

    Every vector is 3 numbers in the world frame: floats in CPython, array views when compiled.
    :func:`lines_at` with cos² λ and every output written.

    Args:
        ca: A's contact point [m].
        t1a: A's tangent t1.
        t2a: A's tangent t2.
        na: A's pad normal.
        cb: B's contact point [m].
        t1b: B's tangent t1.
        t2b: B's tangent t2.
        nb: B's pad normal.
        lam: λ = atan μ [rad].
        r: The clearance radius [m].
        shortest: The least squared line length [m²].
        neg_tiny: The margin of a failing grasp whose float margin rounded to >= 0.
        pa: Written: A's interval points, 12 numbers, corner-major ((4, 3) flat) [m].
        pb: Written: B's.
        ina: Written: per line k = 4 i + j, whether it lies in A's cone (16).
        inb: Written: in B's cone.
        hold: Written: in both.

    Returns:
        ``(bad, margin, holds, best)``: ``bad`` the lowest line shorter than ``sqrt(shortest)``
        or not finite (-1: none; the rest is then meaningless), the grasp's margin [rad],
        whether it holds, the best line (the first of equal ones, as ``np.argmax``).
    """
    ck = math.cos(lam)
    return lines_at(
        ca, t1a, t2a, na, cb, t1b, t2b, nb, lam, ck * ck, r, shortest, neg_tiny, pa, pb, ina, inb, hold, True
    )


def lines_at(ca, t1a, t2a, na, cb, t1b, t2b, nb, lam, k2, r, shortest, neg_tiny, pa, pb, ina, inb, hold, flags):  # noqa: ANN001, ANN201, PLR0913
    """:func:`grasp_lines` given ``k2`` = cos² λ; the per-line flags written only if ``flags``.

    ``pa``, ``pb`` are always written (the lines are read from them). Without ``flags`` each
    line takes one division instead of two: ``min(a², b²) / |d|²`` is ``min(a² / |d|², b² /
    |d|²)`` bit for bit (a correctly rounded division by the same positive number is monotone),
    so margin, verdict and best line are the same numbers either way.
    """
    for i in range(3):  # interval points (-,-), (-,+), (+,-), (+,+) on (t1, t2), corner-major
        u, v = r * t1a[i], r * t2a[i]
        lo, hi = ca[i] - u, ca[i] + u
        pa[i], pa[3 + i], pa[6 + i], pa[9 + i] = lo - v, lo + v, hi - v, hi + v
        u, v = r * t1b[i], r * t2b[i]
        lo, hi = cb[i] - u, cb[i] + u
        pb[i], pb[3 + i], pb[6 + i], pb[9 + i] = lo - v, lo + v, hi - v, hi + v
    na0, na1, na2 = na[0], na[1], na[2]
    nb0, nb1, nb2 = nb[0], nb[1], nb[2]
    best, bi = -1.0, 0
    b0, b1, b2 = 0.0, 0.0, 0.0
    for i in range(4):  # line k = 4 i + j
        for j in range(4):
            k = 4 * i + j
            d0 = pb[3 * j] - pa[3 * i]
            d1 = pb[3 * j + 1] - pa[3 * i + 1]
            d2 = pb[3 * j + 2] - pa[3 * i + 2]
            len2 = d0 * d0 + d1 * d1 + d2 * d2
            if not (len2 >= shortest and len2 < math.inf):
                return k, 0.0, False, 0
            qa = d0 * na0 + d1 * na1 + d2 * na2
            qa = qa * qa
            qb = d0 * nb0 + d1 * nb1 + d2 * nb2
            qb = qb * qb
            if flags:
                qa = qa / len2
                qb = qb / len2
                ina[k] = qa >= k2
                inb[k] = qb >= k2
                hold[k] = qa >= k2 and qb >= k2
                worst = qa if qa <= qb else qb  # cos² of the larger angle (np.minimum)
            else:
                worst = (qa if qa <= qb else qb) / len2  # the same number (see above)
            if worst > best:  # the first of equal maxima, as np.argmax
                best, bi = worst, k
                b0, b1, b2 = d0, d1, d2
    # exact: some line holds <=> max_k min(qa_k, qb_k) >= cos² λ
    h = best >= k2
    # the best line's angle to n_A and n_B, atan2(|d × n|, |d · n|): accurate at every angle
    e0, e1, e2 = b1 * na2 - b2 * na1, b2 * na0 - b0 * na2, b0 * na1 - b1 * na0
    ang_a = math.atan2(math.sqrt(e0 * e0 + e1 * e1 + e2 * e2), abs(b0 * na0 + b1 * na1 + b2 * na2))
    e0, e1, e2 = b1 * nb2 - b2 * nb1, b2 * nb0 - b0 * nb2, b0 * nb1 - b1 * nb0
    ang_b = math.atan2(math.sqrt(e0 * e0 + e1 * e1 + e2 * e2), abs(b0 * nb0 + b1 * nb1 + b2 * nb2))
    x = lam - (ang_a if ang_a >= ang_b else ang_b)  # np.maximum
    # holds == (margin >= 0): a disagreement (round-off level) becomes 0 or the largest negative
    if h:
        x = x if x >= 0.0 else 0.0
    else:
        x = x if x <= neg_tiny else neg_tiny
    return -1, x, h, bi


grasp_lines.kernel_helpers = (lines_at,)  # a kernel that lists grasp_lines gets lines_at registered too


def kept_at(g, bad, x, h, bi, mg, hd, bl, bad_line, bad_col):  # noqa: ANN001, ANN201, PLR0913
    """Grasp ``g``'s result into ``mg, hd, bl``, or its short line into the first one (``(bad_line, bad_col)``)."""
    if bad >= 0:
        if bad < bad_line:
            return bad, g
        return bad_line, bad_col
    mg[g] = x
    hd[g] = h
    bl[g] = bi
    return bad_line, bad_col


def _batch(ca, t1a, t2a, na, cb, t1b, t2b, nb, lam, radius, shortest, neg_tiny, pa, pb, ina, inb, hold, mg, hd, bl):  # noqa: ANN001, ANN202, D103 - compiled by _BATCH
    wide_l = lam.shape[0] > 1
    wide_r = radius.shape[0] > 1
    bad_line, bad_col = 16, -1
    m = ca.shape[1]
    for s in range(0, m, _BLOCK):
        for g in range(s, min(m, s + _BLOCK)):
            bad, x, h, bi = grasp_lines(
                (ca[0, g], ca[1, g], ca[2, g]), (t1a[0, g], t1a[1, g], t1a[2, g]),
                (t2a[0, g], t2a[1, g], t2a[2, g]), (na[0, g], na[1, g], na[2, g]),
                (cb[0, g], cb[1, g], cb[2, g]), (t1b[0, g], t1b[1, g], t1b[2, g]),
                (t2b[0, g], t2b[1, g], t2b[2, g]), (nb[0, g], nb[1, g], nb[2, g]),
                lam[g] if wide_l else lam[0], radius[g] if wide_r else radius[0], shortest, neg_tiny,
                pa[g], pb[g], ina[g], inb[g], hold[g],
            )  # fmt: skip
            bad_line, bad_col = kept_at(g, bad, x, h, bi, mg, hd, bl, bad_line, bad_col)
        if bad_col >= 0:
            return bad_line, bad_col
    return -1, -1


def _batch_in_python(*args):  # noqa: ANN002, ANN202
    """:func:`_batch` in CPython floats (a batch of at most :data:`SMALL_BATCH` grasps, one block).

    The same calls of :func:`grasp_lines` in the same order, each grasp's vectors as Python
    floats, its outputs written back row by row: the batch's numbers bit for bit, and its short
    line (the lowest line, its first grasp) without importing numba.
    """
    *vectors, lam, radius, shortest, neg_tiny, pa, pb, ina, inb, hold, mg, hd, bl = args
    cols = [v.T.tolist() for v in vectors]  # per vector, m lists of 3 floats
    lams, radii = lam.tolist(), radius.tolist()
    bad_line, bad_col = 16, -1
    for g in range(pa.shape[0]):
        out = ([0.0] * 12, [0.0] * 12, [False] * 16, [False] * 16, [False] * 16)
        bad, x, h, bi = grasp_lines(
            *(c[g] for c in cols), lams[g if len(lams) > 1 else 0], radii[g if len(radii) > 1 else 0],
            shortest, neg_tiny, *out,
        )  # fmt: skip
        if bad >= 0:
            if bad < bad_line:
                bad_line, bad_col = bad, g
            continue
        pa[g], pb[g], ina[g], inb[g], hold[g] = out
        mg[g], hd[g], bl[g] = x, h, bi
    return (bad_line, bad_col) if bad_col >= 0 else (-1, -1)


def _signature():  # noqa: ANN202
    """The kernel's one signature: read-only inputs of any layout (views are not copied), C-contiguous outputs."""
    from numba import types as t

    vec_in = t.Array(t.float64, 2, "A", readonly=True)
    out = (t.float64[:, ::1],) * 2 + (t.boolean[:, ::1],) * 3 + (t.float64[::1], t.boolean[::1], t.intp[::1])
    scalars_in = (t.Array(t.float64, 1, "A", readonly=True),) * 2 + (t.float64,) * 2
    return t.UniTuple(t.int64, 2)(*((vec_in,) * 8 + scalars_in + out))


def one_fk_at(tape, q, lam, r, shortest, neg_tiny, out, full):  # noqa: ANN001, ANN201, PLR0913
    """:func:`evaluate_one_fk`'s work (plain Python, compiled into its kernels): see there.

    Not ``full``: ``out`` is 24 numbers of scratch (the interval points), no flags, margin,
    verdict and best line the same numbers (:func:`lines_at`).
    """
    for i in range(q.shape[0]):
        if not math.isfinite(q[i]):
            return -2, 0.0, False, 0
    q2 = q[None, :]  # one row of a batch (a view, whatever the layout of q)
    s0 = 0  # the two columns rows (no allocation: 1 grasp)
    while tape[s0, 0] != COLUMNS:
        s0 += 1
    s1 = s0 + 1
    while tape[s1, 0] != COLUMNS:
        s1 += 1
    a = frame_columns_at(tape, 0, s0, q2, 0)  # columns c, t1, n, t2
    b = frame_columns_at(tape, s0 + 1, s1, q2, 0)
    if not full:
        ck = math.cos(lam)
        return lines_at(
            (a[0], a[1], a[2]), (a[3], a[4], a[5]), (a[9], a[10], a[11]), (a[6], a[7], a[8]),
            (b[0], b[1], b[2]), (b[3], b[4], b[5]), (b[9], b[10], b[11]), (b[6], b[7], b[8]),
            lam, ck * ck, r, shortest, neg_tiny, out[:12], out[12:24], out, out, out, False,
        )  # fmt: skip
    for i in range(12):
        out[i] = a[i]
        out[12 + i] = b[i]
    return grasp_lines(
        (a[0], a[1], a[2]), (a[3], a[4], a[5]), (a[9], a[10], a[11]), (a[6], a[7], a[8]),
        (b[0], b[1], b[2]), (b[3], b[4], b[5]), (b[9], b[10], b[11]), (b[6], b[7], b[8]),
        lam, r, shortest, neg_tiny, out[24:36], out[36:48], out[48:64], out[64:80], out[80:96],
    )  # fmt: skip


#: The kind of a tape's last row for :func:`one_fk_packed_kernel`: ``[PARAMS, λ, r, shortest, neg_tiny, 0...]``.
PARAMS = 4.0


def _fk_kernels(stamp: int):  # noqa: ANN202
    """The kernels that run the fingers' forward kinematics (graspopt.model.kinematics) and the 16 lines.

    ``stamp`` (:func:`graspopt.model.jit.source_stamp` of kinematics) is a closure value: numba
    hashes it into the cache key, so an edit of the kinematics helpers recompiles these.
    """

    def one_fk(tape, q, lam, r, shortest, neg_tiny, out):  # noqa: ANN001, ANN202, PLR0913
        if stamp < 0:  # never: the stamp is >= 0 (it only keys numba's cache)
            return -3, 0.0, False, 0
        return one_fk_at(tape, q, lam, r, shortest, neg_tiny, out, True)

    def one_fk_packed(tape, q, out):  # noqa: ANN001, ANN202
        if stamp < 0:  # never, as above
            return -3, 0.0, False, 0
        i = tape.shape[0] - 1  # the PARAMS row: λ, r, shortest, neg_tiny
        return one_fk_at(tape, q, tape[i, 1], tape[i, 2], tape[i, 3], tape[i, 4], out, True)

    def one_fk_lean(tape, q):  # noqa: ANN001, ANN202
        if stamp < 0:  # never, as above
            return -3, 0.0, False, 0
        i = tape.shape[0] - 1
        return one_fk_at(tape, q, tape[i, 1], tape[i, 2], tape[i, 3], tape[i, 4], np.empty(24), False)

    def batch_fk(tape, q, lam, r, shortest, neg_tiny, full, start, stop, normals, pa, pb, ina, inb, hold, mg, hd, bl):  # noqa: ANN001, ANN202, PLR0913
        if stamp < 0:  # never, as above
            return -3, -1
        stops = columns_rows(tape)
        bad_line, bad_col = 16, -1
        ck = math.cos(lam)
        k2 = ck * ck  # cos² λ, as grasp_lines computes it
        # not full: the interval points of one grasp at a time (the lines are read from them), no flags
        spa, spb, sfl = np.empty(12), np.empty(12), np.empty(16, dtype=np.bool_)
        for s in range(start, stop, _BLOCK):
            for g in range(s, min(stop, s + _BLOCK)):
                a = frame_columns_at(tape, 0, stops[0], q, g)
                b = frame_columns_at(tape, stops[0] + 1, stops[1], q, g)
                if full:
                    for i in range(3):
                        normals[0, g, i] = a[6 + i]
                        normals[1, g, i] = b[6 + i]
                    bad, x, h, bi = lines_at(
                        (a[0], a[1], a[2]), (a[3], a[4], a[5]), (a[9], a[10], a[11]), (a[6], a[7], a[8]),
                        (b[0], b[1], b[2]), (b[3], b[4], b[5]), (b[9], b[10], b[11]), (b[6], b[7], b[8]),
                        lam, k2, r, shortest, neg_tiny, pa[g], pb[g], ina[g], inb[g], hold[g], True,
                    )  # fmt: skip
                else:
                    bad, x, h, bi = lines_at(
                        (a[0], a[1], a[2]), (a[3], a[4], a[5]), (a[9], a[10], a[11]), (a[6], a[7], a[8]),
                        (b[0], b[1], b[2]), (b[3], b[4], b[5]), (b[9], b[10], b[11]), (b[6], b[7], b[8]),
                        lam, k2, r, shortest, neg_tiny, spa, spb, sfl, sfl, sfl, False,
                    )  # fmt: skip
                bad_line, bad_col = kept_at(g, bad, x, h, bi, mg, hd, bl, bad_line, bad_col)
            if bad_col >= 0:
                return bad_line, bad_col
        return -1, -1

    return one_fk, batch_fk, one_fk_packed, one_fk_lean


def _one_fk_signature():  # noqa: ANN202
    from numba import types as t

    tape = t.Array(t.float64, 2, "C", readonly=True)
    q = t.Array(t.float64, 1, "A", readonly=True)
    result = t.Tuple((t.int64, t.float64, t.boolean, t.int64))
    return result(tape, q, t.float64, t.float64, t.float64, t.float64, t.float64[::1])


def _batch_fk_signature():  # noqa: ANN202
    from numba import types as t

    tape = t.Array(t.float64, 2, "C", readonly=True)
    q = t.Array(t.float64, 2, "A", readonly=True)
    out = (t.float64[:, :, ::1],) + (t.float64[:, ::1],) * 2 + (t.boolean[:, ::1],) * 3
    out += (t.float64[::1], t.boolean[::1], t.intp[::1])
    return t.UniTuple(t.int64, 2)(tape, q, *(t.float64,) * 4, t.boolean, t.intp, t.intp, *out)


def _compiled():  # noqa: ANN202
    """The batch kernel, compiled or loaded from the cache on first use (``_BATCH``), kept in _KERNEL."""
    global _KERNEL
    _KERNEL = _BATCH.get()
    return _KERNEL


def _packed_signature():  # noqa: ANN202
    from numba import types as t

    tape = t.Array(t.float64, 2, "C", readonly=True)
    q = t.Array(t.float64, 1, "A", readonly=True)
    return t.Tuple((t.int64, t.float64, t.boolean, t.int64))(tape, q, t.float64[::1])


def _lean_signature():  # noqa: ANN202
    from numba import types as t

    tape = t.Array(t.float64, 2, "C", readonly=True)
    q = t.Array(t.float64, 1, "A", readonly=True)
    return t.Tuple((t.int64, t.float64, t.boolean, t.int64))(tape, q)


_HELPERS = (grasp_lines, lines_at, kept_at, one_fk_at, *kinematics.HELPERS)
_BATCH = Kernel(_batch, _signature, (grasp_lines, lines_at, kept_at))
_ONE_FK, _BATCH_FK, _ONE_FK_PACKED, _ONE_FK_LEAN = (
    Kernel(fn, sig, _HELPERS)
    for fn, sig in zip(
        _fk_kernels(source_stamp([kinematics])),
        (_one_fk_signature, _batch_fk_signature, _packed_signature, _lean_signature),
        strict=True,
    )
)


def _outputs(rows: int, m: int) -> tuple[np.ndarray, ...]:
    """The kernels' outputs: interval points and line flags of ``rows`` grasps, margin, holds, best line of ``m``."""
    flags = np.empty((3, rows, 16), dtype=bool)
    return (
        np.empty((rows, 12)),
        np.empty((rows, 12)),
        flags,
        np.empty(m),
        np.empty(m, dtype=bool),
        np.empty(m, dtype=np.intp),
    )


def evaluate(
    frame_a: tuple[np.ndarray, ...],
    frame_b: tuple[np.ndarray, ...],
    lam: np.ndarray,
    radius: np.ndarray,
    m: int,
    shortest: float,
    neg_tiny: float,
) -> tuple[np.ndarray, ...] | tuple[int, int]:
    """The compiled kernel on a batch of ``m`` grasps (at most :data:`SMALL_BATCH` before it is loaded: CPython).

    Args:
        frame_a: A's ``(c, t1, t2, n)``, each ``(3, m)`` [m, unit], world frame, components first.
        frame_b: B's, the same.
        lam: λ = atan μ, ``(m,)`` or ``(1,)`` [rad].
        radius: r, ``(m,)`` or ``(1,)`` [m].
        m: The number of grasps.
        shortest: The least squared line length [m²].
        neg_tiny: The margin of a failing grasp whose float margin rounded to >= 0.

    Returns:
        ``(points_a (m, 4, 3), points_b, in_cone_a (m, 16), in_cone_b, holding, margin (m,),
        holds (m,), best_line (m,))``, or ``(line, grasp)`` of the first line shorter than
        ``sqrt(shortest)`` or not finite: the lowest such line of the first block of
        :data:`_BLOCK` grasps that has one, its first grasp.
    """
    pa, pb, flags, mg, hd, bl = _outputs(m, m)
    run = _batch_in_python if m <= SMALL_BATCH and _KERNEL is None else _compiled()
    line, col = run(*frame_a, *frame_b, lam, radius, shortest, neg_tiny, pa, pb, *flags, mg, hd, bl)
    if col >= 0:
        return line, col
    return pa.reshape(m, 4, 3), pb.reshape(m, 4, 3), flags[0], flags[1], flags[2], mg, hd, bl


def evaluate_one(
    va: list[list[float]], vb: list[list[float]], lam: float, r: float, shortest: float, neg_tiny: float
) -> tuple:
    """:func:`grasp_lines` of one grasp in CPython floats (no numba: a single call never imports it).

    Args:
        va: A's ``(c, t1, t2, n)``, each 3 floats, world frame.
        vb: B's.
        lam: λ [rad].
        r: The clearance radius [m].
        shortest: The least squared line length [m²].
        neg_tiny: See :func:`evaluate`.

    Returns:
        ``(points_a (4, 3), points_b, in_cone_a (16,), in_cone_b, holding, margin, holds,
        best_line)`` (the last three Python numbers), or ``(line, 0)`` for a short line.
    """
    pa, pb = [0.0] * 12, [0.0] * 12
    ina, inb, hold = [False] * 16, [False] * 16, [False] * 16
    bad, x, h, bi = grasp_lines(*va, *vb, lam, r, shortest, neg_tiny, pa, pb, ina, inb, hold)
    if bad >= 0:
        return bad, 0
    return (
        np.array(pa).reshape(4, 3),
        np.array(pb).reshape(4, 3),
        np.array(ina),
        np.array(inb),
        np.array(hold),
        x,
        h,
        bi,
    )


def evaluate_one_fk(
    tape: np.ndarray, q: np.ndarray, lam: float, r: float, shortest: float, neg_tiny: float, out: np.ndarray
) -> tuple[int, float, bool, int]:
    """Forward kinematics of two fingers and the 16 lines of their grasp at one configuration, compiled.

    Args:
        tape: The two fingers' contact frames (:func:`graspopt.contact.fingertips.hand_tape`).
        q: The configuration ``(nq,)``, float [rad, m] (of the tape's model; not checked but
            for finiteness).
        lam: λ = atan μ [rad].
        r: The clearance radius [m].
        shortest: The least squared line length [m²].
        neg_tiny: See :func:`evaluate`.
        out: Written, 96 numbers: A's columns c [m], t1, n, t2 (12), B's (12), A's interval
            points (4 x 3) [m], B's, then per line in A's cone, in B's, in both (16 each, 1.0
            or 0.0).

    Returns:
        ``(bad, margin, holds, best)`` as :func:`grasp_lines`; ``bad`` -2: ``q`` is not finite.
    """
    return _ONE_FK(tape, q, lam, r, shortest, neg_tiny, out)


def one_fk_kernel():  # noqa: ANN201
    """The compiled :func:`evaluate_one_fk` itself (compiled or loaded now), for a caller that calls it often."""
    return _ONE_FK.get()


def packed(tape: np.ndarray, lam: float, r: float, shortest: float, neg_tiny: float) -> np.ndarray:
    """``tape`` and a last row of the other arguments of :func:`evaluate_one_fk` (read-only).

    For :func:`one_fk_packed_kernel`.
    """
    last = np.zeros((1, tape.shape[1]))
    last[0, :5] = PARAMS, lam, r, shortest, neg_tiny
    out = np.concatenate([tape, last])
    out.setflags(write=False)
    return out


def one_fk_packed_kernel():  # noqa: ANN201
    """:func:`evaluate_one_fk` compiled as ``kernel(packed(tape, lam, r, shortest, neg_tiny), q, out)``.

    The same work and numbers; three arguments instead of seven (numba's dispatch of four
    floats cost about 0.1 µs a call on the development machine, a tenth of the call).
    """
    return _ONE_FK_PACKED.get()


def one_fk_lean_kernel():  # noqa: ANN201
    """``kernel(packed(tape, lam, r, shortest, neg_tiny), q)``: ``(bad, margin, holds, best)`` alone.

    No output array: the same margin, verdict and best line (one division a line, no flags:
    :func:`lines_at`); a caller that wants the points and flags runs :func:`one_fk_packed_kernel`
    on the same ``q``.
    """
    return _ONE_FK_LEAN.get()


def evaluate_fk(
    tape: np.ndarray,
    q: np.ndarray,
    lam: float,
    r: float,
    shortest: float,
    neg_tiny: float,
    full: bool,
    threads: int | None = None,
) -> tuple[np.ndarray, ...] | tuple[int, int]:
    """:func:`evaluate_one_fk` on a batch ``q`` ``(m, nq)`` (checked), one μ and one r.

    ``full``: also the per-grasp points, normals and per-line flags (else only margin, holds
    and best line: the rest is 290 of 305 bytes a grasp, and writing fresh memory costs about
    110 ns a grasp on the development machine, more than a third of the kernel).

    A batch of more than :data:`CHUNK` grasps runs in chunks of whole blocks on up to
    ``threads`` threads (default :data:`graspopt.model.workers.WORKERS`; 1: one chunk, the
    calling thread): every grasp's numbers are the same whatever the chunks, and the short line
    named is the first block's (the chunks are whole blocks, the lowest chunk that has one wins).

    Returns:
        ``(margin (m,), holds (m,), best_line (m,))`` and, if ``full``, ``normals (2, m, 3),
        points_a (m, 4, 3), points_b, in_cone_a (m, 16), in_cone_b, holding``; or ``(line,
        grasp)`` of the first short or non-finite line, as :func:`evaluate`.
    """
    m = q.shape[0]
    rows = m if full else 1
    normals = np.empty((2, rows, 3))
    pa, pb, flags, mg, hd, bl = _outputs(rows, m)
    kernel = _BATCH_FK.get()

    def work(span: tuple[int, int]) -> tuple[int, int]:
        return kernel(tape, q, lam, r, shortest, neg_tiny, full, *span, normals, pa, pb, *flags, mg, hd, bl)

    one = threads == 1 or (threads is None and workers.WORKERS == 1)
    for line, col in workers.run(work, [(0, m)] if one else chunks(m), threads):
        if col >= 0:
            return line, col
    if not full:
        return mg, hd, bl
    return mg, hd, bl, normals, pa.reshape(m, 4, 3), pb.reshape(m, 4, 3), flags[0], flags[1], flags[2]


#: Grasps per chunk of a threaded batch: one block (:data:`graspopt.model.workers.CHUNK`).
CHUNK = _BLOCK
if workers.CHUNK % _BLOCK:  # whole blocks: the first short line is the first block's (not an assert: kept under -O)
    raise ImportError(f"graspopt.model.workers.CHUNK = {workers.CHUNK} is not a multiple of {_BLOCK}")


def chunks(m: int) -> list[tuple[int, int]]:
    """A batch of ``m`` grasps as ``(start, stop)`` chunks of :data:`CHUNK` (whole blocks)."""
    return workers.spans(m, CHUNK)
